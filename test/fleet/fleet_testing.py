"""Test support for the fleet: recordings made with the package's make_bag, and test processors.

``process`` below IS the process pipeline (seated_occupant.fleet.adapter.process_recording) with two test
hooks around it: the environment variable FLEET_TEST_DELAY_S slows each recording down (to stop a run
midway), and a recording whose name contains "crash" kills the worker process handling it (Dask's
KilledWorker path). Workers import this module by name (``fleet_testing:process``), so its folder is put on
sys.path and PYTHONPATH by the test conftest.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path
from typing import Any

PROCESSOR = "fleet_testing:process"
DELAY_ENV = "FLEET_TEST_DELAY_S"  # seconds each recording takes longer


def make_road_bag(folder: Path, *, duration_s: float, road_class: str, speed_mps: float, seed: int,
                  rate_hz: float = 100.0) -> Path:
    """An ISO 8608 road bag written by the package's make_bag (IMU with gravity, ground truth, speed)."""
    from seated_occupant.cli import make_bag

    code = make_bag.main([str(folder), "--signal", "road", "--class", road_class, "--speed", f"{speed_mps:g}",
                          "--duration", f"{duration_s:g}", "--rate", f"{rate_hz:g}", "--seed", str(seed), "--quiet"])
    if code != 0:
        raise RuntimeError(f"make_bag {folder} exited {code}")
    return folder


def make_bag_without_acceleration(folder: Path) -> Path:
    """A valid rosbag2 MCAP bag whose only topic is text: no acceleration topic to process."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    string_type = store.types["std_msgs/msg/String"]
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/driver/notes", "std_msgs/msg/String", typestore=store)
        for i in range(20):
            writer.write(connection, 1_700_000_000_000_000_000 + i * 10**8,
                         store.serialize_cdr(string_type(data=f"note {i}"), "std_msgs/msg/String"))
    return folder


def process(path: str, *, options: Any, occupant_file: str, report_dir: str | None) -> Any:
    """The process pipeline, with the test hooks of the module docstring."""
    from seated_occupant.fleet.adapter import process_recording

    if "crash" in Path(path).name:
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(float(os.environ.get(DELAY_ENV, "0")))
    return process_recording(path, options=options, occupant_file=occupant_file, report_dir=report_dir)
