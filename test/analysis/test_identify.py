"""Identification (Eqs. 10-13) on synthetic targets made by the model with changed parameters."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.analysis.frf import frequency_responses
from seated_occupant.analysis.identify import IdentifySettings, identify_occupant
from seated_occupant.errors import SolverError
from seated_occupant.io.targets import TargetCurve
from seated_occupant.occupant.linear import Output, linearize, natural_modes
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, OccupantParameters

PAPER = OccupantParameters(backrest=Backrest.FIXED)
TRUE = PAPER.replace(seat_spring_1_stiffness=75e3, seat_spring_2_stiffness=75e3, backrest_spring_3_stiffness=85e3,
                     backrest_spring_4_stiffness=85e3, seat_damper_1=1.1e3, seat_damper_2=1.1e3,
                     backrest_damper_3=0.8e3, backrest_damper_4=0.8e3)


def _synthetic(noise: float = 0.02) -> tuple[np.ndarray, TargetCurve]:
    linear = linearize(build_model(TRUE))
    f = np.round(np.arange(0.5, 20.001, 0.1), 6)
    exact = np.abs(frequency_responses(linear, f, [Output.HEAD_VERTICAL])[0])
    noisy = exact * (1 + noise * np.random.default_rng(7).standard_normal(f.size))
    return natural_modes(linear).frequencies_hz, TargetCurve(f, noisy, None, "synthetic")


def test_recovers_what_f1_f2_and_the_curve_determine() -> None:
    natural, curve = _synthetic()
    settings = IdentifySettings(stiffness_groups=("seat", "backrest"))  # torsional springs held
    result = identify_occupant(PAPER, frequencies_hz=natural[:2], curve=curve, settings=settings)
    assert np.allclose(result.fitted_frequencies_hz, natural[:2], rtol=0.005)
    rms = result.curve_rms_error((1.0, 10.0))
    assert rms is not None and rms < 0.03
    for name in ("seat_spring_1_stiffness", "seat_spring_2_stiffness", "backrest_spring_3_stiffness",
                 "backrest_spring_4_stiffness"):
        assert getattr(result.fitted, name) == pytest.approx(getattr(TRUE, name), rel=0.02)
    assert result.undetermined() == []


def test_from_the_paper_initial_values_the_stiffness_step_reaches_table_2() -> None:
    settings = IdentifySettings(start_from_paper_initial=True)
    result = identify_occupant(PAPER, frequencies_hz=[4.2, 7.5], settings=settings)
    assert result.start.seat_spring_1_stiffness == 80e3
    assert np.allclose(result.fitted_frequencies_hz, [4.2, 7.5], rtol=0.005)
    # Four groups from two frequencies: two combinations at least stay undetermined, and are reported.
    assert len(result.undetermined()) >= 2
    assert result.fitted.seat_spring_1_stiffness == result.fitted.seat_spring_2_stiffness


def test_targets_from_the_curve_peaks() -> None:
    _, curve = _synthetic(noise=0.0)
    settings = IdentifySettings(stiffness_groups=("seat",))
    result = identify_occupant(PAPER.replace(backrest_spring_3_stiffness=85e3, backrest_spring_4_stiffness=85e3),
                               curve=curve, settings=settings)
    assert result.frequency_kind == "sth_peak"
    assert result.fitted.seat_spring_1_stiffness == pytest.approx(75e3, rel=0.02)
    assert result.curve_rms_error() < 0.01


def test_an_unreachable_target_says_the_fit_did_not_converge() -> None:
    with pytest.raises(SolverError, match="did not converge"):
        identify_occupant(PAPER, frequencies_hz=[40.0], settings=IdentifySettings(stiffness_groups=("seat",)))


def _curve_of(params: OccupantParameters, scale: float = 1.0) -> TargetCurve:
    f = np.round(np.arange(0.5, 20.001, 0.25), 6)
    h = frequency_responses(linearize(build_model(params)), f, [Output.HEAD_VERTICAL])[0]
    return TargetCurve(f, scale * np.abs(h), np.angle(h), "synthetic")


def test_an_occupant_without_a_backrest_is_identified_and_its_fit_reported_per_band() -> None:
    from seated_occupant.io.occupant_file import load_occupant

    start = load_occupant("iso5982_mean")
    true = start.replace(seat_damper_1=2.2e3, seat_damper_2=2.2e3)
    settings = IdentifySettings(stiffness_groups=(), damping_groups=("seat",))
    result = identify_occupant(start, curve=_curve_of(true), settings=settings)
    assert result.fitted.seat_damper_1 == pytest.approx(2.2e3, rel=0.01)
    assert result.determined() == ["damping:seat"]
    bands = result.as_dict()["sth_error_per_band"]
    assert list(bands) == ["0.5-6.3 Hz", "6.3-10 Hz", "10-20 Hz"]
    assert all(abs(b["largest_relative_error"]) < 0.01 and abs(b["largest_phase_error_deg"]) < 0.5
               for b in bands.values())


def test_a_fit_that_misses_its_target_curve_fails() -> None:
    curve = _curve_of(PAPER, scale=1e12)
    settings = IdentifySettings(stiffness_groups=(), damping_groups=("seat",), curve_tolerance=0.3)
    with pytest.raises(SolverError, match=r"misses the target curve 'synthetic' by 100.00 % r.m.s.*tolerance 30 %"):
        identify_occupant(PAPER, curve=curve, settings=settings)


def test_a_target_no_occupant_in_the_bounds_reaches_is_a_fit_failure_naming_it() -> None:
    settings = IdentifySettings(stiffness_groups=("seat",))
    with pytest.raises(SolverError, match="no occupant within the parameter bounds reaches the target frequencies "
                                          "0.01 Hz"):
        identify_occupant(PAPER.replace(source=None), frequencies_hz=[0.01], settings=settings)
