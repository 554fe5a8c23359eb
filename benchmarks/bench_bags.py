"""Speed of make_bag (synthetic IMU + ground truth into MCAP) against rosbags per-message baselines, same run.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_bags.py [--hours 1] [--baseline-s 600] [--rate 1000]

Prints:
  (1) ours: the make_bag path for an ISO 8608 class C road at 20 m/s through the IRI Golden Car, ``--hours``
      at ``--rate``: signal generation (road, quarter car, IMU model with noise) and the bag write
      (vectorised CDR, MCAP records built with numpy, zstd level 1 in two threads, metadata.yaml) of the
      IMU and its five ground-truth/speed topics, 6 messages per sample; wall time, messages per second;
  (2) baseline, rosbags per message: for ``--baseline-s`` of the same IMU data, a plain loop building each
      sensor_msgs/msg/Imu with rosbags' types, ``serialize_cdr`` and rosbags' Writer (MCAP storage), IMU
      alone, scaled to the hour of (1);
  (3) baseline, pre-serialized: the same rosbags Writer given bytes serialized beforehand (the write alone);
  ratios of (2) and (3), per hour, to (1) with six times the messages;
  (4) reading it back: ``AccelerationReader`` over the whole /imu topic of (1) (indexed chunks, vectorised
      CDR decoding), against rosbags' AnyReader deserializing each /imu message of the same bag for
      ``--baseline-s`` (scaled to the hour); peak RSS of the process.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS
from seated_occupant.io.bag_writer import BagWriter, TopicSpec
from seated_occupant.synthetic import roads, signals
from seated_occupant.synthetic.bag import DEFAULT_START_NS, ImuModel, write_signal_bag


def _rosbags_writer(out: Path, *, compress: bool) -> Any:
    """rosbags' rosbag2 Writer (MCAP storage), its chunks zstd-compressed if ``compress`` (rosbags' default level)."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    if compress:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    return writer


