"""The fleet's ``report.html``: the table of recordings, the exposure distributions, links to each drive.

One self-contained page (:mod:`seated_occupant.htmlpage`) in the top of the fleet output folder, beside
``results.parquet``:

* the run's counts by status (from ``fleet.json``) and, for recordings that failed, a notice;
* one row per recording (its sensor location's row of the results table: floor, or seat for a seat-surface
  sensor; the single row of a failed recording, with its error), sortable by any column and filterable by
  status and by every metadata column the recordings carry (road class, speed), 50 to a page;
* histograms and cumulative shares of A(8) and daily VDV against the EU 2002/44/EC action and limit values;
* the run's provenance (``fleet.json``, complete).

Every number carries ``data-key``, its place in the data the page was made from: ``results.ROW.COLUMN``
is row ``ROW`` (0-based, in file order) of ``results.parquet`` / ``results.csv``, and ``fleet.PATH`` the
value at ``PATH`` in ``fleet.json``. A recording links to its own report where ``reports/`` holds one
(``--reports``, in this run or an earlier one with the same key): its ``report.html`` where ``process``
wrote one, else its ``report.json``. Links are relative, so the zipped folder still works.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seated_occupant.comfort.assessment import (
    EU_A8_ACTION,
    EU_A8_LIMIT,
    EU_VDV_ACTION,
    EU_VDV_LIMIT,
)
from seated_occupant.fleet.outfolder import REPORT_PAGE_NAME, REPORTS_NAME
from seated_occupant.fleet.schema import COLUMNS, Status
from seated_occupant.fleet.tasks import report_folder_name
from seated_occupant.htmlpage import (
    Axis,
    Block,
    Cell,
    Column,
    Facts,
    Link,
    Mark,
    Notice,
    Page,
    Paragraph,
    Provenance,
    Row,
    Section,
    Table,
    Tone,
    Value,
    Verdict,
    distribution_plot,
    join_key,
    relative_href,
)
from seated_occupant.offline.files import REPORT_FILE, REPORT_PAGE_FILE, output_name
from seated_occupant.offline.verdicts import verdict_tone

__all__ = ["FLEET_PAGE_ROWS", "RECORDING_PAGES", "REPORT_PAGE_NAME", "fleet_page", "recording_links",
           "write_report_page"]

#: What a recording's row links to, the first that exists in its process output folder.
RECORDING_PAGES = (REPORT_PAGE_FILE, REPORT_FILE)
RESULTS_KEY, FLEET_KEY = "results", "fleet"
TableRow = Mapping[str, Any]

_UNITS = {c.name: "" if c.unit == "1" else c.unit for c in COLUMNS}  # "1": a ratio
# Value columns after the metadata: (results table column, heading, from the head's row). Kept to what a
# fleet is sorted by: the page's open time grows with its cells (benchmarks/bench_html.py); the rest of a
# recording's values are in results.csv and in its own report.
_NUMBERS = (("duration_s", "duration", False), ("a8", "A(8)", False), ("a8_eu_zone", "A(8) EU 2002/44/EC", False),
            ("daily_vdv", "daily VDV", False), ("daily_vdv_eu_zone", "VDV EU 2002/44/EC", False),
            ("a_w_z", "head a_w z", True), ("sth_peak_frequency_hz", "STH peak", False))
_METADATA = (("road_class", "road class"), ("speed_mps", "speed"))
# Recordings on one page of the table (the rest are data until the reader pages, sorts or filters): a page's
# open time grows with the table cells in its DOM (benchmarks/bench_html.py).
FLEET_PAGE_ROWS = 50


def _recordings(rows: Sequence[TableRow]) -> list[tuple[int, TableRow, int | None]]:
    """Per recording, in table order: (index of its first row, that row, index of its head row or None).

    The first row is the sensor location's (floor or seat come first in a recording's rows), or the one
    row of a failed recording.
    """
    first: dict[str, int] = {}
    head: dict[str, int] = {}
    for index, row in enumerate(rows):
        first.setdefault(row["task_key"], index)
        if row["location"] == "head":
            head.setdefault(row["task_key"], index)
    return [(index, rows[index], head.get(key)) for key, index in first.items()]


def recording_links(rows: Sequence[TableRow], out_dir: Path, page: Path) -> dict[str, str]:
    """Relative hrefs from ``page`` to each recording's own report under ``out_dir/reports``, by task key,
    for the recordings that have one (``report.html``, else ``report.json``)."""
    reports = out_dir / REPORTS_NAME
    links: dict[str, str] = {}
    if not reports.is_dir():
        return links
    for _, row, _ in _recordings(rows):
        folder = reports / report_folder_name(row["recording"], row["task_key"]) / output_name(row["recording"])
        target = next((folder / n for n in RECORDING_PAGES if (folder / n).is_file()), None)
        if target is not None:
            links[row["task_key"]] = relative_href(target, page)
    return links


def _key(index: int, column: str) -> str:
    return join_key(RESULTS_KEY, index, column)


def _cell(rows: Sequence[TableRow], index: int | None, column: str) -> Cell:
    """The results table's value at row ``index``, ``column`` as a cell (a zone as a verdict)."""
    if index is None:
        return None
    value = rows[index][column]
    if column.endswith("_eu_zone"):
        return Verdict(verdict_tone(value), value, _key(index, column)) if value else None
    return Value(value, _key(index, column))


