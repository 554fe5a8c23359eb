"""The package's numeric equations of motion equal an independent symbolic derivation from the Lagrangian.

``tools/derive_equations.py`` derives ``A(q) q'' = b(q, q', zb, zb')`` with sympy from the paper's Eqs. (1)-(4)
and the Appendix A.2 deflections, without the package's equation code. Here the package's readable
equations (``equations.mass_matrix``, ``generalized_forces``, ``accelerations``) and the compiled hot path
(``kernels.fast_accelerations``) are compared with it on random states, for a fixed and a moving backrest,
with the paper's parameters and with perturbed ones (so that equal pairs such as k1 = k2 or k3 = k4 cannot
hide a swapped index). The unilateral seat contact is checked against the symbolic equations with the
released element removed.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sympy", reason="sympy is needed for the symbolic derivation (tools/derive_equations.py)")

from seated_occupant.occupant.equations import (
    accelerations,
    element_state,
    generalized_forces,
    mass_matrix,
    pack_parameters,
)
from seated_occupant.occupant.equilibrium import free_lengths
from seated_occupant.occupant.kernels import fast_accelerations
from seated_occupant.occupant.parameters import Backrest, ContactModel, OccupantParameters

TOOL = Path(__file__).resolve().parents[2] / "tools" / "derive_equations.py"
RTOL = 1e-10
N_STATES = 20


def _load_tool():
    name = "derive_equations"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


derive_equations = _load_tool()


def _perturbed(params: OccupantParameters, rng: np.random.Generator) -> OccupantParameters:
    """Every inertia, length, stiffness and damping scaled by a random factor in [0.75, 1.25]."""
    changes = {}
    for _, name in derive_equations.PARAMETER_NAMES:
        if name in ("seat_pan_angle", "backrest_angle", "head_angle", "gravity"):
            continue
        changes[name] = getattr(params, name) * rng.uniform(0.75, 1.25)
    changes["seat_spring_1_position"] = 0.15 * changes["lower_body_length"]
    changes["seat_spring_2_position"] = 0.8 * changes["lower_body_length"]
    changes["seat_pan_angle"] = params.seat_pan_angle + np.radians(rng.uniform(-3, 3))
    changes["backrest_angle"] = params.backrest_angle + np.radians(rng.uniform(-3, 3))
    changes["head_angle"] = params.head_angle + np.radians(rng.uniform(-3, 3))
    return params.replace(**changes)


def _random_state(params: OccupantParameters, rng: np.random.Generator, *, dz: float = 0.03):
    """q near the posture (+-3 cm, +-5 deg), random velocities and base input."""
    q = np.array([0.0, 0.0, *params.posture])
    q += np.concatenate([rng.uniform(-dz, dz, 2), np.radians(rng.uniform(-5.0, 5.0, 3))])
    v = np.concatenate([rng.uniform(-0.5, 0.5, 2), rng.uniform(-2.0, 2.0, 3)])
    return q, v, rng.uniform(-0.02, 0.02), rng.uniform(-0.3, 0.3)


def _assert_close(actual: np.ndarray, expected: np.ndarray, rtol: float, what: str) -> None:
    """Elementwise agreement to ``rtol`` of the largest entry (entries may cancel to near zero)."""
    scale = float(np.max(np.abs(expected)))
    err = float(np.max(np.abs(np.asarray(actual) - expected)))
    assert err <= rtol * scale, f"{what}: max error {err:.3e} > {rtol:g} x {scale:.3e}\n{actual}\n{expected}"


def _setup(backrest: Backrest, perturb: bool, seed: int, contact: ContactModel = ContactModel.BILATERAL):
    rng = np.random.default_rng(seed)
    params = OccupantParameters(contact_model=contact, backrest=backrest)
    if perturb:
        params = _perturbed(params, rng)
    offsets = free_lengths(params) + rng.normal(0.0, 2e-3, 6)
    return rng, params, offsets, pack_parameters(params, offsets)


@pytest.mark.parametrize("perturb", [False, True], ids=["paper", "perturbed"])
@pytest.mark.parametrize("backrest", [Backrest.FIXED, Backrest.MOVING], ids=["fixed", "moving"])
def test_bilateral_equations_equal_symbolic_derivation(backrest: Backrest, perturb: bool) -> None:
    sym_a, sym_b = derive_equations.lambdified_equations(backrest is Backrest.MOVING)
    rng, params, offsets, packed = _setup(backrest, perturb, seed=11 + 2 * perturb + (backrest is Backrest.MOVING))
    pvec = derive_equations.parameter_values(params)
    qdd_fast, seat = np.empty(5), np.empty(4)
    for _ in range(N_STATES):
        q, v, zb, zbd = _random_state(params, rng)
        a_ref = sym_a(q, pvec)
        b_ref = sym_b(q, v, zb, zbd, pvec, offsets)
        _assert_close(mass_matrix(q, packed), a_ref, RTOL, f"mass matrix at q={q}")
        _assert_close(generalized_forces(q, v, zb, zbd, packed), b_ref, RTOL, f"generalized forces at q={q}, v={v}")
        qdd = accelerations(q, v, zb, zbd, packed)
        assert fast_accelerations(q, v, zb, zbd, packed, qdd_fast, seat)
        _assert_close(qdd_fast, qdd, RTOL, "fast_accelerations vs accelerations")
        _assert_close(qdd, np.linalg.solve(a_ref, b_ref), 1e-8, "accelerations vs symbolic A^-1 b")


def _seat_forces_symbolic(sym_b, q, v, zb, zbd, params, offsets) -> np.ndarray:
    """Tension-positive forces of seat elements 1, 2 from the symbolic b: dd(delta_e)/dzh = 1, so the
    element's share of b[1] (z_h) is minus its force."""
    full = sym_b(q, v, zb, zbd, derive_equations.parameter_values(params), offsets)
    forces = []
    for e in (1, 2):
        removed = derive_equations.parameter_values(
            params, **{f"seat_spring_{e}_stiffness": 0.0, f"seat_damper_{e}": 0.0})
        forces.append(-(full[1] - sym_b(q, v, zb, zbd, removed, offsets)[1]))
    return np.array(forces)


