"""Damaged bags: every length read from a file bounded by what the file holds, every damaged chunk or index
"truncated or corrupt" naming the file (salvage reads around it), the CRCs MCAP carries checked where they
were written, metadata.yaml checked key by key; flips and truncations at many offsets never a traceback.
"""

from __future__ import annotations

import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from seated_occupant.errors import BagError
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_reader import check_intact, open_bag
from seated_occupant.io.bag_writer import BagWriter, TopicSpec
from seated_occupant.io.mcap_index import read_summary

BIN = Path(sys.executable).parent
T0 = 1_767_225_600_000_000_000


def _imu(n: int) -> tuple[np.ndarray, dict[str, object]]:
    stamps = T0 + np.arange(n, dtype=np.int64) * 2_000_000
    return stamps, {"linear_acceleration.z": 9.80665 + np.sin(np.arange(n) * 0.05), "orientation.w": 1.0}


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """4 s of 500 Hz IMU and a second topic, zstd chunks of 16 KiB (so that there are several)."""
    path = tmp_path_factory.mktemp("bags") / "small"
    stamps, columns = _imu(2000)
    with BagWriter(path, chunk_size=16 * 1024) as writer:
        writer.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu"))
        writer.add_topic(TopicSpec("/speed", "geometry_msgs/msg/Vector3Stamped"))
        writer.write_columns("/imu", stamps, columns, strings={"header.frame_id": "imu"})
        writer.write_columns("/speed", stamps[::10], {"vector.x": 20.0}, strings={"header.frame_id": "base"})
    return path


def _copy(bag: Path, to: Path) -> Path:
    shutil.copytree(bag, to)
    return next(to.glob("*.mcap"))


def _samples(bag: Path, *, salvage: bool = False) -> int:
    return sum(c.stamps_ns.shape[0] for c in AccelerationReader(bag, "/imu", salvage=salvage))


def test_a_damaged_message_index_is_corrupt_naming_the_file_and_salvage_reads_around_it(bag: Path,
                                                                                         tmp_path: Path) -> None:
    mcap = _copy(bag, tmp_path / "b")
    chunk = read_summary(mcap).chunk_indexes[1]
    data = bytearray(mcap.read_bytes())
    at = min(chunk.message_index_offsets.values()) + 15 + 16 * 3 + 8  # the 4th entry's offset
    data[at : at + 8] = bytes(b ^ 0xFF for b in data[at : at + 8])  # an offset that is negative as int64
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"small_0\.mcap: corrupt chunk at byte \d+ of the truncated or corrupt MCAP "
                                       r"file \(its message index.*--salvage"):
        _samples(tmp_path / "b")
    reader = AccelerationReader(tmp_path / "b", "/imu", salvage=True)
    assert 0 < sum(c.stamps_ns.shape[0] for c in reader) < 2000 and "skipped the chunk" in reader.problems[0]
    with pytest.raises(BagError, match="points outside the chunk"):
        check_intact(open_bag(tmp_path / "b"))  # bag_info's check, without reading a chunk


def test_the_crcs_are_checked_where_the_writer_computed_them(tmp_path: Path) -> None:
    from mcap.writer import CompressionType, Writer

    from seated_occupant.codec import cdr

    stamps, columns = _imu(300)
    rows = cdr.encode(cdr.fixed_layout("sensor_msgs/msg/Imu", {"header.frame_id": "imu"}), 300,
                      {"header.stamp": stamps, **columns})  # type: ignore[dict-item]
    path = tmp_path / "crc.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream, compression=CompressionType.NONE, enable_crcs=True, enable_data_crcs=True)
        writer.start("ros2", "test")
        schema = writer.register_schema("sensor_msgs/msg/Imu", "ros2msg", b"")
        channel = writer.register_channel("/imu", "cdr", schema)
        for k in range(300):
            writer.add_message(channel, int(stamps[k]), rows[k].tobytes(), int(stamps[k]))
        writer.finish()
    assert _samples(path) == 300
    check_intact(open_bag(path), deep=True)
    data = bytearray(path.read_bytes())
    payload = data.index(rows[150].tobytes()) + 60  # a value inside a message: only the chunk CRC sees it
    data[payload] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"crc\.mcap: corrupt chunk at byte \d+ of the truncated or corrupt MCAP "
                                       r"file \(CRC"):
        _samples(path)
    with pytest.raises(BagError, match="CRC"):
        check_intact(open_bag(path), deep=True)
    data[payload] ^= 0x01
    summary_start = struct.unpack_from("<Q", data, len(data) - 8 - 29 + 9)[0]  # footer: 29 bytes, then magic
    data[summary_start + 20] ^= 0x01  # inside the summary section: the footer's CRC sees it
    path.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"corrupt MCAP summary \(CRC"):
        open_bag(path)


@pytest.mark.parametrize("mode", ["flip", "truncate"])
def test_flips_and_truncations_anywhere_are_one_error_never_a_traceback(bag: Path, tmp_path: Path, mode: str) -> None:
    mcap = _copy(bag, tmp_path / "f")
    original = mcap.read_bytes()
    cuts = 26 if mode == "flip" else 16
    for k in range(1, cuts):
        at = len(original) * k // cuts if k != 4 or mode != "flip" else len(original) * 2 // 13  # the issue's
        if mode == "flip":
            damaged = bytearray(original)
            damaged[at : at + 8] = bytes(b ^ 0xFF for b in damaged[at : at + 8])
            mcap.write_bytes(bytes(damaged))
        else:
            mcap.write_bytes(original[:at])
        try:
            sum(1 for _ in iter_messages(tmp_path / "f"))
            readable = True
        except BagError as error:
            assert mcap.name in str(error) and "\n" not in str(error), (at, str(error))
            readable = False
        try:
            _samples(tmp_path / "f")
        except BagError as error:
            assert mcap.name in str(error), (at, str(error))
        assert _samples(tmp_path / "f", salvage=True) <= 2000  # salvage never raises for MCAP damage
        try:
            check_intact(open_bag(tmp_path / "f"), deep=True)
        except BagError:
            continue
        assert readable, f"damage at byte {at} that reading finds and bag_info --check misses"


