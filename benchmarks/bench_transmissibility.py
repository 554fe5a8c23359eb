"""Speed of the transmissibility estimators against a scipy.signal baseline run in the same process.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_transmissibility.py [--rate-hz 200] [--stream-s 600]

Prints best-of-N wall times and ratios (baseline / ours; > 1 means ours is faster):
  batch      estimate_transmissibility on one window vs scipy csd + 2 x welch on the same window;
  streaming  a live stream pushed in small chunks, re-estimated every update interval, vs recomputing
             scipy csd + 2 x welch over the last window at the same instants.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.signal

from benchmarks.timing import best_time
from seated_occupant.comfort.transmissibility import (
    StreamingTransmissibility,
    TransmissibilitySettings,
    estimate_transmissibility,
)


def scipy_h1(seat: np.ndarray, head: np.ndarray, rate_hz: float, segment: int) -> np.ndarray:
    _, g_xy = scipy.signal.csd(seat, head, fs=rate_hz, nperseg=segment)
    _, g_xx = scipy.signal.welch(seat, fs=rate_hz, nperseg=segment)
    _, g_yy = scipy.signal.welch(head, fs=rate_hz, nperseg=segment)
    return g_xy / g_xx + 0.0 * g_yy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate-hz", type=float, default=200.0)
    parser.add_argument("--stream-s", type=float, default=600.0)
    parser.add_argument("--window-s", type=float, default=60.0)
    parser.add_argument("--update-s", type=float, default=5.0)
    parser.add_argument("--chunk-samples", type=int, default=4, help="samples per push (a ROS message batch)")
    parser.add_argument("--resolution-hz", type=float, default=0.125)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    rate = args.rate_hz
    settings = TransmissibilitySettings(resolution_hz=args.resolution_hz)
    segment = settings.segment_plan(rate).segment_samples
    rng = np.random.default_rng(0)
    n = int(args.stream_s * rate)
    seat = rng.standard_normal(n)
    b, a = scipy.signal.butter(2, [3.0, 8.0], "bandpass", fs=rate)
    head = scipy.signal.lfilter(b, a, seat) + 0.1 * rng.standard_normal(n)

    window = int(args.window_s * rate)
    ours = best_time(
        lambda: estimate_transmissibility(seat[:window], head[:window], rate, settings=settings), args.repeats
    )
    base = best_time(lambda: scipy_h1(seat[:window], head[:window], rate, segment), args.repeats)
    print(f"batch     {args.window_s:g} s at {rate:g} Hz, {segment}-sample segments: "
          f"ours {ours * 1e3:.3f} ms, scipy {base * 1e3:.3f} ms, ratio {base / ours:.2f}")

    chunk = args.chunk_samples

    def run_stream() -> list[tuple[int, int]]:
        stream = StreamingTransmissibility(
            rate, settings=settings, window_s=args.window_s, update_interval_s=args.update_s
        )
        windows = []
        for i in range(0, n, chunk):
            update = stream.push(seat[i : i + chunk], head[i : i + chunk])
            if update is not None:
                windows.append((update.start_sample, update.stop_sample))
        return windows

    windows = run_stream()

    def run_baseline() -> None:
        # The same windows at the same instants, each recomputed from its samples.
        for start, stop in windows:
            scipy_h1(seat[start:stop], head[start:stop], rate, segment)

    ours = best_time(run_stream, args.repeats)
    base = best_time(run_baseline, args.repeats)
    pushes = -(-n // chunk)
    print(f"streaming {args.stream_s:g} s in {pushes} pushes of {chunk} samples, window {args.window_s:g} s, "
          f"{len(windows)} updates: ours {ours * 1e3:.1f} ms ({ours / pushes * 1e6:.1f} us/push), "
          f"scipy recompute of the same windows {base * 1e3:.1f} ms (pushes not counted), ratio {base / ours:.2f}")


if __name__ == "__main__":
    main()
