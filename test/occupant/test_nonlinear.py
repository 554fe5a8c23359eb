"""Nonlinear model: energy conservation, settling under gravity, small-amplitude STH, softening."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from seated_occupant.analysis.stepped_sine import sine_amplitude, stepped_sine
from seated_occupant.occupant.equations import accelerations
from seated_occupant.occupant.equilibrium import paper_posture, solve_equilibrium
from seated_occupant.occupant.linear import Output, frequency_response, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.parameters import Backrest, ContactModel, OccupantParameters, SeatPreload
from seated_occupant.occupant.stepper import simulate_base_displacement


def _deflections(p: OccupantParameters, q: np.ndarray, zb: float = 0.0) -> np.ndarray:
    """Paper Appendix A.2 deflections without offsets (fixed backrest), written out here independently."""
    xh, zh, t1, t2, t3 = q
    t20 = p.backrest_angle
    seat = [zh - 0.5 * p.lower_body_thickness * math.cos(t1) + le * math.sin(t1) - zb
            for le in (p.seat_spring_1_position, p.seat_spring_2_position)]
    back = [xh * math.sin(t20) - zh * math.cos(t20) - le * math.sin(t2 - t20)
            - 0.5 * p.trunk_thickness * math.cos(t2 - t20)
            for le in (p.backrest_spring_3_position, p.backrest_spring_4_position)]
    return np.array([*seat, *back, t2 - t1, t3 - t2])


def _energy(model, q: np.ndarray, v: np.ndarray) -> float:
    """Kinetic + gravity + spring energy (J) from the paper's Eqs. (1)-(3), written out here independently."""
    p = model.params
    xh, zh, t1, t2, t3 = q
    dx, dz, w1, w2, w3 = v
    a1, a2, a3, ltr = 0.5 * p.lower_body_length, 0.5 * p.trunk_length, 0.5 * p.head_length, p.trunk_length
    velocities = (  # centre-of-mass velocities of lower body, trunk, head (Eq. 1 differentiated)
        (dx - a1 * math.sin(t1) * w1, dz + a1 * math.cos(t1) * w1),
        (dx - a2 * math.sin(t2) * w2, dz + a2 * math.cos(t2) * w2),
        (dx - ltr * math.sin(t2) * w2 - a3 * math.sin(t3) * w3, dz + ltr * math.cos(t2) * w2 + a3 * math.cos(t3) * w3),
    )
    masses = (p.lower_body_mass, p.trunk_mass, p.head_mass)
    kinetic = sum(0.5 * m * (vx * vx + vz * vz) for m, (vx, vz) in zip(masses, velocities, strict=True))
    kinetic += 0.5 * (p.lower_body_inertia * w1 ** 2 + p.trunk_inertia * w2 ** 2 + p.head_inertia * w3 ** 2)
    heights = (zh + a1 * math.sin(t1), zh + a2 * math.sin(t2), zh + ltr * math.sin(t2) + a3 * math.sin(t3))
    gravity = p.gravity * sum(m * h for m, h in zip(masses, heights, strict=True))
    delta = _deflections(p, q) - model.equilibrium.offsets
    k = np.array([p.seat_spring_1_stiffness, p.seat_spring_2_stiffness, p.backrest_spring_3_stiffness,
                  p.backrest_spring_4_stiffness, p.hip_torsional_stiffness, p.neck_torsional_stiffness])
    return float(kinetic + gravity + 0.5 * np.sum(k * delta ** 2))


def test_energy_is_conserved_without_damping() -> None:
    params = OccupantParameters(contact_model=ContactModel.BILATERAL).without_damping()
    model = build_model(params)
    q_eq = model.equilibrium.q
    q_start = q_eq + np.array([0.005, -0.005, math.radians(2), -math.radians(2), math.radians(2)])
    y0 = np.concatenate([q_start, np.zeros(5)])

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[5:], accelerations(y[:5], y[5:], 0.0, 0.0, model.packed)])

    solution = solve_ivp(rhs, (0.0, 10.0), y0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=np.linspace(0, 10, 201))
    assert solution.success
    e_eq = _energy(model, q_eq, np.zeros(5))
    energies = np.array([_energy(model, y[:5], y[5:]) for y in solution.y.T])
    above = energies[0] - e_eq
    assert above > 1.0  # a real excitation, joules
    assert np.max(np.abs(energies - energies[0])) < 1e-6 * above
    # The motion is not trivial: the hip really oscillates.
    assert np.ptp(solution.y[1]) > 0.005


