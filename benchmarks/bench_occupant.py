"""Speed and accuracy of the occupant integrator against baselines run in the same process.

Run from the repository root:
    PYTHONPATH=. .venv/bin/python benchmarks/bench_occupant.py [--duration-s 600] [--slice-s 60] [--repeats 3]

Input: seat-floor vertical acceleration at 1 kHz of an ISO 8608 class C road (Gd(n0) = 256e-6 m^3 at
n0 = 0.1 cycle/m, waviness 2, spatial band 0.011-2.83 cycle/m, random phases) driven at 20 m/s through a
linear quarter car (sprung 400 kg on 20 kN/m and 1.5 kN s/m, unsprung 40 kg on a 200 kN/m tyre); the body
acceleration is the floor input. Same equations everywhere (``kernels.fast_accelerations`` plus the
third-order high-pass base states of :mod:`seated_occupant.occupant.integration`), same first-order hold.

Prints:
  (1) fast path: ``simulate_base_acceleration`` (Rosenbrock-W ROS2, 1 ms steps, full 34-column output
      table) on the whole record, best of N, and x real time;
  (2) baseline: a straightforward numba RK4 at 0.5 ms steps on the same equations, writing the same
      output table, best of N, and the ratio;
  (3) scipy LSODA on a slice: ``solve_ivp(method="LSODA")`` and, for reference, ``odeint`` (the same
      LSODA with its Fortran driver loop), each with an njit right-hand side that interpolates the input
      itself and the constant equilibrium Jacobian; (rtol, atol) chosen on the first 10 s as the cheapest
      setting whose error is not above the fast path's; time ratios against the fast path on the slice;
  (4) errors of head vertical acceleration on the slice against DOP853 (rtol 1e-10, atol 1e-12) restarted
      at every sample, so that the input's kinks fall on step boundaries (``scipy.integrate.ode``); that
      reference is itself checked against the package's ``reference_base_acceleration`` on a short piece;
  (5) streaming cost per sample: ``OccupantStepper.push`` one sample at a time and ``push_many`` in chunks
      of 10 and 100, 10 s at 1 kHz;
  (6) numba cold start (fresh interpreter, NUMBA_CACHE_DIR an empty temporary folder) and warm start
      (fresh interpreter, default cache): import, build_model and first call.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.signal
from numba import njit
from scipy.integrate import ode, odeint, solve_ivp

from seated_occupant.occupant import integration as kernel
from seated_occupant.occupant.integration import COLUMN, DRIVER_ACCELERATION, N_OUTPUTS, N_STATE
from seated_occupant.occupant.kernels import fast_accelerations
from seated_occupant.occupant.model import OccupantModel, build_model
from seated_occupant.occupant.reference import reference_base_acceleration
from seated_occupant.occupant.stepper import OccupantStepper, StepperSettings, _jacobian, simulate_base_acceleration

if TYPE_CHECKING:
    from collections.abc import Callable

RATE_HZ = 1000.0
HEAD = COLUMN["head_vertical_accel"]
REPO = Path(__file__).resolve().parent.parent
# The same fast-math subset as the package's kernel (no nnan/ninf).
_FAST = {"contract", "afn", "reassoc", "nsz", "arcp"}


# --- input ------------------------------------------------------------------------------------------------


def road_floor_acceleration(duration_s: float, seed: int = 0, *, speed_m_s: float = 20.0, gd0_m3: float = 256e-6,
                            warmup_s: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and floor vertical acceleration (m/s^2) at 1 kHz: ISO 8608 class C road through a quarter car."""
    n0 = 0.1
    n = int(round((duration_s + warmup_s) * RATE_HZ))
    f = np.fft.rfftfreq(n, 1.0 / RATE_HZ)
    band = (f >= 0.011 * speed_m_s) & (f <= 2.83 * speed_m_s)
    psd = np.zeros_like(f)
    psd[band] = gd0_m3 * n0**2 * speed_m_s / f[band] ** 2  # one-sided, m^2/Hz, in time at speed_m_s
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, f.size)
    road = np.fft.irfft(np.sqrt(2.0 * psd * f[1]) * np.exp(1j * phases) * (n / 2), n)
    ms, ks, cs, mu, kt = 400.0, 20e3, 1.5e3, 40.0, 200e3
    a = np.array([[0, 1, 0, 0], [-ks / ms, -cs / ms, ks / ms, cs / ms], [0, 0, 0, 1],
                  [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]])
    b = np.array([[0.0], [0.0], [0.0], [kt / mu]])
    num, den = scipy.signal.ss2tf(a, b, a[1:2, :], np.zeros((1, 1)))  # output: sprung-mass acceleration
    bz, az = scipy.signal.bilinear(num[0], den, fs=RATE_HZ)
    accel = scipy.signal.lfilter(bz, az, road)[int(warmup_s * RATE_HZ):][: int(round(duration_s * RATE_HZ)) + 1]
    return np.arange(accel.size) / RATE_HZ, accel


