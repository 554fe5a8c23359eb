"""The model and the signal processing import no ROS (usable from a notebook without ROS installed)."""

from __future__ import annotations

import subprocess
import sys

MODULES = ["seated_occupant.occupant.stepper", "seated_occupant.occupant.reference", "seated_occupant.comfort",
           "seated_occupant.analysis.report", "seated_occupant.analysis.stepped_sine",
           "seated_occupant.cli.model_report", "seated_occupant.cli.comfort", "seated_occupant.cli.analyze",
           "seated_occupant.cli.analyze_runs", "seated_occupant.analysis.sweep", "seated_occupant.analysis.identify",
           "seated_occupant.io.bag_sth", "seated_occupant.analysis.figures"]


def test_library_imports_no_ros_module() -> None:
    code = ("import sys\n" + "".join(f"import {m}\n" for m in MODULES)
            + "from seated_occupant.occupant.parameters import default_occupant_file\ndefault_occupant_file()\n"
            + "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
              "('rclpy', 'ament_index_python', 'rosidl_runtime_py', 'std_msgs', 'sensor_msgs'))\n"
            + "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
