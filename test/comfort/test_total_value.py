"""Point and overall vibration total values (ISO 2631-1 8.2) against values computed independently from
the weightings' analog definitions, the comfort reactions, the health location and the refusals."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from seated_occupant.comfort.assessment import HEALTH_K, ComfortReaction
from seated_occupant.comfort.axes import Axis, MotionAxis, RotationAxis
from seated_occupant.comfort.locations import ComfortPoint, MeasurementLocation
from seated_occupant.comfort.metrics import AxisMetrics, RunningRmsMethod, WeightedMetricsStream
from seated_occupant.comfort.total_value import (
    assess_points,
    comfort_channels,
    overall_total_value,
    point_total_value,
)
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import ParameterError
from seated_occupant.synthetic import signals

X, Y, Z = Axis.X, Axis.Y, Axis.Z
RX, RY, RZ = RotationAxis.RX, RotationAxis.RY, RotationAxis.RZ
FS = 1000.0

# The weightings' analog definitions (ISO 8041 / ISO 2631-1 Table 3: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6),
# evaluated here as ratios of polynomials in s, independently of seated_occupant.comfort.weighting.
ANALOG = {"Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
          "Wd": (0.4, 100, 2, 2, 0.63, None, None, None, None),
          "Wc": (0.4, 100, 8, 8, 0.63, None, None, None, None), "We": (0.4, 100, 1, 1, 0.63, None, None, None, None)}


def _magnitude_squared(name: str, f: np.ndarray) -> np.ndarray:
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = ANALOG[name]
    s = 2j * np.pi * f
    w = {k: 2 * np.pi * v for k, v in (("1", f1), ("2", f2), ("3", f3), ("4", f4)) if v is not None}
    numerator = np.polyval([1, 0, 0], s) * np.polyval([1 / w["3"], 1], s)
    denominator = (np.polyval([1, math.sqrt(2) * w["1"], w["1"] ** 2], s)
                   * np.polyval([1 / w["2"] ** 2, math.sqrt(2) / w["2"], 1], s)
                   * np.polyval([1 / w["4"] ** 2, 1 / (q4 * w["4"]), 1], s))
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        numerator = numerator * (w5 / w6) ** 2 * np.polyval([1 / w5 ** 2, 1 / (q5 * w5), 1], s)
        denominator = denominator * np.polyval([1 / w6 ** 2, 1 / (q6 * w6), 1], s)
    return np.abs(numerator / denominator) ** 2


@cache
def _flat_band_ratio(name: str) -> float:
    """a_w / a_rms for a flat PSD over 0.5-20 Hz: sqrt of the band mean of |W|^2 (continuous integral)."""
    f = np.linspace(0.5, 20.0, 400_001)
    return math.sqrt(float(np.trapezoid(_magnitude_squared(name, f), f)) / 19.5)


# The twelve axes: point, axis, weighting name, k (ISO 2631-1 8.2.2).
TWELVE = [(ComfortPoint.SEAT, X, "Wd", 1.0), (ComfortPoint.SEAT, Y, "Wd", 1.0), (ComfortPoint.SEAT, Z, "Wk", 1.0),
          (ComfortPoint.SEAT_ROTATION, RX, "We", 0.63), (ComfortPoint.SEAT_ROTATION, RY, "We", 0.4),
          (ComfortPoint.SEAT_ROTATION, RZ, "We", 0.2), (ComfortPoint.BACKREST, X, "Wc", 0.8),
          (ComfortPoint.BACKREST, Y, "Wd", 0.5), (ComfortPoint.BACKREST, Z, "Wd", 0.4),
          (ComfortPoint.FEET, X, "Wk", 0.25), (ComfortPoint.FEET, Y, "Wk", 0.25), (ComfortPoint.FEET, Z, "Wk", 0.4)]


def _expected_points() -> dict[ComfortPoint, float]:
    squares: dict[ComfortPoint, float] = {}
    for point, _, name, k in TWELVE:
        squares[point] = squares.get(point, 0.0) + (k * _flat_band_ratio(name)) ** 2
    return {p: math.sqrt(v) for p, v in squares.items()}


def test_the_independent_reference_is_the_researched_one() -> None:
    # a_w / a_rms 0.86453 (Wk), 0.40468 (Wd), 0.78481 (Wc), 0.26425 (We); overall 1.33827 m/s^2.
    assert [round(_flat_band_ratio(n), 5) for n in ("Wk", "Wd", "Wc", "We")] == [0.86453, 0.40468, 0.78481, 0.26425]
    points = _expected_points()
    assert math.sqrt(sum(v * v for v in points.values())) == pytest.approx(1.33827, abs=5e-6)


def _measured_twelve_axes(duration_s: float) -> dict[MeasurementLocation, dict[MotionAxis, AxisMetrics]]:
    """Twelve independent unit-r.m.s. flat 0.5-20 Hz multisines, weighted by the library per location."""
    rng = np.random.default_rng(2631)
    by_location: dict[MeasurementLocation, list[MotionAxis]] = {
        MeasurementLocation.SEAT_SURFACE: [X, Y, Z, RX, RY, RZ], MeasurementLocation.BACKREST: [X, Y, Z],
        MeasurementLocation.FEET: [X, Y, Z]}
    out: dict[MeasurementLocation, dict[MotionAxis, AxisMetrics]] = {}
    for location, axes in by_location.items():
        columns = [signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=duration_s, rate_hz=FS,
                                       rng=rng).acceleration for _ in axes]
        stream = WeightedMetricsStream(FS, comfort_channels(location, axes))
        stream.update(np.column_stack(columns), outputs=False)
        metrics = stream.metrics()
        out[location] = {a: metrics[a.value] for a in axes}
    return out


def test_twelve_axis_overall_value_against_the_analog_definitions() -> None:
    measured = _measured_twelve_axes(120.0)
    result = assess_points(measured)
    expected = _expected_points()
    # The digital weightings are within 0.01 % of the analog ones at 1 kHz; each filter's start-up transient
    # (the multisine starts at full level) and the record's discrete bins leave the values within 0.2 %.
    for point, value in expected.items():
        total = result.comfort.point(point)
        assert total is not None and total.value == pytest.approx(value, rel=4e-3), point
    assert result.comfort.total_value == pytest.approx(1.33827, rel=4e-3)
    assert result.comfort.reactions == (ComfortReaction.UNCOMFORTABLE, ComfortReaction.VERY_UNCOMFORTABLE)
    assert result.health_location is MeasurementLocation.SEAT_SURFACE and result.health is not None
    seat = measured[MeasurementLocation.SEAT_SURFACE]
    assert result.health.k_weighted_rms == {a: HEALTH_K[a] * seat[a].rms for a in (X, Y, Z)}
    document = result.as_dict()
    assert document["health"]["location"] == "seat surface"
    assert list(document["overall"]["points"]) == ["seat", "seat_rotation", "backrest", "feet"]
    assert document["overall"]["points"]["seat_rotation"]["axes"]["rx"]["a_w"]["unit"] == "rad/s^2"
    assert document["overall"]["points"]["seat_rotation"]["axes"]["rx"]["k"] == {"value": 0.63, "unit": "m/rad"}


def test_point_values_are_the_root_sum_of_k_weighted_squares() -> None:
    point = point_total_value(ComfortPoint.BACKREST, {X: 0.5, Z: 1.0})
    assert point.value == pytest.approx(math.hypot(0.8 * 0.5, 0.4 * 1.0), rel=1e-15)
    assert point.axes == (X, Z)
    rotation = point_total_value(ComfortPoint.SEAT_ROTATION, {RX: 1.0, RY: 1.0, RZ: 1.0})
    assert rotation.value == pytest.approx(math.sqrt(0.63 ** 2 + 0.4 ** 2 + 0.2 ** 2), rel=1e-15)
    overall = overall_total_value([rotation, point])
    assert overall.total_value == pytest.approx(math.hypot(point.value, rotation.value), rel=1e-15)
    assert [p.point for p in overall.points] == [ComfortPoint.SEAT_ROTATION, ComfortPoint.BACKREST]


def _axis_metrics(rms: float, weighting: Weighting, name: str) -> AxisMetrics:
    return AxisMetrics(name=name, weighting=weighting, sample_rate_hz=100.0, n_samples=6000, tau_s=1.0,
                       running_method=RunningRmsMethod.LINEAR, rms=rms, mtvv_linear=rms, mtvv_exponential=rms,
                       vdv=rms * 60 ** 0.25, peak=1.5 * rms, unweighted_mean=0.0, unweighted_rms=rms,
                       unweighted_rms_about_mean=rms, unweighted_peak=1.5 * rms, unweighted_peak_about_mean=1.5 * rms)


def _floor() -> dict[MotionAxis, AxisMetrics]:
    return {X: _axis_metrics(0.1, Weighting.WD, "x"), Y: _axis_metrics(0.1, Weighting.WD, "y"),
            Z: _axis_metrics(0.4, Weighting.WK, "z")}


def test_the_floor_stands_in_for_the_seat_only_when_no_seat_surface_is_measured() -> None:
    feet = {Z: _axis_metrics(0.5, Weighting.WK, "z")}
    alone = assess_points({MeasurementLocation.SEAT_FLOOR: _floor(), MeasurementLocation.FEET: feet})
    assert [p.point for p in alone.comfort.points] == [ComfortPoint.FEET, ComfortPoint.FLOOR]
    assert alone.health_location is MeasurementLocation.SEAT_FLOOR
    assert alone.comfort.total_value == pytest.approx(math.sqrt(0.1 ** 2 * 2 + 0.4 ** 2 + (0.4 * 0.5) ** 2))
    assert any("floor values stand in for the seat surface" in n for n in alone.comfort.notes)
    assert any("floor values, not the occupant's exposure" in n for n in alone.notes)
    seat = {Z: _axis_metrics(0.3, Weighting.WK, "z")}
    both = assess_points({MeasurementLocation.SEAT_FLOOR: _floor(), MeasurementLocation.SEAT_SURFACE: seat})
    assert [p.point for p in both.comfort.points] == [ComfortPoint.SEAT]
    assert both.health_location is MeasurementLocation.SEAT_SURFACE and both.health is not None
    assert both.health.k_weighted_rms == {Z: 0.3}
    assert "floor values left out of the overall value: the seat surface is measured" in both.notes
    no_seat = assess_points({MeasurementLocation.FEET: feet})
    assert no_seat.health is None and no_seat.health_location is None and "health" not in no_seat.as_dict()


def test_refusals_name_the_value() -> None:
    with pytest.raises(ParameterError, match=r"seat z weighted r\.m\.s\..*nan"):
        point_total_value(ComfortPoint.SEAT, {Z: math.nan})
    with pytest.raises(ParameterError, match=r"feet x weighted r\.m\.s\.: -0\.1"):
        point_total_value(ComfortPoint.FEET, {X: -0.1})
    with pytest.raises(ParameterError, match="axis rx is not an axis of this point"):
        point_total_value(ComfortPoint.BACKREST, {RX: 1.0})
    with pytest.raises(ParameterError, match="at least one axis"):
        point_total_value(ComfortPoint.FEET, {})
    seat = point_total_value(ComfortPoint.SEAT, {Z: 1.0})
    with pytest.raises(ParameterError, match="point seat given more than once"):
        overall_total_value([seat, seat])
    with pytest.raises(ParameterError, match="floor and seat given together"):
        overall_total_value([seat, point_total_value(ComfortPoint.FLOOR, {Z: 1.0})])
    with pytest.raises(ParameterError, match="at least one point"):
        overall_total_value([])
    with pytest.raises(ParameterError, match="backrest x: metrics weighted with Wd; .* weights this axis with Wc"):
        assess_points({MeasurementLocation.BACKREST: {X: _axis_metrics(0.1, Weighting.WD, "x")}})
    with pytest.raises(ParameterError, match="occupant head is the occupant's own motion"):
        assess_points({MeasurementLocation.OCCUPANT_HEAD: {Z: _axis_metrics(0.1, Weighting.WK, "z")}})
