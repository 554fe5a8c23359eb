"""The page machinery in a real browser (headless Debian Chromium, network blocked; see harness.py):
demo pages built from synthetic data (a 1 h, 1 kHz recording; a fleet of 1000 recordings; a one-page
sheet) open without a console error or a request, every plot draws its points, every number equals its
document, the table sorts and filters, links resolve, the sheet prints on one A4 page.

Each demo page is opened once per module (opening costs seconds on a loaded machine); tests that change
a page (zoom, hidden series, filters) put it back.
"""

from __future__ import annotations

import copy
import json
import sys
from typing import TYPE_CHECKING, Any

import pytest

from seated_occupant.htmlpage import PALETTE

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path


@pytest.fixture(scope="module")
def pages(tmp_path_factory: pytest.TempPathFactory, demo: Any) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("pages")
    signals = demo.recording_signals(duration_s=3600.0, rate_hz=1000.0)
    fleet = demo.fleet_document(1000)
    demo.recording_page(signals).write(folder / "report.html")
    demo.fleet_page(fleet).write(folder / "fleet.html")
    demo.exposure_page(signals).write(folder / "exposure.html")
    for entry in fleet["recordings"]:  # the recordings' reports the fleet links to
        if entry["report"]:
            (folder / entry["report"]).parent.mkdir()
            (folder / entry["report"]).write_text("<!DOCTYPE html><title>drive</title>", encoding="utf-8")
    return {"folder": folder, "signals": signals, "fleet": fleet}


def _opened(browser: Any, path: Path) -> Iterator[Any]:
    opened, context = browser.open(path)
    yield opened
    context.close()


@pytest.fixture(scope="module")
def report(browser: Any, pages: dict[str, Any]) -> Iterator[Any]:
    yield from _opened(browser, pages["folder"] / "report.html")


@pytest.fixture(scope="module")
def fleet(browser: Any, pages: dict[str, Any]) -> Iterator[Any]:
    yield from _opened(browser, pages["folder"] / "fleet.html")


def test_report_opens_without_error_or_request_and_draws_every_point(report: Any) -> None:
    assert report.problems() == []
    assert report.wait_for_plots() == 6
    points = report.plot_points()
    assert list(points.values()) == [[2000, 2000]] * 3 + [[36000] * 3, [2048] * 3, [2048] * 2]


def test_every_plot_area_shows_its_series_colour(report: Any) -> None:
    for spec in report.plot_specs():
        inked, area = report.series_pixels(spec["id"], spec["series"][0]["colour"])
        assert inked > 0.002 * area and inked > 300, (spec["title"], inked, area)


def test_a_hidden_series_leaves_its_plot_area_blank(report: Any) -> None:
    # The pixel check itself: with the envelope's edges hidden, its colour (only the band's pale fill is
    # left, far from it) is gone, though axes, grid and labels still ink the canvas.
    plot_id = report.plot_specs()[0]["id"]
    shown, _ = report.series_pixels(plot_id, PALETTE[0])
    report.page.evaluate(f"() => {{ const u = reportPlots['{plot_id}']; u.setSeries(1, {{show: false}});"
                         " u.setSeries(2, {show: false}); }")
    report.page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    hidden, _ = report.series_pixels(plot_id, PALETTE[0])
    report.page.evaluate(f"() => {{ const u = reportPlots['{plot_id}']; u.setSeries(1, {{show: true}});"
                         " u.setSeries(2, {show: true}); }")
    assert hidden < 0.01 * shown, (shown, hidden)


def test_report_numbers_equal_their_document(report: Any, pages: dict[str, Any]) -> None:
    document = pages["signals"].document
    keyed = report.keyed_values()
    assert len(keyed) >= 3 * 11 + 4 + 20  # metrics of three locations, accounting, provenance
    assert report.key_mismatches(document) == []
    assert report.unkeyed_numbers() == []
    altered = copy.deepcopy(document)
    rms = altered["locations"]["floor"]["axes"]["z"]["metrics"]["rms"]
    original = rms["value"]
    rms["value"] = original + 1e-12
    del altered["accounting"]["gaps"]
    assert sorted(report.key_mismatches(altered)) == [
        "accounting.gaps: not in the document ('gaps')",
        f"locations.floor.axes.z.metrics.rms.value: page {json.dumps(original)}, "
        f"document {json.dumps(rms['value'])}"]


