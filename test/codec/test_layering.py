"""The codec layer stays below the others: it imports only its own modules and the base modules of the
package (no io/, live/, offline/ or ros/; by the import statements), and using it loads no rclpy, no
message package and none of those layers (checked in a fresh interpreter)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import seated_occupant.codec

PACKAGE = Path(seated_occupant.codec.__file__).parent
ALLOWED = ("seated_occupant.codec", "seated_occupant.errors", "seated_occupant._checks", "seated_occupant.limits")
THIRD_PARTY = {"numpy", "rosbags", "mcap"}


def _imports(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
        elif isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
    return names


def test_codec_imports_only_itself_the_base_modules_numpy_rosbags_and_mcap() -> None:
    modules = sorted(PACKAGE.glob("*.py"))
    assert {"cdr.py", "acceleration.py", "mcap_records.py"} <= {m.name for m in modules}
    for module in modules:
        for name in _imports(module):
            if name.startswith("seated_occupant"):
                assert name.startswith(ALLOWED), f"{module.name} imports {name}"
            else:
                top = name.split(".")[0]
                assert top in THIRD_PARTY or top in sys.stdlib_module_names, f"{module.name} imports {name}"


def test_using_the_codec_loads_no_ros_io_or_pipeline_module() -> None:
    code = ("import sys\n"
            "from seated_occupant.codec import acceleration, cdr, mcap_records\n"
            "decoder = acceleration.AccelerationDecoder('sensor_msgs/msg/Imu')\n"
            "layout = cdr.fixed_layout('geometry_msgs/msg/AccelStamped', {'header.frame_id': 'seat'})\n"
            "rows = cdr.encode(layout, 2, {'header.stamp': [1, 2], 'accel.linear.z': [9.8, 9.9]})\n"
            "mcap_records.message_records(1, [0, 1], [1, 2], rows)\n"
            "layers = tuple(f'seated_occupant.{n}' for n in ('io', 'live', 'offline', 'ros'))\n"
            "roots = ('rclpy', 'sensor_msgs', 'geometry_msgs', 'std_msgs', 'rosidl_runtime_py', 'numba')\n"
            "print(sorted(m for m in sys.modules if m.startswith(layers) or m.split('.')[0] in roots))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
