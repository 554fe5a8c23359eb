"""Reading acceleration records from CSV files.

Format: optional ``#`` comment lines, one header line naming the columns, then one row per sample.
The delimiter (comma, semicolon, tab or whitespace) is taken from the header line. Columns:

* a time column (found by name: ``t``, ``time``, ``time_s``, ``time_ms``, ``timestamp``, ``stamp``,
  ``seconds``, ``sec``...), or a fixed sample rate given by the caller (then a time column, if any, is
  ignored);
* one to three axis columns, mapped explicitly (``axis_columns``) or found by name: ``x``/``ax``/
  ``acc_x``/``accel_x``/``seat_x``... (a name ending in a separator and the axis letter, or the letter
  alone). Other columns are ignored and never parsed.

Units in the header: a column name may end in a unit in brackets or parentheses, ``time [ms]``,
``az [g]``, ``Seat_Z (m/s^2)``; a time name may also end in ``_s`` or ``_ms``. Time: ``s`` (default) or
``ms`` (scaled to s). Acceleration: ``m/s^2`` (also written ``m/s2``, ``m/s²``, ``m s^-2``...) or ``g``
(times 9.80665); columns may differ. Any other unit on a column that is read is an error naming the
file, line, column and unit (a unit on an ignored column is not looked at). Without a header unit the
acceleration is in ``unit`` (default m/s^2); a header unit that differs from a ``unit`` given
explicitly is an error, never silently overridden either way.

A malformed file, a missing column, a non-numeric or non-finite cell raises RecordFormatError naming
the file, line and column; a file that is not UTF-8 text (binary, other encodings) is rejected with
one line saying so.

Time stamps must be strictly increasing. If their spacing deviates from the median spacing by more
than ``stamp_tolerance`` (default 1 %), the record is resampled onto a uniform grid at the median
spacing by linear interpolation (``AccelerationRecord.resampled`` says so, with the largest gap);
otherwise the stamps are taken as uniform at rate (n - 1) / (t_last - t_first). A spacing above
``max_gap_factor`` (default 5) times the median is a drop-out, not jitter: it is never bridged, the
file is rejected naming the line (cut the record at the gap).

The units are :mod:`.record_units`' (:class:`AccelerationUnit`, :class:`TimeUnit`, re-exported here); the
header and its columns are found by the private ``_csv_columns``.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.resample import DEFAULT_MAX_GAP_FACTOR, find_gaps, resample_uniform
from seated_occupant.errors import ParameterError, RecordFormatError
from seated_occupant.io import _csv_columns as csv_header
from seated_occupant.io.record_units import (
    STANDARD_GRAVITY,
    AccelerationUnit,
    TimeUnit,
    header_acceleration_unit,
    header_time_unit,
)
from seated_occupant.limits import MAX_ACCELERATION_MPS2, MAX_SAMPLE_RATE_HZ, MAX_STAMP_TOLERANCE

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping

    from numpy.typing import NDArray

    from seated_occupant.comfort.axes import Axis

__all__ = [
    "STANDARD_GRAVITY",
    "AccelerationRecord",
    "AccelerationUnit",
    "TimeUnit",
    "decode_text",
    "parse_acceleration_csv",
    "read_acceleration_csv",
    "remove_offsets",
]

DEFAULT_STAMP_TOLERANCE = 0.01  # stamp spacing deviation (fraction of the median) beyond which a record is resampled


@dataclass(frozen=True, eq=False)
class AccelerationRecord:
    """A uniformly sampled acceleration record; axis arrays (n,) in m/s^2."""

    source: Path
    sample_rate_hz: float
    axes: Mapping[Axis, NDArray[np.float64]]
    columns: Mapping[Axis, str]  # header name of each axis column
    time_column: str | None  # None when the rate was given
    units: Mapping[Axis, AccelerationUnit]  # unit of each axis column in the file (arrays are converted)
    units_from_header: Mapping[Axis, bool]  # True where the unit was written in the header
    time_unit: TimeUnit | None  # unit of the time column in the file (None when the rate was given)
    n_rows: int  # data rows read
    resampled: bool  # irregular stamps were interpolated onto a uniform grid
    stamp_spread: float  # max |dt - median dt| / median dt of the file's stamps (0 with a given rate)
    largest_gap_s: float  # largest stamp spacing (s), 1/rate with a given rate

    @property
    def n_samples(self) -> int:
        """Samples per axis after reading (and resampling)."""
        return next(iter(self.axes.values())).size

    @property
    def duration_s(self) -> float:
        """Record length n / rate, s."""
        return self.n_samples / self.sample_rate_hz

    @property
    def unit(self) -> AccelerationUnit | None:
        """The acceleration unit of the file if every axis column has the same one, else None."""
        units = set(self.units.values())
        return units.pop() if len(units) == 1 else None

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready description of the record (no samples): where it came from and how it was read.

        ``axes`` maps each axis to its column, its unit in the file and whether the header named it.
        """
        common = self.unit
        return {
            "file": str(self.source), "sample_rate_hz": self.sample_rate_hz, "n_samples": self.n_samples,
            "duration_s": self.duration_s,
            "unit_in_file": common.value if common else {a.value: u.value for a, u in self.units.items()},
            "time_column": self.time_column, "time_unit": self.time_unit.value if self.time_unit else None,
            "resampled": self.resampled, "stamp_spread": self.stamp_spread, "largest_gap_s": self.largest_gap_s,
            "axes": {a.value: {"column": self.columns[a], "unit_in_file": self.units[a].value,
                               "unit_from_header": self.units_from_header[a]} for a in self.axes},
        }


