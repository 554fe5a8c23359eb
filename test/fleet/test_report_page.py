"""The fleet's report.html opened in headless Chromium (test/htmlpage/harness.py): no console error or
request, every number equal to the results table (or fleet.json) at its data-key, sorting and filtering,
links to the recordings' own reports, plots drawn; and once through the fleet command on real recordings.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from seated_occupant.comfort.assessment import EU_A8_ACTION, EU_A8_LIMIT, ExposureZone
from seated_occupant.fleet.report_page import REPORT_PAGE_NAME, fleet_page, recording_links, write_report_page
from seated_occupant.fleet.schema import COLUMN_NAMES, Status
from seated_occupant.fleet.table import read_table
from seated_occupant.fleet.tasks import report_folder_name
from seated_occupant.htmlpage import Page, Paragraph
from seated_occupant.offline.files import output_name

if TYPE_CHECKING:

    from conftest import Fleet

RUNNER = Path(__file__).with_name("run_fleet_testing.py")
ROAD = ("A", "B", "C", None)
ERROR = "/data/bad_07: topic /imu: 2 message(s), 2 usable, 0.01 s of signal; nothing to assess"


def _row(**fields: Any) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COLUMN_NAMES)
    row.update({"error": "", **fields})
    return row


def _synthetic_table() -> list[dict[str, Any]]:
    """Rows as results.parquet holds them: 8 recordings (floor, trunk, head), one on a seat sensor, one failed;
    road class and speed on most."""
    rows = []
    for i in range(8):
        a8 = [0.3, 0.8, 1.3][i % 3] * (1 + 0.01 * i)
        common = {"recording": f"/data/drive_{i:02d}", "task_key": f"{i:02d}" * 16, "status": Status.OK.value,
                  "road_class": ROAD[i % 4], "speed_mps": None if i % 4 == 3 else 10.0 + 2.5 * i,
                  "duration_s": 600.0 + i, "sth_peak_frequency_hz": 4.5 + 0.1 * i, "sth_peak_gain": 1.5 + 0.01 * i,
                  "dropped_samples": i, "model_restarts": 0}
        zone = ExposureZone.of(a8, EU_A8_ACTION, EU_A8_LIMIT)
        sensor = "seat" if i == 5 else "floor"
        rows.append(_row(**common, location=sensor, a8=a8, a8_eu_zone=zone.value, daily_vdv=8.0 + i / 3,
                         daily_vdv_eu_zone=ExposureZone.BELOW_ACTION.value, total_value=a8 * 1.1, a_w_z=a8))
        if sensor == "floor":
            rows.append(_row(**common, location="trunk", a_w_z=a8 * 0.9))
            rows.append(_row(**common, location="head", a_w_z=a8 * 0.7 + 1e-9 * i))
    rows.insert(9, _row(recording="/data/bad_07", task_key="ff" * 16, status=Status.FAILED.value, error=ERROR))
    return rows


def _manifest(rows: list[dict[str, Any]]) -> dict[str, Any]:
    keys = {r["task_key"]: r["status"] for r in rows}
    counts = {s: sum(v == s for v in keys.values()) for s in (Status.OK.value, Status.FAILED.value)}
    return {"tool": "seated_occupant fleet", "package_version": "0.1.0", "run_digest": "ab" * 32,
            "options": {"topic": None, "param": []}, "inputs": ["/data"], "recordings": len(keys), "counts": counts,
            "state": "complete", "started_utc": "2026-12-20T00:00:00.123456+00:00"}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The page of the synthetic table in an output folder where drive_00 has a report.html, drive_01 only a
    report.json, the rest none."""
    out = tmp_path_factory.mktemp("fleet_report") / "out"
    rows, reports = _synthetic_table(), {}
    for i, name in ((0, "report.html"), (1, "report.json")):
        row = rows[3 * i]
        folder = out / "reports" / report_folder_name(row["recording"], row["task_key"]) / output_name(row["recording"])
        folder.mkdir(parents=True)
        if name == "report.html":
            Page("drive_00", [Paragraph("one recording")]).write(folder / name)
        else:
            (folder / name).write_text("{}\n")
        reports[row["task_key"]] = folder / name
    manifest = _manifest(rows)
    write_report_page(rows, out / REPORT_PAGE_NAME, manifest=manifest, out_dir=out)
    return {"out": out, "rows": rows, "manifest": manifest, "reports": reports,
            "document": {"results": rows, "fleet": manifest}}


