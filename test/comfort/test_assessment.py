"""Health and comfort assessment against ISO 2631-1 / EU 2002/44/EC numbers (docs/model.md section 6)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seated_occupant.comfort.assessment import (
    Axis,
    CautionZone,
    ComfortReaction,
    ExposureZone,
    MeasurementLocation,
    assess_comfort,
    assess_health,
    assess_record,
    caution_zone_rms_bounds,
    comfort_reactions,
    rms_ratio,
    seat_transmissibility,
)
from seated_occupant.comfort.metrics import AxisMetrics, RunningRmsMethod
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.errors import InputSignalError, ParameterError

R = ComfortReaction


def _metrics(rms: float, *, vdv: float = 1.0, duration_s: float = 3600.0, name: str = "z",
             weighting: Weighting | None = Weighting.WK) -> AxisMetrics:
    return AxisMetrics(name=name, weighting=weighting, sample_rate_hz=100.0, n_samples=int(duration_s * 100),
                       tau_s=1.0, running_method=RunningRmsMethod.LINEAR, rms=rms, mtvv_linear=rms,
                       mtvv_exponential=rms, vdv=vdv, peak=rms * math.sqrt(2), unweighted_mean=0.0, unweighted_rms=rms,
                       unweighted_rms_about_mean=rms, unweighted_peak=rms * math.sqrt(2),
                       unweighted_peak_about_mean=rms * math.sqrt(2))


@pytest.mark.parametrize(("value", "expected"), [
    (0.2, (R.NOT_UNCOMFORTABLE,)),
    (0.315, (R.A_LITTLE_UNCOMFORTABLE,)),
    (0.55, (R.A_LITTLE_UNCOMFORTABLE, R.FAIRLY_UNCOMFORTABLE)),
    (0.9, (R.FAIRLY_UNCOMFORTABLE, R.UNCOMFORTABLE)),
    (1.3, (R.UNCOMFORTABLE, R.VERY_UNCOMFORTABLE)),
    (2.2, (R.VERY_UNCOMFORTABLE, R.EXTREMELY_UNCOMFORTABLE)),
    (3.0, (R.EXTREMELY_UNCOMFORTABLE,)),
])
def test_comfort_reactions_report_every_overlapping_band(value: float, expected: tuple[ComfortReaction, ...]) -> None:
    assert comfort_reactions(value) == expected


def test_comfort_bands_are_the_iso_ones() -> None:
    assert [r.band for r in ComfortReaction] == [(0.0, 0.315), (0.315, 0.63), (0.5, 1.0), (0.8, 1.6), (1.25, 2.5),
                                                (2.0, math.inf)]
    assert R.A_LITTLE_UNCOMFORTABLE.label == "a little uncomfortable"
    with pytest.raises(ParameterError):
        comfort_reactions(-0.1)


def test_total_value_uses_k_one() -> None:
    axes = {Axis.X: _metrics(0.3, name="x"), Axis.Y: _metrics(0.2, name="y"), Axis.Z: _metrics(0.4)}
    comfort = assess_comfort(axes)
    assert comfort.total_value == pytest.approx(math.sqrt(0.09 + 0.04 + 0.16))
    assert comfort.reactions == comfort_reactions(comfort.total_value)


def test_health_uses_the_highest_k_weighted_axis() -> None:
    # x: 1.4 * 0.4 = 0.56 beats z: 1.0 * 0.5.
    axes = {Axis.X: _metrics(0.4, vdv=5.0, name="x"), Axis.Z: _metrics(0.5, vdv=6.0)}
    health = assess_health(axes, exposure_s=2 * 3600.0)
    assert health.governing_axis is Axis.X
    assert health.k_weighted_rms[Axis.X] == pytest.approx(0.56)
    assert health.a8 == pytest.approx(0.56 * math.sqrt(2 / 8))
    assert health.a8_zone is ExposureZone.BELOW_ACTION
    # VDV: x 1.4 * 5 = 7 beats z 6; 1 h measured scaled to the 2 h exposure.
    assert health.governing_vdv_axis is Axis.X
    assert health.daily_vdv == pytest.approx(7.0 * 2**0.25)
    assert health.vdv_zone is ExposureZone.BELOW_ACTION
    assert health.rms_caution_bounds == pytest.approx((0.86, 1.72))
    assert health.rms_caution_zone is CautionZone.BELOW
    assert health.vdv_caution_zone is CautionZone.BELOW  # 8.32 < 8.5


@pytest.mark.parametrize(("rms", "a8_zone", "caution"), [
    (0.42, ExposureZone.BELOW_ACTION, CautionZone.BELOW),
    (0.5, ExposureZone.ABOVE_ACTION, CautionZone.WITHIN),
    (0.86, ExposureZone.ABOVE_ACTION, CautionZone.WITHIN),
    (0.9, ExposureZone.ABOVE_ACTION, CautionZone.ABOVE),
    (1.15, ExposureZone.ABOVE_LIMIT, CautionZone.ABOVE),
])
def test_eu_values_and_caution_zone_at_8_hours(rms: float, a8_zone: ExposureZone, caution: CautionZone) -> None:
    health = assess_health({Axis.Z: _metrics(rms, duration_s=8 * 3600.0)})
    assert health.a8 == pytest.approx(rms)
    assert health.a8_zone is a8_zone and health.rms_caution_zone is caution


@pytest.mark.parametrize(("vdv", "eu", "caution"), [
    (8.0, ExposureZone.BELOW_ACTION, CautionZone.BELOW), (9.1, ExposureZone.ABOVE_ACTION, CautionZone.WITHIN),
    (18.0, ExposureZone.ABOVE_ACTION, CautionZone.ABOVE), (21.0, ExposureZone.ABOVE_LIMIT, CautionZone.ABOVE),
])
def test_vdv_against_eu_and_caution_zone(vdv: float, eu: ExposureZone, caution: CautionZone) -> None:
    health = assess_health({Axis.Z: _metrics(0.1, vdv=vdv, duration_s=8 * 3600.0)})
    assert health.daily_vdv == pytest.approx(vdv)
    assert health.vdv_zone is eu and health.vdv_caution_zone is caution


def test_caution_zone_follows_a_w_sqrt_t() -> None:
    assert caution_zone_rms_bounds(8 * 3600.0) == pytest.approx((0.43, 0.86))
    low, high = caution_zone_rms_bounds(600.0)  # 10 min: about 3 and 6 m/s^2 on ISO Figure B.1
    assert low == pytest.approx(3.0, rel=0.02) and high == pytest.approx(6.0, rel=0.02)
    with pytest.raises(ParameterError):
        caution_zone_rms_bounds(0.0)


def test_rms_ratio_and_seat() -> None:
    floor = dataclasses.replace(_metrics(0.4, name="floor"), unweighted_rms_about_mean=0.8)
    seat = dataclasses.replace(_metrics(0.5, name="seat"), unweighted_rms_about_mean=1.2)
    assert rms_ratio(seat, floor) == (pytest.approx(1.5), pytest.approx(1.25))
    assert seat_transmissibility(seat, floor) == pytest.approx(1.25)
    with pytest.raises(ParameterError, match="one weighting"):
        seat_transmissibility(dataclasses.replace(seat, weighting=Weighting.WD), floor)
    with pytest.raises(InputSignalError, match="zero"):
        rms_ratio(seat, _metrics(0.0, name="still"))


def _sines(fs: float, duration_s: float) -> dict[Axis, np.ndarray]:
    t = np.arange(int(duration_s * fs)) / fs
    return {Axis.X: 0.5 * np.sin(2 * np.pi * 1.0 * t), Axis.Y: 0.3 * np.sin(2 * np.pi * 2.0 * t + 1),
            Axis.Z: 9.81 + 1.0 * np.sin(2 * np.pi * 5.0 * t + 2)}


def test_assess_record_seat_floor_with_default_weightings() -> None:
    fs = 200.0
    result = assess_record(_sines(fs, 70.0), fs, settle_s=10.0)
    assert result.location is MeasurementLocation.SEAT_FLOOR and "floor values" in result.notes[0]
    assert {a: m.weighting for a, m in result.axes.items()} == {Axis.X: Weighting.WD, Axis.Y: Weighting.WD,
                                                               Axis.Z: Weighting.WK}
    expected = {
        Axis.X: 0.5 * abs(analog_response(Weighting.WD, 1.0)),
        Axis.Y: 0.3 * abs(analog_response(Weighting.WD, 2.0)),
        Axis.Z: 1.0 * abs(analog_response(Weighting.WK, 5.0)),
    }
    for axis, amplitude in expected.items():
        assert result.axes[axis].rms == pytest.approx(amplitude / math.sqrt(2), rel=0.02)
    total = math.sqrt(sum((a / math.sqrt(2)) ** 2 for a in expected.values()))
    assert result.comfort is not None and result.comfort.total_value == pytest.approx(total, rel=0.02)
    assert result.health is not None and result.health.governing_axis is Axis.Z
    assert result.motion_sickness is not None and result.motion_sickness.weighting is Weighting.WF
    assert result.motion_sickness.duration_s == pytest.approx(60.0)


def test_assess_record_head_signal_gets_wk_convention_and_no_verdict() -> None:
    fs = 200.0
    result = assess_record(_sines(fs, 5.0), fs, location=MeasurementLocation.OCCUPANT_HEAD)
    assert all(m.weighting is Weighting.WK for m in result.axes.values())
    assert result.health is None and result.comfort is None and result.motion_sickness is None
    assert "no ISO weighting" in result.notes[0]


def test_assess_record_options_and_bad_input() -> None:
    fs = 100.0
    signals = _sines(fs, 5.0)
    result = assess_record({Axis.Z: signals[Axis.Z]}, fs, weightings={Axis.Z: Weighting.WB})
    assert result.axes[Axis.Z].weighting is Weighting.WB
    assert any("non-default" in note for note in result.notes) and any("axes z only" in n for n in result.notes)
    with pytest.raises(InputSignalError, match="one length"):
        assess_record({Axis.X: signals[Axis.X], Axis.Z: signals[Axis.Z][:-1]}, fs)
    bad = signals[Axis.Z].copy()
    bad[7] = math.nan
    with pytest.raises(InputSignalError, match="z: sample 7 is nan"):
        assess_record({Axis.Z: bad}, fs)
    with pytest.raises(InputSignalError, match="at least one axis"):
        assess_record({}, fs)


@pytest.mark.parametrize(("location", "weightings", "caveat"), [
    (MeasurementLocation.SEAT_FLOOR, {}, None),
    (MeasurementLocation.SEAT_SURFACE, {Axis.X: Weighting.WD, Axis.Z: Weighting.WK}, None),
    (MeasurementLocation.SEAT_SURFACE, {Axis.Z: Weighting.WF}, "non-ISO weightings (z Wf)"),
    (MeasurementLocation.SEAT_FLOOR, {Axis.X: Weighting.WK}, "non-ISO weightings (x Wk)"),
    (MeasurementLocation.OCCUPANT_HEAD, {}, "occupant head signal"),
    (MeasurementLocation.OCCUPANT_TRUNK, {Axis.X: Weighting.WD, Axis.Y: Weighting.WD, Axis.Z: Weighting.WK},
     "occupant trunk signal"),
])
def test_total_value_only_where_it_is_the_iso_one(location: MeasurementLocation, weightings: dict[Axis, Weighting],
                                                   caveat: str | None) -> None:
    fs = 200.0
    result = assess_record(_sines(fs, 20.0), fs, location=location, weightings=weightings)
    rss = math.sqrt(sum(m.rms**2 for m in result.axes.values()))
    assert result.weighted_rss == pytest.approx(rss, rel=1e-12)
    if caveat is None:
        assert result.total_value_caveat is None
        assert result.comfort is not None and result.comfort.total_value == pytest.approx(rss, rel=1e-12)
    else:
        assert result.comfort is None
        assert result.total_value_caveat is not None and result.total_value_caveat.startswith(caveat)


def test_settle_time_must_leave_a_record() -> None:
    fs = 100.0
    signals = {Axis.Z: _sines(fs, 3.0)[Axis.Z]}
    with pytest.raises(ParameterError, match=r"settle time: 10 s exceeds the record \(3 s, 300 samples\), expected"):
        assess_record(signals, fs, settle_s=10.0)
    with pytest.raises(ParameterError, match=r"settle time: 2.5 s leaves 0.5 s of the 3 s record, expected at least"):
        assess_record(signals, fs, settle_s=2.5)


def test_messages_have_plain_numbers() -> None:
    with pytest.raises(ParameterError) as caught:
        assess_health({Axis.Z: _metrics(0.5)}, exposure_s=np.float64(-3600.0))
    assert "daily exposure: -3600.0 s, expected a finite number > 0 s" in str(caught.value)
    with pytest.raises(ParameterError) as caught:
        comfort_reactions(np.float64(-0.5))
    assert "-0.5 m/s^2" in str(caught.value) and "np." not in str(caught.value)
    bad = np.zeros(300)
    bad[7] = np.inf
    with pytest.raises(InputSignalError, match="z: sample 7 is inf"):
        assess_record({Axis.Z: bad}, 100.0)


def test_as_dict_never_holds_a_non_finite_number_or_a_verdict_from_one() -> None:
    import json

    fs = 100.0
    t = np.arange(int(20 * fs)) / fs
    z = np.sin(2 * np.pi * 5 * t)
    z[500] = 1e150  # finite, but its 4th power (VDV) overflows
    document = assess_record({Axis.Z: z}, fs).as_dict()
    json.dumps(document, allow_nan=False)  # raises on NaN or infinity
    health = document["health"]
    assert health["daily_vdv"]["value"] is None and health["vdv_eu_2002_44"] is None
    assert health["iso_caution_zone_vdv"]["zone"] is None
    assert document["axes"]["z"]["metrics"]["vdv"]["value"] is None
    assert health["a8"]["value"] is not None and health["a8_eu_2002_44"] is not None
