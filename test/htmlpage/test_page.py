"""Pages as files: self-contained (no address to fetch, a policy that forbids fetching), scripts only where
needed, tables with their filters, hostile text inert, and writing that never loses a file it did not make."""

from __future__ import annotations

import json
import re
from html import escape
from html.parser import HTMLParser
from typing import TYPE_CHECKING, Any

import pytest

from seated_occupant.errors import OutputExistsError, OutputFolderError, ParameterError
from seated_occupant.htmlpage import (
    Axis,
    Column,
    Facts,
    Line,
    Link,
    Notice,
    Page,
    PrintLayout,
    Provenance,
    Row,
    Section,
    Table,
    Tone,
    Value,
    Verdict,
    assets,
    is_package_page,
    time_history,
)

if TYPE_CHECKING:
    from pathlib import Path


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.scripts: list[str] = []
        self.text = ""  # the text outside scripts
        self._in_script = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        self._in_script = tag == "script"
        if self._in_script:
            self.scripts.append("")

    def handle_endtag(self, tag: str) -> None:
        self._in_script = False

    def handle_data(self, data: str) -> None:
        if self._in_script:
            self.scripts[-1] += data
        else:
            self.text += data


def _parse(html: str) -> _Tags:
    parser = _Tags()
    parser.feed(html)
    return parser


def _plot_page(title: str = "drive") -> Page:
    return Page(title, [time_history("floor", [0.0, 1.0, 2.0], [Line("z", [0.0, 1.0, 0.5])], Axis("a", "m/s^2"))])


def test_a_page_fetches_nothing(demo: Any) -> None:
    html = demo.fleet_page(demo.fleet_document(40)).render()
    parsed = _parse(html)
    assert not [t for t, a in parsed.tags if t in {"link", "img", "iframe", "object", "embed", "base"}]
    assert not [a for _, a in parsed.tags if "src" in a or "srcset" in a]
    hrefs = [a["href"] or "" for t, a in parsed.tags if "href" in a]
    assert hrefs and all(not re.match(r"[a-z][a-z0-9+.-]*:|/", h, re.IGNORECASE) for h in hrefs)
    policy = next(a["content"] for t, a in parsed.tags if a.get("http-equiv") == "Content-Security-Policy")
    assert policy is not None and "default-src 'none'" in policy and "connect-src" not in policy
    assert not re.search(r"\burl\(", html)  # no stylesheet reference either


def test_plots_bring_uplot_and_its_licence_once() -> None:
    html = _plot_page().render()
    assert html.count(assets.uplot_script()[:200]) == 1
    licence_at, script_at = html.index("Permission is hereby granted"), html.index("var uPlot=")
    assert licence_at < script_at and "Leon Sorokin" in html
    assert "var uPlot=" not in Page("table only", [Table(["a"], [["x"]])]).render()


def test_the_table_script_comes_with_an_interactive_table_only() -> None:
    table_js = assets.own_asset("table.js")[:80]
    assert table_js in Page("t", [Table(["a"], [["x"]], interactive=True)]).render()
    assert table_js not in Page("t", [Table(["a"], [["x"]])]).render()


def test_hostile_text_stays_text() -> None:
    hostile = "</script><script>alert(1)</script><!--"
    page = Page(hostile, [Section(hostile, [Notice(Tone.BAD, hostile),
                                            Table([hostile], [Row([hostile], status=hostile)], interactive=True),
                                            Provenance({hostile: hostile})]),
                          time_history(hostile, [0.0, 1.0], [Line(hostile, [1.0, 2.0])], Axis(hostile))])
    parsed = _parse(page.render())
    scripts = [a for t, a in parsed.tags if t == "script"]
    assert len(scripts) == 5  # table rows, plot data, uPlot, plots.js, table.js: none of the text became a script
    data = json.loads(next(s for s in parsed.scripts if s.startswith("[{")))
    assert data[0]["title"] == hostile and data[0]["series"][0]["label"] == hostile
    rows = json.loads(next(s for s in parsed.scripts if s.startswith("[[")))
    assert rows[0][1:] == [hostile, hostile] and escape(hostile) in rows[0][0]


def test_a_table_needs_one_cell_per_column() -> None:
    with pytest.raises(ParameterError, match="row 2 has 1 cells, expected 2"):
        Page("t", [Table(["a", "b"], [["x", "y"], ["z"]], caption="fleet")]).render()


def _filters(table: Table) -> list[dict[str, str | None]]:
    return [a for t, a in _parse(Page("t", [table]).render()).tags if "data-filter" in a]