@pytest.fixture
def page(open_page: Any, synthetic: dict[str, Any]) -> Any:
    return open_page(synthetic["out"] / REPORT_PAGE_NAME)


def _visible_rows(page: Any) -> int:
    return int(page.page.evaluate("() => [...document.querySelectorAll('table.data tbody tr')]"
                                  ".filter(r => !r.hidden).length"))


def _column_values(page: Any, column: str) -> list[Any]:
    """data-v of the cells keyed ``results.*.column``, in the order shown."""
    values = page.page.evaluate(f"() => [...document.querySelectorAll('table.data tbody tr')]"
                                f".map(r => r.querySelector('[data-key$=\".{column}\"]'))"
                                f".map(e => e ? e.dataset.v : null)")
    return [None if v is None else json.loads(v) for v in values]


def test_every_number_is_the_table_value_at_its_key_and_the_plots_drew(page: Any, synthetic: dict[str, Any]) -> None:
    assert page.problems() == []
    assert page.key_mismatches(synthetic["document"]) == []
    assert page.unkeyed_numbers() == []
    keys = {k for k, _ in page.keyed_values()}
    assert {"results.0.a8", "results.9.error", "results.2.a_w_z", "fleet.counts.failed"} <= keys
    seat = next(i for i, r in enumerate(synthetic["rows"]) if r["location"] == "seat")
    assert f"results.{seat}.a8" in keys  # the seat-sensor recording shows its seat row
    assert page.wait_for_plots() == 4  # A(8) and daily VDV: histogram and cumulative share
    ok = sum(r["a8"] is not None for r in synthetic["rows"])
    cumulative = [p for p in page.plot_points().values() if p == [ok]]
    assert len(cumulative) == 2
    spec = page.plot_specs()[0]
    drawn, _ = page.series_pixels(spec["id"], spec["series"][0]["colour"])
    assert drawn > 200
    assert {m["label"] for m in spec["marks"]} == {"EU action value", "EU limit value"}


def test_table_sorts_by_a_click_on_a_heading(page: Any, synthetic: dict[str, Any]) -> None:
    heading = page.page.locator("table.data th").filter(has_text=re.compile(r"^A\(8\)\s*m"))
    heading.locator("button").click()
    a8 = [r["a8"] for r in synthetic["rows"] if r["a8"] is not None]
    assert _column_values(page, "a8") == [*sorted(a8), None]  # the failed recording's empty cell last
    heading.locator("button").click()
    assert _column_values(page, "a8") == [*sorted(a8, reverse=True), None]
    assert page.problems() == []


def test_table_filters_by_status_and_by_each_metadata_column(page: Any, synthetic: dict[str, Any]) -> None:
    panel = page.page.locator(".filters")
    recordings = {r["task_key"]: r for r in synthetic["rows"] if r["location"] in (None, "floor", "seat")}
    assert _visible_rows(page) == len(recordings) == 9
    panel.locator("select[data-filter=status]").select_option("failed")
    assert _visible_rows(page) == 1
    shown = page.page.locator("table.data tbody tr:not([hidden])")
    assert ERROR in shown.inner_text()  # the failed recording shows its error
    panel.locator("select[data-filter=status]").select_option("")
    panel.get_by_label("road class").select_option("B")
    assert _visible_rows(page) == sum(r["road_class"] == "B" for r in recordings.values()) == 2
    panel.get_by_label("road class").select_option("")
    speed_column = page.page.evaluate("() => [...document.querySelectorAll('table.data th')]"
                                      ".findIndex(h => h.textContent.startsWith('speed'))")
    panel.locator(f"input[data-filter=min][data-col='{speed_column}']").fill("20")
    want = sum(r["speed_mps"] is not None and r["speed_mps"] >= 20 for r in recordings.values())
    assert _visible_rows(page) == want > 0
    assert page.problems() == []


def test_links_lead_to_each_recordings_own_report(page: Any, open_page: Any, synthetic: dict[str, Any]) -> None:
    assert page.link_problems() == []
    assert sorted(page.links()) == sorted(synthetic["reports"].values())
    target = next(p for p in page.links() if p.name == "report.html")
    assert open_page(target).problems() == []


