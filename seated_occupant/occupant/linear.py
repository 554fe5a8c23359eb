"""Linear model of the occupant about a configuration: M, C, K, Cb, Kb, modes and frequency responses.

The linearisation is exact for this package's nonlinear equations (not the printed Appendix B): with
``b(q, q', zb, zb')`` the right-hand side of ``A(q) q'' = b`` and the rest state ``q'' = 0``,

    M = A(q),  K = -db/dq,  C = -db/dq',  Kb = db/dzb,  Cb = db/dzb',

so that ``M x'' + C x' + K x = Cb zb' + Kb zb`` for small ``x = q - q_ref`` (paper Eq. 7). ``K`` includes
the gravity terms and the preload terms ``F_e d2(delta_e)/dq2`` of elements loaded at the reference; seat
elements out of contact there contribute nothing. At the paper posture with unstressed springs this is
the corrected Appendix B (docs/model.md section 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, cast

import numpy as np
import scipy.linalg

from seated_occupant.errors import SolverError
from seated_occupant.occupant.equations import N_DOF, element_state, mass_matrix
from seated_occupant.occupant.outputs import Segment, centre_of_mass_jacobian

if TYPE_CHECKING:
    from seated_occupant.occupant.model import OccupantModel

__all__ = [
    "RIGID_MODE_TOLERANCE",
    "LinearModel",
    "Modes",
    "Output",
    "frequency_response",
    "linearize",
    "natural_modes",
    "output_row",
    "response_peak",
]

#: An eigenvalue of ``K v = w^2 M v`` this small relative to the largest is a rigid-body mode (w = 0).
RIGID_MODE_TOLERANCE = 1e-9


class Output(str, Enum):
    """Responses the linear and nonlinear models report (displacement, m or rad)."""

    HEAD_VERTICAL = "head_vertical"
    HEAD_FORE_AFT = "head_fore_aft"
    HEAD_PITCH = "head_pitch"
    TRUNK_VERTICAL = "trunk_vertical"
    TRUNK_FORE_AFT = "trunk_fore_aft"
    TRUNK_PITCH = "trunk_pitch"
    HIP_VERTICAL = "hip_vertical"
    HIP_FORE_AFT = "hip_fore_aft"


@dataclass(frozen=True)
class LinearModel:
    """Matrices of ``M x'' + C x' + K x = Cb zb' + Kb zb`` about ``q_ref`` (SI units, shapes (5, 5) / (5,))."""

    q_ref: np.ndarray
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    base_damping: np.ndarray
    base_stiffness: np.ndarray
    lengths: tuple[float, float, float]

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """First-order form ``s' = A s + B (zb, zb')`` with ``s = (x, x')``: A (10, 10), B (10, 2)."""
        m_inv = np.linalg.inv(self.mass)
        a = np.zeros((2 * N_DOF, 2 * N_DOF))
        a[:N_DOF, N_DOF:] = np.eye(N_DOF)
        a[N_DOF:, :N_DOF] = -m_inv @ self.stiffness
        a[N_DOF:, N_DOF:] = -m_inv @ self.damping
        b = np.zeros((2 * N_DOF, 2))
        b[N_DOF:, 0] = m_inv @ self.base_stiffness
        b[N_DOF:, 1] = m_inv @ self.base_damping
        return a, b


@dataclass(frozen=True)
class Modes:
    """Undamped modes: frequencies (5,) in Hz ascending, mass-normalised shapes (5, 5) as columns."""

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    mass: np.ndarray

    @property
    def kinetic_energy_share(self) -> np.ndarray:
        """Share of each coordinate in each mode's kinetic energy, (5 coordinates, 5 modes), unit-free.

        Column j is ``v_i (M v)_i / v^T M v`` for mode shape ``v``; columns sum to one.
        """
        mv = self.mass @ self.shapes
        return cast("np.ndarray", self.shapes * mv / np.sum(self.shapes * mv, axis=0))


def linearize(model: OccupantModel, q: np.ndarray | None = None) -> LinearModel:
    """Linearise ``model`` about configuration ``q`` at rest (default: its static equilibrium), zb = 0."""
    q_ref = model.equilibrium.q if q is None else np.asarray(q, dtype=float)
    p = model.params
    packed = model.packed
    zero = np.zeros(N_DOF)
    delta, grad, dzb, _, force, contact = element_state(q_ref, zero, 0.0, 0.0, packed)
    k = np.array(p.element_stiffness)
    c = np.array(p.element_damping)
    active = np.ones(6)
    active[:2] = contact
    k_eff, c_eff = k * active, c * active
    stiffness = (grad.T * k_eff) @ grad
    damping = (grad.T * c_eff) @ grad
    base_stiffness = -(grad.T @ (k_eff * dzb))
    base_damping = -(grad.T @ (c_eff * dzb))
    # Gravity and element preload terms (second derivatives of the heights and deflections). No other
    # module states them; test/occupant/test_model_consistency.py keeps K equal to -db/dq of the readable
    # equations for every contact law, backrest and preload, lift-off included.
    a1, a2, a3, ltr = 0.5 * p.lower_body_length, 0.5 * p.trunk_length, 0.5 * p.head_length, p.trunk_length
    th1, th2, th3 = q_ref[2:]
    g = p.gravity
    stiffness[2, 2] += -p.lower_body_mass * g * a1 * math.sin(th1)
    stiffness[3, 3] += -(p.trunk_mass * a2 + p.head_mass * ltr) * g * math.sin(th2)
    stiffness[4, 4] += -p.head_mass * g * a3 * math.sin(th3)
    half_lt1, half_lt2 = 0.5 * p.lower_body_thickness, 0.5 * p.trunk_thickness
    seat_positions = (p.seat_spring_1_position, p.seat_spring_2_position)
    for e, le in enumerate(seat_positions):
        stiffness[2, 2] += force[e] * (half_lt1 * math.cos(th1) - le * math.sin(th1))
    rel = th2 - p.backrest_angle
    for e, le in ((2, p.backrest_spring_3_position), (3, p.backrest_spring_4_position)):
        stiffness[3, 3] += force[e] * (le * math.sin(rel) + half_lt2 * math.cos(rel))
    return LinearModel(q_ref=q_ref.copy(), mass=mass_matrix(q_ref, packed), damping=damping, stiffness=stiffness,
                       base_damping=base_damping, base_stiffness=base_stiffness,
                       lengths=(p.lower_body_length, p.trunk_length, p.head_length))


def natural_modes(linear: LinearModel) -> Modes:
    """Undamped natural frequencies and mass-normalised mode shapes (``v^T M v = 1``).

    A rigid-body mode (``K v = 0``: without backrest elements nothing holds the hip fore-aft, the seat-pan
    elements act vertically) has frequency 0.

    Raises:
        SolverError: ``K`` has a negative eigenvalue (the reference is not a stable equilibrium).
    """
    eigenvalues, shapes = scipy.linalg.eigh(linear.stiffness, linear.mass)
    rigid = np.abs(eigenvalues) <= RIGID_MODE_TOLERANCE * np.max(np.abs(eigenvalues))
    eigenvalues = np.where(rigid, 0.0, eigenvalues)
    if not np.all((eigenvalues > 0) | rigid):
        msg = f"linear model: stiffness not positive definite (eigenvalues {eigenvalues.tolist()!r} 1/s^2)"
        raise SolverError(msg)
    # Sign convention: the largest component of each shape is positive.
    signs = np.sign(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(N_DOF)])
    return Modes(frequencies_hz=np.sqrt(eigenvalues) / (2 * math.pi), shapes=shapes * signs, mass=linear.mass)


