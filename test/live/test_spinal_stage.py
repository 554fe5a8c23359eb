"""The live spinal-dose stage: the ISO 2631-5 dose of the sensor's vertical axis on the metrics grid.

References: Formula 2 (the FFT path, ``record_spinal_dose``) on the same samples; the continuous response of
the band-limited Formula 1 to a 10 m/s^2, 50 ms half-sine (D_z 10.1827, docs/exposure.md section 2, by
partial fractions); Formulas 4 and C.1 by hand. A seat-surface sensor keeps these quick (no occupant model).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.comfort.spinal_dose import SpinalMethod, record_spinal_dose
from seated_occupant.errors import ParameterError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2
from seated_occupant.live.diagnostics import WARN, DiagnosticsReporter
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.live.snapshots import SpinalSnapshot

SHOCK_DOSE_50MS = 10.1827  # D_z of one 10 m/s^2, 50 ms half-sine through the band-limited Formula 1 (continuous)
SEAT = LiveSettings(sensor_location="seat_surface")


def _shocks(fs: float, starts: tuple[float, ...] = (3.0,), duration: float = 6.0) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (ns) and an IMU's specific force (n, 3): at rest, then 10 m/s^2, 50 ms half-sines up."""
    n = int(round(duration * fs))
    t = np.arange(n) / fs
    z = np.zeros(n)
    for start in starts:
        on = (t >= start) & (t <= start + 0.05)
        z[on] += 10.0 * np.sin(np.pi * (t[on] - start) / 0.05)
    accel = np.zeros((n, 3))
    accel[:, 2] = STANDARD_GRAVITY_MPS2 + z
    return (1_000_000_000 + np.round(t * 1e9)).astype(np.int64), accel


@pytest.mark.parametrize("fs", [200.0, 1000.0])
def test_the_live_dose_of_half_sine_shocks_is_formula_2s(fs: float) -> None:
    stamps, accel = _shocks(fs, starts=(2.0, 4.0, 6.0), duration=8.0)
    pipeline = LivePipeline(SEAT)
    out = pipeline.push_many(stamps, accel)
    result = pipeline.spinal_dose()
    assert result is not None and result.location == "seat" and result.refusal is None
    live = result.recursive
    assert live is not None and live.method is SpinalMethod.RECURSIVE
    assert live.measured_s == pytest.approx(stamps.size / fs, abs=1.5 / fs)
    z = accel[:, 2] - STANDARD_GRAVITY_MPS2
    exact = record_spinal_dose(z, fs, method=SpinalMethod.FFT)
    assert live.dose == pytest.approx(exact.dose, rel=0.02)
    assert live.peak_count == exact.peak_count >= 3
    # Three shocks 2 s apart: about D_z(one) 3^(1/6) (their rings decay; the conditioning's undershoot is small).
    assert live.dose == pytest.approx(SHOCK_DOSE_50MS * 3 ** (1 / 6), rel=0.01)
    snapshots = out.of(SpinalSnapshot)
    assert snapshots and all(s.location == "seat" for s in snapshots)
    doses = [s.dose.dose for s in snapshots]
    assert doses == sorted(doses) and doses[-1] == pytest.approx(live.dose, rel=1e-9)


def test_one_shock_doses_as_the_continuous_response() -> None:
    stamps, accel = _shocks(1000.0)
    pipeline = LivePipeline(SEAT)
    pipeline.push_many(stamps, accel)
    result = pipeline.spinal_dose()
    assert result is not None and result.recursive is not None
    assert result.recursive.dose == pytest.approx(SHOCK_DOSE_50MS, rel=0.005)  # sampling bias 0.01 % at 1 kHz


def test_the_topic_carries_d_z_the_daily_dose_and_the_stress() -> None:
    stamps, accel = _shocks(500.0)
    pipeline = LivePipeline(SEAT.replace(daily_exposure_h=4.0))
    emissions = [e for e in pipeline.push_many(stamps, accel).emissions if e.topic.name == "comfort/seat/spinal_dose"]
    assert emissions and emissions[0].topic.ros_type == "geometry_msgs/msg/Vector3Stamped"
    last = emissions[-1]
    snapshot = pipeline.latest(SpinalSnapshot)
    assert snapshot is not None and last.stamp_ns == snapshot.stamp_ns
    dose, daily, stress = last.payload
    t_m = snapshot.dose.measured_s
    assert dose == snapshot.dose.dose and daily == pytest.approx(dose * (4 * 3600 / t_m) ** (1 / 6), rel=1e-12)
    assert stress == pytest.approx(0.029 * daily, rel=1e-12)  # Annex C, male m_z
    pipeline.update_settings(spinal_sex="female", daily_exposure_h=8.0)
    more_stamps, more = _shocks(500.0, starts=(), duration=1.0)
    later = pipeline.push_many(more_stamps + stamps[-1] + 2_000_000, more).of(SpinalSnapshot)
    assert later and later[-1].dose.compressive_stress_mpa == pytest.approx(0.025 * later[-1].dose.daily_dose)
    risk = later[-1].dose.risk
    assert risk.injury_probability == pytest.approx(1 - math.exp(-((risk.risk_factor / 0.959) ** 3.709)))


def test_below_the_lowest_accepted_rate_no_dose_and_a_warning_naming_it() -> None:
    for fs, published in ((150.0, False), (160.0, True)):
        stamps, accel = _shocks(fs, duration=4.0)
        pipeline = LivePipeline(SEAT)
        out = pipeline.push_many(stamps, accel)
        spinal = [e for e in out.emissions if e.topic.name.endswith("/spinal_dose")]
        status = DiagnosticsReporter("occupant_node", "test").report(pipeline.status, 0.1)
        values = dict(status.values)
        if published:
            assert spinal and "spinal dose" not in status.message and values["spinal_dose"].startswith("D_z")
        else:
            assert not spinal and not out.of(SpinalSnapshot) and status.level == WARN
            assert "no spinal dose at a grid rate of 150 Hz" in status.message and "160 Hz" in status.message
            assert values["spinal_dose"] == pipeline.status.spinal_dose_refused
            result = pipeline.spinal_dose()
            assert result is not None and result.recursive is None and "150 Hz" in (result.refusal or "")


def test_the_reset_forgets_the_dose_and_a_gap_carries_it_on() -> None:
    stamps, accel = _shocks(500.0)
    pipeline = LivePipeline(SEAT)
    pipeline.push_many(stamps, accel)
    first = pipeline.spinal_dose()
    assert first is not None and first.recursive is not None
    later = stamps + stamps[-1] - stamps[0] + 1_000_000_000  # a 1 s gap: a new segment
    pipeline.push_many(later, accel)
    carried = pipeline.spinal_dose()
    assert carried is not None and carried.recursive is not None and carried.recursive.segments == 2
    assert carried.recursive.dose == pytest.approx(first.recursive.dose * 2 ** (1 / 6), rel=1e-3)
    pipeline.reset()
    at_rest = np.tile([0.0, 0.0, STANDARD_GRAVITY_MPS2], (stamps.size, 1))
    pipeline.push_many(later + (later[-1] - stamps[0]) + 1_000_000, at_rest)
    after = pipeline.spinal_dose()
    assert after is not None and after.recursive is not None and after.recursive.dose < 1e-6


def test_occupant_ages_that_cannot_be_assessed_are_refused_naming_them() -> None:
    with pytest.raises(ParameterError, match="spinal_start_age_years.*spinal_exposure_years"):
        LiveSettings(spinal_start_age_years=120, spinal_exposure_years=10)
    with pytest.raises(ParameterError, match="spinal_sex"):
        LiveSettings(spinal_sex="other")