def _table(rows: Sequence[TableRow], links: Mapping[str, str]) -> Table:
    recordings = _recordings(rows)
    metadata = [(c, t) for c, t in _METADATA if any(r[c] is not None for _, r, _ in recordings)]
    failed = any(r["status"] != Status.OK.value for _, r, _ in recordings)
    columns: list[Column | str] = ["recording", "status",
                                   *(Column(t, _UNITS[c]) for c, t in metadata),
                                   *(Column(t, _UNITS[c]) for c, t, _ in _NUMBERS), *(["error"] if failed else [])]
    table_rows = []
    for index, row, head in recordings:
        name = Path(row["recording"]).name
        link = links.get(row["task_key"])
        cells: list[Cell] = [Link(name, link) if link else name, row["status"]]
        cells += [_cell(rows, index, c) for c, _ in metadata]
        cells += [_cell(rows, head if from_head else index, c) for c, _, from_head in _NUMBERS]
        if failed:
            cells.append(_cell(rows, index, "error") if row["status"] != Status.OK.value else None)
        table_rows.append(Row(cells, status=row["status"]))
    return Table(columns, table_rows, caption="recordings: values at the sensor location (floor or seat); head a_w "
                 "z: the model's head", interactive=True, page_rows=FLEET_PAGE_ROWS)


def _distributions(rows: Sequence[TableRow]) -> list[Block]:
    sensor = [r for _, r, _ in _recordings(rows) if r["status"] == Status.OK.value]
    blocks: list[Block] = []
    for column, label, action, limit in (("a8", "A(8)", EU_A8_ACTION, EU_A8_LIMIT),
                                         ("daily_vdv", "daily VDV", EU_VDV_ACTION, EU_VDV_LIMIT)):
        values = [r[column] for r in sensor if r[column] is not None]
        if not values:
            blocks.append(Paragraph(f"No {label}: no recording was processed with a value of it."))
            continue
        axis = Axis(label, _UNITS[column])
        marks = [Mark(action, "EU action value", on_x=True, colour="#b8860b"),
                 Mark(limit, "EU limit value", on_x=True, colour="#b22222")]
        bins = max(5, min(40, int(math.sqrt(len(values))) + 1))
        title = f"{label} of {len(values)} recording" + ("s" if len(values) != 1 else "")
        blocks += [distribution_plot(title, values, axis, marks=marks, bins=bins),
                   distribution_plot(f"{label}, share of recordings at or below", values, axis, marks=marks,
                                     cumulative=True)]
    return [Paragraph("Sensor location values; dashed: the EU 2002/44/EC exposure action and limit values."),
            *blocks]


# Any: JSON/YAML-ready values of mixed types
def fleet_page(rows: Sequence[TableRow], manifest: Mapping[str, Any], links: Mapping[str, str]) -> Page:
    """The fleet report of the results table's ``rows`` (in file order) and the run's ``manifest``
    (fleet.json); ``links``: href of each recording's own report by task key (:func:`recording_links`)."""
    counts: Mapping[str, int] = manifest.get("counts") or {}
    facts: list[tuple[str, Cell]] = [("recordings", Value(manifest.get("recordings"), join_key(FLEET_KEY,
                                                                                               "recordings")))]
    facts += [(status, Value(n, join_key(FLEET_KEY, "counts", status))) for status, n in counts.items()]
    summary: list[Block] = [Facts(facts)]
    not_ok = sum(n for status, n in counts.items() if status != Status.OK.value)
    if not_ok:
        summary.append(Notice(Tone.BAD, "Some recordings were not processed: filter the table by status to "
                                        "see them and their errors."))
    if not rows:
        summary.append(Paragraph("The results table holds no recording."))
    return Page("Fleet report", [
        Section("Run", summary, anchor="run"),
        Section("Recordings", [_table(rows, links)] if rows else [], anchor="recordings"),
        Section("Exposure across the fleet", _distributions(rows), anchor="distributions"),
        Section("Provenance", [Provenance(manifest, key=FLEET_KEY, title="fleet.json")], anchor="provenance"),
    ], subtitle="seated_occupant fleet: the numbers of results.parquet (one row per recording here) and fleet.json")


# Any: JSON/YAML-ready values of mixed types
def write_report_page(rows: Sequence[TableRow], path: Path, *, manifest: Mapping[str, Any], out_dir: Path) -> Path:
    """Write the fleet report to ``path`` (a temporary name in ``out_dir`` is fine: links are made from
    ``out_dir/report.html``); the path."""
    links = recording_links(rows, out_dir, out_dir / REPORT_PAGE_NAME)
    return fleet_page(rows, manifest, links).write(path, force=True)