# --- baseline: straightforward compiled RK4 --------------------------------------------------------------


@njit(inline="always")
def _derivative(y, u, p, hp, dy, seat, qdd):
    fast_accelerations(y[0:5], y[5:10], y[11], y[12], p, qdd, seat)
    for i in range(5):
        dy[i] = y[5 + i]
        dy[5 + i] = qdd[i]
    dy[10] = y[11]
    dy[11] = y[12]
    dy[12] = u - hp[2] * y[12] - hp[1] * y[11] - hp[0] * y[10]


@njit(fastmath=_FAST)
def _rk4_run(y, stamps, accel, max_step, p, hp, out):
    """Classical RK4, ceil(dt / max_step) equal steps per sample interval, input linear in time; fills ``out``."""
    scratch = (np.empty(N_STATE), np.empty(4), np.empty(5))
    seat, qdd = np.empty(4), np.empty(5)
    k1, k2, k3, k4, ys = np.empty(N_STATE), np.empty(N_STATE), np.empty(N_STATE), np.empty(N_STATE), np.empty(N_STATE)
    u_row = np.zeros(2)
    u_row[0] = accel[0]
    kernel._rhs(y, DRIVER_ACCELERATION, u_row, p, hp, scratch[0], scratch[1], scratch[2])
    kernel._write_outputs(y, DRIVER_ACCELERATION, u_row, scratch[0], scratch[2], scratch[1], p, out, 0)
    for k in range(1, stamps.shape[0]):
        dt = stamps[k] - stamps[k - 1]
        n_sub = max(1, int(math.ceil(dt / max_step - 1e-9)))
        h = dt / n_sub
        a0, a1 = accel[k - 1], accel[k]
        for j in range(n_sub):
            u0 = a0 + (a1 - a0) * (j / n_sub)
            um = a0 + (a1 - a0) * ((j + 0.5) / n_sub)
            u1 = a0 + (a1 - a0) * ((j + 1) / n_sub)
            if j == 0:
                k1[:] = scratch[0]  # the output evaluation at the sample is the first stage
            else:
                _derivative(y, u0, p, hp, k1, seat, qdd)
            for i in range(N_STATE):
                ys[i] = y[i] + 0.5 * h * k1[i]
            _derivative(ys, um, p, hp, k2, seat, qdd)
            for i in range(N_STATE):
                ys[i] = y[i] + 0.5 * h * k2[i]
            _derivative(ys, um, p, hp, k3, seat, qdd)
            for i in range(N_STATE):
                ys[i] = y[i] + h * k3[i]
            _derivative(ys, u1, p, hp, k4, seat, qdd)
            for i in range(N_STATE):
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        u_row[0] = a1
        kernel._rhs(y, DRIVER_ACCELERATION, u_row, p, hp, scratch[0], scratch[1], scratch[2])
        kernel._write_outputs(y, DRIVER_ACCELERATION, u_row, scratch[0], scratch[2], scratch[1], p, out, k)


def rk4_simulate(model: OccupantModel, stamps: np.ndarray, accel: np.ndarray, max_step_s: float = 5e-4) -> np.ndarray:
    """(n, N_OUTPUTS) output table of the RK4 baseline, from the static equilibrium."""
    y = np.zeros(N_STATE)
    y[0:5] = model.equilibrium.q
    out = np.empty((stamps.size, N_OUTPUTS))
    hp = kernel.butterworth3_coefficients(StepperSettings().highpass_hz)
    _rk4_run(y, stamps, accel, max_step_s, model.packed, hp, out)
    return out


# --- scipy solvers with a compiled right-hand side ----------------------------------------------------------


