"""Free lengths of the elements and the static equilibrium under gravity.

The paper gives neither the springs' free lengths nor the backrest attachment points, and the split of the
weight between the two seat-pan springs is statically indeterminate (docs/model.md section 2). Both are fixed
by :class:`~seated_occupant.occupant.parameters.SeatPreload`:

* ``EQUAL_COMPRESSION`` (a): the paper posture is the static equilibrium, both seat-pan springs equally
  compressed; the backrest then carries a pure couple, and the torsional springs the remaining torques.
  The free lengths follow from one 5x5 linear solve. Without a backrest (k3 = k4 = 0, ISO 5982's
  condition) nothing is left indeterminate: the seat-pan springs share the weight as the moments about
  the hip demand (a 4x4 solve), and the posture is refused if that needs a spring to pull.
* ``UNSTRESSED_AT_POSTURE`` (b): every element is unstressed at the paper posture; the body then settles
  under gravity to the equilibrium found by a nonlinear solve (seat-pan contact may open).

Coordinates as in :mod:`seated_occupant.occupant.equations`; the seat floor is at ``zb = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

from seated_occupant.errors import ParameterError, SolverError
from seated_occupant.occupant.equations import (
    ELEMENT_NAMES,
    N_DOF,
    P_C0,
    P_K0,
    element_state,
    generalized_forces,
    pack_parameters,
)
from seated_occupant.occupant.parameters import ELEMENT_STIFFNESS_FIELDS, OccupantParameters, SeatPreload

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["StaticEquilibrium", "free_lengths", "paper_posture", "solve_equilibrium"]

#: Residual generalised force below which a configuration counts as static equilibrium, N or N m.
EQUILIBRIUM_TOLERANCE = 1e-8
#: An equilibrium farther than this from the paper posture (m, rad), or a seat compression beyond
#: MAX_SEAT_COMPRESSION_M, is not a seated person: most likely a stiffness given in kN/m instead of N/m.
MAX_POSTURE_SHIFT_M, MAX_POSTURE_SHIFT_RAD, MAX_SEAT_COMPRESSION_M = 0.15, 0.5, 0.1


def paper_posture(params: OccupantParameters) -> np.ndarray:
    """Configuration q (5,) with the hip at the origin and the posture angles of ``params``."""
    return np.array([0.0, 0.0, *params.posture])


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static equilibrium under gravity with the seat floor at rest at ``zb = 0``.

    Attributes:
        q: configuration (5,), m and rad.
        offsets: element free-length offsets (6,) used by the equations (m; rad for hip and neck).
        deflections: element deflections at rest (6,), m (negative: compressed) or rad.
        element_forces: tension-positive element forces at rest (6,), N (seat, backrest) and N m (hip, neck).
        seat_contact: whether seat-pan elements 1 and 2 touch the cushion (2,).
        residual: largest remaining generalised force, N or N m.
    """

    q: np.ndarray
    offsets: np.ndarray
    deflections: np.ndarray
    element_forces: np.ndarray
    seat_contact: np.ndarray
    residual: float

    @property
    def seat_compression_m(self) -> np.ndarray:
        """Compression of seat-pan elements 1 and 2 (2,), m; negative means a gap."""
        return -self.deflections[:2]

    def report(self) -> str:
        """A short human-readable summary (mm, N, N m, deg)."""
        comp = self.seat_compression_m * 1e3
        f = self.element_forces
        angles = np.degrees(self.q[2:])
        lines = [
            f"hip position: x {self.q[0] * 1e3:+.3f} mm, z {self.q[1] * 1e3:+.3f} mm",
            f"segment angles: lower body {angles[0]:.3f} deg, trunk {angles[1]:.3f} deg, head {angles[2]:.3f} deg",
            f"seat-pan compression: element 1 {comp[0]:.3f} mm, element 2 {comp[1]:.3f} mm "
            f"(contact {'yes' if self.seat_contact[0] else 'no'}/{'yes' if self.seat_contact[1] else 'no'})",
            f"seat-pan forces (compression positive): {-f[0]:.1f} N, {-f[1]:.1f} N (sum {-(f[0] + f[1]):.1f} N)",
            f"backrest forces (compression positive): {-f[2]:.1f} N, {-f[3]:.1f} N",
            f"joint torques: hip {f[4]:.2f} N m, neck {f[5]:.2f} N m",
        ]
        return "\n".join(lines)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary in SI units."""
        return {
            "q": self.q.tolist(),
            "seat_compression_m": self.seat_compression_m.tolist(),
            "seat_contact": [bool(c) for c in self.seat_contact],
            "element_forces": dict(zip(ELEMENT_NAMES, self.element_forces.tolist(), strict=True)),
            "residual": self.residual,
        }


def _geometric_deflections(params: OccupantParameters, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Geometric part of each deflection (offsets zero) and the gradients, at ``q``, zb = 0."""
    packed = pack_parameters(params)
    delta, grad, _, _, _, _ = element_state(q, np.zeros(N_DOF), 0.0, 0.0, packed)
    return delta, grad


