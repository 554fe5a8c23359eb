#!/usr/bin/env python3
"""Independent symbolic derivation of the 5-DOF seated-human equations of motion (Bae & Kang 2018).

A developer tool: it derives ``A(q) q'' = b(q, q', zb, zb')`` from the Lagrangian with sympy, without the
package's equation code, so that the tests (``test/occupant/test_derivation.py``) can compare the
package's hand-written numeric equations against it.

The derivation follows the paper, Section 2.2 and Appendix A:

* centre-of-mass positions, Eq. (1); kinetic energy T, Eq. (2);
* potential V = gravity + 1/2 sum k_e delta_e^2, Eq. (3); Rayleigh dissipation D = 1/2 sum c_e delta_e'^2,
  Eq. (4), with the deflections delta_e of Appendix A.2 (free-length offsets ``delta_e0`` and backrest
  attachment points ``xs3, zs3, xs4, zs4`` as symbols, the base displacement ``zb(t)`` a function of time);
* with a *moving* backrest the attachment points move vertically with the floor: ``zs_e -> zs_e + zb(t)``;
* Lagrange's equations ``d/dt dT/dq' - dT/dq + dV/dq + dD/dq' = 0``; ``A`` is the coefficient matrix of
  ``q''`` and ``b`` everything else, moved to the right-hand side. All elements are linear (bilateral).

Run as a script it prints A and b readably, then compares them with the paper's printed Appendix A and
the linearisation at the paper posture with the printed Appendix B, and lists every printed entry that
the derivation does not confirm (the misprints of docs/model.md section 1).

For the numeric callables, the per-element constant of each deflection is one offset (the package's
convention, ``delta_e = geometric_e(q, zb) - offset_e``): ``offset_e = delta_e0`` for the seat and torsional
elements and ``offset_e = delta_e0 + xs_e sin(theta20) - zs_e cos(theta20)`` for the backrest elements.

Usage::

    PYTHONPATH=. .venv/bin/python tools/derive_equations.py [--moving-backrest]
"""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

__all__ = [
    "PARAMETER_NAMES",
    "derive",
    "lambdified_equations",
    "linearised_matrices",
    "main",
    "parameter_values",
]

# ---------------------------------------------------------------------------------------------------------
# Symbols.
t = sp.Symbol("t", real=True)
m1, m2, m3, J1, J2, J3 = sp.symbols("m1 m2 m3 J1 J2 J3", positive=True)
Lth, Ltr, Lh, L1, L2, L3, L4, Lt1, Lt2 = sp.symbols("L_th L_tr L_h L1 L2 L3 L4 L_t1 L_t2", positive=True)
k1, k2, k3, k4, kt1, kt2 = sp.symbols("k1 k2 k3 k4 k_t1 k_t2", nonnegative=True)
c1, c2, c3, c4, ct1, ct2 = sp.symbols("c1 c2 c3 c4 c_t1 c_t2", nonnegative=True)
th10, th20, th30 = sp.symbols("theta10 theta20 theta30", real=True)
g = sp.Symbol("g", nonnegative=True)
d10, d20, d30, d40, dt10, dt20 = sp.symbols("delta10 delta20 delta30 delta40 delta_t10 delta_t20", real=True)
xs3, zs3, xs4, zs4 = sp.symbols("x_s3 z_s3 x_s4 z_s4", real=True)

#: Numeric state symbols that replace the functions of time after differentiation.
Q_SYM = sp.symbols("x_h z_h theta1 theta2 theta3", real=True)
V_SYM = sp.symbols("xd_h zd_h thetad1 thetad2 thetad3", real=True)
A_SYM = sp.symbols("xdd_h zdd_h thetadd1 thetadd2 thetadd3", real=True)
ZB, ZBD, ZBDD = sp.symbols("z_b zd_b zdd_b", real=True)