def test_filters_follow_the_columns() -> None:
    rows = [Row([Link(f"drive {i}", f"d{i}/report.html"), "ABC"[i % 3], Value(i * 0.5, f"r.{i}.speed"),
                 Verdict(Tone.GOOD if i % 2 else Tone.CAUTION, "ok" if i % 2 else "caution"), f"error {i}",
                 "failed" if i == 4 else "ok"], status="failed" if i == 4 else "ok") for i in range(30)]
    table = Table(["recording", "road class", Column("speed", "km/h"), "verdict", "error", "status"], rows,
                  interactive=True)
    kinds = [(a["data-filter"], a.get("data-col")) for a in _filters(table)]
    assert kinds == [("status", None), ("contains", "0"), ("equals", "1"), ("min", "2"), ("max", "2"),
                     ("equals", "3"), ("contains", "4")]  # status column: the status filter serves it
    heads = [a for t, a in _parse(Page("t", [table]).render()).tags if t == "th"]
    assert [h["data-type"] for h in heads] == ["text", "text", "number", "text", "text", "text"]


def test_an_interactive_table_has_one_page_in_the_html_and_every_row_as_data() -> None:
    rows = [Row([f"drive {i}", Value(i * 0.25 if i % 7 else None, f"r.{i}.a8", unit="m/s^2")],
                status="ok" if i % 7 else "failed") for i in range(250)]
    parsed = _parse(Page("t", [Table(["recording", Column("A(8)", "m/s^2")], rows, interactive=True)]).render())
    assert sum(t == "tr" for t, _ in parsed.tags) == 1 + 100  # the heading and the first page
    data = json.loads(next(s for s in parsed.scripts if s.startswith("[[")))
    assert len(data) == 250
    assert data[3][1:] == ["ok", "drive 3", 0.75] and data[7][1:] == ["failed", "drive 7", None]
    assert 'data-key="r.3.a8" data-v="0.75"' in data[3][0]  # a row's HTML as a static table has it
    pager = [a for t, a in parsed.tags if t == "option" and "selected" in a]
    assert pager == [{"value": "100", "selected": None}]
    assert "rows 1\u2013100 of 250" in parsed.text
    with pytest.raises(ParameterError, match="rows per page 30, expected one of"):
        Page("t", [Table(["a"], [["x"]], interactive=True, page_rows=30)]).render()


def test_a_static_table_has_no_controls() -> None:
    html = Page("t", [Table(["a", Column("b", "m/s^2")], [["x", Value(1.0, "k")]])]).render()
    assert "<button" not in html and 'class="filters"' not in html and "data-interactive" not in html


def test_print_layout_is_a_body_class() -> None:
    body = [a for t, a in _parse(Page("t", [], print_layout=PrintLayout.ONE_PAGE).render()).tags if t == "body"]
    assert body[0]["class"] == "print-one-page"
    assert "@page { size: A4" in assets.own_asset("print.css")


def _keyed(html: str) -> dict[str, Any]:
    return {a["data-key"] or "": json.loads(a["data-v"] or "") for _, a in _parse(html).tags if "data-key" in a}


def test_every_number_of_the_demo_report_is_keyed_to_its_document(demo: Any) -> None:
    signals = demo.recording_signals(duration_s=60.0)
    html = demo.recording_page(signals).render()
    keyed = _keyed(html)
    numbers = [a for _, a in _parse(html).tags if a.get("class") == "num"]
    assert numbers and all("data-key" in a for a in numbers)
    for key, value in keyed.items():
        node: Any = signals.document
        for part in key.split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
        assert node == value, key
    assert "locations.floor.axes.z.metrics.rms.value" in keyed and "provenance.options.daily_exposure_h" in keyed


def test_write_is_atomic_and_replaces_only_its_own_pages(tmp_path: Path) -> None:
    target = tmp_path / "report.html"
    assert _plot_page().write(target) == target and is_package_page(target)
    _plot_page("second").write(target)  # its own page: replaced
    assert "<title>second</title>" in target.read_text(encoding="utf-8")
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]  # no partial file left
    foreign = tmp_path / "notes.html"
    foreign.write_text("<html>mine</html>", encoding="utf-8")
    with pytest.raises(OutputExistsError, match="not written by this package") as refused:
        _plot_page().write(foreign)
    assert refused.value.parameters == ("force",) and foreign.read_text(encoding="utf-8") == "<html>mine</html>"
    _plot_page().write(foreign, force=True)
    assert is_package_page(foreign)


def test_write_names_a_missing_folder_or_a_folder_given_as_page(tmp_path: Path) -> None:
    with pytest.raises(OutputFolderError, match="does not exist"):
        _plot_page().write(tmp_path / "missing" / "report.html")
    with pytest.raises(OutputFolderError, match="is a folder"):
        _plot_page().write(tmp_path)


def test_facts_and_provenance_key_every_leaf() -> None:
    html = Page("t", [Facts([("samples", Value(10, "accounting.samples")), ("note", "words")]),
                      Provenance({"options": {"rate": 1000.0, "names": ["a", "b"], "none": None}})]).render()
    assert _keyed(html) == {"accounting.samples": 10, "provenance.options.rate": 1000.0,
                            "provenance.options.names.0": "a", "provenance.options.names.1": "b",
                            "provenance.options.none": None}
    with pytest.raises(ParameterError, match="provenance provenance.when: datetime"):
        import datetime

        Page("t", [Provenance({"when": datetime.datetime.now()})]).render()
