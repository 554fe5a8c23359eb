"""Synthetic seat, backrest, feet and head sensors: the documented transfers exactly, resampling to each
sensor's rate and instants, the noise asked for, the exact expected SEAT, reproducibility, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import (
    BACKREST_FORE_AFT_GAIN,
    BACKREST_VERTICAL,
    CUSHION,
    DEFAULT_SENSORS,
    SdofTransfer,
    SensorSpec,
    SyntheticSensor,
    expected_seat_factor,
    synthetic_sensors,
)

FS = 1000.0
F_HZ = 4.0


def _sine_floor(duration_s: float = 10.0) -> signals.FloorSignal:
    return signals.sine(frequency_hz=F_HZ, duration_s=duration_s, rate_hz=FS, acceleration_mps2=1.0)


def _sdof(f: float, fn: float, zeta: float) -> complex:
    s, w = 2j * math.pi * f, 2 * math.pi * fn
    return (2 * zeta * w * s + w * w) / (s * s + 2 * zeta * w * s + w * w)


def test_transfers_are_the_documented_sdof_ones() -> None:
    assert SdofTransfer(4.0, 0.25) == CUSHION and SdofTransfer(8.0, 0.1) == BACKREST_VERTICAL
    f = np.array([0.0, 1.0, 3.79, 10.0])
    np.testing.assert_allclose(CUSHION.response(f), [_sdof(v, 4.0, 0.25) for v in f], rtol=1e-14)
    peak_f = np.linspace(3.0, 4.5, 15001)
    gain = np.abs(CUSHION.response(peak_f))
    assert peak_f[np.argmax(gain)] == pytest.approx(3.79, abs=0.01) and gain.max() == pytest.approx(2.28, abs=0.01)


def test_each_sensor_reads_the_floor_through_its_transfer_at_its_instants() -> None:
    floor = _sine_floor()
    specs = {SyntheticSensor.SEAT: SensorSpec(FS), SyntheticSensor.BACKREST: SensorSpec(500.0, time_offset_s=0.0007),
             SyntheticSensor.FEET: SensorSpec(200.0, time_offset_s=0.0013)}
    records = synthetic_sensors(floor, rng=np.random.default_rng(0), sensors=specs)
    assert list(records) == [SyntheticSensor.SEAT, SyntheticSensor.BACKREST, SyntheticSensor.FEET]

    def expected(transfer: complex, times: np.ndarray) -> np.ndarray:
        return np.abs(transfer) * np.sin(2 * np.pi * F_HZ * times + np.angle(transfer))

    seat = records[SyntheticSensor.SEAT]
    assert seat.times_s.shape == (10_000,) and seat.angular_velocity is None
    np.testing.assert_allclose(seat.true_acceleration[:, 2], expected(_sdof(F_HZ, 4.0, 0.25), seat.times_s), atol=1e-9)
    assert np.all(seat.true_acceleration[:, :2] == 0.0)
    backrest = records[SyntheticSensor.BACKREST]
    assert backrest.times_s[0] == 0.0007 and backrest.times_s[-1] < 10.0
    np.testing.assert_allclose(backrest.true_acceleration[:, 2], expected(_sdof(F_HZ, 8.0, 0.1), backrest.times_s),
                               atol=1e-9)
    np.testing.assert_allclose(backrest.true_acceleration[:, 0],
                               BACKREST_FORE_AFT_GAIN * backrest.true_acceleration[:, 2], rtol=1e-15)
    feet = records[SyntheticSensor.FEET]
    assert feet.rate_hz == 200.0 and feet.times_s.shape == (2000,)
    np.testing.assert_allclose(feet.true_acceleration[:, 2], expected(1.0, feet.times_s), atol=1e-9)
    for record in records.values():  # noise-free specs: the readings are the truth
        assert np.array_equal(record.acceleration, record.true_acceleration)


def test_noise_is_the_density_asked_for_and_a_seed_reproduces_it() -> None:
    floor = _sine_floor(60.0)
    density = 1e-3
    specs = {SyntheticSensor.SEAT: SensorSpec(FS, density, 2e-4), SyntheticSensor.HEAD: SensorSpec(200.0, density)}
    head = 0.5 * floor.acceleration
    first = synthetic_sensors(floor, rng=np.random.default_rng(9), sensors=specs, head_acceleration=head)
    again = synthetic_sensors(floor, rng=np.random.default_rng(9), sensors=specs, head_acceleration=head)
    for sensor, spec in specs.items():
        noise = first[sensor].acceleration - first[sensor].true_acceleration
        assert np.std(noise) == pytest.approx(density * math.sqrt(spec.rate_hz / 2), rel=0.02)
        assert np.array_equal(first[sensor].acceleration, again[sensor].acceleration)
    seat = first[SyntheticSensor.SEAT]
    assert seat.angular_velocity is not None and seat.true_angular_acceleration is not None
    assert np.std(seat.angular_velocity) == pytest.approx(2e-4 * math.sqrt(FS / 2), rel=0.02)
    assert np.all(seat.true_angular_acceleration == 0.0)  # no seat_rotation_rms: the gyro reads noise alone
    head_truth = first[SyntheticSensor.HEAD].true_acceleration
    np.testing.assert_allclose(head_truth[:, 2], 0.5 * np.sin(2 * np.pi * F_HZ * first[SyntheticSensor.HEAD].times_s),
                               atol=1e-9)
    assert np.all(head_truth[:, :2] == 0.0)


def test_expected_seat_factor_is_the_cushion_gain_for_a_sine() -> None:
    assert expected_seat_factor(_sine_floor(), FS) == pytest.approx(abs(_sdof(F_HZ, 4.0, 0.25)), rel=1e-9)
    assert expected_seat_factor(_sine_floor().acceleration, FS, SdofTransfer(8.0, 0.1)) == pytest.approx(
        abs(_sdof(F_HZ, 8.0, 0.1)), rel=1e-9)


def test_a_non_periodic_floor_has_no_jump_at_the_wrap() -> None:
    t = np.arange(10_000) / FS
    ramp_and_sine = 0.3 * t + np.sin(2 * np.pi * F_HZ * t)  # a trend: the record does not wrap smoothly
    floor = signals.FloorSignal(FS, np.zeros_like(t), np.zeros_like(t), ramp_and_sine)
    spec = {SyntheticSensor.FEET: SensorSpec(200.0, time_offset_s=0.002)}
    feet = synthetic_sensors(floor, rng=np.random.default_rng(0), sensors=spec, periodic=False)[SyntheticSensor.FEET]
    truth = 0.3 * feet.times_s + np.sin(2 * np.pi * F_HZ * feet.times_s)
    # The line through the ends is not quite the trend (the sine's last sample is off zero): a tiny residual
    # sawtooth, band-limited at 100 Hz, is what is left near the ends.
    assert np.max(np.abs(feet.true_acceleration[:, 2] - truth)) < 0.01
    wrapped = synthetic_sensors(floor, rng=np.random.default_rng(0), sensors=spec)[SyntheticSensor.FEET]
    # Taken as periodic, the 3 m/s^2 jump at the wrap rings (Gibbs: about 6 % of it at the ends).
    assert np.max(np.abs(wrapped.true_acceleration[:, 2] - truth)) > 0.1


def test_the_five_sensor_rig_defaults() -> None:
    assert {s: (v.rate_hz, v.gyro_noise_density > 0) for s, v in DEFAULT_SENSORS.items()} == {
        SyntheticSensor.SEAT: (1000.0, True), SyntheticSensor.BACKREST: (1000.0, False),
        SyntheticSensor.FEET: (1000.0, False), SyntheticSensor.HEAD: (200.0, False)}
    assert [s.value for s in SyntheticSensor] == ["seat_imu", "backrest_imu", "feet_imu", "head_imu"]
    assert SyntheticSensor.HEAD.location.value == "occupant head"


def test_refusals_name_the_value() -> None:
    floor = _sine_floor(1.0)
    rng = np.random.default_rng(0)
    with pytest.raises(ParameterError, match="head sensor: needs head_acceleration"):
        synthetic_sensors(floor, rng=rng)
    with pytest.raises(InputSignalError, match=r"head acceleration: shape \(5,\), expected \(1000,\) or \(1000, 3\)"):
        synthetic_sensors(floor, rng=rng, head_acceleration=np.zeros(5))
    odd = signals.FloorSignal(FS, np.zeros(1001), np.zeros(1001), np.zeros(1001))
    with pytest.raises(ParameterError, match="sensor rate 200 Hz: the 1.001 s record is not a whole number"):
        synthetic_sensors(odd, rng=rng, sensors={SyntheticSensor.FEET: SensorSpec(200.0)})
    with pytest.raises(ParameterError, match="sensor noise density: -1"):
        SensorSpec(200.0, -1.0)
    with pytest.raises(ParameterError, match="transfer damping ratio: 0"):
        SdofTransfer(4.0, 0.0)
    with pytest.raises(ParameterError, match="seat rotation r.m.s. ry: nan"):
        synthetic_sensors(floor, rng=rng, sensors={SyntheticSensor.SEAT: SensorSpec(FS)},
                          seat_rotation_rms=(1.0, math.nan, 1.0))
    with pytest.raises(InputSignalError, match="no weighted content"):
        expected_seat_factor(np.zeros(100), FS)
