"""Nonlinear stepped sine (Section 4): the linear limit, softening, up = down where there is no jump."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.analysis.stepped_sine import MEASURED, sine_amplitude, stepped_sine
from seated_occupant.analysis.sweep import SweepSettings, amplitude_sweep
from seated_occupant.occupant.linear import Output, frequency_response, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, OccupantParameters
from seated_occupant.occupant.stepper import simulate_base_displacement


@pytest.fixture(scope="module")
def model():
    return build_model(OccupantParameters(backrest=Backrest.FIXED))


def test_step_by_step_integration_equals_one_whole_record(model) -> None:
    freqs = np.array([3.0, 4.0])
    rate, dwell, ramp = 1000.0, 1.5, 0.5
    result = stepped_sine(model, 3e-3, freqs, dwell_s=dwell, measure_s=1.0, ramp_s=ramp, both_directions=False)
    # The same excitation built as one record (continuous phase, raised-cosine ramp-in) and integrated at once.
    n_ramp, per = int(ramp * rate), int(dwell * rate)
    f = np.concatenate([np.full(n_ramp, freqs[0]), np.repeat(freqs, per)])
    t = np.arange(1, f.size + 1) / rate
    phase = np.cumsum(2 * math.pi * f) / rate
    k = np.arange(f.size)
    env = np.where(k < n_ramp, 0.5 * (1 - np.cos(math.pi * k / n_ramp)), 1.0)
    d_env = np.where(k < n_ramp, 0.5 * math.pi / ramp * np.sin(math.pi * k / n_ramp), 0.0)
    zb = 3e-3 * env * np.sin(phase)
    zbd = 3e-3 * (env * 2 * math.pi * f * np.cos(phase) + d_env * np.sin(phase))
    whole = simulate_base_displacement(model, np.r_[0.0, t], np.r_[0.0, zb], np.r_[0.0, zbd])
    for i, fi in enumerate(freqs):
        stop = 1 + n_ramp + (i + 1) * per
        window = slice(stop - 1000, stop)
        expected = sine_amplitude(whole.stamps[window], whole["head_vertical"][window], fi)
        assert result.amplitudes["head_vertical"][i] == pytest.approx(expected, rel=1e-9)


def test_small_amplitude_equals_the_linear_sth(model) -> None:
    freqs = np.arange(0.5, 5.01, 0.5)
    result = stepped_sine(model, 0.5e-3, freqs, dwell_s=4.0, measure_s=2.0, both_directions=False)
    linear = np.abs(frequency_response(linearize(model), freqs, Output.HEAD_VERTICAL))
    assert np.allclose(result.amplitudes["head_vertical"] / 0.5e-3, linear, rtol=0.02)
    assert result.contact_loss is not None and np.all(result.contact_loss == 0)


def test_softening_and_no_jump_at_the_paper_amplitudes(model) -> None:
    settings = SweepSettings(low_hz=2.5, high_hz=5.0, step_hz=0.1, dwell_s=3.0, measure_s=1.5)
    study = amplitude_sweep(model, settings, workers=2)
    summary = study.summary()
    step = settings.step_hz
    for name in ("head_vertical", "hip_vertical"):
        c = summary["coordinates"][name]
        up = np.array(c["peak_hz_up"])
        assert np.all(np.diff(up) <= 1e-9) and up[-1] < up[0] - step  # falls from 3 to 12 mm
        assert not any(c["jump"])  # with the paper's damping this model shows no jump below about 20 mm
        assert np.all(np.abs(up - np.array(c["peak_hz_down"])) <= step)
    # Contact is lost near resonance already at 3 mm (docs/model.md section 2, equal_compression), more widely at 12 mm.
    rear = [entry["elements"][0]["frequencies_hz"] for entry in summary["contact_loss"]]
    assert rear[0] and len(rear[-1]) > len(rear[0])
    assert summary["seat_contact_at_rest"] == [True, True]
    assert set(summary["coordinates"]) == set(MEASURED)


def test_the_jump_appears_only_beyond_the_paper_amplitudes(model) -> None:
    # With the Table 3 damping the up and down sweeps first part (a jump) between 16 and 22 mm; the README
    # states it, and nothing is tuned to move it to the paper's 12 mm.
    settings = SweepSettings(amplitudes_m=(16e-3, 22e-3), low_hz=2.2, high_hz=3.4, step_hz=0.1, dwell_s=8.0)
    head = amplitude_sweep(model, settings, workers=1).summary()["coordinates"]["head_vertical"]
    assert head["jump"] == [False, True]
    assert head["largest_up_down_difference"][0] < 0.02 < 0.2 < head["largest_up_down_difference"][1]
