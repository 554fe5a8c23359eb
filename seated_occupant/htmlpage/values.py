"""What a page shows in a cell: values with their report.json path, verdicts, relative links.

Every number a report shows is a :class:`Value`: its element carries ``data-key`` (the dotted path of the
value in the report's JSON document, list items by index: ``locations.floor.axes.z.metrics.rms.value``)
and ``data-v`` (the value exactly as JSON writes it), while the text is rounded for reading. A test
compares ``data-v`` with the document, so the page and report.json cannot drift apart.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import re
import urllib.parse
from dataclasses import dataclass
from enum import Enum
from pathlib import Path, PurePosixPath

from seated_occupant import _checks
from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage._text import attributes, escape

__all__ = ["Cell", "Link", "Scalar", "Tone", "Value", "Verdict", "format_number", "join_key", "relative_href",
           "render_cell", "unit_html", "unit_text"]

#: What a :class:`Value` holds: what a JSON document holds as a leaf.
Scalar = float | int | str | bool | None

NOT_AVAILABLE = "\u2014"  # em dash: shown for a value that is null (not measured, or not finite)
_KEY_PART = re.compile(r"[^.]+")
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def join_key(*parts: str | int) -> str:
    """The dotted report.json path of ``parts`` (``join_key("locations", "floor", "axes")``, list items by
    index); a part holding a dot, or an empty one, raises ParameterError (the path would not lead back)."""
    texts = [str(p) for p in parts]
    for text in texts:
        if not _KEY_PART.fullmatch(text):
            raise ParameterError(f"report key part {text!r} in {'.'.join(texts)!r}: expected a name without "
                                 "dots")
    return ".".join(texts)


def _check_key(key: str) -> str:
    join_key(*key.split("."))
    return key


def format_number(value: float, digits: int = 3) -> str:
    """``value`` for reading: ``digits`` significant digits, plain from 0.001 up to a million, else with an
    exponent; integers in full with thin-space thousands (``3 600 000``); non-finite as a dash."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return f"{int(value):,}".replace(",", "\u202f")
    number = float(value)
    if not math.isfinite(number):
        return NOT_AVAILABLE
    if number == 0.0:
        return "0"
    rounded = float(f"{number:.{digits - 1}e}")  # round first: 9.996 at 3 digits is 10.0, not 10.00
    exponent = math.floor(math.log10(abs(rounded)))
    if -3 <= exponent < 6:
        return f"{rounded:.{max(0, digits - 1 - exponent)}f}"
    return f"{number:.{digits - 1}e}"


def _exact(value: Scalar) -> Scalar:
    """The value as the report's JSON holds it: numpy scalars as Python numbers, non-finite floats as null."""
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        number = float(value)
        return number if math.isfinite(number) else None
    raise ParameterError(f"report value: {_checks.describe(value)} (a {type(value).__name__}), expected a "
                         "number, text, bool or None")


@dataclass(frozen=True)
class Value:
    """One value of a report: shown rounded, its exact value and its report.json path in attributes.

    ``digits``: significant digits shown (numbers only), None for the shortest text that reads back exactly
    (settings, as the user gave them); ``unit`` is shown after it (and marked as words, so a test looking for
    numbers without a key skips ``m/s^1.75``).
    """

    value: Scalar
    key: str
    digits: int | None = 3
    unit: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _exact(self.value))
        _check_key(self.key)
        if self.digits is not None and _checks.integer(f"value {self.key}: significant digits", self.digits,
                                                        minimum=1) > 17:
            raise ParameterError(f"value {self.key}: significant digits {self.digits}, expected at most 17")

    @property
    def text(self) -> str:
        """The value as shown."""
        value = self.value
        if value is None:
            return NOT_AVAILABLE
        if isinstance(value, bool):
            return "yes" if value else "no"
        if isinstance(value, str):
            return value
        if self.digits is None:
            return repr(value) if isinstance(value, float) else format_number(value)
        return format_number(value, self.digits)

    def html(self) -> str:
        """The value's element (``data-key`` and ``data-v``), then its unit."""
        numeric = isinstance(self.value, (int, float)) and not isinstance(self.value, bool)
        title = "not available" if self.value is None else None
        attrs = attributes(class_="num" if numeric else "val", data_key=self.key, data_v=json.dumps(self.value),
                           title=title)
        return f"<span{attrs}>{escape(self.text)}</span>{unit_html(self.unit)}"


