"""Seat-to-head transmissibility from a bag: a tiny rosbag2 written here with rosbags, read back."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rosbags")

from typing import TYPE_CHECKING

from seated_occupant.analysis.bag_sth import bag_transmissibility
from seated_occupant.errors import InputSignalError, RecordFormatError

if TYPE_CHECKING:
    from pathlib import Path

RATE_HZ = 200.0


def _write_bag(path: Path, topics: dict[str, tuple[str, np.ndarray, np.ndarray]], *, msgtype: str) -> Path:
    """Write a version-9 MCAP bag with one message type on each topic: (frame, stamps, z)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Vector3 = store.types["geometry_msgs/msg/Vector3"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, (frame, stamps, values) in topics.items():
            connection = writer.add_connection(topic, msgtype, typestore=store)
            for t, z in zip(stamps, values, strict=True):
                sec = int(math.floor(t))
                header = Header(stamp=Time(sec=sec, nanosec=int(round((t - sec) * 1e9))), frame_id=frame)
                if msgtype == "sensor_msgs/msg/Imu":
                    Quaternion = store.types["geometry_msgs/msg/Quaternion"]
                    zero = np.zeros(9)
                    message = store.types[msgtype](
                        header=header, orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=zero,
                        angular_velocity=Vector3(x=0.0, y=0.0, z=0.0), angular_velocity_covariance=zero,
                        linear_acceleration=Vector3(x=0.0, y=0.0, z=float(z)), linear_acceleration_covariance=zero)
                elif msgtype == "geometry_msgs/msg/Vector3Stamped":
                    message = store.types[msgtype](header=header, vector=Vector3(x=0.0, y=0.0, z=float(z)))
                else:
                    Accel = store.types["geometry_msgs/msg/Accel"]
                    message = store.types[msgtype](header=header, accel=Accel(
                        linear=Vector3(x=0.0, y=0.0, z=float(z)), angular=Vector3(x=0.0, y=0.0, z=0.0)))
                stamp_ns = int(round(t * 1e9))
                writer.write(connection, stamp_ns, store.serialize_cdr(message, msgtype))
    return path


def _signals(duration_s: float = 64.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Broadband floor acceleration and a head signal that is the floor through a known 1-DOF filter."""
    import scipy.signal

    rng = np.random.default_rng(3)
    t = 100.0 + np.arange(int(duration_s * RATE_HZ)) / RATE_HZ
    floor = rng.standard_normal(t.size)
    wn, zeta = 2 * math.pi * 4.2, 0.2
    system = scipy.signal.lti([2 * zeta * wn, wn ** 2], [1, 2 * zeta * wn, wn ** 2])
    _, head, _ = scipy.signal.lsim(system, floor, t - t[0])
    return t, floor + 9.80665, head + 9.80665


def _expected(f: np.ndarray) -> np.ndarray:
    wn, zeta = 2 * math.pi * 4.2, 0.2
    s = 2j * math.pi * f
    return np.abs((2 * zeta * wn * s + wn ** 2) / (s ** 2 + 2 * zeta * wn * s + wn ** 2))


@pytest.mark.parametrize("msgtype", ["sensor_msgs/msg/Imu", "geometry_msgs/msg/AccelStamped",
                                     "geometry_msgs/msg/Vector3Stamped"])
def test_h1_from_a_bag_matches_the_known_filter(tmp_path: Path, msgtype: str) -> None:
    t, floor, head = _signals()
    bag = _write_bag(tmp_path / "bag", {"seat_floor/accel": ("seat_rail", t, floor),
                                        "head/accel": ("head", t, head)}, msgtype=msgtype)
    curve = bag_transmissibility(bag, floor_topic="seat_floor/accel", head_topic="head/accel",
                                 band_hz=(0.5, 15.0))
    assert curve.frequencies_hz.size > 30
    # Welch H1 of a 1-DOF filter at 0.25 Hz resolution: a few % near the resonance (comfort module docs).
    assert np.allclose(curve.magnitude, _expected(curve.frequencies_hz), rtol=0.08)


def test_missing_topic_names_what_the_bag_has(tmp_path: Path) -> None:
    t, floor, head = _signals(8.0)
    bag = _write_bag(tmp_path / "bag", {"floor": ("rail", t, floor)}, msgtype="geometry_msgs/msg/AccelStamped")
    with pytest.raises(RecordFormatError, match=r"no topic 'head'; topics present: floor \(geometry_msgs/msg/"
                                                r"AccelStamped, 1600 messages\)"):
        bag_transmissibility(bag, floor_topic="floor", head_topic="head")


@pytest.mark.parametrize(("topic", "frame"), [("seat_pad/accel", "rail"), ("floor", "cushion_top")])
def test_seat_pad_measurement_is_refused_with_the_reason(tmp_path: Path, topic: str, frame: str) -> None:
    t, floor, head = _signals(8.0)
    bag = _write_bag(tmp_path / "bag", {topic: (frame, t, floor), "head": ("head", t, head)},
                     msgtype="geometry_msgs/msg/AccelStamped")
    with pytest.raises(InputSignalError, match="seat floor under the cushion"):
        bag_transmissibility(bag, floor_topic=topic, head_topic="head")


def test_not_a_bag(tmp_path: Path) -> None:
    with pytest.raises(RecordFormatError, match=r"not a rosbag2 bag \(no metadata.yaml"):
        bag_transmissibility(tmp_path, floor_topic="a", head_topic="b")
