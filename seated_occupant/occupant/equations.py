"""Nonlinear equations of motion of the 5-DOF seated-human model, as compiled kernels.

Generalised coordinates ``q = (xh, zh, theta1, theta2, theta3)``: hip-joint fore-aft and vertical position
(m, x forward, z up) and the lower-body, trunk and head angles from the horizontal (rad, about +y, so a
forward-leaning trunk has a smaller theta2). The base input is the seat-floor vertical displacement ``zb``
(m) and velocity ``zbd`` (m/s).

The equations are ``A(q) q'' = b(q, q', zb, zb')`` with

* ``A = sum_i m_i G_i^T G_i + diag(0, 0, J1, J2, J3)``, ``G_i`` the velocity Jacobian of the centre of mass
  of segment i (paper Eq. 1): Appendix A's ``A`` with the printed typo of A15 corrected;
* ``b = -sum_i m_i G_i^T (dG_i/dt q') - dV_gravity/dq - sum_e F_e d(delta_e)/dq``, the Lagrange equations
  of Eqs. (2)-(4): centripetal terms, gravity, and the elements e (seat-pan springs/dampers 1, 2 acting
  vertically; backrest elements 3, 4 acting along the backrest normal; torsional hip and neck elements),
  each with tension-positive force ``F_e = k_e delta_e + c_e delta_e'`` (Appendix A.2 deflections).

``tools/derive_equations.py`` derives the same from the Lagrangian with sympy and the tests compare.

Seat-pan contact is unilateral (``ContactModel``). The kernels take a packed float64 parameter vector made
by :func:`pack_parameters`; its layout is the ``P_*`` index constants below.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np
from numba import njit

from seated_occupant._jit_cache import cache_kernels
from seated_occupant.occupant.parameters import Backrest, ContactModel, OccupantParameters

if TYPE_CHECKING:
    from typing import TypeAlias

    from numpy.typing import NDArray

    #: What every array argument of the kernels is (numba compiles one specialisation per dtype).
    Float64Array: TypeAlias = NDArray[np.float64]

__all__ = [
    "ELEMENT_NAMES",
    "N_DOF",
    "N_ELEMENTS",
    "accelerations",
    "element_state",
    "generalized_forces",
    "mass_matrix",
    "pack_parameters",
]

N_DOF = 5
#: Force elements: seat-pan 1 (rear), 2 (front), backrest 3 (lower), 4 (upper), hip and neck torsion.
ELEMENT_NAMES = ("seat_1", "seat_2", "backrest_3", "backrest_4", "hip", "neck")
N_ELEMENTS = 6

# Packed parameter vector layout.
P_M1, P_M2, P_M3, P_J1, P_J2, P_J3 = 0, 1, 2, 3, 4, 5
P_LTH, P_LTR, P_LH, P_L1, P_L2, P_L3, P_L4, P_LT1, P_LT2 = 6, 7, 8, 9, 10, 11, 12, 13, 14
P_K0 = 15  # k1, k2, k3, k4, kt1, kt2 at P_K0 + e
P_C0 = 21  # c1, c2, c3, c4, ct1, ct2 at P_C0 + e
P_TH10, P_TH20, P_TH30, P_G = 27, 28, 29, 30
P_OFF0 = 31  # free-length offsets of the six elements at P_OFF0 + e
P_CONTACT, P_BACKREST_MOVING = 37, 38
N_PACKED = 39

CONTACT_BILATERAL, CONTACT_CLIPPED, CONTACT_GAP = 0, 1, 2
_CONTACT_CODES = {
    ContactModel.BILATERAL: CONTACT_BILATERAL,
    ContactModel.CLIPPED_FORCE: CONTACT_CLIPPED,
    ContactModel.GAP: CONTACT_GAP,
}


def pack_parameters(params: OccupantParameters, offsets: np.ndarray | None = None) -> np.ndarray:
    """Pack occupant parameters and element free-length offsets into the kernels' float64 vector.

    Args:
        params: the occupant.
        offsets: shape (6,), the constant part subtracted in each element deflection (m for elements 1-4,
            rad for the torsional ones), so that ``delta_e = geometric_e(q, zb) - offsets[e]``. Zero means
            the element is unstressed where its geometric term is zero. See ``equilibrium.free_lengths``.

    Returns:
        Array of shape (N_PACKED,).
    """
    p = np.zeros(N_PACKED)
    p[P_M1:P_J3 + 1] = (params.lower_body_mass, params.trunk_mass, params.head_mass,
                        params.lower_body_inertia, params.trunk_inertia, params.head_inertia)
    p[P_LTH:P_LT2 + 1] = (params.lower_body_length, params.trunk_length, params.head_length,
                          params.seat_spring_1_position, params.seat_spring_2_position,
                          params.backrest_spring_3_position, params.backrest_spring_4_position,
                          params.lower_body_thickness, params.trunk_thickness)
    p[P_K0:P_K0 + 6] = params.element_stiffness
    p[P_C0:P_C0 + 6] = params.element_damping
    p[P_TH10], p[P_TH20], p[P_TH30], p[P_G] = (*params.posture, params.gravity)
    if offsets is not None:
        p[P_OFF0:P_OFF0 + 6] = np.asarray(offsets, dtype=float).reshape(6)
    p[P_CONTACT] = _CONTACT_CODES[params.contact_model]
    p[P_BACKREST_MOVING] = 1.0 if params.backrest is Backrest.MOVING else 0.0
    return p


@njit(inline="always")
def _element_geometry(q: Float64Array, zb: float, p: Float64Array, delta: Float64Array, grad: Float64Array,
                      dzb: Float64Array) -> None:
    """Deflections ``delta`` (6,), gradients ``grad`` (6, 5) d(delta)/dq and ``dzb`` (6,) d(delta)/dzb."""
    th1, th2 = q[2], q[3]
    s1, c1 = math.sin(th1), math.cos(th1)
    s20, c20 = math.sin(p[P_TH20]), math.cos(p[P_TH20])
    half_lt1, half_lt2 = 0.5 * p[P_LT1], 0.5 * p[P_LT2]
    rel = th2 - p[P_TH20]
    srel, crel = math.sin(rel), math.cos(rel)
    moving = p[P_BACKREST_MOVING]
    grad[:, :] = 0.0
    for e in range(2):  # seat-pan elements: vertical deflection of the contact point under the thigh
        le = p[P_L1 + e]
        delta[e] = q[1] - half_lt1 * c1 + le * s1 - zb - p[P_OFF0 + e]
        grad[e, 1] = 1.0
        grad[e, 2] = half_lt1 * s1 + le * c1
        dzb[e] = -1.0
    for e in range(2, 4):  # backrest elements: deflection along the backrest normal (sin th20, -cos th20)
        le = p[P_L3 + e - 2]
        delta[e] = (q[0] * s20 - q[1] * c20 - le * srel - half_lt2 * crel + moving * zb * c20
                    - p[P_OFF0 + e])
        grad[e, 0] = s20
        grad[e, 1] = -c20
        grad[e, 3] = -le * crel + half_lt2 * srel
        dzb[e] = moving * c20
    delta[4] = q[3] - q[2] - p[P_OFF0 + 4]
    grad[4, 2] = -1.0
    grad[4, 3] = 1.0
    dzb[4] = 0.0
    delta[5] = q[4] - q[3] - p[P_OFF0 + 5]
    grad[5, 3] = -1.0
    grad[5, 4] = 1.0
    dzb[5] = 0.0


@njit(inline="always")
def _element_forces(q: Float64Array, v: Float64Array, zb: float, zbd: float, p: Float64Array, delta: Float64Array,
                    grad: Float64Array, dzb: Float64Array, rate: Float64Array, force: Float64Array,
                    contact: Float64Array) -> None:
    """Tension-positive element forces ``force`` (6,), N or N m; ``contact`` (2,) seat-pan contact flags."""
    _element_geometry(q, zb, p, delta, grad, dzb)
    mode = int(p[P_CONTACT])
    for e in range(N_ELEMENTS):
        r = dzb[e] * zbd
        for j in range(N_DOF):
            r += grad[e, j] * v[j]
        rate[e] = r
        f = p[P_K0 + e] * delta[e] + p[P_C0 + e] * r
        if e < 2:
            if mode == CONTACT_CLIPPED:
                # The cushion only pushes: a tension (or zero) total force means the element is released.
                in_contact = f < 0.0
            elif mode == CONTACT_GAP:
                in_contact = delta[e] < 0.0
            else:
                in_contact = True
            contact[e] = 1.0 if in_contact else 0.0
            if not in_contact:
                f = 0.0
        force[e] = f


@njit(inline="always")
def _mass_matrix(q: Float64Array, p: Float64Array, a: Float64Array) -> None:
    """Mass matrix ``a`` (5, 5) at configuration ``q``, kg / kg m / kg m^2."""
    m1, m2, m3 = p[P_M1], p[P_M2], p[P_M3]
    a1, a2, a3, ltr = 0.5 * p[P_LTH], 0.5 * p[P_LTR], 0.5 * p[P_LH], p[P_LTR]
    s1, c1 = math.sin(q[2]), math.cos(q[2])
    s2, c2 = math.sin(q[3]), math.cos(q[3])
    s3, c3 = math.sin(q[4]), math.cos(q[4])
    trunk_moment = m2 * a2 + m3 * ltr
    a[:, :] = 0.0
    a[0, 0] = a[1, 1] = m1 + m2 + m3
    a[0, 2] = -m1 * a1 * s1
    a[0, 3] = -trunk_moment * s2
    a[0, 4] = -m3 * a3 * s3
    a[1, 2] = m1 * a1 * c1
    a[1, 3] = trunk_moment * c2
    a[1, 4] = m3 * a3 * c3
    a[2, 2] = p[P_J1] + m1 * a1 * a1
    a[3, 3] = p[P_J2] + m2 * a2 * a2 + m3 * ltr * ltr
    a[3, 4] = m3 * ltr * a3 * math.cos(q[4] - q[3])
    a[4, 4] = p[P_J3] + m3 * a3 * a3
    for i in range(N_DOF):
        for j in range(i):
            a[i, j] = a[j, i]


@njit(inline="always")
def _generalized_forces(q: Float64Array, v: Float64Array, zb: float, zbd: float, p: Float64Array, b: Float64Array,
                        delta: Float64Array, grad: Float64Array, dzb: Float64Array, rate: Float64Array,
                        force: Float64Array, contact: Float64Array) -> None:
    """Right-hand side ``b`` (5,) of ``A q'' = b``: centripetal, gravity and element forces, N / N m."""
    m1, m2, m3, g = p[P_M1], p[P_M2], p[P_M3], p[P_G]
    a1, a2, a3, ltr = 0.5 * p[P_LTH], 0.5 * p[P_LTR], 0.5 * p[P_LH], p[P_LTR]
    s1, c1 = math.sin(q[2]), math.cos(q[2])
    s2, c2 = math.sin(q[3]), math.cos(q[3])
    s3, c3 = math.sin(q[4]), math.cos(q[4])
    w1s, w2s, w3s = v[2] * v[2], v[3] * v[3], v[4] * v[4]
    trunk_moment = m2 * a2 + m3 * ltr
    sin32 = math.sin(q[4] - q[3])
    b[0] = m1 * a1 * c1 * w1s + trunk_moment * c2 * w2s + m3 * a3 * c3 * w3s
    b[1] = m1 * a1 * s1 * w1s + trunk_moment * s2 * w2s + m3 * a3 * s3 * w3s - (m1 + m2 + m3) * g
    b[2] = -m1 * g * a1 * c1
    b[3] = m3 * ltr * a3 * sin32 * w3s - trunk_moment * g * c2
    b[4] = -m3 * ltr * a3 * sin32 * w2s - m3 * g * a3 * c3
    _element_forces(q, v, zb, zbd, p, delta, grad, dzb, rate, force, contact)
    for e in range(N_ELEMENTS):
        for j in range(N_DOF):
            b[j] -= force[e] * grad[e, j]


@njit(inline="always")
def _solve_spd5(a: Float64Array, b: Float64Array, x: Float64Array) -> bool:
    """Solve the symmetric positive definite 5x5 system ``a x = b`` by Cholesky; ``a`` is overwritten.

    Returns False if ``a`` is not positive definite (a diverged configuration).
    """
    n = N_DOF
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            return False
        d = math.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= a[i, k] * x[k]
        x[i] = s / a[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= a[k, i] * x[k]
        x[i] = s / a[i, i]
    return True


@njit(inline="always")
def _accelerations(q: Float64Array, v: Float64Array, zb: float, zbd: float, p: Float64Array, qdd: Float64Array,
                   work5x5: Float64Array, b: Float64Array, delta: Float64Array, grad: Float64Array, dzb: Float64Array,
                   rate: Float64Array, force: Float64Array, contact: Float64Array) -> bool:
    """Generalised accelerations ``qdd`` (5,); returns False if the mass matrix is singular."""
    _mass_matrix(q, p, work5x5)
    _generalized_forces(q, v, zb, zbd, p, b, delta, grad, dzb, rate, force, contact)
    return _solve_spd5(work5x5, b, qdd)


def _read_only(packed: np.ndarray) -> np.ndarray:
    """``packed`` as a read-only array: numba compiles a kernel once per writable flag of its arguments, and
    a model's vector is read-only (``OccupantModel``), so the kernels see one flag whoever calls them."""
    if not packed.flags.writeable:
        return packed
    view = packed.view()
    view.flags.writeable = False
    return cast("np.ndarray", view)