@njit(fastmath=_FAST)
def _rhs_interp(t, y, rate, accel, p, hp):
    """State derivative with the input linearly interpolated from uniform samples at ``rate`` from t = 0."""
    x = t * rate
    i = min(max(int(math.floor(x)), 0), accel.shape[0] - 2)
    u = accel[i] + (accel[i + 1] - accel[i]) * (x - i)
    dy = np.empty(N_STATE)
    _derivative(y, u, p, hp, dy, np.empty(4), np.empty(5))
    return dy


@njit
def _head_accel(states, accel, p, hp):
    """Head vertical acceleration at each column of ``states`` (13, n)."""
    n = states.shape[1]
    out = np.empty(n)
    row = np.empty((1, N_OUTPUTS))
    scratch = (np.empty(N_STATE), np.empty(4), np.empty(5))
    u = np.zeros(2)
    y = np.empty(N_STATE)
    for k in range(n):
        y[:] = states[:, k]
        u[0] = accel[k]
        kernel._rhs(y, DRIVER_ACCELERATION, u, p, hp, scratch[0], scratch[1], scratch[2])
        kernel._write_outputs(y, DRIVER_ACCELERATION, u, scratch[0], scratch[2], scratch[1], p, row, 0)
        out[k] = row[0, HEAD]
    return out


class ScipyProblem:
    """The occupant ODE for scipy: compiled RHS, constant equilibrium Jacobian, initial state."""

    def __init__(self, model: OccupantModel, accel: np.ndarray) -> None:
        self.p = np.array(model.packed)
        self.hp = kernel.butterworth3_coefficients(StepperSettings().highpass_hz)
        self.accel = accel
        self.jac = _jacobian(model, DRIVER_ACCELERATION, self.hp)
        self.y0 = np.zeros(N_STATE)
        self.y0[0:5] = model.equilibrium.q
        p, hp = self.p, self.hp
        self.fun = lambda t, y: _rhs_interp(t, y, RATE_HZ, accel, p, hp)
        self.jac_fun = lambda t, y: self.jac

    def head(self, states: np.ndarray) -> np.ndarray:
        return _head_accel(np.ascontiguousarray(states), self.accel[: states.shape[1]], self.p, self.hp)

    def solve_ivp_lsoda(self, stamps: np.ndarray, rtol: float, atol: float) -> np.ndarray:
        sol = solve_ivp(self.fun, (0.0, float(stamps[-1])), self.y0, method="LSODA", t_eval=stamps, rtol=rtol,
                        atol=atol, jac=self.jac_fun)
        if not sol.success:
            raise RuntimeError(f"solve_ivp LSODA: {sol.message}")
        return self.head(sol.y)

    def odeint_lsoda(self, stamps: np.ndarray, rtol: float, atol: float) -> np.ndarray:
        states = odeint(self.fun, self.y0, stamps, Dfun=self.jac_fun, tfirst=True, rtol=rtol, atol=atol,
                        mxstep=1_000_000)
        return self.head(states.T)

    def dop853_restarted(self, stamps: np.ndarray) -> np.ndarray:
        """Tight reference: DOP853 rtol 1e-10 / atol 1e-12, restarted at every sample (kink-free steps)."""
        solver = ode(self.fun).set_integrator("dop853", rtol=1e-10, atol=1e-12, nsteps=1_000_000)
        solver.set_initial_value(self.y0, 0.0)
        states = np.empty((N_STATE, stamps.size))
        states[:, 0] = self.y0
        for k in range(1, stamps.size):
            states[:, k] = solver.integrate(float(stamps[k]))
            if not solver.successful():
                raise RuntimeError(f"DOP853 reference failed at t = {stamps[k]} s")
        return self.head(states)


# --- helpers ----------------------------------------------------------------------------------------------