#: Parameter symbols in the order of the numeric parameter vector, with the OccupantParameters field names.
PARAMETER_NAMES: tuple[tuple[sp.Symbol, str], ...] = (
    (m1, "lower_body_mass"), (m2, "trunk_mass"), (m3, "head_mass"),
    (J1, "lower_body_inertia"), (J2, "trunk_inertia"), (J3, "head_inertia"),
    (Lth, "lower_body_length"), (Ltr, "trunk_length"), (Lh, "head_length"),
    (L1, "seat_spring_1_position"), (L2, "seat_spring_2_position"),
    (L3, "backrest_spring_3_position"), (L4, "backrest_spring_4_position"),
    (Lt1, "lower_body_thickness"), (Lt2, "trunk_thickness"),
    (k1, "seat_spring_1_stiffness"), (k2, "seat_spring_2_stiffness"),
    (k3, "backrest_spring_3_stiffness"), (k4, "backrest_spring_4_stiffness"),
    (kt1, "hip_torsional_stiffness"), (kt2, "neck_torsional_stiffness"),
    (c1, "seat_damper_1"), (c2, "seat_damper_2"), (c3, "backrest_damper_3"), (c4, "backrest_damper_4"),
    (ct1, "hip_torsional_damper"), (ct2, "neck_torsional_damper"),
    (th10, "seat_pan_angle"), (th20, "backrest_angle"), (th30, "head_angle"),
    (g, "gravity"),
)
PARAM_SYMBOLS = tuple(s for s, _ in PARAMETER_NAMES)
OFFSET_SYMBOLS = (d10, d20, d30, d40, dt10, dt20)
ELEMENT_LABELS = ("1 (seat, rear)", "2 (seat, front)", "3 (backrest, lower)", "4 (backrest, upper)",
                  "t1 (hip torsion)", "t2 (neck torsion)")
STIFFNESS = (k1, k2, k3, k4, kt1, kt2)
DAMPING = (c1, c2, c3, c4, ct1, ct2)


# ---------------------------------------------------------------------------------------------------------
# Derivation.
class Derivation:
    """Result of :func:`derive`: A, b and the pieces, in the numeric state symbols."""

    def __init__(self, moving_backrest: bool) -> None:
        self.moving_backrest = moving_backrest
        q_t = [sp.Function(name)(t) for name in ("x_h", "z_h", "theta_1", "theta_2", "theta_3")]
        zb_t = sp.Function("z_b")(t)
        xh, zh, th1, th2, th3 = q_t

        # Eq. (1): centres of mass.
        x = (xh + Lth / 2 * sp.cos(th1),
             xh + Ltr / 2 * sp.cos(th2),
             xh + Ltr * sp.cos(th2) + Lh / 2 * sp.cos(th3))
        z = (zh + Lth / 2 * sp.sin(th1),
             zh + Ltr / 2 * sp.sin(th2),
             zh + Ltr * sp.sin(th2) + Lh / 2 * sp.sin(th3))
        masses, inertias, angles = (m1, m2, m3), (J1, J2, J3), (th1, th2, th3)

        # Eq. (2): kinetic energy.
        T = sum(m * (xi.diff(t) ** 2 + zi.diff(t) ** 2) / 2 for m, xi, zi in zip(masses, x, z, strict=True))
        T += sum(J * th.diff(t) ** 2 / 2 for J, th in zip(inertias, angles, strict=True))

        # Appendix A.2: deflections. A moving backrest carries its attachment points up with the floor.
        lift = zb_t if moving_backrest else sp.Integer(0)
        zs3_t, zs4_t = zs3 + lift, zs4 + lift
        delta = (
            zh - Lt1 / 2 * sp.cos(th1) + L1 * sp.sin(th1) - zb_t - d10,
            zh - Lt1 / 2 * sp.cos(th1) + L2 * sp.sin(th1) - zb_t - d20,
            (xh * sp.sin(th20) - zh * sp.cos(th20) - L3 * sp.sin(th2 - th20) - Lt2 / 2 * sp.cos(th2 - th20)
             - xs3 * sp.sin(th20) + zs3_t * sp.cos(th20) - d30),
            (xh * sp.sin(th20) - zh * sp.cos(th20) - L4 * sp.sin(th2 - th20) - Lt2 / 2 * sp.cos(th2 - th20)
             - xs4 * sp.sin(th20) + zs4_t * sp.cos(th20) - d40),
            th2 - th1 - dt10,
            th3 - th2 - dt20,
        )
        # Eq. (3): potential (gravity: heights of the centres of mass) and Eq. (4): Rayleigh dissipation.
        V = sum(m * g * zi for m, zi in zip(masses, z, strict=True))
        V += sum(k * d ** 2 for k, d in zip(STIFFNESS, delta, strict=True)) / 2
        D = sum(c * d.diff(t) ** 2 for c, d in zip(DAMPING, delta, strict=True)) / 2

        # Functions of time -> plain symbols (q, q', zb, zb'), on the energies. The time derivatives in T
        # and D (of the positions, the deflections and zb(t)) were taken above by sympy on the functions.
        to_sym_map = {zb_t.diff(t): ZBD, **{qi.diff(t): vi for qi, vi in zip(q_t, V_SYM, strict=True)}}
        to_sym_map2 = {zb_t: ZB, **dict(zip(q_t, Q_SYM, strict=True))}
        to_sym = lambda e: sp.expand(e).xreplace(to_sym_map).xreplace(to_sym_map2)  # noqa: E731
        T_s, V_s, D_s = to_sym(T), to_sym(V), to_sym(D)
        for e in (T_s, V_s, D_s):
            assert not e.atoms(AppliedUndef, sp.Derivative), "a function of time was not replaced"

        # Lagrange's equations d/dt dT/dq' - dT/dq + dV/dq + dD/dq' = 0. The total time derivative of
        # dT/dq'_j(q, q') is sum_k (d/dq_k) q'_k + (d/dq'_k) q''_k (T does not depend on zb).
        eom = []
        for qj, vj in zip(Q_SYM, V_SYM, strict=True):
            p_j = T_s.diff(vj)
            dp_dt = sum(p_j.diff(qk) * vk + p_j.diff(vk) * ak for qk, vk, ak in zip(Q_SYM, V_SYM, A_SYM, strict=True))
            eom.append(sp.expand(dp_dt - T_s.diff(qj) + V_s.diff(qj) + D_s.diff(vj)))
        eom_s = sp.Matrix(eom)

        self.eom = eom_s
        self.A = eom_s.jacobian(sp.Matrix(A_SYM)).applyfunc(lambda e: sp.factor_terms(sp.trigsimp(e)))
        self.b = (-eom_s.subs(dict.fromkeys(A_SYM, 0))).applyfunc(sp.expand)
        assert all(e.diff(a) == 0 for e in self.A for a in A_SYM), "A must not contain q''"
        self.delta = tuple(to_sym(d) for d in delta)
        self.delta_rate = tuple(to_sym(d.diff(t)) for d in delta)
        self.T, self.V, self.D = T_s, V_s, D_s


