"""The one input decoder against rosbags' reference deserializer: stamps and acceleration of every type of
the acceleration table, one message at a time (the node's path) and many at once (the bag reader's), at
frame_id lengths that end on every alignment; bytes that hold no message are refused with the reason."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.codec import cdr
from seated_occupant.codec.acceleration import ACCELERATION_FIELDS, AccelerationDecoder
from seated_occupant.errors import ParameterError

STORE = cdr.typestore()


def _message(msgtype: str, frame_id: str, stamp_ns: int, xyz: tuple[float, float, float]) -> bytes:
    """One message serialized by rosbags, every other number non-zero (so a wrong offset shows)."""
    t = STORE.types
    header = t["std_msgs/msg/Header"](t["builtin_interfaces/msg/Time"](*divmod(stamp_ns, 1_000_000_000)), frame_id)
    vector = t["geometry_msgs/msg/Vector3"](*xyz)
    other = t["geometry_msgs/msg/Vector3"](-1.5, -2.5, -3.5)
    cov = np.full(9, 7.25)
    if msgtype == "sensor_msgs/msg/Imu":
        msg = t[msgtype](header, t["geometry_msgs/msg/Quaternion"](0.1, 0.2, 0.3, 0.9), cov, other, cov, vector, cov)
    else:
        accel = t["geometry_msgs/msg/Accel"](vector, other)
        if msgtype == "geometry_msgs/msg/AccelWithCovarianceStamped":
            accel = t["geometry_msgs/msg/AccelWithCovariance"](accel, np.full(36, 7.25))
        msg = t[msgtype](header, accel)
    return bytes(STORE.serialize_cdr(msg, msgtype))


@pytest.mark.parametrize("msgtype", list(ACCELERATION_FIELDS))
@pytest.mark.parametrize("frame_id", ["", "a", "imu", "imu_link", "seat_rail_front_", "x" * 37])
def test_one_message_is_what_rosbags_reads(msgtype: str, frame_id: str) -> None:
    raw = _message(msgtype, frame_id, 1_700_000_123_456_789_012, (0.25, -9.81, 3.0e-5))
    assert AccelerationDecoder(msgtype)(raw) == (1_700_000_123_456_789_012, 0.25, -9.81, 3.0e-5)


@pytest.mark.parametrize("msgtype", list(ACCELERATION_FIELDS))
def test_many_messages_are_what_rosbags_reads(msgtype: str) -> None:
    decoder = AccelerationDecoder(msgtype)
    frames = ["", "imu", "imu_link", "imu", ""]
    raws = [_message(msgtype, f, 10**9 * k + k, (k + 0.5, -k, 2.0 * k)) for k, f in enumerate(frames)]
    sizes = np.array([len(r) for r in raws])
    heads = np.zeros((len(raws), cdr.FRAME_ID_AT), np.uint8)
    for k, raw in enumerate(raws):
        heads[k] = np.frombuffer(raw[: cdr.FRAME_ID_AT], np.uint8)
    keys = decoder.group_keys(heads, sizes)
    assert keys.tolist() == [decoder.group_key(r) for r in raws]
    assert len(set(keys.tolist())) == 3 and min(keys.tolist()) >= 0
    for key in set(keys.tolist()):
        rows = [k for k in range(len(raws)) if keys[k] == key]
        block = np.frombuffer(b"".join(raws[k] for k in rows), np.uint8).reshape(len(rows), -1)
        decoded = decoder.decode_rows(key, block)
        assert decoded is not None
        stamps, values = decoded
        for i, k in enumerate(rows):
            reference = STORE.deserialize_cdr(raws[k], msgtype)
            vector = reference
            for part in ACCELERATION_FIELDS[msgtype].split("."):
                vector = getattr(vector, part)
            assert stamps[i] == reference.header.stamp.sec * 1_000_000_000 + reference.header.stamp.nanosec
            assert values[i].tolist() == [vector.x, vector.y, vector.z]
            assert decoder(raws[k]) == (stamps[i], *values[i].tolist())


def test_bytes_that_hold_no_message_are_refused_with_the_reason() -> None:
    decoder = AccelerationDecoder("geometry_msgs/msg/AccelStamped")
    raw = _message("geometry_msgs/msg/AccelStamped", "imu", 5, (1.0, 2.0, 3.0))
    assert decoder(raw[:10]) is None
    assert decoder.error == "10 bytes hold no header"
    assert decoder(raw[:-1]) is None
    assert "leaves less than the message's fixed fields" in decoder.error
    no_nul = bytearray(raw)
    no_nul[cdr.FRAME_ID_AT + 3] = ord("x")
    assert decoder(bytes(no_nul)) is None
    assert "does not end on the string's NUL" in decoder.error
    big_endian = b"\x00\x00" + raw[2:]
    assert decoder(big_endian) is None
    assert "not little-endian CDR" in decoder.error
    heads = np.frombuffer(big_endian[: cdr.FRAME_ID_AT], np.uint8).reshape(1, -1)
    assert decoder.group_keys(heads, np.array([len(raw)])).tolist() == [-1] == [decoder.group_key(big_endian)]


def test_a_type_outside_the_table_is_refused_naming_the_supported_ones() -> None:
    with pytest.raises(ParameterError, match=r"geometry_msgs/msg/Vector3Stamped.*sensor_msgs/msg/Imu"):
        AccelerationDecoder("geometry_msgs/msg/Vector3Stamped")


def test_the_header_offsets_are_where_rosbags_puts_the_fields() -> None:
    layout = cdr.fixed_layout("sensor_msgs/msg/Imu", {"header.frame_id": "imu"})
    assert layout.template[: cdr.PAYLOAD_AT] == cdr.ENCAPSULATION_CDR_LE
    assert layout.field("header.stamp.sec").offset == cdr.STAMP_AT
    assert layout.field("header.stamp.nanosec").offset == cdr.STAMP_AT + 4
    raw = _message("sensor_msgs/msg/Imu", "imu", 3 * 10**9 + 4, (0.0, 0.0, 0.0))
    assert cdr.HEADER_START.unpack_from(raw, cdr.STAMP_AT) == (3, 4, len("imu") + 1)
    assert raw[cdr.FRAME_ID_AT : cdr.FRAME_ID_AT + 4] == b"imu\x00"
    assert cdr.header_stamp_ns(raw) == 3 * 10**9 + 4


@pytest.mark.parametrize("msgtype", list(ACCELERATION_FIELDS))
@pytest.mark.parametrize("frame_id", ["", "imu", "seat_rail_front_", "x" * 37])
def test_the_angular_vector_is_what_rosbags_reads_one_by_one_and_in_rows(msgtype: str, frame_id: str) -> None:
    # The other Vector3 of _message is the angular one: Imu angular_velocity, Accel* accel.angular.
    decoder = AccelerationDecoder(msgtype, angular=True)
    raw = _message(msgtype, frame_id, 1_700_000_123_456_789_012, (0.25, -9.81, 3.0e-5))
    assert decoder.with_angular(raw) == (1_700_000_123_456_789_012, 0.25, -9.81, 3.0e-5, -1.5, -2.5, -3.5)
    assert decoder(raw) == (1_700_000_123_456_789_012, 0.25, -9.81, 3.0e-5)
    decoded = decoder.decode_rows(decoder.group_key(raw), np.frombuffer(raw * 2, np.uint8).reshape(2, -1))
    assert decoded is not None
    assert decoded[1].tolist() == [[0.25, -9.81, 3.0e-5, -1.5, -2.5, -3.5]] * 2
    assert AccelerationDecoder(msgtype)(raw) == (1_700_000_123_456_789_012, 0.25, -9.81, 3.0e-5)
