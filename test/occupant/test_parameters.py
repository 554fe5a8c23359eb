"""Occupant parameters (occupant/parameters.py): one table of units and symbols, checked values, immutable."""

from __future__ import annotations

from pathlib import Path

import pytest

from seated_occupant.errors import ParameterError
from seated_occupant.occupant.parameters import PARAMETER_TABLE, OccupantParameters

SHIPPED = Path(__file__).resolve().parents[2] / "config" / "occupant_bae_kang_2018.yaml"


def test_every_table_row_is_a_field_with_a_unit() -> None:
    fields = set(OccupantParameters.__dataclass_fields__)
    for spec in PARAMETER_TABLE:
        assert spec.name in fields and spec.unit and spec.symbol
        # The shipped file documents every parameter with its unit beside it.
        assert any(line.startswith(f"{spec.name}:") and f"# {spec.unit}" in line
                   for line in SHIPPED.read_text().splitlines()), spec.name


def test_seat_springs_must_lie_on_the_lower_body() -> None:
    with pytest.raises(ParameterError, match="must lie on the lower body"):
        OccupantParameters(seat_spring_2_position=0.9)


def test_parameters_are_immutable() -> None:
    p = OccupantParameters()
    with pytest.raises(AttributeError):
        p.trunk_mass = 1.0  # type: ignore[misc]


def test_angle_error_also_states_degrees() -> None:
    with pytest.raises(ParameterError, match="60 to 160 deg"):
        OccupantParameters(backrest_angle=111.0)


def test_docs_document_every_parameter_with_its_unit() -> None:
    reference = (Path(__file__).resolve().parents[2] / "docs" / "occupant.md").read_text(encoding="utf-8")
    rows = {line.split("|")[1].strip().strip("`"): line for line in reference.splitlines() if line.startswith("| `")}
    for spec in PARAMETER_TABLE:
        assert spec.name in rows, spec.name
        cells = [c.strip() for c in rows[spec.name].split("|")]
        assert cells[2] == spec.unit and cells[3] == spec.symbol, spec.name