@functools.cache
def derive(moving_backrest: bool) -> Derivation:
    """Derive A(q) and b(q, q', zb, zb') (cached)."""
    return Derivation(bool(moving_backrest))


def _lumped(expr: sp.Expr) -> sp.Expr:
    """Put one offset per element (attachment points folded into delta30, delta40), as the package does."""
    return expr.subs({xs3: 0, zs3: 0, xs4: 0, zs4: 0})


# ---------------------------------------------------------------------------------------------------------
# Numeric callables.
def parameter_values(params: Any, **overrides: float) -> np.ndarray:
    """Numeric parameter vector in :data:`PARAMETER_NAMES` order.

    Args:
        params: an ``OccupantParameters`` (read by attribute) or a mapping keyed by the same field names.
        overrides: field names with values replacing those of ``params`` (e.g. ``seat_spring_1_stiffness=0``,
            which ``OccupantParameters`` itself would reject).
    """
    get = params.__getitem__ if isinstance(params, Mapping) else functools.partial(getattr, params)
    values = []
    for _, name in PARAMETER_NAMES:
        values.append(float(overrides.pop(name)) if name in overrides else float(get(name)))
    if overrides:
        raise KeyError(f"unknown parameter override(s): {sorted(overrides)}")
    return np.array(values)


@functools.cache
def lambdified_equations(moving_backrest: bool) -> tuple[Callable[..., np.ndarray], Callable[..., np.ndarray]]:
    """Numeric (numpy) callables of the symbolic equations, for a fixed or moving backrest.

    Returns:
        ``A(q, params) -> (5, 5)`` and ``b(q, v, zb, zbd, params, offsets) -> (5,)``. ``params`` is an
        ``OccupantParameters``, a mapping of its field names, or a vector from :func:`parameter_values`;
        ``offsets`` (6,) are the per-element constants of the deflections (package convention).
    """
    der = derive(moving_backrest)
    args_a = (*Q_SYM, *PARAM_SYMBOLS)
    args_b = (*Q_SYM, *V_SYM, ZB, ZBD, *PARAM_SYMBOLS, *OFFSET_SYMBOLS)
    fa = sp.lambdify(args_a, _lumped(der.A), modules="numpy", cse=True)
    fb = sp.lambdify(args_b, _lumped(der.b), modules="numpy", cse=True)

    def as_vector(params: Any) -> np.ndarray:
        if isinstance(params, np.ndarray):
            return np.asarray(params, dtype=float)
        return parameter_values(params)

    def A(q: np.ndarray, params: Any) -> np.ndarray:
        return np.array(fa(*np.asarray(q, dtype=float), *as_vector(params)), dtype=float).reshape(5, 5)

    def b(q: np.ndarray, v: np.ndarray, zb: float, zbd: float, params: Any, offsets: np.ndarray) -> np.ndarray:
        out = fb(*np.asarray(q, dtype=float), *np.asarray(v, dtype=float), float(zb), float(zbd),
                 *as_vector(params), *np.asarray(offsets, dtype=float).reshape(6))
        return np.array(out, dtype=float).reshape(5)

    return A, b