def _data_lines(text: str, header_line: int) -> list[tuple[int, str]]:
    """(1-based line number, stripped text) of every data line: after the header, not blank, not a comment."""
    return list(_iter_data_lines(text, header_line))


def _iter_data_lines(text: str, header_line: int) -> Iterator[tuple[int, str]]:
    """:func:`_data_lines` one at a time, without splitting the whole text (it may be a 1 GB file)."""
    start, number = 0, 0
    while start < len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        number += 1
        if number > header_line + 1:
            line = text[start:end].strip()
            if line and not line.startswith("#"):
                yield number, line
        start = end + 1


def _nth_data_line(text: str, header_line: int, lines: list[tuple[int, str]] | None, row: int) -> tuple[int, str]:
    """(line number, text) of data row ``row`` (0-based), from ``lines`` if the file was split already."""
    if lines is not None:
        return lines[row]
    for index, found in enumerate(_iter_data_lines(text, header_line)):
        if index == row:
            return found
    raise IndexError(row)


def _parse_line(path: Path, number: int, line: str, delimiter: str | None, width: int,
                wanted: dict[int, str]) -> list[float]:
    """The wanted cells of one data line as floats, or RecordFormatError naming the line and column."""
    fields = csv_header.split(line, delimiter)
    if len(fields) != width:
        raise RecordFormatError(f"{path}:{number}: {len(fields)} fields, expected {width} as in the header")
    row = []
    for index, name in wanted.items():
        cell = fields[index].strip()
        try:
            value = float(cell)
        except ValueError:
            raise RecordFormatError(
                f"{path}:{number}: column {name!r} (field {index + 1}): {_checks.describe(cell)} is not a number, "
                "expected a number") from None
        if not math.isfinite(value):
            raise RecordFormatError(
                f"{path}:{number}: column {name!r} (field {index + 1}): {cell!r}, expected a finite number")
        row.append(value)
    return row


def _scan(path: Path, lines: list[tuple[int, str]], delimiter: str | None, width: int,
          wanted: dict[int, str]) -> NDArray[np.float64]:
    """Slow exact pass: parse every wanted cell, raising on the first bad one."""
    values = [_parse_line(path, number, line, delimiter, width, wanted) for number, line in lines]
    return np.array(values, dtype=np.float64).reshape(-1, len(wanted))


