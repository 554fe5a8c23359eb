"""Modes, responses, posture and stiffness studies against the paper (Table 2, Sections 3.1-3.2), the
values of docs/model.md section 3 (computed independently from the corrected Appendix B) and direct
per-item solutions."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from seated_occupant.analysis.frf import NOTES_STH_POINTS, frequency_responses
from seated_occupant.analysis.modes import modal_analysis
from seated_occupant.analysis.parametric import (
    batched_modes,
    linear_matrices,
    log_sensitivity,
    posture_study,
    stiffness_study,
)
from seated_occupant.occupant.linear import Output, frequency_response, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import ELEMENT_STIFFNESS_FIELDS, Backrest, OccupantParameters

PAPER = OccupantParameters(backrest=Backrest.FIXED)
#: docs/model.md section 3: f1 at backrest 80, 90, ..., 130 deg (corrected Appendix B), Hz.
NOTES_BACKREST_F1 = (5.048, 5.087, 4.762, 4.254, 3.669, 3.054)


@pytest.fixture(scope="module")
def posture() -> dict:
    return posture_study(PAPER)


@pytest.fixture(scope="module")
def stiffness() -> dict:
    return stiffness_study(PAPER)


def test_modes_poles_are_those_of_the_damped_pencil() -> None:
    result = modal_analysis(build_model(PAPER))
    lin = result.linear
    n = 5
    # Independent: generalised eigenvalues of the pencil of M x'' + C x' + K x = 0 in first-order form.
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-lin.stiffness, -lin.damping]])
    b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), lin.mass]])
    poles = scipy.linalg.eigvals(a, b)
    oscillatory = poles[poles.imag > 1e-6]
    for f, zeta in zip(result.damped_frequencies_hz, result.damping_ratios, strict=True):
        if math.isfinite(zeta):
            assert np.min(np.abs(oscillatory - complex(-zeta * 2 * math.pi * f / math.sqrt(1 - zeta ** 2),
                                                       2 * math.pi * f))) < 1e-6 * abs(oscillatory).max()
    listed = sorted(abs(p.imag) / (2 * math.pi) for p in oscillatory)
    assert np.allclose(result.poles_hz_zeta[:, 0], listed, rtol=1e-9)
    assert result.pairing_mac[0] > 0.95 and 0.1 < result.damping_ratios[0] < 0.3
    assert np.allclose(result.modes.kinetic_energy_share.sum(axis=0), 1.0)


def test_batched_responses_equal_the_pointwise_solution_and_the_notes() -> None:
    lin = linearize(build_model(PAPER))
    f = np.array([p[0] for p in NOTES_STH_POINTS])
    batched = frequency_responses(lin, f, [Output.HEAD_VERTICAL, Output.HEAD_PITCH])
    assert np.allclose(batched[0], frequency_response(lin, f, Output.HEAD_VERTICAL), rtol=1e-12)
    assert np.allclose(batched[1], frequency_response(lin, f, Output.HEAD_PITCH), rtol=1e-12)
    assert np.allclose(np.abs(batched[0]), [p[1] for p in NOTES_STH_POINTS], rtol=3e-3)


def test_batched_modes_equal_one_eigh_per_variant() -> None:
    variants = [PAPER.replace(backrest_angle=math.radians(a)) for a in (85.0, 111.0, 125.0)]
    mass, stiffness, errors = linear_matrices(variants)
    frequencies, shapes, _ = batched_modes(mass, stiffness)
    assert errors == [None, None, None]
    for i in range(3):
        lam, vectors = scipy.linalg.eigh(stiffness[i], mass[i])
        assert np.allclose(frequencies[i], np.sqrt(lam) / (2 * math.pi), rtol=1e-10)
        assert np.allclose(np.abs(shapes[i]), np.abs(vectors), atol=1e-8)


def test_backrest_trends_of_section_3_1(posture: dict) -> None:
    sweep = posture["backrest_angle"]
    f1 = [sweep.at(math.radians(a))[0] for a in range(80, 131, 10)]
    assert f1 == pytest.approx(NOTES_BACKREST_F1, rel=2e-3)
    assert f1[-1] < f1[0] and f1[1] > f1[0]  # rises slightly 80 -> 90, ends below
    deg = np.degrees(sweep.values)
    from_90 = sweep.frequencies_hz[deg >= 90 - 1e-9, 0]
    assert np.all(np.diff(from_90) < 0)
    f2 = [sweep.at(math.radians(a))[1] for a in range(80, 131, 10)]
    assert np.all(np.diff(f2) > 0)  # the second rises (on the paper's grid; it dips 0.03 % from 80 to 82 deg)


@pytest.mark.parametrize("angle", ["seat_pan_angle", "head_angle"])
def test_seat_pan_and_head_angles_change_every_frequency_by_less_than_5_percent(posture: dict, angle: str) -> None:
    assert np.max(np.abs(posture[angle].relative_change())) < 0.05


def test_stiffness_trends_of_section_3_2_and_notes(stiffness: dict) -> None:
    sensitivity = log_sensitivity(PAPER)
    assert int(np.argmax(np.abs(sensitivity[:, 0]))) == ELEMENT_STIFFNESS_FIELDS.index("seat_spring_1_stiffness")

    def change(name: str, factor: float, mode: int) -> float:
        s = stiffness[name]
        return float(s.at(factor * s.baseline)[mode] / s.baseline_frequencies_hz[mode] - 1)

    # docs/model.md section 3 (x0.5 / x2), to a percentage point.
    expected = [("seat_spring_1_stiffness", 0.5, 0, -0.215), ("seat_spring_1_stiffness", 2, 0, 0.22),
                ("seat_spring_2_stiffness", 0.5, 3, -0.25), ("seat_spring_2_stiffness", 2, 4, 0.30),
                ("neck_torsional_stiffness", 0.5, 3, -0.22), ("neck_torsional_stiffness", 2, 4, 0.38),
                ("backrest_spring_3_stiffness", 2, 2, 0.28), ("backrest_spring_4_stiffness", 0.5, 1, -0.19),
                ("backrest_spring_4_stiffness", 2, 1, 0.13)]
    for name, factor, mode, value in expected:
        assert change(name, factor, mode) == pytest.approx(value, abs=0.01), (name, factor, mode)


def test_a_neck_spring_too_weak_to_hold_the_head_is_unstable(stiffness: dict) -> None:
    s = stiffness["neck_torsional_stiffness"]
    # Analytic: the head alone topples once kt2 < m3 g (Lh / 2) sin(theta30) (about 7 N m/rad).
    topple = PAPER.head_mass * PAPER.gravity * 0.5 * PAPER.head_length * math.sin(PAPER.head_angle)
    assert not s.stable[0] and s.values[0] < topple
    assert np.all(s.stable[s.values > 1.5 * topple])