# ---------------------------------------------------------------------------------------------------------
# Linearisation at the paper posture (Appendix B).
@functools.cache
def linearised_matrices(moving_backrest: bool) -> dict[str, sp.Matrix]:
    """M, C, K, Cb, Kb of ``M x'' + C x' + K x = Cb zb' + Kb zb`` at the paper posture, springs unstressed.

    The springs are unstressed there (the paper: "nonstretched ... at the initial configuration"), so the
    offsets are the geometric deflections at ``q0 = (0, 0, theta10, theta20, theta30)``, ``zb = 0``.
    """
    der = derive(moving_backrest)
    q0 = dict(zip(Q_SYM, (0, 0, th10, th20, th30), strict=True))
    at_rest = {**q0, **dict.fromkeys(V_SYM, 0), ZB: 0, ZBD: 0}
    # delta_e = geometric_e - offset_e: the offset that makes delta_e(q0, zb=0) zero.
    unstressed = {off: (d + off).subs({**q0, ZB: 0}) for off, d in zip(OFFSET_SYMBOLS, der.delta, strict=True)}
    b = der.b.subs(unstressed)
    simp = lambda m: m.subs(at_rest).applyfunc(sp.expand)  # noqa: E731
    return {
        "M": der.A.subs(q0),
        "C": simp(-b.jacobian(sp.Matrix(V_SYM))),
        "K": simp(-b.jacobian(sp.Matrix(Q_SYM))),
        "Cb": simp(b.diff(ZBD)),
        "Kb": simp(b.diff(ZB)),
    }


# ---------------------------------------------------------------------------------------------------------
# The paper's printed appendices, transcribed as printed (typos included), for the comparison.
def _printed_appendix_a(der: Derivation) -> tuple[dict[tuple[int, int], sp.Expr], dict[int, sp.Expr]]:
    xh, zh, th1, th2, th3 = Q_SYM
    w1, w2, w3 = V_SYM[2:]
    dd3 = A_SYM[4]
    mt = m1 + m2 + m3
    A = {
        (0, 0): mt, (0, 2): -m1 * Lth * sp.sin(th1) / 2, (0, 3): -Ltr * (m2 + 2 * m3) * sp.sin(th2) / 2,
        (0, 4): -m3 * Lh * dd3 * sp.sin(th3) / 2,  # printed with a theta3'' factor
        (1, 1): mt, (1, 2): m1 * Lth * sp.cos(th1) / 2, (1, 3): Ltr * (m2 + 2 * m3) * sp.cos(th2) / 2,
        (1, 4): m3 * Lh * sp.cos(th3) / 2, (2, 2): J1 + m1 * Lth ** 2 / 4,
        (3, 3): J2 + m2 * Ltr ** 2 / 4 + m3 * Ltr ** 2, (3, 4): m3 * Ltr * Lh * sp.cos(th3 - th2) / 2,
        (4, 4): J3 + m3 * Lh ** 2 / 4,
    }
    d, dd = der.delta, der.delta_rate
    B = {
        0: (m1 * Lth * w1 ** 2 * sp.cos(th1) / 2 + Ltr * (m2 + 2 * m3) * w2 ** 2 * sp.cos(th2) / 2
            + m3 * Lh * w3 ** 2 * sp.cos(th3) / 2 - (c3 * dd[2] + c4 * dd[3] + k3 * d[2] + k4 * d[3]) * sp.sin(th20)),
        1: (m1 * Lth * w1 ** 2 * sp.sin(th1) / 2 + Ltr * (m2 + 2 * m3) * w2 ** 2 * sp.sin(th2) / 2
            + m3 * Lh * w3 ** 2 * sp.sin(th3) / 2 - c1 * dd[0] - c2 * dd[1] - k1 * d[0] - k2 * d[1]
            + (c3 * dd[2] + c4 * dd[3] + k3 * d[2] + k4 * d[3]) * sp.cos(th20) - mt * g),
        2: (-(c1 * dd[0] + k1 * d[0]) * (Lt1 * sp.sin(th1) / 2 + L1 * sp.cos(th1))
            - (c2 * dd[1] + k2 * d[1]) * (Lt1 * sp.sin(th1) / 2 + L2 * sp.cos(th1))
            + ct1 * dd[4] + kt1 * d[4] - m1 * g * Lth * sp.cos(th1) / 2),
        3: (m3 * Ltr * Lh * w3 ** 2 * sp.sin(th3 - th2) / 2
            - (c3 * dd[2] + k3 * d[2]) * (Lt2 * sp.sin(th2 - th20) / 2 - L3 * sp.cos(th2 - th20))
            - (c4 * dd[3] + k4 * d[3]) * (Lt2 * sp.sin(th2 - th20) / 2 - L4 * sp.cos(th2 - th20))
            - ct1 * dd[4] + ct2 * dd[5] - kt1 * d[4] + kt2 * d[5]
            - (m2 + m3) * g * Ltr * sp.cos(th2) / 2),  # printed (m2 + m3)
        4: (-m3 * Ltr * Lh * w2 ** 2 * sp.sin(th3 - th2) / 2 - ct2 * dd[5] - kt2 * d[5]
            - m3 * g * Lh * sp.cos(th3) / 2),
    }
    return A, B


