"""One operator's working day made of several operations: daily exposure, pure arithmetic (docs/exposure.md section 4).

Per axis j and operation i (a_w and VDV as measured, without k; k = 1.4, 1.4, 1 from
:data:`~seated_occupant.comfort.assessment.HEALTH_K`; T_i the operation's time in the day, T_meas,i the
measurement's duration, T0 = 8 h):

* partial exposure ``A_j,i(8) = k_j a_wj,i sqrt(T_i / T0)`` and daily ``A_j(8) = sqrt(sum_i A_j,i(8)^2)``
  (UK Control of Vibration at Work Regulations 2005, Schedule 2: "evaluated separately for the x, y and
  z directions"); the EU 2002/44/EC basis is the highest axis of the day, ``max_j A_j(8)``. The order
  matters: the highest axis of each operation combined over the operations overstates a day whose
  operations have different dominant axes;
* partial daily VDV ``k_j VDV_j,i (T_i / T_meas,i)^(1/4)`` and daily ``VDV_j = (sum_i partial^4)^(1/4)``
  (the fourth-power sum of ISO 2631-1 6.3.2, as the HSE calculator's VDV sheet combines operations);
* HSE exposure points ``100 (k a_w / 0.5)^2 T / 8 h`` per axis; they add over operations and the day's
  are the highest axis' (100 at the action value, ``100 (1.15 / 0.5)^2`` = 529 at the limit value);
* time to reach the action and limit values: for one operation alone, ``T0 (value / (k a_w))^2`` on
  the highest axis (the HSE calculator's "time to reach"), and ``T_meas (value / (k VDV))^4`` for VDV;
  for the day, at its mix of operations scaled in time, ``sum T_i (value / A(8))^2`` (and
  ``sum T_i (value / VDV)^4``);
* ISO 2631-1 Annex B: the energy-equivalent ``k a_w,e = A(8) sqrt(T0 / sum T_i)`` of the governing axis
  against the caution zone for ``sum T_i`` (Eq. B.3 with B.1), and the daily VDV against 8.5-17;
* ISO 2631-5: the daily dose of the operations with a spinal dose (Formula 5, t_m the measurement,
  t_d the operation's time) and its Annex C risk.

The EU values, k factors, the 8 h reference and the caution zones are those of
:mod:`~seated_occupant.comfort.assessment`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant import _checks
from seated_occupant.comfort.assessment import (
    CAUTION_ZONE_VDV,
    EU_A8_ACTION,
    EU_A8_LIMIT,
    EU_VDV_ACTION,
    EU_VDV_LIMIT,
    HEALTH_K,
    REFERENCE_DURATION_S,
    CautionZone,
    ExposureZone,
    MeasurementLocation,
    caution_zone_rms_bounds,
)
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.spinal_risk import (
    ShockCondition,
    SpinalOccupant,
    SpinalRisk,
    daily_dose_of_conditions,
    spinal_risk,
)
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from seated_occupant.comfort.metrics import AxisMetrics

__all__ = ["DAY_S", "POINTS_AT_ACTION", "DailyExposure", "DailySpinalDose", "Operation", "OperationExposure",
           "daily_exposure", "exposure_points"]

DAY_S = 24 * 3600.0
POINTS_AT_ACTION = 100.0  # HSE exposure points at the A(8) action value


def exposure_points(a8: float) -> float:
    """HSE exposure points of a (partial or daily) A(8) in m/s^2: ``100 (A(8) / 0.5)^2``."""
    return POINTS_AT_ACTION * (a8 / EU_A8_ACTION) ** 2


@dataclass(frozen=True)
class Operation:
    """One operation of the day: what was measured and how long the operator spends in it.

    ``weighted_rms`` a_w (m/s^2) and ``vdv`` (m/s^1.75) per axis as measured (Wd x, y; Wk z), without
    k; ``measured_s`` the measurement's duration (T_meas); ``exposure_s`` the operation's time in the day
    (T_i, up to 24 h); ``spinal_dose`` D_z (m/s^2) over the same measurement, or None.
    """

    name: str
    exposure_s: float
    location: MeasurementLocation
    weighted_rms: Mapping[Axis, float]
    vdv: Mapping[Axis, float]
    measured_s: float
    spinal_dose: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ParameterError(f"operation name: {_checks.describe(self.name)}, expected a non-empty name")
        what = f"operation {self.name}"
        _checks.within(f"{what}: time in the day", self.exposure_s, low=0.0, low_inclusive=False, high=DAY_S,
                       unit="s")
        _checks.positive(f"{what}: measured duration", self.measured_s, unit="s")
        if not isinstance(self.location, MeasurementLocation) or self.location.is_occupant:
            raise ParameterError(f"{what}: location {_checks.describe(self.location)}, expected the seat surface or "
                                 "the seat floor (daily exposure is assessed at the seat)")
        if not self.weighted_rms:
            raise ParameterError(f"{what}: no axis measured, expected a_w of at least one axis")
        if set(self.vdv) != set(self.weighted_rms):
            raise ParameterError(f"{what}: VDV of axes {_axes(self.vdv)} but a_w of {_axes(self.weighted_rms)}, "
                                 "expected both for the same axes")
        for axis, value in self.weighted_rms.items():
            _checks.within(f"{what}: a_w {_axis_name(axis)}", value, low=0.0, unit="m/s^2")
        for axis, value in self.vdv.items():
            _checks.within(f"{what}: VDV {_axis_name(axis)}", value, low=0.0, unit="m/s^1.75")
        if self.spinal_dose is not None:
            _checks.within(f"{what}: spinal dose D_z", self.spinal_dose, low=0.0, unit="m/s^2")

    @classmethod
    def from_metrics(cls, name: str, axes: Mapping[Axis, AxisMetrics], *, exposure_s: float,
                     location: MeasurementLocation, spinal_dose: float | None = None) -> Operation:
        """An operation from the ISO 2631-1 metrics of its measurement (a_w, VDV, duration)."""
        if not axes:
            raise ParameterError(f"operation {name}: no axis measured, expected the metrics of at least one axis")
        durations = {m.duration_s for m in axes.values()}
        if len(durations) != 1:
            raise InputSignalError(f"operation {name}: the axes were measured over different durations "
                                   f"{sorted(durations)} s, expected one measurement")
        return cls(name=name, exposure_s=exposure_s, location=location,
                   weighted_rms={a: m.rms for a, m in axes.items()}, vdv={a: m.vdv for a, m in axes.items()},
                   measured_s=durations.pop(), spinal_dose=spinal_dose)


def _axis_name(axis: object) -> str:
    return axis.value if isinstance(axis, Axis) else _checks.describe(axis)


def _axes(values: Mapping[Axis, float]) -> str:
    return ", ".join(_axis_name(a) for a in values) or "none"


def _time_to(value: float, rate: float, exponent: int, reference_s: float) -> float:
    """``reference_s (value / rate)^exponent``: the time at which a dose growing as ``rate`` reaches
    ``value`` (inf for no exposure)."""
    return reference_s * (value / rate) ** exponent if rate > 0 else math.inf


@dataclass(frozen=True)
class OperationExposure:
    """One operation's share of the day (m/s^2, VDV m/s^1.75, times s)."""

    operation: Operation
    partial_a8: Mapping[Axis, float]  # k a_w sqrt(T / 8 h)
    points: Mapping[Axis, float]  # HSE points
    points_per_hour: Mapping[Axis, float]
    partial_vdv: Mapping[Axis, float]  # k VDV (T / T_meas)^(1/4)
    governing_axis: Axis  # highest k a_w of the operation
    time_to_action_s: float  # this operation alone, A(8)
    time_to_limit_s: float
    vdv_time_to_action_s: float  # this operation alone, VDV (highest k VDV)
    vdv_time_to_limit_s: float