def test_zoom_on_one_time_history_zooms_them_all_and_a_double_click_resets(report: Any) -> None:
    ranges = ("() => Object.values(reportPlots).filter(u => u.group === 'time')"
              ".map(u => [u.scales.x.min, u.scales.x.max])")
    before = report.page.evaluate(ranges)
    first = report.plot_specs()[0]["id"]
    box = report.page.locator(f"#{first} .u-over").bounding_box()
    y = box["y"] + box["height"] / 2
    report.page.mouse.move(box["x"] + 0.4 * box["width"], y)
    report.page.mouse.down()
    report.page.mouse.move(box["x"] + 0.5 * box["width"], y, steps=5)
    report.page.mouse.up()
    zoomed = report.page.evaluate(ranges)
    assert len(zoomed) == 4 and all(hi - lo < 0.2 * 3600 for lo, hi in zoomed)
    assert all(z == pytest.approx(zoomed[0]) for z in zoomed)
    report.page.mouse.dblclick(box["x"] + 0.5 * box["width"], y)
    assert report.page.evaluate(ranges)[0] == pytest.approx(before[0])


def _matching(fleet: Any) -> int:
    """Rows the filters keep (on every page), counted by paging through them."""
    rows = len(fleet.every_row("r => r.dataset.status"))
    assert rows == fleet.table_state()["matching"]
    return rows


def test_fleet_table_shows_one_page_and_its_data_holds_every_row(fleet: Any, pages: dict[str, Any]) -> None:
    recordings = pages["fleet"]["recordings"]
    assert fleet.table_state() == {"first": 0, "shown": 100, "matching": 1000, "rows": 1000}
    assert fleet.page.locator("table.data tbody tr").count() == 100  # the DOM holds one page
    assert fleet.page.locator(".pager output").inner_text() == "rows 1\u2013100 of 1000"
    wrong, keys = fleet.paged_key_mismatches(pages["fleet"])
    assert wrong == []
    present = {f"recordings.{i}.{c}" for i, r in enumerate(recordings) for c in ("speed_kmh", "a8", "vdv")}
    assert present <= keys  # every number of all 1000 rows was on a page, equal to its document value
    assert fleet.unkeyed_numbers() == []
    fleet.page.locator(".pager select").select_option("0")  # all: the whole table in the DOM (to print it)
    assert fleet.page.locator("table.data tbody tr").count() == 1000
    assert fleet.key_mismatches(pages["fleet"]) == []
    fleet.page.locator(".pager select").select_option("100")
    assert fleet.table_state()["shown"] == 100


def test_fleet_table_sorts_by_exact_values_with_empty_cells_last(fleet: Any, pages: dict[str, Any]) -> None:
    assert fleet.problems() == []
    a8 = [r["a8"] for r in pages["fleet"]["recordings"]]
    heading = fleet.page.locator("table.data th", has_text="A(8)").locator("button")
    column = "r => JSON.parse(r.cells[3].querySelector('[data-v]').dataset.v)"
    heading.click()
    ascending = fleet.every_row(column)
    heading.click()
    descending = fleet.every_row(column)
    present = sorted(v for v in a8 if v is not None)
    assert ascending == present + [None] * a8.count(None)
    assert descending == present[::-1] + [None] * a8.count(None)
    assert fleet.page.locator("table.data th[aria-sort=descending]").inner_text().startswith("A(8)")