_LOADTXT_ROW = re.compile(r"\bat row (\d+)")


def _load(path: Path, text: str, header_line: int, delimiter: str | None, width: int,
          wanted: dict[int, str]) -> tuple[NDArray[np.float64], list[tuple[int, str]] | None]:
    """The wanted columns (rows, len(wanted)) of every data line, and the data lines if they were split.

    numpy's C parser reads the file (it checks the field count of each row). Where it stops, the line
    it names (its row count, give or take one) is checked exactly and reported; text in an ignored
    column is read again with only the wanted columns. The exact Python scan runs only where neither
    finds the problem, so one bad cell in a long file costs a second, not the slow path.
    """
    try:
        data = _loadtxt(text, header_line, delimiter, None)
    except ValueError as error:
        hint = _LOADTXT_ROW.search(str(error))
        if hint:  # numpy's row count, give or take one: check those lines exactly, reading no further
            row = int(hint.group(1))
            for index, (number, line) in enumerate(_iter_data_lines(text, header_line)):
                if index >= row - 2:
                    _parse_line(path, number, line, delimiter, width, wanted)
                if index >= row + 1:
                    break
        lines = _data_lines(text, header_line)
        try:  # maybe text in a column that is not read
            data = _loadtxt(text, header_line, delimiter, list(wanted))
        except ValueError:
            return _scan(path, lines, delimiter, width, wanted), lines
        if data.shape[0] != len(lines):
            return _scan(path, lines, delimiter, width, wanted), lines
        counts = [len(csv_header.split(line, delimiter)) for _, line in lines] if delimiter is None else [
            line.count(delimiter) + 1 for _, line in lines]
        for k in np.flatnonzero(np.asarray(counts) != width):  # count was naive (quotes): check exactly
            _parse_line(path, *lines[int(k)], delimiter, width, wanted)
        return data, lines
    if data.shape[1] != width:  # a file of one data row, or a header wider than the rows
        lines = _data_lines(text, header_line)
        return _scan(path, lines, delimiter, width, wanted), lines
    return data[:, list(wanted)], None


def _loadtxt(text: str, header_line: int, delimiter: str | None, usecols: list[int] | None) -> NDArray[np.float64]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "input contained no data": the caller reports it
        return np.loadtxt(io.StringIO(text), delimiter=delimiter, skiprows=header_line + 1, comments="#", ndmin=2,
                          dtype=np.float64, quotechar='"' if delimiter else None, usecols=usecols)


def _check_cells(path: Path, data: NDArray[np.float64], lines: list[tuple[int, str]] | None, text: str,
                 header_line: int, wanted: dict[int, str], scale: dict[int, float]) -> None:
    """Refuse a non-finite cell and an acceleration beyond MAX_ACCELERATION_MPS2, naming line and column."""
    limits = np.array([MAX_ACCELERATION_MPS2 / scale[i] if i in scale else np.inf for i in wanted])
    bad = ~np.isfinite(data) | (np.abs(data) > limits)
    if not bad.any():
        return
    row, col = (int(i) for i in np.argwhere(bad)[0])
    index, name = list(wanted.items())[col]
    number, _ = _nth_data_line(text, header_line, lines, row)
    cell = data[row, col]
    if not math.isfinite(cell):
        raise RecordFormatError(f"{path}:{number}: column {name!r} (field {index + 1}): {_checks.describe(cell)}, "
                                "expected a finite number")
    raise RecordFormatError(
        f"{path}:{number}: column {name!r} (field {index + 1}): {_checks.describe(cell * scale[index])} m/s^2, "
        f"expected at most {MAX_ACCELERATION_MPS2:g} m/s^2 in magnitude (a unit mistake or a corrupt cell)")


def _plain(value: object) -> str:
    """A number as a plain float (never a ``np.float64(...)`` repr)."""
    return repr(float(value))  # type: ignore[arg-type]  # callers pass numbers; float() rejects others