@pytest.mark.parametrize("preload", list(SeatPreload))
def test_gravity_alone_settles_at_the_static_equilibrium(preload: SeatPreload) -> None:
    model = build_model(OccupantParameters(seat_preload=preload))
    # Start from the paper posture (unstressed springs fall under gravity) or a disturbed equilibrium.
    start = paper_posture(model.params)
    if preload is SeatPreload.EQUAL_COMPRESSION:
        start = start + np.array([0.0, 0.004, 0.01, -0.02, 0.03])
    stamps = np.arange(0, 8.0, 1e-3)
    zeros = np.zeros_like(stamps)
    # simulate from 'start': shift the equilibrium reference by integrating from the disturbed state.
    from seated_occupant.occupant.integration import COLUMN, DRIVER_DISPLACEMENT
    from seated_occupant.occupant.outputs import COORDINATE_NAMES, VELOCITY_NAMES
    from seated_occupant.occupant.stepper import StepperSettings, _Integrator

    integrator = _Integrator(model, DRIVER_DISPLACEMENT, StepperSettings())
    integrator.y[0:5] = start
    table = integrator.run(stamps, np.column_stack([zeros, zeros]), "test")
    final_q = table[-1, [COLUMN[name] for name in COORDINATE_NAMES]]
    assert np.max(np.abs(final_q - model.equilibrium.q)) < 1e-6
    assert np.max(np.abs(table[-1, [COLUMN[name] for name in VELOCITY_NAMES]])) < 1e-5
    if preload is SeatPreload.EQUAL_COMPRESSION:
        # The posture is the equilibrium by construction of the free lengths (docs/model.md section 2).
        assert np.max(np.abs(final_q - paper_posture(model.params))) < 1e-6
    else:
        # Settled state: the seat carries the weight (an independent force balance), front element lifted off.
        forces = table[-1, [COLUMN["seat_1_force"], COLUMN["seat_2_force"]]]  # compression positive
        assert forces.sum() == pytest.approx(model.params.total_mass * model.params.gravity, rel=1e-5)
        assert table[-1, COLUMN["seat_2_contact"]] == 0.0
    independent = solve_equilibrium(model.params)
    assert np.allclose(independent.q, final_q, atol=1e-6)


def _steady_sine(model, frequency_hz: float, amplitude_m: float, *, settle_s: float = 5.0, measure_s: float = 3.0):
    fs = 1000.0
    t = np.arange(0, settle_s + measure_s, 1 / fs)
    ramp = np.clip(t / 1.0, 0.0, 1.0)
    w = 2 * math.pi * frequency_hz
    zb = amplitude_m * ramp * np.sin(w * t)
    zbd = amplitude_m * (ramp * w * np.cos(w * t) + (t < 1.0) * np.sin(w * t))
    response = simulate_base_displacement(model, t, zb, zbd)
    window = t >= settle_s
    return sine_amplitude(t[window], response["head_vertical"][window], frequency_hz) / amplitude_m


@pytest.mark.parametrize("frequency_hz", [1.0, 2.0, 3.0, 4.0, 4.2, 5.0, 6.0, 8.0, 10.0])
def test_nonlinear_sth_at_half_a_millimetre_matches_linear(frequency_hz: float) -> None:
    model = build_model(OccupantParameters(backrest=Backrest.FIXED))  # the paper's model
    linear = abs(frequency_response(linearize(model), [frequency_hz])[0])
    assert _steady_sine(model, frequency_hz, 0.5e-3) == pytest.approx(linear, rel=0.02)


