"""Everything outside ``seated_occupant.ros`` imports no ROS module: the model, the signal processing, the
live pipeline, the bag tools and every command's module load in a plain venv without ROS installed."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import seated_occupant

ROS_PACKAGES = ("rclpy", "ament_index_python", "rosidl_runtime_py", "std_msgs", "sensor_msgs", "geometry_msgs",
                "rosbag2_py", "builtin_interfaces", "rosgraph_msgs")


def _modules() -> list[str]:
    found = [info.name for info in pkgutil.walk_packages(seated_occupant.__path__, "seated_occupant.")]
    return sorted(name for name in found if not name.startswith("seated_occupant.ros"))


def test_the_module_list_covers_the_layers() -> None:
    names = _modules()
    for expected in ("seated_occupant.live.pipeline", "seated_occupant.io.bag_writer",
                     "seated_occupant.cli.process", "seated_occupant.cli.occupant_node", "seated_occupant.cli.replay",
                     "seated_occupant.occupant.stepper", "seated_occupant.synthetic.bag",
                     "seated_occupant.codec.acceleration"):
        assert expected in names


def test_no_module_outside_ros_imports_ros() -> None:
    code = ("import importlib, sys\n"
            f"for name in {_modules()!r}:\n"
            "    importlib.import_module(name)\n"
            "from seated_occupant.occupant.parameters import default_occupant_file\ndefault_occupant_file()\n"
            f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {ROS_PACKAGES!r})\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300)
    assert out.stdout.strip() == ""
