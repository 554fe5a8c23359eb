"""One model, checked everywhere: the compiled path equals the readable one, the linear model its derivatives.

Three statements of the same physics are compared on seeded random states (hip +-1 cm fore-aft, -5..+10 mm
vertically about the static equilibrium so that seat elements lift off, angles +-4 deg, random velocities
and floor motion), for every contact law, both backrests and both preloads, with the element stiffness and
damping values made unequal so that a swapped index (k1 for k2, c3 for c4) cannot hide:

* compiled (``kernels.fast_accelerations``, the output rows of ``integration``) against readable
  (``equations.accelerations`` / ``element_state`` and ``outputs.output_values``), to 1e-10 relative,
  column by column *by name*, both for single rows and for rows written while integrating;
* the linear model (``linear.linearize``, ``linear.output_row``) against central finite differences of the
  readable equations and of the paper's Eq. (1) centre-of-mass positions written out here, to 1e-6;
* the readable velocities and accelerations of the outputs against time derivatives of those positions.

States closer to a seat contact switch than a small margin are skipped (there the two paths or a finite
difference may fall on different sides of the switch); each case asserts it saw lift-off and contact.
"""

from __future__ import annotations

import ast
import functools
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.occupant import integration
from seated_occupant.occupant.equations import accelerations, element_state, generalized_forces, mass_matrix
from seated_occupant.occupant.integration import (
    COLUMN,
    DRIVER_ACCELERATION,
    DRIVER_DISPLACEMENT,
    N_OUTPUTS,
    N_STATE,
    OUTPUT_COLUMNS,
    butterworth3_coefficients,
    outputs_at,
)
from seated_occupant.occupant.kernels import fast_accelerations
from seated_occupant.occupant.linear import Output, linearize, output_row
from seated_occupant.occupant.model import OccupantModel, build_model
from seated_occupant.occupant.outputs import (
    ACCELERATION_NAMES,
    COORDINATE_NAMES,
    VELOCITY_NAMES,
    Segment,
    centre_of_mass_jacobian,
    centre_of_mass_motion,
    output_values,
)
from seated_occupant.occupant.parameters import (
    ELEMENT_DAMPER_FIELDS,
    ELEMENT_STIFFNESS_FIELDS,
    Backrest,
    ContactModel,
    OccupantParameters,
    SeatPreload,
)
from seated_occupant.occupant.stepper import StepperSettings, _Integrator

PATHS_RTOL = 1e-10
FD_RTOL = 1e-6
N_STATES = 40
#: Skip states this close to a seat contact switch: total seat element force (N, clipped_force) or
#: deflection (m, gap, and clipped_force where the velocity is zero, as in the linearisation).
FORCE_MARGIN_N = 2.0
DEFLECTION_MARGIN_M = 2e-5

CASES = [(contact, backrest, preload) for contact in ContactModel for backrest in Backrest for preload in SeatPreload]
CASE_IDS = [f"{c.value}-{b.value}-{p.value}" for c, b, p in CASES]


@functools.cache
def _model(contact: ContactModel, backrest: Backrest, preload: SeatPreload) -> OccupantModel:
    rng = np.random.default_rng(7)
    unequal = {name: getattr(OccupantParameters(), name) * rng.uniform(0.8, 1.2)
               for name in ELEMENT_STIFFNESS_FIELDS + ELEMENT_DAMPER_FIELDS}
    return build_model(OccupantParameters(contact_model=contact, backrest=backrest, seat_preload=preload, **unequal))


def _near_switch(model: OccupantModel, q: np.ndarray, v: np.ndarray, zb: float, zbd: float) -> bool:
    """Whether a seat element is within the margin of its contact switch (never for the bilateral law)."""
    contact = model.params.contact_model
    if contact is ContactModel.BILATERAL:
        return False
    delta, _, _, rate, _, _ = element_state(q, v, zb, zbd, model.packed)
    k = np.array(model.params.element_stiffness[:2])
    c = np.array(model.params.element_damping[:2])
    if contact is ContactModel.CLIPPED_FORCE:
        return bool(np.any(np.abs(k * delta[:2] + c * rate[:2]) < FORCE_MARGIN_N))
    return bool(np.any(np.abs(delta[:2]) < DEFLECTION_MARGIN_M))


