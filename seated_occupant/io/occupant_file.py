"""Writing an occupant parameter file that :func:`~seated_occupant.occupant.parameters.load_occupant` reads.

Keys in the order of :data:`~seated_occupant.occupant.parameters.PARAMETER_TABLE`, each with its unit and
the paper's symbol as a comment; floats written with ``repr`` so they read back exactly.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.occupant.parameters import PARAMETER_TABLE, OccupantParameters

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["occupant_yaml", "write_occupant_yaml"]


def occupant_yaml(params: OccupantParameters, *, comments: Sequence[str] = ()) -> str:
    """The YAML text of ``params`` with ``comments`` (one per line) at the top."""
    lines = [f"# {c}" for c in comments]
    mapping = params.to_mapping()
    lines.append(f"name: {json.dumps(mapping['name'])}")  # a JSON string is a YAML string
    for spec in PARAMETER_TABLE:
        value = float(mapping[spec.name])
        note = f"{spec.unit}, {spec.symbol}"
        if spec.unit == "rad":
            note += f", {math.degrees(value):.6g} deg"
        lines.append(f"{spec.name}: {value!r}  # {note}")
    for key in ("contact_model", "backrest", "seat_preload"):
        lines.append(f"{key}: {mapping[key]}")
    return "\n".join(lines) + "\n"


def write_occupant_yaml(params: OccupantParameters, path: str | Path, *, comments: Sequence[str] = ()) -> Path:
    """Write ``params`` to ``path`` (see :func:`occupant_yaml`)."""
    file = Path(path)
    file.write_text(occupant_yaml(params, comments=comments), encoding="utf-8")
    return file
