"""The package is a real ament_python package: catkin_pkg accepts package.xml, colcon identifies and builds it
like a user would (copied source, no --symlink-install), the installed tree has what a Jazzy install needs,
and the real `ros2 run seated_occupant EXE --help` runs every console_script of setup.py.

Helpers (source copy, subprocess runner, ROS environment) and the colcon workspace come from
test/package/conftest.py through the `tools` and `workspace` fixtures: in pytest's importlib mode a test
module cannot import conftest by name.
"""

from __future__ import annotations

import configparser
import os
import re
import shlex
import sys
from pathlib import Path
from typing import Any

import pytest

PACKAGE = "seated_occupant"
REPO = Path(__file__).resolve().parents[2]

# Required by the issue; every install_requires entry of setup.py must have its rosdep key here as well.
REQUIRED_EXEC_DEPENDS = [
    "rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "diagnostic_msgs", "python3-numpy", "python3-scipy",
]
ROSDEP_KEY_OF_REQUIREMENT = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "pyyaml": "python3-yaml",
    "ruamel.yaml": "python3-ruamel.yaml",
    "matplotlib": "python3-matplotlib",
    "rosbags": "python3-rosbags-pip",
    # rosdistro has no key for mcap or zstandard; mcap-ros2-support's pip key installs both.
    "mcap": "mcap-ros2-support",
    "zstandard": "mcap-ros2-support",
    "mcap-ros2-support": "mcap-ros2-support",
}
NOT_A_ROSDEP_DEPENDENCY = {"setuptools"}  # ament_python's own build tool, as in `ros2 pkg create`'s template

BAG_PROBE = Path("bags") / "layout_probe_recording" / "metadata.yaml"  # added by the workspace fixture (conftest)


def _has_usage_line(output: str, exe: str) -> bool:
    return re.search(rf"^usage: .*\b{re.escape(exe)}\b", output, re.MULTILINE | re.IGNORECASE) is not None


def _catkin_pkg() -> Any:
    return pytest.importorskip(
        "catkin_pkg.package", reason="catkin_pkg is not installed (scripts/setup_env.sh installs it with colcon)"
    )


# ---------------------------------------------------------------------------------------------------------
# Metadata, checked without building


def test_package_xml_is_format3_ament_python(setup_metadata: Any) -> None:
    package = _catkin_pkg()
    warnings: list[str] = []
    pkg = package.parse_package(str(REPO / "package.xml"), warnings=warnings)
    pkg.validate(warnings=warnings)
    assert warnings == [], f"catkin_pkg warns about package.xml: {warnings}"
    assert pkg.package_format == 3
    assert pkg.name == PACKAGE == setup_metadata.name
    assert pkg.version == setup_metadata.version, "package.xml and setup.py versions differ"
    assert pkg.get_build_type() == "ament_python"
    exec_depends = {dep.name for dep in pkg.exec_depends}
    missing = [name for name in REQUIRED_EXEC_DEPENDS if name not in exec_depends]
    assert missing == [], f"package.xml lacks <exec_depend> {missing}"


def test_every_install_requirement_has_its_rosdep_key(setup_metadata: Any) -> None:
    exec_depends = {dep.name for dep in _catkin_pkg().parse_package(str(REPO / "package.xml")).exec_depends}
    for requirement in setup_metadata.install_requires:
        match = re.match(r"[A-Za-z0-9_.-]+", requirement)
        assert match is not None, f"cannot read the name of requirement {requirement!r}"
        name = match.group(0).lower()
        if name in NOT_A_ROSDEP_DEPENDENCY:
            continue
        assert name in ROSDEP_KEY_OF_REQUIREMENT, (
            f"setup.py requires {requirement!r}: add its rosdep key to package.xml and to ROSDEP_KEY_OF_REQUIREMENT"
        )
        key = ROSDEP_KEY_OF_REQUIREMENT[name]
        assert key in exec_depends, f"setup.py requires {requirement!r} but package.xml has no <exec_depend>{key}"


def test_setup_cfg_puts_scripts_where_ros2_run_looks() -> None:
    cfg = configparser.ConfigParser(interpolation=None)
    cfg.read(REPO / "setup.cfg")
    assert cfg.get("develop", "script_dir") == f"$base/lib/{PACKAGE}"
    assert cfg.get("install", "install_scripts") == f"$base/lib/{PACKAGE}"


