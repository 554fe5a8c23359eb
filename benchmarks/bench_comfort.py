"""Speed of the ISO 2631-1 weighting and metrics, against scipy.signal baselines run in the same process.

Run from the repository root: PYTHONPATH=. .venv/bin/python benchmarks/bench_comfort.py [--hours 1] [--rate-hz 1000]

Prints best-of-N wall times, the real-time factor and ratios (baseline / ours; > 1 means ours is faster):
  batch      x, y, z weighted (Wd, Wd, Wk) plus z with Wf, every metric (a_w, running r.m.s. and MTVV,
             VDV, peak, unweighted statistics) for the whole record, vs scipy sosfilt of the same four
             weightings alone (no metric). Target: 5000 x real time or faster.
  streaming  the same four channels fed in chunks of 100, 10 and 1 samples (three axes per sample):
             amortised cost per sample, through update() (allocates outputs) and update_into()
             (caller-owned buffers), vs one scipy sosfilt call per weighting per chunk. Each run
             includes the start-up (the first 1 s held back, then released at once).
             Target: 5 us per sample or less at chunks of 100.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.signal

from benchmarks.timing import best_time
from seated_occupant.comfort.metrics import ChannelSpec, WeightedMetricsStream
from seated_occupant.comfort.weighting import Weighting, design_weighting

CHANNELS = [ChannelSpec("x", 0, Weighting.WD), ChannelSpec("y", 1, Weighting.WD), ChannelSpec("z", 2, Weighting.WK),
            ChannelSpec("z (Wf)", 2, Weighting.WF)]




def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--rate-hz", type=float, default=1000.0)
    parser.add_argument("--stream-s", type=float, default=60.0, help="seconds of data for the chunk-of-1 and -10 runs")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    fs = args.rate_hz
    n = int(args.hours * 3600 * fs)
    rng = np.random.default_rng(0)
    data = rng.normal(scale=0.5, size=(n, 3)) + [0.0, 0.0, 9.81]
    designs = [design_weighting(c.weighting, fs) for c in CHANNELS]
    sos = [np.array(d.sos) for d in designs]  # writable copies: sosfilt refuses read-only arrays
    WeightedMetricsStream(fs, CHANNELS).update(data[:1000])  # compile (or load the numba cache)

    def ours_batch() -> None:
        WeightedMetricsStream(fs, CHANNELS).update(data, outputs=False)

    def ours_batch_outputs() -> None:
        WeightedMetricsStream(fs, CHANNELS).update(data)

    def scipy_batch() -> None:
        for c, s in zip(CHANNELS, sos, strict=True):
            scipy.signal.sosfilt(s, data[:, c.input_column])

    duration = n / fs
    t_ours = best_time(ours_batch, args.repeats)
    t_outputs = best_time(ours_batch_outputs, args.repeats)
    t_scipy = best_time(scipy_batch, args.repeats)
    print(f"batch: {args.hours:g} h at {fs:g} Hz, 3 axes, 4 weighted channels ({n} samples per axis)")
    print(f"  ours, metrics only        {t_ours:8.3f} s   {duration / t_ours:8.0f} x real time   "
          f"ratio vs scipy filters only {t_scipy / t_ours:5.2f}   "
          f"target 5000 x: {'met' if duration / t_ours >= 5000 else 'MISSED'}")
    print(f"  ours, + weighted/running  {t_outputs:8.3f} s   {duration / t_outputs:8.0f} x real time   "
          f"ratio vs scipy filters only {t_scipy / t_outputs:5.2f}")
    print(f"  scipy sosfilt x4 (no metrics) {t_scipy:8.3f} s   {duration / t_scipy:8.0f} x real time")

    print("streaming: amortised cost per sample (three axes, four weighted channels, every metric)")
    for chunk in (100, 10, 1):
        samples = n if chunk == 100 else min(n, int(args.stream_s * fs) // (10 if chunk == 1 else 1))
        part = data[:samples]
        starts = range(0, samples - chunk + 1, chunk)
        chunks = [np.ascontiguousarray(part[i:i + chunk]) for i in starts]
        used = len(chunks) * chunk

        def ours_update(chunks: list[np.ndarray] = chunks) -> None:
            stream = WeightedMetricsStream(fs, CHANNELS)
            for block in chunks:
                stream.update(block)

        # The chunk that fills the 1 s start window releases the whole window: room for it once.
        rows = chunk + WeightedMetricsStream(fs, CHANNELS).start_window_samples
        weighted = np.empty((rows, len(CHANNELS)))
        running = np.empty_like(weighted)

        def ours_update_into(chunks: list[np.ndarray] = chunks, weighted: np.ndarray = weighted,
                             running: np.ndarray = running) -> None:
            stream = WeightedMetricsStream(fs, CHANNELS)
            for block in chunks:
                stream.update_into(block, weighted, running)

        def scipy_chunks(chunks: list[np.ndarray] = chunks) -> None:
            states = [np.zeros((s.shape[0], 2)) for s in sos]
            for block in chunks:
                for c, s, zi in zip(CHANNELS, sos, states, strict=True):
                    _, zi[:] = scipy.signal.sosfilt(s, block[:, c.input_column], zi=zi)

        repeats = args.repeats if chunk == 100 else 1
        t_update = best_time(ours_update, repeats) / used * 1e6
        t_into = best_time(ours_update_into, repeats) / used * 1e6
        t_base = best_time(scipy_chunks, 1) / used * 1e6
        verdict = f"   target 5 us: {'met' if t_update <= 5 else 'MISSED'}" if chunk == 100 else ""
        print(f"  chunk {chunk:3d}: update {t_update:7.3f} us   update_into {t_into:7.3f} us   "
              f"scipy sosfilt x4 (filters only) {t_base:7.3f} us   ratio {t_base / t_update:6.1f}{verdict}")


if __name__ == "__main__":
    main()