def _random_states(model: OccupantModel, seed: int, *, at_rest: bool = False
                   ) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """``N_STATES`` seeded states (q, q', zb, zb') away from the contact switches; zero velocities and floor
    motion with ``at_rest`` (the linearisation's rest state)."""
    rng = np.random.default_rng(seed)
    states = []
    while len(states) < N_STATES:
        q = model.equilibrium.q + np.array([rng.uniform(-0.01, 0.01), rng.uniform(-0.005, 0.010),
                                            *np.radians(rng.uniform(-4.0, 4.0, 3))])
        v = np.concatenate([rng.uniform(-0.3, 0.3, 2), rng.uniform(-1.5, 1.5, 3)])
        zb, zbd = float(rng.uniform(-0.004, 0.004)), float(rng.uniform(-0.2, 0.2))
        if at_rest:
            v, zb, zbd = np.zeros(5), 0.0, 0.0
        if not _near_switch(model, q, v, zb, zbd):
            states.append((q, v, zb, zbd))
    return states


def _assert_contact_cases_seen(model: OccupantModel, states) -> None:
    """Both seat elements lift off in some states and touch in others (for the unilateral laws)."""
    contacts = np.array([element_state(q, v, zb, zbd, model.packed)[5] for q, v, zb, zbd in states])
    if model.params.contact_model is ContactModel.BILATERAL:
        assert contacts.all()
        return
    for e in range(2):
        assert contacts[:, e].any() and not contacts[:, e].all(), f"seat element {e + 1}: contact {contacts[:, e]}"


