"""Vectorised CDR encoding equals rosbags' serializer byte for byte, for every type the bag tools write."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from seated_occupant.codec import cdr
from seated_occupant.errors import ParameterError

TYPES = ["sensor_msgs/msg/Imu", "geometry_msgs/msg/Vector3Stamped", "geometry_msgs/msg/AccelStamped",
         "geometry_msgs/msg/TwistStamped", "geometry_msgs/msg/PointStamped",
         "geometry_msgs/msg/AccelWithCovarianceStamped"]


def _rosbags_message(store: Any, typename: str, prefix: str, values: dict, k: int, frame: str) -> Any:
    _, fields = store.fielddefs[typename]
    args = {}
    for name, (node, detail) in fields:
        path = prefix + name
        if node == 1:
            args[name] = frame if detail[0] == "string" else values[path][k].item()
        elif node == 2:
            args[name] = _rosbags_message(store, detail, path + ".", values, k, frame)
        else:
            args[name] = np.array([values[f"{path}.{i}"][k] for i in range(detail[1])], dtype=np.float64)
    return store.types[typename](**args)


@pytest.mark.parametrize("typename", TYPES)
@pytest.mark.parametrize("frame", ["", "a", "imu", "imu_link", "base_link_long_name"])
def test_bytes_equal_rosbags_serializer(typename: str, frame: str) -> None:
    store = cdr.typestore()
    layout = cdr.fixed_layout(typename, {"header.frame_id": frame}, store=store)
    rng = np.random.default_rng(len(frame))
    n = 4
    values = {}
    for path, slot in layout.slots.items():
        if slot.dtype == "<f8":
            values[path] = rng.normal(size=n) * 10.0 ** rng.integers(-6, 6)
        elif path.endswith("nanosec"):
            values[path] = rng.integers(0, 10**9, n).astype(np.uint32)
        else:
            values[path] = rng.integers(-(2**31), 2**31 - 1, n).astype(np.int32)
    encoded = cdr.encode(layout, n, values)
    for k in range(n):
        expected = bytes(store.serialize_cdr(_rosbags_message(store, typename, "", values, k, frame), typename))
        assert encoded[k].tobytes() == expected
    decoded = cdr.decode(layout, encoded, list(values))
    for path, column in values.items():
        np.testing.assert_array_equal(decoded[path], column)


def test_stamps_split_into_sec_and_nanosec() -> None:
    layout = cdr.fixed_layout("geometry_msgs/msg/Vector3Stamped", {"header.frame_id": "x"})
    stamps = np.array([0, 1, 999_999_999, 1_767_225_600_123_456_789], np.int64)
    encoded = cdr.encode(layout, 4, {"header.stamp": stamps})
    np.testing.assert_array_equal(cdr.stamps_ns(layout, encoded), stamps)


def test_refusals_name_the_type_and_field() -> None:
    with pytest.raises(ParameterError, match="sequence"):
        cdr.fixed_layout("sensor_msgs/msg/JointState")
    with pytest.raises(ParameterError, match="not a ROS 2 Jazzy type"):
        cdr.fixed_layout("my_msgs/msg/Nope")
    layout = cdr.fixed_layout("sensor_msgs/msg/Imu")
    with pytest.raises(ParameterError, match="no numeric field 'linear_acceleration.w'"):
        cdr.encode(layout, 1, {"linear_acceleration.w": 1.0})
    with pytest.raises(ParameterError, match="3 values for 2 messages"):
        cdr.encode(layout, 2, {"linear_acceleration.z": np.zeros(3)})


@pytest.mark.parametrize("typename", ["sensor_msgs/msg/Imu", "geometry_msgs/msg/AccelStamped",
                                      "geometry_msgs/msg/AccelWithCovarianceStamped"])
@pytest.mark.parametrize("frame", ["", "imu_link", "base_link_long_name"])
def test_one_message_packer_gives_the_columnar_bytes(typename: str, frame: str) -> None:
    layout = cdr.fixed_layout(typename, {"header.frame_id": frame})
    rng = np.random.default_rng(len(frame))
    pack = cdr.packer(layout)
    assert set(pack.fields) == {p for p, s in layout.slots.items() if s.dtype == "<f8"}
    stamps = np.array([0, 999_999_999, 1_767_225_600_123_456_789], np.int64)
    values = rng.normal(size=(3, len(pack.fields)))
    columns = {"header.stamp": stamps, **{path: values[:, k] for k, path in enumerate(pack.fields)}}
    encoded = cdr.encode(layout, 3, columns)
    for k in range(3):
        assert pack.pack(int(stamps[k]), values[k].tolist()) == encoded[k].tobytes()
    # Fields in another order pack the same message.
    reverse = cdr.packer(layout, pack.fields[::-1])
    assert reverse.pack(int(stamps[2]), values[2, ::-1].tolist()) == encoded[2].tobytes()
    with pytest.raises(ParameterError, match="header.stamp.sec: a <i4 field"):
        cdr.packer(layout, ["header.stamp.sec"])
