"""The package's MCAP bag writer against the mcap library's Writer and rosbags' Writer, same messages, same run.

Run from the repository root (the default is 5 minutes of IMU; ``--minutes 60`` is the hour, 20 to
35 minutes on the loaded 2-core machine):
    PYTHONPATH=. .venv/bin/python benchmarks/bench_writers.py [--minutes 5] [--rate 1000]

Every writer gets the same sensor_msgs/msg/Imu messages (``--minutes`` at ``--rate``: specific force with
noise, frame imu_link, no orientation; stamps 1 ms apart) on one topic, and writes an MCAP file with
zstd-compressed chunks, each at its library's default level (ours 1, as make_bag; mcap and rosbags 3):

  (1) ours, from columns: ``BagWriter.write_aligned`` in blocks of 20 000 samples (the CDR is encoded
      straight into the MCAP records; make_bag's and process's path);
  (2) ours, pre-serialized: ``BagWriter.write_batch`` of the same bytes as an (n, size) array;
  (3) ours at zstd level 3, as (1), for the share of the compression level;
  (4) mcap ``Writer`` (mcap's own), ``add_message`` per message with the pre-serialized bytes, its defaults
      (chunk CRCs on); (5) the same with ``enable_crcs=False`` (chunk CRCs off, as ours and rosbag2's);
  (6) mcap-ros2-support ``Writer.write_message`` per message from a dict (it serializes each message);
  (7) rosbags' rosbag2 ``Writer`` (MCAP storage, ``CompressionMode.STORAGE``), pre-serialized bytes;
  (8) rosbags per message: build the rosbags message, ``serialize_cdr``, write (benchmarks/bench_bags.py).

The timed part is what a caller of each writer pays: opening, every write call, closing (and for (6) and
(8) building each message); the serialized bytes of (2), (4), (5) and (7) are made beforehand. Printed per
writer: wall time, messages per second, the time per hour of 1 kHz IMU (scaled), the ratio to (1), the
file size and the message count read back from the file's summary. The load average before and after is
printed too: on a shared machine compare the ratios of one run, not absolute times.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from benchmarks.bench_bags import _rosbags_per_message, _rosbags_preserialized, _serialize_all
from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS
from seated_occupant.io.bag_writer import BagWriter, TopicSpec

if TYPE_CHECKING:
    from collections.abc import Callable

IMU = "sensor_msgs/msg/Imu"
BLOCK = 20_000
START_NS = 1_767_225_600_000_000_000  # 2026-01-01T00:00:00Z, make_bag's default first stamp


def _ours_columns(out: Path, stamps: np.ndarray, accel: np.ndarray, level: int) -> float:
    start = time.perf_counter()
    with BagWriter(out, compression="zstd", compression_level=level) as bag:
        bag.add_topic(TopicSpec("imu", IMU, offered_qos=(SENSOR_DATA_QOS,)))
        for a in range(0, stamps.shape[0], BLOCK):
            bag.write_aligned(stamps[a : a + BLOCK], {"imu": ({
                "orientation_covariance.0": -1.0, "angular_velocity_covariance.0": -1.0,
                **{f"linear_acceleration.{ax}": accel[a : a + BLOCK, i] for i, ax in enumerate("xyz")}},
                {"header.frame_id": "imu_link"})})
    return time.perf_counter() - start


def _ours_preserialized(out: Path, stamps: np.ndarray, payloads: np.ndarray) -> float:
    start = time.perf_counter()
    with BagWriter(out, compression="zstd") as bag:
        bag.add_topic(TopicSpec("imu", IMU, offered_qos=(SENSOR_DATA_QOS,)))
        for a in range(0, stamps.shape[0], BLOCK):
            bag.write_batch({"imu": (stamps[a : a + BLOCK], payloads[a : a + BLOCK])})
    return time.perf_counter() - start


def _msgdef() -> str:
    from rosbags.typesys import Stores, get_typestore

    text: str = get_typestore(Stores.ROS2_JAZZY).generate_msgdef(IMU, ros_version=2)[0]
    return text


def _mcap_preserialized(out: Path, stamps: np.ndarray, payloads: list[bytes], *, crcs: bool) -> float:
    from mcap.writer import CompressionType, Writer

    start = time.perf_counter()
    with open(out, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD, enable_crcs=crcs)
        writer.start(profile="ros2", library="bench_writers")
        schema = writer.register_schema(name=IMU, encoding="ros2msg", data=_msgdef().encode())
        channel = writer.register_channel(topic="/imu", message_encoding="cdr", schema_id=schema)
        for sequence, (stamp, data) in enumerate(zip(stamps.tolist(), payloads, strict=True)):
            writer.add_message(channel, log_time=stamp, data=data, publish_time=stamp, sequence=sequence)
        writer.finish()
    return time.perf_counter() - start


def _mcap_ros2(out: Path, stamps: np.ndarray, accel: np.ndarray) -> float:
    from mcap_ros2.writer import Writer

    no_cov = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    cov = [0.0] * 9
    start = time.perf_counter()
    with open(out, "wb") as stream:
        writer = Writer(stream)
        schema = writer.register_msgdef(IMU, _msgdef())
        for sequence, (stamp, (ax, ay, az)) in enumerate(zip(stamps.tolist(), accel.tolist(), strict=True)):
            sec, nanosec = divmod(stamp, 1_000_000_000)
            writer.write_message("/imu", schema, {
                "header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": "imu_link"},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 0.0}, "orientation_covariance": no_cov,
                "angular_velocity": {"x": 0.0, "y": 0.0, "z": 0.0}, "angular_velocity_covariance": no_cov,
                "linear_acceleration": {"x": ax, "y": ay, "z": az}, "linear_acceleration_covariance": cov,
            }, log_time=stamp, publish_time=stamp, sequence=sequence)
        writer.finish()
    return time.perf_counter() - start


def _mcap_file(out: Path) -> Path:
    return out if out.is_file() else next(out.glob("*.mcap"))


def _messages_in(out: Path) -> int:
    from mcap.reader import make_reader

    with open(_mcap_file(out), "rb") as stream:
        summary = make_reader(stream).get_summary()
    return 0 if summary is None or summary.statistics is None else summary.statistics.message_count


def _load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=5.0, help="minutes of IMU messages (default 5)")
    parser.add_argument("--rate", type=float, default=1000.0, help="IMU rate, Hz (default 1000)")
    args = parser.parse_args()
    n = int(round(args.minutes * 60.0 * args.rate))
    stamps = START_NS + np.round(np.arange(n) * (1e9 / args.rate)).astype(np.int64)
    rng = np.random.default_rng(0)
    accel = rng.normal(0.0, 0.5, (n, 3)) + np.array([0.0, 0.0, 9.80665])
    rows = _serialize_all(stamps, accel)
    payloads = [bytes(r) for r in rows]
    array = np.frombuffer(b"".join(payloads), np.uint8).reshape(n, -1)
    hour = 3600.0 * args.rate / n  # scale to an hour of IMU at --rate
    print(f"{n} sensor_msgs/msg/Imu messages ({args.minutes:g} min at {args.rate:g} Hz, {array.shape[1]} B each), "
          f"zstd chunks; load average before {_load()} (1/5/15 min), {os.cpu_count()} cores")
    work = Path(tempfile.mkdtemp(prefix="bench_writers-"))
    def runs(k: int) -> list[tuple[str, str, Callable[[Path], float]]]:
        """The eight writers over the first ``k`` messages."""
        t, a, b, m = stamps[:k], accel[:k], payloads[:k], array[:k]
        return [
            ("(1) ours, columns (write_aligned)", "ours_columns", lambda p: _ours_columns(p, t, a, 1)),
            ("(2) ours, pre-serialized (write_batch)", "ours_bytes", lambda p: _ours_preserialized(p, t, m)),
            ("(3) ours, columns, zstd level 3", "ours_level3", lambda p: _ours_columns(p, t, a, 3)),
            ("(4) mcap Writer, pre-serialized, defaults", "mcap.mcap",
             lambda p: _mcap_preserialized(p, t, b, crcs=True)),
            ("(5) mcap Writer, pre-serialized, no CRCs", "mcap_nocrc.mcap",
             lambda p: _mcap_preserialized(p, t, b, crcs=False)),
            ("(6) mcap-ros2 Writer, dict per message", "mcap_ros2.mcap", lambda p: _mcap_ros2(p, t, a)),
            ("(7) rosbags Writer, pre-serialized", "rosbags_bytes",
             lambda p: _rosbags_preserialized(p, t, b, compress=True)),
            ("(8) rosbags, message + serialize_cdr", "rosbags_messages",
             lambda p: _rosbags_per_message(p, t, a, compress=True)),
        ]

    results: dict[str, Any] = {}
    try:
        for _, name, run in runs(min(n, 2000)):  # warm-up, not timed: imports, type stores, first calls
            run(work / f"warm_{name}")
        print(f"{'writer':42s} {'time':>9s}  {'rate':>12s}  {'per hour':>16s}  {'ratio':>6s}  {'file':>9s}  read back")
        for label, name, run in runs(n):
            out = work / name
            seconds = run(out)
            size = _mcap_file(out).stat().st_size
            results[label] = seconds
            base = next(iter(results.values()))
            print(f"{label:42s} {seconds:7.2f} s  {n / seconds / 1e3:6.0f} k msg/s  {seconds * hour:7.1f} s per hour  "
                  f"x{seconds / base:5.1f}  {size / 1e6:6.1f} MB  {_messages_in(out)} messages", flush=True)
            shutil.rmtree(out, ignore_errors=True) if out.is_dir() else out.unlink()
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"load average after {_load()}")


if __name__ == "__main__":
    main()
