"""Compiled time-integration kernels: the base-driven state equation, its fixed-step solver and outputs.

State ``y`` (13,): ``q`` (5), ``q'`` (5) and three base states ``w = (w0, w1, w2)``. Two drivers:

* ``DRIVER_ACCELERATION``: the input is the seat-floor vertical acceleration ``a(t)`` (m/s^2, gravity
  removed). Double integration of ``a`` to ``zb`` would drift with any bias, so the base states realise
  ``zb = s / D(s) a`` with ``D`` the third-order Butterworth polynomial at ``highpass_hz``: ``zb'' = s^3/D(s) a``
  is ``a`` high-passed, ``zb = w1`` and ``zb' = w2``. A constant bias gives a bounded transient and then
  ``zb -> 0``. ``highpass_hz = 0`` gives plain double integration.
* ``DRIVER_DISPLACEMENT``: the input is ``(zb, zb')`` directly; the base states are unused.

The input is linear in time between samples (first-order hold). Each sample interval is split into
``ceil(dt / max_step)`` equal steps of the two-stage Rosenbrock-W method ROS2 (Verwer et al. 1999):
second order whatever the Jacobian approximation and L-stable for both roots gamma = 1 +- 1/sqrt(2) of
its order condition, so the stiff head damper pole near -2800 1/s costs nothing. We use the smaller
root, gamma = 1 - 1/sqrt(2): its error constant is about 30 times smaller (0.014 % against 0.4 % r.m.s.
head acceleration error at 1 ms steps on road-like input). The Jacobian is the linear model at the static equilibrium
(exact there, and the W-method keeps its order elsewhere); ``(I - gamma h J)^-1`` is formed once per step
length. Each stage costs one right-hand side and one block-structured linear solve.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # applied as @njit(): numba's stubs type a kernel's calls from its annotations then

from seated_occupant._jit_cache import cache_kernels
from seated_occupant.occupant import equations as _equations
from seated_occupant.occupant import kernels as _kernels
from seated_occupant.occupant.equations import N_DOF, P_LH, P_LTR
from seated_occupant.occupant.kernels import fast_accelerations

N_STATE = 13
DRIVER_ACCELERATION, DRIVER_DISPLACEMENT = 0, 1
ROS2_GAMMA = 1.0 - 1.0 / math.sqrt(2.0)

STATUS_OK, STATUS_NONFINITE, STATUS_DIVERGED, STATUS_SINGULAR = 0, 1, 2, 3

#: Columns of the output table written per sample (all SI: m, m/s, m/s^2, rad, rad/s, rad/s^2, N).
OUTPUT_COLUMNS: tuple[str, ...] = (
    "hip_fore_aft", "hip_vertical", "lower_body_angle", "trunk_angle", "head_angle",
    "hip_fore_aft_velocity", "hip_vertical_velocity", "lower_body_angular_velocity", "trunk_angular_velocity",
    "head_angular_velocity",
    "hip_fore_aft_accel", "hip_vertical_accel", "lower_body_angular_accel", "trunk_angular_accel",
    "head_angular_accel",
    "head_fore_aft", "head_vertical", "head_fore_aft_velocity", "head_vertical_velocity",
    "head_fore_aft_accel", "head_vertical_accel",
    "trunk_fore_aft", "trunk_vertical", "trunk_fore_aft_velocity", "trunk_vertical_velocity",
    "trunk_fore_aft_accel", "trunk_vertical_accel",
    "seat_1_force", "seat_2_force", "seat_1_contact", "seat_2_contact",
    "base_displacement", "base_velocity", "base_accel",
)
N_OUTPUTS = len(OUTPUT_COLUMNS)
COLUMN = {name: i for i, name in enumerate(OUTPUT_COLUMNS)}
# Column indices by name, for the kernel: numba reads module-level integers as compile-time constants, so
# reordering OUTPUT_COLUMNS moves every write with its name. They live in this module on purpose: numba's
# cache is keyed on this file, so a change here recompiles the kernels that read them.
COL_HIP_FORE_AFT = OUTPUT_COLUMNS.index("hip_fore_aft")
COL_HIP_VERTICAL = OUTPUT_COLUMNS.index("hip_vertical")
COL_LOWER_BODY_ANGLE = OUTPUT_COLUMNS.index("lower_body_angle")
COL_TRUNK_ANGLE = OUTPUT_COLUMNS.index("trunk_angle")
COL_HEAD_ANGLE = OUTPUT_COLUMNS.index("head_angle")
COL_HIP_FORE_AFT_VELOCITY = OUTPUT_COLUMNS.index("hip_fore_aft_velocity")
COL_HIP_VERTICAL_VELOCITY = OUTPUT_COLUMNS.index("hip_vertical_velocity")
COL_LOWER_BODY_ANGULAR_VELOCITY = OUTPUT_COLUMNS.index("lower_body_angular_velocity")
COL_TRUNK_ANGULAR_VELOCITY = OUTPUT_COLUMNS.index("trunk_angular_velocity")
COL_HEAD_ANGULAR_VELOCITY = OUTPUT_COLUMNS.index("head_angular_velocity")
COL_HIP_FORE_AFT_ACCEL = OUTPUT_COLUMNS.index("hip_fore_aft_accel")
COL_HIP_VERTICAL_ACCEL = OUTPUT_COLUMNS.index("hip_vertical_accel")
COL_LOWER_BODY_ANGULAR_ACCEL = OUTPUT_COLUMNS.index("lower_body_angular_accel")
COL_TRUNK_ANGULAR_ACCEL = OUTPUT_COLUMNS.index("trunk_angular_accel")
COL_HEAD_ANGULAR_ACCEL = OUTPUT_COLUMNS.index("head_angular_accel")
COL_HEAD_FORE_AFT = OUTPUT_COLUMNS.index("head_fore_aft")
COL_HEAD_VERTICAL = OUTPUT_COLUMNS.index("head_vertical")
COL_HEAD_FORE_AFT_VELOCITY = OUTPUT_COLUMNS.index("head_fore_aft_velocity")
COL_HEAD_VERTICAL_VELOCITY = OUTPUT_COLUMNS.index("head_vertical_velocity")
COL_HEAD_FORE_AFT_ACCEL = OUTPUT_COLUMNS.index("head_fore_aft_accel")
COL_HEAD_VERTICAL_ACCEL = OUTPUT_COLUMNS.index("head_vertical_accel")
COL_TRUNK_FORE_AFT = OUTPUT_COLUMNS.index("trunk_fore_aft")
COL_TRUNK_VERTICAL = OUTPUT_COLUMNS.index("trunk_vertical")
COL_TRUNK_FORE_AFT_VELOCITY = OUTPUT_COLUMNS.index("trunk_fore_aft_velocity")
COL_TRUNK_VERTICAL_VELOCITY = OUTPUT_COLUMNS.index("trunk_vertical_velocity")
COL_TRUNK_FORE_AFT_ACCEL = OUTPUT_COLUMNS.index("trunk_fore_aft_accel")
COL_TRUNK_VERTICAL_ACCEL = OUTPUT_COLUMNS.index("trunk_vertical_accel")
COL_SEAT_1_FORCE = OUTPUT_COLUMNS.index("seat_1_force")
COL_SEAT_2_FORCE = OUTPUT_COLUMNS.index("seat_2_force")
COL_SEAT_1_CONTACT = OUTPUT_COLUMNS.index("seat_1_contact")
COL_SEAT_2_CONTACT = OUTPUT_COLUMNS.index("seat_2_contact")
COL_BASE_DISPLACEMENT = OUTPUT_COLUMNS.index("base_displacement")
COL_BASE_VELOCITY = OUTPUT_COLUMNS.index("base_velocity")
COL_BASE_ACCEL = OUTPUT_COLUMNS.index("base_accel")


def butterworth3_coefficients(highpass_hz: float) -> np.ndarray:
    """Coefficients (d0, d1, d2) of ``s^3 + d2 s^2 + d1 s + d0``, the Butterworth polynomial at ``highpass_hz``."""
    wc = 2.0 * math.pi * highpass_hz
    return np.array([wc ** 3, 2.0 * wc ** 2, 2.0 * wc])


@njit(inline="always")
def _rhs(y: np.ndarray, driver: int, u: np.ndarray, p: np.ndarray, hp: np.ndarray, dy: np.ndarray, seat: np.ndarray,
         qdd: np.ndarray) -> int:
    """State derivative ``dy`` (13,) for input ``u`` (2,): (a, unused) or (zb, zb'). Returns status.

    ``seat`` (4,) receives the seat-pan forces and contact flags, ``qdd`` (5,) the accelerations.
    """
    if driver == DRIVER_ACCELERATION:
        zb, zbd = y[11], y[12]
    else:
        zb, zbd = u[0], u[1]
    ok = fast_accelerations(y[0:5], y[5:10], zb, zbd, p, qdd, seat)
    for i in range(N_DOF):
        dy[i] = y[N_DOF + i]
        dy[N_DOF + i] = qdd[i]
    if driver == DRIVER_ACCELERATION:
        dy[10] = y[11]
        dy[11] = y[12]
        dy[12] = u[0] - hp[2] * y[12] - hp[1] * y[11] - hp[0] * y[10]
    else:
        dy[10] = 0.0
        dy[11] = 0.0
        dy[12] = 0.0
    return STATUS_OK if ok else STATUS_SINGULAR


@njit(inline="always")
def _solve_w(w_blocks: np.ndarray, a: float, f: np.ndarray, k: np.ndarray, r0: np.ndarray) -> None:
    """Solve ``(I - a J) k = f`` (13,) with the blocks stored by :func:`_refresh_w_inverse`.

    The Jacobian has the structure of a second-order system driven by the base states,
    ``J = [[0, I, 0], [A21, A22, A23], [0, 0, H]]`` (blocks of 5, 5, 3), so eliminating ``k_q = f_q + a k_v``
    leaves one 5x5 and one 3x3 system: about half the work of a dense 13x13 inverse.
    """
    # k_w = (I - a H)^-1 f_w, stored at w_blocks[10:13, 10:13].
    for i in range(3):
        s = 0.0
        for j in range(3):
            s += w_blocks[10 + i, 10 + j] * f[10 + j]
        k[10 + i] = s
    # r0 (5,) = f_v + a (A21 f_q + A23 k_w); A21 at w_blocks[5:10, 0:5], A23 at w_blocks[5:10, 10:13].
    for i in range(N_DOF):
        s = 0.0
        for j in range(N_DOF):
            s += w_blocks[5 + i, j] * f[j]
        for j in range(3):
            s += w_blocks[5 + i, 10 + j] * k[10 + j]
        r0[i] = f[5 + i] + a * s
    # k_v = S^-1 r with S = I - a A22 - a^2 A21, S^-1 at w_blocks[0:5, 0:5]; then k_q.
    for i in range(N_DOF):
        s = 0.0
        for j in range(N_DOF):
            s += w_blocks[i, j] * r0[j]
        k[5 + i] = s
    for i in range(N_DOF):
        k[i] = f[i] + a * k[5 + i]


@njit()
def _refresh_w_inverse(h: float, jac: np.ndarray, w_blocks: np.ndarray, cache: np.ndarray) -> None:
    """Store the blocks :func:`_solve_w` needs for step ``h``.

    ``cache`` (2,) receives the step length the blocks are for and ``a = gamma h``; the caller refreshes
    only when ``h`` differs from ``cache[0]`` by more than 1e-9 relative.
    """
    a = ROS2_GAMMA * h
    # Element loops, not array expressions and slice assignments: the same operations in the same order,
    # but numba compiles a slice assignment with shape checks that format error messages, which took
    # a third of the first start's compiling (benchmarks/README.md, "First start").
    s = np.empty((N_DOF, N_DOF))
    for i in range(N_DOF):
        for j in range(N_DOF):
            s[i, j] = -a * jac[5 + i, 5 + j] - a * a * jac[5 + i, j]
        s[i, i] += 1.0
    hw = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            hw[i, j] = -a * jac[10 + i, 10 + j]
        hw[i, i] += 1.0
    s_inv = np.linalg.inv(s)
    hw_inv = np.linalg.inv(hw)
    for i in range(N_STATE):
        for j in range(N_STATE):
            w_blocks[i, j] = 0.0
    for i in range(N_DOF):
        for j in range(N_DOF):
            w_blocks[i, j] = s_inv[i, j]
            w_blocks[5 + i, j] = jac[5 + i, j]
        for j in range(3):
            w_blocks[5 + i, 10 + j] = jac[5 + i, 10 + j]
    for i in range(3):
        for j in range(3):
            w_blocks[10 + i, 10 + j] = hw_inv[i, j]
    cache[0] = h
    cache[1] = a


@njit(inline="always")
def _check_state(y: np.ndarray, y_ref: np.ndarray, driver: int, max_translation: float, max_rotation: float) -> int:
    for i in range(N_STATE):
        if not math.isfinite(y[i]):
            return STATUS_NONFINITE
    zb = y[11] if driver == DRIVER_ACCELERATION else 0.0
    if abs(y[0] - y_ref[0]) > max_translation or abs(y[1] - zb - y_ref[1]) > max_translation:
        return STATUS_DIVERGED
    for i in range(2, 5):
        if abs(y[i] - y_ref[i]) > max_rotation:
            return STATUS_DIVERGED
    return STATUS_OK


@njit(inline="always")
def _write_outputs(y: np.ndarray, driver: int, u: np.ndarray, dy: np.ndarray, qdd: np.ndarray, seat: np.ndarray,
                   p: np.ndarray, table: np.ndarray, k: int) -> None:
    """Fill row ``k`` of the output ``table`` (n, N_OUTPUTS) from state ``y`` (13,), its derivative ``dy``,
    accelerations ``qdd`` (5,) and seat state ``seat`` (4,) at input ``u`` (2,).

    The centre-of-mass kinematics are :mod:`.outputs` (paper Eq. 1) written out in scalars: calling that
    readable version from here is not possible in numba without slowing the kernel, so
    ``test/occupant/test_model_consistency.py`` keeps the two equal, column by column by name.
    """
    table[k, COL_HIP_FORE_AFT] = y[0]
    table[k, COL_HIP_VERTICAL] = y[1]
    table[k, COL_LOWER_BODY_ANGLE] = y[2]
    table[k, COL_TRUNK_ANGLE] = y[3]
    table[k, COL_HEAD_ANGLE] = y[4]
    table[k, COL_HIP_FORE_AFT_VELOCITY] = y[5]
    table[k, COL_HIP_VERTICAL_VELOCITY] = y[6]
    table[k, COL_LOWER_BODY_ANGULAR_VELOCITY] = y[7]
    table[k, COL_TRUNK_ANGULAR_VELOCITY] = y[8]
    table[k, COL_HEAD_ANGULAR_VELOCITY] = y[9]
    table[k, COL_HIP_FORE_AFT_ACCEL] = qdd[0]
    table[k, COL_HIP_VERTICAL_ACCEL] = qdd[1]
    table[k, COL_LOWER_BODY_ANGULAR_ACCEL] = qdd[2]
    table[k, COL_TRUNK_ANGULAR_ACCEL] = qdd[3]
    table[k, COL_HEAD_ANGULAR_ACCEL] = qdd[4]
    ltr, a2, a3 = p[P_LTR], 0.5 * p[P_LTR], 0.5 * p[P_LH]
    s2, c2, s3, c3 = math.sin(y[3]), math.cos(y[3]), math.sin(y[4]), math.cos(y[4])
    w2, w3, al2, al3 = y[8], y[9], qdd[3], qdd[4]
    # Head centre of mass: hip + trunk + half head (paper Eq. 1).
    table[k, COL_HEAD_FORE_AFT] = y[0] + ltr * c2 + a3 * c3
    table[k, COL_HEAD_VERTICAL] = y[1] + ltr * s2 + a3 * s3
    table[k, COL_HEAD_FORE_AFT_VELOCITY] = y[5] - ltr * s2 * w2 - a3 * s3 * w3
    table[k, COL_HEAD_VERTICAL_VELOCITY] = y[6] + ltr * c2 * w2 + a3 * c3 * w3
    table[k, COL_HEAD_FORE_AFT_ACCEL] = qdd[0] - ltr * (s2 * al2 + c2 * w2 * w2) - a3 * (s3 * al3 + c3 * w3 * w3)
    table[k, COL_HEAD_VERTICAL_ACCEL] = qdd[1] + ltr * (c2 * al2 - s2 * w2 * w2) + a3 * (c3 * al3 - s3 * w3 * w3)
    # Trunk centre of mass: hip + half trunk.
    table[k, COL_TRUNK_FORE_AFT] = y[0] + a2 * c2
    table[k, COL_TRUNK_VERTICAL] = y[1] + a2 * s2
    table[k, COL_TRUNK_FORE_AFT_VELOCITY] = y[5] - a2 * s2 * w2
    table[k, COL_TRUNK_VERTICAL_VELOCITY] = y[6] + a2 * c2 * w2
    table[k, COL_TRUNK_FORE_AFT_ACCEL] = qdd[0] - a2 * (s2 * al2 + c2 * w2 * w2)
    table[k, COL_TRUNK_VERTICAL_ACCEL] = qdd[1] + a2 * (c2 * al2 - s2 * w2 * w2)
    table[k, COL_SEAT_1_FORCE] = -seat[0]  # compression positive: what the cushion pushes with
    table[k, COL_SEAT_2_FORCE] = -seat[1]
    table[k, COL_SEAT_1_CONTACT] = seat[2]
    table[k, COL_SEAT_2_CONTACT] = seat[3]
    if driver == DRIVER_ACCELERATION:
        table[k, COL_BASE_DISPLACEMENT] = y[11]
        table[k, COL_BASE_VELOCITY] = y[12]
        table[k, COL_BASE_ACCEL] = dy[12]
    else:
        table[k, COL_BASE_DISPLACEMENT] = u[0]
        table[k, COL_BASE_VELOCITY] = u[1]
        table[k, COL_BASE_ACCEL] = math.nan


@njit()
def run_samples(y: np.ndarray, dy: np.ndarray, driver: int, t_prev: float, u_prev: np.ndarray, stamps: np.ndarray,
                inputs: np.ndarray, max_step: float, p: np.ndarray, hp: np.ndarray, jac: np.ndarray, w_inv: np.ndarray,
                cache: np.ndarray, y_ref: np.ndarray, max_translation: float, max_rotation: float, outputs: np.ndarray
                ) -> tuple[int, int]:
    """Advance ``y`` (13,) in place from ``t_prev`` through every sample and write one output row each.

    Args:
        y: state at ``t_prev``, updated in place.
        dy: (13,) state derivative at ``y`` and ``u_prev`` (from :func:`outputs_at` or the previous call),
            updated in place. Each step ends with this evaluation; it is the next step's first stage and
            gives the outputs, so a step costs two right-hand sides.
        u_prev: input (2,) at ``t_prev``; updated in place to the last sample's input.
        stamps: (n,) strictly increasing sample times after ``t_prev``, s.
        inputs: (n, 2) input at each stamp: (a, 0) or (zb, zb').
        jac: (13, 13) Jacobian used by the W-method; ``w_inv`` (13, 13), ``cache`` (2,): the cached blocks of
            ``(I - gamma h J)`` (see :func:`_solve_w`).
        outputs: (n, N_OUTPUTS) written.

    Returns:
        (status, number of samples done). On a non-zero status ``y`` and ``dy`` hold their values before the
        bad sample.
    """
    seat = np.empty(4)
    qdd = np.empty(N_DOF)
    f_stage = np.empty(N_STATE)
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    r0 = np.empty(N_DOF)
    y_stage = np.empty(N_STATE)
    y_save = np.empty(N_STATE)
    dy_save = np.empty(N_STATE)
    u1 = np.empty(2)
    n = stamps.shape[0]
    for k in range(n):
        dt = stamps[k] - t_prev
        n_sub = max(1, int(math.ceil(dt / max_step - 1e-9)))
        h = dt / n_sub
        if abs(h - cache[0]) > 1e-9 * h:  # checked here: a call per sample costs more than the check
            _refresh_w_inverse(h, jac, w_inv, cache)
        for i in range(N_STATE):  # loops, not y_save[:] = y: see _refresh_w_inverse
            y_save[i] = y[i]
            dy_save[i] = dy[i]
        status = STATUS_OK
        for j in range(n_sub):
            # First-order hold of the input across the sample interval.
            f1 = (j + 1) / n_sub
            for c in range(2):
                u1[c] = u_prev[c] + f1 * (inputs[k, c] - u_prev[c])
            _solve_w(w_inv, cache[1], dy, k1, r0)
            for i in range(N_STATE):
                y_stage[i] = y[i] + h * k1[i]
            status = _rhs(y_stage, driver, u1, p, hp, f_stage, seat, qdd)
            if status != STATUS_OK:
                break
            for i in range(N_STATE):
                f_stage[i] -= 2.0 * k1[i]
            _solve_w(w_inv, cache[1], f_stage, k2, r0)
            for i in range(N_STATE):
                y[i] += 1.5 * h * k1[i] + 0.5 * h * k2[i]
            status = _rhs(y, driver, u1, p, hp, dy, seat, qdd)
            if status != STATUS_OK:
                break
        if status == STATUS_OK:
            status = _check_state(y, y_ref, driver, max_translation, max_rotation)
        if status != STATUS_OK:
            for i in range(N_STATE):
                y[i] = y_save[i]
                dy[i] = dy_save[i]
            return status, k
        u_prev[0] = inputs[k, 0]
        u_prev[1] = inputs[k, 1]
        t_prev = stamps[k]
        _write_outputs(y, driver, u_prev, dy, qdd, seat, p, outputs, k)
    return STATUS_OK, n


@njit()
def outputs_at(y: np.ndarray, driver: int, u: np.ndarray, p: np.ndarray, hp: np.ndarray, row: np.ndarray,
               dy: np.ndarray) -> int:
    """Output row (N_OUTPUTS,) of one state and its derivative ``dy`` (13,) (first sample, references)."""
    seat = np.empty(4)
    qdd = np.empty(N_DOF)
    status = _rhs(y, driver, u, p, hp, dy, seat, qdd)
    _write_outputs(y, driver, u, dy, qdd, seat, p, row.reshape(1, row.shape[0]), 0)
    return status


@njit()
def state_derivative(y: np.ndarray, driver: int, u: np.ndarray, p: np.ndarray, hp: np.ndarray, dy: np.ndarray) -> int:
    """State derivative (13,) for external ODE solvers; returns status."""
    return _rhs(y, driver, u, p, hp, dy, np.empty(4), np.empty(N_DOF))


# The kernels above compile in kernels.py and equations.py (functions and constants): their cache is
# stamped with all three files, so a change in any of them compiles the kernels again.
cache_kernels(__file__, globals(), depends_on=(_kernels.__file__, _equations.__file__))