#: Where each output comes from: (segment, axis 0 fore-aft / 1 vertical) of a centre of mass, or (None,
#: index in q) for a coordinate itself.
_OUTPUT_SOURCES: dict[Output, tuple[Segment | None, int]] = {
    Output.HEAD_VERTICAL: (Segment.HEAD, 1),
    Output.HEAD_FORE_AFT: (Segment.HEAD, 0),
    Output.HEAD_PITCH: (None, 4),
    Output.TRUNK_VERTICAL: (Segment.TRUNK, 1),
    Output.TRUNK_FORE_AFT: (Segment.TRUNK, 0),
    Output.TRUNK_PITCH: (None, 3),
    Output.HIP_VERTICAL: (None, 1),
    Output.HIP_FORE_AFT: (None, 0),
}


def output_row(linear: LinearModel, output: Output | str) -> np.ndarray:
    """Row (5,) mapping small coordinate changes x to the change of ``output`` (m or rad).

    Centre-of-mass rows are the velocity Jacobians of :mod:`.outputs` at ``q_ref``: the same kinematics
    as the simulation's output columns.
    """
    segment, index = _OUTPUT_SOURCES[Output(output)]
    if segment is None:
        row = np.zeros(N_DOF)
        row[index] = 1.0
        return row
    return cast("np.ndarray", centre_of_mass_jacobian(segment, linear.q_ref, linear.lengths)[index].copy())


def frequency_response(linear: LinearModel, frequencies_hz: np.ndarray, output: Output | str = Output.HEAD_VERTICAL
                       ) -> np.ndarray:
    """Complex response of ``output`` per unit base displacement at each frequency (paper Eq. 9).

    For ``HEAD_VERTICAL`` this is the seat-to-head (STH) transmissibility: head centre-of-mass vertical
    displacement (equally acceleration) over seat-floor displacement. Angles come in rad/m.

    Args:
        frequencies_hz: shape (n,), Hz.

    Returns:
        Shape (n,) complex.
    """
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    row = output_row(linear, output)
    out = np.empty(f.shape, dtype=complex)
    for i, fi in enumerate(f):
        w = 2 * math.pi * fi
        dynamic = -w * w * linear.mass + 1j * w * linear.damping + linear.stiffness
        forcing = 1j * w * linear.base_damping + linear.base_stiffness
        try:
            out[i] = row @ np.linalg.solve(dynamic, forcing)
        except np.linalg.LinAlgError:  # 0 Hz with a rigid-body mode (no backrest): the static response
            out[i] = row @ np.linalg.lstsq(dynamic, forcing, rcond=None)[0]
    return out


def response_peak(linear: LinearModel, output: Output | str = Output.HEAD_VERTICAL, *,
                  band_hz: tuple[float, float] = (0.5, 20.0)) -> tuple[float, float]:
    """Frequency (Hz) and gain of the largest ``|frequency_response|`` in ``band_hz``.

    A 0.01 Hz grid finds the peak, a bounded scalar search refines it to about 1e-6 Hz.
    """
    from scipy.optimize import minimize_scalar

    low, high = band_hz
    grid = np.arange(low, high + 1e-9, 0.01)
    gain = np.abs(frequency_response(linear, grid, output))
    i = int(np.argmax(gain))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    if hi <= lo:
        return float(grid[i]), float(gain[i])
    result = minimize_scalar(lambda f: -abs(frequency_response(linear, np.array([f]), output)[0]), bounds=(lo, hi),
                             method="bounded", options={"xatol": 1e-6})
    if not result.success or -result.fun < gain[i]:
        return float(grid[i]), float(gain[i])
    return float(result.x), float(-result.fun)
