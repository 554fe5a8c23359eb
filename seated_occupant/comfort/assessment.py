"""Health and comfort assessment of seated whole-body vibration (ISO 2631-1:1997, EU 2002/44/EC).

* Health (ISO 2631-1 clause 7): each axis weighted and multiplied by k = 1.4, 1.4, 1 (x, y, z); the
  assessment uses the highest k-weighted axis. Daily exposure ``A(8) = k a_w sqrt(T_exp / 8 h)`` and daily
  ``VDV = k VDV_meas (T_exp / T_meas)^(1/4)`` (the record is taken as representative of the exposure
  ``T_exp``, default 8 h) against the EU 2002/44/EC action and limit values (0.5 and 1.15 m/s^2 A(8);
  9.1 and 21 m/s^1.75 VDV) and against the ISO 2631-1 Annex B health guidance caution zone: r.m.s. zone
  of Eq. (B.1), ``a_w T^(1/2)`` constant through 0.43 and 0.86 m/s^2 at 8 h (about 3 and 6 m/s^2 at
  10 min), so bounds ``0.43 sqrt(8 h / T_exp)`` and ``0.86 sqrt(8 h / T_exp)``; VDV zone 8.5-17 m/s^1.75.
  Annex B is mainly based on 4-8 h exposures; Figure B.1 spans 10 min to 24 h.
* Comfort (clause 8): total value ``a_v = sqrt(sum (k a_w)^2)`` with each location's weightings and k
  (:data:`~seated_occupant.comfort.locations.COMFORT_TABLE`: k = 1, 1, 1 at the seat surface and floor,
  0.8, 0.5, 0.4 at the backrest, 0.25, 0.25, 0.4 at the feet) and every (overlapping) public-transport
  comfort band that contains it, e.g. 0.55 m/s^2 is "a little uncomfortable" and "fairly uncomfortable".
  The total value is an ISO quantity only at an ISO point (seat surface, backrest, feet, or the seat floor,
  labelled as floor values) with that point's ISO weightings (Wd, Wd, Wk at the seat): otherwise
  :func:`assess_record` gives no comfort assessment, only the root-sum-square of the weighted r.m.s.
  (``RecordAssessment.weighted_rss``) with the reason it is not a total value
  (``RecordAssessment.total_value_caveat``). Several points together (and the seat rotations) make the
  overall value of :mod:`seated_occupant.comfort.total_value`. Health and motion sickness: seat surface
  and floor only.
* Location decides meaning: ISO seated values are defined at the seat surface. Metrics of a seat-floor
  sensor are floor values (labelled so). Head and trunk have no ISO weighting: by convention here they
  are weighted with Wk on every axis and get no health/comfort verdict; compare them with the input by
  r.m.s. ratios (:func:`rms_ratio`). SEAT (seat surface over floor, :func:`seat_transmissibility`) needs
  both signals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import (
    MeasurementLocation,
    axis_factor,
    comfort_k,
    default_weightings,
    weighting_phrase,
)
from seated_occupant.comfort.metrics import (
    AxisMetrics,
    ChannelSpec,
    RunningRmsMethod,
    WeightedMetricsStream,
    finite_or_none,
)
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, Weighting
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from numpy.typing import ArrayLike

__all__ = [
    "CAUTION_ZONE_RMS_8H",
    "CAUTION_ZONE_VDV",
    "COMFORT_K",
    "DEFAULT_WEIGHTINGS",
    "EU_A8_ACTION",
    "EU_A8_LIMIT",
    "EU_VDV_ACTION",
    "EU_VDV_LIMIT",
    "HEALTH_K",
    "REFERENCE_DURATION_S",
    "Axis",
    "CautionZone",
    "ComfortAssessment",
    "ComfortReaction",
    "ExposureZone",
    "HealthAssessment",
    "MeasurementLocation",
    "RecordAssessment",
    "RmsRatio",
    "assess_comfort",
    "assess_health",
    "assess_metrics",
    "assess_record",
    "caution_zone_rms_bounds",
    "check_settle_time",
    "comfort_reactions",
    "rms_ratio",
    "seat_transmissibility",
    "total_value_caveat",
]


# The seat surface's rows of the comfort table (comfort/locations.py), by the names the package has always used.
DEFAULT_WEIGHTINGS: Mapping[Axis, Weighting] = default_weightings(MeasurementLocation.SEAT_SURFACE)
HEALTH_K: Mapping[Axis, float] = {a: float(axis_factor(MeasurementLocation.SEAT_SURFACE, a).health_k or 0.0)
                                  for a in Axis}
COMFORT_K: Mapping[Axis, float] = comfort_k(MeasurementLocation.SEAT_SURFACE)
REFERENCE_DURATION_S = 8 * 3600.0
EU_A8_ACTION, EU_A8_LIMIT = 0.5, 1.15  # m/s^2, Directive 2002/44/EC Art. 3
EU_VDV_ACTION, EU_VDV_LIMIT = 9.1, 21.0  # m/s^1.75
CAUTION_ZONE_RMS_8H = (0.43, 0.86)  # m/s^2 at 8 h, ISO 2631-1 Eq. (B.1) zone
CAUTION_ZONE_VDV = (8.5, 17.0)  # m/s^1.75, ISO 2631-1 Annex B


class ExposureZone(Enum):
    """Position against the EU 2002/44/EC exposure action and limit values."""

    BELOW_ACTION = "below the exposure action value"
    ABOVE_ACTION = "at or above the exposure action value, below the limit value"
    ABOVE_LIMIT = "at or above the exposure limit value"

    @classmethod
    def of(cls, value: float, action: float, limit: float) -> ExposureZone:
        """The zone of ``value`` against the ``action`` and ``limit`` values."""
        return cls.BELOW_ACTION if value < action else cls.ABOVE_ACTION if value < limit else cls.ABOVE_LIMIT


class CautionZone(Enum):
    """Position against the ISO 2631-1 Annex B health guidance caution zone."""

    BELOW = "below the caution zone (health effects not clearly documented)"
    WITHIN = "within the caution zone (caution: potential health risks)"
    ABOVE = "above the caution zone (health risks likely)"

    @classmethod
    def of(cls, value: float, bounds: tuple[float, float]) -> CautionZone:
        """The zone of ``value`` against the caution zone ``bounds`` (lower, upper)."""
        return cls.BELOW if value < bounds[0] else cls.WITHIN if value <= bounds[1] else cls.ABOVE


class ComfortReaction(Enum):
    """ISO 2631-1 C.2.3 likely reactions in public transport; band ``[low, high)`` in m/s^2 (bands overlap)."""

    NOT_UNCOMFORTABLE = ("not uncomfortable", 0.0, 0.315)
    A_LITTLE_UNCOMFORTABLE = ("a little uncomfortable", 0.315, 0.63)
    FAIRLY_UNCOMFORTABLE = ("fairly uncomfortable", 0.5, 1.0)
    UNCOMFORTABLE = ("uncomfortable", 0.8, 1.6)
    VERY_UNCOMFORTABLE = ("very uncomfortable", 1.25, 2.5)
    EXTREMELY_UNCOMFORTABLE = ("extremely uncomfortable", 2.0, math.inf)

    @property
    def label(self) -> str:
        """The reaction as ISO 2631-1 words it."""
        return self.value[0]

    @property
    def band(self) -> tuple[float, float]:
        """(low, high) bounds of the band in m/s^2; low inclusive, high exclusive."""
        return self.value[1], self.value[2]


def comfort_reactions(total_value: float) -> tuple[ComfortReaction, ...]:
    """Every comfort band containing ``total_value`` (m/s^2), mildest first."""
    value = _checks.within("comfort total value", total_value, low=0.0, unit="m/s^2")
    return tuple(r for r in ComfortReaction if r.band[0] <= value < r.band[1])


def caution_zone_rms_bounds(exposure_s: float) -> tuple[float, float]:
    """Eq. (B.1) caution zone (lower, upper) for a daily exposure ``exposure_s`` (m/s^2)."""
    factor = math.sqrt(REFERENCE_DURATION_S / _exposure(exposure_s))
    return CAUTION_ZONE_RMS_8H[0] * factor, CAUTION_ZONE_RMS_8H[1] * factor


def _exposure(exposure_s: float) -> float:
    return _checks.positive("daily exposure", exposure_s, unit="s")


@dataclass(frozen=True)
class HealthAssessment:
    """Health assessment from the highest k-weighted axis (m/s^2, VDV in m/s^1.75)."""

    exposure_s: float
    measured_s: float
    k_weighted_rms: Mapping[Axis, float]
    k_weighted_vdv: Mapping[Axis, float]  # of the record, before scaling to the exposure
    governing_axis: Axis  # highest k a_w
    governing_vdv_axis: Axis  # highest k VDV
    a8: float
    daily_vdv: float
    a8_zone: ExposureZone
    vdv_zone: ExposureZone
    rms_caution_bounds: tuple[float, float]
    rms_caution_zone: CautionZone
    vdv_caution_zone: CautionZone

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready layout (units beside values; a verdict only where its value is finite)."""
        a8, vdv = finite_or_none(self.a8), finite_or_none(self.daily_vdv)
        rms_value = finite_or_none(self.k_weighted_rms[self.governing_axis])
        return {
            "exposure_h": self.exposure_s / 3600, "k": {a.value: HEALTH_K[a] for a in self.k_weighted_rms},
            "k_weighted_rms": {a.value: {"value": finite_or_none(v), "unit": "m/s^2"}
                               for a, v in self.k_weighted_rms.items()},
            "governing_axis": self.governing_axis.value, "a8": {"value": a8, "unit": "m/s^2"},
            "a8_eu_2002_44": self.a8_zone.value if a8 is not None else None,
            "daily_vdv": {"value": vdv, "unit": "m/s^1.75"},
            "daily_vdv_axis": self.governing_vdv_axis.value,
            "vdv_eu_2002_44": self.vdv_zone.value if vdv is not None else None,
            "iso_caution_zone_rms": {"bounds": list(self.rms_caution_bounds), "unit": "m/s^2",
                                     "zone": self.rms_caution_zone.value if rms_value is not None else None},
            "iso_caution_zone_vdv": {"bounds": list(CAUTION_ZONE_VDV), "unit": "m/s^1.75",
                                     "zone": self.vdv_caution_zone.value if vdv is not None else None},
        }


