"""Floor test signals: the ground truth is self-consistent (derivatives) and the signals are what was asked."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.errors import ParameterError
from seated_occupant.synthetic import signals

FS = 1000.0


def _check_derivatives(sig: signals.FloorSignal, rel: float = 2e-3) -> None:
    dt = 1.0 / sig.rate_hz
    inner = slice(5, -5)
    v_num = np.gradient(sig.displacement, dt)[inner]
    a_num = np.gradient(sig.velocity, dt)[inner]
    np.testing.assert_allclose(v_num, sig.velocity[inner], atol=rel * np.max(np.abs(sig.velocity)))
    np.testing.assert_allclose(a_num, sig.acceleration[inner], atol=rel * np.max(np.abs(sig.acceleration)))


def test_sine_amplitude_as_displacement_or_acceleration() -> None:
    sig = signals.sine(frequency_hz=4.0, duration_s=10, rate_hz=FS, displacement_m=0.003)
    assert sig.displacement.shape == (10_000,)
    assert np.max(sig.displacement) == pytest.approx(0.003, rel=1e-4)
    assert np.max(sig.acceleration) == pytest.approx(0.003 * (2 * np.pi * 4) ** 2, rel=1e-4)
    _check_derivatives(sig)
    acc = signals.sine(frequency_hz=4.0, duration_s=10, rate_hz=FS, acceleration_mps2=2.0)
    assert np.max(acc.acceleration) == pytest.approx(2.0, rel=1e-4)
    _check_derivatives(acc)
    with pytest.raises(ParameterError, match="exactly one amplitude"):
        signals.sine(frequency_hz=4.0, duration_s=1, rate_hz=FS)
    with pytest.raises(ParameterError, match="frequency 600"):
        signals.sine(frequency_hz=600.0, duration_s=1, rate_hz=FS, displacement_m=0.001)


def test_stepped_sine_is_the_papers_sweep() -> None:
    sig = signals.stepped_sine(start_hz=0.1, stop_hz=5.0, step_hz=0.1, dwell_s=2.0, rate_hz=200.0,
                               displacement_m=0.003)
    assert sig.displacement.shape == (99 * 2 * 200,)  # 0.1 .. 5.0 up (50 steps) and 4.9 .. 0.1 down (49)
    assert np.max(np.abs(sig.displacement)) == pytest.approx(0.003, rel=1e-3)
    step = sig.displacement[49 * 400 : 50 * 400]  # the 5 Hz step: 10 cycles in 2 s
    crossings = np.count_nonzero(np.diff(np.signbit(step)))
    assert crossings in (19, 20, 21)
    assert np.max(np.abs(np.diff(sig.displacement))) < 0.003 * 2 * np.pi * 5 / 200 * 1.01  # continuous


@pytest.mark.parametrize("logarithmic", [False, True])
def test_sweeps_have_consistent_ground_truth(logarithmic: bool) -> None:
    sig = signals.sweep(start_hz=0.5, stop_hz=20.0, duration_s=30, rate_hz=FS, displacement_m=0.002,
                        logarithmic=logarithmic)
    _check_derivatives(sig, rel=5e-3)
    early = sig.displacement[: int(2 * FS)]
    late = sig.displacement[-int(1 * FS) :]
    assert np.count_nonzero(np.diff(np.signbit(late))) > 10 * np.count_nonzero(np.diff(np.signbit(early))) / 2


def test_band_random_rms_and_band() -> None:
    sig = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.5, duration_s=60, rate_hz=FS,
                              rng=np.random.default_rng(0))
    assert np.sqrt(np.mean(sig.acceleration**2)) == pytest.approx(1.5, rel=1e-9)
    spectrum = np.abs(np.fft.rfft(sig.acceleration)) ** 2
    f = np.fft.rfftfreq(sig.acceleration.shape[0], 1 / FS)
    outside = spectrum[(f < 0.49) | (f > 20.01)].sum() / spectrum.sum()
    assert outside < 1e-20
    _check_derivatives(sig, rel=5e-3)
    again = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.5, duration_s=60, rate_hz=FS,
                                rng=np.random.default_rng(0))
    np.testing.assert_array_equal(again.acceleration, sig.acceleration)
