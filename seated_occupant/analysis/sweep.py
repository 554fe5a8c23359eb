"""Nonlinear stepped-sine responses at several floor amplitudes, up and down (paper Section 4, Figs. 9-10).

For each amplitude :func:`~seated_occupant.analysis.stepped_sine.stepped_sine` runs the paper's protocol
(0.1-5 Hz in 0.1 Hz steps of 50 s each, up then down, the state carried from step to step); amplitudes
run in parallel processes. From the steps it derives, per amplitude and coordinate: the refined peak
frequency (parabola through the largest step and its neighbours) of the up and down sweeps, the
softening relative to the smallest amplitude, where a seat-pan element loses contact, and where the up
and down sweeps differ (a jump between coexisting branches). The linear model's responses at the same
frequencies are given beside them.
"""

from __future__ import annotations

import math
import signal
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.analysis.frf import frequency_responses
from seated_occupant.analysis.stepped_sine import MEASURED, SteppedSineResult, stepped_sine
from seated_occupant.errors import ParameterError
from seated_occupant.occupant.linear import Output, linearize
from seated_occupant.occupant.stepper import DisplacementStepper

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.occupant.model import OccupantModel

__all__ = ["JUMP_THRESHOLD", "PAPER_SECTION_4", "SweepSettings", "SweepStudy", "amplitude_sweep"]

#: Up and down amplitudes differing by more than this fraction of the peak at a step count as a jump.
JUMP_THRESHOLD = 0.05
#: The linear output that matches each measured coordinate.
LINEAR_OUTPUT = {"hip_vertical": Output.HIP_VERTICAL, "head_angle": Output.HEAD_PITCH,
                 "head_vertical": Output.HEAD_VERTICAL}
#: What the paper's Section 4 reports (text, not read off its figures).
PAPER_SECTION_4: dict[str, Any] = {
    "peak_hz_small_amplitude": {"hip_vertical": 4.0, "head_angle": 4.3},
    "softening_3_to_12_mm": {"hip_vertical": -0.15, "head_angle": -0.14},
    "jump": "the jump phenomenon becomes clear at high excitation amplitude",
}


@dataclass(frozen=True, kw_only=True)
class SweepSettings:
    """Protocol of the study (keyword-only; SI units): amplitudes m, frequency grid Hz, dwell s."""

    amplitudes_m: tuple[float, ...] = (3e-3, 6e-3, 9e-3, 12e-3)
    low_hz: float = 0.1
    high_hz: float = 5.0
    step_hz: float = 0.1
    dwell_s: float = 50.0
    measure_s: float | None = None
    ramp_s: float = 2.0
    sample_rate_hz: float = 1000.0

    def __post_init__(self) -> None:
        amplitudes = tuple(float(a) for a in self.amplitudes_m)
        if not amplitudes or not all(math.isfinite(a) and 0 < a <= budget.SWEEP_MAX_AMPLITUDE_M for a in amplitudes):
            raise ParameterError(f"sweep: amplitudes {list(self.amplitudes_m)!r} m must be in (0, "
                                 f"{budget.SWEEP_MAX_AMPLITUDE_M:g}] m")
        budget.require("sweep: amplitudes", len(amplitudes), budget.SWEEP_MAX_AMPLITUDES, "amplitudes",
                       parameters=("amplitudes_m",))
        object.__setattr__(self, "amplitudes_m", tuple(sorted(amplitudes)))
        if not (0 < self.low_hz < self.high_hz and 0 < self.step_hz <= self.high_hz - self.low_hz):
            raise ParameterError(f"sweep: frequencies {self.low_hz!r}-{self.high_hz!r} Hz in steps of "
                                 f"{self.step_hz!r} Hz; need 0 < low < high and 0 < step <= high - low")
        budget.require(f"sweep: {self.low_hz:g}-{self.high_hz:g} Hz in steps of {self.step_hz:g} Hz", self.step_count,
                       budget.SWEEP_MAX_STEPS, "frequency steps", parameters=("step_hz",))
        budget.require("sweep: dwell", self.dwell_s, budget.SWEEP_MAX_DWELL_S, "s per step", parameters=("dwell_s",))
        budget.require("sweep: the whole study", self.simulated_s(), budget.SWEEP_MAX_SIMULATED_S, "s simulated",
                       parameters=("amplitudes_m", "step_hz", "dwell_s"))
        if self.high_hz > self.sample_rate_hz / 20:
            raise ParameterError(f"sweep: highest frequency {self.high_hz!r} Hz needs a sample rate of at least "
                                 f"{20 * self.high_hz:g} Hz (got {self.sample_rate_hz!r} Hz)")
        if not (self.dwell_s > 0 and (self.measure_s is None or 0 < self.measure_s <= self.dwell_s)):
            raise ParameterError(f"sweep: dwell {self.dwell_s!r} s and measurement window {self.measure_s!r} s; "
                                 "need 0 < window <= dwell")
        if self.window_s * self.low_hz < 1.0 - 1e-9:
            # A fit over less than one period of the lowest frequency does not separate the sine from the offset.
            raise ParameterError(f"sweep: measurement window {self.window_s:g} s is shorter than one period of the "
                                 f"lowest frequency {self.low_hz:g} Hz; use a longer dwell or window")

    @property
    def step_count(self) -> int:
        """Frequency steps in one direction (from low in steps of ``step_hz``, none above high)."""
        return int(budget.sweep_steps(self.low_hz, self.high_hz, self.step_hz))

    @property
    def frequencies_hz(self) -> np.ndarray:
        """The step frequencies (n,), Hz."""
        return np.round(self.low_hz + self.step_hz * np.arange(self.step_count), 9)

    @property
    def window_s(self) -> float:
        """Measurement window at the end of each step, s (default a fifth of the dwell, at least 2 s)."""
        if self.measure_s is not None:
            return self.measure_s
        return min(self.dwell_s, max(2.0, self.dwell_s / 5))

    def simulated_s(self) -> float:
        """Simulated time of the whole study (every amplitude, up and down), s."""
        return len(self.amplitudes_m) * (2 * self.step_count * self.dwell_s + self.ramp_s)


