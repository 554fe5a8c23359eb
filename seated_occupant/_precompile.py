"""Compile the node's kernels into this install's cache: ``python -m seated_occupant._precompile [--under DIR]``.

``setup.py`` runs it after ``setup.py install`` and ``setup.py develop`` (what ``colcon build`` and ``colcon
build --symlink-install`` run), so that the first start of ``occupant_node`` loads its kernels from the
install's ``__pycache__`` folders instead of compiling them (see :mod:`seated_occupant._jit_cache`). It runs
the node's warm-up with the default settings and the paper's occupant from code (no file is needed while an
install is half done), which compiles every kernel the node and ``process`` use.

Prints one line; exit 0 when compiled, 1 when not (the caller goes on either way).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

__all__ = ["main"]


def kernel_cache_folders() -> list[str]:
    """The folders the node's kernels are saved in (after their modules were imported)."""
    from seated_occupant._jit_cache import cache_folders
    from seated_occupant.comfort import _spinal_kernel, streaming
    from seated_occupant.occupant import equations, integration, kernels

    return sorted(set().union(*(cache_folders(vars(m)) for m in (equations, kernels, integration, streaming,
                                                                 _spinal_kernel))))


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m seated_occupant._precompile", description=__doc__.splitlines()[0])
    parser.add_argument("--under", type=Path, help="compile only if seated_occupant is imported from below DIR")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    import seated_occupant

    package = Path(os.path.abspath(seated_occupant.__file__)).parent  # symlinks kept (--symlink-install)
    if args.under is not None and not package.is_relative_to(os.path.abspath(args.under)):
        print(f"seated_occupant: kernels not compiled: this Python imports the package from {package}, not from "
              f"{args.under}")
        return 1
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        print("seated_occupant: kernels not compiled: NUMBA_DISABLE_JIT is set")
        return 1
    from seated_occupant.live.pipeline import warm_up
    from seated_occupant.occupant.model import build_model

    warm_up(model=build_model())
    print(f"seated_occupant: kernels compiled (or already cached) in {time.perf_counter() - started:.0f} s into "
          f"{', '.join(kernel_cache_folders())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
