"""The node's wire path: serialized outputs and raw input against rclpy's own serializer, and the burst path
(a queued backlog through ``push_columns``) against one sample at a time, message for message.

rclpy's ``serialize_message`` / ``deserialize_message`` are the reference; messages are compared after
deserialising (rclpy leaves alignment padding uninitialised, so the padding bytes of two correct
serialisations may differ), and rosbags (strict about the length, as when a bag of the outputs is read)
must read every one.
"""

from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from geometry_msgs.msg import AccelStamped  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from seated_occupant.codec.cdr import typestore  # noqa: E402
from seated_occupant.live.emission_cdr import EmissionEncoder  # noqa: E402
from seated_occupant.live.parameters import LiveSettings  # noqa: E402
from seated_occupant.live.pipeline import LivePipeline  # noqa: E402
from seated_occupant.ros.messages import message_class, to_message  # noqa: E402
from seated_occupant.ros.node import BURST_MAX, BURST_MIN, OccupantNode  # noqa: E402
from seated_occupant.ros.wire import InputDecoder, WireEncoder  # noqa: E402

G = 9.80665
T0_NS = 1_700_000_000_000_000_000
FASTEST = {"metrics_period_s": 0.01, "marker_period_s": 0.01, "sth_update_s": 0.1}


def _floor_input(n: int, rate: float = 2000.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / rate
    accel = np.column_stack([0.3 * np.sin(2 * math.pi * 1.5 * t), np.zeros(n), G + np.sin(2 * math.pi * 4.0 * t)])
    return T0_NS + (np.arange(n) * round(1e9 / rate)).astype(np.int64), accel


def _reference(emission: Any) -> Any:
    """What a subscriber gets from rclpy's serialisation of the message."""
    msg = to_message(emission)
    return deserialize_message(serialize_message(msg), type(msg))


@pytest.mark.parametrize("frame_id", ["seat_floor", "a", "abcdefg", "abcdefgh", "driver/seat_floor_link"])
def test_serialized_outputs_deserialize_to_the_rclpy_messages(frame_id: str) -> None:
    stamps, accel = _floor_input(3000)  # 1.5 s: the metrics start after 1 s
    settings = LiveSettings(frame_id=frame_id).replace(**FASTEST)
    out = LivePipeline(settings).push_columns(stamps, accel)
    encoder = WireEncoder()
    store = typestore()
    kinds: set[str] = set()
    for emission in out.expand().emissions:
        data = encoder.emission(emission)
        if data is None:  # the variable-size arrays go through rclpy
            assert emission.topic.ros_type == "std_msgs/msg/Float64MultiArray"
            continue
        kinds.add(emission.topic.ros_type)
        got = deserialize_message(data, message_class(emission.topic.ros_type))
        assert got == _reference(emission), emission.topic.name
        store.deserialize_cdr(data, emission.topic.ros_type)  # strict about the length (a recorded bag)
    assert kinds == {"sensor_msgs/msg/JointState", "geometry_msgs/msg/AccelStamped",
                     "geometry_msgs/msg/Vector3Stamped", "visualization_msgs/msg/MarkerArray"}
    for block in out.blocks:
        kind = message_class(block.topic.ros_type)
        assert [deserialize_message(d, kind) for d in encoder.block(block)] == [
            _reference(e) for e in block.emissions()]


@pytest.mark.parametrize("frame_id", ["seat_floor", "abcdefgh"])
def test_the_node_publishes_the_bytes_the_offline_encoder_writes(frame_id: str) -> None:
    """Live == offline: the node's bytes of each emission are the bag bytes of ``process`` (EmissionEncoder's
    columnar batches) and rosbags' serialisation of it, exactly, padding included."""
    stamps, accel = _floor_input(3000)
    out = LivePipeline(LiveSettings(frame_id=frame_id).replace(**FASTEST)).push_columns(stamps, accel)
    node, offline = WireEncoder(), EmissionEncoder("/")
    emissions = list(out.expand().emissions)
    batch = offline.encode(emissions)
    rows: dict[str, int] = {}
    packed = 0
    for emission in emissions:
        topic = offline.topic_name(emission.topic.name)
        row = rows[topic] = rows.get(topic, -1) + 1
        data = node.emission(emission)
        if data is None:
            continue
        packed += 1
        assert data == bytes(batch[topic][1][row]) == offline.serialize(emission), topic
    assert packed > 0.9 * len(emissions)
    for topic, (_, payloads) in offline.encode_blocks(out.blocks).items():
        block = next(b for b in out.blocks if offline.topic_name(b.topic.name) == topic)
        assert node.block(block) == [bytes(p) for p in payloads], topic


@pytest.mark.parametrize("frame_id", ["", "i", "imu_link", "x" * 23])
def test_input_decoder_reads_stamp_and_linear_acceleration(frame_id: str) -> None:
    imu = Imu()
    imu.header.frame_id = frame_id
    imu.header.stamp.sec, imu.header.stamp.nanosec = 1_700_000_123, 456_789_012
    imu.orientation.w = 0.5
    imu.orientation_covariance[0] = -1.0
    imu.angular_velocity.y = 3.0
    imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = 0.25, -1.5, 9.81
    imu.linear_acceleration_covariance[8] = 7.0
    expected = (1_700_000_123_456_789_012, 0.25, -1.5, 9.81)
    raw = serialize_message(imu)
    decode = InputDecoder(Imu)
    assert decode(raw) == expected
    assert decode._slow(raw) == expected  # the fallback for other encodings reads the same fields
    accel = AccelStamped()
    accel.header = imu.header
    accel.accel.linear = imu.linear_acceleration
    accel.accel.angular.z = 2.0
    assert InputDecoder(AccelStamped)(serialize_message(accel)) == expected


def _malformed(raw: bytes) -> dict[str, bytes]:
    """Every way a serialized Imu ``raw`` (frame_id 'imu_link') can arrive broken, by name."""
    def patched(offset: int, fmt: str, *values: int) -> bytes:
        out = bytearray(raw)
        struct.pack_into(fmt, out, offset, *values)
        return bytes(out)

    return {"empty": b"", "short": raw[:3], "header only": raw[:16], "cut in the payload": raw[:100],
            "cut before the end": raw[:-8], "length 0xF0000000": patched(12, "<I", 0xF0000000),
            "length past the end": patched(12, "<I", len(raw)), "length 0": patched(12, "<I", 0),
            "no terminating NUL": patched(16 + 8, "<B", ord("x")), "big-endian header": b"\x00\x00" + raw[2:],
            "unknown encapsulation": b"\x7f\x7f" + raw[2:], "garbage": bytes(range(256)) * 2}


def test_malformed_input_is_undecodable_never_an_exception() -> None:
    imu = Imu()
    imu.header.frame_id = "imu_link"
    imu.header.stamp.sec = 1_700_000_000
    imu.linear_acceleration.z = 9.81
    raw = bytes(serialize_message(imu))
    decode = InputDecoder(Imu)
    for name, data in _malformed(raw).items():
        got = decode(data)
        assert got is None or got == (1_700_000_000_000_000_000, 0.0, 0.0, 9.81), name
        if got is None:
            assert decode.error, name
    assert decode(_malformed(raw)["length 0xF0000000"]) is None and "length 4026531840" in decode.error
    # A conforming publisher in another encoding (big endian, by rosbags' serializer) is read right.
    store = typestore()
    big = store.serialize_cdr(store.deserialize_cdr(raw, "sensor_msgs/msg/Imu"), "sensor_msgs/msg/Imu",
                              little_endian=False)
    assert decode(bytes(big)) == (1_700_000_000_000_000_000, 0.0, 0.0, 9.81)
    assert InputDecoder(AccelStamped)(raw[:20]) is None


def _captured_node(context: Any, sensor_location: str) -> tuple[OccupantNode, list[tuple[str, Any]]]:
    """A node whose publishers record what they publish (deserialised) and see one subscriber each."""
    # 0.5 s Welch segments, so that the STH is out within the test's 4 s.
    overrides = [Parameter(k, value=v) for k, v in {**FASTEST, "sth_resolution_hz": 2.0}.items()]
    overrides.append(Parameter("sensor_location", value=sensor_location))
    node = OccupantNode(context=context, parameter_overrides=overrides)
    sent: list[tuple[str, Any]] = []
    for publisher in node.publishers:
        if publisher.topic_name == "/diagnostics":
            continue

        def publish(msg: Any, _name: str = publisher.topic_name, _type: Any = publisher.msg_type) -> None:
            sent.append((_name, deserialize_message(msg, _type) if isinstance(msg, bytes) else
                         deserialize_message(serialize_message(msg), _type)))
        publisher.publish = publish  # type: ignore[method-assign]
        publisher.get_subscription_count = lambda: 1  # type: ignore[method-assign]
    return node, sent


@pytest.mark.parametrize("sensor_location", ["seat_floor", "seat_surface"])
def test_a_queued_burst_publishes_what_one_sample_at_a_time_does(ros: Any, sensor_location: str) -> None:
    stamps, accel = _floor_input(8000)  # 4 s: metrics after 1 s, the STH once its window holds enough
    samples = [(int(s), float(a[0]), float(a[1]), float(a[2])) for s, a in zip(stamps, accel, strict=True)]
    one, one_sent = _captured_node(ros, sensor_location)
    burst, burst_sent = _captured_node(ros, sensor_location)
    try:
        for sample in samples:
            one._process([sample])
        # A start of single samples (rate estimate, first metrics), then bursts of every size the node
        # takes, some ending on a scheduled output and some not.
        sizes = [1] * 70 + [BURST_MIN, BURST_MAX, 17, BURST_MAX - 1, 40, 20, BURST_MIN + 3]
        k = 0
        while k < len(samples):
            size = sizes.pop(0) if sizes else BURST_MAX
            burst._process(samples[k:k + size])
            k += size
    finally:
        one.destroy_node()
        burst.destroy_node()
    assert one.pipeline.status.used == burst.pipeline.status.used == len(samples)
    assert [name for name, _ in burst_sent] == [name for name, _ in one_sent]
    for (name, got), (_, expected) in zip(burst_sent, one_sent, strict=True):
        assert got == expected, name
    topics = {name for name, _ in burst_sent}
    if sensor_location == "seat_floor":
        assert len(burst_sent) > 3 * len(samples)
        assert burst_sent[0][0] == "/occupant/joint_states"  # per sample, the joint states go out first
        assert {"/occupant/markers", "/occupant/sth/curve", "/comfort/head/vdv"} <= topics
    else:
        assert len(burst_sent) > 0 and "/comfort/seat/vdv" in topics
