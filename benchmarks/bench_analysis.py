"""Speed of the paper's analyses (issue 9) against baselines run in the same process.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_analysis.py [--repeats 3] [--skip-sweep]

Prints:
  (1) posture and stiffness studies (every variant assembled, one batched eigen-analysis) against the same
      variants solved one ``scipy.linalg.eigh`` at a time, and the veering grid (62 x 62 x 3 assemblies);
  (2) the stepped-sine sweep with the paper's protocol: 3, 6, 9, 12 mm, 0.1-5 Hz in 0.1 Hz steps of 50 s,
      up and down (20 008 s simulated), in two processes against one process; x real time;
  (3) identification: stiffness (seat, backrest) to f1, f2 and damping to a synthetic STH with 2 % noise,
      and the paper's stiffness step from the Table 3 initial values (four groups, two frequencies).
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
import scipy.linalg

from benchmarks.timing import best_time
from seated_occupant.analysis.frf import frequency_responses
from seated_occupant.analysis.identify import IdentifySettings, identify_occupant
from seated_occupant.analysis.parametric import STIFFNESS_FACTORS, linear_matrices, posture_study, stiffness_study
from seated_occupant.analysis.sweep import SweepSettings, amplitude_sweep
from seated_occupant.analysis.veering import veering_study
from seated_occupant.io.targets import TargetCurve
from seated_occupant.occupant.linear import Output, linearize, natural_modes
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import ELEMENT_STIFFNESS_FIELDS, Backrest, OccupantParameters

PAPER = OccupantParameters(backrest=Backrest.FIXED)


def _one_at_a_time(variants: list[OccupantParameters]) -> np.ndarray:
    mass, stiffness, _ = linear_matrices(variants)
    return np.array([np.sqrt(np.abs(scipy.linalg.eigh(k, m, eigvals_only=True))) / (2 * math.pi)
                     for m, k in zip(mass, stiffness, strict=True)])


def bench_linear(repeats: int) -> None:
    posture = best_time(lambda: posture_study(PAPER), repeats)
    stiffness = best_time(lambda: stiffness_study(PAPER), repeats)
    n_posture = sum(s.values.size for s in posture_study(PAPER).values())
    n_stiffness = len(ELEMENT_STIFFNESS_FIELDS) * STIFFNESS_FACTORS.size
    variants = [PAPER.replace(**{name: getattr(PAPER, name) * f}) for name in ELEMENT_STIFFNESS_FIELDS
                for f in STIFFNESS_FACTORS]
    mass, stiff, _ = linear_matrices(variants)
    assemble = best_time(lambda: linear_matrices(variants), repeats)
    from seated_occupant.analysis.parametric import batched_modes

    batched = best_time(lambda: batched_modes(mass, stiff), repeats)
    looped = best_time(lambda: [scipy.linalg.eigh(k, m, eigvals_only=True) for m, k in zip(mass, stiff, strict=True)],
                       repeats)
    grid = np.unique(np.concatenate([np.linspace(1e-3, 2.0, 61), [1.0]]))
    veering = best_time(lambda: veering_study(PAPER, factors_k2=grid, factors_kt2=grid), 1)
    print("(1) linear studies")
    print(f"    posture, {n_posture} variants: {posture:.3f} s; stiffness, {n_stiffness} variants: {stiffness:.3f} s")
    print(f"    of which assembling the {n_stiffness} stiffness variants: {assemble:.3f} s")
    print(f"    eigen-analyses: batched {1e3 * batched:.2f} ms, one scipy eigh at a time {1e3 * looped:.2f} ms "
          f"({looped / batched:.1f} x)")
    print(f"    veering, {grid.size} x {grid.size} grid (x3 for the derivatives): {veering:.2f} s")


def bench_sweep() -> None:
    model = build_model(PAPER)
    settings = SweepSettings()
    cores = os.cpu_count() or 1
    start = time.perf_counter()
    parallel = amplitude_sweep(model, settings, workers=min(cores, 4))
    t_parallel = time.perf_counter() - start
    start = time.perf_counter()
    serial = amplitude_sweep(model, settings, workers=1)
    t_serial = time.perf_counter() - start
    same = all(np.array_equal(a.amplitudes["head_vertical"], b.amplitudes["head_vertical"])
               for a, b in zip(parallel.results, serial.results, strict=True))
    simulated = settings.simulated_s()
    print("(2) stepped-sine sweep, paper protocol")
    print(f"    {simulated:.0f} s simulated: {min(cores, 4)} processes {t_parallel:.1f} s "
          f"({simulated / t_parallel:.0f} x real time), 1 process {t_serial:.1f} s; "
          f"ratio {t_serial / t_parallel:.2f}; identical results: {same}")


def bench_identify(repeats: int) -> None:
    true = PAPER.replace(seat_spring_1_stiffness=75e3, seat_spring_2_stiffness=75e3, backrest_spring_3_stiffness=85e3,
                         backrest_spring_4_stiffness=85e3, seat_damper_1=1.1e3, seat_damper_2=1.1e3)
    linear = linearize(build_model(true))
    f = np.arange(0.5, 20.001, 0.1)
    noisy = np.abs(frequency_responses(linear, f, [Output.HEAD_VERTICAL])[0])
    noisy = noisy * (1 + 0.02 * np.random.default_rng(1).standard_normal(f.size))
    curve = TargetCurve(f, noisy, None, "synthetic")
    natural = natural_modes(linear).frequencies_hz[:2]
    settings = IdentifySettings(stiffness_groups=("seat", "backrest"))
    full = best_time(lambda: identify_occupant(PAPER, frequencies_hz=natural, curve=curve, settings=settings), repeats)
    seat_only = IdentifySettings(stiffness_groups=("seat",))
    peaks = best_time(lambda: identify_occupant(PAPER, curve=curve, settings=seat_only), repeats)
    paper = best_time(lambda: identify_occupant(PAPER, frequencies_hz=[4.2, 7.5],
                                                settings=IdentifySettings(start_from_paper_initial=True)), repeats)
    print("(3) identification")
    print(f"    f1, f2 and a 196-point STH (2 groups + 2 dampers): {full:.2f} s; targets from the curve peaks "
          f"(alternating steps): {peaks:.2f} s; paper's step 2 from Table 3 initial values: {paper:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-sweep", action="store_true")
    args = parser.parse_args()
    build_model(PAPER)  # numba kernels loaded before any timing
    bench_linear(args.repeats)
    if not args.skip_sweep:
        bench_sweep()
    bench_identify(args.repeats)


if __name__ == "__main__":
    main()
