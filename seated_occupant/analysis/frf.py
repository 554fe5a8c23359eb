"""Linear frequency responses of every output, fixed and moving backrest (paper Figure 4).

``frequency_responses`` solves ``(-w^2 M + j w C + K) X = (j w Cb + Kb)`` for all frequencies at once
(batched solve) and maps X to each output with :func:`~seated_occupant.occupant.linear.output_row`;
the result equals :func:`~seated_occupant.occupant.linear.frequency_response` point by point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.errors import ParameterError
from seated_occupant.occupant.linear import LinearModel, Output, linearize, output_row, response_peak
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, OccupantParameters

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["NOTES_STH_POINTS", "OUTPUT_UNITS", "FrfStudy", "frequency_responses", "frf_study"]

#: Unit of each output per metre of floor displacement.
OUTPUT_UNITS = {o: ("rad/m" if o.value.endswith("pitch") else "m/m") for o in Output}
#: Linear STH of the paper's model, fixed backrest, computed independently (docs/model.md section 3): (Hz, gain).
NOTES_STH_POINTS = ((1.0, 1.0595), (2.0, 1.2731), (3.0, 1.8311), (4.0, 3.0860), (5.0, 1.9572), (6.0, 0.9781),
                    (8.0, 0.3854), (10.0, 0.1853))


def frequency_responses(linear: LinearModel, frequencies_hz: np.ndarray, outputs: Sequence[Output]
                        ) -> np.ndarray:
    """Complex responses (len(outputs), n) per unit floor displacement at ``frequencies_hz`` (n,) Hz."""
    f = np.asarray(frequencies_hz, dtype=float)
    w = 2 * math.pi * f
    dynamic = (-(w ** 2)[:, None, None] * linear.mass + 1j * w[:, None, None] * linear.damping
               + linear.stiffness)
    forcing = 1j * w[:, None] * linear.base_damping + linear.base_stiffness
    static = w == 0  # with a rigid-body mode (no backrest) K is singular: the static response by least squares
    x = np.empty(forcing.shape, dtype=complex)
    x[~static] = np.linalg.solve(dynamic[~static], forcing[~static, :, None])[..., 0]
    for i in np.flatnonzero(static):
        x[i] = np.linalg.lstsq(dynamic[i], forcing[i], rcond=None)[0]
    rows = np.array([output_row(linear, o) for o in outputs])
    return cast("np.ndarray", rows @ x.T)


@dataclass(frozen=True)
class FrfStudy:
    """Responses ``curves[backrest][output]`` (n,) complex over ``frequencies_hz`` (n,), and refined peaks."""

    frequencies_hz: np.ndarray
    outputs: tuple[Output, ...]
    curves: dict[Backrest, dict[Output, np.ndarray]]
    peaks: dict[Backrest, dict[Output, tuple[float, float]]]

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: gain and phase (deg) per backrest and output, peaks, units, reference points."""
        return {
            "frequencies_hz": self.frequencies_hz.tolist(),
            "units": {o.value: OUTPUT_UNITS[o] for o in self.outputs},
            "responses": {b.value: {o.value: {"gain": np.abs(c).tolist(),
                                              "phase_deg": np.degrees(np.angle(c)).tolist(),
                                              "peak_hz": self.peaks[b][o][0], "peak_gain": self.peaks[b][o][1]}
                                    for o, c in per.items()}
                          for b, per in self.curves.items()},
            "reference_sth_fixed_backrest": [{"frequency_hz": f, "gain": g} for f, g in NOTES_STH_POINTS],
        }


def frf_study(params: OccupantParameters, *, outputs: Sequence[Output | str] = tuple(Output),
              frequencies_hz: np.ndarray | None = None, backrests: Sequence[Backrest] = tuple(Backrest)) -> FrfStudy:
    """Linear responses of ``outputs`` for each backrest option (equilibrium re-solved for each)."""
    chosen = tuple(Output(o) for o in outputs)
    if not chosen:
        raise ParameterError("frf: no output chosen; outputs are " + ", ".join(o.value for o in Output))
    f = np.round(np.arange(0.1, 20.0001, 0.05), 6) if frequencies_hz is None else np.asarray(frequencies_hz, float)
    if f.ndim != 1 or f.size < 2 or not np.all(np.isfinite(f)) or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        shown = ", ".join(f"{v:g}" for v in f.ravel()[:6]) + (", ..." if f.size > 6 else "")
        raise ParameterError(f"frf: frequencies [{shown}] Hz ({f.size} values); need at least 2, finite, positive "
                             "and increasing", parameters=("frequencies_hz",))
    budget.require("frf: frequencies", f.size, budget.MAX_CURVE_POINTS, "points", parameters=("frequencies_hz",))
    budget.require("frf: highest frequency", float(f[-1]), budget.FRF_MAX_FREQUENCY_HZ, "Hz",
                   parameters=("frequencies_hz",))
    curves: dict[Backrest, dict[Output, np.ndarray]] = {}
    peaks: dict[Backrest, dict[Output, tuple[float, float]]] = {}
    # response_peak's 0.01 Hz search grid, solved here for all outputs at once; it refines each peak only.
    low = max(0.5, float(f[0]))
    grid = np.arange(low, max(float(f[-1]), low) + 1e-9, 0.01)
    for backrest in backrests:
        linear = linearize(build_model(params.replace(backrest=backrest)))
        values = frequency_responses(linear, f, chosen)
        curves[backrest] = dict(zip(chosen, values, strict=True))
        gains = np.abs(frequency_responses(linear, grid, chosen))
        peaks[backrest] = {}
        for output, gain in zip(chosen, gains, strict=True):
            i = int(np.argmax(gain))
            around = (float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)]))
            peaks[backrest][output] = response_peak(linear, output, band_hz=around)
    return FrfStudy(frequencies_hz=f, outputs=chosen, curves=curves, peaks=peaks)