def _assert_close(actual, expected, rtol: float, what: str) -> None:
    """Agreement to ``rtol`` of the largest magnitude of ``expected`` (entries may cancel to near zero)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    scale = float(np.max(np.abs(expected)))
    err = float(np.max(np.abs(actual - expected)))
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:g} x {scale:.3e}\n{actual}\n{expected}"


def _assert_columns_equal(rows: np.ndarray, readable: list[dict[str, float]], what: str) -> None:
    """Every column of the compiled ``rows`` (n, N_OUTPUTS) equals the readable value of the same *name*."""
    assert set(readable[0]) == set(OUTPUT_COLUMNS)
    for name in OUTPUT_COLUMNS:
        compiled = rows[:, COLUMN[name]]
        expected = np.array([values[name] for values in readable])
        if name.endswith("_contact") or (name == "base_accel" and np.isnan(expected).all()):
            np.testing.assert_array_equal(compiled, expected, err_msg=f"{what}: column {name}")
        else:
            _assert_close(compiled, expected, PATHS_RTOL, f"{what}: column {name}")


# --- compiled against readable -----------------------------------------------------------------------------


@pytest.mark.parametrize(("contact", "backrest", "preload"), CASES, ids=CASE_IDS)
def test_compiled_accelerations_and_seat_forces_equal_readable(contact, backrest, preload) -> None:
    model = _model(contact, backrest, preload)
    states = _random_states(model, seed=1)
    _assert_contact_cases_seen(model, states)
    qdd_fast, seat = np.empty(5), np.empty(4)
    for q, v, zb, zbd in states:
        qdd = accelerations(q, v, zb, zbd, model.packed)
        assert fast_accelerations(q, v, zb, zbd, model.packed, qdd_fast, seat)
        _assert_close(qdd_fast, qdd, PATHS_RTOL, f"accelerations at q={q}, v={v}, zb={zb}, zbd={zbd}")
        *_, force, contact_flags = element_state(q, v, zb, zbd, model.packed)
        _assert_close(seat[:2], force[:2], PATHS_RTOL, f"seat forces at q={q}")
        np.testing.assert_array_equal(seat[2:], contact_flags.astype(float))


@pytest.mark.parametrize(("contact", "backrest", "preload"), CASES, ids=CASE_IDS)
def test_compiled_output_rows_equal_readable_by_name(contact, backrest, preload) -> None:
    model = _model(contact, backrest, preload)
    states = _random_states(model, seed=2)
    rng = np.random.default_rng(3)
    hp = butterworth3_coefficients(0.1)
    for driver in (DRIVER_DISPLACEMENT, DRIVER_ACCELERATION):
        rows = np.empty((len(states), N_OUTPUTS))
        readable = []
        for k, (q, v, zb, zbd) in enumerate(states):
            y = np.zeros(N_STATE)
            y[0:5], y[5:10] = q, v
            if driver == DRIVER_DISPLACEMENT:
                u = np.array([zb, zbd])
                zbdd = math.nan
            else:  # base states (w0, zb, zb'); zb'' is the input through the high-pass (integration docstring)
                w0, a = float(rng.uniform(-1e-3, 1e-3)), float(rng.uniform(-3.0, 3.0))
                y[10:13] = w0, zb, zbd
                u = np.array([a, 0.0])
                zbdd = a - hp[2] * zbd - hp[1] * zb - hp[0] * w0
            dy = np.empty(N_STATE)
            assert outputs_at(y, driver, u, model.packed, hp, rows[k], dy) == integration.STATUS_OK
            readable.append(output_values(model.packed, q, v, accelerations(q, v, zb, zbd, model.packed),
                                          zb, zbd, zbdd))
        _assert_columns_equal(rows, readable, f"outputs_at, driver {driver}")


@pytest.mark.parametrize(("contact", "backrest", "preload"), CASES, ids=CASE_IDS)
def test_rows_written_while_integrating_equal_readable(contact, backrest, preload) -> None:
    """``run_samples`` writes each row from the state it ends the sample with (not a stage value)."""
    model = _model(contact, backrest, preload)
    states = _random_states(model, seed=4)[:3]
    stamps = np.arange(1, 41) * 1e-3
    for driver in (DRIVER_DISPLACEMENT, DRIVER_ACCELERATION):
        settings = StepperSettings(highpass_hz=0.0)  # no high-pass: zb'' is the input acceleration itself
        for q, v, zb, zbd in states:
            integrator = _Integrator(model, driver, settings)
            integrator.y[0:5], integrator.y[5:10] = q, v
            if driver == DRIVER_DISPLACEMENT:
                inputs = np.column_stack([zb + zbd * stamps, np.full(stamps.size, zbd)])
                integrator.first(0.0, np.array([zb, zbd]))
            else:
                integrator.y[11:13] = zb, zbd
                inputs = np.column_stack([2.0 * np.sin(40.0 * stamps), np.zeros(stamps.size)])
                integrator.first(0.0, np.zeros(2))
            rows = integrator.run(stamps, inputs, "consistency test")
            readable, kept = [], []
            for k, row in enumerate(rows):
                q_k = row[[COLUMN[name] for name in COORDINATE_NAMES]]
                v_k = row[[COLUMN[name] for name in VELOCITY_NAMES]]
                zb_k, zbd_k = row[COLUMN["base_displacement"]], row[COLUMN["base_velocity"]]
                if _near_switch(model, q_k, v_k, zb_k, zbd_k):
                    continue
                zbdd_k = math.nan if driver == DRIVER_DISPLACEMENT else inputs[k, 0]
                kept.append(k)
                readable.append(output_values(model.packed, q_k, v_k, accelerations(q_k, v_k, zb_k, zbd_k,
                                                                                    model.packed),
                                              zb_k, zbd_k, zbdd_k))
            assert len(kept) > stamps.size // 2
            _assert_columns_equal(rows[kept], readable, f"run_samples, driver {driver}")
            if driver == DRIVER_DISPLACEMENT:
                _assert_close(rows[:, COLUMN["base_displacement"]], inputs[:, 0], PATHS_RTOL, "base displacement")


# --- the linear model against finite differences -------------------------------------------------------------


def _paper_eq1_positions(model: OccupantModel, q: np.ndarray) -> dict[Segment, np.ndarray]:
    """Centre-of-mass positions (x, z) of lower body, trunk and head: paper Eq. (1), written out here."""
    p = model.params
    xh, zh, t1, t2, t3 = q
    lth, ltr, lh = p.lower_body_length, p.trunk_length, p.head_length
    return {
        Segment.LOWER_BODY: np.array([xh + 0.5 * lth * math.cos(t1), zh + 0.5 * lth * math.sin(t1)]),
        Segment.TRUNK: np.array([xh + 0.5 * ltr * math.cos(t2), zh + 0.5 * ltr * math.sin(t2)]),
        Segment.HEAD: np.array([xh + ltr * math.cos(t2) + 0.5 * lh * math.cos(t3),
                                zh + ltr * math.sin(t2) + 0.5 * lh * math.sin(t3)]),
    }


def _output_of(model: OccupantModel, q: np.ndarray, output: Output) -> float:
    """Value of a linear-model output at configuration ``q`` from the paper's kinematics (m or rad)."""
    positions = _paper_eq1_positions(model, q)
    return {
        Output.HEAD_VERTICAL: positions[Segment.HEAD][1], Output.HEAD_FORE_AFT: positions[Segment.HEAD][0],
        Output.HEAD_PITCH: q[4],
        Output.TRUNK_VERTICAL: positions[Segment.TRUNK][1], Output.TRUNK_FORE_AFT: positions[Segment.TRUNK][0],
        Output.TRUNK_PITCH: q[3],
        Output.HIP_VERTICAL: q[1], Output.HIP_FORE_AFT: q[0],
    }[output]


