"""numba's cache follows edits of the modules a kernel compiles in, not only of the kernel's own file."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("numba")

KERNEL = """
from numba import njit

import helper_constants
from seated_occupant._jit_cache import flush_if_sources_changed


@njit(cache=True)
def kernel():
    return helper_constants.scale() * helper_constants.OFFSET


flush_if_sources_changed(__file__, globals(), depends_on=(helper_constants.__file__,))
"""

HELPER = """
from numba import njit

OFFSET = {offset}


@njit
def scale():
    return {scale}
"""


def _run_kernel(folder: Path) -> float:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(folder), *sys.path])}
    env.pop("NUMBA_DISABLE_JIT", None)
    done = subprocess.run([sys.executable, "-c", "import kernel_module; print(kernel_module.kernel())"],
                          cwd=folder, env=env, capture_output=True, text=True, timeout=120, check=True)
    return float(done.stdout.strip())


def test_editing_a_dependency_recompiles_the_cached_kernel(tmp_path: Path) -> None:
    (tmp_path / "kernel_module.py").write_text(textwrap.dedent(KERNEL))
    helper = tmp_path / "helper_constants.py"
    helper.write_text(HELPER.format(offset=2.0, scale=3.0))
    assert _run_kernel(tmp_path) == 6.0
    assert _run_kernel(tmp_path) == 6.0  # from the cache
    assert list((tmp_path / "__pycache__").glob("kernel_module.*.nbi"))
    helper.write_text(HELPER.format(offset=5.0, scale=7.0))  # the kernel's own file is untouched
    assert _run_kernel(tmp_path) == 35.0
