"""Fleet building blocks without a cluster: discovery, task keys, write-once parts, rows, consolidation."""

from __future__ import annotations

import os
import re
import shutil
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from seated_occupant import __version__
from seated_occupant.errors import ConfigFileError, InputSignalError, ParameterError
from seated_occupant.fleet.inputs import RecordingKind, discover, recording_at
from seated_occupant.fleet.parts import part_path, read_part, write_part
from seated_occupant.fleet.rows import RunTime, failure_row, rows_from_report
from seated_occupant.fleet.schema import COLUMN_NAMES, COLUMNS, Status
from seated_occupant.fleet.table import consolidate
from seated_occupant.fleet.tasks import make_tasks, run_identity, task_key
from seated_occupant.occupant.parameters import default_occupant_file

if TYPE_CHECKING:
    from conftest import Fleet

RUNTIME = RunTime("test", datetime(2026, 1, 1, tzinfo=timezone.utc), 0.5)


def test_discovery_finds_bag_folders_and_bare_mcap_recursively(fleet: Fleet) -> None:
    found = discover([str(fleet.root)])
    paths = {Path(r.path) for r in found}
    assert paths == {p.resolve() for p in (*fleet.good, *fleet.corrupt)}
    assert len(found) == 30
    kinds = {Path(r.path).name: r.kind for r in found}
    assert kinds["loose_0.mcap"] is RecordingKind.MCAP_FILE
    assert kinds["drive_00_A"] is RecordingKind.BAG_FOLDER
    # a bag folder's .mcap is part of it, never a recording of its own
    assert not any(p.parent.name.startswith("drive_") for p in paths if p.suffix == ".mcap")
    bag = recording_at(fleet.good[0])
    assert bag.size_bytes == sum(f.stat().st_size for f in fleet.good[0].iterdir())


def test_discovery_dedupes_and_reads_list_files(fleet: Fleet, tmp_path: Path) -> None:
    listing = tmp_path / "drives.txt"
    relative = os.path.relpath(fleet.good[1], tmp_path)
    listing.write_text(f"# this week's drives\n\n{fleet.good[0]}\n{relative}\n{fleet.good[0]}\n")
    link = tmp_path / "same_bag"
    link.symlink_to(fleet.good[0])
    found = discover([str(fleet.good[0]), str(link)], list_files=[str(listing)])
    assert [Path(r.path) for r in found] == [fleet.good[0].resolve(), fleet.good[1].resolve()]