def test_stepped_sine_fundamental_softens_with_amplitude() -> None:
    """Paper Section 4: the first resonance of zh moves down from 3 mm to 12 mm base amplitude."""
    model = build_model(OccupantParameters(backrest=Backrest.FIXED))
    frequencies = np.round(np.arange(2.8, 4.81, 0.1), 3)
    small = stepped_sine(model, 3e-3, frequencies, dwell_s=4.0, measure_s=1.5, both_directions=False)
    large = stepped_sine(model, 12e-3, frequencies, dwell_s=4.0, measure_s=1.5, both_directions=False)
    f_small, f_large = small.peak_frequency(), large.peak_frequency()
    assert f_large < f_small - 0.2, (f_small, f_large)
    # At 3 mm the nonlinear fundamental is near the linear one (4.2 Hz).
    assert 3.7 <= f_small <= 4.3


@pytest.mark.parametrize(("output", "column"), [
    (Output.HEAD_PITCH, "head_angle"), (Output.HEAD_FORE_AFT, "head_fore_aft"),
    (Output.TRUNK_VERTICAL, "trunk_vertical"), (Output.TRUNK_FORE_AFT, "trunk_fore_aft"),
    (Output.TRUNK_PITCH, "trunk_angle"), (Output.HIP_VERTICAL, "hip_vertical"), (Output.HIP_FORE_AFT, "hip_fore_aft"),
])
@pytest.mark.parametrize("frequency_hz", [2.0, 4.2, 7.5])
def test_linear_responses_of_every_output_match_the_nonlinear_model(output: Output, column: str,
                                                                    frequency_hz: float) -> None:
    model = build_model()
    amplitude = 0.3e-3
    fs, settle, measure = 1000.0, 5.0, 3.0
    t = np.arange(0, settle + measure, 1 / fs)
    w = 2 * math.pi * frequency_hz
    ramp = np.clip(t, 0.0, 1.0)
    zb = amplitude * ramp * np.sin(w * t)
    zbd = amplitude * (ramp * w * np.cos(w * t) + (t < 1.0) * np.sin(w * t))
    response = simulate_base_displacement(model, t, zb, zbd)
    window = t >= settle
    simulated = sine_amplitude(t[window], response[column][window], frequency_hz) / amplitude
    linear = abs(frequency_response(linearize(model), [frequency_hz], output)[0])
    assert simulated == pytest.approx(linear, rel=0.02, abs=1e-3 * linear + 1e-6)


@pytest.mark.parametrize("contact", [ContactModel.CLIPPED_FORCE, ContactModel.GAP])
def test_seat_contact_laws_at_large_amplitude(contact: ContactModel) -> None:
    """12 mm at 3.6 Hz lifts the body off the cushion; each law releases the element as documented."""
    p = OccupantParameters(backrest=Backrest.FIXED, contact_model=contact)
    model = build_model(p)
    fs = 1000.0
    t = np.arange(0, 6.0, 1 / fs)
    w = 2 * math.pi * 3.6
    ramp = np.clip(t, 0.0, 1.0)
    zb = 12e-3 * ramp * np.sin(w * t)
    zbd = 12e-3 * (ramp * w * np.cos(w * t) + (t < 1.0) * np.sin(w * t))
    r = simulate_base_displacement(model, t, zb, zbd)
    contact_flags = r.seat_contact
    assert not contact_flags.all(), "the body should lift off somewhere"
    force = np.column_stack([r["seat_1_force"], r["seat_2_force"]])  # compression positive
    assert np.all(force[~contact_flags] == 0.0)
    if contact is ContactModel.CLIPPED_FORCE:
        assert np.all(force >= 0.0)  # the cushion never pulls
    else:
        # Gap law: in contact exactly while the spring is compressed (deflections recomputed independently).
        geometric = np.array([_deflections(p, q, z)[:2] for q, z in zip(r.q, zb, strict=True)])
        delta = geometric - model.equilibrium.offsets[:2]
        assert np.array_equal(contact_flags, delta < 0.0)


def test_contact_laws_agree_while_the_cushion_stays_compressed() -> None:
    t = np.arange(0, 4.0, 1e-3)
    zb = 0.5e-3 * np.clip(t, 0, 1) * np.sin(2 * math.pi * 4.0 * t)
    zbd = np.gradient(zb, t)
    heads = [simulate_base_displacement(build_model(OccupantParameters(contact_model=c)), t, zb, zbd)["head_vertical"]
             for c in ContactModel]
    assert np.array_equal(heads[0], heads[1]) and np.array_equal(heads[0], heads[2])
