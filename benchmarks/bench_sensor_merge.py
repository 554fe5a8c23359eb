"""Cost of the extra sensors (issue 18) against the floor alone, run in the same process.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sensor_merge.py [--seconds 20] [--bag-seconds 120] [--repeats 3]

Prints:
  (1) the live pipeline: us per floor sample with the floor alone and with four more 1 kHz sensors (seat,
      backrest, feet, head, each an Imu with its gyro), one message at a time and in chunks of 100 and 5000;
  (2) ``process_bag`` of a make_bag bag with the four sensors (head at 200 Hz) against a bag of the floor
      alone of the same length (the issue's aim: within 2 x).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.timing import best_time
from seated_occupant.cli import make_bag
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.offline.bag_process import ProcessOptions, process_bag

T0 = 1_700_000_000_000_000_000
FOUR = LiveSettings(seat_input_type="imu", backrest_input_type="imu", feet_input_type="imu", head_input_type="imu")


def _pipeline_us(settings: LiveSettings, n: int, chunk: int) -> float:
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    accel = np.zeros((n, 3))
    accel[:, 2] = 9.80665 + np.sin(2 * np.pi * 4.0 * np.arange(n) / 1000.0)
    gyro = np.zeros((n, 3))
    pipeline = LivePipeline(settings)
    start = time.perf_counter()
    if chunk:
        for a in range(0, n, chunk):
            pipeline.push_columns(stamps[a:a + chunk], accel[a:a + chunk])
            for sensor in settings.extra_sensors:
                pipeline.push_sensor_columns(sensor, stamps[a:a + chunk], accel[a:a + chunk],
                                             angular_velocity=gyro[a:a + chunk])
    else:
        for k in range(n):
            pipeline.push(int(stamps[k]), *accel[k])
            for sensor in settings.extra_sensors:
                pipeline.push_sensor(sensor, int(stamps[k]), *accel[k], angular_velocity=gyro[k])
    return (time.perf_counter() - start) / n * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="pipeline input, s at 1 kHz")
    parser.add_argument("--bag-seconds", type=int, default=120, help="bag length, s")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    n = int(args.seconds * 1000)
    _pipeline_us(FOUR, 2000, 100)  # compile and warm
    print(f"(1) live pipeline, {args.seconds:g} s at 1 kHz, us per floor sample (best of {args.repeats})")
    for chunk in (0, 100, 5000):
        alone = min(_pipeline_us(LiveSettings(), n, chunk) for _ in range(args.repeats))
        five = min(_pipeline_us(FOUR, n, chunk) for _ in range(args.repeats))
        what = "one at a time" if not chunk else f"chunks of {chunk}"
        print(f"    {what:<15} floor alone {alone:7.1f}   five sensors {five:7.1f}   ratio {five / alone:5.2f}")
    with tempfile.TemporaryDirectory() as folder:
        one, five_bag = Path(folder) / "one", Path(folder) / "five"
        common = ["--signal", "random", "--rms", "0.5", "--duration", str(args.bag_seconds), "--seed", "4", "--quiet"]
        make_bag.main([str(one), *common])
        make_bag.main([str(five_bag), *common, "--sensors", "seat,backrest,feet,head"])
        alone = best_time(lambda: process_bag(one, None, ProcessOptions(), provenance={}), args.repeats)
        both = best_time(lambda: process_bag(five_bag, None, ProcessOptions(), provenance={}), args.repeats)
        print(f"(2) process_bag, {args.bag_seconds} s bags (no output bag): floor alone {alone:.2f} s, five sensors "
              f"{both:.2f} s, ratio {both / alone:.2f}")


if __name__ == "__main__":
    main()
