"""Bag writer and reader: round trips through rosbags and mcap, atomic writes, refusals, damaged files."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from seated_occupant.errors import BagError, OutputExistsError, ParameterError
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.io.bag_writer import BagWriter, TopicSpec

if TYPE_CHECKING:
    from pathlib import Path

T0 = 1_700_000_000_000_000_000


def _write(path: Path, n: int = 3000, *, compression: str = "zstd", force: bool = False) -> np.ndarray:
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    accel = np.column_stack([np.cos(np.arange(n) * 0.02), np.zeros(n), 9.8 + np.sin(np.arange(n) * 0.01)])
    with BagWriter(path, compression=compression, force=force, custom_data={"seed": "7"}) as bag:
        bag.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)))
        bag.add_topic(TopicSpec("accel", "geometry_msgs/msg/AccelStamped"))
        bag.add_topic(TopicSpec("speed", "geometry_msgs/msg/TwistStamped"))
        bag.write_batch({
            "imu": (stamps, bag.encode_columns("imu", stamps, {f"linear_acceleration.{a}": accel[:, i]
                                                               for i, a in enumerate("xyz")},
                                               strings={"header.frame_id": "imu_link"})),
            "speed": (stamps[::50], bag.encode_columns("speed", stamps[::50], {"twist.linear.x": 20.0})),
        })
        for k in range(0, n, 100):  # single messages, the harness path
            payload = bag.encode_columns("accel", stamps[k : k + 1], {"accel.linear.z": accel[k : k + 1, 2]},
                                         strings={"header.frame_id": "seat"})
            bag.write("accel", int(stamps[k]), payload[0].tobytes())
    return accel


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_round_trip_with_rosbags_and_our_reader(tmp_path: Path, compression: str) -> None:
    from rosbags.highlevel import AnyReader

    accel = _write(tmp_path / "bag", compression=compression)
    with AnyReader([tmp_path / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        last = 0
        imu = []
        for connection, stamp, raw in reader.messages():
            assert stamp >= last
            last = stamp
            msg: Any = reader.deserialize(raw, connection.msgtype)
            assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == stamp
            if connection.topic == "/imu":
                imu.append((msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z))
    assert counts == {"/imu": 3000, "/accel": 30, "/speed": 60}
    np.testing.assert_array_equal(np.array(imu), accel)
    chunks = list(AccelerationReader(tmp_path / "bag", "/imu", chunk_size=1000))
    assert [c.values.shape for c in chunks] == [(1000, 3)] * 3
    np.testing.assert_array_equal(np.concatenate([c.values for c in chunks]), accel)
    stamps = np.concatenate([c.stamps_ns for c in chunks])
    np.testing.assert_array_equal(stamps, T0 + np.arange(3000) * 1_000_000)
    seat = np.concatenate([c.values for c in AccelerationReader(tmp_path / "bag", "accel")])
    np.testing.assert_array_equal(seat[:, 2], accel[::100, 2])
    info = open_bag(tmp_path / "bag")
    assert info.custom_data == {"seed": "7"} and info.message_count == 3090
    assert "rosbag2" in info.mcap_metadata


def test_bare_mcap_and_sqlite3(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    accel = _write(tmp_path / "bag", n=500)
    bare = np.concatenate([c.values for c in AccelerationReader(tmp_path / "bag" / "bag_0.mcap", "imu")])
    np.testing.assert_array_equal(bare, accel)
    store = get_typestore(Stores.ROS2_JAZZY)
    msgs = [m for m in iter_messages(tmp_path / "bag", ["imu"])]
    with Writer(tmp_path / "sql", version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conn = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=store)
        for m in msgs:
            writer.write(conn, m.log_time_ns, m.data)
    assert open_bag(tmp_path / "sql").storage == "sqlite3"
    again = list(AccelerationReader(tmp_path / "sql", "imu", payloads=True))
    np.testing.assert_array_equal(np.concatenate([c.values for c in again]), accel)
    assert _payload_rows(again) == [m.data for m in msgs]


def _payload_rows(chunks: list[Any]) -> list[bytes]:
    rows: list[bytes] = []
    for c in chunks:
        assert len(c.payloads) == c.stamps_ns.shape[0]
        rows.extend(r.tobytes() for r in c.payloads) if isinstance(c.payloads, np.ndarray) else rows.extend(c.payloads)
    return rows


@pytest.mark.parametrize("frames", [("imu_link",), ("imu_link", "imu_link_long")])
def test_reader_gives_the_recorded_bytes_with_the_values(tmp_path: Path, frames: tuple[str, ...]) -> None:
    n = 9000
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    with BagWriter(tmp_path / "bag") as bag:
        bag.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu"))
        for part, frame in zip(np.array_split(np.arange(n), len(frames)), frames, strict=True):
            bag.write_columns("imu", stamps[part], {"linear_acceleration.z": np.sin(part * 0.01)},
                              strings={"header.frame_id": frame})
    recorded = list(iter_messages(tmp_path / "bag", ["imu"]))
    chunks = list(AccelerationReader(tmp_path / "bag", "imu", chunk_size=700, payloads=True))
    assert _payload_rows(chunks) == [m.data for m in recorded]
    np.testing.assert_array_equal(np.concatenate([c.log_times_ns for c in chunks]), [m.log_time_ns for m in recorded])
    assert all(isinstance(c.payloads, np.ndarray) for c in chunks) == (len(frames) == 1)
    assert all(c.payloads is None for c in AccelerationReader(tmp_path / "bag", "imu"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_batch_of_topics_with_different_stamps_is_a_stable_merge(tmp_path: Path, seed: int) -> None:
    """Per-sample topics sharing stamps, sparse ones at some of them (or between), variable-size ones, input
    with equal stamps: written in the order of a stable sort by stamp, mapping order for equal stamps."""
    rng = np.random.default_rng(seed)
    n = 3000
    dense = T0 + np.cumsum(rng.integers(1, 3, n)) * 1_000_000
    sparse = np.sort(rng.choice(dense, 200, replace=False) + rng.choice([0, 0, 1], 200))
    repeated = np.sort(np.concatenate([dense[:50], dense[:50]]))  # equal stamps within one topic

    def fixed(size: int, count: int) -> np.ndarray:
        return rng.integers(0, 256, (count, size), dtype=np.uint8)

    batches: list[dict[str, Any]] = [{"joints": (dense, fixed(120, n)), "sparse": (sparse, fixed(60, sparse.size)),
                "head": (dense, fixed(70, n)),
                "curve": (sparse[::10], [bytes(rng.integers(0, 256, int(rng.integers(5, 90)), dtype=np.uint8))
                                         for _ in sparse[::10]]),
                "input": (dense, fixed(300, n))},
               {"joints": (dense, fixed(120, n)), "input": (repeated, fixed(300, repeated.size))}]
    for k, batch in enumerate(batches):
        with BagWriter(tmp_path / f"bag{k}", chunk_size=64 * 1024) as bag:
            for name in batch:
                bag.add_topic(TopicSpec(name, "std_msgs/msg/Float64"))
            bag.write_batch(batch)
        expected = sorted((int(t), j, i, f"/{name}", bytes(p)) for j, (name, (times, payloads)) in
                          enumerate(batch.items()) for i, (t, p) in enumerate(zip(times, payloads, strict=True)))
        got = [(m.topic, m.log_time_ns, m.data) for m in iter_messages(tmp_path / f"bag{k}")]
        assert got == [(name, t, data) for t, _, _, name, data in expected]


def test_errors_name_the_bag_topic_and_types(tmp_path: Path) -> None:
    _write(tmp_path / "bag", n=200)
    with pytest.raises(BagError, match=r"no topic 'nope'; topics present: /accel \(geometry_msgs/msg/AccelStamped, "
                       r"2 messages\), /imu \(sensor_msgs/msg/Imu, 200 messages\), /speed"):
        AccelerationReader(tmp_path / "bag", "nope")
    with pytest.raises(BagError, match="/speed has type geometry_msgs/msg/TwistStamped, which is not read"):
        AccelerationReader(tmp_path / "bag", "speed")
    with pytest.raises(BagError, match="no such bag"):
        open_bag(tmp_path / "missing")


def test_truncated_file_error_and_salvage(tmp_path: Path) -> None:
    accel = _write(tmp_path / "bag", n=20000, compression="none")
    mcap = tmp_path / "bag" / "bag_0.mcap"
    data = mcap.read_bytes()
    damaged = tmp_path / "cut.mcap"
    damaged.write_bytes(data[: len(data) // 2])
    with pytest.raises(BagError, match=r"cut\.mcap: truncated or corrupt"):
        list(AccelerationReader(damaged, "imu"))
    reader = AccelerationReader(damaged, "imu", salvage=True)
    values = np.concatenate([c.values for c in reader])
    assert 5000 < values.shape[0] < 20000
    np.testing.assert_array_equal(values, accel[: values.shape[0]])
    assert len(reader.problems) == 1 and "cut.mcap" in reader.problems[0]


def test_never_overwrites_without_force_and_interrupt_leaves_nothing(tmp_path: Path) -> None:
    _write(tmp_path / "bag", n=100)
    before = (tmp_path / "bag" / "bag_0.mcap").read_bytes()
    with pytest.raises(OutputExistsError, match="exists; pass force=True"):
        BagWriter(tmp_path / "bag")
    with pytest.raises(KeyboardInterrupt):
        with BagWriter(tmp_path / "bag", force=True) as bag:
            bag.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu"))
            raise KeyboardInterrupt
    assert (tmp_path / "bag" / "bag_0.mcap").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]  # no temporary folder left
    (tmp_path / "notabag").mkdir()
    (tmp_path / "notabag" / "precious.txt").write_text("x")
    with pytest.raises(OutputExistsError, match="not a rosbag2 bag"):
        BagWriter(tmp_path / "notabag", force=True)
    _write(tmp_path / "bag", n=50, force=True)
    assert open_bag(tmp_path / "bag").message_count == 50 + 1 + 1


def test_bad_batches_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="topic /other was not added"):
        with BagWriter(tmp_path / "bag") as bag:
            bag.write("other", 0, b"")
    assert not (tmp_path / "bag").exists()


def test_many_batches_across_small_chunks_keep_every_message_in_order(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    rng = np.random.default_rng(3)
    sizes = rng.integers(1, 400, 40)
    written = []
    with BagWriter(tmp_path / "bag", chunk_size=4096) as bag:
        bag.add_topic(TopicSpec("a", "geometry_msgs/msg/Vector3Stamped"))
        bag.add_topic(TopicSpec("b", "geometry_msgs/msg/AccelStamped"))
        t = T0
        for k, size in enumerate(sizes):
            stamps = t + np.arange(size, dtype=np.int64) * 1000
            t = int(stamps[-1]) + 1000
            values = rng.normal(size=size)
            written.append(values)
            batch = {"a": (stamps, bag.encode_columns("a", stamps, {"vector.x": values}))}
            if k % 3 == 0:  # a second topic on other stamps: the general merge path
                batch["b"] = (stamps[::2] + 500, bag.encode_columns("b", stamps[::2] + 500, {"accel.linear.x": 1.0}))
            elif k % 3 == 1:  # the same stamps: the interleaved path
                batch["b"] = (stamps, bag.encode_columns("b", stamps, {"accel.linear.x": 2.0}))
            bag.write_batch(batch)
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and len(summary.chunk_indexes) > 50
        log = [m.log_time for _, _, m in reader.iter_messages(log_time_order=False)]
    assert log == sorted(log)
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "bag"]) as any_reader:
        got = [any_reader.deserialize(raw, c.msgtype).vector.x for c, _, raw in any_reader.messages()  # type: ignore[attr-defined]
               if c.topic == "/a"]
    np.testing.assert_array_equal(got, np.concatenate(written))


@pytest.mark.parametrize("compression", ["lz4", "zstd", "none"])
@pytest.mark.parametrize("indexed", [True, False])
def test_reads_mcap_written_by_the_mcap_library(tmp_path: Path, compression: str, indexed: bool) -> None:
    from mcap.writer import CompressionType, IndexType, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    msgdef = store.generate_msgdef("geometry_msgs/msg/AccelStamped", ros_version=2)[0]
    accel_t, header_t, time_t = (store.types[t] for t in ("geometry_msgs/msg/AccelStamped", "std_msgs/msg/Header",
                                                            "builtin_interfaces/msg/Time"))
    twist_t, vec_t = store.types["geometry_msgs/msg/Accel"], store.types["geometry_msgs/msg/Vector3"]
    path = tmp_path / "other.mcap"
    values = np.random.default_rng(0).normal(size=(700, 3))
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=2048, compression=getattr(CompressionType, compression.upper()),
                        index_types=IndexType.ALL if indexed else IndexType.NONE)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("geometry_msgs/msg/AccelStamped", "ros2msg", msgdef.encode())
        chan = writer.register_channel("/seat_accel", "cdr", schema)
        other = writer.register_channel("/noise", "cdr", schema)
        for k, (x, y, z) in enumerate(values):
            frame = "seat" if k % 3 else "seat_frame_long"  # two frame lengths: two layouts
            msg = accel_t(header=header_t(stamp=time_t(sec=5 + k // 100, nanosec=(k % 100) * 10_000_000),
                                          frame_id=frame),
                          accel=twist_t(linear=vec_t(x=x, y=y, z=z), angular=vec_t(x=0.0, y=0.0, z=0.0)))
            data = bytes(store.serialize_cdr(msg, "geometry_msgs/msg/AccelStamped"))
            t = (5 + k // 100) * 10**9 + (k % 100) * 10_000_000
            writer.add_message(chan, log_time=t, data=data, publish_time=t)
            writer.add_message(other, log_time=t, data=data, publish_time=t)
        writer.finish()
    chunks = list(AccelerationReader(path, "seat_accel", chunk_size=256))
    got = np.concatenate([c.values for c in chunks])
    np.testing.assert_array_equal(got, values)
    assert [c.values.shape[0] for c in chunks] == [256, 256, 188]
    stamps = np.concatenate([c.stamps_ns for c in chunks])
    np.testing.assert_array_equal(stamps, np.concatenate([c.log_times_ns for c in chunks]))


def test_corrupt_chunk_error_and_salvage_skips_it(tmp_path: Path) -> None:
    accel = _write(tmp_path / "bag", n=20000)
    mcap = tmp_path / "bag" / "bag_0.mcap"
    data = bytearray(mcap.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)  # zeros inside a compressed chunk
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"bag_0\.mcap: corrupt chunk at byte \d+"):
        list(AccelerationReader(tmp_path / "bag", "imu"))
    reader = AccelerationReader(tmp_path / "bag", "imu", salvage=True)
    values = np.concatenate([c.values for c in reader])
    assert 15000 < values.shape[0] < 20000
    assert reader.problems and "skipped the chunk" in reader.problems[0]
    kept = np.isin(accel[:, 0], values[:, 0])
    np.testing.assert_array_equal(values, accel[kept])


def test_variable_size_messages_and_types_given_by_the_caller(tmp_path: Path) -> None:
    """The harness path: /diagnostics-like messages of varying size, one at a time, plus a custom type."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    status_t, array_t = store.types["diagnostic_msgs/msg/DiagnosticStatus"], store.types[
        "diagnostic_msgs/msg/DiagnosticArray"]
    header_t, time_t = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    kv_t = store.types["diagnostic_msgs/msg/KeyValue"]
    from rosbags.typesys import get_types_from_msg

    custom_store = get_typestore(Stores.ROS2_JAZZY)
    custom_store.register(get_types_from_msg("float64 level\n", "my_msgs/msg/Level"))
    level_hash = custom_store.hash_rihs01("my_msgs/msg/Level")  # rosbags checks it against the schema on reading
    names = []
    with BagWriter(tmp_path / "bag") as bag:
        bag.add_topic(TopicSpec("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"))
        bag.add_topic(TopicSpec("/custom", "my_msgs/msg/Level", msgdef="float64 level\n", type_hash=level_hash))
        for k in range(300):
            name = "occupant" + "x" * (k % 7)
            names.append(name)
            msg = array_t(header=header_t(stamp=time_t(sec=10 + k // 10, nanosec=(k % 10) * 10**8), frame_id=""),
                          status=[status_t(level=k % 3, name=name, message="ok" * (k % 4), hardware_id="",
                                           values=[kv_t(key="k", value=str(k))])])
            bag.write("/diagnostics", (10 + k // 10) * 10**9 + (k % 10) * 10**8,
                      bytes(store.serialize_cdr(msg, "diagnostic_msgs/msg/DiagnosticArray")))
            stamp = (10 + k // 10) * 10**9 + (k % 10) * 10**8
            bag.write("/custom", stamp, b"\x00\x01\x00\x00" + np.float64(k).tobytes())
    with AnyReader([tmp_path / "bag"]) as reader:
        decoded: list[Any] = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                              if c.topic == "/diagnostics"]
    assert [m.status[0].name for m in decoded] == names
    custom = [m for m in iter_messages(tmp_path / "bag", ["custom"])]
    assert [np.frombuffer(m.data[4:], "<f8")[0] for m in custom] == list(range(300))
    assert custom[0].msgtype == "my_msgs/msg/Level"
    import yaml

    info = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["topics_with_message_count"][1]["topic_metadata"]["type_description_hash"] == level_hash


def test_a_file_that_is_no_bag_is_called_so(tmp_path: Path) -> None:
    # Not "a corrupt MCAP file": a YAML file given by mistake is simply not a bag.
    text = tmp_path / "occupant.yaml"
    text.write_text("trunk_mass: 33.98\n")
    with pytest.raises(BagError, match=r"occupant\.yaml: not a bag \(neither a rosbag2 folder nor an MCAP or \.db3"):
        open_bag(text)