def free_lengths(params: OccupantParameters) -> np.ndarray:
    """Element offsets (6,) of the chosen :class:`SeatPreload`, so that ``delta = geometric - offset``."""
    q0 = paper_posture(params)
    geometric, grad = _geometric_deflections(params, q0)
    if params.seat_preload is SeatPreload.UNSTRESSED_AT_POSTURE:
        return cast("np.ndarray", geometric.copy())
    stiffness = np.array(params.element_stiffness)
    gravity_force = generalized_forces(q0, np.zeros(N_DOF), 0.0, 0.0, _gravity_only(params))
    if stiffness[2] == 0.0 and stiffness[3] == 0.0:
        return cast("np.ndarray", geometric - _split_without_backrest(params, stiffness, grad, gravity_force))
    # Unknowns: common seat deflection, backrest 3, backrest 4, hip, neck deflections.
    columns = np.column_stack([
        stiffness[0] * grad[0] + stiffness[1] * grad[1],
        stiffness[2] * grad[2], stiffness[3] * grad[3], stiffness[4] * grad[4], stiffness[5] * grad[5],
    ])
    # Static balance: gravity_force - columns @ unknowns = 0.
    try:
        unknowns = np.linalg.solve(columns, gravity_force)
    except np.linalg.LinAlgError:
        msg = (f"occupant {params.name!r}: the posture cannot be a static equilibrium with equal seat compression "
               "(backrest or torsional stiffness zero); use seat_preload 'unstressed_at_posture'")
        raise ParameterError(msg, parameters=("seat_preload",)) from None
    if not unknowns[0] < 0.0:
        msg = (f"occupant {params.name!r}: equal-compression preload gives seat deflection {unknowns[0]:g} m (not "
               f"compressed; gravity {params.gravity:g} m/s^2), expected the seat compressed under the occupant's "
               "weight; use seat_preload 'unstressed_at_posture' for a weightless occupant")
        raise ParameterError(msg, parameters=("gravity", "seat_preload"))
    wanted = np.array([unknowns[0], unknowns[0], *unknowns[1:]])
    return cast("np.ndarray", geometric - wanted)


def _split_without_backrest(params: OccupantParameters, stiffness: np.ndarray, grad: np.ndarray,
                            gravity_force: np.ndarray) -> np.ndarray:
    """Deflections (6,) at the posture without a backrest: seat 1, seat 2, hip and neck from the vertical and
    the three moment balances (the fore-aft one holds by itself: no remaining element pulls fore-aft)."""
    columns = np.column_stack([stiffness[e] * grad[e] for e in (0, 1, 4, 5)])
    try:
        seat_1, seat_2, hip, neck = np.linalg.solve(columns[1:], gravity_force[1:])
    except np.linalg.LinAlgError:
        msg = (f"occupant {params.name!r}: without a backrest the posture cannot be a static equilibrium (seat or "
               "torsional stiffness zero)")
        raise ParameterError(msg, parameters=("seat_preload",)) from None
    if not (seat_1 < 0.0 and seat_2 < 0.0):
        msg = (f"occupant {params.name!r}: without a backrest the weight acts outside the seat-pan elements "
               f"(deflections {seat_1 * 1e3:.2f} mm and {seat_2 * 1e3:.2f} mm; one would pull), so the posture "
               "tips over; move seat_spring_1_position towards the hip or lean the trunk forward")
        raise ParameterError(msg, parameters=("seat_spring_1_position", "backrest_angle"))
    return np.array([seat_1, seat_2, 0.0, 0.0, hip, neck])


