"""The paper's three-step identification of an occupant (Section 2.3, Equations 10-13).

1. Inertia and geometry: taken from the starting occupant file as they are.
2. Stiffness: the grouped stiffnesses (k1 = k2 "seat", k3 = k4 "backrest", kt1 "hip", kt2 "neck", the
   paper's groupings) are fitted to target frequencies, weighted as Eq. 10 (2 on f1, 1 on f2, 1 on the
   rest). Targets given as natural frequencies are matched to the undamped natural frequencies; targets
   taken from the peaks of a measured curve are matched to the peaks of the model's STH (a resonance
   peak of a damped curve lies below the natural frequency), alternating with step 3.
3. Damping: the grouped dampers (default c1 = c2 and c3 = c4; ct1, ct2 held, as the paper's Table 3
   leaves them) are fitted to the target STH magnitude: Eq. 12's normalised curve difference (here in
   least squares over the target points in the band) plus Eq. 13's peak difference, weights 1 and 2.

Both steps are bounded least squares in the logarithm of each group's value (bounds from the parameter
table), with a weak pull towards the starting values so that an under-determined step (more groups than
targets, like the paper's four stiffnesses from two frequencies) returns the smallest change that meets
the targets. Which groups the targets determine is read from the singular values of the target
sensitivities: a group whose value can move along an (almost) null direction is reported undetermined.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.analysis import budget
from seated_occupant.analysis.frf import frequency_responses
from seated_occupant.errors import ParameterError, SeatedOccupantError, SolverError
from seated_occupant.io.targets import TargetCurve, curve_peaks
from seated_occupant.occupant.linear import Output, linearize, natural_modes
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import PARAMETER_TABLE, OccupantParameters

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

__all__ = [
    "DAMPING_GROUPS",
    "PAPER_INITIAL",
    "STIFFNESS_GROUPS",
    "Identification",
    "IdentifySettings",
    "identify_occupant",
    "sth_error",
]

STIFFNESS_GROUPS: dict[str, tuple[str, ...]] = {
    "seat": ("seat_spring_1_stiffness", "seat_spring_2_stiffness"),
    "backrest": ("backrest_spring_3_stiffness", "backrest_spring_4_stiffness"),
    "hip": ("hip_torsional_stiffness",),
    "neck": ("neck_torsional_stiffness",),
}
DAMPING_GROUPS: dict[str, tuple[str, ...]] = {
    "seat": ("seat_damper_1", "seat_damper_2"),
    "backrest": ("backrest_damper_3", "backrest_damper_4"),
    "hip": ("hip_torsional_damper",),
    "neck": ("neck_torsional_damper",),
}
#: The paper's Table 3 initial values (SI units), the optimiser's starting point.
PAPER_INITIAL: dict[str, float] = {
    "seat_spring_1_stiffness": 80e3, "seat_spring_2_stiffness": 80e3, "backrest_spring_3_stiffness": 100e3,
    "backrest_spring_4_stiffness": 100e3, "hip_torsional_stiffness": 2e3, "neck_torsional_stiffness": 1e3,
    "seat_damper_1": 1.5e3, "seat_damper_2": 1.5e3, "backrest_damper_3": 1.5e3, "backrest_damper_4": 1.5e3,
    "hip_torsional_damper": 0.3e3, "neck_torsional_damper": 0.2e3,
}
_SPEC = {spec.name: spec for spec in PARAMETER_TABLE}
#: Weight of the pull towards the starting values, per unit of log change (small: targets dominate).
_PRIOR_WEIGHT = 1e-3
#: Relative singular value below which a direction of the parameters is taken as not determined.
_NULL_TOLERANCE = 1e-2


@dataclass(frozen=True, kw_only=True)
class IdentifySettings:
    """Options of the identification (keyword-only)."""

    stiffness_groups: tuple[str, ...] = ("seat", "backrest", "hip", "neck")
    damping_groups: tuple[str, ...] = ("seat", "backrest")
    frequency_weights: tuple[float, ...] = (2.0, 1.0)
    curve_weight: float = 1.0
    peak_weight: float = 2.0
    band_hz: tuple[float, float] = (0.5, 20.0)
    frequency_tolerance: float = 0.005
    curve_tolerance: float = 0.3
    start_from_paper_initial: bool = False

    def __post_init__(self) -> None:
        for name, groups, known in (("stiffness", self.stiffness_groups, STIFFNESS_GROUPS),
                                    ("damping", self.damping_groups, DAMPING_GROUPS)):
            unknown = [g for g in groups if g not in known]
            if unknown or len(set(groups)) != len(groups):
                raise ParameterError(f"identify: {name} groups {list(groups)!r}; each once, from {', '.join(known)}")
        low, high = self.band_hz
        if not 0 <= low < high:
            raise ParameterError(f"identify: band {self.band_hz!r} Hz; need 0 <= low < high")
        budget.require("identify: band", high, budget.IDENTIFY_MAX_BAND_HZ, "Hz", parameters=("band_hz",))
        if not (math.isfinite(self.curve_tolerance) and self.curve_tolerance > 0):
            raise ParameterError(f"identify: curve tolerance {self.curve_tolerance!r}; need a finite number > 0",
                                 parameters=("curve_tolerance",))

    def weight(self, index: int) -> float:
        """Eq. 10 weight of target frequency ``index`` (0-based); 1 beyond the given weights."""
        return self.frequency_weights[index] if index < len(self.frequency_weights) else 1.0


@dataclass(frozen=True)
class StepReport:
    """One fitting step: groups fitted, start and result values (SI), what was determined, cost."""

    groups: tuple[str, ...]
    start: dict[str, float]
    fitted: dict[str, float]
    determined: dict[str, bool]
    singular_values: list[float]
    evaluations: int
    cost: float
    at_bound: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Identification:
    """Result: the starting and fitted occupants, targets met, steps and the STH curves."""

    start: OccupantParameters
    fitted: OccupantParameters
    target_frequencies_hz: list[float]
    fitted_frequencies_hz: list[float]
    frequency_kind: str
    curve: TargetCurve | None
    fitted_curve: np.ndarray | None
    start_curve: np.ndarray | None
    stiffness_step: StepReport | None
    damping_step: StepReport | None
    settings: IdentifySettings
    fit_band_hz: tuple[float, float] = (0.5, 20.0)

    def frequency_errors(self) -> list[float]:
        """Relative error of each target frequency, unit-free."""
        return [c / t - 1 for c, t in zip(self.fitted_frequencies_hz, self.target_frequencies_hz, strict=True)]

    def curve_rms_error(self, band_hz: tuple[float, float] = (1.0, 10.0)) -> float | None:
        """r.m.s. of (fitted - target) / target magnitude over the band, unit-free (None without a curve)."""
        if self.curve is None or self.fitted_curve is None:
            return None
        return sth_error(self.curve, self.fitted_curve, band_hz)

    def undetermined(self) -> list[str]:
        """Parameter groups the targets could not determine, e.g. ``stiffness:hip``."""
        return self._groups(determined=False)

    def determined(self) -> list[str]:
        """Parameter groups the targets determined, e.g. ``damping:seat``."""
        return self._groups(determined=True)

    def _groups(self, *, determined: bool) -> list[str]:
        out = []
        for kind, step in (("stiffness", self.stiffness_step), ("damping", self.damping_step)):
            if step is not None:
                out += [f"{kind}:{g}" for g, ok in step.determined.items() if ok is determined]
        return out

    def band_errors(self) -> dict[str, dict[str, Any]] | None:  # Any: JSON/YAML-ready values of mixed types
        """The fitted STH against the target curve per report band (see :func:`.iso5982.band_errors`)."""
        from seated_occupant.analysis.iso5982 import band_errors

        if self.curve is None or self.fitted_curve is None:
            return None
        return band_errors(self.curve, self.fitted_curve)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready report (SI units, unit-free errors)."""
        def step(s: StepReport | None) -> dict[str, Any] | None:  # Any: JSON/YAML-ready values of mixed types
            return None if s is None else {
                "groups": list(s.groups), "start": s.start, "fitted": s.fitted, "determined": s.determined,
                "singular_values": s.singular_values, "evaluations": s.evaluations, "cost": s.cost,
                "at_bound": s.at_bound}

        return {
            "frequency_kind": self.frequency_kind,
            "target_frequencies_hz": self.target_frequencies_hz,
            "fitted_frequencies_hz": self.fitted_frequencies_hz,
            "frequency_errors": self.frequency_errors(),
            "sth_rms_error_1_10_hz": self.curve_rms_error(),
            "sth_rms_error_fit_band": None if self.curve is None else self.curve_rms_error(self.fit_band_hz),
            "fit_band_hz": list(self.fit_band_hz),
            "curve_tolerance": self.settings.curve_tolerance,
            "sth_error_per_band": self.band_errors(),
            "determined": self.determined(),
            "stiffness_step": step(self.stiffness_step),
            "damping_step": step(self.damping_step),
            "undetermined": self.undetermined(),
            "fitted_parameters": {name: getattr(self.fitted, name) for names in
                                  (*STIFFNESS_GROUPS.values(), *DAMPING_GROUPS.values()) for name in names},
            "target_curve": None if self.curve is None else self.curve.as_dict(),
            "fitted_curve_magnitude": None if self.fitted_curve is None else np.abs(self.fitted_curve).tolist(),
            "start_curve_magnitude": None if self.start_curve is None else np.abs(self.start_curve).tolist(),
        }