@pytest.mark.parametrize(("contact", "backrest", "preload"), CASES, ids=CASE_IDS)
def test_linear_matrices_are_finite_differences_of_the_readable_equations(contact, backrest, preload) -> None:
    """M, K, C, Kb, Cb (preload and gravity terms included) at rest states away from equilibrium, lift-off
    included: K = -db/dq, C = -db/dq', Kb = db/dzb, Cb = db/dzb'."""
    model = _model(contact, backrest, preload)
    states = _random_states(model, seed=5, at_rest=True)[:12]
    _assert_contact_cases_seen(model, states)
    zero = np.zeros(5)
    step = 1e-6
    for q, *_ in states:
        linear = linearize(model, q)

        def b(q_=q, v=zero, zb=0.0, zbd=0.0):
            return generalized_forces(q_, v, zb, zbd, model.packed)

        stiffness, damping = np.empty((5, 5)), np.empty((5, 5))
        for j in range(5):
            d = np.zeros(5)
            d[j] = step
            stiffness[:, j] = -(b(q_=q + d) - b(q_=q - d)) / (2 * step)
            damping[:, j] = -(b(v=d) - b(v=-d)) / (2 * step)
        np.testing.assert_array_equal(linear.mass, mass_matrix(q, model.packed))
        for name, numeric, analytic in (
                ("K", stiffness, linear.stiffness), ("C", damping, linear.damping),
                ("Kb", (b(zb=step) - b(zb=-step)) / (2 * step), linear.base_stiffness),
                ("Cb", (b(zbd=step) - b(zbd=-step)) / (2 * step), linear.base_damping)):
            _assert_close(analytic, numeric, FD_RTOL, f"{name} at q={q}")


@pytest.mark.parametrize(("contact", "backrest", "preload"), CASES, ids=CASE_IDS)
def test_linear_output_rows_are_finite_differences_of_the_kinematics(contact, backrest, preload) -> None:
    model = _model(contact, backrest, preload)
    step = 1e-6
    for q, *_ in _random_states(model, seed=6, at_rest=True)[:8]:
        linear = linearize(model, q)
        for output in Output:
            numeric = np.empty(5)
            for j in range(5):
                d = np.zeros(5)
                d[j] = step
                numeric[j] = (_output_of(model, q + d, output) - _output_of(model, q - d, output)) / (2 * step)
            _assert_close(output_row(linear, output), numeric, FD_RTOL, f"output row {output.value} at q={q}")


def test_readable_kinematics_are_time_derivatives_of_paper_eq1() -> None:
    """Readable velocities and accelerations (``outputs``) are d/dt and d2/dt2 of the Eq. (1) positions along
    q(t) = q + q' t + q'' t^2 / 2, and A(q) = sum m G^T G + diag(0, 0, J) with its Jacobians."""
    model = _model(ContactModel.CLIPPED_FORCE, Backrest.MOVING, SeatPreload.EQUAL_COMPRESSION)
    p = model.params
    lengths = (p.lower_body_length, p.trunk_length, p.head_length)
    masses = {Segment.LOWER_BODY: p.lower_body_mass, Segment.TRUNK: p.trunk_mass, Segment.HEAD: p.head_mass}
    rng = np.random.default_rng(8)
    h = 1e-4
    for q, v, *_ in _random_states(model, seed=9)[:10]:
        qdd = rng.uniform(-20.0, 20.0, 5)
        path = {t: _paper_eq1_positions(model, q + v * t + 0.5 * qdd * t * t) for t in (-h, 0.0, h)}
        mass = np.diag([0.0, 0.0, p.lower_body_inertia, p.trunk_inertia, p.head_inertia])
        for segment in Segment:
            position, velocity, acceleration = centre_of_mass_motion(segment, q, v, qdd, lengths)
            _assert_close(position, path[0.0][segment], PATHS_RTOL, f"{segment.value} position")
            numeric_v = (path[h][segment] - path[-h][segment]) / (2 * h)
            numeric_a = (path[h][segment] - 2 * path[0.0][segment] + path[-h][segment]) / (h * h)
            _assert_close(velocity, numeric_v, FD_RTOL, f"{segment.value} velocity")
            _assert_close(acceleration, numeric_a, FD_RTOL, f"{segment.value} acceleration")
            g = centre_of_mass_jacobian(segment, q, lengths)
            mass += masses[segment] * g.T @ g
        _assert_close(mass_matrix(q, model.packed), mass, PATHS_RTOL, "mass matrix from the output Jacobians")


