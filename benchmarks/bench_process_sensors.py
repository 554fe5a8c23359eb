"""``process`` of a five-sensor bag against the same bag's floor alone, end to end (issue: within 2 x).

    python benchmarks/bench_process_sensors.py                    # 1 h bags, two alternating runs each
    python benchmarks/bench_process_sensors.py --minutes 5 --runs 1   # a quick check

Two bags of the same road-like floor signal, written with the package's BagWriter: ``one`` holds ``/imu``
(1 kHz) only; ``five`` holds the same ``/imu`` and ``/seat_imu``, ``/backrest_imu``, ``/feet_imu`` at
1 kHz and ``/head_imu`` at 200 Hz (scaled, noisy copies of the floor: the content does not change the cost
of the arithmetic), interleaved in 5 s pieces as a recorder interleaves them: ``process`` reads the topics
together in log-time order, so a bag whose chunks each span minutes of one topic would hold those minutes of
every topic at once. ``process`` runs as a user types it, on each bag in turn (one, five, one, five, ...
on this noisy machine); printed: the best wall time of each and their ratio, and each run's peak RSS.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_process_replay import _PRINT_PEAK, _peak_rss_mb  # the child's own peak RSS

T0_NS = 1_700_000_000_000_000_000
#: The extra sensors of the five-sensor bag: topic, rate (Hz), gain on the floor's vertical.
EXTRA = (("/seat_imu", 1000.0, 0.9), ("/backrest_imu", 1000.0, 0.5), ("/feet_imu", 1000.0, 1.0),
         ("/head_imu", 200.0, 0.7))


def write_bag(path: Path, seconds: float, *, five: bool) -> int:
    """The bench bag; returns the number of messages written."""
    from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS
    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    topics = (("/imu", 1000.0, 1.0), *(EXTRA if five else ()))
    written = 0
    with BagWriter(path, force=True) as bag:
        for topic, _, _ in topics:
            bag.add_topic(TopicSpec(topic, "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)))
        step_s = 5.0  # the topics interleaved in time, as a recorder writes them (each chunk spans seconds)
        for piece in range(int(np.ceil(seconds / step_s))):
            for index, (topic, rate, gain) in enumerate(topics):
                rng = np.random.default_rng(100 * piece + index)
                k = np.arange(int(round(piece * step_s * rate)), int(round(min(seconds, (piece + 1) * step_s) * rate)))
                t = k / rate
                z = 9.80665 + gain * (0.8 * np.sin(2 * np.pi * 4.0 * t) + 0.3 * rng.standard_normal(k.size))
                x = 0.2 * gain * np.sin(2 * np.pi * 1.5 * t) + 0.05 * rng.standard_normal(k.size)
                stamps = T0_NS + np.round(t * 1e9).astype(np.int64)
                bag.write_columns(topic, stamps, {"orientation.w": 1.0, "linear_acceleration.x": x,
                                                  "linear_acceleration.z": z},
                                  strings={"header.frame_id": topic.strip("/")})
                written += k.size
    return written


def run_process(bag: Path, out: Path) -> tuple[float, float]:
    """``process BAG --out OUT --force --no-plots``: wall time (s) and the child's peak RSS (MB)."""
    run = ("import runpy, sys\nsys.argv[0] = 'process'\n"
           "runpy.run_module('seated_occupant.cli.process', run_name='__main__')\n")
    cmd = [sys.executable, "-c", _PRINT_PEAK + run, str(bag), "--out", str(out), "--force", "--no-plots"]
    start = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=False)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        print(done.stdout)
        raise SystemExit(f"process {bag} failed (exit {done.returncode})")
    return elapsed, _peak_rss_mb(done.stdout)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0, help="bag length (default 60)")
    parser.add_argument("--runs", type=int, default=2, help="alternating runs of each bag (default 2)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench_sensors_") as tmp:
        work = Path(tmp)
        counts = {}
        for name in ("one", "five"):
            start = time.perf_counter()
            counts[name] = write_bag(work / name, args.minutes * 60.0, five=name == "five")
            took = time.perf_counter() - start
            print(f"wrote {name}: {counts[name]} messages ({args.minutes:g} min) in {took:.1f} s")
        times: dict[str, list[float]] = {"one": [], "five": []}
        for run in range(args.runs):
            for name in ("one", "five"):
                elapsed, peak = run_process(work / name, work / f"out_{name}")
                times[name].append(elapsed)
                print(f"run {run + 1} {name:4s}: {elapsed:7.1f} s, peak RSS {peak:.0f} MB")
        one, five = min(times["one"]), min(times["five"])
        print(f"process best: one sensor {one:.1f} s, five sensors {five:.1f} s: ratio five / one {five / one:.2f} "
              f"(target <= 2; messages {counts['five'] / counts['one']:.1f} x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