def assess_health(axes: Mapping[Axis, AxisMetrics], *, exposure_s: float = REFERENCE_DURATION_S) -> HealthAssessment:
    """Health assessment of seat (or, labelled, floor) metrics of one to three axes."""
    if not axes:
        raise ParameterError("health assessment: need the metrics of at least one axis")
    exposure = _exposure(exposure_s)
    measured = next(iter(axes.values())).duration_s
    k_rms = {axis: HEALTH_K[axis] * m.rms for axis, m in axes.items()}
    k_vdv = {axis: HEALTH_K[axis] * m.vdv for axis, m in axes.items()}
    governing = max(k_rms, key=lambda a: k_rms[a])
    governing_vdv = max(k_vdv, key=lambda a: k_vdv[a])
    a8 = k_rms[governing] * math.sqrt(exposure / REFERENCE_DURATION_S)
    daily_vdv = k_vdv[governing_vdv] * (exposure / measured) ** 0.25
    bounds = caution_zone_rms_bounds(exposure)
    return HealthAssessment(
        exposure_s=exposure, measured_s=measured, k_weighted_rms=k_rms, k_weighted_vdv=k_vdv,
        governing_axis=governing, governing_vdv_axis=governing_vdv, a8=a8, daily_vdv=daily_vdv,
        a8_zone=ExposureZone.of(a8, EU_A8_ACTION, EU_A8_LIMIT),
        vdv_zone=ExposureZone.of(daily_vdv, EU_VDV_ACTION, EU_VDV_LIMIT),
        rms_caution_bounds=bounds, rms_caution_zone=CautionZone.of(k_rms[governing], bounds),
        vdv_caution_zone=CautionZone.of(daily_vdv, CAUTION_ZONE_VDV),
    )


