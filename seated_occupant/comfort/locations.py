"""Where vibration is measured, and the ISO 2631-1 comfort method's table of points and axes.

One table, :data:`COMFORT_TABLE`, gives for every measurement point and axis of ISO 2631-1:1997 clause 8
(comfort, 8.2: the seated person's points and axes, Tables 1 and 2) the frequency weighting, the
multiplying factor k of the comfort method and, on the seat surface, the factor of the health method
(clause 7, Annex B). Everything else reads it: the default weightings of a location, the total values
(:mod:`seated_occupant.comfort.total_value`), the assessment notes and the table in docs/comfort.md
(:func:`markdown_table`, kept equal by test/comfort/test_locations.py).

=============== ====== ========= ===================== ==================
point           axis   weighting k, comfort            k, health
=============== ====== ========= ===================== ==================
seat surface    x, y   Wd        1                     1.4
seat surface    z      Wk        1                     1
seat rotation   rx     We        0.63 m/rad            -
seat rotation   ry     We        0.40 m/rad            -
seat rotation   rz     We        0.20 m/rad            -
backrest        x      Wc        0.8                   -
backrest        y, z   Wd        0.5, 0.4              -
feet            x, y   Wk        0.25                  -
feet            z      Wk        0.4                   -
=============== ====== ========= ===================== ==================

Sources: ISO 2631-1:1997 8.2.2 with Tables 1 and 2 (comfort) and 7.2.3 (health), as tabulated and
cross-checked point by point by jmrplens/phonometry, docs/vibration/human/human-vibration.md section 1 (the
standard itself could not be read; docs/comfort.md says what was checked). The rotational factors are in
m/rad: they multiply the We-weighted angular acceleration (rad/s^2) into m/s^2, so rotation and
translation root-sum-square together. The backrest x axis with Wc is excluded from the health
assessment (7.2.3): health uses the seat surface alone (the floor standing in for it, labelled, when no
seat-surface sensor is fitted). The seat floor's rows are the seat surface's: a seat-floor sensor alone
gives floor values, labelled so, as before.
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING, NamedTuple

from seated_occupant.comfort.axes import Axis, MotionAxis, RotationAxis
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "COMFORT_TABLE",
    "AxisFactor",
    "ComfortPoint",
    "MeasurementLocation",
    "axis_factor",
    "comfort_k",
    "default_weightings",
    "markdown_table",
    "point_factors",
    "weighting_phrase",
]


class MeasurementLocation(Enum):
    """Where a signal was measured: it decides the weightings, the labels and which verdicts apply."""

    SEAT_SURFACE = "seat surface"
    SEAT_FLOOR = "seat floor"
    OCCUPANT_HEAD = "occupant head"
    OCCUPANT_TRUNK = "occupant trunk"
    BACKREST = "backrest"
    FEET = "feet"

    @property
    def is_occupant(self) -> bool:
        """Whether the signal is the occupant's own motion (head, trunk) rather than the seat's."""
        return self in (MeasurementLocation.OCCUPANT_HEAD, MeasurementLocation.OCCUPANT_TRUNK)

    @property
    def has_health(self) -> bool:
        """Whether ISO 2631-1 health (clause 7) and motion sickness (clause 9) are assessed here: at the seat
        surface, or at the seat floor standing in for it (labelled)."""
        return self in (MeasurementLocation.SEAT_SURFACE, MeasurementLocation.SEAT_FLOOR)

    @property
    def note(self) -> str:
        """One line saying what values measured here mean."""
        if self is MeasurementLocation.SEAT_SURFACE:
            return "seat-surface values: the location at which ISO 2631-1 defines seated values"
        if self is MeasurementLocation.SEAT_FLOOR:
            return ("floor values: measured at the seat floor; ISO 2631-1 seated values are defined at the seat "
                    "surface, so health and comfort figures describe the floor input, not the occupant's exposure")
        if self in (MeasurementLocation.BACKREST, MeasurementLocation.FEET):
            rows = point_factors(ComfortPoint(self.name.lower()))
            factors = ", ".join(f"{row.k:g}" for row in rows)
            return (f"{self.value} values: ISO 2631-1 comfort (8.2) with {weighting_phrase(self)} and k = "
                    f"{factors} ({', '.join(row.axis.value for row in rows)}); no health assessment, which ISO "
                    "2631-1 makes at the seat surface only")
        return (f"{self.value} motion: no ISO weighting exists; weighted with Wk on every axis by convention, "
                "no health or comfort verdict; compare with the input by r.m.s. ratios")


class ComfortPoint(Enum):
    """A group of axes that ISO 2631-1 8.2 combines into one point vibration total value.

    The seat surface's rotations are a point of their own here, so that the translational seat value
    keeps its meaning; the overall value (the root sum of squares of every point) is the same either way.
    ``floor`` is the seat floor standing in for the seat surface when no seat-surface sensor is fitted.
    """

    SEAT = "seat"
    SEAT_ROTATION = "seat_rotation"
    BACKREST = "backrest"
    FEET = "feet"
    FLOOR = "floor"

    @property
    def location(self) -> MeasurementLocation:
        """The location whose sensor measures this point."""
        return _POINT_LOCATIONS[self]

    @property
    def rotational(self) -> bool:
        """Whether the point's axes are rotations (rad/s^2) rather than translations (m/s^2)."""
        return self is ComfortPoint.SEAT_ROTATION


