"""Speed of the transmissibility estimators against a scipy.signal baseline run in the same process.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_transmissibility.py [--rate-hz 200] [--stream-s 600]
        [--record-s 3600]

Prints best-of-N wall times and ratios (baseline / ours; > 1 means ours is faster):
  batch      estimate_transmissibility on one window vs scipy csd + 2 x welch on the same window;
  streaming  a live stream pushed in small chunks, re-estimated every update interval, vs recomputing
             scipy csd + 2 x welch over the last window at the same instants;
  record     RecordTransmissibility over a whole 1 kHz record pushed in process's chunks (5000 samples,
             0.25 Hz) vs a plain numpy loop of Welch sums over the same chunks (what the process report
             used before it took the comfort module's estimator).
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.signal

from benchmarks.timing import best_time
from seated_occupant.comfort.transmissibility import (
    RecordTransmissibility,
    StreamingTransmissibility,
    TransmissibilitySettings,
    estimate_transmissibility,
)


def scipy_h1(seat: np.ndarray, head: np.ndarray, rate_hz: float, segment: int) -> np.ndarray:
    _, g_xy = scipy.signal.csd(seat, head, fs=rate_hz, nperseg=segment)
    _, g_xx = scipy.signal.welch(seat, fs=rate_hz, nperseg=segment)
    _, g_yy = scipy.signal.welch(head, fs=rate_hz, nperseg=segment)
    return g_xy / g_xx + 0.0 * g_yy


def numpy_welch_sums(seat: np.ndarray, head: np.ndarray, segment: int, chunk: int) -> int:
    """Symmetric-Hann Welch sums of |X|^2, |Y|^2 and conj(X) Y, 50 % overlap, fed chunk by chunk."""
    window = np.hanning(segment)
    sxx, syy = np.zeros(segment // 2 + 1), np.zeros(segment // 2 + 1)
    sxy = np.zeros(segment // 2 + 1, dtype=np.complex128)
    x, y, count, step = np.zeros(0), np.zeros(0), 0, segment // 2
    for i in range(0, seat.size, chunk):
        x, y = np.concatenate([x, seat[i : i + chunk]]), np.concatenate([y, head[i : i + chunk]])
        while x.size >= segment:
            fa = np.fft.rfft((x[:segment] - x[:segment].mean()) * window)
            fb = np.fft.rfft((y[:segment] - y[:segment].mean()) * window)
            sxx += np.abs(fa) ** 2
            syy += np.abs(fb) ** 2
            sxy += np.conj(fa) * fb
            count += 1
            x, y = x[step:], y[step:]
    return count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate-hz", type=float, default=200.0)
    parser.add_argument("--stream-s", type=float, default=600.0)
    parser.add_argument("--window-s", type=float, default=60.0)
    parser.add_argument("--update-s", type=float, default=5.0)
    parser.add_argument("--chunk-samples", type=int, default=4, help="samples per push (a ROS message batch)")
    parser.add_argument("--resolution-hz", type=float, default=0.125)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--record-s", type=float, default=3600.0, help="whole record at 1 kHz (record section)")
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


    record_rate, record_chunk = 1000.0, 5000
    record_settings = TransmissibilitySettings(resolution_hz=0.25)
    n = int(args.record_s * record_rate)
    seat = rng.standard_normal(n)
    b, a = scipy.signal.butter(2, [3.0, 8.0], "bandpass", fs=record_rate)
    head = scipy.signal.lfilter(b, a, seat) + 0.1 * rng.standard_normal(n)

    def run_record() -> int:
        record = RecordTransmissibility(record_rate, settings=record_settings)
        for i in range(0, n, record_chunk):
            record.push(seat[i : i + record_chunk], head[i : i + record_chunk])
        estimate = record.estimate()
        return 0 if estimate is None else estimate.n_averages

    segments = run_record()
    repeats = max(1, min(args.repeats, 3))
    ours = best_time(run_record, repeats)
    base = best_time(lambda: numpy_welch_sums(seat, head, 4000, record_chunk), repeats)
    print(f"record    {args.record_s:g} s at 1000 Hz in chunks of {record_chunk}, {segments} segments of 4000: "
          f"ours {ours:.3f} s, numpy Welch-sum loop {base:.3f} s, ratio {base / ours:.2f}")


if __name__ == "__main__":
    main()
