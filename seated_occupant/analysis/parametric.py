"""Natural frequencies against posture angles and stiffness values (paper Section 3, Figures 5 and 6).

Every variant is a linear analysis about the paper posture of that variant: the free lengths are
re-solved (``seat_preload = equal_compression``) so the posture stays the static equilibrium, then the
model is linearised there. The matrices are assembled per variant (about 1 ms each) and the eigen-analyses
of all variants are one batched call: with ``M = L L^T``, ``L^-1 K L^-T`` is symmetric and
``numpy.linalg.eigh`` solves the whole stack at once. A variant whose ``K`` is not positive definite
(e.g. a neck spring too weak to hold the head up against gravity) is statically unstable: its modes with
negative eigenvalue are NaN and ``stable`` is False there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.errors import ParameterError, SolverError
from seated_occupant.occupant.equilibrium import paper_posture
from seated_occupant.occupant.linear import RIGID_MODE_TOLERANCE, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import (
    ELEMENT_STIFFNESS_FIELDS,
    PARAMETER_TABLE,
    OccupantParameters,
    SeatPreload,
)

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = [
    "PAPER_POSTURE_GRID_DEG",
    "POSTURE_RANGES_DEG",
    "STIFFNESS_FACTORS",
    "ParameterSweep",
    "batched_modes",
    "linear_matrices",
    "posture_study",
    "stiffness_study",
]

#: Angle ranges of the paper's Figure 5, deg, with the finer grid computed here (step).
POSTURE_RANGES_DEG = {"seat_pan_angle": (0.0, 20.0, 1.0), "backrest_angle": (80.0, 130.0, 2.0),
                      "head_angle": (70.0, 130.0, 2.0)}
#: The paper's own grid points (Section 3.1), deg.
PAPER_POSTURE_GRID_DEG = {"seat_pan_angle": np.arange(0.0, 20.1, 2.0), "backrest_angle": np.arange(80.0, 130.1, 10.0),
                          "head_angle": np.arange(70.0, 130.1, 10.0)}
#: Stiffness factors of Figure 6 (1/1000 to 2 x baseline, logarithmic), with 0.5, 1 and 2 included.
STIFFNESS_FACTORS = np.unique(np.concatenate([np.geomspace(1e-3, 2.0, 61), [0.5, 1.0, 2.0]]))
_SPEC = {spec.name: spec for spec in PARAMETER_TABLE}


def linear_matrices(variants: Sequence[OccupantParameters]) -> tuple[np.ndarray, np.ndarray, list[str | None]]:
    """Mass and stiffness matrices (n, 5, 5) of each variant about its paper posture, and per-variant errors.

    A variant that has no such equilibrium (the free-length solve fails) gets NaN matrices and its error
    message; every other entry is None.
    """
    n = len(variants)
    mass = np.full((n, 5, 5), np.nan)
    stiffness = np.full((n, 5, 5), np.nan)
    errors: list[str | None] = [None] * n
    for i, params in enumerate(variants):
        params = params.replace(seat_preload=SeatPreload.EQUAL_COMPRESSION)
        try:
            linear = linearize(build_model(params), paper_posture(params))
        except (ParameterError, SolverError) as exc:
            errors[i] = str(exc)
            continue
        mass[i], stiffness[i] = linear.mass, linear.stiffness
    return mass, stiffness, errors


def batched_modes(mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Natural frequencies (n, 5) Hz ascending, mass-normalised shapes (n, 5, 5) and eigenvalues (n, 5) 1/s^2.

    Rows with NaN matrices give NaN; a negative eigenvalue gives a NaN frequency for that mode, a rigid-body
    mode 0 Hz.
    """
    ok = np.all(np.isfinite(mass), axis=(1, 2)) & np.all(np.isfinite(stiffness), axis=(1, 2))
    n, d = mass.shape[:2]
    eigenvalues = np.full((n, d), np.nan)
    shapes = np.full((n, d, d), np.nan)
    if np.any(ok):
        chol = np.linalg.cholesky(mass[ok])
        inv = np.linalg.inv(chol)
        sym = inv @ stiffness[ok] @ np.swapaxes(inv, 1, 2)
        sym = 0.5 * (sym + np.swapaxes(sym, 1, 2))
        lam, y = np.linalg.eigh(sym)
        phi = np.swapaxes(inv, 1, 2) @ y
        # Same sign convention as natural_modes: the largest component of each shape is positive.
        idx = np.argmax(np.abs(phi), axis=1)
        signs = np.sign(np.take_along_axis(phi, idx[:, None, :], axis=1))
        eigenvalues[ok], shapes[ok] = lam, phi * signs
    with np.errstate(invalid="ignore"):
        # A rigid-body mode (no backrest: the hip is free fore-aft) is 0 Hz, as in natural_modes.
        rigid = np.abs(eigenvalues) <= RIGID_MODE_TOLERANCE * np.max(np.abs(eigenvalues), axis=1, keepdims=True)
        eigenvalues = np.where(rigid, 0.0, eigenvalues)
        frequencies = np.where(eigenvalues >= 0, np.sqrt(np.abs(eigenvalues)) / (2 * math.pi), np.nan)
    return frequencies, shapes, eigenvalues


