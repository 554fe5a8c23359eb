"""Raw messages in log-time order over a window (what replay plays), from bags written by other libraries:
the mcap library with chunks out of time order and a JSON channel, rosbags' sqlite3 writer; damage."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.errors import BagError
from seated_occupant.io.bag_messages import iter_messages_in_log_order
from seated_occupant.io.bag_reader import check_readable, open_bag, topic_listing

if TYPE_CHECKING:
    from pathlib import Path

T0 = 1_700_000_000_000_000_000


def _shuffled_mcap(path: Path, n: int = 600, *, chunk_size: int = 1024) -> list[int]:
    """A bare .mcap (mcap library) whose messages are written out of log-time order, in small chunks, so
    that chunks overlap in time; /imu is CDR, /status is JSON (another tool's channel). Returns /imu times."""
    from mcap.writer import CompressionType, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    imu_t = store.types["sensor_msgs/msg/Imu"]
    header_t, time_t = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    quat_t, vec_t = store.types["geometry_msgs/msg/Quaternion"], store.types["geometry_msgs/msg/Vector3"]
    msgdef = store.generate_msgdef("sensor_msgs/msg/Imu", ros_version=2)[0]
    times = [T0 + k * 1_000_000 for k in range(n)]
    order = np.random.default_rng(3).permutation(n)
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("sensor_msgs/msg/Imu", "ros2msg", msgdef.encode())
        imu = writer.register_channel("/imu", "cdr", schema)
        status = writer.register_channel("/status", "json", writer.register_schema("Status", "jsonschema", b"{}"))
        cov = np.zeros(9)
        for k in order.tolist():
            t = times[k]
            msg = imu_t(header_t(time_t(t // 10**9, t % 10**9), "imu"), quat_t(0.0, 0.0, 0.0, 1.0), cov,
                        vec_t(0.0, 0.0, 0.0), cov, vec_t(float(k), 0.0, 9.8), cov)
            writer.add_message(imu, log_time=t, data=bytes(store.serialize_cdr(msg, "sensor_msgs/msg/Imu")),
                               publish_time=t)
            if k % 50 == 0:
                writer.add_message(status, log_time=t, data=json.dumps({"k": k}).encode(), publish_time=t)
        writer.finish()
    return times


def test_chunks_written_out_of_order_come_out_in_log_time_order(tmp_path: Path) -> None:
    path = tmp_path / "other_tool.mcap"
    times = _shuffled_mcap(path)
    messages = list(iter_messages_in_log_order(path, ["/imu"]))
    assert [m.log_time_ns for m in messages] == times
    assert {m.msgtype for m in messages} == {"sensor_msgs/msg/Imu"}
    both = [m.log_time_ns for m in iter_messages_in_log_order(path)]
    assert both == sorted(both) and len(both) == len(times) + len(times) // 50
    info = open_bag(path)
    assert {t.name: t.serialization_format for t in info.topics} == {"/imu": "cdr", "/status": "json"}


@pytest.mark.parametrize(("start", "stop"), [(0, 600), (100, 350), (599, 600), (250, 250)])
def test_window_is_start_inclusive_stop_exclusive(tmp_path: Path, start: int, stop: int) -> None:
    path = tmp_path / "other_tool.mcap"
    times = _shuffled_mcap(path)
    got = [m.log_time_ns for m in iter_messages_in_log_order(path, ["imu"], start_ns=times[0] + start * 1_000_000,
                                                             stop_ns=times[0] + stop * 1_000_000)]
    assert got == times[start:stop]


def test_sqlite3_in_order_with_a_window_and_names_stored_without_the_slash(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    string_t = store.types["std_msgs/msg/String"]
    with Writer(tmp_path / "sql", version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conn = writer.add_connection("/note", "std_msgs/msg/String", typestore=store)
        for k in (3, 1, 2, 0, 4):  # written out of order: the storage orders by timestamp
            writer.write(conn, T0 + k, bytes(store.serialize_cdr(string_t(f"n{k}"), "std_msgs/msg/String")))
    got = [m.log_time_ns - T0 for m in iter_messages_in_log_order(tmp_path / "sql", start_ns=T0 + 1, stop_ns=T0 + 4)]
    assert got == [1, 2, 3]
    with Writer(tmp_path / "bare_names", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("note", "std_msgs/msg/String", typestore=store)  # stored without the /
        writer.write(conn, T0, bytes(store.serialize_cdr(string_t("n"), "std_msgs/msg/String")))
    for name in ("note", "/note"):
        assert [m.topic for m in iter_messages_in_log_order(tmp_path / "bare_names", [name])] == ["note"]
    assert open_bag(tmp_path / "sql").topics[0].serialization_format == "cdr"


def test_missing_topics_are_all_named_with_what_the_bag_holds(tmp_path: Path) -> None:
    path = tmp_path / "other_tool.mcap"
    _shuffled_mcap(path, n=100)
    info = open_bag(path)
    with pytest.raises(BagError, match=r"no topic 'a', '/b'; topics present: /imu \(sensor_msgs/msg/Imu, 100 "
                                       r"messages\), /status \(Status, 2 messages\)"):
        list(iter_messages_in_log_order(path, ["/imu", "a", "/b"], info=info))
    assert topic_listing(()) == "no topics"


def test_truncated_file_is_refused_up_front_or_salvaged_in_order(tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    times = _shuffled_mcap(whole, n=2000, chunk_size=4096)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    with pytest.raises(BagError, match=r"cut\.mcap: truncated or corrupt MCAP file .*--salvage"):
        check_readable(open_bag(cut, salvage=True))
    problems: list[str] = []
    got = [m.log_time_ns for m in iter_messages_in_log_order(cut, ["/imu"], salvage=True, problems=problems)]
    assert 0 < len(got) < len(times) and set(got) <= set(times)
    assert problems and "cut.mcap" in problems[0]


def test_corrupt_chunk_is_named_or_skipped_with_salvage(tmp_path: Path) -> None:
    path = tmp_path / "other_tool.mcap"
    times = _shuffled_mcap(path, n=3000, chunk_size=4096)
    from mcap.reader import make_reader

    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    indexes = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    data = bytearray(path.read_bytes())
    # The zstd frame magic of a middle chunk (after the chunk record's 53 header bytes with "zstd").
    at = indexes[len(indexes) // 2].chunk_start_offset + 53
    data[at : at + 4] = bytes(4)
    path.write_bytes(bytes(data))
    check_readable(open_bag(path))  # the summary at the end is whole: the damage shows when reading
    with pytest.raises(BagError, match=r"other_tool\.mcap: corrupt"):
        list(iter_messages_in_log_order(path, ["/imu"]))
    problems: list[str] = []
    got = [m.log_time_ns for m in iter_messages_in_log_order(path, ["/imu"], salvage=True, problems=problems)]
    assert got == sorted(got) and 0 < len(got) < len(times) and set(got) <= set(times)
    assert problems and "skipped the chunk" in problems[0]
