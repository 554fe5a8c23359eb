"""Fixtures of the packaging tests: the package source as a user's checkout has it, setup.py's metadata,
and the ROS 2 tools (colcon, ros2) of this venv or of a sourced system Jazzy.

The suite runs in pytest's importlib mode, where test modules cannot import this file by name; they get
its helpers through the `tools` fixture instead.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from collections.abc import Sequence

PACKAGE = "seated_occupant"
REPO = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent  # not resolved: a venv's python is a symlink to the base one

# Never part of a source copy: local venvs, colcon output, caches, build metadata, generated reports.
_EXCLUDED_DIRS = {".git", "build", "install", "log", "out", "__pycache__", ".pytest_cache", ".mypy_cache",
                  ".ruff_cache"}

HOW_TO_GET_ROS = (
    "they come from ../shared/tools/ros2cli/install.sh, which scripts/setup_env.sh runs when ../shared is "
    "beside the clone, or from a system ROS 2 Jazzy (source /opt/ros/jazzy/setup.bash before the tests)"
)


def _excluded(rel: Path) -> bool:
    return any(
        part in _EXCLUDED_DIRS or part.startswith(".venv") or part.endswith(".egg-info") for part in rel.parts[:-1]
    )


def source_files(repo: Path = REPO) -> list[Path]:
    """Relative paths of the files a checkout holds: tracked plus untracked-but-not-ignored (git), else a
    filtered walk of the folder. Never .venv, build, install, log or caches."""
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=repo, capture_output=True, check=True, timeout=60,
        ).stdout.decode()
        candidates = [Path(p) for p in listed.split("\0") if p]
    except (OSError, subprocess.SubprocessError):
        candidates = [p.relative_to(repo) for p in repo.rglob("*") if p.is_file()]
    return sorted({p for p in candidates if not _excluded(p) and (repo / p).is_file()})


def copy_source(dest: Path, repo: Path = REPO) -> Path:
    """Copies the package source (see source_files) into dest and returns dest."""
    for rel in source_files(repo):
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(repo / rel, target)
    return dest


def run(
    cmd: Sequence[str], *, cwd: Path, env: dict[str, str] | None = None, timeout: float = 600
) -> subprocess.CompletedProcess[str]:
    """Runs cmd with no stdin, capturing text output; a hang guard, not a timing assertion."""
    try:
        return subprocess.run(
            list(cmd), cwd=cwd, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True, check=False,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired as exc:  # its output is bytes even with text=True
        out, err = (b.decode(errors="replace") if isinstance(b, bytes) else (b or "") for b in (exc.stdout, exc.stderr))
        pytest.fail(f"{list(cmd)} did not finish within {timeout} s (hang guard)\nstdout:\n{out}\nstderr:\n{err}")


def describe(proc: subprocess.CompletedProcess[str]) -> str:
    return f"command {proc.args} exited {proc.returncode}\n--- stdout ---\n{proc.stdout}\n--- stderr ---\n{proc.stderr}"


@dataclass(frozen=True)
class SetupMetadata:
    name: str
    version: str
    console_scripts: list[str]
    install_requires: list[str]


def _read_setup_metadata(repo: Path = REPO) -> SetupMetadata:
    """What setup.py declares, read by running it up to argument parsing (no build, no hard-coded list)."""
    code = (
        "import json, setuptools, distutils.core as core\n"
        "d = core.run_setup('setup.py', stop_after='init')\n"
        "print(json.dumps({'name': d.get_name(), 'version': d.get_version(),\n"
        "  'console_scripts': (d.entry_points or {}).get('console_scripts', []),\n"
        "  'install_requires': d.install_requires or []}))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=repo, capture_output=True, text=True, check=False, timeout=120,
        stdin=subprocess.DEVNULL,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"cannot read setup.py metadata:\n{proc.stderr}")
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    scripts = [entry.split("=", 1)[0].strip() for entry in data["console_scripts"]]
    return SetupMetadata(data["name"], data["version"], scripts, list(data["install_requires"]))


SETUP = _read_setup_metadata()


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    # One test per console_script of setup.py, whatever the list holds.
    if "console_script" in metafunc.fixturenames:
        metafunc.parametrize("console_script", SETUP.console_scripts)


@pytest.fixture(scope="session")
def setup_metadata() -> SetupMetadata:
    assert SETUP.console_scripts, "setup.py declares no console_scripts"
    return SETUP


def find_tool(name: str) -> str | None:
    """name from this interpreter's venv bin (it need not be activated), else from PATH."""
    candidate = VENV_BIN / name
    if candidate.is_file() and os.access(candidate, os.X_OK):
        return str(candidate)
    return shutil.which(name)