@dataclass(frozen=True)
class ParameterSweep:
    """Natural frequencies (n, 5) Hz of one parameter varied over ``values`` (n,) in SI units."""

    parameter: str
    symbol: str
    unit: str
    values: np.ndarray
    baseline: float
    frequencies_hz: np.ndarray
    shapes: np.ndarray
    errors: list[str | None]

    @property
    def stable(self) -> np.ndarray:
        """(n,) whether every mode has a positive eigenvalue at that value."""
        return cast("np.ndarray", np.all(np.isfinite(self.frequencies_hz), axis=1))

    @property
    def baseline_frequencies_hz(self) -> np.ndarray:
        """Frequencies (5,) at the value nearest the baseline."""
        return cast("np.ndarray", self.frequencies_hz[int(np.argmin(np.abs(self.values - self.baseline)))])

    def relative_change(self) -> np.ndarray:
        """(n, 5) change of each frequency from its baseline value, unit-free (0.1 = +10 %)."""
        return cast("np.ndarray", self.frequencies_hz / self.baseline_frequencies_hz - 1.0)

    def at(self, value: float) -> np.ndarray:
        """Frequencies (5,) at the grid value nearest ``value`` (SI)."""
        return cast("np.ndarray", self.frequencies_hz[int(np.argmin(np.abs(self.values - value)))])

    # Any: JSON/YAML-ready values of mixed types
    def as_dict(self, *, display_scale: float = 1.0, display_unit: str | None = None) -> dict[str, Any]:
        """JSON-ready; ``values_display`` in ``display_unit`` (deg for angles, x baseline for stiffness)."""
        def clean(a: np.ndarray) -> list[Any]:  # Any: JSON/YAML-ready values of mixed types
            return [[None if not math.isfinite(v) else float(v) for v in row] for row in np.atleast_2d(a)]

        unstable = [float(v) for v, s in zip(self.values, self.stable, strict=True) if not s]
        return {
            "parameter": self.parameter, "symbol": self.symbol, "unit": self.unit,
            "values": self.values.tolist(), "baseline": self.baseline,
            "values_display": (self.values * display_scale).tolist(), "display_unit": display_unit or self.unit,
            "frequencies_hz": clean(self.frequencies_hz),
            "relative_change": clean(self.relative_change()),
            "unstable_values": unstable,
            "errors": [e for e in self.errors if e is not None][:3],
        }


def _sweep(params: OccupantParameters, name: str, values: np.ndarray) -> ParameterSweep:
    variants = [params.replace(**{name: float(v)}) for v in values]
    mass, stiffness, errors = linear_matrices(variants)
    frequencies, shapes, _ = batched_modes(mass, stiffness)
    spec = _SPEC[name]
    return ParameterSweep(parameter=name, symbol=spec.symbol, unit=spec.unit, values=np.asarray(values, float),
                          baseline=float(getattr(params, name)), frequencies_hz=frequencies, shapes=shapes,
                          errors=errors)


def posture_study(params: OccupantParameters, *, step_deg: float | None = None) -> dict[str, ParameterSweep]:
    """Frequencies against seat-pan (0-20 deg), backrest (80-130 deg) and head (70-130 deg) angles."""
    if step_deg is not None:
        if not (math.isfinite(step_deg) and step_deg > 0):
            raise ParameterError(f"posture: angle step {step_deg!r} deg; need a finite step > 0",
                                 parameters=("step_deg",))
        budget.require(f"posture: angle step {step_deg:g} deg", budget.posture_analyses(step_deg),
                       budget.MAX_LINEAR_ANALYSES, "linear analyses", parameters=("step_deg",))
    out = {}
    for name, (low, high, step) in POSTURE_RANGES_DEG.items():
        step = step if step_deg is None else step_deg
        grid = np.unique(np.concatenate([np.arange(low, high + 1e-9, step), PAPER_POSTURE_GRID_DEG[name],
                                         [math.degrees(getattr(params, name))]]))
        grid = grid[(grid >= low - 1e-9) & (grid <= high + 1e-9)]
        out[name] = _sweep(params, name, np.radians(grid))
    return out


def stiffness_study(params: OccupantParameters, *, factors: np.ndarray | None = None,
                    names: Sequence[str] = ELEMENT_STIFFNESS_FIELDS) -> dict[str, ParameterSweep]:
    """Frequencies against each stiffness from 1/1000 to 2 x its baseline (one at a time)."""
    f = STIFFNESS_FACTORS if factors is None else np.asarray(factors, float)
    budget.require(f"stiffness: {f.size} factors for {len(names)} stiffnesses", f.size * len(names),
                   budget.MAX_LINEAR_ANALYSES, "linear analyses", parameters=("factors",))
    return {name: _sweep(params, name, getattr(params, name) * f) for name in names}


def log_sensitivity(params: OccupantParameters, names: Sequence[str] = ELEMENT_STIFFNESS_FIELDS,
                    *, step: float = 1e-4) -> np.ndarray:
    """Normalised sensitivities d ln f_i / d ln k_j at the baseline, (len(names), 5), central differences."""
    variants = []
    for name in names:
        base = getattr(params, name)
        variants += [params.replace(**{name: base * (1 + step)}), params.replace(**{name: base * (1 - step)})]
    frequencies, _, _ = batched_modes(*linear_matrices(variants)[:2])
    up, down = frequencies[0::2], frequencies[1::2]
    return cast("np.ndarray", (np.log(up) - np.log(down)) / (math.log1p(step) - math.log1p(-step)))