def sth_error(curve: TargetCurve, model_curve: np.ndarray, band_hz: tuple[float, float]) -> float:
    """r.m.s. relative magnitude error of ``model_curve`` (complex or magnitude, on the curve's points) in the band."""
    f = curve.frequencies_hz
    sel = (f >= band_hz[0]) & (f <= band_hz[1]) & (curve.magnitude > 0)
    if not np.any(sel):
        raise ParameterError(f"identify: target curve has no point in {band_hz!r} Hz")
    return float(np.sqrt(np.mean((np.abs(model_curve[sel]) / curve.magnitude[sel] - 1) ** 2)))


def _with_groups(params: OccupantParameters, groups: dict[str, tuple[str, ...]], values: dict[str, float]
                 ) -> OccupantParameters:
    return params.replace(**{name: values[g] for g, names in groups.items() if g in values for name in names})


def _model_sth(params: OccupantParameters, frequencies_hz: np.ndarray) -> np.ndarray:
    responses = frequency_responses(linearize(build_model(params)), frequencies_hz, [Output.HEAD_VERTICAL])
    return cast("np.ndarray", responses[0])


def _model_frequencies(params: OccupantParameters, kind: str, count: int, band_hz: tuple[float, float]) -> np.ndarray:
    """The model's first ``count`` natural frequencies, or its STH peak frequencies (natural ones fill gaps)."""
    natural = natural_modes(linearize(build_model(params))).frequencies_hz
    if kind == "natural":
        return natural[:count]
    grid = np.arange(max(band_hz[0], 0.2), band_hz[1], 0.01)
    peaks = curve_peaks(grid, np.abs(_model_sth(params, grid)))
    return np.array([peaks[i] if i < len(peaks) else natural[i] for i in range(count)])