_POINT_LOCATIONS = {
    ComfortPoint.SEAT: MeasurementLocation.SEAT_SURFACE,
    ComfortPoint.SEAT_ROTATION: MeasurementLocation.SEAT_SURFACE,
    ComfortPoint.BACKREST: MeasurementLocation.BACKREST,
    ComfortPoint.FEET: MeasurementLocation.FEET,
    ComfortPoint.FLOOR: MeasurementLocation.SEAT_FLOOR,
}


class AxisFactor(NamedTuple):
    """One row of the comfort table: a point's axis, its weighting and its multiplying factors.

    ``k`` multiplies the weighted r.m.s. (in ``unit``) into m/s^2 (unit of k: ``k_unit``); ``health_k``
    is the clause-7 factor where health is assessed on this axis, else None.
    """

    point: ComfortPoint
    axis: MotionAxis
    weighting: Weighting
    k: float
    health_k: float | None
    source: str

    @property
    def unit(self) -> str:
        """Unit of the measured (and weighted) quantity: m/s^2, or rad/s^2 for a rotation."""
        return "rad/s^2" if isinstance(self.axis, RotationAxis) else "m/s^2"

    @property
    def k_unit(self) -> str:
        """Unit of ``k``: m/rad for a rotation (k a_w in m/s^2), else 1."""
        return "m/rad" if isinstance(self.axis, RotationAxis) else "1"


_SEAT = "ISO 2631-1 8.2.2, Table 1 (Wd x, y; Wk z); k 8.2.2, health k 7.2.3"
_ROTATION = "ISO 2631-1 8.2.2, Table 2 (We); k 8.2.2 in m/rad"
_BACKREST = "ISO 2631-1 8.2.2, Tables 1 and 2 (Wc x; Wd y, z); k 8.2.2"
_FEET = "ISO 2631-1 8.2.2, Table 1 (Wk); k 8.2.2"
_FLOOR = "as the seat surface: the floor stands in for it (floor values, labelled)"
_X, _Y, _Z = Axis.X, Axis.Y, Axis.Z
_RX, _RY, _RZ = RotationAxis.RX, RotationAxis.RY, RotationAxis.RZ