# --- columns by name -----------------------------------------------------------------------------------------


def test_column_constants_follow_the_names() -> None:
    names = list(OUTPUT_COLUMNS)
    assert len(set(names)) == len(names) == N_OUTPUTS
    assert set(COORDINATE_NAMES + VELOCITY_NAMES + ACCELERATION_NAMES) <= set(names)
    constants = {name: value for name, value in vars(integration).items() if name.startswith("COL_")}
    assert constants == {f"COL_{name.upper()}": names.index(name) for name in names}


def test_kernel_writes_the_table_only_through_named_constants() -> None:
    """No hand-numbered column: every ``table[k, column]`` in the kernel source uses a ``COL_`` constant."""
    tree = ast.parse(Path(integration.__file__).read_text(encoding="utf-8"))
    writes = [node for node in ast.walk(tree) if isinstance(node, ast.Subscript)
              and isinstance(node.value, ast.Name) and node.value.id == "table"]
    assert len(writes) >= N_OUTPUTS
    for node in writes:
        assert isinstance(node.slice, ast.Tuple) and len(node.slice.elts) == 2, ast.unparse(node)
        column = node.slice.elts[1]
        assert isinstance(column, ast.Name) and column.id.startswith("COL_"), ast.unparse(node)


_REORDERED = """
import ast, json, math, sys, types
import numpy as np
from seated_occupant.occupant import integration as original
from seated_occupant.occupant.equations import accelerations
from seated_occupant.occupant.model import build_model
from seated_occupant.occupant.outputs import output_values

# The kernel module again, with OUTPUT_COLUMNS reversed in its source (numba is off: plain Python).
tree = ast.parse(open(original.__file__, encoding="utf-8").read())
for node in tree.body:
    if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", "") == "OUTPUT_COLUMNS":
        node.value.elts.reverse()
module = types.ModuleType("reordered_integration")
module.__file__ = original.__file__
exec(compile(tree, original.__file__, "exec"), module.__dict__)
assert module.OUTPUT_COLUMNS == tuple(reversed(original.OUTPUT_COLUMNS))
model = build_model()
q = model.equilibrium.q + np.array([0.002, 0.006, 0.03, -0.02, 0.04])
v = np.array([0.1, -0.2, 0.5, -0.7, 0.9])
y = np.zeros(module.N_STATE)
y[0:5], y[5:10] = q, v
row, dy = np.empty(module.N_OUTPUTS), np.empty(module.N_STATE)
module.outputs_at(y, module.DRIVER_DISPLACEMENT, np.array([0.001, 0.05]), model.packed, np.zeros(3), row, dy)
readable = output_values(model.packed, q, v, accelerations(q, v, 0.001, 0.05, model.packed), 0.001, 0.05, math.nan)
json.dump({name: [float(row[module.COLUMN[name]]), readable[name]] for name in module.OUTPUT_COLUMNS}, sys.stdout)
"""


def test_reordered_columns_keep_their_labels() -> None:
    """The kernel module with ``OUTPUT_COLUMNS`` reversed (numba disabled, so it runs as Python) still writes
    every value under its own name."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    done = subprocess.run([sys.executable, "-c", _REORDERED], capture_output=True, text=True, env=env, timeout=120,
                          check=False)
    assert done.returncode == 0, done.stderr
    pairs = json.loads(done.stdout)
    assert set(pairs) == set(OUTPUT_COLUMNS)
    for name, (written, readable) in pairs.items():
        if math.isnan(readable):
            assert math.isnan(written), name
        else:
            assert written == pytest.approx(readable, rel=PATHS_RTOL, abs=1e-12), name