def _bounds(names: Sequence[str], start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of ln(value / start) from the parameter table (an open zero bound: 1e-4 x start)."""
    low, high = [], []
    for name, s in zip(names, start, strict=True):
        spec = _SPEC[name]
        minimum = spec.minimum if spec.minimum > 0 else s * 1e-4
        low.append(math.log(max(minimum, s * 1e-4) / s))
        high.append(math.log(spec.maximum / s))
    return np.array(low), np.array(high)


def _fit(residual: Callable[[dict[str, float]], np.ndarray], groups: Sequence[str], start: dict[str, float],
         first_names: Sequence[str], what: str) -> tuple[dict[str, float], StepReport]:
    """Bounded least squares in ln(value / start) with the pull towards the start; returns values and report."""
    from scipy.optimize import least_squares

    x0 = np.array([start[g] for g in groups])
    low, high = _bounds(first_names, x0)
    evaluations = [0]

    def values(x: np.ndarray) -> dict[str, float]:
        # exp(log(bound / start)) * start can round past the bound; the table's range is the limit.
        within = np.clip(x0 * np.exp(x), x0 * np.exp(low), x0 * np.exp(high))
        top = np.array([_SPEC[name].maximum for name in first_names])
        return {g: float(v) for g, v in zip(groups, np.minimum(within, top), strict=True)}

    def full(x: np.ndarray) -> np.ndarray:
        evaluations[0] += 1
        return np.concatenate([residual(values(x)), _PRIOR_WEIGHT * x])

    result = least_squares(full, np.zeros(x0.size), bounds=(low, high), x_scale=1.0, xtol=1e-12, ftol=1e-12,
                           gtol=1e-12, max_nfev=400 * max(1, x0.size))
    if result.status <= 0 or not np.all(np.isfinite(result.x)):
        raise SolverError(f"identify: the {what} fit did not converge ({result.message})")
    fitted = values(result.x)
    jac = result.jac[:-x0.size]
    singular = np.linalg.svd(jac, compute_uv=False) if jac.size else np.zeros(0)
    determined = _determined(jac, groups)
    at_bound = [g for g, x, lo, hi in zip(groups, result.x, low, high, strict=True) if x - lo < 1e-6 or hi - x < 1e-6]
    report = StepReport(groups=tuple(groups), start=dict(start), fitted=fitted, determined=determined,
                        singular_values=singular.tolist(), evaluations=evaluations[0], cost=float(result.cost),
                        at_bound=at_bound)
    return fitted, report


def _determined(jac: np.ndarray, groups: Sequence[str]) -> dict[str, bool]:
    """A group is determined unless it has a sizeable share in a direction the residuals do not see."""
    if jac.size == 0:
        return dict.fromkeys(groups, False)
    _, s, vt = np.linalg.svd(jac, full_matrices=True)
    largest = s[0] if s.size else 0.0
    rank = int(np.sum(s > _NULL_TOLERANCE * largest)) if largest > 0 else 0
    null = vt[rank:]
    share = np.sqrt(np.sum(null ** 2, axis=0)) if null.size else np.zeros(len(groups))
    return {g: bool(v < 0.3) for g, v in zip(groups, share, strict=True)}


def identify_occupant(start: OccupantParameters, *, frequencies_hz: Sequence[float] | None = None,
                      curve: TargetCurve | None = None, settings: IdentifySettings | None = None) -> Identification:
    """Fit stiffness to target frequencies and damping to a target STH curve (both optional, one needed).

    Args:
        start: the occupant whose inertia, geometry and posture are kept (step 1) and whose stiffness and
            damping start the fit (or the paper's Table 3 initial values with ``start_from_paper_initial``).
        frequencies_hz: target natural frequencies, Hz, ascending (modes 1, 2, ...); default: the peaks
            of ``curve``.
        curve: target STH magnitude (its phase, if any, is reported by band, not fitted).

    Raises:
        ParameterError: no target, or targets that make no sense (not ascending, no peak in the curve).
        SolverError: a step does not converge, the stiffness step misses a target frequency by more
            than ``settings.frequency_tolerance``, the fitted STH misses the target curve by more than
            ``settings.curve_tolerance`` r.m.s. over the fit band, or the fit ends where no occupant within
            the parameter bounds exists (a target none can reach).
    """
    s = IdentifySettings() if settings is None else settings
    if frequencies_hz is None and curve is None:
        raise ParameterError("identify: give target frequencies, a target curve, or both")
    params = start
    if s.start_from_paper_initial:
        params = params.replace(**PAPER_INITIAL)
    kind = "natural"
    band = s.band_hz
    if curve is not None:
        band = (max(band[0], float(curve.frequencies_hz[0])), min(band[1], float(curve.frequencies_hz[-1])))
        if band[0] >= band[1]:
            raise ParameterError(f"identify: target curve {curve.source!r} has no point in {s.band_hz!r} Hz")
    if frequencies_hz is None:
        assert curve is not None
        sel = (curve.frequencies_hz >= band[0]) & (curve.frequencies_hz <= band[1])
        targets = curve_peaks(curve.frequencies_hz[sel], curve.magnitude[sel])
        if not targets:
            raise ParameterError(f"identify: target curve {curve.source!r} has no peak in {band!r} Hz; "
                                 "give the target frequencies")
        kind = "sth_peak"
    else:
        targets = [float(f) for f in frequencies_hz]
        if not targets or any(not (math.isfinite(f) and f > 0) for f in targets) or np.any(np.diff(targets) <= 0):
            raise ParameterError(f"identify: target frequencies {targets!r} Hz must be positive and ascending")
        if len(targets) > 5:
            raise ParameterError(f"identify: {len(targets)} target frequencies; the model has 5 modes")
    start_params = params
    stiffness_report = damping_report = None
    weights = np.array([s.weight(i) for i in range(len(targets))])
    target_array = np.array(targets)

    f_fit = target_fit = np.zeros(0)
    if curve is not None:
        sel = (curve.frequencies_hz >= band[0]) & (curve.frequencies_hz <= band[1])
        f_fit, target_fit = curve.frequencies_hz[sel], curve.magnitude[sel]
        budget.require(f"identify: target curve {curve.source!r} in {band[0]:g}-{band[1]:g} Hz", f_fit.size,
                       budget.IDENTIFY_MAX_CURVE_POINTS, "points", parameters=("curve",))

    def stiffness_residual(values: dict[str, float]) -> np.ndarray:
        try:
            trial = _with_groups(params, STIFFNESS_GROUPS, values)
            got = _model_frequencies(trial, kind, len(targets), band)
        except SeatedOccupantError:
            return np.full(len(targets), 10.0)
        return cast("np.ndarray", weights * (got / target_array - 1))

    def damping_residual(values: dict[str, float]) -> np.ndarray:
        assert curve is not None
        trial = _with_groups(params, DAMPING_GROUPS, values)
        try:
            model = np.abs(_model_sth(trial, f_fit))
        except SeatedOccupantError:
            return np.full(f_fit.size + 1, 10.0)
        scale = float(np.mean(target_fit))
        curve_part = math.sqrt(s.curve_weight / f_fit.size) * (model - target_fit) / scale
        peak_part = math.sqrt(s.peak_weight) * (model.max() - target_fit.max()) / target_fit.max()
        return np.concatenate([curve_part, [peak_part]])

    rounds = 3 if (kind == "sth_peak" and curve is not None and s.damping_groups) else 1
    for _ in range(rounds):
        if s.stiffness_groups:
            start_values = {g: getattr(params, STIFFNESS_GROUPS[g][0]) for g in s.stiffness_groups}
            values, stiffness_report = _fit(stiffness_residual, s.stiffness_groups, start_values,
                                            [STIFFNESS_GROUPS[g][0] for g in s.stiffness_groups], "stiffness")
            params = _with_groups(params, STIFFNESS_GROUPS, values)
        if curve is not None and s.damping_groups:
            start_values = {g: getattr(params, DAMPING_GROUPS[g][0]) for g in s.damping_groups}
            values, damping_report = _fit(damping_residual, s.damping_groups, start_values,
                                          [DAMPING_GROUPS[g][0] for g in s.damping_groups], "damping")
            params = _with_groups(params, DAMPING_GROUPS, values)
    if stiffness_report is not None:
        # The start of the first round is what the user gave.
        first = {g: getattr(start_params, STIFFNESS_GROUPS[g][0]) for g in s.stiffness_groups}
        stiffness_report = _restart(stiffness_report, first)
    if damping_report is not None:
        first = {g: getattr(start_params, DAMPING_GROUPS[g][0]) for g in s.damping_groups}
        damping_report = _restart(damping_report, first)
    target_text = (f"target frequencies {', '.join(f'{t:.4g}' for t in targets)} Hz" if curve is None
                   else f"target curve {curve.source!r}")
    try:
        fitted_frequencies = _model_frequencies(params.replace(source=None), kind, len(targets), band)
        fitted_curve = None if curve is None else _model_sth(params.replace(source=None), curve.frequencies_hz)
    except SolverError:
        raise
    except SeatedOccupantError as error:
        # The first clause says what is wrong with the occupant; its advice is for a file, not for a fit.
        reason = str(error).split("; ")[0]
        raise SolverError(f"identify: no occupant within the parameter bounds reaches the {target_text} (the fit "
                          f"ends at {_fitted_text(stiffness_report, damping_report)}: {reason})") from None
    errors = fitted_frequencies / target_array - 1
    if s.stiffness_groups and np.max(np.abs(errors)) > s.frequency_tolerance:
        worst = int(np.argmax(np.abs(errors)))
        raise SolverError(f"identify: the stiffness fit did not converge to the targets: f{worst + 1} "
                          f"{fitted_frequencies[worst]:.4g} Hz for a target of {targets[worst]:.4g} Hz "
                          f"({100 * errors[worst]:+.2f} %, tolerance {100 * s.frequency_tolerance:g} %)")
    start_curve = None
    if curve is not None and fitted_curve is not None:
        missed = sth_error(curve, fitted_curve, band)
        if not missed <= s.curve_tolerance:
            raise SolverError(f"identify: the fitted STH misses the {target_text} by {100 * missed:.2f} % r.m.s. "
                              f"over {band[0]:g}-{band[1]:g} Hz (tolerance {100 * s.curve_tolerance:g} %)")
        start_curve = _model_sth(start_params, curve.frequencies_hz)
    return Identification(start=start_params, fitted=params, target_frequencies_hz=targets,
                          fitted_frequencies_hz=fitted_frequencies.tolist(), frequency_kind=kind, curve=curve,
                          fitted_curve=fitted_curve, start_curve=start_curve, stiffness_step=stiffness_report,
                          damping_step=damping_report, settings=s, fit_band_hz=band)


def _fitted_text(*steps: StepReport | None) -> str:
    """The fitted group values of ``steps``, e.g. ``stiffness seat 6.66 N/m...``, for messages."""
    parts = []
    for kind, step, groups in zip(("stiffness", "damping"), steps, (STIFFNESS_GROUPS, DAMPING_GROUPS), strict=True):
        if step is not None:
            parts += [f"{g} {kind} {v:.4g} {_SPEC[groups[g][0]].unit}" for g, v in step.fitted.items()]
    return ", ".join(parts) or "the starting values"


def _restart(report: StepReport, start: dict[str, float]) -> StepReport:
    return StepReport(groups=report.groups, start=start, fitted=report.fitted, determined=report.determined,
                      singular_values=report.singular_values, evaluations=report.evaluations, cost=report.cost,
                      at_bound=report.at_bound)