@dataclass(frozen=True)
class DailySpinalDose:
    """ISO 2631-5 over the day: Formula 5 over the operations with a spinal dose, and Annex C."""

    operations: tuple[str, ...]  # those with a dose, in order
    missing: tuple[str, ...]  # those without one (not in the daily dose)
    daily_dose: float  # D_zd, m/s^2
    risk: SpinalRisk


@dataclass(frozen=True)
class DailyExposure:
    """The operator's day (m/s^2, VDV m/s^1.75, times s)."""

    operations: tuple[OperationExposure, ...]
    location: MeasurementLocation
    total_s: float  # sum of the operations' times
    a8: Mapping[Axis, float]  # per axis
    vdv: Mapping[Axis, float]  # daily VDV per axis
    points: Mapping[Axis, float]  # HSE points per axis
    governing_axis: Axis  # EU basis: the highest A(8) of the day
    daily_a8: float
    a8_zone: ExposureZone
    governing_vdv_axis: Axis
    daily_vdv: float
    vdv_zone: ExposureZone
    daily_points: float  # of the governing axis
    time_to_action_s: float  # at the day's mix, A(8)
    time_to_limit_s: float
    vdv_time_to_action_s: float  # at the day's mix, VDV
    vdv_time_to_limit_s: float
    energy_equivalent_rms: float  # k a_w,e of the governing axis over total_s (ISO 2631-1 Eq. B.3)
    rms_caution_bounds: tuple[float, float]
    rms_caution_zone: CautionZone
    vdv_caution_zone: CautionZone
    spinal: DailySpinalDose | None  # None when no operation has a spinal dose

    @property
    def points_at_limit(self) -> float:
        """HSE points at the limit value (529)."""
        return exposure_points(EU_A8_LIMIT)