def _printed_appendix_b() -> dict[str, dict[tuple[int, ...], sp.Expr]]:
    s10, c10, s20, c20, s30, c30 = (sp.sin(th10), sp.cos(th10), sp.sin(th20), sp.cos(th20),
                                    sp.sin(th30), sp.cos(th30))
    mt = m1 + m2 + m3
    M = {(0, 0): mt, (0, 2): -m1 * Lth * s10 / 2, (0, 3): -(m2 + 2 * m3) * Ltr * s20 / 2,
         (0, 4): -m3 * Lh * s30 / 2, (1, 1): mt, (1, 2): m1 * Lth * c10 / 2, (1, 3): (m2 + 2 * m3) * Ltr * c20 / 2,
         (1, 4): m3 * Lh * c30 / 2, (2, 2): J1 + m1 * Lth ** 2 / 4, (3, 3): J2 + m2 * Ltr ** 2 / 4 + m3 * Ltr ** 2,
         (3, 4): m3 * Lh * Ltr * sp.cos(th20 - th30) / 2, (4, 4): J3 + m3 * Lh ** 2 / 4}

    def elastic(e1, e2, e3, e4, et1, et2, gravity: bool) -> dict[tuple[int, int], sp.Expr]:
        grav33 = -2 * m1 * g * Lth * s10 if gravity else 0
        out = {(0, 0): (e3 + e4) * s20 ** 2, (0, 1): -(e3 + e4) * s20 * c20,
               (0, 3): -(e3 * L3 + e4 * L3) * s20,  # printed L3 twice
               (1, 1): e1 + e2 + (e3 + e4) * c20 ** 2,
               (1, 2): (2 * (e1 * L1 + e2 * L2) * c10 + (e1 + e2) * Lt1 * s10) / 2,
               (1, 3): (e3 * L3 + e4 * L3) * c20,  # printed L3 twice
               (2, 2): ((e1 * L1 ** 2 + e2 * L2 ** 2) * c10 ** 2 + (e1 * L1 + e2 * L2) * Lt1 * s10 * c10
                        + (4 * et1 + grav33 + (e1 + e2) * Lt1 ** 2 * s10 ** 2) / 4),
               (2, 3): -et1, (3, 3): et1 + et2 + e3 * L3 ** 2 + e4 * L4 ** 2, (3, 4): -et2, (4, 4): et2}
        if gravity:
            out[(3, 3)] += -(m2 + 2 * m3) * g * Ltr * s20 / 2
            out[(4, 4)] += -m3 * g * Lh * s30 / 2
        return out

    def base(e1, e2) -> dict[tuple[int], sp.Expr]:
        return {(1,): -(e1 + e2), (2,): -(2 * (e1 * L1 + e2 * L2) * c10 + (e1 + e2) * Lt1 * s10) / 2}

    return {"M": M, "C": elastic(c1, c2, c3, c4, ct1, ct2, False), "K": elastic(k1, k2, k3, k4, kt1, kt2, True),
            "Cb": base(c1, c2), "Kb": base(k1, k2)}


