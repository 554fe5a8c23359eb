"""The offline encoder of pipeline emissions gives the bytes rosbags' reference serializer gives, and
rosbags decodes them to the emitted values (every output type of the pipeline)."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.live.emission_cdr import EmissionEncoder
from seated_occupant.live.pipeline import LivePipeline

pytest.importorskip("rosbags")


@pytest.fixture(scope="module")
def emissions() -> list:
    pipeline = LivePipeline()
    n = 3000  # 3 s at 1 kHz: joint states, accelerations, metrics, markers and the linear STH
    stamps = 1_700_000_000_000_000_000 + np.arange(n, dtype=np.int64) * 1_000_000
    accel = np.zeros((n, 3))
    accel[:, 2] = 9.80665 + np.sin(2 * np.pi * 4.0 * np.arange(n) / 1000.0)
    return list(pipeline.push_many(stamps, accel).emissions)


def test_batches_equal_the_reference_serializer_and_decode_to_the_values(emissions: list) -> None:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    encoder = EmissionEncoder("/ns/")
    batch = encoder.encode(emissions)
    by_topic: dict[str, list] = {}
    for e in emissions:
        by_topic.setdefault(encoder.topic_name(e.topic.name), []).append(e)
    assert set(batch) == set(by_topic)
    kinds = set()
    for topic, (stamps, payloads) in batch.items():
        group = by_topic[topic]
        assert topic.startswith("/ns/") or topic == "/diagnostics"
        assert stamps.tolist() == [e.stamp_ns for e in group]
        rows = [bytes(p) for p in payloads]
        for k in (0, len(group) - 1):
            assert rows[k] == encoder.serialize(group[k]), topic
            message = store.deserialize_cdr(rows[k], group[k].topic.ros_type)
            kinds.add(group[k].topic.ros_type)
            assert message.header.stamp.sec * 10**9 + message.header.stamp.nanosec == group[k].stamp_ns \
                if hasattr(message, "header") else True
            payload = group[k].payload
            if hasattr(payload, "position"):
                np.testing.assert_array_equal(message.position, payload.position)
                np.testing.assert_array_equal(message.velocity, payload.velocity)
                assert tuple(message.name) == payload.name
            elif hasattr(payload, "linear"):
                assert (message.accel.linear.z, message.accel.angular.y) == (payload.linear[2], payload.angular[1])
            elif hasattr(payload, "x"):
                assert (message.vector.x, message.vector.z) == (payload.x, payload.z)
            elif hasattr(payload, "data"):
                np.testing.assert_array_equal(message.data, np.asarray(payload.data).reshape(-1))
    assert {"sensor_msgs/msg/JointState", "geometry_msgs/msg/AccelStamped", "geometry_msgs/msg/Vector3Stamped",
            "std_msgs/msg/Float64MultiArray", "visualization_msgs/msg/MarkerArray"} <= kinds


def test_columnar_blocks_encode_to_the_bytes_of_their_emissions() -> None:
    pipeline = LivePipeline()
    n = 2500
    stamps = 1_700_000_000_000_000_000 + np.arange(n, dtype=np.int64) * 1_000_000
    accel = np.zeros((n, 3))
    accel[:, 2] = 9.80665 + np.sin(2 * np.pi * 6.0 * np.arange(n) / 1000.0)
    out = pipeline.push_columns(stamps, accel)
    encoder = EmissionEncoder("/")
    by_blocks = encoder.encode_blocks(out.blocks)
    by_emissions = encoder.encode([e for b in out.blocks for e in b.emissions()])
    assert set(by_blocks) == {"/occupant/joint_states", "/occupant/head/accel", "/occupant/trunk/accel"}
    for topic, (block_stamps, payloads) in by_blocks.items():
        stamps_e, payloads_e = by_emissions[topic]
        assert block_stamps.tolist() == stamps_e.tolist() and len(block_stamps) == n
        assert [bytes(p) for p in payloads] == [bytes(p) for p in payloads_e]
        block = next(b for b in out.blocks if encoder.topic_name(b.topic.name) == topic)
        for k in (0, n - 1):  # and the reference serializer's bytes
            assert bytes(payloads[k]) == encoder.serialize(block.emissions()[k])
