"""Process and replay benchmark (make_bag has bench_bags.py): ``process`` of 1 h of 1 kHz IMU; replay timing.

    python benchmarks/bench_process_replay.py                  # both parts
    python benchmarks/bench_process_replay.py --only replay --replay-seconds 30
    python benchmarks/bench_process_replay.py --only process --hours 1

process: end-to-end wall time (read, model, metrics, write every output at full rate) and the peak RSS of
the worker, against a baseline in the same run: rosbags' AnyReader reading and deserializing every
message of the same bag (no model). Target: 60 s per hour of 1 kHz input, peak RSS under 300 MB.

replay: publish-time error (actual publish time minus the scheduled time from the bag's log times)
p50 / p99 / max over a 1 kHz IMU bag, against a baseline in the same run: the same schedule kept by the
same sleep without publishing (the timer floor of this machine). Replay runs over real DDS with a
subscriber attached (ROS_DOMAIN_ID from the environment; set a private one).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

T0_NS = 1_700_000_000_000_000_000


def write_imu_bag(path: Path, seconds: float, rate_hz: float = 1000.0) -> int:
    """A road-like IMU bag (band-limited noise on z plus gravity) written with the package's BagWriter."""
    from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS
    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    n = int(round(seconds * rate_hz))
    rng = np.random.default_rng(8)
    with BagWriter(path, force=True) as bag:
        bag.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)))
        step = 600_000
        for start in range(0, n, step):
            k = np.arange(start, min(n, start + step))
            stamps = T0_NS + np.round(k * (1e9 / rate_hz)).astype(np.int64)
            z = 9.80665 + 0.8 * np.sin(2 * np.pi * 4.0 * k / rate_hz) + 0.3 * rng.standard_normal(k.size)
            bag.write_columns("/imu", stamps, {"orientation.w": 1.0, "linear_acceleration.z": z},
                              strings={"header.frame_id": "imu_link"})
    return n


def _percentiles(values: np.ndarray) -> str:
    p50, p99 = np.percentile(values, [50, 99]) * 1e6
    return f"p50 {p50:8.1f} us   p99 {p99:8.1f} us   max {values.max() * 1e6:8.1f} us"


def bench_replay(seconds: float, work: Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from seated_occupant.io.bag_reader import open_bag
    from seated_occupant.ros.replay import PlaybackStats, Player, ReplayOptions

    bag_path = work / "replay_bag"
    n = write_imu_bag(bag_path, seconds)
    # Baseline: the schedule kept by the same Event.wait sleep, nothing published.
    stop = threading.Event()
    errors = np.empty(n)
    wall0 = time.perf_counter()
    for k in range(n):
        target = wall0 + k * 1e-3
        remaining = target - time.perf_counter()
        if remaining > 0:
            stop.wait(remaining)
        errors[k] = time.perf_counter() - target
    print(f"baseline, sleep only      {n} ticks at 1 kHz: {_percentiles(errors)}")

    rclpy.init()
    node = rclpy.create_node("bench_replay")
    listener = rclpy.create_node("bench_listener")
    received = [0]
    listener.create_subscription(Imu, "/imu", lambda _: received.__setitem__(0, received[0] + 1),
                                 QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT))
    executor = SingleThreadedExecutor()
    executor.add_node(listener)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        player = Player(node, open_bag(bag_path), ReplayOptions(), stop=stop, note=print)
        deadline = time.monotonic() + 30
        while player.subscription_counts()["/imu"] == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        start = time.perf_counter()
        stats = player.play(PlaybackStats())
        elapsed = time.perf_counter() - start
        time.sleep(1.0)
        replay_errors = np.frombuffer(stats.timing_errors_s, dtype=np.float64)
        print(f"replay, publish over DDS  {stats.published} msgs at 1 kHz: {_percentiles(replay_errors)}")
        print(f"  played {seconds:g} s of bag time in {elapsed:.2f} s wall; subscriber received {received[0]} "
              f"(best-effort QoS as the bag offers); p99 ratio replay/baseline "
              f"{np.percentile(replay_errors, 99) / max(np.percentile(errors, 99), 1e-9):.2f}")
    finally:
        executor.shutdown()
        spinner.join(timeout=5)
        node.destroy_node()
        listener.destroy_node()
        rclpy.try_shutdown()


# The child's own high-water mark, printed at its exit: ru_maxrss of a child keeps the parent's peak from
# before the exec (here the bag generation), so os.wait4 would report the parent's 500 MB.
_PRINT_PEAK = ("import atexit\natexit.register(lambda: print('peak-rss-kB', [l.split()[1] for l in "
               "open('/proc/self/status') if l.startswith('VmHWM')][0], flush=True))\n")


def _peak_rss_mb(output: str) -> float:
    lines = [line for line in output.splitlines() if line.startswith("peak-rss-kB")]
    return int(lines[-1].split()[1]) / 1024.0 if lines else float("nan")


def bench_process(hours: float, work: Path) -> None:
    bag_path = work / "process_bag"
    start = time.perf_counter()
    n = write_imu_bag(bag_path, hours * 3600.0)
    print(f"wrote {n} IMU samples ({hours:g} h at 1 kHz) in {time.perf_counter() - start:.1f} s")

    code = ("import sys, time\nfrom rosbags.highlevel import AnyReader\nfrom pathlib import Path\n"
            "t = time.perf_counter(); n = 0\n"
            "with AnyReader([Path(sys.argv[1])]) as r:\n"
            "    for c, ts, raw in r.messages():\n"
            "        r.deserialize(raw, c.msgtype); n += 1\n"
            "print(n, time.perf_counter() - t)\n")
    baseline = subprocess.run([sys.executable, "-c", _PRINT_PEAK + code, str(bag_path)], stdout=subprocess.PIPE,
                              text=True, check=True)
    count, base_s = baseline.stdout.split()[:2]
    print(f"baseline, rosbags AnyReader deserialize-all: {count} messages in {float(base_s):.1f} s, "
          f"peak RSS {_peak_rss_mb(baseline.stdout):.0f} MB")

    out = work / "process_out"
    run = ("import runpy, sys\nsys.argv[0] = 'process'\n"
           "runpy.run_module('seated_occupant.cli.process', run_name='__main__')\n")
    cmd = [sys.executable, "-c", _PRINT_PEAK + run, str(bag_path), "--out", str(out), "--force"]
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert proc.stdout is not None
    output = proc.stdout.read()
    status = proc.wait()
    elapsed = time.perf_counter() - start
    if status != 0:
        print(output)
        raise SystemExit(f"process failed (wait status {status})")
    print(f"process end to end: {elapsed:.1f} s for {hours:g} h ({hours * 3600 / elapsed:.0f} x real time; "
          f"target <= {60 * hours:.0f} s); ratio to the AnyReader baseline {elapsed / float(base_s):.2f}")
    print(f"process peak RSS: {_peak_rss_mb(output):.0f} MB (aim < 300 MB; the imports and the compiled pipeline "
          "alone take about 250 MB)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=("process", "replay"))
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--replay-seconds", type=float, default=30.0)
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with tempfile.TemporaryDirectory(prefix="bench_bags_") as tmp:
        work = Path(tmp)
        if args.only in (None, "process"):
            bench_process(args.hours, work)
        if args.only in (None, "replay"):
            bench_replay(args.replay_seconds, work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