def _nice(expr: sp.Expr) -> str:
    """The shorter of the factored and the expanded form, as text."""
    return min(sp.sstr(sp.factor(expr)), sp.sstr(sp.expand(expr)), key=len)


def _is_zero(expr: sp.Expr, rng: np.random.Generator | None = None) -> bool:
    """Whether ``expr`` vanishes identically (exact simplification, backed by random numeric evaluation)."""
    expr = sp.expand(expr)
    if expr == 0:
        return True
    rng = rng or np.random.default_rng(1)
    free = sorted(expr.free_symbols, key=str)
    for _ in range(3):
        value = complex(expr.subs({s: rng.uniform(0.3, 1.7) for s in free}).evalf())
        if abs(value) > 1e-9:
            return False
    return sp.simplify(expr) == 0


def compare_with_paper(moving_backrest: bool = False) -> list[str]:
    """Every entry of the printed Appendices A and B that the derivation does not confirm, as text."""
    der = derive(moving_backrest)
    findings: list[str] = []
    A_pr, B_pr = _printed_appendix_a(der)
    for i in range(5):
        for j in range(i, 5):
            printed = A_pr.get((i, j), sp.Integer(0))
            if not _is_zero(der.A[i, j] - printed):
                findings.append(f"A{i + 1}{j + 1}: printed {sp.sstr(printed)}; derived {sp.sstr(der.A[i, j])}")
            if not _is_zero(der.A[i, j] - der.A[j, i]):
                findings.append(f"A is not symmetric at ({i + 1}, {j + 1})")
    for i in range(5):
        diff = sp.trigsimp(sp.factor(sp.expand(der.b[i] - B_pr[i])))
        if not _is_zero(diff):
            findings.append(f"B{i + 1}: derived - printed = {sp.sstr(diff)}")
    lin = linearised_matrices(moving_backrest)
    printed_b = _printed_appendix_b()
    for name, mat in lin.items():
        pr = printed_b[name]
        shape = (5,) if name in ("Cb", "Kb") else (5, 5)
        indices = [(i,) for i in range(5)] if shape == (5,) else [(i, j) for i in range(5) for j in range(i, 5)]
        for idx in indices:
            derived = mat[idx[0]] if len(idx) == 1 else mat[idx]
            printed = pr.get(idx, sp.Integer(0))
            if not _is_zero(derived - printed):
                label = name + "".join(str(i + 1) for i in idx)
                findings.append(f"{label}: printed {_nice(printed)}; derived {_nice(derived)}")
        if shape == (5, 5) and not _is_zero(sp.Matrix(mat - mat.T).norm() ** 2):
            findings.append(f"{name} is not symmetric")
    return findings


