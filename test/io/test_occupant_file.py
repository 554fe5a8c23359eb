"""Occupant parameter files (io/occupant_file.py): the shipped file is the paper's subject; every bad input
gets a clear error naming the file and line."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from seated_occupant.errors import ConfigFileError, ParameterError
from seated_occupant.io.occupant_file import load_occupant
from seated_occupant.occupant.parameters import (
    Backrest,
    OccupantParameters,
    default_occupant_file,
)

SHIPPED = Path(__file__).resolve().parents[2] / "config" / "occupant_bae_kang_2018.yaml"


def test_shipped_file_is_the_paper_subject_in_si_units() -> None:
    p = load_occupant(SHIPPED)
    # Table 1 (kg, kg m^2, mm -> m) and Table 3 (kN -> N), posture in degrees -> rad.
    assert (p.lower_body_mass, p.trunk_mass, p.head_mass) == (10.49, 33.98, 6.67)
    assert (p.lower_body_inertia, p.trunk_inertia, p.head_inertia) == (0.23, 2.05, 0.03)
    assert p.trunk_length == pytest.approx(598.60e-3) and p.lower_body_length == pytest.approx(571.70e-3)
    assert p.seat_spring_2_position == pytest.approx(459.80e-3) and p.backrest_spring_4_position == pytest.approx(
        478.9e-3
    )
    assert p.seat_spring_1_stiffness == 66.60e3 and p.backrest_spring_3_stiffness == 95.54e3
    assert p.hip_torsional_stiffness == 1.42e3 and p.neck_torsional_stiffness == 1.12e3
    assert p.seat_damper_1 == 0.89e3 and p.backrest_damper_4 == 0.94e3
    assert p.hip_torsional_damper == 300.0 and p.neck_torsional_damper == 200.0
    assert [math.degrees(a) for a in p.posture] == pytest.approx([12.0, 111.0, 100.0])
    assert p.backrest is Backrest.MOVING
    assert p == OccupantParameters()


def test_default_file_is_found() -> None:
    assert load_occupant(default_occupant_file()) == OccupantParameters()


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "occupant.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _replace_line(key: str, value: str) -> str:
    lines = SHIPPED.read_text(encoding="utf-8").splitlines()
    return "\n".join(f"{key}: {value}" if line.startswith(f"{key}:") else line for line in lines) + "\n"


@pytest.mark.parametrize(("key", "value", "expected"), [
    ("trunk_mass", "-1.0", "expected a finite number in"),
    ("head_mass", "0", "expected a finite number in"),
    ("lower_body_inertia", ".nan", "expected a finite number in"),
    ("seat_spring_1_stiffness", "'stiff'", "expected a number"),
    ("trunk_length", "true", "expected a number"),
    ("backrest_angle", "3.5", "expected a finite number in"),
    ("seat_pan_angle", "-1.0", "expected a finite number in"),
    ("contact_model", "sticky", "expected one of"),
    ("backrest", "tilting", "expected one of"),
])
def test_bad_value_names_key_value_and_allowed(tmp_path: Path, key: str, value: str, expected: str) -> None:
    path = _write(tmp_path, _replace_line(key, value))
    with pytest.raises(ParameterError) as info:
        load_occupant(path)
    message = str(info.value)
    assert key in message and expected in message and str(path) in message


def test_missing_key(tmp_path: Path) -> None:
    text = "\n".join(line for line in SHIPPED.read_text().splitlines() if not line.startswith("head_inertia:"))
    with pytest.raises(ParameterError, match="missing parameter 'head_inertia'"):
        load_occupant(_write(tmp_path, text))


def test_unknown_key(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="unknown parameter 'neck_lenght'"):
        load_occupant(_write(tmp_path, SHIPPED.read_text() + "neck_lenght: 0.1\n"))


def test_malformed_yaml_names_file_and_line(tmp_path: Path) -> None:
    text = SHIPPED.read_text().replace("trunk_mass:", "trunk_mass: [33.98", 1)
    path = _write(tmp_path, text)
    with pytest.raises(ConfigFileError) as info:
        load_occupant(path)
    assert str(path) in str(info.value) and "line" in str(info.value)
    assert info.value.__cause__ is None  # no traceback from deep inside the YAML parser


def test_missing_file_and_non_mapping(tmp_path: Path) -> None:
    with pytest.raises(ConfigFileError, match="cannot be read"):
        load_occupant(tmp_path / "absent.yaml")
    with pytest.raises(ConfigFileError, match="expected a mapping"):
        load_occupant(_write(tmp_path, "- 1\n- 2\n"))


def test_name_is_required(tmp_path: Path) -> None:
    text = "\n".join(line for line in SHIPPED.read_text().splitlines() if not line.startswith("name:"))
    with pytest.raises(ParameterError, match="missing parameter 'name'"):
        load_occupant(_write(tmp_path, text))


def test_duplicate_key_names_the_line(tmp_path: Path) -> None:
    text = SHIPPED.read_text() + "head_mass: 60\n"
    with pytest.raises(ConfigFileError, match=r"line \d+: key 'head_mass' is given twice"):
        load_occupant(_write(tmp_path, text))


def test_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "occupant.yaml"
    path.write_bytes(b"\x7fELF\x02\x01\x01\x00\xff\xfe\x00")
    with pytest.raises(ConfigFileError, match="not a UTF-8 text file"):
        load_occupant(path)


# --- YAML 1.2: what a person writes is what is read ------------------------------------------------------

def _line_of(key: str) -> int:
    lines = SHIPPED.read_text(encoding="utf-8").splitlines()
    return next(i for i, line in enumerate(lines, start=1) if line.startswith(f"{key}:"))


@pytest.mark.parametrize(("key", "written", "read"), [
    ("head_mass", "010", 10.0),  # YAML 1.1: octal 8
    ("seat_spring_1_stiffness", "1e7", 1e7),  # YAML 1.1: text
    ("head_inertia", "1e-2", 0.01),
    ("trunk_mass", "+33.98", 33.98),
    ("backrest_spring_3_stiffness", "0x10", 16.0),
])
def test_numbers_follow_yaml_1_2(tmp_path: Path, key: str, written: str, read: float) -> None:
    assert getattr(load_occupant(_write(tmp_path, _replace_line(key, written))), key) == read


@pytest.mark.parametrize(("written", "shown"), [("1:30", "'1:30' (a str)"),  # YAML 1.1: 90
                                                ("1_000", "'1_000' (a str)"),
                                                ("'33.98'", "'33.98' (a str)")])
def test_what_is_not_a_yaml_1_2_number_is_text(tmp_path: Path, written: str, shown: str) -> None:
    path = _write(tmp_path, _replace_line("trunk_mass", written))
    with pytest.raises(ParameterError) as caught:
        load_occupant(path)
    assert str(caught.value) == (f"occupant file {str(path)!r} line {_line_of('trunk_mass')}: occupant parameter "
                                 f"'trunk_mass': {shown}, expected a number in kg")


def test_every_key_error_names_file_and_line(tmp_path: Path) -> None:
    path = _write(tmp_path, _replace_line("head_mass", "600"))
    with pytest.raises(ParameterError, match=rf"line {_line_of('head_mass')}: occupant parameter 'head_mass': 600 kg"):
        load_occupant(path)
    unknown = _write(tmp_path, SHIPPED.read_text() + "neck_lenght: 0.1\n")
    n_lines = len(SHIPPED.read_text().splitlines())
    with pytest.raises(ParameterError, match=rf"line {n_lines + 1}: unknown parameter 'neck_lenght'; did you mean"):
        load_occupant(unknown)
    text = "\n".join(line for line in SHIPPED.read_text().splitlines() if not line.startswith("head_inertia:"))
    with pytest.raises(ParameterError, match=r"occupant.yaml' line \d+: missing parameter 'head_inertia'"):
        load_occupant(_write(tmp_path, text))


def test_errors_found_after_loading_name_file_and_line(tmp_path: Path) -> None:
    from seated_occupant.occupant.model import build_model

    path = _write(tmp_path, _replace_line("gravity", "0"))
    params = load_occupant(path)  # valid on its own: gravity may be 0 ...
    with pytest.raises(ParameterError) as caught:
        build_model(params)  # ... but not with equal seat compression
    message = str(caught.value)
    assert message.startswith(f"occupant file {str(path)!r} line {_line_of('gravity')}:") and "gravity 0" in message
    assert "unstressed_at_posture" in message
    spring = _write(tmp_path, _replace_line("seat_spring_2_position", "0.9"))
    with pytest.raises(ParameterError, match=rf"line {_line_of('seat_spring_2_position')}: .*lie on the lower body"):
        load_occupant(spring)


@pytest.mark.parametrize(("text", "fragment"), [
    ("[1, 2]: 3\n", "line 1: a list as a key, expected a parameter name"),
    ("{a: 1}: 3\n", "line 1: a mapping as a key"),
    ("trunk_mass: [1, 2]\n", "line 1: key 'trunk_mass': a list, expected a single value"),
    ("a: &x 1\nb: *x\n", "line 2: alias *x, expected a plain value"),
    ("trunk_mass: !!binary aGVsbG8=\n", "line 1: tag 'tag:yaml.org,2002:binary', expected a plain value"),
    ("", "an empty file, expected a mapping"),
])
def test_structures_that_are_not_a_flat_mapping(tmp_path: Path, text: str, fragment: str) -> None:
    with pytest.raises(ConfigFileError) as caught:
        load_occupant(_write(tmp_path, text))
    assert fragment in str(caught.value) and "\n" not in str(caught.value)


def test_an_alias_bomb_is_refused_at_once(tmp_path: Path) -> None:
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    lines += [f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]" for i in range(8)]
    bomb = _write(tmp_path, "\n".join(lines) + "\ntrunk_mass: *i\n")  # 9^9 (387 million) strings when expanded
    with pytest.raises(ConfigFileError, match="line 2: alias \\*a, expected a plain value") as caught:
        load_occupant(bomb)
    assert len(str(caught.value)) < 300


def test_huge_and_long_values_are_cut_in_messages(tmp_path: Path) -> None:
    path = _write(tmp_path, _replace_line("trunk_mass", "9" * 400))
    with pytest.raises(ParameterError) as caught:
        load_occupant(path)
    assert "an integer of 400 digits, expected a finite number in (0, 500] kg" in str(caught.value)
    path = _write(tmp_path, _replace_line("name", "x" * 5000))
    params = load_occupant(path)
    assert params.name == "x" * 5000
    with pytest.raises(ParameterError) as caught:
        load_occupant(_write(tmp_path, _replace_line("contact_model", "y" * 5000)))
    assert "(5002 characters)" in str(caught.value) and len(str(caught.value)) < 400