COMFORT_TABLE: tuple[AxisFactor, ...] = (
    AxisFactor(ComfortPoint.SEAT, _X, Weighting.WD, 1.0, 1.4, _SEAT),
    AxisFactor(ComfortPoint.SEAT, _Y, Weighting.WD, 1.0, 1.4, _SEAT),
    AxisFactor(ComfortPoint.SEAT, _Z, Weighting.WK, 1.0, 1.0, _SEAT),
    AxisFactor(ComfortPoint.SEAT_ROTATION, _RX, Weighting.WE, 0.63, None, _ROTATION),
    AxisFactor(ComfortPoint.SEAT_ROTATION, _RY, Weighting.WE, 0.40, None, _ROTATION),
    AxisFactor(ComfortPoint.SEAT_ROTATION, _RZ, Weighting.WE, 0.20, None, _ROTATION),
    AxisFactor(ComfortPoint.BACKREST, _X, Weighting.WC, 0.8, None, _BACKREST),
    AxisFactor(ComfortPoint.BACKREST, _Y, Weighting.WD, 0.5, None, _BACKREST),
    AxisFactor(ComfortPoint.BACKREST, _Z, Weighting.WD, 0.4, None, _BACKREST),
    AxisFactor(ComfortPoint.FEET, _X, Weighting.WK, 0.25, None, _FEET),
    AxisFactor(ComfortPoint.FEET, _Y, Weighting.WK, 0.25, None, _FEET),
    AxisFactor(ComfortPoint.FEET, _Z, Weighting.WK, 0.4, None, _FEET),
    AxisFactor(ComfortPoint.FLOOR, _X, Weighting.WD, 1.0, 1.4, _FLOOR),
    AxisFactor(ComfortPoint.FLOOR, _Y, Weighting.WD, 1.0, 1.4, _FLOOR),
    AxisFactor(ComfortPoint.FLOOR, _Z, Weighting.WK, 1.0, 1.0, _FLOOR),
)
"""The comfort method's points and axes (module docstring); the floor rows last."""

_BY_KEY = {(row.point, row.axis): row for row in COMFORT_TABLE}


def point_factors(point: ComfortPoint) -> tuple[AxisFactor, ...]:
    """The table's rows of ``point``, in axis order."""
    return tuple(row for row in COMFORT_TABLE if row.point is point)


def _points_of(location: MeasurementLocation) -> tuple[ComfortPoint, ...]:
    points = tuple(p for p in ComfortPoint if p.location is location)
    if not points:
        raise ParameterError(f"location {location.value!r}: ISO 2631-1 defines no comfort point there "
                             f"(points: {', '.join(p.location.value for p in ComfortPoint if not p.rotational)})")
    return points


def axis_factor(location: MeasurementLocation, axis: MotionAxis) -> AxisFactor:
    """The table row of ``axis`` measured at ``location`` (a seat-surface rotation is the seat-rotation point).

    Raises ParameterError naming the location and axis when the method has no such axis there.
    """
    for point in _points_of(location):
        row = _BY_KEY.get((point, axis))
        if row is not None:
            return row
    defined = [row.axis.value for p in _points_of(location) for row in point_factors(p)]
    raise ParameterError(f"{location.value} {getattr(axis, 'value', axis)!s}: ISO 2631-1 has no comfort weighting "
                         f"for this axis at this location; defined: {', '.join(defined)}")


def default_weightings(location: MeasurementLocation) -> Mapping[Axis, Weighting]:
    """The weighting of each translational axis at ``location``: the table's, or Wk on every axis for the
    occupant's own motion (head, trunk), which ISO does not weight (a convention, labelled so)."""
    if location.is_occupant:
        return dict.fromkeys(Axis, Weighting.WK)
    return {a: axis_factor(location, a).weighting for a in Axis}


def comfort_k(location: MeasurementLocation) -> Mapping[Axis, float]:
    """The comfort factor k of each translational axis at ``location`` (ParameterError for head, trunk)."""
    return {a: axis_factor(location, a).k for a in Axis}


def weighting_phrase(location: MeasurementLocation) -> str:
    """The translational weightings at ``location`` in words, e.g. ``"Wd on x and y and Wk on z"``."""
    groups: dict[Weighting, list[str]] = {}
    for axis, weighting in default_weightings(location).items():
        groups.setdefault(weighting, []).append(axis.value)
    parts = []
    for weighting, names in groups.items():
        axes = names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"
        parts.append(f"{weighting.label} on {axes}")
    return " and ".join(parts)


def markdown_table() -> str:
    """The comfort table as Markdown (docs/comfort.md carries it verbatim)."""
    lines = ["| point | axis | weighting | k (comfort) | k (health) | a_w unit | source |",
             "|---|---|---|---|---|---|---|"]
    for row in COMFORT_TABLE:
        k = f"{row.k:g}" + (f" {row.k_unit}" if row.k_unit != "1" else "")
        health = "-" if row.health_k is None else f"{row.health_k:g}"
        lines.append(f"| {row.point.value} | {row.axis.value} | {row.weighting.label} | {k} | {health} | {row.unit} "
                     f"| {row.source} |")
    return "\n".join(lines) + "\n"
