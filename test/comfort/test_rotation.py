"""Angular acceleration from angular velocity: the backward difference's gain and phase against its formula,
the We-weighted noise gain against the integral and a white-noise run, streaming = batch, the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.comfort.metrics import axis_metrics
from seated_occupant.comfort.rotation import (
    AngularAccelerationStream,
    angular_acceleration,
    differentiator_response,
    weighted_noise_gain,
)
from seated_occupant.comfort.weighting import Weighting, apply_weighting
from seated_occupant.errors import InputSignalError
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import SensorSpec, SyntheticSensor, synthetic_sensors


@pytest.mark.parametrize(("fs", "f_hz"), [(1000.0, 4.0), (1000.0, 80.0), (200.0, 30.0)])
def test_gain_and_phase_are_the_backward_differences(fs: float, f_hz: float) -> None:
    t = np.arange(int(20 * fs)) / fs
    alpha = angular_acceleration(0.2 * np.sin(2 * np.pi * f_hz * t), fs)[1:]
    # Least-squares amplitude and phase of the sine at f in the output.
    basis = np.column_stack([np.sin(2 * np.pi * f_hz * t[1:]), np.cos(2 * np.pi * f_hz * t[1:])])
    (a, b), *_ = np.linalg.lstsq(basis, alpha, rcond=None)
    gain, phase = math.hypot(a, b) / 0.2, math.atan2(b, a)
    assert gain == pytest.approx(2 * math.sin(math.pi * f_hz / fs) * fs, rel=1e-9)  # |D| = 2 sin(pi f T) / T
    assert phase == pytest.approx(math.pi / 2 - math.pi * f_hz / fs, abs=1e-9)  # half a sample behind j 2 pi f
    response = differentiator_response(f_hz, fs)
    assert abs(response) == pytest.approx(gain, rel=1e-9) and np.angle(response) == pytest.approx(phase, abs=1e-9)
    assert abs(differentiator_response(1e-3, fs)) == pytest.approx(2 * math.pi * 1e-3, rel=1e-9)


@pytest.mark.parametrize(("fs", "gain"), [(1000.0, 65.1), (200.0, 52.3)])
def test_weighted_noise_gain_is_the_integral(fs: float, gain: float) -> None:
    # sqrt(integral_0^{fs/2} |2 sin(pi f T)/T|^2 |We|^2 df), derived independently in research-18 section 5.
    assert weighted_noise_gain(fs) == pytest.approx(gain, abs=0.06)


def test_white_gyro_noise_gives_the_stated_weighted_noise() -> None:
    fs, density = 1000.0, 1e-3  # rad/s/sqrt(Hz)
    rng = np.random.default_rng(8041)
    omega = rng.normal(0.0, density * math.sqrt(fs / 2), 300_000)
    weighted = apply_weighting(angular_acceleration(omega, fs), Weighting.WE, fs)[10_000:]
    # 290 000 samples: the r.m.s. of noise is known to about 1 / sqrt(2 x bandwidth x time) ~ 0.3 %; the digital
    # We departs from the analog above 0.3 fs, where |D We| is already small.
    assert math.sqrt(np.mean(weighted ** 2)) == pytest.approx(density * weighted_noise_gain(fs), rel=0.015)


def test_rotation_from_a_gyro_keeps_the_we_weighted_value() -> None:
    fs, duration = 200.0, 60.0
    rng = np.random.default_rng(2)
    floor = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=duration, rate_hz=1000.0, rng=rng)
    seat = synthetic_sensors(floor, rng=rng, sensors={SyntheticSensor.SEAT: SensorSpec(fs)},
                             seat_rotation_rms=(1.0, 0.5, 0.2))[SyntheticSensor.SEAT]
    assert seat.angular_velocity is not None and seat.true_angular_acceleration is not None
    alpha = angular_acceleration(seat.angular_velocity, fs)
    for axis, level in enumerate((1.0, 0.5, 0.2)):
        assert math.sqrt(np.mean(seat.true_angular_acceleration[:, axis] ** 2)) == pytest.approx(level, rel=1e-9)
        derived = axis_metrics(alpha[:, axis], fs, weighting=Weighting.WE).rms
        true = axis_metrics(seat.true_angular_acceleration[:, axis], fs, weighting=Weighting.WE).rms
        # Flat 0.5-20 Hz spectrum at 200 Hz: the backward difference is 0.06 % low.
        assert derived / true - 1 == pytest.approx(-6e-4, abs=3e-4)


def test_stream_equals_batch_and_restarts_after_a_gap() -> None:
    rng = np.random.default_rng(4)
    omega = rng.normal(size=(1000, 3))
    batch = angular_acceleration(omega, 500.0)
    assert np.all(batch[0] == 0.0)
    stream = AngularAccelerationStream(500.0)
    cuts = [0, 1, 1, 17, 400, 999, 1000]
    pieces = [stream.push(omega[a:b]) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    assert np.array_equal(np.concatenate(pieces), batch)
    stream.reset()
    assert np.all(stream.push(omega[500:510])[0] == 0.0)


def test_refusals_name_the_sample() -> None:
    omega = np.zeros((5, 3))
    omega[3, 1] = math.inf
    with pytest.raises(InputSignalError, match="angular velocity.*inf"):
        angular_acceleration(omega, 100.0)
    stream = AngularAccelerationStream(100.0)
    stream.push(np.zeros((4, 3)))
    with pytest.raises(InputSignalError, match=r"angular velocity block: shape \(4, 2\), expected \(n, 3\)"):
        stream.push(np.zeros((4, 2)))
