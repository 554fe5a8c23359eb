"""Hot-path form of the equations of motion: the same physics as :mod:`.equations`, in scalar code.

:mod:`.equations` states the model readably (element gradients as arrays, a generic Cholesky solve);
this module evaluates ``q''`` about three times faster for the integrators by computing each sine and
cosine once, keeping the element gradients as scalars and solving ``A q'' = b`` through the Schur
complement of the (2, 2) translational block, which is ``m I`` for every configuration. The tests check
that both agree to round-off on random states.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from numba import njit

from seated_occupant._jit_cache import cache_kernels
from seated_occupant.occupant import equations as _equations
from seated_occupant.occupant.equations import (
    CONTACT_CLIPPED,
    CONTACT_GAP,
    P_BACKREST_MOVING,
    P_C0,
    P_CONTACT,
    P_G,
    P_J1,
    P_J2,
    P_J3,
    P_K0,
    P_L1,
    P_L2,
    P_L3,
    P_L4,
    P_LH,
    P_LT1,
    P_LT2,
    P_LTH,
    P_LTR,
    P_M1,
    P_M2,
    P_M3,
    P_OFF0,
    P_TH20,
)

if TYPE_CHECKING:
    from seated_occupant.occupant.equations import Float64Array


@njit(inline="always")
def _seat_force(k: float, c: float, delta: float, rate: float, mode: int) -> tuple[float, float]:
    """Tension-positive seat-pan element force and contact flag for the contact law ``mode``."""
    f = k * delta + c * rate
    if mode == CONTACT_CLIPPED:
        return (f, 1.0) if f < 0.0 else (0.0, 0.0)
    if mode == CONTACT_GAP:
        return (f, 1.0) if delta < 0.0 else (0.0, 0.0)
    return f, 1.0


@njit(inline="always")
def fast_accelerations(q: Float64Array, v: Float64Array, zb: float, zbd: float, p: Float64Array, qdd: Float64Array,
                       seat: Float64Array) -> bool:
    """Write q'' (5,) and the seat-pan state ``seat`` (4,) = (force 1, force 2, contact 1, contact 2).

    Forces are tension-positive, N. Returns False when the mass matrix is not positive definite.
    """
    m1, m2, m3, g = p[P_M1], p[P_M2], p[P_M3], p[P_G]
    mt = m1 + m2 + m3
    a1, a2, a3, ltr = 0.5 * p[P_LTH], 0.5 * p[P_LTR], 0.5 * p[P_LH], p[P_LTR]
    h1, h2 = 0.5 * p[P_LT1], 0.5 * p[P_LT2]
    s1, c1 = math.sin(q[2]), math.cos(q[2])
    s2, c2 = math.sin(q[3]), math.cos(q[3])
    s3, c3 = math.sin(q[4]), math.cos(q[4])
    s20, c20 = math.sin(p[P_TH20]), math.cos(p[P_TH20])
    sin32 = s3 * c2 - c3 * s2
    cos32 = c3 * c2 + s3 * s2
    srel = s2 * c20 - c2 * s20  # sin(theta2 - theta20)
    crel = c2 * c20 + s2 * s20
    w1, w2, w3 = v[2], v[3], v[4]
    tm = m2 * a2 + m3 * ltr

    # Right-hand side: centripetal and gravity terms.
    b0 = m1 * a1 * c1 * w1 * w1 + tm * c2 * w2 * w2 + m3 * a3 * c3 * w3 * w3
    b1 = m1 * a1 * s1 * w1 * w1 + tm * s2 * w2 * w2 + m3 * a3 * s3 * w3 * w3 - mt * g
    b2 = -m1 * g * a1 * c1
    b3 = m3 * ltr * a3 * sin32 * w3 * w3 - tm * g * c2
    b4 = -m3 * ltr * a3 * sin32 * w2 * w2 - m3 * g * a3 * c3

    # Seat-pan elements (vertical).
    mode = int(p[P_CONTACT])
    for e in range(2):
        le = p[P_L1] if e == 0 else p[P_L2]
        g2 = h1 * s1 + le * c1
        delta = q[1] - h1 * c1 + le * s1 - zb - p[P_OFF0 + e]
        rate = v[1] + g2 * w1 - zbd
        f, touching = _seat_force(p[P_K0 + e], p[P_C0 + e], delta, rate, mode)
        seat[e] = f
        seat[2 + e] = touching
        b1 -= f
        b2 -= f * g2
    # Backrest elements (normal to the backrest).
    moving = p[P_BACKREST_MOVING]
    for e in range(2, 4):
        le = p[P_L3] if e == 2 else p[P_L4]
        g4 = -le * crel + h2 * srel
        delta = q[0] * s20 - q[1] * c20 - le * srel - h2 * crel + moving * zb * c20 - p[P_OFF0 + e]
        rate = s20 * v[0] - c20 * v[1] + g4 * w2 + moving * c20 * zbd
        f = p[P_K0 + e] * delta + p[P_C0 + e] * rate
        b0 -= f * s20
        b1 += f * c20
        b3 -= f * g4
    # Torsional hip and neck elements.
    f_hip = p[P_K0 + 4] * (q[3] - q[2] - p[P_OFF0 + 4]) + p[P_C0 + 4] * (w2 - w1)
    f_neck = p[P_K0 + 5] * (q[4] - q[3] - p[P_OFF0 + 5]) + p[P_C0 + 5] * (w3 - w2)
    b2 += f_hip
    b3 += -f_hip + f_neck
    b4 -= f_neck

    # A = [[mt I, B], [B^T, D]] with B (2x3) the translation-rotation coupling.
    bx1, bx2, bx3 = -m1 * a1 * s1, -tm * s2, -m3 * a3 * s3
    bz1, bz2, bz3 = m1 * a1 * c1, tm * c2, m3 * a3 * c3
    d11 = p[P_J1] + m1 * a1 * a1
    d22 = p[P_J2] + m2 * a2 * a2 + m3 * ltr * ltr
    d23 = m3 * ltr * a3 * cos32
    d33 = p[P_J3] + m3 * a3 * a3
    inv_mt = 1.0 / mt
    # Schur complement S = D - B^T B / mt (symmetric 3x3) and reduced right-hand side.
    s11 = d11 - (bx1 * bx1 + bz1 * bz1) * inv_mt
    s12 = -(bx1 * bx2 + bz1 * bz2) * inv_mt
    s13 = -(bx1 * bx3 + bz1 * bz3) * inv_mt
    s22 = d22 - (bx2 * bx2 + bz2 * bz2) * inv_mt
    s23 = d23 - (bx2 * bx3 + bz2 * bz3) * inv_mt
    s33 = d33 - (bx3 * bx3 + bz3 * bz3) * inv_mt
    r1 = b2 - (bx1 * b0 + bz1 * b1) * inv_mt
    r2 = b3 - (bx2 * b0 + bz2 * b1) * inv_mt
    r3 = b4 - (bx3 * b0 + bz3 * b1) * inv_mt
    # 3x3 solve by cofactors.
    c11 = s22 * s33 - s23 * s23
    c12 = s13 * s23 - s12 * s33
    c13 = s12 * s23 - s13 * s22
    det = s11 * c11 + s12 * c12 + s13 * c13
    c22 = s11 * s33 - s13 * s13
    c23 = s12 * s13 - s11 * s23
    c33 = s11 * s22 - s12 * s12
    if not (s11 > 0.0 and c33 > 0.0 and det > 0.0):  # leading minors: A positive definite
        return False
    inv_det = 1.0 / det
    al1 = (c11 * r1 + c12 * r2 + c13 * r3) * inv_det
    al2 = (c12 * r1 + c22 * r2 + c23 * r3) * inv_det
    al3 = (c13 * r1 + c23 * r2 + c33 * r3) * inv_det
    qdd[0] = (b0 - bx1 * al1 - bx2 * al2 - bx3 * al3) * inv_mt
    qdd[1] = (b1 - bz1 * al1 - bz2 * al2 - bz3 * al3) * inv_mt
    qdd[2] = al1
    qdd[3] = al2
    qdd[4] = al3
    return True


# The kernels above compile in equations.py's constants: their cache is stamped with both files.
cache_kernels(__file__, globals(), depends_on=(_equations.__file__,))
