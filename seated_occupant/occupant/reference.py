"""Tight-tolerance reference solutions with scipy's adaptive solvers, for tests and benchmarks.

They integrate exactly the state equation of :mod:`.integration` (same base conditioning, same
first-order hold of the input between samples) with ``scipy.integrate.solve_ivp``, one sample interval
at a time (the input is linear inside an interval and kinks at the samples). A solver failure raises
:class:`~seated_occupant.errors.SolverError`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np
from scipy.integrate import solve_ivp

from seated_occupant.errors import SolverError
from seated_occupant.occupant import integration as kernel
from seated_occupant.occupant.integration import DRIVER_ACCELERATION, DRIVER_DISPLACEMENT, N_OUTPUTS, N_STATE
from seated_occupant.occupant.stepper import InputKind, Response, StepperSettings, _jacobian

if TYPE_CHECKING:
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["reference_base_acceleration", "reference_base_displacement"]


def _solve(model: OccupantModel, driver: int, stamps: np.ndarray, inputs: np.ndarray, hp: np.ndarray, *,
           method: str, rtol: float, atol: float) -> Response:
    packed = model.packed
    y0 = np.zeros(N_STATE)
    y0[0:5] = model.equilibrium.q
    dy = np.empty(N_STATE)
    u = np.zeros(2)
    n_inputs = 1 if driver == DRIVER_ACCELERATION else 2
    # The input is linear within a sample interval and has a kink at every sample, so each interval is a
    # separate smooth initial-value problem: restarting there is far cheaper than making one adaptive
    # solve step across kinks at tight tolerance.
    segment: dict[str, Any] = {"t0": 0.0, "dt": 1.0, "u0": np.zeros(2), "du": np.zeros(2)}

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        fraction = (t - segment["t0"]) / segment["dt"]
        for c in range(n_inputs):
            u[c] = segment["u0"][c] + fraction * segment["du"][c]
        status = kernel.state_derivative(y, driver, u, packed, hp, dy)
        if status != kernel.STATUS_OK:
            msg = f"reference solution: singular configuration at t = {t!r} s"
            raise SolverError(msg)
        return cast("np.ndarray", dy.copy())

    jac = _jacobian(model, driver, hp)
    options: dict[str, object] = {"rtol": rtol, "atol": atol}
    if method in ("Radau", "BDF", "LSODA"):
        options["jac"] = lambda t, y: jac  # the equilibrium Jacobian: good enough for Newton iterations
    states = np.empty((stamps.size, N_STATE))
    states[0] = y0
    y = y0
    for k in range(1, stamps.size):
        segment["t0"], segment["dt"] = float(stamps[k - 1]), float(stamps[k] - stamps[k - 1])
        segment["u0"], segment["du"] = inputs[k - 1], inputs[k] - inputs[k - 1]
        solution = solve_ivp(rhs, (float(stamps[k - 1]), float(stamps[k])), y, method=method, **options)
        if not solution.success:
            msg = f"reference solution ({method}) in the interval ending at {float(stamps[k])!r} s: {solution.message}"
            raise SolverError(msg)
        y = solution.y[:, -1]
        states[k] = y
    table = np.empty((stamps.size, N_OUTPUTS))
    for k in range(stamps.size):
        for c in range(n_inputs):
            u[c] = inputs[k, c]
        kernel.outputs_at(states[k].copy(), driver, u, packed, hp, table[k], dy)
    return Response(stamps=stamps.copy(), table=table)


def reference_base_acceleration(model: OccupantModel, stamps_s: np.ndarray, vertical: np.ndarray, *,
                                settings: StepperSettings | None = None, method: str = "Radau",
                                rtol: float = 1e-10, atol: float = 1e-12) -> Response:
    """Reference for :func:`~seated_occupant.occupant.stepper.simulate_base_acceleration` (same input model)."""
    settings = StepperSettings() if settings is None else settings
    stamps = np.asarray(stamps_s, dtype=float)
    inputs = np.zeros((stamps.size, 2))
    gravity = model.params.gravity if settings.input_kind is InputKind.SPECIFIC_FORCE else 0.0
    inputs[:, 0] = np.asarray(vertical, dtype=float) - gravity
    hp = kernel.butterworth3_coefficients(settings.highpass_hz)
    return _solve(model, DRIVER_ACCELERATION, stamps, inputs, hp, method=method, rtol=rtol, atol=atol)


def reference_base_displacement(model: OccupantModel, stamps_s: np.ndarray, displacement_m: np.ndarray,
                                velocity_m_s: np.ndarray, *, method: str = "Radau", rtol: float = 1e-10,
                                atol: float = 1e-12) -> Response:
    """Reference for :func:`~seated_occupant.occupant.stepper.simulate_base_displacement`."""
    stamps = np.asarray(stamps_s, dtype=float)
    inputs = np.column_stack([np.asarray(displacement_m, dtype=float), np.asarray(velocity_m_s, dtype=float)])
    return _solve(model, DRIVER_DISPLACEMENT, stamps, inputs, np.zeros(3), method=method, rtol=rtol, atol=atol)
