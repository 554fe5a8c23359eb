"""Linear model against the paper (Table 2, corrected Appendix B, STH) and the nonlinear equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seated_occupant.occupant.equations import generalized_forces, mass_matrix
from seated_occupant.occupant.equilibrium import paper_posture
from seated_occupant.occupant.linear import Output, frequency_response, linearize, natural_modes
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, ContactModel, OccupantParameters, SeatPreload

#: Paper Table 2, Hz.
TABLE_2_HZ = (4.20, 7.50, 9.99, 19.70, 21.35)
#: docs/model.md section 3: linear STH of the corrected Appendix B model, fixed backrest.
REFERENCE_STH = {1.0: 1.0595, 2.0: 1.2731, 3.0: 1.8311, 4.0: 3.0860, 5.0: 1.9572, 6.0: 0.9781, 8.0: 0.3854,
                 10.0: 0.1853}


def _paper_assumptions() -> OccupantParameters:
    """The paper's linear model: unstressed springs at the posture, two-sided seat, fixed backrest."""
    return OccupantParameters(backrest=Backrest.FIXED, seat_preload=SeatPreload.UNSTRESSED_AT_POSTURE,
                              contact_model=ContactModel.BILATERAL)


def _appendix_b(p: OccupantParameters) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Appendix B of the paper with the corrections of docs/model.md section 1 (L4 in C14/C24/K14/K24; Cb/Kb on
    the right side)."""
    m1, m2, m3, j1, j2, j3 = (p.lower_body_mass, p.trunk_mass, p.head_mass, p.lower_body_inertia, p.trunk_inertia,
                              p.head_inertia)
    lth, ltr, lh = p.lower_body_length, p.trunk_length, p.head_length
    l1, l2, l3, l4 = (p.seat_spring_1_position, p.seat_spring_2_position, p.backrest_spring_3_position,
                      p.backrest_spring_4_position)
    lt1 = p.lower_body_thickness
    t10, t20, t30 = p.posture
    g = p.gravity
    s10, c10, s20, c20 = math.sin(t10), math.cos(t10), math.sin(t20), math.cos(t20)
    M = np.zeros((5, 5))
    M[0, 0] = M[1, 1] = m1 + m2 + m3
    M[0, 2] = -0.5 * m1 * lth * s10
    M[0, 3] = -0.5 * (m2 + 2 * m3) * ltr * s20
    M[0, 4] = -0.5 * m3 * lh * math.sin(t30)
    M[1, 2] = 0.5 * m1 * lth * c10
    M[1, 3] = 0.5 * (m2 + 2 * m3) * ltr * c20
    M[1, 4] = 0.5 * m3 * lh * math.cos(t30)
    M[2, 2] = j1 + 0.25 * m1 * lth ** 2
    M[3, 3] = j2 + 0.25 * m2 * ltr ** 2 + m3 * ltr ** 2
    M[3, 4] = 0.5 * m3 * lh * ltr * math.cos(t20 - t30)
    M[4, 4] = j3 + 0.25 * m3 * lh ** 2

    def elastic(k1, k2, k3, k4, kt1, kt2, gravity_terms):
        K = np.zeros((5, 5))
        K[0, 0] = (k3 + k4) * s20 ** 2
        K[0, 1] = -(k3 + k4) * s20 * c20
        K[0, 3] = -(k3 * l3 + k4 * l4) * s20
        K[1, 1] = k1 + k2 + (k3 + k4) * c20 ** 2
        K[1, 2] = 0.5 * (2 * (k1 * l1 + k2 * l2) * c10 + (k1 + k2) * lt1 * s10)
        K[1, 3] = (k3 * l3 + k4 * l4) * c20
        K[2, 2] = ((k1 * l1 ** 2 + k2 * l2 ** 2) * c10 ** 2 + (k1 * l1 + k2 * l2) * lt1 * s10 * c10
                   + 0.25 * (4 * kt1 + (k1 + k2) * lt1 ** 2 * s10 ** 2))
        K[2, 3] = -kt1
        K[3, 3] = kt1 + kt2 + k3 * l3 ** 2 + k4 * l4 ** 2
        K[3, 4] = -kt2
        K[4, 4] = kt2
        if gravity_terms:
            K[2, 2] -= 0.5 * m1 * g * lth * s10
            K[3, 3] -= 0.5 * (m2 + 2 * m3) * g * ltr * s20
            K[4, 4] -= 0.5 * m3 * g * lh * math.sin(t30)
        return K

    K = elastic(p.seat_spring_1_stiffness, p.seat_spring_2_stiffness, p.backrest_spring_3_stiffness,
                p.backrest_spring_4_stiffness, p.hip_torsional_stiffness, p.neck_torsional_stiffness, True)
    C = elastic(p.seat_damper_1, p.seat_damper_2, p.backrest_damper_3, p.backrest_damper_4,
                p.hip_torsional_damper, p.neck_torsional_damper, False)
    for X in (M, K, C):
        X[np.tril_indices(5, -1)] = X.T[np.tril_indices(5, -1)]
    k1, k2, c1, c2 = p.seat_spring_1_stiffness, p.seat_spring_2_stiffness, p.seat_damper_1, p.seat_damper_2
    Kb = np.array([0.0, k1 + k2, 0.5 * (2 * (k1 * l1 + k2 * l2) * c10 + (k1 + k2) * lt1 * s10), 0.0, 0.0])
    Cb = np.array([0.0, c1 + c2, 0.5 * (2 * (c1 * l1 + c2 * l2) * c10 + (c1 + c2) * lt1 * s10), 0.0, 0.0])
    return M, C, K, Cb, Kb


def test_paper_assumptions_equal_corrected_appendix_b() -> None:
    params = _paper_assumptions()
    linear = linearize(build_model(params), paper_posture(params))
    M, C, K, Cb, Kb = _appendix_b(params)
    for name, ours, paper in (("M", linear.mass, M), ("C", linear.damping, C), ("K", linear.stiffness, K),
                              ("Cb", linear.base_damping, Cb), ("Kb", linear.base_stiffness, Kb)):
        scale = np.max(np.abs(paper))
        assert np.max(np.abs(ours - paper)) <= 0.005 * scale, name
        # Entry by entry where an entry is not negligible.
        big = np.abs(paper) > 1e-3 * scale
        assert np.allclose(ours[big], paper[big], rtol=0.005, atol=0), name


@pytest.mark.parametrize("backrest", list(Backrest))
@pytest.mark.parametrize("preload", list(SeatPreload))
def test_linearisation_is_the_jacobian_of_the_nonlinear_model(backrest: Backrest, preload: SeatPreload) -> None:
    model = build_model(OccupantParameters(backrest=backrest, seat_preload=preload))
    linear = linearize(model)
    q0 = model.equilibrium.q
    zero = np.zeros(5)

    def b(q=q0, v=zero, zb=0.0, zbd=0.0):
        return generalized_forces(q, v, zb, zbd, model.packed)

    step = 1e-6
    K = np.empty((5, 5))
    C = np.empty((5, 5))
    for j in range(5):
        dq = np.zeros(5)
        dq[j] = step
        K[:, j] = -(b(q=q0 + dq) - b(q=q0 - dq)) / (2 * step)
        C[:, j] = -(b(v=dq) - b(v=-dq)) / (2 * step)
    Kb = (b(zb=step) - b(zb=-step)) / (2 * step)
    Cb = (b(zbd=step) - b(zbd=-step)) / (2 * step)
    assert np.allclose(mass_matrix(q0, model.packed), linear.mass, rtol=1e-12, atol=0)
    for name, numeric, analytic in (("K", K, linear.stiffness), ("C", C, linear.damping),
                                    ("Kb", Kb, linear.base_stiffness), ("Cb", Cb, linear.base_damping)):
        error = np.max(np.abs(numeric - analytic)) / np.max(np.abs(analytic))
        assert error < 1e-6, (name, error)


@pytest.mark.parametrize("backrest", list(Backrest))
def test_natural_frequencies_reproduce_table_2(backrest: Backrest) -> None:
    modes = natural_modes(linearize(build_model(OccupantParameters(backrest=backrest))))
    relative = np.abs(modes.frequencies_hz - TABLE_2_HZ) / TABLE_2_HZ
    assert np.all(relative[:4] < 0.01), modes.frequencies_hz
    assert relative[4] < 0.03, modes.frequencies_hz


def test_mode_shapes_mass_normalised_and_dominant_coordinates() -> None:
    linear = linearize(build_model())
    modes = natural_modes(linear)
    assert np.allclose(modes.shapes.T @ linear.mass @ modes.shapes, np.eye(5), atol=1e-10)
    share = modes.kinetic_energy_share
    assert np.allclose(share.sum(axis=0), 1.0)
    assert np.argmax(share[:, 0]) == 1 and share[1, 0] > 0.5  # mode 1: hip vertical
    assert np.argmax(share[:, 1]) == 3 and share[3, 1] > 0.5  # mode 2: trunk rotation


@pytest.mark.parametrize("params", [_paper_assumptions(), OccupantParameters(backrest=Backrest.FIXED)],
                         ids=["paper-assumptions", "equal-compression-equilibrium"])
def test_sth_matches_notes(params: OccupantParameters) -> None:
    model = build_model(params)
    q = paper_posture(params) if params.seat_preload is SeatPreload.UNSTRESSED_AT_POSTURE else None
    linear = linearize(model, q)
    frequencies = np.array(sorted(REFERENCE_STH))
    sth = np.abs(frequency_response(linear, frequencies, Output.HEAD_VERTICAL))
    assert np.allclose(sth, [REFERENCE_STH[f] for f in frequencies], rtol=0.003)
    fine = np.arange(3.5, 5.0, 0.001)
    curve = np.abs(frequency_response(linear, fine))
    assert curve.max() == pytest.approx(3.163, rel=0.003)
    assert fine[np.argmax(curve)] == pytest.approx(4.16, abs=0.01)


def test_moving_backrest_lowers_the_sth_peak() -> None:
    fine = np.arange(3.5, 5.0, 0.002)
    peak = {b: np.abs(frequency_response(linearize(build_model(OccupantParameters(backrest=b))), fine)).max()
            for b in Backrest}
    assert peak[Backrest.MOVING] < peak[Backrest.FIXED]
    assert peak[Backrest.MOVING] == pytest.approx(2.7, abs=0.1)


def test_sth_tends_to_one_at_low_frequency() -> None:
    # A rigid-body translation of the whole occupant with the floor (moving backrest).
    linear = linearize(build_model())
    assert abs(frequency_response(linear, [1e-4])[0]) == pytest.approx(1.0, abs=1e-6)
    assert abs(frequency_response(linear, [1e-4], Output.HEAD_PITCH)[0]) < 1e-6
