"""The report of a processed recording (ProcessReport): report.json as ``process`` wrote it before the report
became a type (golden files), written and read back byte for byte, one STH-peak rule and one set of dropped
counts in every place that shows them, checked reading that names the file and the path, and reading with
no numpy.

The golden files in ``test/offline/golden/`` hold report.json of each recording of ``conftest.RECORDINGS``
with what differs between runs and machines masked (processing time, paths, version, the occupant file's
hash). Regenerate after an intended change with ``SEATED_OCCUPANT_REGENERATE_GOLDEN=1 python -m pytest
test/offline/test_report.py`` and review the diff.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from seated_occupant.errors import ReportFormatError
from seated_occupant.live.drops import Dropped
from seated_occupant.offline.accounting import Accounting
from seated_occupant.offline.report import ProcessReport, SthPeakSource

GOLDEN = Path(__file__).resolve().parent / "golden"
REGENERATE = os.environ.get("SEATED_OCCUPANT_REGENERATE_GOLDEN") == "1"
RELATIVE = 1e-9


def masked(document: dict[str, Any], work: Path) -> dict[str, Any]:
    """report.json without what differs between runs and machines: paths below ``work``, the processing time,
    the package version, the occupant file's folder and hash."""
    text = json.dumps(document)
    for prefix in {str(work.resolve()), str(work)}:
        text = text.replace(prefix, "<work>")
    out = json.loads(text)
    out["processing_s"] = None
    provenance = out["provenance"]
    provenance["version"] = "<version>"
    provenance["occupant"]["file"] = Path(provenance["occupant"]["file"]).name
    provenance["occupant"]["sha256"] = "<sha256>"
    provenance["settings"]["occupant_file"] = Path(provenance["settings"]["occupant_file"]).name
    return out


def _compare(actual: Any, expected: Any, where: str = "$") -> None:
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and list(actual) == list(expected), f"{where}: keys {list(actual)}"
        for key in expected:
            _compare(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), f"{where}: {actual!r} != {expected!r}"
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _compare(a, e, f"{where}[{i}]")
    elif isinstance(expected, float):
        assert isinstance(actual, (int, float)) and not isinstance(actual, bool), f"{where}: {actual!r}"
        assert math.isclose(actual, expected, rel_tol=RELATIVE, abs_tol=1e-12), f"{where}: {actual!r} != {expected!r}"
    else:
        assert type(actual) is type(expected) and actual == expected, f"{where}: {actual!r} != {expected!r}"


@pytest.mark.parametrize("name", ["road_floor", "sine_short", "road_seat_surface"])
def test_report_json_holds_what_process_wrote_before(processed: dict, name: str) -> None:
    run = processed[name]
    document = masked(json.loads((run.folder / "report.json").read_text()), run.bag.parent.parent)
    golden = GOLDEN / f"{name}.json"
    if REGENERATE:
        golden.write_text(json.dumps(document, indent=2) + "\n")
    _compare(document, json.loads(golden.read_text()))


@pytest.mark.parametrize("name", ["road_floor", "sine_short", "road_seat_surface"])
def test_to_json_is_report_json_byte_for_byte_and_reads_back(processed: dict, name: str) -> None:
    from seated_occupant.io.digest import file_sha256

    run = processed[name]
    text = (run.folder / "report.json").read_text()
    assert run.report.to_json() == text  # what process_recording returned is what it wrote
    again = ProcessReport.read(run.folder / "report.json")
    assert again == run.report and again.to_json() == text
    assert again.provenance is not None and again.provenance.occupant is not None
    assert again.provenance.occupant.sha256 == file_sha256(again.provenance.occupant.file)


def test_the_typed_values_are_those_of_report_json(processed: dict) -> None:
    from seated_occupant.comfort.axes import Axis

    report = processed["road_floor"].report
    document = json.loads(report.to_json())
    floor = document["locations"]["floor"]
    assert report.sensor == "floor" and report.total_value() == floor["total_value"]["value"]
    typed = report.locations["floor"]
    for axis in "xyz":
        metrics = floor["axes"][axis]["metrics"]
        values = typed.axes[Axis(axis)]
        assert (values.rms, values.vdv, values.mtvv) == tuple(metrics[m]["value"] for m in ("rms", "vdv", "mtvv"))
    assert typed.msdv == floor["motion_sickness"]["msdv"]["value"] and typed.health is not None
    assert (typed.health.a8, typed.health.a8_zone) == (floor["health"]["a8"]["value"], floor["health"]["a8_eu_2002_44"])
    assert typed.measured_s == floor["measured_s"] and list(report.locations) == ["floor", "head", "trunk"]
    assert list(report.locations["head"].axes) == [Axis.X, Axis.Z] and report.locations["head"].total_value is None