@pytest.mark.parametrize("backrest", [Backrest.FIXED, Backrest.MOVING], ids=["fixed", "moving"])
def test_clipped_contact_releases_a_pulling_seat_element(backrest: Backrest) -> None:
    """With CLIPPED_FORCE a seat element whose spring + damper would pull exerts no force: the package's b
    equals the symbolic b with that element's k and c set to zero (and the full symbolic b otherwise)."""
    sym_a, sym_b = derive_equations.lambdified_equations(backrest is Backrest.MOVING)
    rng, params, offsets, packed = _setup(backrest, False, seed=5, contact=ContactModel.CLIPPED_FORCE)
    seen: dict[tuple[bool, bool], int] = {}
    qdd_fast, seat = np.empty(5), np.empty(4)
    for _ in range(400):
        q, v, zb, zbd = _random_state(params, rng, dz=0.012)
        v *= 0.2
        forces = _seat_forces_symbolic(sym_b, q, v, zb, zbd, params, offsets)
        if np.any(np.abs(forces) < 1.0):  # too close to the switch to be unambiguous
            continue
        pulling = (bool(forces[0] > 0.0), bool(forces[1] > 0.0))
        if seen.get(pulling, 0) >= 3:
            continue
        seen[pulling] = seen.get(pulling, 0) + 1
        removed = {}
        for e, pull in zip((1, 2), pulling, strict=True):
            if pull:
                removed.update({f"seat_spring_{e}_stiffness": 0.0, f"seat_damper_{e}": 0.0})
        b_ref = sym_b(q, v, zb, zbd, derive_equations.parameter_values(params, **removed), offsets)
        _assert_close(generalized_forces(q, v, zb, zbd, packed), b_ref, RTOL,
                      f"clipped generalized forces, seat elements pulling {pulling}")
        *_, force, contact = element_state(q, v, zb, zbd, packed)
        for e, pull in enumerate(pulling):
            assert bool(contact[e]) is not pull, f"seat element {e + 1}: contact flag {contact[e]}, pulling {pull}"
            if pull:
                assert force[e] == 0.0
            else:
                assert force[e] == pytest.approx(forces[e], rel=1e-9)
        assert fast_accelerations(q, v, zb, zbd, packed, qdd_fast, seat)
        _assert_close(qdd_fast, accelerations(q, v, zb, zbd, packed), RTOL, "clipped fast_accelerations")
        _assert_close(seat[:2], np.where(pulling, 0.0, forces), 1e-9, "fast_accelerations seat forces")
        np.testing.assert_array_equal(seat[2:], np.where(pulling, 0.0, 1.0))
    for case in [(True, False), (False, True), (True, True), (False, False)]:
        assert seen.get(case, 0) > 0, f"no random state with seat elements pulling {case}; seen {seen}"


def test_paper_typos_confirmed() -> None:
    """The derivation confirms exactly the printed misprints of docs/model.md section 1 (and the Cb/Kb sign)."""
    findings = derive_equations.compare_with_paper(False)
    keys = sorted(f.split(":")[0] for f in findings)
    assert keys == sorted(["A15", "B4", "C14", "C24", "K14", "K24", "Cb2", "Cb3", "Kb2", "Kb3"]), findings