@pytest.mark.parametrize("case, words", [
    ("missing", ["no such file or folder"]),
    ("text_file", ["not a recording", "notes.txt"]),
    ("empty_folder", ["no recording in this folder or below"]),
    ("bag_without_storage", ["no storage file"]),
    ("empty_list", ["names no recording"]),
    ("list_names_missing", ["line 2", "no such file or folder"]),
    ("nothing", ["no input"]),
])
def test_bad_input_is_one_clear_error(tmp_path: Path, case: str, words: list[str]) -> None:
    inputs: list[str] = []
    lists: list[str] = []
    if case == "missing":
        inputs = [str(tmp_path / "nope")]
    elif case == "text_file":
        (tmp_path / "notes.txt").write_text("hello")
        inputs = [str(tmp_path / "notes.txt")]
    elif case == "empty_folder":
        (tmp_path / "empty").mkdir()
        inputs = [str(tmp_path / "empty")]
    elif case == "bag_without_storage":
        (tmp_path / "bag").mkdir()
        (tmp_path / "bag" / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
        inputs = [str(tmp_path / "bag")]
    elif case in ("empty_list", "list_names_missing"):
        listing = tmp_path / "list.txt"
        listing.write_text("# nothing\n" if case == "empty_list" else "# one\nmissing_drive\n")
        lists = [str(listing)]
    with pytest.raises(ParameterError) as error:
        discover(inputs, list_files=lists)
    message = str(error.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_unreadable_list_file_names_it(tmp_path: Path) -> None:
    with pytest.raises(ConfigFileError, match="missing.txt"):
        discover([], list_files=[str(tmp_path / "missing.txt")])


def test_task_key_changes_with_everything_that_changes_a_row(fleet: Fleet, tmp_path: Path) -> None:
    occupant = tmp_path / "occupant.yaml"
    shutil.copy(default_occupant_file(), occupant)
    bag = tmp_path / "bag"
    shutil.copytree(fleet.good[0], bag)
    base = run_identity({}, occupant_file=occupant, processor="m:f")
    key = task_key(recording_at(bag), base)
    assert key == task_key(recording_at(bag), run_identity({}, occupant_file=occupant, processor="m:f"))
    assert base.package_version == __version__
    assert key != task_key(recording_at(bag), run_identity({"topic": "/imu"}, occupant_file=occupant, processor="m:f"))
    assert key != task_key(recording_at(bag), run_identity({}, occupant_file=occupant, processor="m:g"))
    edited = re.sub(r"^(head_mass:\s+)6\.67", r"\g<1>6.5", occupant.read_text(), flags=re.MULTILINE)
    assert edited != occupant.read_text()
    occupant.write_text(edited)
    assert key != task_key(recording_at(bag), run_identity({}, occupant_file=occupant, processor="m:f"))
    storage = next(bag.glob("*.mcap"))
    os.utime(storage, ns=(storage.stat().st_atime_ns, storage.stat().st_mtime_ns + 10**9))
    assert key != task_key(recording_at(bag), base)


def _task(fleet: Fleet, tmp_path: Path, index: int = 0):
    run = run_identity({"topic": None}, occupant_file=default_occupant_file(), processor="m:f")
    return make_tasks((recording_at(fleet.good[index]),), run, parts_dir=tmp_path / "parts", reports_dir=None)[0]


def _report(scale: float = 1.0) -> dict:
    """A report of process's shape (seated_occupant.analysis.bag_report.report_dict)."""
    def location(axes: str) -> dict:
        return {"measured_s": 12.0, "axes": {a: {"weighting": "Wk", "metrics": {
            "rms": {"value": scale * ("xyz".index(a) + 1)}, "vdv": {"value": 2.0 * scale * ("xyz".index(a) + 1)},
            "mtvv": {"value": 3.0 * scale}, "crest_factor": {"value": 4.0}}} for a in axes}}

    floor = {**location("xyz"), "total_value": {"value": 0.7, "unit": "m/s^2"},
             "comfort": {"reactions": ["a little uncomfortable", "fairly uncomfortable"]},
             "motion_sickness": {"msdv": {"value": 0.05}},
             "health": {"a8": {"value": 2.1}, "a8_eu_2002_44": "at or above the exposure limit value",
                        "daily_vdv": {"value": 35.0}, "vdv_eu_2002_44": "at or above the exposure limit value"}}
    return {"duration_s": 12.0, "grid_rate_hz": 100.0, "samples": 1200, "sensor": "floor",
            "accounting": {"dropped_samples": 3, "invalid_samples": 1, "gaps_bridged": 1, "model_restarts": 0,
                           "resets": 0},
            "locations": {"floor": floor, "trunk": location("xz"), "head": location("xz")},
            "sth_peak": {"frequency_hz": 4.0, "gain": 2.4},
            "sth_peak_whole_record": {"frequency_hz": 4.2, "gain": 2.5},
            "provenance": {"settings": {"daily_exposure_h": 4.0}},
            "recording_metadata": {"road_class": "C", "speed_mps": 20.0}}


def test_rows_hold_what_the_report_says(fleet: Fleet, tmp_path: Path) -> None:
    task = _task(fleet, tmp_path)
    rows = rows_from_report(task, _report(), RUNTIME)
    assert [r["location"] for r in rows] == ["floor", "trunk", "head"]
    floor, trunk, head = rows
    assert set(floor) == set(COLUMN_NAMES)
    assert (floor["a_w_x"], floor["a_w_y"], floor["a_w_z"]) == (1.0, 2.0, 3.0)
    assert (head["a_w_x"], head["a_w_y"], head["a_w_z"]) == (1.0, None, 3.0)  # planar occupant: no y
    assert (floor["total_value"], floor["msdv_z"]) == (0.7, 0.05)
    assert floor["comfort_band"] == "a little uncomfortable; fairly uncomfortable"
    assert (floor["n_samples"], floor["dropped_samples"], floor["invalid_samples"]) == (1200, 3, 1)
    assert (floor["sth_peak_frequency_hz"], floor["sth_peak_gain"]) == (4.2, 2.5)  # whole record, not live window
    # A(8), daily VDV and their zones copied from the report's health assessment, not recomputed
    assert (floor["a8"], floor["daily_vdv"]) == (2.1, 35.0)
    assert floor["a8_eu_zone"] == floor["daily_vdv_eu_zone"] == "at or above the exposure limit value"
    # quantities a location does not define are null, not zero
    assert head["a8"] is None and head["daily_vdv"] is None and head["total_value"] is None
    assert head["msdv_z"] is None and head["a8_eu_zone"] is None
    assert trunk["comfort_band"] is None
    assert all(r["road_class"] == "C" and r["speed_mps"] == 20.0 for r in rows)
    assert floor["package_version"] == __version__
    assert floor["head_rms_ratio_z"] is None and floor["sth_gain_error_2_8_hz"] is None  # no head sensor
    checked = {**_report(), "model_check": {"head_rms": {"cumulative": {"ratio": {"x": 1.1, "z": 0.9}}},
                                            "sth": {"bands": [{"rms_relative_error": e} for e in (0.01, 0.2, None)]}}}
    row = rows_from_report(task, checked, RUNTIME)[0]
    assert (row["head_rms_ratio_x"], row["head_rms_ratio_z"]) == (1.1, 0.9)
    assert (row["sth_gain_error_0_5_2_hz"], row["sth_gain_error_2_8_hz"], row["sth_gain_error_8_20_hz"]) == (
        0.01, 0.2, None)


@pytest.mark.parametrize("case", ["no_locations", "no_values"])
def test_a_report_with_nothing_usable_is_an_error_naming_the_topic(fleet: Fleet, tmp_path: Path, case: str) -> None:
    task = _task(fleet, tmp_path)
    report = {**_report(), "topic": "/imu", "samples": 0, "duration_s": 0.0,
              "input": {"received": 600, "used": 0, "dropped_out_of_range": 600, "dropped_backwards": 0}}
    if case == "no_locations":
        report["locations"] = {}
    else:  # locations present, every value null: never an ok row with empty values
        report["locations"] = {name: {"axes": {}} for name in ("floor", "trunk", "head")}
    with pytest.raises(InputSignalError) as error:
        rows_from_report(task, report, RUNTIME)
    message = str(error.value)
    assert "\n" not in message and task.recording.path in message
    assert "topic /imu" in message and "600 message(s), 0 usable (600 out of range)" in message


def test_part_is_written_once_atomically(fleet: Fleet, tmp_path: Path) -> None:
    task = _task(fleet, tmp_path)
    rows = rows_from_report(task, _report(), RUNTIME)
    assert write_part(task.parts_dir, task.key, rows)
    path = part_path(task.parts_dir, task.key)
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    # Dask running the task again: a different result must not replace the first
    assert not write_part(task.parts_dir, task.key, rows_from_report(task, _report(scale=2.0), RUNTIME))
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before
    assert read_part(path).to_pylist() == rows
    assert sorted(os.listdir(task.parts_dir)) == [path.name]  # no temporary left behind


def test_consolidation_one_row_per_recording_and_location(fleet: Fleet, tmp_path: Path) -> None:
    tasks = [_task(fleet, tmp_path, i) for i in range(3)]
    write_part(tasks[0].parts_dir, tasks[0].key, rows_from_report(tasks[0], _report(), RUNTIME))
    write_part(tasks[1].parts_dir, tasks[1].key, [failure_row(tasks[1], Status.FAILED, "corrupt", RUNTIME)])
    stale = _task(fleet, tmp_path, 2)
    write_part(stale.parts_dir, "0" * 32, rows_from_report(stale, _report(), RUNTIME))  # another run's part
    table = consolidate(tmp_path, tmp_path / "parts", [t.key for t in tasks])
    rows = table.to_pylist()
    assert len(rows) == 4
    pairs = [(r["recording"], r["location"]) for r in rows]
    assert len(set(pairs)) == len(pairs)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["location"] is None and failed[0]["error"] == "corrupt"
    assert (tmp_path / "results.csv").read_text().splitlines()[0].split(",")[0] == '"recording"'
    assert len((tmp_path / "results.csv").read_text().splitlines()) == 5


def test_docs_column_table_equals_the_schema(repo_root: Path) -> None:
    text = (repo_root / "docs" / "fleet.md").read_text(encoding="utf-8")
    start = text.index("## Results table")
    end = text.find("\n## ", start)  # the table's own section only: later sections have tables too
    section = text[start:end if end != -1 else None]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    documented = [tuple(cell.strip() for cell in line.strip("|").split("|")) for line in rows]
    assert documented == [(f"`{c.name}`", c.kind, c.unit, c.meaning) for c in COLUMNS]


def test_summary_of_a_fleet_that_only_failed(fleet: Fleet, tmp_path: Path) -> None:
    from seated_occupant.fleet.summary import write_summary

    task = _task(fleet, tmp_path)
    written = write_summary([failure_row(task, Status.FAILED, "corrupt MCAP", RUNTIME)], tmp_path / "summary")
    assert [p.name for p in written] == ["summary.txt"]  # no plot of values that do not exist
    text = (tmp_path / "summary" / "summary.txt").read_text()
    assert "1 recording(s): 0 ok, 1 failed, 0 worker died" in text and "corrupt MCAP" in text


def test_dashboard_address_only_with_bokeh(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    from seated_occupant.fleet.cluster import Cluster

    class Client:
        dashboard_link = "http://127.0.0.1:8787/status"

    cluster = Cluster(Client(), None, "test")
    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None if name == "bokeh" else real_find_spec(name))
    assert cluster.dashboard is None
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: object() if name == "bokeh" else real_find_spec(name))
    assert cluster.dashboard == "http://127.0.0.1:8787/status"


def test_search_keeps_a_bag_folder_whose_storage_is_lost_and_skips_package_output(fleet: Fleet,
                                                                                  tmp_path: Path) -> None:
    from seated_occupant.io.outdir import MARKER_NAME

    drive = tmp_path / "drives" / "drive"
    shutil.copytree(fleet.good[0], drive)
    lost = tmp_path / "drives" / "lost"  # the .mcap was lost in copying
    lost.mkdir()
    shutil.copy(fleet.good[0] / "metadata.yaml", lost / "metadata.yaml")
    output = tmp_path / "drives" / "out"  # e.g. a fleet's own reports/ with process's output bags
    shutil.copytree(fleet.good[1], output / "reports" / "outputs")
    (output / MARKER_NAME).write_text("{}\n")
    found = {Path(r.path): r for r in discover([str(tmp_path / "drives")])}
    assert set(found) == {drive.resolve(), lost.resolve()}
    assert found[lost.resolve()].size_bytes == (lost / "metadata.yaml").stat().st_size
    with pytest.raises(ParameterError, match="no storage file"):  # named directly it is bad input
        discover([str(lost)])


@pytest.mark.parametrize("damage", [b"", b"PAR1 not really parquet", None])
def test_a_damaged_part_is_reported_and_its_recording_redone(fleet: Fleet, tmp_path: Path,
                                                              damage: bytes | None) -> None:
    from seated_occupant.fleet.parts import part_state
    from seated_occupant.fleet.run import _plan

    tasks = [_task(fleet, tmp_path, i) for i in range(3)]
    for task in tasks:
        write_part(task.parts_dir, task.key, rows_from_report(task, _report(), RUNTIME))
    path = part_path(tasks[1].parts_dir, tasks[1].key)
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2] if damage is None else damage)
    state = part_state(path)
    assert state.status is None and "\n" not in state.damage
    todo, notes = _plan(tasks, Path(tasks[0].parts_dir), force=False, retry_failed=True)
    assert todo == [tasks[1]]
    (note,) = notes
    assert str(path) in note and tasks[1].recording.path in note and "redone" in note


