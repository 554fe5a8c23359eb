"""The 5-DOF seated-occupant model of Bae & Kang (2018): pure numpy/scipy/numba, no ROS.

Modules:
    parameters: the typed parameter set (one table of units and ranges), built from a mapping.
    equations: A(q) q'' = b from the Lagrangian; kernels: the compiled hot path of the same.
    equilibrium: free lengths and the static equilibrium; model: an occupant ready to simulate.
    linear: M, C, K, Cb, Kb, modes and frequency responses (the STH).
    integration, stepper: the Rosenbrock-W kernel, streaming and offline simulation.
    reference: tight-tolerance scipy solutions of the same equations, for tests and benchmarks.

Typical use::

    from seated_occupant.occupant import build_model, OccupantStepper, linearize, natural_modes
    model = build_model()                       # the shipped occupant, at its static equilibrium
    print(natural_modes(linearize(model)).frequencies_hz)

The model core reads no files: an occupant YAML file is read by ``seated_occupant.io.occupant_file``
(``load_occupant``, ``load_model``; they were ``occupant.load_occupant`` and ``occupant.load_model``).

The names below are imported on first use (module ``__getattr__``): importing
``seated_occupant.occupant.parameters`` alone does not load numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seated_occupant._lazy import lazy_exports

if TYPE_CHECKING:
    from seated_occupant.occupant.linear import Output, frequency_response, linearize, natural_modes, response_peak
    from seated_occupant.occupant.model import OccupantModel, build_model
    from seated_occupant.occupant.parameters import Backrest, ContactModel, OccupantParameters, SeatPreload
    from seated_occupant.occupant.stepper import (
        InputKind,
        OccupantStepper,
        Response,
        StepperSettings,
        simulate_base_acceleration,
        simulate_base_displacement,
    )

_HOMES = {
    "linear": ("Output", "frequency_response", "linearize", "natural_modes", "response_peak"),
    "model": ("OccupantModel", "build_model"),
    "parameters": ("Backrest", "ContactModel", "OccupantParameters", "SeatPreload"),
    "stepper": ("InputKind", "OccupantStepper", "Response", "StepperSettings", "simulate_base_acceleration",
                "simulate_base_displacement"),
}
__all__ = [
    "Backrest",
    "ContactModel",
    "InputKind",
    "OccupantModel",
    "OccupantParameters",
    "OccupantStepper",
    "Output",
    "Response",
    "SeatPreload",
    "StepperSettings",
    "build_model",
    "frequency_response",
    "linearize",
    "natural_modes",
    "response_peak",
    "simulate_base_acceleration",
    "simulate_base_displacement",
]


__getattr__, __dir__ = lazy_exports(__name__, globals(), _HOMES)
