"""An occupant ready to simulate: parameters, packed kernel vector and static equilibrium.

Built from parameters; an occupant file is read into a model by
:func:`seated_occupant.io.occupant_file.load_model` (the model core reads no files).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant.errors import SeatedOccupantError
from seated_occupant.occupant.equations import pack_parameters
from seated_occupant.occupant.equilibrium import StaticEquilibrium, free_lengths, solve_equilibrium
from seated_occupant.occupant.parameters import OccupantParameters

if TYPE_CHECKING:
    import numpy as np

__all__ = ["OccupantModel", "build_model"]


@dataclass(frozen=True)
class OccupantModel:
    """Parameters plus what every simulation needs: the packed vector and the static equilibrium."""

    params: OccupantParameters
    packed: np.ndarray
    equilibrium: StaticEquilibrium

    def __post_init__(self) -> None:
        self.packed.flags.writeable = False


def build_model(params: OccupantParameters | None = None) -> OccupantModel:
    """Solve the free lengths and the static equilibrium of ``params`` (default: the paper's subject)."""
    params = OccupantParameters() if params is None else params
    try:
        offsets = free_lengths(params)
        equilibrium = solve_equilibrium(params, offsets)
    except SeatedOccupantError as error:
        if params.source is None:
            raise
        # Found only now, but caused by values of a file: name the file and the line of the key.
        raise type(error)(f"{params.source.where(error.parameters)}: {error}", parameters=error.parameters) from None
    return OccupantModel(params=params, packed=pack_parameters(params, offsets), equilibrium=equilibrium)

