"""The working day as the exposure command reads it: durations, day files and RECORDING:DURATION words."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from seated_occupant.errors import ParameterError, RecordFormatError
from seated_occupant.io.day_plan import RecordingKind, parse_duration, plan_from_words, read_day_file

if TYPE_CHECKING:
    from pathlib import Path


@pytest.mark.parametrize(("text", "seconds"), [("2h", 7200.0), ("1.5h", 5400.0), ("30min", 1800.0),
                                               ("5400s", 5400.0), (" 90 min ", 5400.0), ("24h", 86400.0),
                                               (".5h", 1800.0), ("2H", 7200.0)])
def test_durations_in_hours_minutes_and_seconds(text: str, seconds: float) -> None:
    assert parse_duration(text, "op") == seconds


@pytest.mark.parametrize(("text", "fragment"), [
    ("1:30", "clock notation"), ("0:45:00", "clock notation"), ("0h", "is zero"), ("0s", "is zero"),
    ("30h", "is 30 h, expected at most 24 h"), ("86401s", "at most 24 h"), ("2", "expected a number and a unit"),
    ("2 hours", "a unit h, min or s"), ("-1h", "a unit"), ("", "a unit"), ("nanh", "a unit")])
def test_bad_durations_are_refused_naming_what(text: str, fragment: str) -> None:
    with pytest.raises(ParameterError, match="^operation A: duration") as caught:
        parse_duration(text, "operation A")
    assert fragment in str(caught.value)


def test_a_day_file_with_comments_options_and_relative_paths(tmp_path: Path) -> None:
    (tmp_path / "drives").mkdir()
    day = tmp_path / "day.csv"
    day.write_text("# operator A, 2026-12-19\n\nrecording, duration, location, topic, days_per_year\n"
                   "drives/a.mcap, 2h, seat-surface, /imu, 220\n# a comment between rows\n"
                   "out/p/drive_c/report.json, 5400s,,,\nrecord.csv,30min,,,220\n", encoding="utf-8")
    plan = read_day_file(day)
    assert [op.name for op in plan.operations] == ["a", "drive_c", "record"]
    assert [op.exposure_s for op in plan.operations] == [7200.0, 5400.0, 1800.0]
    assert [op.kind for op in plan.operations] == [RecordingKind.BAG, RecordingKind.PROCESS_REPORT,
                                                   RecordingKind.CSV_RECORD]
    assert plan.operations[0].recording == tmp_path / "drives" / "a.mcap"
    assert plan.operations[0].location == "seat-surface" and plan.operations[0].topic == "/imu"
    assert plan.operations[1].location is None and plan.operations[1].topic is None
    assert plan.days_per_year == 220
    assert plan.operations[1].where == f"{day} line 6"


@pytest.mark.parametrize(("body", "fragment"), [
    ("recording,duration\na.mcap,1:30\n", "line 2 (operation a): duration '1:30' is clock notation"),
    ("recording,duration\na.mcap,2h\nb.mcap,0min\n", "line 3 (operation b): duration '0min' is zero"),
    ("recording,duration\na.mcap,30h\n", "line 2 (operation a): duration '30h' is 30 h"),
    ("recording,time\na.mcap,2h\n", "unknown column 'time'"),
    ("duration\n2h\n", "no column 'recording'"),
    ("# only a comment\n", "no header line"),
    ("recording,duration\n", "no operations below the header"),
    ("recording,duration,location\na.mcap,2h,cab\n", "location 'cab', expected seat-surface or seat-floor"),
    ("recording,duration,days_per_year\na.mcap,2h,200\nb.mcap,2h,220\n", "days_per_year [200, 220] differ"),
    ("recording,duration,z_column\na.mcap,2h,az\n", "z_column applies to a CSV record"),
    ("recording,duration\na.mcap,2h,extra\n", "line 2: 3 cells, expected at most 2"),
])
def test_bad_day_files_name_the_file_line_and_operation(tmp_path: Path, body: str, fragment: str) -> None:
    day = tmp_path / "day.csv"
    day.write_text(body, encoding="utf-8")
    with pytest.raises((ParameterError, RecordFormatError)) as caught:
        read_day_file(day)
    assert str(day) in str(caught.value) and fragment in str(caught.value), str(caught.value)


def test_words_take_bags_and_reports_and_number_a_reused_recording() -> None:
    plan = plan_from_words(["drive_a:2h", "drive_b.mcap:30min", "out/p/drive_c/report.json:1.5h", "drive_a:1h"])
    assert [op.name for op in plan.operations] == ["drive_a", "drive_b", "drive_c", "drive_a (2)"]
    assert [op.exposure_s for op in plan.operations] == [7200.0, 1800.0, 5400.0, 3600.0]
    assert list(plan.reused_recordings().values()) == [("drive_a", "drive_a (2)")]


@pytest.mark.parametrize(("word", "fragment"), [
    ("drive_a:1:30", "argument 1 'drive_a:1:30' (operation drive_a): duration '1:30' is clock notation"),
    ("drive_a", "expected RECORDING:DURATION"), ("drive_a:", "expected RECORDING:DURATION"),
    ("record.csv:2h", "a CSV record needs its columns, give it in a day file"),
    ("drive_a:0h", "(operation drive_a): duration '0h' is zero")])
def test_bad_words_are_refused_naming_the_argument(word: str, fragment: str) -> None:
    with pytest.raises(ParameterError) as caught:
        plan_from_words([word])
    assert fragment in str(caught.value), str(caught.value)
