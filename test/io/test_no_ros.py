"""The bag I/O library and the make_bag / bag_info commands import no ROS module."""

from __future__ import annotations

import subprocess
import sys

MODULES = ["seated_occupant.io.cdr", "seated_occupant.io.mcap_format", "seated_occupant.io.bag_metadata",
           "seated_occupant.io.bag_writer", "seated_occupant.io.bag_reader", "seated_occupant.io.signals",
           "seated_occupant.io.roads", "seated_occupant.io.synthetic_bag", "seated_occupant.cli.make_bag",
           "seated_occupant.cli.bag_info"]


def test_bag_modules_import_no_ros() -> None:
    code = ("import sys\n" + "".join(f"import {m}\n" for m in MODULES)
            + "from seated_occupant.io.bag_writer import BagWriter\n"
            + "from seated_occupant.io import cdr\ncdr.fixed_layout('sensor_msgs/msg/Imu')\n"
            + "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
              "('rclpy', 'ament_index_python', 'rosidl_runtime_py', 'std_msgs', 'sensor_msgs', 'rosbag2_py'))\n"
            + "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