def test_resource_marker_exists() -> None:
    assert (REPO / "resource" / PACKAGE).is_file()


# ---------------------------------------------------------------------------------------------------------
# colcon build into a temporary workspace


def _files_under(folder: Path) -> set[Path]:
    return {p.relative_to(folder) for p in folder.rglob("*") if p.is_file()}


@pytest.mark.ros
def test_colcon_identifies_ament_python(workspace: Any) -> None:
    # colcon quietly builds a package whose package.xml catkin_pkg rejects as plain Python; ros2 run then fails.
    line = rf"^{PACKAGE}\s+src/{PACKAGE}\s+\(ros\.ament_python\)\s*$"
    assert re.search(line, workspace.colcon_list, re.MULTILINE), f"colcon list says:\n{workspace.colcon_list}"


@pytest.mark.ros
def test_installed_ament_index_marker_and_package_xml(workspace: Any) -> None:
    assert (workspace.prefix / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE).is_file()
    installed = workspace.prefix / "share" / PACKAGE / "package.xml"
    assert installed.read_bytes() == (REPO / "package.xml").read_bytes()


@pytest.mark.ros
@pytest.mark.parametrize("folder", ["config", "bags"])
def test_share_folder_installed_with_every_file(workspace: Any, folder: str) -> None:
    installed = workspace.prefix / "share" / PACKAGE / folder
    assert installed.is_dir(), f"{folder}/ is not installed to share/{PACKAGE}/"
    assert _files_under(installed) == _files_under(workspace.src / folder)


@pytest.mark.ros
def test_installed_config_has_occupant_yaml(workspace: Any) -> None:
    assert sorted((workspace.prefix / "share" / PACKAGE / "config").glob("*.yaml")), "no config/*.yaml installed"


@pytest.mark.ros
def test_installed_bags_keep_recording_folders(workspace: Any) -> None:
    assert (workspace.prefix / "share" / PACKAGE / BAG_PROBE).is_file()
    assert (workspace.prefix / "share" / PACKAGE / "bags" / "README.md").is_file()


@pytest.mark.ros
def test_executable_installed_to_lib_package(workspace: Any, console_script: str) -> None:
    exe = workspace.prefix / "lib" / PACKAGE / console_script
    assert exe.is_file(), f"{exe} missing: ros2 run looks in lib/{PACKAGE}/"
    assert os.access(exe, os.X_OK)


@pytest.mark.ros
def test_sourced_workspace_imports_installed_copy(workspace: Any) -> None:
    # The installed package, not the editable checkout in the venv, is what the sourced workspace runs.
    probe = f"import {PACKAGE}; print({PACKAGE}.__file__)"
    proc = workspace.check(workspace.sourced(f"{shlex.quote(sys.executable)} -c {shlex.quote(probe)}"))
    module_file = Path(proc.stdout.strip().splitlines()[-1])
    assert module_file.is_relative_to(workspace.prefix), f"{PACKAGE} imported from {module_file}"
    assert (module_file.parent / "py.typed").is_file()
    for folder in ("htmlpage/assets", "htmlpage/vendor"):  # package data the HTML pages inline
        assert _files_under(module_file.parent / folder) == _files_under(workspace.src / PACKAGE / folder), folder


@pytest.mark.ros
def test_ros2_pkg_finds_package_and_executables(workspace: Any, ros2: str, setup_metadata: Any) -> None:
    prefix = workspace.check(workspace.sourced(f"{shlex.quote(ros2)} pkg prefix {PACKAGE}"))
    assert Path(prefix.stdout.strip()) == workspace.prefix
    listed = workspace.check(workspace.sourced(f"{shlex.quote(ros2)} pkg executables {PACKAGE}"))
    found = {line.split()[1] for line in listed.stdout.splitlines() if line.startswith(f"{PACKAGE} ")}
    assert found == set(setup_metadata.console_scripts)


@pytest.mark.ros
def test_ros2_run_help(workspace: Any, ros2: str, console_script: str) -> None:
    proc = workspace.check(workspace.sourced(f"{shlex.quote(ros2)} run {PACKAGE} {shlex.quote(console_script)} --help"))
    assert _has_usage_line(proc.stdout, console_script), f"no usage line naming {console_script}:\n{proc.stdout}"