def test_one_sth_peak_in_the_summary_the_comfort_text_and_the_fleet_table(processed: dict) -> None:
    """The whole-record estimate's peak where there is one (the live one covers the last window only)."""
    from seated_occupant.offline.summary import summary_document, summary_row

    report = processed["road_floor"].report
    assert report.whole_record_sth is not None and report.live_sth_peak is not None
    peak = report.sth_peak()
    assert peak is not None and peak.source is SthPeakSource.WHOLE_RECORD
    assert (peak.frequency_hz, peak.gain) == (report.whole_record_sth.frequency_hz, report.whole_record_sth.gain)
    live_first = {**report.to_dict(), "sth_peak": {"frequency_hz": 9.0, "gain": 1.5, "mean_coherence": 0.9}}
    other = ProcessReport.from_json(live_first)  # a live last window that disagrees with the whole record
    assert other.sth_peak() == peak
    assert summary_row(other).endswith(f"{peak.gain:.3g} @ {peak.frequency_hz:.3g} Hz")
    entry = summary_document([other], tool="process")["bags"][0]  # type: ignore[index]
    assert entry["sth_peak"] == {"frequency_hz": peak.frequency_hz, "gain": peak.gain, "source": "whole record"}
    no_whole = {k: v for k, v in live_first.items() if k != "sth_peak_whole_record"}
    live = ProcessReport.from_json(no_whole).sth_peak()
    assert live is not None and (live.gain, live.source) == (1.5, SthPeakSource.LIVE_WINDOW)
    assert ProcessReport.from_json({**no_whole, "sth_peak": None}).sth_peak() is None


