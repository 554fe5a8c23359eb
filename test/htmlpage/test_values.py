"""Cells of a page: numbers rounded for reading with their exact value and report.json path beside them,
verdicts in colour and words, relative links only, text always escaped."""

from __future__ import annotations

import json
import math
from html.parser import HTMLParser
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage import Link, Tone, Value, Verdict, format_number, join_key, relative_href
from seated_occupant.htmlpage.values import unit_html, unit_text

if TYPE_CHECKING:
    from pathlib import Path


class _Elements(HTMLParser):
    """(tag, attributes, text) of every element of a snippet."""

    def __init__(self) -> None:
        super().__init__()
        self.found: list[tuple[str, dict[str, str | None], str]] = []
        self._open: list[int] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self._open.append(len(self.found))
        self.found.append((tag, dict(attrs), ""))

    def handle_endtag(self, tag: str) -> None:
        self._open.pop()

    def handle_data(self, data: str) -> None:
        for index in self._open:
            tag, attrs, text = self.found[index]
            self.found[index] = (tag, attrs, text + data)


def _elements(snippet: str) -> list[tuple[str, dict[str, str | None], str]]:
    parser = _Elements()
    parser.feed(snippet)
    return parser.found


@pytest.mark.parametrize(("value", "digits", "shown"), [
    (0.43125, 3, "0.431"), (9.996, 3, "10.0"), (-0.0012345, 3, "-0.00123"), (123456.7, 3, "123000"),
    (123456.7, 6, "123457"),
    (2.5e-5, 3, "2.50e-05"), (3.2e7, 2, "3.2e+07"), (0.0, 3, "0"), (1.0, 4, "1.000"),
    (3_600_000, 3, "3\u202f600\u202f000"), (np.float32(0.5), 2, "0.50"), (math.nan, 3, "\u2014"),
])
def test_numbers_are_shown_to_their_significant_digits(value: float, digits: int, shown: str) -> None:
    assert format_number(value, digits) == shown


@pytest.mark.parametrize("value", [0.1, 1 / 3, 2.0**-40, 123456789.123, 7, -0.0, 1e300])
def test_the_exact_value_reads_back_as_the_same_json_number(value: float) -> None:
    tag, attrs, text = _elements(Value(value, "locations.floor.axes.z.metrics.rms.value").html())[0]
    assert attrs["data-key"] == "locations.floor.axes.z.metrics.rms.value"
    exact = json.loads(attrs["data-v"] or "")
    assert exact == value and type(exact) is type(value)
    assert text == format_number(value, 3)


def test_non_finite_and_numpy_values_are_what_json_holds() -> None:
    assert Value(math.inf, "a").value is None and Value(np.float64(0.25), "a").value == 0.25
    assert type(Value(np.int64(3), "a").value) is int
    _, attrs, text = _elements(Value(None, "a.b").html())[0]
    assert attrs["data-v"] == "null" and text == "\u2014" and attrs["title"] == "not available"
    _, attrs, text = _elements(Value(True, "a.b").html())[0]
    assert attrs["data-v"] == "true" and text == "yes"
    with pytest.raises(ParameterError, match=r"report value: \[1\] \(a list\)"):
        Value([1], "a")  # type: ignore[arg-type]


def test_exact_digits_show_a_setting_as_given() -> None:
    assert Value(8.0, "o.h", digits=None).text == "8.0" and Value(0.1, "o.h", digits=None).text == "0.1"


def test_units_are_words_with_raised_powers() -> None:
    assert unit_text("m/s^2") == "m/s\u00b2" and unit_text("(m/s^2)^2/Hz") == "(m/s\u00b2)\u00b2/Hz"
    assert unit_text("m/s^1.75") == "m/s^1.75" and unit_text("s^-1") == "s\u207b\u00b9"
    html = unit_html("m/s^1.75")
    assert "<sup>1.75</sup>" in html and "data-words" in html
    assert unit_html("") == ""


@pytest.mark.parametrize("parts", [("locations", "fl.oor"), ("a", "")])
def test_a_key_part_with_a_dot_is_refused(parts: tuple[str, ...]) -> None:
    with pytest.raises(ParameterError, match="report key part"):
        join_key(*parts)


@pytest.mark.parametrize("key", ["", "a..b", ".a", "a."])
def test_a_key_with_an_empty_part_is_refused(key: str) -> None:
    with pytest.raises(ParameterError, match="report key part"):
        Value(1.0, key)


def test_join_key_indexes_lists() -> None:
    assert join_key("recordings", 17, "a8") == "recordings.17.a8"


def test_a_verdict_has_colour_mark_and_words() -> None:
    verdict = Verdict(Tone.BAD, "at or above the exposure limit value", "locations.floor.health.zone")
    tag, attrs, text = _elements(verdict.html())[0]
    assert "v-bad" in (attrs["class"] or "") and "verdict" in (attrs["class"] or "")
    assert text.strip() == f"{Tone.BAD.mark} at or above the exposure limit value"
    assert json.loads(attrs["data-v"] or "") == "at or above the exposure limit value"
    assert len({tone.mark for tone in Tone}) == len(Tone)  # each tone its own glyph, not only its colour
    with pytest.raises(ParameterError, match="empty text"):
        Verdict(Tone.GOOD, " ")


@pytest.mark.parametrize("href", ["https://example.com/r.html", "file:///tmp/r.html", "/tmp/r.html", "",
                                  "C:report.html", "\\\\server\\r.html"])
def test_links_must_be_relative(href: str) -> None:
    with pytest.raises(ParameterError, match="expected a relative path"):
        Link("drive", href)


def test_relative_href_goes_from_the_page_to_the_target(tmp_path: Path) -> None:
    page = tmp_path / "fleet" / "report.html"
    assert relative_href(tmp_path / "fleet" / "drive 01" / "report.html", page) == "drive%2001/report.html"
    assert relative_href(tmp_path / "other" / "report.html", page) == "../other/report.html"


def test_text_cannot_make_markup() -> None:
    hostile = '</script><img src=x onerror="alert(1)">'
    for html in (Value(hostile, "a").html(), Verdict(Tone.GOOD, hostile).html(), Link(hostile, "a.html").html()):
        assert "<img" not in html and "</script>" not in html
