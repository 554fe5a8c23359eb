"""The header of a CSV acceleration record: where it is, its delimiter, and which columns hold time and axes
(private to :mod:`seated_occupant.io.records`, whose docstring states the rules). Light: no numpy.
"""

from __future__ import annotations

import csv
import re
from typing import TYPE_CHECKING

from seated_occupant import _checks
from seated_occupant.comfort.axes import Axis
from seated_occupant.errors import RecordFormatError
from seated_occupant.io.record_units import TIME_NAME_UNIT, split_unit

if TYPE_CHECKING:
    from collections.abc import Mapping
    from pathlib import Path

_TIME_NAMES = {"t", "time", "time_s", "times", "timestamp", "stamp", "seconds", "sec", "secs"}
_AXIS_PATTERN = re.compile(r"(?:.*[_.\s\-/])?(?:a|acc|accel|acceleration)?[_.\s\-]?([xyz])")
# Names that end in x/y/z but are not linear acceleration (IMU logs carry them beside it).
_NOT_ACCELERATION = re.compile(r"gyr|ang|omega|rot|mag|vel|pos|quat|orient|euler|rate")


def cut(value: object) -> str:
    """A header or name for a message, cut to a readable length."""
    return _checks.describe(value, limit=200)


def normalise(name: str) -> str:
    """A column name in lower case without its unit."""
    return split_unit(name.strip().lower())[0]


def is_time_name(name: str) -> bool:
    """Whether a column name names time (``t``, ``time [ms]``, ``stamp_s``...)."""
    base = normalise(name)
    return base in _TIME_NAMES or base.startswith("time") or bool(
        TIME_NAME_UNIT.match(base) and base.rsplit("_", 1)[0] in _TIME_NAMES)


def is_number(text: str) -> bool:
    """Whether a header cell is a number (then the first line is data, not a header)."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def header_line(path: Path, text: str) -> tuple[int, str]:
    """(0-based index, text) of the first line that is neither blank nor a comment."""
    start, index = 0, 0
    while start < len(text):  # line by line without copying the text (it may be a 1 GB file)
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        line = text[start:end].strip()
        if line and not line.startswith("#"):
            return index, line
        start, index = end + 1, index + 1
    raise RecordFormatError(f"{path}:1: no header line; expected a line naming the columns")


def delimiter(header: str) -> str | None:
    """The delimiter the header line uses: comma, semicolon, tab, or None for whitespace."""
    for candidate in (",", ";", "\t"):
        if candidate in header:
            return candidate
    return None  # whitespace


def split(line: str, delimiter: str | None) -> list[str]:
    """The fields of one line (CSV quoting with a delimiter, runs of whitespace without)."""
    if delimiter is None:
        return line.split()
    return next(csv.reader([line], delimiter=delimiter))


def find_column(header: list[str], name: str, path: Path, line: int, what: str) -> int:
    """The index of the column named ``name``; RecordFormatError naming the header otherwise."""
    for i, field in enumerate(header):
        if field.strip() == name:
            return i
    raise RecordFormatError(f"{path}:{line}: no column {cut(name)} for {what}; the header has {cut(header)}")


def find_columns(header: list[str], path: Path, line: int, time_column: str | None, want_time: bool,
                 axis_columns: Mapping[Axis, str] | None) -> tuple[int | None, dict[Axis, int]]:
    """(time column index or None, axis -> column index), found by name or as given (see the records module)."""
    time_index = None
    if time_column is not None:
        time_index = find_column(header, time_column, path, line, "time")
    elif want_time or axis_columns is None:
        found = [i for i, f in enumerate(header) if is_time_name(f)]
        if len(found) > 1 and want_time:
            raise RecordFormatError(
                f"{path}:{line}: several time columns {[header[i] for i in found]}; name the one to use",
                parameters=("time_column",))
        time_index = found[0] if found else None
        if want_time and time_index is None:
            raise RecordFormatError(
                f"{path}:{line}: no time column (looked for {sorted(_TIME_NAMES)}) in header {cut(header)}; "
                "name the time column or give the sample rate", parameters=("time_column", "sample_rate_hz"))
    if axis_columns:
        return time_index, {a: find_column(header, n, path, line, f"axis {a.value}") for a, n in axis_columns.items()}
    axes: dict[Axis, list[int]] = {}
    for i, field in enumerate(header):
        match = _AXIS_PATTERN.fullmatch(normalise(field))
        if i != time_index and match and not _NOT_ACCELERATION.search(normalise(field)):
            axes.setdefault(Axis(match.group(1)), []).append(i)
    ambiguous = {a.value: [header[i] for i in idx] for a, idx in axes.items() if len(idx) > 1}
    if ambiguous:
        raise RecordFormatError(f"{path}:{line}: ambiguous axis columns {cut(ambiguous)}; map columns to axes",
                                parameters=("axis_columns",))
    if not axes:
        raise RecordFormatError(
            f"{path}:{line}: no axis column recognised in header {cut(header)}; map columns to axes",
            parameters=("axis_columns",))
    return time_index, {a: idx[0] for a, idx in sorted(axes.items(), key=lambda kv: kv[1][0])}


def check_mapping(path: Path, line: int, header: list[str], time_index: int | None,
                  axis_index: Mapping[Axis, int]) -> None:
    """One column per axis, and never the time column as an axis."""
    by_column: dict[int, list[str]] = {}
    for axis, index in axis_index.items():
        by_column.setdefault(index, []).append(axis.value)
    for index, axes in by_column.items():
        if len(axes) > 1:
            raise RecordFormatError(
                f"{path}:{line}: column {header[index]!r} is given for axes {', '.join(axes)}, expected one column "
                "per axis", parameters=("axis_columns",))
        if index == time_index:
            raise RecordFormatError(
                f"{path}:{line}: column {header[index]!r} is the time column and axis {axes[0]}, expected an "
                "acceleration column for the axis", parameters=("axis_columns", "time_column"))