def _operation(op: Operation) -> OperationExposure:
    k_rms = {a: HEALTH_K[a] * v for a, v in op.weighted_rms.items()}
    k_vdv = {a: HEALTH_K[a] * v for a, v in op.vdv.items()}
    share = op.exposure_s / REFERENCE_DURATION_S
    partial = {a: v * math.sqrt(share) for a, v in k_rms.items()}
    governing = max(k_rms, key=lambda a: k_rms[a])
    highest_vdv = max(k_vdv.values())
    return OperationExposure(
        operation=op, partial_a8=partial, points={a: exposure_points(v) for a, v in partial.items()},
        points_per_hour={a: exposure_points(v) * 3600.0 / REFERENCE_DURATION_S for a, v in k_rms.items()},
        partial_vdv={a: v * (op.exposure_s / op.measured_s) ** 0.25 for a, v in k_vdv.items()},
        governing_axis=governing,
        time_to_action_s=_time_to(EU_A8_ACTION, k_rms[governing], 2, REFERENCE_DURATION_S),
        time_to_limit_s=_time_to(EU_A8_LIMIT, k_rms[governing], 2, REFERENCE_DURATION_S),
        vdv_time_to_action_s=_time_to(EU_VDV_ACTION, highest_vdv, 4, op.measured_s),
        vdv_time_to_limit_s=_time_to(EU_VDV_LIMIT, highest_vdv, 4, op.measured_s),
    )


def _spinal(operations: Sequence[Operation], occupant: SpinalOccupant | None) -> DailySpinalDose | None:
    conditions = [ShockCondition(op.spinal_dose, op.measured_s, op.exposure_s)
                  for op in operations if op.spinal_dose is not None]
    if not conditions:
        return None
    dose = daily_dose_of_conditions(conditions)
    return DailySpinalDose(operations=tuple(op.name for op in operations if op.spinal_dose is not None),
                           missing=tuple(op.name for op in operations if op.spinal_dose is None),
                           daily_dose=dose, risk=spinal_risk(dose, occupant))


def daily_exposure(operations: Sequence[Operation], *, occupant: SpinalOccupant | None = None) -> DailyExposure:
    """The day of ``operations`` (see the module docstring); ``occupant`` for the Annex C risk (default:
    the worked example's). Every operation must give the same axes at one location, and the day at most
    24 h."""
    ops = tuple(operations)
    if not ops:
        raise InputSignalError("daily exposure: no operations, expected at least one")
    for op in ops:
        if not isinstance(op, Operation):
            raise ParameterError(f"daily exposure: {_checks.describe(op)}, expected an Operation")
    first = ops[0]
    for op in ops[1:]:
        if op.location is not first.location:
            raise ParameterError(f"operation {op.name}: measured at the {op.location.value}, operation {first.name} "
                                 f"at the {first.location.value}; expected one location for the day")
        if set(op.weighted_rms) != set(first.weighted_rms):
            raise ParameterError(f"operation {op.name}: axes {_axes(op.weighted_rms)}, operation {first.name} axes "
                                 f"{_axes(first.weighted_rms)}; expected the same axes for every operation")
    total = math.fsum(op.exposure_s for op in ops)
    if total > DAY_S:
        raise ParameterError(f"daily exposure: the operations add up to {total / 3600:g} h, expected at most 24 h")
    shares = tuple(_operation(op) for op in ops)
    axes = [a for a in Axis if a in first.weighted_rms]
    a8 = {a: math.sqrt(math.fsum(s.partial_a8[a] ** 2 for s in shares)) for a in axes}
    vdv = {a: math.fsum(s.partial_vdv[a] ** 4 for s in shares) ** 0.25 for a in axes}
    points = {a: math.fsum(s.points[a] for s in shares) for a in axes}
    governing = max(a8, key=lambda a: a8[a])
    governing_vdv = max(vdv, key=lambda a: vdv[a])
    daily_a8, daily_vdv = a8[governing], vdv[governing_vdv]
    energy_equivalent = daily_a8 * math.sqrt(REFERENCE_DURATION_S / total)
    bounds = caution_zone_rms_bounds(total)
    return DailyExposure(
        operations=shares, location=first.location, total_s=total, a8=a8, vdv=vdv, points=points,
        governing_axis=governing, daily_a8=daily_a8, a8_zone=ExposureZone.of(daily_a8, EU_A8_ACTION, EU_A8_LIMIT),
        governing_vdv_axis=governing_vdv, daily_vdv=daily_vdv,
        vdv_zone=ExposureZone.of(daily_vdv, EU_VDV_ACTION, EU_VDV_LIMIT), daily_points=points[governing],
        time_to_action_s=_time_to(EU_A8_ACTION, daily_a8, 2, total),
        time_to_limit_s=_time_to(EU_A8_LIMIT, daily_a8, 2, total),
        vdv_time_to_action_s=_time_to(EU_VDV_ACTION, daily_vdv, 4, total),
        vdv_time_to_limit_s=_time_to(EU_VDV_LIMIT, daily_vdv, 4, total),
        energy_equivalent_rms=energy_equivalent, rms_caution_bounds=bounds,
        rms_caution_zone=CautionZone.of(energy_equivalent, bounds),
        vdv_caution_zone=CautionZone.of(daily_vdv, CAUTION_ZONE_VDV), spinal=_spinal(ops, occupant),
    )
