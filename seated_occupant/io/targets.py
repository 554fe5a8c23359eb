"""Target seat-to-head transmissibility curves for identification, from a CSV file.

Format: optional ``#`` comment lines, one header line, then one row per frequency. The delimiter (comma,
semicolon, tab or spaces) is taken from the header. Columns, found by name (case and a unit in brackets
ignored): frequency (``f``, ``freq``, ``frequency``, ``frequency_hz``, ``hz``), magnitude (``magnitude``,
``mag``, ``gain``, ``sth``, ``transmissibility``, ``abs``), optionally phase (``phase``, ``phase_deg``;
``phase_rad`` or a ``[rad]`` unit for radians). Frequencies in Hz must be positive and strictly
increasing; magnitudes finite and non-negative. At least :data:`MIN_POINTS` rows.

Every problem raises :class:`~seated_occupant.errors.RecordFormatError` naming the file, line and column.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from seated_occupant.errors import RecordFormatError
from seated_occupant.io._text import read_text_file

__all__ = ["MIN_POINTS", "TargetCurve", "curve_peaks", "read_target_csv"]

MIN_POINTS = 8
_FREQUENCY = {"f", "freq", "frequency", "frequency_hz", "freq_hz", "f_hz", "hz"}
_MAGNITUDE = {"magnitude", "mag", "gain", "sth", "transmissibility", "abs", "amplitude", "modulus"}
_PHASE = {"phase", "phase_deg", "phase_rad", "angle", "arg"}
_UNIT = re.compile(r"\s*[\[(]\s*([^\])]*)\s*[\])]\s*$")


@dataclass(frozen=True)
class TargetCurve:
    """A measured STH: frequencies (n,) Hz increasing, magnitude (n,) unit-free, phase (n,) rad or None."""

    frequencies_hz: np.ndarray
    magnitude: np.ndarray
    phase_rad: np.ndarray | None
    source: str

    def as_dict(self) -> dict[str, object]:
        """JSON-ready (Hz, unit-free, deg)."""
        return {"source": self.source, "frequencies_hz": self.frequencies_hz.tolist(),
                "magnitude": self.magnitude.tolist(),
                "phase_deg": None if self.phase_rad is None else np.degrees(self.phase_rad).tolist()}


def curve_peaks(frequencies_hz: np.ndarray, magnitude: np.ndarray, *, prominence: float = 0.05) -> list[float]:
    """Frequencies (Hz) of the local maxima of a curve, refined by a parabola through each and its neighbours.

    A maximum counts if it stands above the lowest point on each side before a higher maximum by at least
    ``prominence`` times the curve's largest value (so noise ripples are not resonances).
    """
    from scipy.signal import find_peaks

    f = np.asarray(frequencies_hz, float)
    y = np.asarray(magnitude, float)
    found, _ = find_peaks(y, prominence=prominence * float(np.max(y)))
    out = []
    for i in found:
        y0, y1, y2 = y[i - 1], y[i], y[i + 1]
        h0, h2 = f[i] - f[i - 1], f[i + 1] - f[i]
        denominator = h0 * h2 * (h0 + h2)
        a = (h0 * (y2 - y1) + h2 * (y0 - y1)) / denominator
        b = (h0 * h0 * (y2 - y1) - h2 * h2 * (y0 - y1)) / denominator
        out.append(float(f[i] - b / (2 * a)) if a < 0 else float(f[i]))
    return out


def _key(name: str) -> tuple[str, str]:
    """Column name without its bracketed unit, lower case with '_' for spaces, and the unit."""
    unit_match = _UNIT.search(name)
    unit = unit_match.group(1).strip().lower() if unit_match else ""
    base = _UNIT.sub("", name).strip().lower().replace(" ", "_").replace("-", "_")
    return base, unit


def read_target_csv(path: str | Path) -> TargetCurve:
    """Read a target STH curve (see the module docstring for the format)."""
    file = Path(path)
    where = f"target file {str(file)!r}"
    text = read_text_file(file, where=where, error=RecordFormatError)
    lines = [(n + 1, line) for n, line in enumerate(text.splitlines())
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise RecordFormatError(f"{where}: no header line and no data")
    header_no, header = lines[0]
    delimiter = next((d for d in (",", ";", "\t") if d in header), None)

    def split(line: str) -> list[str]:
        if delimiter is None:
            return line.split()
        return [cell.strip() for cell in next(csv.reader([line], delimiter=delimiter))]

    names = split(header)
    keys = [_key(n) for n in names]
    columns: dict[str, int] = {}
    for role, accepted in (("frequency", _FREQUENCY), ("magnitude", _MAGNITUDE), ("phase", _PHASE)):
        hits = [i for i, (base, _) in enumerate(keys) if base in accepted]
        if len(hits) > 1:
            raise RecordFormatError(f"{where} line {header_no}: more than one {role} column "
                                    f"({', '.join(repr(names[i]) for i in hits)})")
        if hits:
            columns[role] = hits[0]
    for role, accepted in (("frequency", _FREQUENCY), ("magnitude", _MAGNITUDE)):
        if role not in columns:
            raise RecordFormatError(f"{where} line {header_no}: no {role} column among {names!r}; name it one of "
                                    f"{', '.join(sorted(accepted))}")
    if "phase" in columns:
        base, unit = keys[columns["phase"]]
        phase_scale = 1.0 if (base == "phase_rad" or unit == "rad") else math.pi / 180
    unit = keys[columns["frequency"]][1]
    if unit not in ("", "hz"):
        raise RecordFormatError(f"{where} line {header_no}: frequency unit {unit!r} not supported; give Hz")
    rows: list[list[float]] = []
    previous = -math.inf
    for number, line in lines[1:]:
        cells = split(line)
        values = []
        for role in ("frequency", "magnitude", "phase"):
            if role not in columns:
                continue
            i = columns[role]
            cell = cells[i] if i < len(cells) else ""
            try:
                value = float(cell)
            except ValueError:
                raise RecordFormatError(f"{where} line {number}, column {names[i]!r}: {cell!r} is not a number"
                                        ) from None
            if not math.isfinite(value):
                raise RecordFormatError(f"{where} line {number}, column {names[i]!r}: {cell!r} is not finite")
            values.append(value)
        frequency, magnitude = values[0], values[1]
        if frequency <= 0:
            raise RecordFormatError(f"{where} line {number}: frequency {frequency!r} Hz must be positive")
        if frequency <= previous:
            raise RecordFormatError(f"{where} line {number}: frequency {frequency!r} Hz does not follow "
                                    f"{previous!r} Hz; frequencies must increase")
        if magnitude < 0:
            raise RecordFormatError(f"{where} line {number}: magnitude {magnitude!r} must not be negative")
        previous = frequency
        rows.append(values)
    if len(rows) < MIN_POINTS:
        raise RecordFormatError(f"{where}: {len(rows)} data rows; at least {MIN_POINTS} are needed to fit a curve")
    table = np.array(rows)
    phase = table[:, 2] * phase_scale if "phase" in columns else None
    return TargetCurve(frequencies_hz=table[:, 0], magnitude=table[:, 1], phase_rad=phase, source=str(file))
