"""ISO 2631-1 comfort from every instrumented point: point and overall vibration total values (8.2).

With ``a_wj`` the weighted r.m.s. of axis j (m/s^2, rotations rad/s^2) and ``k_j`` its factor from
:data:`~seated_occupant.comfort.locations.COMFORT_TABLE`:

* point vibration total value (ISO 2631-1 Eq. 10), over the axes of one point::

      a_v,point = sqrt(sum_j (k_j a_wj)^2)                    m/s^2

* overall vibration total value, over the points measured (the root sum of squares of the point values,
  which is the same as over every k-weighted axis, so grouping the seat rotations with the seat or on
  their own gives one overall value)::

      a_v = sqrt(sum_points a_v,point^2)                       m/s^2

  read on the Annex C comfort scale (:func:`~seated_occupant.comfort.assessment.comfort_reactions`; the
  bands are stated for the overall value). Every measured axis is summed: no axis is dropped for being
  small.

The seat floor stands in for the seat surface's translational point when no seat-surface sensor is
fitted (labelled ``floor``); when the seat surface is measured the floor is the seat's input and stays
out of the overall value. Health (clause 7, Annex B, 2002/44/EC) stays on the seat surface where one is
measured, else on the floor, labelled (:func:`assess_points`).

A pipeline stage weights each sensor with the table's weightings (:func:`comfort_channels` gives the
``ChannelSpec`` rows of a :class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`), then passes
the r.m.s. values to :func:`point_total_value` and the points to :func:`overall_total_value`, or the
metrics of every location to :func:`assess_points`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from seated_occupant import _checks
from seated_occupant.comfort.assessment import (
    REFERENCE_DURATION_S,
    ComfortReaction,
    HealthAssessment,
    assess_health,
    comfort_reactions,
)
from seated_occupant.comfort.axes import Axis, MotionAxis, RotationAxis
from seated_occupant.comfort.locations import (
    AxisFactor,
    ComfortPoint,
    MeasurementLocation,
    axis_factor,
    point_factors,
)
from seated_occupant.comfort.metrics import AxisMetrics, ChannelSpec, finite_or_none
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping, Sequence

__all__ = [
    "AxisComponent",
    "OverallComfort",
    "PointTotal",
    "PointsAssessment",
    "assess_points",
    "comfort_channels",
    "overall_total_value",
    "point_total_value",
]


@dataclass(frozen=True)
class AxisComponent:
    """One axis of a point: its table row and its weighted r.m.s. ``weighted_rms`` (in ``factor.unit``)."""

    factor: AxisFactor
    weighted_rms: float

    @property
    def k_weighted_rms(self) -> float:
        """k a_w, m/s^2 (the axis's contribution to the total values)."""
        return self.factor.k * self.weighted_rms

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: weighting, a_w with its unit, k with its unit, k a_w in m/s^2."""
        f = self.factor
        return {"weighting": f.weighting.label, "a_w": {"value": finite_or_none(self.weighted_rms), "unit": f.unit},
                "k": {"value": f.k, "unit": f.k_unit},
                "k_a_w": {"value": finite_or_none(self.k_weighted_rms), "unit": "m/s^2"}}


@dataclass(frozen=True)
class PointTotal:
    """The point vibration total value of one :class:`ComfortPoint` from the axes measured there."""

    point: ComfortPoint
    components: tuple[AxisComponent, ...]

    @property
    def value(self) -> float:
        """a_v of the point, sqrt(sum (k a_w)^2), m/s^2."""
        return math.sqrt(sum(c.k_weighted_rms ** 2 for c in self.components))

    @property
    def axes(self) -> tuple[MotionAxis, ...]:
        """The axes measured at the point, in table order."""
        return tuple(c.factor.axis for c in self.components)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: the location, the value in m/s^2 and each axis (:meth:`AxisComponent.as_dict`)."""
        return {"location": self.point.location.value, "value": finite_or_none(self.value), "unit": "m/s^2",
                "axes": {c.factor.axis.value: c.as_dict() for c in self.components}}


def point_total_value(point: ComfortPoint, weighted_rms: Mapping[MotionAxis, float]) -> PointTotal:
    """Point vibration total value of ``point`` from the weighted r.m.s. of its axes (m/s^2, rotations rad/s^2).

    The axes given must belong to the point (ParameterError naming the axis otherwise) and their values be
    finite and >= 0 (ParameterError naming axis and value); at least one axis.
    """
    rows = {row.axis: row for row in point_factors(point)}
    if not weighted_rms:
        raise ParameterError(f"{point.value} total value: need the weighted r.m.s. of at least one axis")
    unknown = [getattr(a, "value", str(a)) for a in weighted_rms if a not in rows]
    if unknown:
        raise ParameterError(f"{point.value} total value: axis {', '.join(unknown)} is not an axis of this point "
                             f"(axes: {', '.join(a.value for a in rows)})")
    components = tuple(
        AxisComponent(row, _checks.within(f"{point.value} {axis.value} weighted r.m.s.", weighted_rms[axis], low=0.0,
                                          unit=row.unit))
        for axis, row in rows.items() if axis in weighted_rms)
    return PointTotal(point, components)


@dataclass(frozen=True)
class OverallComfort:
    """The overall vibration total value of the points measured and its Annex C comfort reactions."""

    points: tuple[PointTotal, ...]
    reactions: tuple[ComfortReaction, ...]
    notes: tuple[str, ...]

    @property
    def total_value(self) -> float:
        """a_v = sqrt(sum a_v,point^2), m/s^2."""
        return math.sqrt(sum(p.value ** 2 for p in self.points))

    def point(self, point: ComfortPoint) -> PointTotal | None:
        """The total value of ``point``, or None where it was not measured."""
        return next((p for p in self.points if p.point is point), None)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: the overall value, its reactions, the points (``"seat"``, ``"backrest"``, ...) and notes."""
        return {"total_value": {"value": finite_or_none(self.total_value), "unit": "m/s^2"},
                "reactions": [r.label for r in self.reactions],
                "points": {p.point.value: p.as_dict() for p in self.points}, "notes": list(self.notes)}


def overall_total_value(points: Iterable[PointTotal]) -> OverallComfort:
    """Overall vibration total value of ``points`` (one each; the floor only without the seat surface's
    translational point, which it stands in for) and the comfort reactions it falls in."""
    given = tuple(points)
    if not given:
        raise ParameterError("overall total value: need at least one point total value")
    names = [p.point.value for p in given]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ParameterError(f"overall total value: point {', '.join(repeated)} given more than once")
    if ComfortPoint.FLOOR.value in names and ComfortPoint.SEAT.value in names:
        raise ParameterError("overall total value: floor and seat given together; the floor stands in for the "
                             "seat surface only when no seat-surface sensor is fitted")
    ordered = tuple(sorted(given, key=lambda p: list(ComfortPoint).index(p.point)))
    notes = [f"overall vibration total value (ISO 2631-1 8.2) of the points {', '.join(p.point.value for p in ordered)}"
             ", read on the Annex C comfort scale"]
    if ComfortPoint.FLOOR.value in names:
        notes.append("floor values stand in for the seat surface (no seat-surface sensor): the overall value "
                     "describes the floor input, not the occupant's exposure at the seat")
    total = math.sqrt(sum(p.value ** 2 for p in ordered))
    return OverallComfort(ordered, comfort_reactions(total), tuple(notes))


def comfort_channels(location: MeasurementLocation, axes: Sequence[MotionAxis], *, first_column: int = 0,
                     prefix: str = "") -> list[ChannelSpec]:
    """The :class:`ChannelSpec` rows that weight ``axes`` of one sensor at ``location`` with the table's
    weightings: axis i reads input column ``first_column + i``; names are ``prefix + axis`` (``"rx"``)."""
    return [ChannelSpec(prefix + axis.value, first_column + i, axis_factor(location, axis).weighting)
            for i, axis in enumerate(axes)]


@dataclass(frozen=True)
class PointsAssessment:
    """ISO 2631-1 at every instrumented point: the overall comfort, the health of one location and notes.

    ``health_location``: the seat surface where one is measured, else the seat floor (None: neither).
    """

    comfort: OverallComfort
    health: HealthAssessment | None
    health_location: MeasurementLocation | None
    notes: tuple[str, ...]

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: ``overall`` (:meth:`OverallComfort.as_dict`), ``health`` with its location, ``notes``."""
        out: dict[str, Any] = {"overall": self.comfort.as_dict(), "notes": list(self.notes)}
        if self.health is not None and self.health_location is not None:
            out["health"] = {"location": self.health_location.value, **self.health.as_dict()}
        return out


def _measured_points(location: MeasurementLocation,
                     axes: Mapping[MotionAxis, AxisMetrics]) -> list[PointTotal]:
    """The point totals of one location's metrics, each axis checked to carry the table's weighting."""
    by_point: dict[ComfortPoint, dict[MotionAxis, float]] = {}
    for axis, metrics in axes.items():
        row = axis_factor(location, axis)
        if metrics.weighting is not row.weighting:
            label = metrics.weighting.label if metrics.weighting else "no weighting"
            raise ParameterError(f"{location.value} {axis.value}: metrics weighted with {label}; the ISO 2631-1 "
                                 f"comfort method weights this axis with {row.weighting.label}")
        by_point.setdefault(row.point, {})[axis] = metrics.rms
    return [point_total_value(point, values) for point, values in by_point.items()]


def assess_points(metrics: Mapping[MeasurementLocation, Mapping[MotionAxis, AxisMetrics]], *,
                  exposure_s: float = REFERENCE_DURATION_S) -> PointsAssessment:
    """Comfort at every instrumented point and health at one, from each location's weighted metrics.

    ``metrics``: per location (seat surface, seat floor, backrest, feet), the metrics of each axis measured,
    weighted as the table says (ParameterError otherwise, or for an occupant location). The seat floor counts
    as a point only without seat-surface translation; health uses the seat surface's x, y, z where measured,
    else the floor's.
    """
    occupant = [loc.value for loc in metrics if loc.is_occupant]
    if occupant:
        raise ParameterError(f"comfort points: {', '.join(occupant)} is the occupant's own motion, not an ISO 2631-1 "
                             "measurement point")
    points = [p for loc, axes in metrics.items() if axes for p in _measured_points(loc, axes)]
    notes = []
    if any(p.point is ComfortPoint.SEAT for p in points):
        if any(p.point is ComfortPoint.FLOOR for p in points):
            notes.append("floor values left out of the overall value: the seat surface is measured")
        points = [p for p in points if p.point is not ComfortPoint.FLOOR]
    comfort = overall_total_value(points)
    health_location = next((loc for loc in (MeasurementLocation.SEAT_SURFACE, MeasurementLocation.SEAT_FLOOR)
                            if any(isinstance(a, Axis) for a in metrics.get(loc, {}))), None)
    health = None
    if health_location is not None:
        translational = {a: m for a, m in metrics[health_location].items() if not isinstance(a, RotationAxis)}
        health = assess_health({a: translational[a] for a in Axis if a in translational}, exposure_s=exposure_s)
        notes.append(f"health (ISO 2631-1 clause 7, 2002/44/EC) at the {health_location.value}"
                     + ("" if health_location is MeasurementLocation.SEAT_SURFACE else
                        " (no seat-surface sensor: floor values, not the occupant's exposure)"))
    else:
        notes.append("no health assessment: ISO 2631-1 assesses health at the seat surface, and neither it nor "
                     "the seat floor is measured")
    return PointsAssessment(comfort, health, health_location, tuple(notes))
