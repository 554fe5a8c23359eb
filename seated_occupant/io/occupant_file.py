"""Occupant parameter files: read (:func:`load_occupant`, :func:`load_model`) and written (:func:`occupant_yaml`).

The model core (:mod:`seated_occupant.occupant`) reads no files: it builds parameters from a mapping
(:func:`~seated_occupant.occupant.parameters.occupant_from_mapping`), and this module gives it the mapping of
a file read by YAML 1.2 rules (:mod:`.yaml12`) with the line of every key, so that its messages name the
file and the line. An occupant is a file or the name of a shipped occupant
(:func:`~seated_occupant.occupant.shipped.resolve_occupant_file`).

Written files have their keys in the order of :data:`~seated_occupant.occupant.parameters.PARAMETER_TABLE`,
each with its unit and the paper's symbol as a comment; floats written with ``repr`` so they read back
exactly. Imports no numba (:func:`load_model` loads the model's kernels when called).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.io.yaml12 import read_flat_mapping
from seated_occupant.occupant.parameters import (
    PARAMETER_TABLE,
    OccupantParameters,
    ParameterSource,
    occupant_from_mapping,
)
from seated_occupant.occupant.shipped import resolve_occupant_file, shipped_occupant_file

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.occupant.model import OccupantModel

__all__ = ["load_model", "load_occupant", "occupant_yaml", "write_occupant_yaml"]


def load_occupant(occupant: str | Path) -> OccupantParameters:
    """Load and validate one occupant: a YAML file (a flat mapping, SI units, read by YAML 1.2 rules) or the
    name of a shipped occupant (``bae_kang_2018``, ``iso5982_mean``; see :mod:`seated_occupant.occupant.shipped`).

    Raises:
        ConfigFileError: not a shipped name and no such file (the message lists the shipped names), or the
            file cannot be read or is not a flat YAML mapping (message names file and line).
        ParameterError: a key or value is wrong (message names the file, line, key, value and allowed range).
    """
    path = resolve_occupant_file(occupant)
    mapping = read_flat_mapping(path, what="occupant file")
    source = ParameterSource(file=str(path), lines=mapping.lines, first_line=mapping.first_line)
    return occupant_from_mapping(mapping.values, source=source)


def load_model(occupant: str | Path | None = None) -> OccupantModel:
    """Load an occupant (:func:`load_occupant`; None: the shipped default) and build its model."""
    from seated_occupant.occupant.model import build_model

    return build_model(load_occupant(shipped_occupant_file() if occupant is None else occupant))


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