def test_fleet_table_filters_by_status_words_and_range(fleet: Any, pages: dict[str, Any]) -> None:
    recordings = pages["fleet"]["recordings"]
    panel = fleet.page.locator(".filters")
    status, road = panel.locator("select[data-filter=status]"), panel.get_by_label("road class")
    low = panel.locator("input[data-filter=min][data-col='3']")
    status.select_option("failed")
    assert _matching(fleet) == sum(r["status"] == "failed" for r in recordings) > 0
    status.select_option("ok")
    assert _matching(fleet) == sum(r["status"] == "ok" for r in recordings) > 100  # more than one page
    road.select_option("C")
    low.fill("0.5")
    want = sum(r["status"] == "ok" and r["road_class"] == "C" and r["a8"] >= 0.5 for r in recordings)
    assert _matching(fleet) == want > 0
    assert fleet.page.locator(".pager output").inner_text() == (f"rows 1\u2013{min(want, 100)} of {want}, "
                                                                f"{len(recordings) - want} filtered out")
    low.fill("1e9")
    assert _matching(fleet) == 0
    assert fleet.page.locator(".pager output").inner_text() == "no row of 1000 matches the filters"
    fleet.page.evaluate("() => { const all = [...document.querySelectorAll('.filters [data-filter]')];"
                        " all.forEach(c => { c.value = ''; }); all[0].dispatchEvent(new Event('input')); }")
    assert _matching(fleet) == len(recordings)


def test_fleet_pager_moves_through_the_rows(fleet: Any) -> None:
    pager = fleet.page.locator(".pager")
    pager.locator("button[data-page=last]").click()
    assert fleet.table_state() == {"first": 900, "shown": 100, "matching": 1000, "rows": 1000}
    assert pager.locator("button[data-page=next]").is_disabled()
    pager.locator("button[data-page=previous]").click()
    assert fleet.table_state()["first"] == 800
    pager.locator("select").select_option("500")
    assert fleet.table_state()["first"] == 0 and fleet.table_state()["shown"] == 500
    assert pager.locator("output").inner_text() == "rows 1\u2013500 of 1000"
    pager.locator("select").select_option("100")
    assert fleet.problems() == []


def test_fleet_links_lead_to_existing_reports(fleet: Any, pages: dict[str, Any]) -> None:
    recordings = pages["fleet"]["recordings"]
    problems, links = [], []
    for _ in fleet.pages():
        problems += fleet.link_problems()
        links += fleet.links()
    assert problems == []
    assert sorted(links) == sorted(pages["folder"] / r["report"] for r in recordings if r["report"] is not None)
    missing = pages["folder"] / recordings[5]["report"]
    missing.rename(missing.with_suffix(".moved"))
    try:
        assert fleet.link_problems() == [f"{recordings[5]['report']}: no file {missing}"]
    finally:
        missing.with_suffix(".moved").rename(missing)


def test_exposure_sheet_prints_on_one_a4_page(open_page: Any, pages: dict[str, Any]) -> None:
    sheet = open_page(pages["folder"] / "exposure.html")
    assert sheet.problems() == [] and sheet.wait_for_plots() == 1
    assert sheet.pdf_pages() == 1
    # Its policy refuses a request before it leaves the page (the harness's route never sees one).
    sheet.page.evaluate("() => fetch('https://example.invalid/data.json').catch(() => null)")
    sheet.page.wait_for_function("() => true")  # one round trip: the refusal is logged by now
    assert sheet.blocked == [] and any("Content Security Policy" in e for e in sheet.console_errors)


def test_the_harness_blocks_and_reports_a_request(open_page: Any, tmp_path: Path) -> None:
    raw = tmp_path / "raw.html"  # no policy: the harness's route aborts the request and logs it
    raw.write_text('<!DOCTYPE html><img src="https://example.invalid/logo.png"><p>raw</p>', encoding="utf-8")
    opened = open_page(raw, wait_for_plots=False)
    assert opened.blocked == ["https://example.invalid/logo.png"]


def test_without_a_browser_the_tests_skip_saying_how_to_get_one(monkeypatch: pytest.MonkeyPatch,
                                                                tmp_path: Path) -> None:
    harness = sys.modules["browser_harness"]
    monkeypatch.setattr(harness, "CHROMIUM", tmp_path / "chromium")
    reason = harness.browser_unavailable()
    assert reason is not None and "apt-get install chromium fonts-dejavu-core" in reason
    assert str(tmp_path / "chromium") in reason
