"""JSON values and their checked reading, for the report types (private).

A report read back from a file is checked as it is read: a value of the wrong type raises
:class:`~seated_occupant.errors.ReportFormatError` naming the file and the value's JSON path
(``locations.floor.axes.z.metrics.rms.value``). Light: no numpy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TypeAlias

from seated_occupant.errors import ReportFormatError

__all__ = ["JsonObject", "JsonValue", "Reader", "finite"]

JsonValue: TypeAlias = "bool | int | float | str | Sequence[JsonValue] | Mapping[str, JsonValue] | None"
JsonObject: TypeAlias = "Mapping[str, JsonValue]"


def finite(value: float | None) -> float | None:
    """``value``, or None where it is not a finite number (JSON has no NaN)."""
    return value if value is not None and math.isfinite(value) else None


class Reader:
    """One JSON object of a report, read with its types checked; ``where`` is its JSON path, ``source`` the file."""

    def __init__(self, value: object, *, source: str, where: str = "") -> None:
        if not isinstance(value, Mapping):
            raise self._error(source, where, value, "an object")
        self.value: Mapping[str, object] = value
        self.source, self.where = source, where

    @staticmethod
    def _error(source: str, where: str, value: object, expected: str) -> ReportFormatError:
        shown = repr(value) if len(repr(value)) <= 60 else f"{repr(value)[:60]}..."
        return ReportFormatError(f"{source}: {where or 'the report'}: {shown} (a {type(value).__name__}), expected "
                                 f"{expected}")

    def _path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def has(self, key: str) -> bool:
        """Whether the object holds ``key`` (with any value, null included)."""
        return key in self.value

    def missing(self, key: str) -> ReportFormatError:
        """The error for a value a report always holds but this one lacks."""
        return ReportFormatError(f"{self.source}: {self._path(key)} is missing; not a report of this package's "
                                 "process command")

    def child(self, key: str) -> Reader | None:
        """The object under ``key``, or None where it is absent or null."""
        value = self.value.get(key)
        return None if value is None else Reader(value, source=self.source, where=self._path(key))

    def require(self, key: str) -> Reader:
        """The object under ``key``; ReportFormatError where it is absent."""
        child = self.child(key)
        if child is None:
            raise self.missing(key)
        return child

    def children(self, key: str) -> dict[str, Reader]:
        """The objects held by the object under ``key``, by name (empty where it is absent)."""
        child = self.child(key)
        return {} if child is None else {name: child.require(name) for name in child.value}

    def number(self, key: str) -> float | None:
        """A number (an int reads as a float), or None where absent, null or not finite (NaN is no value)."""
        value = self.value.get(key)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self._error(self.source, self._path(key), value, "a number")
        return finite(float(value))

    def required_number(self, key: str) -> float:
        """A number that must be there."""
        value = self.number(key)
        if value is None:
            raise self.missing(key)
        return value

    def integer(self, key: str) -> int | None:
        """An integer, or None where absent or null."""
        value = self.value.get(key)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            raise self._error(self.source, self._path(key), value, "an integer")
        return value

    def required_integer(self, key: str) -> int:
        """An integer that must be there."""
        value = self.integer(key)
        if value is None:
            raise self.missing(key)
        return value

    def text(self, key: str) -> str | None:
        """A string, or None where absent or null."""
        value = self.value.get(key)
        if value is None:
            return None
        if not isinstance(value, str):
            raise self._error(self.source, self._path(key), value, "a string")
        return value

    def flag(self, key: str) -> bool | None:
        """A bool, or None where absent or null."""
        value = self.value.get(key)
        if value is None:
            return None
        if not isinstance(value, bool):
            raise self._error(self.source, self._path(key), value, "true or false")
        return value

    def texts(self, key: str) -> tuple[str, ...]:
        """A list of strings (empty where absent or null)."""
        value = self.value.get(key)
        if value is None:
            return ()
        if not isinstance(value, (list, tuple)) or not all(isinstance(item, str) for item in value):
            raise self._error(self.source, self._path(key), value, "a list of strings")
        return tuple(value)

    def objects(self, key: str) -> list[Reader]:
        """The objects of the list under ``key`` (empty where absent or null)."""
        value = self.value.get(key)
        if value is None:
            return []
        if not isinstance(value, (list, tuple)):
            raise self._error(self.source, self._path(key), value, "a list of objects")
        return [Reader(item, source=self.source, where=f"{self._path(key)}.{i}") for i, item in enumerate(value)]

    def counts(self, key: str) -> dict[str, int]:
        """An object of integers by name (empty where absent or null)."""
        child = self.child(key)
        return {} if child is None else {name: child.required_integer(name) for name in child.value}

    def document(self, key: str) -> dict[str, JsonValue]:
        """An object taken as it is (settings, options: what the run was given), checked to be JSON."""
        child = self.child(key)
        return {} if child is None else {name: _checked(value, child._path(name), self.source)  # noqa: SLF001 - another instance of the same class
                                         for name, value in child.value.items()}

    def as_document(self) -> dict[str, JsonValue]:
        """The whole object as it is, checked to be JSON."""
        return {name: _checked(value, self._path(name), self.source) for name, value in self.value.items()}


def _checked(value: object, where: str, source: str) -> JsonValue:
    """``value`` if it is made of JSON values only (lists, string-keyed objects, numbers, strings, null)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [_checked(item, f"{where}[{i}]", source) for i, item in enumerate(value)]
    if isinstance(value, Mapping) and all(isinstance(k, str) for k in value):
        return {k: _checked(v, f"{where}.{k}", source) for k, v in value.items()}
    raise ReportFormatError(f"{source}: {where}: a {type(value).__name__}, expected a JSON value")