def decode_text(data: bytes, source: str | Path) -> str:
    """``data`` as UTF-8 text (a BOM allowed), or RecordFormatError saying what it is instead."""
    nul = data.find(b"\x00")
    if nul >= 0:
        raise RecordFormatError(
            f"{source}: not a UTF-8 text file (a NUL byte at offset {nul}: binary data, or UTF-16 text); expected a "
            "CSV text file")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise RecordFormatError(
            f"{source}: not UTF-8 text (byte 0x{data[error.start]:02x} at offset {error.start}); expected a CSV text "
            "file in UTF-8 (or ASCII)") from None


def read_acceleration_csv(path: str | Path, *, sample_rate_hz: float | None = None, time_column: str | None = None,
                          axis_columns: Mapping[Axis, str] | None = None,
                          unit: AccelerationUnit | str | None = None,
                          stamp_tolerance: float = DEFAULT_STAMP_TOLERANCE,
                          max_gap_factor: float = DEFAULT_MAX_GAP_FACTOR) -> AccelerationRecord:
    """Read a CSV acceleration record (see the module docstring for the format and the rules).

    ``unit``: unit of axis columns whose header gives none (None: m/s^2); a header unit that differs from
    a unit given here is an error.
    """
    path = Path(path)
    _check_options(sample_rate_hz, stamp_tolerance, max_gap_factor)
    try:
        data = path.read_bytes()
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise RecordFormatError(f"{path}: cannot read the file: {reason}") from None
    return parse_acceleration_csv(data, source=path, sample_rate_hz=sample_rate_hz, time_column=time_column,
                                  axis_columns=axis_columns, unit=unit, stamp_tolerance=stamp_tolerance,
                                  max_gap_factor=max_gap_factor)


def _check_options(sample_rate_hz: float | None, stamp_tolerance: float, max_gap_factor: float) -> None:
    if sample_rate_hz is not None:
        _checks.sample_rate(sample_rate_hz)
    _checks.within("stamp tolerance", stamp_tolerance, low=0.0, high=MAX_STAMP_TOLERANCE)
    _checks.within("max gap factor", max_gap_factor, low=1.0, low_inclusive=False)