def ros_env() -> dict[str, str]:
    """The environment of an activated venv, as install.sh's README asks (AMENT_PREFIX_PATH=$VIRTUAL_ENV)."""
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(VENV_BIN), env.get("PATH", "")])
    if sys.prefix != sys.base_prefix:
        env["VIRTUAL_ENV"] = sys.prefix
        prefixes = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
        if (Path(sys.prefix) / "share" / "ament_index").is_dir() and sys.prefix not in prefixes:
            env["AMENT_PREFIX_PATH"] = os.pathsep.join([sys.prefix, *prefixes])
    return env


class Tools:
    """The helpers above, handed to test modules by the `tools` fixture."""

    PACKAGE = PACKAGE
    REPO = REPO
    source_files = staticmethod(source_files)
    copy_source = staticmethod(copy_source)
    run = staticmethod(run)
    describe = staticmethod(describe)
    ros_env = staticmethod(ros_env)


@pytest.fixture(scope="session")
def tools() -> type[Tools]:
    return Tools


@pytest.fixture(scope="session")
def colcon() -> str:
    tool = find_tool("colcon")
    if tool is None:
        pytest.skip(f"colcon not found in {VENV_BIN} or on PATH, so the ament layout cannot be built: {HOW_TO_GET_ROS}")
    return tool


@pytest.fixture(scope="session")
def ros2() -> str:
    tool = find_tool("ros2")
    if tool is None:
        pytest.skip(f"ros2 CLI not found in {VENV_BIN} or on PATH, so `ros2 run` cannot be checked: {HOW_TO_GET_ROS}")
    return tool


# A nested folder added to bags/ of the copy only: a rosbag2 recording is a folder and must install as one.
BAG_PROBE = Path("bags") / "layout_probe_recording" / "metadata.yaml"


@dataclass(frozen=True)
class Workspace:
    tools: type[Tools] = field(repr=False)
    root: Path
    src: Path
    prefix: Path  # install/seated_occupant (colcon's default isolated layout)
    colcon_list: str
    env: dict[str, str] = field(repr=False)

    def sourced(self, command: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
        """Runs command in bash after `source install/setup.bash`, as a user in a new terminal would."""
        proc: subprocess.CompletedProcess[str] = self.tools.run(
            ["bash", "-c", f"source install/setup.bash && {command}"], cwd=self.root, env=self.env, timeout=timeout
        )
        return proc

    def check(self, proc: subprocess.CompletedProcess[str]) -> subprocess.CompletedProcess[str]:
        assert proc.returncode == 0, self.tools.describe(proc)
        return proc


@pytest.fixture(scope="session")
def workspace(tmp_path_factory: pytest.TempPathFactory, colcon: str, tools: type[Tools]) -> Workspace:
    """The package built once per session with colcon in a temporary workspace, as a user builds it."""
    root = tmp_path_factory.mktemp("ws")
    src = tools.copy_source(root / "src" / PACKAGE)
    (src / BAG_PROBE).parent.mkdir(parents=True, exist_ok=True)
    (src / BAG_PROBE).write_text("# not a recording: checks that folders under bags/ install as folders\n")
    env = tools.ros_env()
    listed = tools.run([colcon, "list"], cwd=root, env=env)
    assert listed.returncode == 0, tools.describe(listed)
    # Like a user: no --symlink-install, so the test sees what an ordinary install puts where.
    built = tools.run([colcon, "build", "--event-handlers", "console_cohesion+"], cwd=root, env=env, timeout=900)
    assert built.returncode == 0, tools.describe(built)
    return Workspace(tools, root, src, root / "install" / PACKAGE, listed.stdout, env)