_SUPERSCRIPT = str.maketrans("0123456789-", "\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079\u207b")
_POWER = re.compile(r"\^(-?\d+(?:\.\d+)?)")


def unit_text(unit: str) -> str:
    """``unit`` for reading as plain text: integer powers as superscripts (``m/s^2`` -> ``m/s²``), other
    powers kept (``m/s^1.75``)."""
    return _POWER.sub(lambda m: m.group(0) if "." in m.group(1) else m.group(1).translate(_SUPERSCRIPT), unit)


def unit_html(unit: str) -> str:
    """`` unit`` as words (empty for no unit), every power raised (``m/s<sup>1.75</sup>``)."""
    if not unit:
        return ""
    raised = _POWER.sub(lambda m: f"<sup>{m.group(1)}</sup>", escape(unit_text(unit)))
    return f'\u00a0<span class="unit" data-words>{raised}</span>'


class Tone(Enum):
    """How a verdict is coloured. The verdict's words always say the same, so colour is never alone."""

    GOOD = "good"
    CAUTION = "caution"
    BAD = "bad"
    NEUTRAL = "neutral"  # not assessed, or information only

    @property
    def mark(self) -> str:
        """A glyph beside the words (a second cue in print and for colour-blind readers)."""
        return {"good": "\u2713", "caution": "!", "bad": "\u2717", "neutral": "\u2013"}[self.value]


@dataclass(frozen=True)
class Verdict:
    """A verdict cell: colour from ``tone`` and the words ``text``; ``key``: its path in the document (the
    words are then checked against it like a number)."""

    tone: Tone
    text: str
    key: str | None = None

    def __post_init__(self) -> None:
        if not self.text.strip():
            raise ParameterError(f"verdict ({self.tone.value}): empty text; a verdict must say it in words")
        if self.key is not None:
            _check_key(self.key)

    def html(self) -> str:
        """The verdict's element: mark and words on the tone's colour."""
        keyed = attributes(data_key=self.key, data_v=json.dumps(self.text)) if self.key is not None else ""
        return (f'<span class="verdict v-{self.tone.value}"{keyed}><span class="v-mark" aria-hidden="true">'
                f"{self.tone.mark}</span> {escape(self.text)}</span>")


@dataclass(frozen=True)
class Link:
    """A link to another file of the same folder tree: ``href`` is relative (so a zipped folder still works);
    an address with a scheme (``https:``, ``file:``) or an absolute path raises ParameterError."""

    text: str
    href: str

    def __post_init__(self) -> None:
        if not self.href or _SCHEME.match(self.href) or self.href.startswith(("/", "\\")):
            raise ParameterError(f"link {self.text!r}: href {self.href!r}, expected a relative path such as "
                                 "'drive_01/report.html' (reports link to each other relatively)")

    def html(self) -> str:
        """The ``<a>`` element."""
        return f"<a{attributes(href=self.href)}>{escape(self.text)}</a>"


def relative_href(target: str | Path, page: str | Path) -> str:
    """The relative, URL-quoted href from the page file ``page`` to the file ``target``."""
    relative = os.path.relpath(Path(target).absolute(), Path(page).absolute().parent)
    return urllib.parse.quote(PurePosixPath(Path(relative)).as_posix())


#: What a table cell or a fact holds; a str is shown as words (no key), None as an empty cell.
Cell = Value | Verdict | Link | str | None


def render_cell(cell: Cell) -> str:
    """The HTML of ``cell``."""
    if cell is None:
        return ""
    if isinstance(cell, str):
        return escape(cell)
    return cell.html()
