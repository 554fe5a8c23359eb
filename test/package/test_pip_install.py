"""Users without ROS: `pip install` of the package into a fresh plain venv (no rclpy, no colcon; the pip
cache is allowed) gives working console scripts and the share/ data. Slow (a fresh venv with numpy, scipy,
numba and matplotlib); CI runs it."""

from __future__ import annotations

import os
import re
import shutil
import sys
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

PACKAGE = "seated_occupant"

pytestmark = pytest.mark.slow


def _plain_env(venv: Path) -> dict[str, str]:
    """A shell without ROS: no sourced workspace, no PYTHONPATH, only the new venv's bin ahead of PATH."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("AMENT_", "COLCON_", "ROS_")) and k not in {
        "PYTHONPATH", "VIRTUAL_ENV", "CMAKE_PREFIX_PATH", "LD_LIBRARY_PATH"}}
    env["PATH"] = os.pathsep.join([str(venv / "bin"), os.environ.get("PATH", "")])
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
    return env


@pytest.fixture(scope="module")
def pip_venv(tmp_path_factory: pytest.TempPathFactory, tools: Any) -> Iterator[Path]:
    root = tmp_path_factory.mktemp("pip")
    source = tools.copy_source(root / "src")  # a copy: the build writes egg-info into the source folder
    venv = root / "venv"
    env = _plain_env(venv)
    created = tools.run([sys.executable, "-m", "venv", str(venv)], cwd=root, env=env, timeout=300)
    assert created.returncode == 0, tools.describe(created)
    installed = tools.run([str(venv / "bin" / "python"), "-m", "pip", "install", str(source)], cwd=root, env=env,
                          timeout=1800)
    assert installed.returncode == 0, tools.describe(installed)
    yield venv
    shutil.rmtree(venv, ignore_errors=True)  # about 0.5 GB; pytest keeps its last three temporary trees


def test_plain_venv_has_no_ros(pip_venv: Path, tools: Any) -> None:
    probe = "import importlib.util as u; print([m for m in ('rclpy', 'ament_index_python') if u.find_spec(m)])"
    proc = tools.run([str(pip_venv / "bin" / "python"), "-c", probe], cwd=pip_venv, env=_plain_env(pip_venv))
    assert proc.returncode == 0, tools.describe(proc)
    assert proc.stdout.strip() == "[]", f"the plain venv is not ROS-free: {proc.stdout}"


def test_console_script_help(pip_venv: Path, tools: Any, console_script: str) -> None:
    exe = pip_venv / "bin" / console_script
    assert exe.is_file(), f"pip did not install {console_script} into {exe.parent}"
    proc = tools.run([str(exe), "--help"], cwd=pip_venv, env=_plain_env(pip_venv), timeout=300)
    assert proc.returncode == 0, tools.describe(proc)
    assert re.search(rf"^usage: .*\b{re.escape(console_script)}\b", proc.stdout, re.MULTILINE | re.IGNORECASE), (
        f"no usage line naming {console_script}:\n{proc.stdout}"
    )


def test_share_data_installed(pip_venv: Path) -> None:
    share = pip_venv / "share" / PACKAGE
    assert (share / "package.xml").is_file()
    assert sorted((share / "config").glob("*.yaml")), f"no config/*.yaml in {share}"
    assert {p.name for p in (share / "config").glob("occupant_*.yaml")} >= {"occupant_bae_kang_2018.yaml",
                                                                             "occupant_iso5982_mean.yaml"}
    assert (share / "bags" / "README.md").is_file()


def test_bag_tools_run_without_ros(pip_venv: Path, tools: Any, tmp_path: Path) -> None:
    env = _plain_env(pip_venv)
    bag = tmp_path / "bag"
    made = tools.run([str(pip_venv / "bin" / "make_bag"), str(bag), "--signal", "road", "--class", "B",
                      "--duration", "2", "--quiet"], cwd=tmp_path, env=env, timeout=300)
    assert made.returncode == 0, tools.describe(made)
    info = tools.run([str(pip_venv / "bin" / "bag_info"), str(bag)], cwd=tmp_path, env=env, timeout=300)
    assert info.returncode == 0 and "/imu" in info.stdout, tools.describe(info)


def test_html_pages_carry_the_installed_plot_library(pip_venv: Path, tools: Any) -> None:
    # The vendored uPlot and the page scripts are package data: a plain install must inline them.
    probe = ("from seated_occupant.htmlpage import Axis, Line, Page, Table, time_history\n"
             "plot = time_history('t', [0.0, 1.0], [Line('z', [0.0, 1.0])], Axis('a'))\n"
             "html = Page('p', [plot, Table(['a'], [['x']], interactive=True)]).render()\n"
             "assert 'var uPlot=' in html and 'reportPlots' in html and 'aria-sort' in html\n")
    proc = tools.run([str(pip_venv / "bin" / "python"), "-c", probe], cwd=pip_venv, env=_plain_env(pip_venv))
    assert proc.returncode == 0, tools.describe(proc)
