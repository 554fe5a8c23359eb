"""numba's cache follows edits of the modules a kernel compiles in, not only of the kernel's own file; and
:func:`~seated_occupant._jit_cache.cache_kernels` saves and loads where its module says, read-only folders included."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from collections.abc import Callable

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


# --- where the cache is: cache_kernels ------------------------------------------------------------------

CACHED_KERNEL = """
from numba import njit

import helper_constants
from seated_occupant._jit_cache import cache_kernels


@njit
def kernel():
    return helper_constants.scale() * helper_constants.OFFSET


cache_kernels(__file__, globals(), depends_on=(helper_constants.__file__,))
"""


def _module(folder: Path, offset: float = 2.0, scale: float = 3.0) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "kernel_module.py").write_text(textwrap.dedent(CACHED_KERNEL))
    (folder / "helper_constants.py").write_text(HELPER.format(offset=offset, scale=scale))
    return folder


def _run_cached(folder: Path, wrap: Callable[[list[str]], list[str]] = lambda argv: argv,
                **env_vars: str | None) -> tuple[float, list[str]]:
    """The kernel's value in a fresh interpreter, and numba's cache log lines ('data saved to ...')."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(folder), *sys.path]), "NUMBA_DEBUG_CACHE": "1"}
    for name in ("NUMBA_DISABLE_JIT", "NUMBA_CACHE_DIR"):
        env.pop(name, None)
    for name, value in env_vars.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    done = subprocess.run(wrap([sys.executable, "-c", "import kernel_module; print(kernel_module.kernel())"]),
                          cwd=folder, env=env, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, f"exit {done.returncode}\n{done.stdout}\n{done.stderr}"
    lines = done.stdout.strip().splitlines()
    return float(lines[-1]), [line for line in lines if line.startswith("[cache] data")]


def _places(log: list[str], what: str) -> set[Path]:
    """Folders of the cache data files that ``log`` says were ``what`` ('saved to' or 'loaded from')."""
    return {Path(line.split("'")[1]).parent for line in log if f"data {what}" in line}


def test_kernels_are_saved_beside_their_module_and_loaded_from_there_read_only(tmp_path: Path,
                                                                             read_only: Any) -> None:
    folder = _module(tmp_path / "pkg")
    value, log = _run_cached(folder)  # what setup.py's compile_kernels does at install
    assert value == 6.0 and _places(log, "saved to") == {folder / "__pycache__"}, log
    with read_only([folder]) as ro:  # a system-wide install, started by a user with a cache of their own
        value, log = _run_cached(folder, ro.command, XDG_CACHE_HOME=str(tmp_path / "user_cache"))
    assert value == 6.0 and _places(log, "loaded from") == {folder / "__pycache__"} and not _places(log, "saved to")


def test_numba_cache_dir_is_the_only_place_when_set(tmp_path: Path) -> None:
    folder = _module(tmp_path / "pkg")
    _run_cached(folder)  # the folder's own cache is filled
    chosen = tmp_path / "chosen"
    value, log = _run_cached(folder, NUMBA_CACHE_DIR=str(chosen))  # an empty NUMBA_CACHE_DIR: a cold start
    assert value == 6.0 and not _places(log, "loaded from"), log
    assert all(p.is_relative_to(chosen) for p in _places(log, "saved to")) and _places(log, "saved to"), log


def test_read_only_folder_without_a_cache_compiles_into_the_users_cache(tmp_path: Path, read_only: Any) -> None:
    folder = _module(tmp_path / "pkg")
    user_cache = tmp_path / "user_cache"
    with read_only([folder]) as ro:
        value, log = _run_cached(folder, ro.command, XDG_CACHE_HOME=str(user_cache))
        assert value == 6.0 and _places(log, "saved to"), log
        assert all(p.is_relative_to(user_cache / "numba") for p in _places(log, "saved to")), log
        value, log = _run_cached(folder, ro.command, XDG_CACHE_HOME=str(user_cache))
    assert value == 6.0 and _places(log, "loaded from") and not _places(log, "saved to"), log
    assert not (folder / "__pycache__").exists() or not list((folder / "__pycache__").glob("*.nb[ic]"))


def test_read_only_folder_never_loads_a_stale_cache(tmp_path: Path, read_only: Any) -> None:
    folder = _module(tmp_path / "pkg")
    _run_cached(folder)  # compiled against the old helper ...
    (folder / "helper_constants.py").write_text(HELPER.format(offset=5.0, scale=7.0))  # ... then it was updated
    with read_only([folder]) as ro:
        value, log = _run_cached(folder, ro.command, XDG_CACHE_HOME=str(tmp_path / "user_cache"))
    assert value == 35.0 and not _places(log, "loaded from"), log


def test_nowhere_writable_still_runs(tmp_path: Path, read_only: Any) -> None:
    folder = _module(tmp_path / "pkg")
    with read_only([folder]) as ro:
        # A home that does not exist inside the read-only folder: no user cache can be made (a service user).
        value, log = _run_cached(folder, ro.command, HOME=str(folder / "no_home"),
                                 XDG_CACHE_HOME=str(folder / "no_home" / "cache"))
    assert value == 6.0 and not _places(log, "saved to"), log


def test_a_numba_with_another_cache_api_runs_uncached_and_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    from numba import njit
    from numba.core.caching import NullCache

    from seated_occupant import _jit_cache

    @njit
    def kernel() -> float:
        return 6.0

    def changed_api() -> None:
        raise AttributeError("module 'numba.core.caching' has no attribute 'FunctionCache'")

    monkeypatch.setattr(_jit_cache, "_KERNEL_CACHE", [])
    monkeypatch.setattr(_jit_cache, "_kernel_cache_class", changed_api)
    with pytest.warns(RuntimeWarning, match="compile at every start"):
        _jit_cache.cache_kernels(__file__, {"__name__": kernel.py_func.__module__, "kernel": kernel})
    assert isinstance(kernel._cache, NullCache)  # never numba's own cache, which could load stale kernels
    assert kernel() == 6.0


def test_every_kernel_module_takes_the_package_cache() -> None:
    """numba's own ``cache=True`` raises at import where the install is read-only (a colcon install run by a
    user without a home): every module that defines kernels hands them to ``cache_kernels`` instead."""
    import re

    package = Path(__file__).resolve().parents[1] / "seated_occupant"
    own_cache = re.compile(r"@(?:numba\.)?n?jit\([^)]*cache\s*=\s*True")
    for path in sorted(package.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        assert not own_cache.search(text), f"{path}: a kernel with numba's own cache=True"
        if re.search(r"^@(?:numba\.)?n?jit\b", text, re.MULTILINE):
            assert re.search(r"^cache_kernels\(__file__, globals\(\)", text, re.MULTILINE), \
                f"{path}: kernels without cache_kernels(__file__, globals(), ...) at the end"