def test_comfort_on_a_bag_shows_the_reports_peak(processed: dict, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import comfort

    run = processed["road_floor"]
    assert comfort.main([str(run.bag)]) == 0
    peak = run.report.sth_peak()
    assert f"STH peak (model head / floor): {peak.gain:.3g} at {peak.frequency_hz:.3g} Hz" in capsys.readouterr().out
    assert comfort.main([str(run.bag), "--json"]) == 0
    printed = capsys.readouterr().out
    report = ProcessReport.from_json(printed, source="comfort --json")
    assert json.loads(report.to_json()) == json.loads(printed) and report.provenance.tool == "comfort"
    assert report.locations == run.report.locations and report.sth_peak() == peak


def test_dropped_samples_are_every_dropped_count_and_the_accounting_splits_them() -> None:
    counts = {"received": 120, "used": 100, "dropped_non_finite": 3, "dropped_out_of_range": 2,
              "dropped_backwards": 4, "dropped_ahead": 1, "dropped_duplicate": 6, "dropped_no_stamp": 0,
              "dropped_undecodable": 4, "zero_stamps": 9, "gaps_bridged": 2, "gap_restarts": 1,
              "backward_restarts": 1, "divergence_restarts": 0, "resets": 1}
    dropped = Dropped.from_counts(counts)
    assert dropped.total == 20 == counts["received"] - counts["used"] and dropped.invalid == 5
    assert dropped.describe() == "3 non finite, 2 out of range, 4 backwards, 1 ahead, 6 duplicate, 4 undecodable"
    accounting = Accounting.of(counts)
    assert accounting.dropped_samples + accounting.invalid_samples == dropped.total
    assert (accounting.gaps_bridged, accounting.model_restarts, accounting.resets) == (2, 2, 1)


def test_the_accounting_lists_the_first_gaps_and_restarts_and_counts_them_all() -> None:
    from seated_occupant.live.interruptions import MAX_LISTED, InterruptionKind, InterruptionLog
    from seated_occupant.offline._json import Reader

    log = InterruptionLog()
    start = 1_700_000_000_000_000_000
    for k in range(MAX_LISTED + 500):  # a bad recording: a bridged gap every second
        log.add(InterruptionKind.GAP_BRIDGED, start + (k + 1) * 1_000_000_000, 50_000_000)
    log.add(InterruptionKind.DIVERGENCE_RESTART, start + 2_000 * 1_000_000_000, None)
    assert len(log.listed) == MAX_LISTED and log.full
    counts = {"dropped_non_finite": 0, "dropped_out_of_range": 0, "dropped_backwards": 0, "dropped_ahead": 0,
              "dropped_duplicate": 0, "dropped_no_stamp": 0, "dropped_undecodable": 0,
              "gaps_bridged": MAX_LISTED + 500, "gap_restarts": 0, "backward_restarts": 0, "divergence_restarts": 1,
              "resets": 0}
    accounting = Accounting.of(counts, log.listed, start_ns=start)
    block = accounting.to_dict()["interruptions"]
    assert block["total"] == MAX_LISTED + 501 and block["listed_max"] == MAX_LISTED
    assert len(block["listed"]) == MAX_LISTED
    assert block["listed"][0] == {"kind": "gap_bridged", "stamp_ns": start + 1_000_000_000, "t_s": 1.0,
                                  "length_s": 0.05}
    assert Accounting.read(Reader(json.loads(json.dumps(accounting.to_dict())), source="r")) == accounting
    older = {k: v for k, v in accounting.to_dict().items() if k != "interruptions"}  # before they were listed
    assert Accounting.read(Reader(older, source="r")).interruptions == ()


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: d["locations"]["floor"]["axes"]["z"]["metrics"]["rms"].update(value="big"),
     "report.json: locations.floor.axes.z.metrics.rms.value: 'big' (a str), expected a number"),
    (lambda d: d.pop("samples"), "report.json: samples is missing"),
    (lambda d: d["accounting"].update(resets=1.5),
     "report.json: accounting.resets: 1.5 (a float), expected an integer"),
    (lambda d: d["locations"]["floor"]["axes"].update(w={}), "report.json: locations.floor.axes.w: not an axis"),
    (lambda d: d.update(sth_peak=[4.0, 2.5]), "report.json: sth_peak: [4.0, 2.5] (a list), expected an object"),
])
def test_a_report_that_does_not_read_names_the_file_and_the_place(processed: dict, tmp_path: Path,
                                                                  change: Any, message: str) -> None:
    document = json.loads(processed["road_floor"].report.to_json())
    change(document)
    path = tmp_path / "report.json"
    path.write_text(json.dumps(document))
    with pytest.raises(ReportFormatError) as caught:
        ProcessReport.read(path)
    assert str(caught.value).startswith(f"{tmp_path}/{message}") and "\n" not in str(caught.value)
    path.write_text("{not json")
    with pytest.raises(ReportFormatError, match="report.json: not JSON"):
        ProcessReport.read(path)


def test_reading_a_report_needs_no_numpy(processed: dict) -> None:
    code = ("import sys\nfrom seated_occupant.offline import ProcessReport\n"
            f"report = ProcessReport.read({str(processed['road_floor'].folder / 'report.json')!r})\n"
            "print(report.sth_peak().gain, report.dropped().total)\n"
            "assert not {'numpy', 'numba'} & set(sys.modules), sorted(sys.modules)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_the_sth_plot_draws_the_pipelines_linear_sth(processed: dict, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """The linear model's curve in sth.png is the one the pipeline computed (occupant/sth/linear), not a
    second linearisation of the model."""
    from seated_occupant.occupant import linear
    from seated_occupant.offline.bag_process import ProcessOptions, process_bag
    from seated_occupant.offline.plots import write_plots

    result = process_bag(processed["road_floor"].bag, None, ProcessOptions(), provenance={})
    assert result.linear_sth is not None and result.linear_sth.shape[0] == 3  # frequency_hz, gain, phase_rad

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the model was linearised again for the plot")

    monkeypatch.setattr(linear, "linearize", refuse)
    names = [p.name for p in write_plots(result, tmp_path)]
    assert names == ["time_history.png", "running_rms.png", "sth.png", "weighted_spectra.png"]
