"""The kernel cache of a colcon install: ``colcon build`` itself compiles the node's kernels into the installed
package's ``__pycache__`` folders (setup.py's compile_kernels), the first ``ros2 run`` loads them from there
and compiles nothing, and a read-only install started by a user without a home still starts.

numba's cache log (NUMBA_DEBUG_CACHE=1) says what was loaded and saved where; nothing here is timed
(benchmarks/bench_cold_start.py measures the start).
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

PACKAGE = "seated_occupant"
HANG_GUARD_S = 600.0  # a start that compiles after all takes minutes on a loaded machine; not a timing
# Kernels every node start with the default settings runs, by the module that caches them.
NODE_KERNELS = {"occupant": ("integration.run_samples", "integration.outputs_at", "equations._element_forces"),
                "comfort": ("streaming.metrics_chunk",)}


def _installed_package(workspace: Any) -> Path:
    found = sorted(workspace.prefix.glob(f"lib/python3*/site-packages/{PACKAGE}"))
    assert len(found) == 1, f"installed {PACKAGE} not found (or twice) under {workspace.prefix}: {found}"
    return found[0]


def _start_until_ready(workspace: Any, log: Path, env: dict[str, str], wrap: Any = None) -> tuple[int, str]:
    """``ros2 run seated_occupant occupant_node`` until its ready line, then SIGINT; (exit code, output)."""
    argv = ["bash", "-c", "source install/setup.bash && exec ros2 run seated_occupant occupant_node"]
    with log.open("w") as out:
        proc = subprocess.Popen(argv if wrap is None else wrap(argv), cwd=workspace.root, env=env,
                                stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        deadline = time.monotonic() + HANG_GUARD_S
        try:
            while "ready:" not in log.read_text(errors="replace"):
                if proc.poll() is not None or time.monotonic() > deadline:
                    break
                time.sleep(0.2)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
            try:
                code = proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                code = proc.wait()
    text = log.read_text(errors="replace")
    assert "ready:" in text, f"no ready line (exit {code}):\n{text}"
    return code, text


def _node_env(workspace: Any, tmp_path: Path) -> dict[str, str]:
    env = {k: v for k, v in workspace.env.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_DISABLE_JIT")}
    env.update(NUMBA_DEBUG_CACHE="1", ROS_LOG_DIR=str(tmp_path / "ros_log"))
    return env


def _folders(text: str, what: str) -> set[Path]:
    return {Path(line.split("'")[1]).parent for line in text.splitlines() if f"[cache] data {what}" in line}


@pytest.mark.ros
def test_colcon_build_compiles_the_node_kernels_into_the_install(workspace: Any) -> None:
    package = _installed_package(workspace)
    for module, kernels in NODE_KERNELS.items():
        cache = package / module / "__pycache__"
        for kernel in kernels:
            assert list(cache.glob(f"{kernel}-*.nbi")) and list(cache.glob(f"{kernel}-*.nbc")), (
                f"colcon build left no compiled {kernel} in {cache}: {sorted(p.name for p in cache.glob('*'))}")


@pytest.mark.ros
def test_first_start_loads_the_kernels_and_compiles_none(workspace: Any, ros2: str, tmp_path: Path) -> None:
    package = _installed_package(workspace)
    code, text = _start_until_ready(workspace, tmp_path / "node.log", _node_env(workspace, tmp_path))
    assert code == 0, text
    assert _folders(text, "loaded from") == {package / "occupant" / "__pycache__", package / "comfort" / "__pycache__"}
    assert not _folders(text, "saved to"), f"the first start compiled kernels:\n{text}"


@pytest.mark.ros
def test_read_only_install_starts_for_a_user_without_a_home(workspace: Any, ros2: str, read_only: Any,
                                                           tmp_path: Path) -> None:
    package = _installed_package(workspace)
    env = _node_env(workspace, tmp_path)
    # A service user: its home does not exist and cannot be made, so numba has no user cache folder either.
    env["HOME"] = str(workspace.root / "install" / "no_home")
    env.pop("XDG_CACHE_HOME", None)
    with read_only([workspace.root / "install"]) as ro:
        code, text = _start_until_ready(workspace, tmp_path / "node.log", env, ro.command)
    assert code == 0 and "Traceback" not in text, text
    assert package / "occupant" / "__pycache__" in _folders(text, "loaded from"), text
    assert not _folders(text, "saved to"), text
    assert not (workspace.root / "install" / "no_home").exists()
