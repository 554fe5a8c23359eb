"""Fixtures of the command tests: small IMU bags written directly (no make_bag run); the in-process runner of
the comfort command (comfort_run.py) is importable by name."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)

T0 = 1_767_225_600_000_000_000

ImuBag = Callable[..., Path]


def _imu_bag(path: Path, n: int, z: float | np.ndarray, *, rate_hz: float = 500.0, speed: bool = True) -> Path:
    """An IMU topic of ``n`` samples (z specific force, m/s^2) and, with ``speed``, a speed topic beside it, as a
    logger would record them; 16 KiB chunks, so that even a short bag has several."""
    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    stamps = T0 + np.arange(max(n, 10), dtype=np.int64) * int(1e9 / rate_hz)
    with BagWriter(path, chunk_size=16 * 1024) as writer:
        writer.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu"))
        if speed:
            writer.add_topic(TopicSpec("/speed", "geometry_msgs/msg/Vector3Stamped"))
        if n:
            writer.write_columns("/imu", stamps[:n], {"linear_acceleration.z": z, "orientation.w": 1.0},
                                 strings={"header.frame_id": "imu"})
        if speed:
            writer.write_columns("/speed", stamps, {"vector.x": 20.0}, strings={"header.frame_id": "base"})
    return path


@pytest.fixture(scope="session")
def imu_bag() -> ImuBag:
    """``imu_bag(path, n, z, rate_hz=500, speed=True)`` writes a small IMU bag and returns its path."""
    return _imu_bag