def best_time(run: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    best, result = math.inf, None
    for _ in range(repeats):
        result = None  # free the previous result first (large output tables)
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def rel_rms(actual: np.ndarray, expected: np.ndarray) -> float:
    return float(np.sqrt(np.mean((actual - expected) ** 2)) / np.sqrt(np.mean(expected**2)))


_STARTUP = r"""
import time
t0 = time.perf_counter()
import numpy as np
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.stepper import OccupantStepper, simulate_base_acceleration
t1 = time.perf_counter()
model = build_model()
t2 = time.perf_counter()
t = np.arange(1001) * 1e-3
simulate_base_acceleration(model, t, np.sin(20 * t))
OccupantStepper(model).push(0.0, 0.0)
t3 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f}")
"""


def startup(cache_dir: str | None) -> tuple[float, float, float]:
    """(import, build_model, first simulate + push) seconds in a fresh interpreter."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("NUMBA_CACHE_DIR", None)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    done = subprocess.run([sys.executable, "-c", _STARTUP], env=env, cwd=REPO, capture_output=True, text=True,
                          check=True)
    imp, build, first = (float(x) for x in done.stdout.split())
    return imp, build, first


# --- main -------------------------------------------------------------------------------------------------


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=600.0, help="record for the fast path and RK4")
    parser.add_argument("--slice-s", type=float, default=60.0, help="slice for LSODA and the tight reference")
    parser.add_argument("--tune-s", type=float, default=10.0, help="piece on which LSODA tolerances are chosen")
    parser.add_argument("--stream-s", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-startup", action="store_true", help="skip the cold/warm start subprocesses")
    args = parser.parse_args()
    wall = time.perf_counter()

    model = build_model()
    stamps, accel = road_floor_acceleration(args.duration_s)
    print(f"input: ISO 8608 class C road, 20 m/s, quarter car; {args.duration_s:g} s at {RATE_HZ:g} Hz, "
          f"floor r.m.s. {np.sqrt(np.mean(accel**2)):.3f} m/s^2; shipped occupant (moving backrest)")

    # Compile everything outside the timings.
    simulate_base_acceleration(model, stamps[:100], accel[:100])
    rk4_simulate(model, stamps[:100], accel[:100])
    ns = int(round(args.slice_s * RATE_HZ)) + 1
    nt = int(round(args.tune_s * RATE_HZ)) + 1
    problem = ScipyProblem(model, accel[:ns])
    problem.fun(0.0, problem.y0)
    problem.head(problem.y0[:, None].repeat(2, axis=1))

    rows: list[tuple[str, float, str]] = []

    # (1) fast path, (2) RK4 baseline on the whole record.
    fast_s, fast = best_time(lambda: simulate_base_acceleration(model, stamps, accel), args.repeats)
    fast_head = fast.head_vertical_accel.copy()
    del fast
    rk4_s, rk4 = best_time(lambda: rk4_simulate(model, stamps, accel), args.repeats)
    rk4_head = rk4[:, HEAD].copy()
    del rk4
    rows.append((f"fast path (ROS2 W, 1 ms), {args.duration_s:g} s", fast_s,
                 f"{args.duration_s / fast_s:7.0f} x real time"))
    rows.append((f"RK4 numba 0.5 ms, {args.duration_s:g} s", rk4_s,
                 f"{args.duration_s / rk4_s:7.0f} x real time; fast/RK4 speed ratio {rk4_s / fast_s:.2f}"))

    # (4) tight reference on the slice; its own check against the package reference on a short piece.
    ref_start = time.perf_counter()
    reference = problem.dop853_restarted(stamps[:ns])
    ref_s = time.perf_counter() - ref_start
    check_n = int(RATE_HZ) + 1
    package_ref = reference_base_acceleration(model, stamps[:check_n], accel[:check_n], method="DOP853",
                                              rtol=1e-10, atol=1e-12).head_vertical_accel
    ref_check = rel_rms(reference[:check_n], package_ref)

    fast_slice_s, fast_slice = best_time(lambda: simulate_base_acceleration(model, stamps[:ns], accel[:ns]),
                                         args.repeats)
    fast_err = rel_rms(fast_slice.head_vertical_accel, reference)
    fast_err_tune = rel_rms(fast_slice.head_vertical_accel[:nt], reference[:nt])
    rk4_err = rel_rms(rk4_head[:ns], reference)
    assert np.array_equal(fast_head[:ns], fast_slice.head_vertical_accel), "slice and whole record differ"

    # (3) LSODA: the cheapest (rtol, atol) on the tuning piece whose error is not above the fast path's.
    grid = [(rtol, rtol * fac) for fac in (1.0, 1e-2, 1e-4) for rtol in (1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6)]
    lsoda_rows = []
    for name, solve in (("solve_ivp LSODA", problem.solve_ivp_lsoda), ("odeint LSODA", problem.odeint_lsoda)):
        candidates = []
        for rtol, atol in grid:
            start = time.perf_counter()
            err = rel_rms(solve(stamps[:nt], rtol, atol), reference[:nt])
            spent = time.perf_counter() - start
            if err <= fast_err_tune:
                candidates.append((spent, rtol, atol))
        if not candidates:
            print(f"{name}: no tolerance in the grid reaches the fast path's error {fast_err_tune:.2e}")
            continue
        _, rtol, atol = min(candidates)
        spent, head = best_time(lambda solve=solve, rtol=rtol, atol=atol: solve(stamps[:ns], rtol, atol),
                                max(1, args.repeats - 1))
        lsoda_rows.append((name, rtol, atol, spent, rel_rms(head, reference)))

    # (5) streaming cost per sample.
    n_stream = int(round(args.stream_s * RATE_HZ))
    s_stamps, s_accel = stamps[1 : n_stream + 1].tolist(), accel[1 : n_stream + 1].tolist()

    def push_each() -> None:
        stepper = OccupantStepper(model)
        stepper.push(0.0, float(accel[0]))
        for t, a in zip(s_stamps, s_accel, strict=True):
            stepper.push(t, a)

    def push_chunks(chunk: int) -> Callable[[], None]:
        def run() -> None:
            stepper = OccupantStepper(model)
            stepper.push(0.0, float(accel[0]))
            for i in range(1, n_stream + 1, chunk):
                stepper.push_many(stamps[i : i + chunk], accel[i : i + chunk])
        return run

    stream = [("push (1 sample)", best_time(push_each, args.repeats)[0])]
    for chunk in (10, 100):
        stream.append((f"push_many (chunks of {chunk})", best_time(push_chunks(chunk), args.repeats)[0]))

    # (6) numba start-up in fresh interpreters.
    starts = []
    if not args.no_startup:
        with tempfile.TemporaryDirectory(prefix="numba-cold-") as empty:
            starts.append(("cold (empty NUMBA_CACHE_DIR)", startup(empty)))
        startup(None)  # make sure the default cache is populated
        starts.append(("warm (default cache)", startup(None)))

    # Report.
    print()
    print(f"{'(1-2) whole record':44s} {'seconds':>9s}")
    for label, seconds, note in rows:
        print(f"  {label:42s} {seconds:9.3f}  {note}")
    print(f"\n(3-4) {args.slice_s:g} s slice; reference DOP853 rtol 1e-10 restarted per sample "
          f"({ref_s:.1f} s to compute; vs package reference_base_acceleration DOP853 1e-10 on 1 s: {ref_check:.1e})")
    print(f"  {'solver':20s} {'rtol':>7s} {'atol':>7s} {'seconds':>9s} {'t/t_fast':>8s} {'head accel err':>15s}")
    print(f"  {'fast path':20s} {'':>7s} {'':>7s} {fast_slice_s:9.4f} {1.0:8.1f} {fast_err:15.2e}")
    print(f"  {'RK4 0.5 ms':20s} {'':>7s} {'':>7s} {'':>9s} {'':>8s} {rk4_err:15.2e}")
    for name, rtol, atol, spent, err in lsoda_rows:
        print(f"  {name:20s} {rtol:7.0e} {atol:7.0e} {spent:9.3f} {spent / fast_slice_s:8.1f} {err:15.2e}")
    print(f"  (tolerances: cheapest on the first {args.tune_s:g} s with error <= fast path's {fast_err_tune:.2e})")
    print(f"\n(5) streaming, {args.stream_s:g} s at {RATE_HZ:g} Hz")
    for label, seconds in stream:
        print(f"  {label:28s} {seconds / n_stream * 1e6:7.2f} us/sample")
    if starts:
        print("\n(6) start-up in a fresh interpreter: import / build_model / first simulate + push, s")
        for label, (imp, build, first) in starts:
            print(f"  {label:30s} {imp:6.2f} / {build:6.2f} / {first:6.2f}   total {imp + build + first:6.2f}")
    print("\ntargets: fast >= 1000 x real time: {}; solve_ivp LSODA / fast >= 30: {}; head error < 0.5 %: {}; "
          "push <= 20 us/sample: {}".format(
              "met" if args.duration_s / fast_s >= 1000 else "NOT met",
              next(("met" if s / fast_slice_s >= 30 else "NOT met" for n, _, _, s, _ in lsoda_rows
                    if n.startswith("solve_ivp")), "n/a"),
              "met" if fast_err < 5e-3 else "NOT met",
              "met" if stream[0][1] / n_stream * 1e6 <= 20 else "NOT met"))
    print(f"benchmark wall time {time.perf_counter() - wall:.0f} s")


if __name__ == "__main__":
    main()