def test_a_length_beyond_the_file_allocates_nothing(tmp_path: Path) -> None:
    """comfort on a .db3 whose first Imu claims a 3.86e9-byte frame_id: one line, exit 2, in bounded memory."""
    import resource

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from seated_occupant.codec import cdr

    stamps, columns = _imu(600)
    rows = cdr.encode(cdr.fixed_layout("sensor_msgs/msg/Imu", {"header.frame_id": "imu"}), 600,
                      {"header.stamp": stamps, **columns})  # type: ignore[dict-item]
    rows[0, 12:16] = np.frombuffer(np.uint32(3_860_000_001).tobytes(), np.uint8)
    with Writer(tmp_path / "db", version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        connection = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=get_typestore(Stores.ROS2_JAZZY))
        for k in range(600):
            writer.write(connection, int(stamps[k]), rows[k].tobytes())
    db3 = next((tmp_path / "db").glob("*.db3"))

    def limit() -> None:  # 3 GB of address space: the string the old reader built needs more than that
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))

    done = subprocess.run([str(BIN / "comfort"), str(db3)], capture_output=True, text=True, timeout=300,
                          preexec_fn=limit)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Invalid string length 3860000001" in done.stderr
    assert f"{db3}: topic /imu: message at log time {T0} ns is not a valid sensor_msgs/msg/Imu" in done.stderr
    reader = AccelerationReader(db3, "/imu", salvage=True)  # salvage skips the message, and says so
    assert _count(reader) == 599 and "is not a valid sensor_msgs/msg/Imu" in reader.problems[0]


def _count(reader: AccelerationReader) -> int:
    return sum(c.stamps_ns.shape[0] for c in reader)


def test_an_index_pointing_past_the_end_of_the_file_is_refused_before_reading(bag: Path, tmp_path: Path) -> None:
    mcap = _copy(bag, tmp_path / "p")
    data = bytearray(mcap.read_bytes())
    summary = read_summary(mcap)
    chunk = summary.chunk_indexes[0]
    record = struct.pack("<QQQQ", chunk.message_start_time, chunk.message_end_time, chunk.chunk_start_offset,
                         chunk.chunk_length)
    at = data.rindex(record)  # the chunk index record in the summary: claim a chunk of 2^60 bytes
    data[at + 24 : at + 32] = struct.pack("<Q", 2**60)
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"(points past the end of the file|corrupt MCAP summary)"):
        _samples(tmp_path / "p")


def _metadata_cases() -> dict[str, object]:
    cases: dict[str, object] = {"a list": ["a"], "a number": 42, "empty": None, "no information": {"other": 1},
                                "information as a list": {"rosbag2_bagfile_information": [1, 2]}}
    for key, value in (("storage_identifier", None), ("relative_file_paths", "bag_0.mcap"),
                       ("relative_file_paths", [3]), ("message_count", "many"), ("message_count", -1),
                       ("duration", 5), ("starting_time", {"nanoseconds_since_epoch": "now"}),
                       ("topics_with_message_count", {"a": 1}), ("topics_with_message_count", [7]),
                       ("topics_with_message_count", [{"topic_metadata": {"name": "/imu"}}]),
                       ("topics_with_message_count", [{"topic_metadata": {"name": "/imu", "type": "x",
                                                                          "offered_qos_profiles": "a: ["}}]),
                       ("custom_data", ["x"]), ("compression_format", {"a": 1})):
        cases[f"{key}={value!r}"] = (key, value)
    return cases


@pytest.mark.parametrize("case", sorted(_metadata_cases()))
def test_a_bad_metadata_yaml_is_one_line_naming_the_file_and_the_key(bag: Path, tmp_path: Path,
                                                                     case: str) -> None:
    folder = tmp_path / "m"
    _copy(bag, folder)
    change = _metadata_cases()[case]
    if isinstance(change, tuple):
        document = yaml.safe_load((bag / "metadata.yaml").read_text())
        info = document["rosbag2_bagfile_information"]
        if change[1] is None:
            del info[change[0]]
        else:
            info[change[0]] = change[1]
        change = document
    (folder / "metadata.yaml").write_text(yaml.safe_dump(change))
    with pytest.raises(BagError) as raised:
        _samples(folder)
    text = str(raised.value)
    assert "\n" not in text and "metadata.yaml" in text and "Error:" not in text, text
    if isinstance(_metadata_cases()[case], tuple):
        assert str(_metadata_cases()[case][0]) in text, text  # type: ignore[index]


def test_binary_metadata_and_a_folder_that_is_not_a_bag(bag: Path, tmp_path: Path) -> None:
    folder = tmp_path / "m"
    _copy(bag, folder)
    (folder / "metadata.yaml").write_bytes(b"\x00\xff\xfe\x89PNG\r\n")
    with pytest.raises(BagError, match=r"metadata\.yaml: not a text file \(byte 0xff at offset 1"):
        open_bag(folder)
    (folder / "metadata.yaml").write_text("a: [b\n")
    with pytest.raises(BagError, match=r"metadata\.yaml: line 2, column 1: not valid YAML"):
        open_bag(folder)