@dataclass(frozen=True)
class SweepStudy:
    """One :class:`SteppedSineResult` per amplitude, the linear responses over the same frequencies, and
    whether each seat-pan element touches the cushion at rest (2,)."""

    settings: SweepSettings
    results: tuple[SteppedSineResult, ...]
    linear_gain: dict[str, np.ndarray]
    contact_at_rest: tuple[bool, bool] = (True, True)

    def refined_peaks(self) -> dict[str, dict[str, list[float]]]:
        """Per coordinate: refined peak frequencies, Hz, per amplitude, for the up and down sweeps."""
        return {name: {way: [r.refined_peak(name, direction=d)[0] for r in self.results]
                       for way, d in (("up", 1), ("down", -1))} for name in MEASURED}

    def up_down_difference(self, name: str) -> np.ndarray:
        """(amplitudes, frequencies) |up - down| / peak, at each step frequency."""
        rows = []
        for r in self.results:
            up, down = _by_direction(r, name)
            rows.append(np.abs(up - down) / np.max(up))
        return np.array(rows)

    def summary(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready numbers: peaks, softening, contact loss, up/down differences, linear peaks."""
        amplitudes_mm = [1e3 * a for a in self.settings.amplitudes_m]
        peaks = self.refined_peaks()
        f = self.settings.frequencies_hz
        out: dict[str, Any] = {"amplitudes_mm": amplitudes_mm, "coordinates": {}}
        for name in MEASURED:
            up = peaks[name]["up"]
            diff = self.up_down_difference(name)
            lin_f, _ = _refined_linear_peak(f, self.linear_gain[name])
            out["coordinates"][name] = {
                "peak_hz_up": up, "peak_hz_down": peaks[name]["down"],
                "peak_gain_up": [r.refined_peak(name, direction=1)[1] / r.amplitude_m for r in self.results],
                "softening_from_smallest": [p / up[0] - 1 for p in up],
                "linear_peak_hz": lin_f,
                "largest_up_down_difference": diff.max(axis=1).tolist(),
                "jump": (diff.max(axis=1) > JUMP_THRESHOLD).tolist(),
                "jump_frequencies_hz": [f[row > JUMP_THRESHOLD].tolist() for row in diff],
            }
        out["contact_loss"] = []
        for a, r in zip(amplitudes_mm, self.results, strict=True):
            loss = np.zeros((r.frequencies_hz.size, 2)) if r.contact_loss is None else r.contact_loss
            out["contact_loss"].append({"amplitude_mm": a, "elements": [
                {"element": e + 1, "largest_fraction": float(np.max(loss[:, e])),
                 "frequencies_hz": np.unique(r.frequencies_hz[loss[:, e] > 0]).tolist()} for e in range(2)]})
        f_grid = self.settings.frequencies_hz
        for name in MEASURED:
            c = out["coordinates"][name]
            c["peak_at_range_end"] = [bool(min(abs(p - f_grid[0]), abs(p - f_grid[-1])) < 1e-9)
                                      for p in c["peak_hz_up"]]
        out["seat_contact_at_rest"] = list(self.contact_at_rest)
        out["paper_section_4"] = PAPER_SECTION_4
        return out

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """Everything: settings, per-step amplitudes over the floor amplitude, contact loss, summary."""
        s = self.settings
        return {
            "settings": {"amplitudes_m": list(s.amplitudes_m), "frequencies_hz": s.frequencies_hz.tolist(),
                         "dwell_s": s.dwell_s, "measure_s": s.window_s, "ramp_s": s.ramp_s,
                         "sample_rate_hz": s.sample_rate_hz, "simulated_s": s.simulated_s(),
                         "jump_threshold": JUMP_THRESHOLD},
            "steps": [{"amplitude_m": r.amplitude_m, "frequencies_hz": r.frequencies_hz.tolist(),
                       "direction": r.direction.astype(int).tolist(),
                       "gain": {name: (r.amplitudes[name] / r.amplitude_m).tolist() for name in MEASURED},
                       "contact_loss": [] if r.contact_loss is None else r.contact_loss.tolist()}
                      for r in self.results],
            "units": {"hip_vertical": "m/m", "head_angle": "rad/m", "head_vertical": "m/m"},
            "linear_gain": {k: v.tolist() for k, v in self.linear_gain.items()},
            "summary": self.summary(),
        }


def _by_direction(result: SteppedSineResult, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Up and down amplitudes of ``name`` ordered by ascending frequency."""
    values = result.amplitudes[name]
    up = result.direction == 1
    down = result.direction == -1
    up_order = np.argsort(result.frequencies_hz[up])
    down_order = np.argsort(result.frequencies_hz[down])
    return values[up][up_order], values[down][down_order]


def _refined_linear_peak(f: np.ndarray, gain: np.ndarray) -> tuple[float, float]:
    pseudo = SteppedSineResult(amplitude_m=1.0, frequencies_hz=f, direction=np.ones(f.size),
                               amplitudes={"x": gain})
    return pseudo.refined_peak("x")


def _one_amplitude(job: tuple[OccupantModel, float, SweepSettings]) -> SteppedSineResult:
    model, amplitude, s = job
    return stepped_sine(model, amplitude, s.frequencies_hz, dwell_s=s.dwell_s, measure_s=s.window_s,
                        ramp_s=s.ramp_s, sample_rate_hz=s.sample_rate_hz)


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which terminates them: one message, exit 130.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def amplitude_sweep(model: OccupantModel, settings: SweepSettings | None = None, *,
                    workers: int | None = None) -> SweepStudy:
    """Stepped sines at every amplitude of ``settings`` (in ``workers`` processes; default one per core)."""
    import multiprocessing
    import os

    s = SweepSettings() if settings is None else settings
    jobs: Sequence[tuple[OccupantModel, float, SweepSettings]] = [(model, a, s) for a in s.amplitudes_m]
    count = min(len(jobs), workers if workers is not None else (os.cpu_count() or 1))
    if count <= 1:
        results = [_one_amplitude(job) for job in jobs]
    else:
        # Load the compiled kernel here first, so that forked workers inherit it instead of each loading it.
        DisplacementStepper(model).push_many(np.array([0.0, 1e-3]), np.zeros(2), np.zeros(2))
        pool = multiprocessing.get_context("fork" if os.name == "posix" else "spawn").Pool(count, _ignore_sigint)
        try:
            results = pool.map(_one_amplitude, jobs, chunksize=1)
            pool.close()
        except BaseException:
            pool.terminate()
            raise
        finally:
            pool.join()
    linear = linearize(model)
    f = s.frequencies_hz
    gains = np.abs(frequency_responses(linear, f, [LINEAR_OUTPUT[name] for name in MEASURED]))
    rest = tuple(bool(c) for c in model.equilibrium.seat_contact)
    return SweepStudy(settings=s, results=tuple(results), linear_gain=dict(zip(MEASURED, gains, strict=True)),
                      contact_at_rest=(rest[0], rest[1]))