@dataclass(frozen=True)
class ComfortAssessment:
    """Comfort assessment: the total value a_v (m/s^2), the k factors used and the reactions it falls in."""

    total_value: float  # a_v, m/s^2
    k_factors: Mapping[Axis, float]
    reactions: tuple[ComfortReaction, ...]

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready layout: the total value with its unit and the comfort bands containing it."""
        return {"total_value": {"value": finite_or_none(self.total_value), "unit": "m/s^2"},
                "reactions": [r.label for r in self.reactions]}


def assess_comfort(axes: Mapping[Axis, AxisMetrics], *,
                   location: MeasurementLocation = MeasurementLocation.SEAT_SURFACE) -> ComfortAssessment:
    """Total value a_v (the location's k over the axes given: 1, 1, 1 at the seat) and the comfort reactions it
    falls in."""
    if not axes:
        raise ParameterError("comfort assessment: need the metrics of at least one axis")
    k = comfort_k(location)
    total = math.sqrt(sum((k[axis] * m.rms) ** 2 for axis, m in axes.items()))
    return ComfortAssessment(total_value=total, k_factors={a: k[a] for a in axes}, reactions=comfort_reactions(total))


class RmsRatio(NamedTuple):
    """Output over input r.m.s.: unweighted (about the means) and weighted."""

    unweighted: float
    weighted: float


def rms_ratio(output: AxisMetrics, input_: AxisMetrics) -> RmsRatio:
    """Transmissibility as r.m.s. ratios, e.g. head (Wk by convention) over seat floor."""
    if input_.unweighted_rms_about_mean == 0 or input_.rms == 0:
        raise InputSignalError(
            f"{input_.name}: input r.m.s. is zero; the ratio {output.name}/{input_.name} is undefined")
    return RmsRatio(output.unweighted_rms_about_mean / input_.unweighted_rms_about_mean, output.rms / input_.rms)


def seat_transmissibility(seat_surface: AxisMetrics, floor: AxisMetrics) -> float:
    """SEAT = a_w(seat surface) / a_w(floor), both with the same weighting (dimensionless)."""
    if seat_surface.weighting is not floor.weighting:
        raise ParameterError(
            f"SEAT: seat surface {seat_surface.name} and floor {floor.name} must share one weighting, got "
            f"{seat_surface.weighting} and {floor.weighting}"
        )
    return rms_ratio(seat_surface, floor).weighted


@dataclass(frozen=True)
class RecordAssessment:
    """Everything assessed about one record: per-axis metrics, motion sickness, health, comfort and notes."""

    location: MeasurementLocation
    axes: Mapping[Axis, AxisMetrics]
    motion_sickness: AxisMetrics | None  # vertical, Wf (MSDV); seat locations with a z axis only
    health: HealthAssessment | None  # None for occupant (head, trunk) signals
    comfort: ComfortAssessment | None  # ISO total value a_v and reactions; None unless total_value_caveat is None
    notes: tuple[str, ...]
    weighted_rss: float  # sqrt(sum a_w^2) over the axes as weighted (m/s^2); a_v when comfort is given and k = 1
    total_value_caveat: str | None  # why weighted_rss is not an ISO total value (None: it is one)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready layout of the whole assessment, the one the command, the node and the bag tools print.

        Keys: ``location``, ``notes``, ``running_rms``, ``axes`` (per axis: weighting, metrics with units,
        additional-method reasons), then ``total_value`` (an ISO total value, with its k factors) or
        ``weighted_rss`` (with the reason it is not one), ``motion_sickness``, ``comfort`` and ``health``
        where assessed. Non-finite values are None, and so is a verdict drawn from one.
        """
        weightings = {a.value: m.weighting.label if m.weighting else None for a, m in self.axes.items()}
        rss = finite_or_none(self.weighted_rss)
        out: dict[str, Any] = {
            "location": self.location.value, "notes": list(self.notes),
            "running_rms": next(iter(self.axes.values())).running_method.value,
            "axes": {a.value: {"weighting": weightings[a.value], "metrics": m.as_dict(),
                               "additional_methods": list(m.additional_methods_reasons)}
                     for a, m in self.axes.items()},
        }
        if self.total_value_caveat is None:
            k = comfort_k(self.location)
            value = rss if self.comfort is None else finite_or_none(self.comfort.total_value)  # k a_w, k != 1
            out["total_value"] = {"value": value, "unit": "m/s^2", "k": {a.value: k[a] for a in self.axes},
                                  "weightings": weightings}
        else:
            out["weighted_rss"] = {"value": rss, "unit": "m/s^2", "weightings": weightings,
                                   "iso_total_value": False, "reason": self.total_value_caveat}
        if self.motion_sickness is not None:
            out["motion_sickness"] = {"axis": "z", "weighting": Weighting.WF.label,
                                      "msdv": {"value": finite_or_none(self.motion_sickness.msdv), "unit": "m/s^1.5"}}
        if self.comfort is not None:
            out["comfort"] = self.comfort.as_dict()
        if self.health is not None:
            out["health"] = self.health.as_dict()
        return out


def total_value_caveat(location: MeasurementLocation, weightings: Mapping[Axis, Weighting]) -> str | None:
    """Why the k-weighted root-sum-square of these weighted axes is not the ISO 2631-1 total value a_v, or None
    if it is: an ISO point with its weightings (Wd on x and y and Wk on z at the seat surface and floor; Wc on
    x and Wd on y and z at the backrest; Wk on x, y and z at the feet)."""
    if location.is_occupant:
        return f"{location.value} signal: ISO 2631-1 defines the total value at the seat, not on the occupant"
    expected = default_weightings(location)
    off = [f"{a.value} {w.label}" for a, w in weightings.items() if w is not expected[a]]
    if off:
        return f"non-ISO weightings ({', '.join(off)}): the ISO total value uses {weighting_phrase(location)}"
    return None


def check_settle_time(settle_s: float, n_samples: int, sample_rate_hz: float, *, tau_s: float = 1.0) -> int:
    """Settle samples ``round(settle_s fs)`` of a record of ``n_samples``; ParameterError unless at least
    ``tau_s`` of the record is left to measure (MTVV needs one running-r.m.s. window)."""
    settle_s = _checks.within("settle_s", settle_s, low=0.0, unit="s")
    settle = int(round(settle_s * sample_rate_hz))
    if settle == 0:
        return 0  # a record shorter than tau: the metrics say so
    duration = n_samples / sample_rate_hz
    if settle >= n_samples:
        relation = "exceeds" if settle > n_samples else "is as long as"
        raise ParameterError(
            f"settle time: {settle_s:g} s {relation} the record ({duration:g} s, {n_samples} samples), expected a "
            f"settle time that leaves at least tau = {tau_s:g} s to measure", parameters=("settle_s",))
    if n_samples - settle < max(1, int(round(tau_s * sample_rate_hz))):
        raise ParameterError(
            f"settle time: {settle_s:g} s leaves {(n_samples - settle) / sample_rate_hz:g} s of the {duration:g} s "
            f"record, expected at least tau = {tau_s:g} s after the settle time (MTVV)", parameters=("settle_s",))
    return settle


def assess_record(acceleration: Mapping[Axis, ArrayLike], sample_rate_hz: float, *,
                  location: MeasurementLocation = MeasurementLocation.SEAT_FLOOR,
                  weightings: Mapping[Axis, Weighting] | None = None, exposure_s: float = REFERENCE_DURATION_S,
                  tau_s: float = 1.0, running_method: RunningRmsMethod = RunningRmsMethod.LINEAR,
                  settle_s: float = 0.0, start_window_s: float = DEFAULT_START_WINDOW_S) -> RecordAssessment:
    """Weight, measure and assess one to three axes of equal length (m/s^2, uniform ``sample_rate_hz``).

    Default weightings: the location's (comfort/locations.py: Wd, Wd, Wk at seat locations, Wc, Wd, Wd at the
    backrest, Wk at the feet); Wk on every axis for head/trunk signals.
    ``settle_s``: leading seconds weighted but not measured; ``start_window_s``: the filters start from
    the mean of this leading span (see :class:`WeightedMetricsStream`). Comfort (a_v and reactions) only
    where a_v is the ISO total value (see :func:`total_value_caveat`).
    """
    if not acceleration:
        raise InputSignalError("acceleration: need at least one axis")
    axes = [a for a in Axis if a in acceleration]
    columns = [np.asarray(acceleration[a], dtype=np.float64) for a in axes]
    lengths = {a.value: c.shape for a, c in zip(axes, columns, strict=True)}
    if any(c.ndim != 1 for c in columns) or len({c.shape for c in columns}) != 1 or columns[0].size == 0:
        raise InputSignalError(f"acceleration: axes must be non-empty 1-D arrays of one length, got {lengths}")
    data = np.column_stack(columns)
    for axis, column in zip(axes, columns, strict=True):
        _checks.finite_samples(f"acceleration {axis.value}", column)
    default = default_weightings(location)
    chosen = {a: (weightings or {}).get(a, default[a]) for a in axes}
    channels = [ChannelSpec(a.value, i, chosen[a]) for i, a in enumerate(axes)]
    sickness = Axis.Z in axes and location.has_health
    if sickness:
        channels.append(ChannelSpec("z (Wf)", axes.index(Axis.Z), Weighting.WF))
    # Before the stream: a settle time far beyond the record would not fit its sample counters.
    check_settle_time(settle_s, data.shape[0], _checks.sample_rate(sample_rate_hz),
                      tau_s=_checks.positive("tau_s", tau_s, unit="s"))
    stream = WeightedMetricsStream(sample_rate_hz, channels, tau_s=tau_s, running_method=running_method,
                                   settle_s=settle_s, start_window_s=start_window_s)
    stream.update(data, outputs=False)
    stream.flush(outputs=False)
    metrics = stream.metrics()
    settling = ([f"first {stream.settle_samples / stream.sample_rate_hz:g} s weighted but not measured (settling)"]
                if stream.settle_samples else [])
    return assess_metrics({a: metrics[a.value] for a in axes}, location=location,
                          motion_sickness=metrics["z (Wf)"] if sickness else None, exposure_s=exposure_s,
                          notes=settling)


def assess_metrics(axes: Mapping[Axis, AxisMetrics], *, location: MeasurementLocation = MeasurementLocation.SEAT_FLOOR,
                   motion_sickness: AxisMetrics | None = None, exposure_s: float = REFERENCE_DURATION_S,
                   notes: Sequence[str] = ()) -> RecordAssessment:
    """The assessment of metrics already measured (e.g. by the live pipeline), as :func:`assess_record` gives it.

    ``axes``: per-axis metrics, each with its weighting; ``motion_sickness``: the vertical Wf channel of a seat
    location (MSDV), or None; ``notes``: lines about the measurement, placed after the location's note.
    """
    if not axes:
        raise InputSignalError("assessment: need the metrics of at least one axis")
    per_axis = {a: axes[a] for a in Axis if a in axes}
    default = default_weightings(location)
    unweighted = [m.name for m in per_axis.values() if m.weighting is None]
    if unweighted:
        raise ParameterError(f"assessment: channel(s) {', '.join(unweighted)} carry no frequency weighting")
    chosen = {a: m.weighting for a, m in per_axis.items() if m.weighting is not None}
    all_notes = [location.note, *notes]
    off_default = [f"{a.value}: {w.label}" for a, w in chosen.items() if w is not default[a]]
    if off_default:
        all_notes.append("non-default weightings " + ", ".join(off_default))
    health = comfort = None
    caveat = total_value_caveat(location, chosen)
    if not location.is_occupant:
        if location.has_health:
            health = assess_health(per_axis, exposure_s=exposure_s)
        if off_default and health is not None:
            all_notes.append("health figures use the chosen weightings; ISO 2631-1 and 2002/44/EC define them for "
                             "Wd (x, y) and Wk (z), so with other weightings they are indicative only")
        if caveat is None:
            comfort = assess_comfort(per_axis, location=location)
        else:
            all_notes.append(f"no comfort assessment: {caveat}")
        assessed = " and ".join(what for what, done in (("health", health), ("comfort", comfort)) if done)
        if len(per_axis) < 3 and assessed:
            all_notes.append(f"{assessed} from axes {', '.join(a.value for a in per_axis)} only")
    rss = math.sqrt(sum(m.rms ** 2 for m in per_axis.values()))
    return RecordAssessment(location=location, axes=per_axis,
                            motion_sickness=motion_sickness if location.has_health else None, health=health,
                            comfort=comfort, notes=tuple(all_notes), weighted_rss=rss, total_value_caveat=caveat)
