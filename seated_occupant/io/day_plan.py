"""One operator's working day as the ``exposure`` command reads it: a day file or ``RECORDING:DURATION`` words.

A day file (``day.csv``) has a header line and one row per operation; lines starting with ``#`` and blank
lines are skipped. Columns (any order; ``recording`` and ``duration`` are required)::

    # recording, time in the day; the recording path is relative to this file
    recording,duration,location,topic
    drives/a,2h,seat-surface,/imu
    drive_b.mcap,30min,seat-surface,
    out/p/drive_c/report.json,5400s,,

- ``recording``: a bag (a rosbag2 folder, ``.mcap`` or ``.db3``), a CSV record or the ``report.json`` that
  ``process`` wrote; ``duration``: the operation's time in the day, a number and a unit, ``2h``,
  ``1.5h``, ``30min``, ``5400s`` (clock notation such as ``1:30`` is refused: is it 1 h 30 min or
  1 min 30 s?), more than 0 and at most 24 h;
- optional: ``name`` (default: the recording's name), ``location`` (``seat-surface`` or ``seat-floor``;
  default the command's ``--location``), ``topic`` (a bag's acceleration topic), ``days_per_year`` (the
  same on every row that gives it), and a CSV record's ``time_column``, ``rate_hz``, ``x_column``,
  ``y_column``, ``z_column``.

On the command line, ``RECORDING:DURATION`` words take bags and report.json files only (a CSV record
needs its columns: use a day file). Every error names the file and line, or the word, and the operation.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.comfort.daily_exposure import DAY_S
from seated_occupant.errors import ParameterError, RecordFormatError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

__all__ = ["LOCATIONS", "DayPlan", "PlannedOperation", "RecordingKind", "parse_duration",
           "plan_from_words", "read_day_file"]

_DURATION = re.compile(r"^(?P<number>\d+(?:\.\d*)?|\.\d+)\s*(?P<unit>h|min|s)$", re.IGNORECASE)
_CLOCK = re.compile(r"^\d+:\d+(?::\d+(?:\.\d*)?)?$")
_UNIT_S = {"h": 3600.0, "min": 60.0, "s": 1.0}
#: The sensor locations an operation may have, in the command's spelling (the daily exposure is at the seat).
LOCATIONS = ("seat-surface", "seat-floor")
_REQUIRED = ("recording", "duration")
_OPTIONAL = ("name", "location", "topic", "days_per_year", "time_column", "rate_hz", "x_column", "y_column",
             "z_column")
_CSV_ONLY = ("time_column", "rate_hz", "x_column", "y_column", "z_column")


class RecordingKind(Enum):
    """What a recording is, by its path: read as a bag, a CSV record or a ``process`` report."""

    BAG = "bag"
    CSV_RECORD = "CSV record"
    PROCESS_REPORT = "process report"

    @classmethod
    def of(cls, path: Path) -> RecordingKind:
        """A folder, .mcap or .db3 is a bag; a .json file a process report; anything else a CSV record."""
        if path.is_dir() or path.suffix.lower() in (".mcap", ".db3"):
            return cls.BAG
        if path.suffix.lower() == ".json":
            return cls.PROCESS_REPORT
        return cls.CSV_RECORD


@dataclass(frozen=True)
class PlannedOperation:
    """One operation of the day as given: what was measured, for how long the operator is exposed, and where
    it was given (``where``: ``day.csv line 4`` or ``argument 2``), for errors."""

    name: str
    recording: Path
    exposure_s: float
    where: str
    location: str | None = None  # one of LOCATIONS, None: the command's default
    topic: str | None = None
    csv_options: Mapping[str, str] = field(default_factory=dict)  # time_column, rate_hz, x/y/z_column

    @property
    def kind(self) -> RecordingKind:
        """How the recording is read."""
        return RecordingKind.of(self.recording)

    @property
    def label(self) -> str:
        """``operation NAME (where)``: how errors name it."""
        return f"operation {self.name} ({self.where})"


@dataclass(frozen=True)
class DayPlan:
    """The operations of the day, in order, and where they came from (a day file or the command line)."""

    operations: tuple[PlannedOperation, ...]
    source: str
    days_per_year: int | None = None

    def reused_recordings(self) -> dict[Path, tuple[str, ...]]:
        """Recordings used by more than one operation (resolved path -> the operations' names)."""
        users: dict[Path, list[str]] = {}
        for op in self.operations:
            users.setdefault(op.recording.resolve(), []).append(op.name)
        return {path: tuple(names) for path, names in users.items() if len(names) > 1}


def parse_duration(text: str, what: str) -> float:
    """Seconds of a duration ``2h``, ``1.5h``, ``30min`` or ``5400s`` in (0, 24 h]; ParameterError naming ``what``."""
    given = text.strip()
    if _CLOCK.match(given):
        raise ParameterError(f"{what}: duration {given!r} is clock notation, which is ambiguous; write it with a "
                             "unit, e.g. 1.5h, 90min or 5400s")
    match = _DURATION.match(given)
    if match is None:
        raise ParameterError(f"{what}: duration {given!r}, expected a number and a unit h, min or s (2h, 30min, "
                             "5400s)")
    seconds = float(match["number"]) * _UNIT_S[match["unit"].lower()]
    if not seconds > 0:
        raise ParameterError(f"{what}: duration {given!r} is zero, expected a time in the day above 0")
    if seconds > DAY_S:
        raise ParameterError(f"{what}: duration {given!r} is {seconds / 3600:g} h, expected at most 24 h in a day")
    return seconds


def _default_name(recording: Path) -> str:
    if recording.name.lower() == "report.json":
        return recording.parent.name or "report"  # process writes DIR/<recording>/report.json
    return recording.stem if recording.suffix else recording.name


def _unique(names: Sequence[str]) -> list[str]:
    """``names`` with a repeat numbered (``drive_a``, ``drive_a (2)``), so each operation has its own name."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if seen[name] == 1 else f"{name} ({seen[name]})")
    return out


def _location(text: str, what: str) -> str | None:
    given = text.strip().lower()
    if not given:
        return None
    if given not in LOCATIONS:
        raise ParameterError(f"{what}: location {text.strip()!r}, expected {' or '.join(LOCATIONS)}")
    return given


def plan_from_words(words: Sequence[str]) -> DayPlan:
    """The day of ``RECORDING:DURATION`` words (bags and report.json files only)."""
    parsed: list[tuple[Path, float, str]] = []
    for number, word in enumerate(words, start=1):
        where = f"argument {number} {word!r}"
        clock = re.match(r"^(?P<path>.+?):(?P<time>\d+:\d+(?::\d+)?)$", word)
        path_text, _, duration = (clock["path"], ":", clock["time"]) if clock else word.rpartition(":")
        if not path_text or not duration:
            raise ParameterError(f"{where}: expected RECORDING:DURATION, e.g. drive_a:2h")
        recording = Path(path_text)
        seconds = parse_duration(duration, f"{where} (operation {_default_name(recording)})")
        if RecordingKind.of(recording) is RecordingKind.CSV_RECORD and (recording.is_file()
                                                                       or recording.suffix.lower() == ".csv"):
            raise ParameterError(f"{where}: {path_text!r} is neither a bag nor a process report.json; a CSV record "
                                 "needs its columns, give it in a day file")
        parsed.append((recording, seconds, where))
    if not parsed:
        raise ParameterError("no operations: give a day file or RECORDING:DURATION words")
    names = _unique([_default_name(p) for p, _, _ in parsed])
    return DayPlan(tuple(PlannedOperation(n, p, s, w) for n, (p, s, w) in zip(names, parsed, strict=True)),
                   source="command line")


def _rows(path: Path, text: str) -> tuple[int, list[str], list[tuple[int, list[str]]]]:
    """(header line, header cells, [(line, cells)]) of a day file; ``#`` lines and blank lines skipped."""
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise RecordFormatError(f"{path}: no header line, expected one naming the columns recording,duration")
    parsed = [(n, next(csv.reader(io.StringIO(line), skipinitialspace=True))) for n, line in lines]
    header_line, header = parsed[0]
    return header_line, [cell.strip().lower() for cell in header], parsed[1:]


def read_day_file(path: str | Path) -> DayPlan:
    """The day of a day file (see the module docstring); RecordFormatError/ParameterError naming file and line."""
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) else "not UTF-8 text"
        raise RecordFormatError(f"{file}: cannot read the day file ({reason or error})") from None
    header_line, header, rows = _rows(file, text)
    unknown = [c for c in header if c not in (*_REQUIRED, *_OPTIONAL)]
    missing = [c for c in _REQUIRED if c not in header]
    if unknown or missing or len(set(header)) != len(header):
        problem = (f"unknown column {unknown[0]!r}" if unknown else f"no column {missing[0]!r}" if missing
                   else "a column named twice")
        raise RecordFormatError(f"{file} line {header_line}: {problem}; expected columns "
                                f"{', '.join(_REQUIRED)} and optionally {', '.join(_OPTIONAL)}")
    if not rows:
        raise RecordFormatError(f"{file}: no operations below the header (line {header_line})")
    entries: list[tuple[dict[str, str], str]] = []
    days: set[int] = set()
    for line, cells in rows:
        where = f"{file} line {line}"
        if len(cells) > len(header):
            raise RecordFormatError(f"{where}: {len(cells)} cells, expected at most {len(header)} (the header's "
                                    "columns)")
        row = {c: v.strip() for c, v in zip(header, cells, strict=False)}
        if not row.get("recording"):
            raise RecordFormatError(f"{where}: no recording")
        if row.get("days_per_year"):
            try:
                days.add(int(row["days_per_year"]))
            except ValueError:
                raise RecordFormatError(f"{where}: days_per_year {row['days_per_year']!r}, expected a whole number "
                                        "of days") from None
        entries.append((row, where))
    if len(days) > 1:
        raise RecordFormatError(f"{file}: days_per_year {sorted(days)} differ between rows; one operator's day has "
                                "one number of days a year")
    names = _unique([row.get("name") or _default_name(Path(row["recording"])) for row, _ in entries])
    operations = []
    for name, (row, where) in zip(names, entries, strict=True):
        recording = Path(row["recording"])
        if not recording.is_absolute():
            recording = file.parent / recording
        what = f"{where} (operation {name})"
        csv_options = {c: row[c] for c in _CSV_ONLY if row.get(c)}
        if csv_options and RecordingKind.of(recording) is not RecordingKind.CSV_RECORD:
            raise ParameterError(f"{what}: {next(iter(csv_options))} applies to a CSV record, not to "
                                 f"{str(recording)!r}")
        operations.append(PlannedOperation(
            name=name, recording=recording, exposure_s=parse_duration(row.get("duration", ""), what), where=where,
            location=_location(row.get("location", ""), what), topic=row.get("topic") or None,
            csv_options=csv_options))
    return DayPlan(tuple(operations), source=str(file), days_per_year=days.pop() if days else None)