# ---------------------------------------------------------------------------------------------------------
# Readable output.
def _readable_b(der: Derivation) -> list[str]:
    """b_i as inertial/gravity terms minus sum_e (k_e delta_e + c_e delta_e') * d(delta_e)/dq_i, verified."""
    zero_elements = dict.fromkeys((*STIFFNESS, *DAMPING), 0)
    lines = []
    for i in range(5):
        base = sp.trigsimp(sp.factor_terms(der.b[i].subs(zero_elements)))
        parts = [sp.sstr(base)]
        rebuilt = base
        for e in range(6):
            grad = sp.diff(der.delta[e], Q_SYM[i])
            force = STIFFNESS[e] * der.delta[e] + DAMPING[e] * der.delta_rate[e]
            rebuilt -= force * grad
            grad = sp.trigsimp(grad)
            if grad != 0:
                name = ("d" + str(e + 1)) if e < 4 else ("dt" + str(e - 3))
                k, c = STIFFNESS[e], DAMPING[e]
                parts.append(f"- ({k}*{name} + {c}*{name}') * ({sp.sstr(grad)})")
        assert _is_zero(der.b[i] - rebuilt), f"b{i + 1}: element form does not rebuild the derived b"
        lines.append(f"b{i + 1} = " + "\n      ".join(parts))
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--moving-backrest", action="store_true",
                        help="backrest attachment moves vertically with the floor zb (default: fixed, as the paper)")
    args = parser.parse_args(argv)
    der = derive(args.moving_backrest)
    print(
        f"Equations of motion A(q) q'' = b(q, q', zb, zb'), backrest {'MOVING' if args.moving_backrest else 'FIXED'}, "
        "all elements linear (bilateral)"
    )
    print("q = (x_h, z_h, theta1, theta2, theta3); xd/thetad = velocities\n")
    print("Element deflections (Appendix A.2; d' is the total time derivative):")
    for e in range(6):
        name = ("d" + str(e + 1)) if e < 4 else ("dt" + str(e - 3))
        print(f"  {name} = {sp.sstr(der.delta[e])}")
        print(f"  {name}' = {sp.sstr(sp.trigsimp(der.delta_rate[e]))}")
    print("\nMass matrix A (upper triangle; symmetric):")
    for i in range(5):
        for j in range(i, 5):
            if der.A[i, j] != 0:
                print(f"  A{i + 1}{j + 1} = {sp.sstr(der.A[i, j])}")
    print("\nRight-hand side b:")
    for line in _readable_b(der):
        print("  " + line)
    lin = linearised_matrices(args.moving_backrest)
    print("\nLinearisation at the paper posture, springs unstressed there "
          "(M x'' + C x' + K x = Cb zb' + Kb zb):")
    for name in ("C", "K"):
        for i in range(5):
            for j in range(i, 5):
                if lin[name][i, j] != 0:
                    print(f"  {name}{i + 1}{j + 1} = {_nice(lin[name][i, j])}")
    for name in ("Cb", "Kb"):
        for i in range(5):
            if lin[name][i] != 0:
                print(f"  {name}{i + 1} = {_nice(lin[name][i])}")
    try:  # the parameter table only (not the package's equation code), for a numeric cross-check
        from seated_occupant.occupant.parameters import OccupantParameters
    except ImportError:
        pass
    else:
        values = dict(zip(PARAM_SYMBOLS, parameter_values(OccupantParameters()), strict=True))
        m_num = np.array(lin["M"].subs(values), dtype=float)
        k_num = np.array(lin["K"].subs(values), dtype=float)
        freqs = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(m_num, k_num)).real)) / (2 * np.pi)
        print("  undamped natural frequencies with the default (paper) parameters, Hz: "
              + ", ".join(f"{f:.3f}" for f in freqs)
              + " (docs/model.md section 3: 4.198, 7.491, 9.985, 19.715, 20.778)")
    print("\nPrinted entries of the paper (Appendices A and B, as printed) that the derivation does not confirm:")
    findings = compare_with_paper(args.moving_backrest)
    for f in findings:
        print("  " + f)
    if not findings:
        print("  none")
    if args.moving_backrest:
        print("  (with a moving backrest the base also drives elements 3, 4: the extra Cb/Kb entries are the "
              "moving-backrest terms, not typos; run without --moving-backrest for the paper's model)")
    else:
        print("\nKnown misprints (docs/model.md section 1) confirmed:")
        keys = {f.split(":")[0] for f in findings}
        checks = [
            ("A15", "A15 has no theta3'' factor: A15 = -(1/2) m3 Lh sin(theta3)"),
            ("B4", "B4 gravity term is -(1/2)(m2 + 2 m3) g Ltr cos(theta2), not (m2 + m3)"),
            ("C14", "C14 = -(c3 L3 + c4 L4) sin(theta20) (printed L3 twice)"),
            ("C24", "C24 = (c3 L3 + c4 L4) cos(theta20) (printed L3 twice)"),
            ("K14", "K14 = -(k3 L3 + k4 L4) sin(theta20) (printed L3 twice)"),
            ("K24", "K24 = (k3 L3 + k4 L4) cos(theta20) (printed L3 twice)"),
            ("Kb2", "Cb, Kb with the base terms on the right-hand side of Eq. 7 as printed: "
                    "Cb2 = c1 + c2, Kb2 = k1 + k2 (and Cb3, Kb3) have the opposite sign of the printed ones"),
        ]
        for key, text in checks:
            print(f"  [{'confirmed' if key in keys else 'NOT found'}] {text}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