def _scratch() -> tuple[np.ndarray, ...]:
    return (np.empty(N_ELEMENTS), np.empty((N_ELEMENTS, N_DOF)), np.empty(N_ELEMENTS), np.empty(N_ELEMENTS),
            np.empty(N_ELEMENTS), np.empty(2))


def mass_matrix(q: np.ndarray, packed: np.ndarray) -> np.ndarray:
    """Mass matrix A(q), shape (5, 5), SI units, of configuration ``q`` (5,)."""
    a = np.empty((N_DOF, N_DOF))
    _mass_matrix(np.asarray(q, dtype=float), _read_only(packed), a)
    return a


def generalized_forces(q: np.ndarray, v: np.ndarray, zb: float, zbd: float, packed: np.ndarray) -> np.ndarray:
    """Right-hand side b(q, q', zb, zb') of ``A(q) q'' = b``, shape (5,), N and N m."""
    b = np.empty(N_DOF)
    _generalized_forces(np.asarray(q, dtype=float), np.asarray(v, dtype=float), float(zb), float(zbd),
                        _read_only(packed), b, *_scratch())
    return b


def accelerations(q: np.ndarray, v: np.ndarray, zb: float, zbd: float, packed: np.ndarray) -> np.ndarray:
    """Generalised accelerations q'' (5,), m/s^2 and rad/s^2."""
    qdd = np.empty(N_DOF)
    ok = _accelerations(np.asarray(q, dtype=float), np.asarray(v, dtype=float), float(zb), float(zbd),
                        _read_only(packed), qdd, np.empty((N_DOF, N_DOF)), np.empty(N_DOF), *_scratch())
    if not ok:
        from seated_occupant.errors import DivergenceError

        msg = f"occupant configuration q={np.asarray(q).tolist()!r}: the mass matrix is not positive definite"
        raise DivergenceError(msg)
    return qdd


def element_state(q: np.ndarray, v: np.ndarray, zb: float, zbd: float, packed: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Element deflections (6,), gradients (6, 5), d/dzb (6,), rates (6,), forces (6,), seat contact (2,).

    Forces are tension-positive (a compressed seat cushion has a negative force), N or N m; units of
    deflections and rates are m and m/s (elements 1-4) or rad and rad/s (hip, neck).
    """
    delta, grad, dzb, rate, force, contact = _scratch()
    _element_forces(np.asarray(q, dtype=float), np.asarray(v, dtype=float), float(zb), float(zbd), _read_only(packed),
                    delta, grad, dzb, rate, force, contact)
    return delta, grad, dzb, rate, force, contact.astype(bool)


# The kernels above compile in no other module of the package: their cache is stamped with this file.
cache_kernels(__file__, globals())