def _gravity_only(params: OccupantParameters) -> np.ndarray:
    """Packed vector with every element removed (zero stiffness and damping), leaving inertia and gravity."""
    packed = pack_parameters(params)
    packed[P_K0:P_K0 + 6] = 0.0
    packed[P_C0:P_C0 + 6] = 0.0
    return packed


def solve_equilibrium(params: OccupantParameters, offsets: np.ndarray | None = None) -> StaticEquilibrium:
    """Static equilibrium of ``params`` with the given (default: :func:`free_lengths`) offsets.

    Raises:
        SolverError: the nonlinear solve does not reach a residual below ``EQUILIBRIUM_TOLERANCE``.
    """
    if offsets is None:
        offsets = free_lengths(params)
    packed = pack_parameters(params, offsets)
    zero = np.zeros(N_DOF)
    q0 = paper_posture(params)

    def residual(q: np.ndarray) -> np.ndarray:
        return generalized_forces(q, zero, 0.0, 0.0, packed)

    q = q0.copy()
    if np.max(np.abs(residual(q))) > EQUILIBRIUM_TOLERANCE:
        q = _newton(residual, q0, params)
    res = float(np.max(np.abs(residual(q))))
    if not res <= EQUILIBRIUM_TOLERANCE * max(1.0, params.total_mass * params.gravity):
        msg = f"occupant {params.name!r}: static equilibrium not found (residual {res:.3g} N after Newton iterations)"
        raise SolverError(msg)
    delta, _, _, _, force, contact = element_state(q, zero, 0.0, 0.0, packed)
    shift = q - q0
    compression = float(np.max(-delta[:2]))
    if (np.max(np.abs(shift[:2])) > MAX_POSTURE_SHIFT_M or np.max(np.abs(shift[2:])) > MAX_POSTURE_SHIFT_RAD
            or compression > MAX_SEAT_COMPRESSION_M):
        msg = (
            f"occupant {params.name!r}: implausible static equilibrium (seat compression {compression * 1e3:.1f} mm, "
            f"hip moved {shift[0] * 1e3:.1f} mm fore-aft and {shift[1] * 1e3:.1f} mm vertically, angles by "
            f"{np.degrees(shift[2:]).round(1).tolist()} deg); check the stiffness values and their units (N/m)"
        )
        raise ParameterError(msg, parameters=ELEMENT_STIFFNESS_FIELDS)
    return StaticEquilibrium(q=q, offsets=np.asarray(offsets, dtype=float).copy(), deflections=delta,
                             element_forces=force, seat_contact=contact, residual=res)


def _newton(
    residual: Callable[[np.ndarray], np.ndarray],
    q_start: np.ndarray,
    params: OccupantParameters,
    *,
    max_iter: int = 100,
) -> np.ndarray:
    """Damped Newton on the piecewise-smooth static residual, with a finite-difference Jacobian."""
    q = q_start.copy()
    scale = np.array([1e-6, 1e-6, 1e-6, 1e-6, 1e-6])
    r = residual(q)
    for _ in range(max_iter):
        jac = np.empty((N_DOF, N_DOF))
        for j in range(N_DOF):
            dq = np.zeros(N_DOF)
            dq[j] = scale[j]
            jac[:, j] = (residual(q + dq) - residual(q - dq)) / (2 * scale[j])
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            break
        norm0 = np.linalg.norm(r)
        t = 1.0
        while t > 1e-4:
            trial = q + t * step
            r_trial = residual(trial)
            if np.linalg.norm(r_trial) < norm0:
                break
            t *= 0.5
        q, r = trial, r_trial
        if np.max(np.abs(r)) <= EQUILIBRIUM_TOLERANCE * 1e-3 or not math.isfinite(float(np.linalg.norm(r))):
            break
    if not np.all(np.isfinite(q)):
        msg = f"occupant {params.name!r}: static equilibrium solve diverged"
        raise SolverError(msg)
    return cast("np.ndarray", q)