def test_every_count_comes_from_the_table(fleet: Fleet, tmp_path: Path) -> None:
    from seated_occupant.fleet.tally import tally

    tasks = [_task(fleet, tmp_path, i) for i in range(5)]
    rows = [*rows_from_report(tasks[0], _report(), RUNTIME), *rows_from_report(tasks[1], _report(), RUNTIME),
            failure_row(tasks[2], Status.FAILED, "corrupt", RUNTIME)]
    # tasks[0] was done by an earlier run; 1-4 were to do; 3 and 4 never finished (interrupted)
    counted = tally(rows, recordings=5, todo_keys=[t.key for t in tasks[1:]])
    assert (counted.already_done, counted.processed, counted.not_started) == (1, 2, 2)
    assert counted.counts == {"ok": 2, "failed": 1, "worker died": 0}
    assert sum(counted.counts.values()) == counted.already_done + counted.processed
    assert counted.processed_counts == {"ok": 1, "failed": 1, "worker died": 0}
    assert counted.signal_s == 12.0  # the one recording processed ok now
    assert "5 recording(s): 1 already done, 2 processed now" in counted.describe(10.0)
    assert "2 not started; table: 2 ok, 1 failed, 0 worker died" in counted.describe(10.0)


def test_worker_limit_follows_cores_and_memory() -> None:
    from seated_occupant.fleet.cluster import WORKER_MEMORY_BYTES, WORKERS_PER_CORE, worker_limit

    assert worker_limit(cores=2, available_bytes=64 * 2**30).workers == 2 * WORKERS_PER_CORE
    assert worker_limit(cores=64, available_bytes=10 * WORKER_MEMORY_BYTES).workers == 10
    assert worker_limit(cores=4, available_bytes=WORKER_MEMORY_BYTES // 2).workers == 1  # never 0
    assert "2 per core on 64 core(s)" in worker_limit(cores=64, available_bytes=2**34).describe()
