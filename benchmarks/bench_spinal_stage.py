"""Cost of the live spinal-dose stage per sample, in the node's pipeline and in ``process``: with and without it.

Run from the repository root: PYTHONPATH=. .venv/bin/python benchmarks/bench_spinal_stage.py [--rounds 5]

One process, the two variants alternating round by round (``without`` drops the ``spinal_dose`` row of
``live.stages.STAGES``, the only difference); CPU time (``time.process_time``) per input sample, the median
over the rounds. On a loaded machine the difference of two whole runs is noisy (several %), so the runs
with the stage also time the stage's own calls (its grid blocks, snapshots and the offline result, the
emission of its topic included) in the same run: ``stage us`` and its share of the run. The input is a
seat-floor IMU at 1 kHz (specific force): 1 m/s^2 r.m.s. vertical noise and a 12 m/s^2, 30 ms half-sine
every 2 s, the node's default settings (the occupant model runs).

  node 1 by 1    LivePipeline.push per sample, as the node's subscription callback does (20 s of input)
  node burst 64  LivePipeline.push_many of 64 samples, as the node takes a queue
  process        push_columns in chunks of 5000 with keep_records (what process_bag does), 10 min of input,
                 and at the end pipeline.spinal_dose(): Formula 2 in blocks (comfort/spinal_blocks.py) included
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.limits import STANDARD_GRAVITY_MPS2
from seated_occupant.live import emission, stages
from seated_occupant.live.pipeline import LivePipeline, warm_up
from seated_occupant.live.snapshots import SpinalSnapshot
from seated_occupant.live.spinal_stage import SpinalStage

if TYPE_CHECKING:
    from collections.abc import Callable

WITH = stages.STAGES
WITHOUT = tuple(spec for spec in stages.STAGES if spec.name != "spinal_dose")
_stage_s = [0.0]


def _timed(cls: type, name: str, only: type | None = None) -> None:
    """Wrap ``cls.name`` so that its CPU time adds to ``_stage_s`` (for ``only``: when its first argument is
    of that type, e.g. the emitter's spinal snapshots)."""
    original = getattr(cls, name)

    def wrapper(self: object, *args: object, **kwargs: object) -> object:
        if only is not None and not isinstance(args[0], only):
            return original(self, *args, **kwargs)
        start = time.process_time()
        try:
            return original(self, *args, **kwargs)
        finally:
            _stage_s[0] += time.process_time() - start

    setattr(cls, name, wrapper)


for _name in ("take_block", "end_segment", "snapshot", "result"):
    _timed(SpinalStage, _name)
_timed(emission.Emitter, "emit", SpinalSnapshot)


def _input(seconds: float, fs: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    n = int(seconds * fs)
    t = np.arange(n) / fs
    rng = np.random.default_rng(0)
    accel = np.zeros((n, 3))
    accel[:, 2] = STANDARD_GRAVITY_MPS2 + rng.normal(0.0, 1.0, n)
    phase = t % 2.0
    shock = (phase >= 1.0) & (phase <= 1.03)
    accel[shock, 2] += 12.0 * np.sin(np.pi * (phase[shock] - 1.0) / 0.03)
    return (1_000_000_000 + np.round(t * 1e9)).astype(np.int64), accel


def _one_by_one(stamps: np.ndarray, accel: np.ndarray) -> None:
    pipeline = LivePipeline()
    rows = accel.tolist()
    for k, stamp in enumerate(stamps.tolist()):
        pipeline.push(stamp, *rows[k])


def _bursts(stamps: np.ndarray, accel: np.ndarray) -> None:
    pipeline = LivePipeline()
    for k in range(0, stamps.size, 64):
        pipeline.push_many(stamps[k:k + 64], accel[k:k + 64])


def _process(stamps: np.ndarray, accel: np.ndarray) -> None:
    pipeline = LivePipeline(keep_records=True)
    for k in range(0, stamps.size, 5000):
        pipeline.push_columns(stamps[k:k + 5000], accel[k:k + 5000])
    pipeline.metrics()
    pipeline.spinal_dose()


def _cpu_us_per_sample(run: Callable[[np.ndarray, np.ndarray], None], stamps: np.ndarray, accel: np.ndarray,
                       table: tuple[stages.StageSpec, ...]) -> tuple[float, float]:
    """CPU us per sample of the run and of the stage's own calls in it."""
    stages.STAGES = table
    _stage_s[0] = 0.0
    try:
        start = time.process_time()
        run(stamps, accel)
        return 1e6 * (time.process_time() - start) / stamps.size, 1e6 * _stage_s[0] / stamps.size
    finally:
        stages.STAGES = WITH


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    warm_up()
    cases = [("node 1 by 1", _one_by_one, _input(20.0)), ("node burst 64", _bursts, _input(20.0)),
             ("process", _process, _input(600.0))]
    print(f"{'case':<15}{'without us':>12}{'with us':>10}{'rise':>8}{'stage us':>10}{'share':>8}   (CPU per input "
          f"sample, median of {args.rounds} alternating rounds)")
    for name, run, (stamps, accel) in cases:
        without, with_, own = [], [], []
        for _ in range(args.rounds):
            without.append(_cpu_us_per_sample(run, stamps, accel, WITHOUT)[0])
            total, stage = _cpu_us_per_sample(run, stamps, accel, WITH)
            with_.append(total)
            own.append(stage)
        a, b, c = statistics.median(without), statistics.median(with_), statistics.median(own)
        print(f"{name:<15}{a:>12.3f}{b:>10.3f}{100 * (b / a - 1):>7.1f} %{c:>10.3f}{100 * c / b:>7.1f} %")


if __name__ == "__main__":
    main()
