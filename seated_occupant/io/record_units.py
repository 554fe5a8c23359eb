"""Units of the columns of a CSV acceleration record, from the header (:mod:`seated_occupant.io.records`).

A column name may end in a unit in brackets or parentheses (``time [ms]``, ``az [g]``, ``Seat_Z (m/s^2)``);
a time name may also end in ``_s`` or ``_ms``. Time: ``s`` or ``ms``; acceleration: ``m/s^2`` (in its
usual spellings) or ``g`` (times 9.80665). Any other unit on a column that is read is an error naming the
file, line, column and unit. Light: no numpy.
"""

from __future__ import annotations

import re
from enum import Enum
from typing import TYPE_CHECKING

from seated_occupant.errors import ParameterError, RecordFormatError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["STANDARD_GRAVITY", "TIME_NAME_UNIT", "AccelerationUnit", "TimeUnit", "header_acceleration_unit",
           "header_time_unit", "split_unit"]

STANDARD_GRAVITY = STANDARD_GRAVITY_MPS2  # m/s^2 per g

_MPS2_SPELLINGS = {"m/s^2", "m/s2", "m/s²", "m/s/s", "m/s**2", "ms^-2", "ms-2", "ms⁻²", "m*s^-2", "m·s^-2",
                   "m·s⁻²", "m.s^-2", "m.s-2", "mps2", "mpss"}
_G_SPELLINGS = {"g", "g0", "gn", "g_n"}


class AccelerationUnit(Enum):
    """Unit of an acceleration column: m/s^2 or standard gravities."""

    MPS2 = "m/s^2"
    G = "g"

    @property
    def to_mps2(self) -> float:
        """Factor to m/s^2 (9.80665 for g)."""
        return STANDARD_GRAVITY if self is AccelerationUnit.G else 1.0

    @classmethod
    def recognise(cls, text: str) -> AccelerationUnit | None:
        """The unit spelled ``text`` (case and spaces ignored), or None."""
        key = str(text).strip().lower().replace(" ", "")
        if key in _G_SPELLINGS:
            return cls.G
        if key in _MPS2_SPELLINGS:
            return cls.MPS2
        return None

    @classmethod
    def parse(cls, text: str | AccelerationUnit) -> AccelerationUnit:
        """The unit ``text`` names (or the unit itself); ParameterError for any other text."""
        if isinstance(text, AccelerationUnit):
            return text
        unit = cls.recognise(text)
        if unit is None:
            raise ParameterError(f"unit: {text!r} is not an acceleration unit; use m/s^2 or g")
        return unit


class TimeUnit(Enum):
    """Unit of a time column; ``to_s`` scales it to seconds."""

    S = "s"
    MS = "ms"

    @property
    def to_s(self) -> float:
        """Factor to s (1e-3 for ms)."""
        return 1e-3 if self is TimeUnit.MS else 1.0

    @classmethod
    def recognise(cls, text: str) -> TimeUnit | None:
        """The time unit ``text`` names (case and spaces ignored), or None."""
        key = str(text).strip().lower().replace(" ", "")
        if key in ("s", "sec", "secs", "second", "seconds"):
            return cls.S
        if key in ("ms", "msec", "msecs", "millisecond", "milliseconds"):
            return cls.MS
        return None


_UNIT_SUFFIX = re.compile(r"^(.*?)\s*(?:\[([^\]]*)\]|\(([^)]*)\))\s*$")
#: A time column's unit written as the end of its name (``time_ms``, ``stamp_s``).
TIME_NAME_UNIT = re.compile(r"^.*?[_.\-\s](s|ms|us|µs|ns|sec|msec|usec|nsec)$")


def split_unit(name: str) -> tuple[str, str | None]:
    """``"az [g]"`` -> ``("az", "g")``; a name without a trailing bracketed unit -> ``(name, None)``."""
    match = _UNIT_SUFFIX.match(name.strip())
    if not match:
        return name.strip(), None
    unit = match.group(2) if match.group(2) is not None else match.group(3)
    return match.group(1).strip(), unit.strip()


def header_time_unit(path: Path, line: int, header: list[str], index: int) -> TimeUnit:
    """The unit of the time column ``header[index]`` (s where none is written); RecordFormatError for another."""
    name = header[index]
    base, written = split_unit(name)
    if written is None:  # time_ms, stamp_s ...
        suffix = TIME_NAME_UNIT.match(base.lower())
        written = suffix.group(1) if suffix else None
    if written is None:
        return TimeUnit.S
    unit = TimeUnit.recognise(written)
    if unit is None:
        raise RecordFormatError(
            f"{path}:{line}: column {name!r} (field {index + 1}): time unit {written!r} is not supported; "
            "time columns are in s or ms")
    return unit


def header_acceleration_unit(path: Path, line: int, header: list[str], index: int,
                             given: AccelerationUnit | None) -> tuple[AccelerationUnit, bool]:
    """(unit, written in the header) of an axis column; ``given``: the caller's explicit unit or None."""
    name = header[index]
    written = split_unit(name)[1]
    if written is None:
        return (given or AccelerationUnit.MPS2), False
    unit = AccelerationUnit.recognise(written)
    if unit is None:
        raise RecordFormatError(
            f"{path}:{line}: column {name!r} (field {index + 1}): acceleration unit {written!r} is not supported; "
            "use m/s^2 or g (or rename the column)")
    if given is not None and unit is not given:
        raise RecordFormatError(
            f"{path}:{line}: column {name!r} (field {index + 1}): the header says {unit.value}, but the unit "
            f"{given.value} was given explicitly; drop one of them", parameters=("unit",))
    return unit, True
