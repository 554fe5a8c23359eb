"""metadata.yaml against rosbag2's version-9 format, field by field, and the MCAP file through mcap + mcap_ros2.

The expected layout is rosbag2_storage's writer (``yaml.hpp`` encode of BagMetadata, TopicInformation,
TopicMetadata, FileInformation; ``qos.cpp`` encode of rclcpp::QoS for version >= 9; the MCAP storage
plugin's channel metadata and ``rosbag2`` metadata record), as read from github.com/ros2/rosbag2.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from seated_occupant.cli import make_bag

BAG_KEYS = ["version", "storage_identifier", "duration", "starting_time", "message_count",
            "topics_with_message_count", "compression_format", "compression_mode", "relative_file_paths", "files",
            "custom_data", "ros_distro"]
TOPIC_KEYS = ["name", "type", "serialization_format", "offered_qos_profiles", "type_description_hash"]
QOS_KEYS = ["history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
            "liveliness_lease_duration", "avoid_ros_namespace_conventions"]
INFINITE = {"sec": 9223372036, "nsec": 854775807}  # RMW_DURATION_INFINITE


@pytest.fixture(scope="module")
def road_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bags") / "road"
    assert make_bag.main([str(out), "--signal", "road", "--class", "C", "--duration", "8", "--rate", "500",
                          "--seed", "3", "--quiet"]) == 0
    return out


def _read_all(bag: Path) -> dict[str, list]:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list] = {}
    with open(bag / f"{bag.name}_0.mcap", "rb") as stream:
        for _, channel, message, decoded in make_reader(stream, decoder_factories=[DecoderFactory()]) \
                .iter_decoded_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append((message.log_time, message.publish_time, decoded))
    return out


def test_metadata_yaml_field_by_field(road_bag: Path) -> None:
    text = (road_bag / "metadata.yaml").read_text()
    document = yaml.safe_load(text)
    assert list(document) == ["rosbag2_bagfile_information"]
    info = document["rosbag2_bagfile_information"]
    assert list(info) == BAG_KEYS
    assert info["version"] == 9 and info["storage_identifier"] == "mcap" and info["ros_distro"] == "jazzy"
    assert info["compression_format"] == "" and info["compression_mode"] == ""  # MCAP chunk compression only
    assert info["relative_file_paths"] == ["road_0.mcap"] and (road_bag / "road_0.mcap").is_file()

    messages = _read_all(road_bag)  # the independent reader's view
    stamps = sorted(t for topic in messages.values() for t, _, _ in topic)
    assert info["starting_time"] == {"nanoseconds_since_epoch": stamps[0]}
    assert info["duration"] == {"nanoseconds": stamps[-1] - stamps[0]}
    assert info["message_count"] == len(stamps) == 6 * 4000
    assert info["files"] == [{"path": "road_0.mcap", "starting_time": info["starting_time"],
                              "duration": info["duration"], "message_count": len(stamps)}]
    names = []
    for entry in info["topics_with_message_count"]:
        assert list(entry) == ["topic_metadata", "message_count"]
        meta = entry["topic_metadata"]
        assert list(meta) == TOPIC_KEYS
        names.append(meta["name"])
        assert entry["message_count"] == len(messages[meta["name"]])
        assert meta["serialization_format"] == "cdr"
        assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", meta["type_description_hash"])
        assert re.fullmatch(r"[a-z_]+/msg/[A-Z][A-Za-z0-9]*", meta["type"])
        for qos in meta["offered_qos_profiles"]:  # version 9: a list of mappings with policy words
            assert list(qos) == QOS_KEYS
            assert qos["history"] == "keep_last" and isinstance(qos["depth"], int)
            assert qos["reliability"] in ("reliable", "best_effort") and qos["durability"] == "volatile"
            assert qos["deadline"] == qos["lifespan"] == qos["liveliness_lease_duration"] == INFINITE
            assert qos["liveliness"] == "automatic" and qos["avoid_ros_namespace_conventions"] is False
    assert names[0] == "/imu"
    imu_qos = info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"]
    assert imu_qos[0]["reliability"] == "best_effort" and imu_qos[0]["depth"] == 5  # sensor-data profile
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in info["custom_data"].items())
    custom = info["custom_data"]
    assert custom["signal"] == "road" and custom["road_class"] == "C" and custom["seed"] == "3"
    assert custom["speed_m_s"] == "20.0" and custom["package_version"]
    assert json.loads(custom["options"])["rate"] == 500.0
    assert text.endswith("\n") and "\t" not in text


def test_type_hashes_match_the_ros_message_packages(road_bag: Path) -> None:
    """The hashes rosidl generated for Jazzy (share/<pkg>/msg/<Type>.json of the message wheels)."""
    info = yaml.safe_load((road_bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    checked = 0
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        pkg, _, name = meta["type"].split("/")
        for root in (Path(sys.prefix) / "share", Path("/opt/ros/jazzy/share")):
            description = root / pkg / "msg" / f"{name}.json"
            if description.is_file():
                hashes = {h["type_name"]: h["hash_string"] for h in json.loads(description.read_text())["type_hashes"]}
                assert meta["type_description_hash"] == hashes[meta["type"]]
                checked += 1
                break
    if not checked:
        pytest.skip("no ROS 2 Jazzy message packages (share/<pkg>/msg/*.json) installed to compare with")


def test_mcap_channels_schemas_and_rosbag2_record(road_bag: Path) -> None:
    from mcap.reader import make_reader

    info = yaml.safe_load((road_bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    with open(road_bag / "road_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    by_topic = {e["topic_metadata"]["name"]: e["topic_metadata"] for e in info["topics_with_message_count"]}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        meta = by_topic[channel.topic]
        assert schema.name == meta["type"] and schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
        assert channel.metadata["topic_type_hash"] == meta["type_description_hash"]
        assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == meta["offered_qos_profiles"]
    assert summary.statistics.message_count == info["message_count"]
    # The storage plugin's update_metadata: a record "rosbag2" holding the serialized BagMetadata.
    assert yaml.safe_load(records["rosbag2"]["serialized_metadata"]) == info
    assert records["seated_occupant"] == info["custom_data"]


def test_mcap_ros2_decodes_every_message_in_time_order(road_bag: Path) -> None:
    messages = _read_all(road_bag)
    assert set(messages) == {"/imu", "/ground_truth/floor_displacement", "/ground_truth/floor_velocity",
                             "/ground_truth/floor_acceleration", "/ground_truth/road_profile", "/vehicle/speed"}
    for topic, items in messages.items():
        log = np.array([t for t, _, _ in items])
        assert np.all(np.diff(log) > 0), topic
        for log_time, publish_time, msg in items[:50]:
            assert log_time == publish_time == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
    imu = messages["/imu"]
    truth = messages["/ground_truth/floor_acceleration"]
    az = np.array([m.linear_acceleration.z for _, _, m in imu])
    a_true = np.array([m.accel.linear.z for _, _, m in truth])
    np.testing.assert_allclose(az - 9.80665, a_true, atol=1e-12)  # REP-145 specific force, no noise
    assert imu[0][2].header.frame_id == "imu_link" and list(imu[0][2].orientation_covariance)[0] == -1.0
    speed = np.array([m.twist.linear.x for _, _, m in messages["/vehicle/speed"]])
    np.testing.assert_array_equal(speed, 20.0)
    distance = np.array([m.point.x for _, _, m in messages["/ground_truth/road_profile"]])
    np.testing.assert_allclose(distance, np.arange(4000) * 20.0 / 500.0, atol=1e-9)