def parse_acceleration_csv(data: bytes | str, *, source: str | Path, sample_rate_hz: float | None = None,
                           time_column: str | None = None, axis_columns: Mapping[Axis, str] | None = None,
                           unit: AccelerationUnit | str | None = None,
                           stamp_tolerance: float = DEFAULT_STAMP_TOLERANCE,
                           max_gap_factor: float = DEFAULT_MAX_GAP_FACTOR) -> AccelerationRecord:
    """:func:`read_acceleration_csv` of CSV text already in memory (e.g. read from stdin); ``source``
    names it in messages and in the record."""
    path = Path(source)
    given = AccelerationUnit.parse(unit) if unit is not None else None
    _check_options(sample_rate_hz, stamp_tolerance, max_gap_factor)
    text = decode_text(data, path) if isinstance(data, bytes) else data
    header_line, header_text = csv_header.header_line(path, text)
    delimiter = csv_header.delimiter(header_text)
    header = [h.strip() for h in csv_header.split(header_text, delimiter)]
    line = header_line + 1
    if all(csv_header.is_number(h) for h in header):
        raise RecordFormatError(f"{path}:{line}: the first line is numbers, not a header naming the columns")
    time_index, axis_index = csv_header.find_columns(header, path, line, time_column, sample_rate_hz is None,
                                                     axis_columns)
    wanted = ({time_index: header[time_index]} if sample_rate_hz is None and time_index is not None else {})
    csv_header.check_mapping(path, line, header, time_index if time_index in wanted else None, axis_index)
    wanted.update({i: header[i] for i in axis_index.values()})
    time_unit = header_time_unit(path, line, header, time_index) if time_index in wanted else None
    axis_units = {a: header_acceleration_unit(path, line, header, i, given) for a, i in axis_index.items()}

    table, lines = _load(path, text, header_line, delimiter, len(header), wanted)
    _check_cells(path, table, lines, text, header_line, wanted,
                         {i: axis_units[a][0].to_mps2 for a, i in axis_index.items()})
    if table.shape[0] < 2:
        raise RecordFormatError(f"{path}:{line}: {table.shape[0]} data rows, expected at least 2")
    columns = dict(zip(wanted, table.T, strict=True))
    values = {a: columns[i] * axis_units[a][0].to_mps2 for a, i in axis_index.items()}
    spread, gap, resampled = 0.0, 0.0, False
    if sample_rate_hz is None:
        assert time_unit is not None and time_index is not None
        stamps = columns[time_index] * time_unit.to_s
        steps = np.diff(stamps)
        name = header[time_index]

        def line_of(row: int) -> int:
            return _nth_data_line(text, header_line, lines, row)[0]

        bad = np.flatnonzero(~(steps > 0))
        if bad.size:
            row = int(bad[0]) + 1
            raise RecordFormatError(
                f"{path}:{line_of(row)}: column {name!r}: time {_plain(stamps[row])} s does not increase (previous "
                f"{_plain(stamps[row - 1])} s), expected strictly increasing stamps")
        median = float(np.median(steps))
        if not 1.0 / median <= MAX_SAMPLE_RATE_HZ:
            raise RecordFormatError(
                f"{path}: column {name!r}: stamps {median:.3g} s apart (a sample rate of {1.0 / median:.3g} Hz), "
                f"expected at most {MAX_SAMPLE_RATE_HZ:g} Hz; are the stamps in another unit than "
                f"{time_unit.value}?")
        spread = float(np.max(np.abs(steps - median)) / median)
        gap = float(np.max(steps))
        gaps = find_gaps(stamps, max_gap_factor=max_gap_factor)
        if gaps:
            row = gaps[0].stop_index
            raise RecordFormatError(
                f"{path}:{line_of(row)}: column {name!r}: gap of {steps[row - 1]:.6g} s before time "
                f"{_plain(stamps[row])} s, over {max_gap_factor:g} x the median spacing {median:.6g} s; drop-outs are "
                "not interpolated, cut the record there")
        if spread > stamp_tolerance:
            axes_order = list(values)
            uniform = resample_uniform(stamps, np.column_stack([values[a] for a in axes_order]),
                                       rate_hz=1.0 / median, max_gap_factor=max_gap_factor)
            values = {a: uniform.values[:, j] for j, a in enumerate(axes_order)}
            sample_rate_hz, resampled = uniform.rate_hz, True
        else:
            sample_rate_hz = (stamps.size - 1) / (stamps[-1] - stamps[0])
    else:
        gap = 1.0 / sample_rate_hz
    return AccelerationRecord(
        source=path, sample_rate_hz=float(sample_rate_hz), axes=values,
        columns={a: header[i] for a, i in axis_index.items()},
        time_column=header[time_index] if time_index is not None and wanted.get(time_index) else None,
        units={a: u for a, (u, _) in axis_units.items()}, units_from_header={a: h for a, (_, h) in axis_units.items()},
        time_unit=time_unit, n_rows=table.shape[0],
        resampled=resampled, stamp_spread=spread, largest_gap_s=gap,
    )


def remove_offsets(record: AccelerationRecord, *, mean: bool = False,
                   constants: Mapping[Axis, float] | None = None) -> AccelerationRecord:
    """Gravity removal: subtract each axis's record mean (``mean``) and/or given constants (m/s^2).

    The weightings block DC, so this changes only the unweighted statistics (r.m.s., peak).
    """
    constants = dict(constants or {})
    unknown = [a.value for a in constants if a not in record.axes]
    if unknown:
        raise ParameterError(f"{record.source}: offsets given for axes {unknown} that the record does not have")
    axes = {}
    for axis, values in record.axes.items():
        shifted = values - constants.get(axis, 0.0)
        axes[axis] = shifted - shifted.mean() if mean else shifted
    return AccelerationRecord(**{**record.__dict__, "axes": axes})