def test_a_fleet_of_more_than_a_page_shows_every_row_page_by_page(open_page: Any, tmp_path: Path) -> None:
    rows = []
    for i in range(250):  # 5 pages of 50 recordings: floor and head rows, every 37th failed
        common = {"recording": f"/data/drive_{i:03d}", "task_key": f"{i:032x}", "road_class": ROAD[i % 3],
                  "speed_mps": 10.0 + i / 10}
        if i % 37 == 36:
            rows.append(_row(**common, status=Status.FAILED.value, error=f"/data/drive_{i:03d}: no message"))
            continue
        a8 = 0.2 + i / 250
        common.update(status=Status.OK.value, duration_s=600.0 + i, sth_peak_frequency_hz=4.5)
        rows += [_row(**common, location="floor", a8=a8, a_w_z=a8, daily_vdv=8.0 + i / 100,
                      a8_eu_zone=ExposureZone.of(a8, EU_A8_ACTION, EU_A8_LIMIT).value,
                      daily_vdv_eu_zone=ExposureZone.BELOW_ACTION.value),
                 _row(**common, location="head", a_w_z=a8 * 0.7)]
    out = tmp_path / "out"
    for row in rows:  # every recording has its own report
        folder = out / "reports" / report_folder_name(row["recording"], row["task_key"]) / output_name(row["recording"])
        folder.mkdir(parents=True, exist_ok=True)
        Page(row["recording"], [Paragraph("one recording")]).write(folder / "report.html", force=True)
    write_report_page(rows, out / REPORT_PAGE_NAME, manifest=_manifest(rows), out_dir=out)
    opened = open_page(out / REPORT_PAGE_NAME)
    assert opened.problems() == [] and opened.table_state() == {"first": 0, "shown": 50, "matching": 250,
                                                                "rows": 250}
    wrong, keys = opened.paged_key_mismatches({"results": rows, "fleet": _manifest(rows)})
    assert wrong == []
    first_rows = {r["task_key"]: i for i, r in reversed(list(enumerate(rows)))}
    shown = {f"results.{i}.{'error' if rows[i]['a8'] is None else 'a8'}" for i in first_rows.values()}
    assert len(shown) == 250 and shown <= keys  # every recording's row was on a page
    links, problems = [], []
    for _ in opened.pages():
        links += opened.links()
        problems += opened.link_problems()
    assert problems == [] and len(links) == len(set(links)) == 250
    assert opened.every_row("r => r.dataset.status").count(Status.FAILED.value) == 250 // 37
    assert open_page(links[-1]).problems() == []


def test_a_page_without_values_or_metadata_says_so() -> None:
    failed = [r for r in _synthetic_table() if r["status"] == Status.FAILED.value]
    html = fleet_page(failed, _manifest(failed), {}).render()
    assert "No A(8)" in html and "road class" not in html and ERROR in html
    assert recording_links(failed, Path("/nonexistent"), Path("/nonexistent/report.html")) == {}


def test_the_fleet_command_writes_report_html_linking_its_reports(
        fleet: Fleet, tmp_path: Path, open_page: Any, shared_cluster: Any) -> None:
    out = tmp_path / "out"
    bad = next(p for p in fleet.corrupt if p.name == "garbage.mcap")
    # In a process of its own: the session's browser (Playwright) holds this thread's event loop.
    command = [sys.executable, str(RUNNER), str(fleet.good[0]), str(bad), "--out", str(out), "--reports",
               "--scheduler", str(shared_cluster.scheduler), "--no-progress"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert done.returncode == 1, done.stderr  # one recording failed
    document = {"results": read_table(out).to_pylist(), "fleet": json.loads((out / "fleet.json").read_text())}
    opened = open_page(out / REPORT_PAGE_NAME)
    assert opened.problems() == [] and opened.link_problems() == []
    assert opened.key_mismatches(document) == [] and opened.unkeyed_numbers() == []
    assert [p.parent.parent.parent for p in opened.links()] == [out / "reports"]  # the good one's report
    assert opened.wait_for_plots() == 4
    assert "garbage.mcap" in opened.page.locator("table.data tbody tr[data-status=failed]").inner_text()