def _rosbags_per_message(out: Path, stamps: np.ndarray, accel: np.ndarray, *, compress: bool = False) -> float:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    imu_t, header_t, time_t = store.types["sensor_msgs/msg/Imu"], store.types["std_msgs/msg/Header"], \
        store.types["builtin_interfaces/msg/Time"]
    quat_t, vec_t = store.types["geometry_msgs/msg/Quaternion"], store.types["geometry_msgs/msg/Vector3"]
    no_cov = np.array([-1.0, 0, 0, 0, 0, 0, 0, 0, 0])
    cov = np.zeros(9)
    start = time.perf_counter()
    with _rosbags_writer(out, compress=compress) as writer:
        conn = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=store)
        for stamp, (ax, ay, az) in zip(stamps.tolist(), accel.tolist(), strict=True):
            sec, nsec = divmod(stamp, 1_000_000_000)
            msg = imu_t(header=header_t(stamp=time_t(sec=sec, nanosec=nsec), frame_id="imu_link"),
                        orientation=quat_t(x=0.0, y=0.0, z=0.0, w=0.0), orientation_covariance=no_cov,
                        angular_velocity=vec_t(x=0.0, y=0.0, z=0.0), angular_velocity_covariance=no_cov,
                        linear_acceleration=vec_t(x=ax, y=ay, z=az), linear_acceleration_covariance=cov)
            writer.write(conn, stamp, store.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
    return time.perf_counter() - start


def _rosbags_preserialized(out: Path, stamps: np.ndarray, payloads: list[bytes], *, compress: bool = False) -> float:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    start = time.perf_counter()
    with _rosbags_writer(out, compress=compress) as writer:
        conn = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=store)
        for stamp, data in zip(stamps.tolist(), payloads, strict=True):
            writer.write(conn, stamp, data)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--rate", type=float, default=1000.0)
    parser.add_argument("--baseline-s", type=float, default=600.0, help="seconds of IMU data for the baselines")
    parser.add_argument("--keep", type=Path, default=None, help="keep our bag here (default: a temporary folder)")
    args = parser.parse_args()
    duration = args.hours * 3600.0
    work = Path(tempfile.mkdtemp(prefix="bench_bags-"))
    try:
        # (1) ours, the make_bag path.
        t0 = time.perf_counter()
        rng = np.random.default_rng(0)
        spec = roads.RoadSpec(roads.class_gd0("C"))
        sig = signals.drive([signals.Segment(20.0 * duration, spec, 20.0)], rate_hz=args.rate, rng=rng)
        imu = ImuModel(noise_std_mps2=0.01)
        t1 = time.perf_counter()
        out = args.keep or work / "ours"
        write_signal_bag(str(out), sig, imu, rng=rng, custom_data={"benchmark": "bench_bags"}, force=True)
        t2 = time.perf_counter()
        n = sig.acceleration.shape[0]
        size = sum(f.stat().st_size for f in out.iterdir())
        ours_s = t2 - t0
        print(f"(1) ours: {duration:g} s at {args.rate:g} Hz = {n} samples x 6 topics = {6 * n} messages, "
              f"{size / 1e6:.0f} MB (zstd 1)")
        print(f"    signal {t1 - t0:6.2f} s   write {t2 - t1:6.2f} s   total {ours_s:6.2f} s   "
              f"({6 * n / (t2 - t1) / 1e6:.2f} M messages/s written)")

        # (1b) ours, the IMU topic alone (like for like with the baselines).
        all_stamps = DEFAULT_START_NS + np.round(np.arange(n) * (1e9 / args.rate)).astype(np.int64)
        readings = imu.read(sig.acceleration, np.random.default_rng(1))
        start = time.perf_counter()
        with BagWriter(work / "ours_imu", compression="zstd") as bag:
            bag.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)))
            for a in range(0, n, 20_000):
                bag.write_aligned(all_stamps[a : a + 20_000], {"imu": ({
                    "orientation_covariance.0": -1.0, "angular_velocity_covariance.0": -1.0,
                    **{f"linear_acceleration.{ax}": readings[a : a + 20_000, i] for i, ax in enumerate("xyz")}},
                    {"header.frame_id": "imu_link"})})
        imu_only_s = time.perf_counter() - start
        del readings, all_stamps
        print(f"(1b) ours, /imu alone from the same samples: write {imu_only_s:6.2f} s")

        # Baselines on the first --baseline-s of the same IMU data, IMU topic only.
        nb = min(n, int(round(args.baseline_s * args.rate)))
        stamps = DEFAULT_START_NS + np.round(np.arange(nb) * (1e9 / args.rate)).astype(np.int64)
        accel = imu.read(sig.acceleration[:nb], np.random.default_rng(1))
        del sig
        per_message = _rosbags_per_message(work / "base_a", stamps, accel)
        with_bytes = [bytes(m) for m in _serialize_all(stamps, accel)]
        preserialized = _rosbags_preserialized(work / "base_b", stamps, with_bytes)
        scale = n / nb
        print(f"(2) rosbags per message (build + serialize_cdr + Writer), IMU only: {per_message:6.2f} s for "
              f"{nb} messages = {per_message * scale:7.1f} s per {duration:g} s of IMU")
        print(f"(3) rosbags Writer, pre-serialized bytes, IMU only:              {preserialized:6.2f} s for "
              f"{nb} messages = {preserialized * scale:7.1f} s per {duration:g} s of IMU")
        print(f"ratios per {duration:g} s: baseline (2) / ours = {per_message * scale / ours_s:5.1f} x, "
              f"(3) / ours = {preserialized * scale / ours_s:5.1f} x (ours writes 6 topics, the baselines 1); "
              f"/imu alone: (2) / (1b) = {per_message * scale / imu_only_s:5.1f} x, "
              f"(3) / (1b) = {preserialized * scale / imu_only_s:5.1f} x")
        # (4) reading our bag back.
        from rosbags.highlevel import AnyReader

        from seated_occupant.io.accel_reader import AccelerationReader

        start = time.perf_counter()
        total, checksum = 0, 0.0
        for chunk in AccelerationReader(out, "/imu", chunk_size=10_000):
            total += chunk.values.shape[0]
            checksum += float(chunk.values[:, 2].sum())
        read_s = time.perf_counter() - start
        start = time.perf_counter()
        count = 0
        with AnyReader([out]) as reader:
            imu_conns = [c for c in reader.connections if c.topic == "/imu"]
            for connection, _, raw in reader.messages(connections=imu_conns):
                msg: Any = reader.deserialize(raw, connection.msgtype)
                checksum -= msg.linear_acceleration.z
                count += 1
                if count >= nb:
                    break
        any_s = time.perf_counter() - start
        print(f"(4) read /imu back: AccelerationReader {read_s:6.2f} s for {total} samples; rosbags AnyReader + "
              f"deserialize {any_s:6.2f} s for {count} = {any_s * total / count:7.1f} s per {duration:g} s; "
              f"ratio {any_s * total / count / read_s:5.1f} x")
        target = 30.0 * args.hours
        print(f"target: 1 h of 1 kHz IMU with ground truth in <= 30 s: {ours_s:.1f} s per {duration:g} s "
              f"({'met' if ours_s <= target else 'NOT met'})")
        print(f"peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _serialize_all(stamps: np.ndarray, accel: np.ndarray) -> list[memoryview]:
    from seated_occupant.codec import cdr

    layout = cdr.fixed_layout("sensor_msgs/msg/Imu", {"header.frame_id": "imu_link"})
    rows = cdr.encode(layout, stamps.shape[0], {"header.stamp": stamps, "linear_acceleration.x": accel[:, 0],
                                                "linear_acceleration.y": accel[:, 1],
                                                "linear_acceleration.z": accel[:, 2]})
    return [memoryview(r) for r in rows]


if __name__ == "__main__":
    main()
