"""The ISO 2631-5 dose wherever a result goes: report.json (Formula 2 with the recursive value beside it),
its typed reader, ``comfort`` (bag and CSV, text and ``--json``), the fleet table and ``exposure``.

The values are checked against Formula 2 on the report's own vertical record where one is at hand, and
against Formulas 4, C.1 and C.5 by hand; the keys against the layout docs/exposure.md and offline/spinal_report.py
give."""

from __future__ import annotations

import json
import math
from datetime import datetime, timezone
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.live.spinal_notes import SPINAL_LOCATION_NOTES

if TYPE_CHECKING:
    from pathlib import Path

KEYS = ["standard", "location", "note", "method", "sample_rate_hz", "measured_s", "segments", "peak_count",
        "largest_peak", "D_z", "D_zd", "S_d", "R", "P", "occupant", "recursive"]


def _hand_checks(block: dict) -> None:
    dose, daily = block["D_z"]["value"], block["D_zd"]["value"]
    hours = block["D_zd"]["daily_exposure_h"]
    assert daily == pytest.approx(dose * (hours * 3600 / block["measured_s"]) ** (1 / 6), rel=1e-12)  # Formula 4
    m_z, alpha, beta = (0.029, 1.613, 2.799) if block["occupant"]["sex"] == "male" else (0.025, 0.959, 3.709)
    assert block["S_d"]["value"] == pytest.approx(m_z * daily, rel=1e-12)  # C.1
    risk = block["R"]["value"]
    assert block["P"]["value"] == pytest.approx(1 - math.exp(-((risk / alpha) ** beta)), rel=1e-12)  # C.5
    recursive = block["recursive"]
    difference = recursive["D_z"]["value"] / dose - 1
    assert recursive["D_z_difference"]["value"] == pytest.approx(difference, abs=1e-15) and abs(difference) < 0.02


@pytest.mark.parametrize(("name", "location"), [("road_floor", "floor"), ("road_seat_surface", "seat")])
def test_report_json_has_the_dose_at_the_sensor_location(processed: dict, name: str, location: str) -> None:
    from seated_occupant.offline.report import ProcessReport

    document = json.loads((processed[name].folder / "report.json").read_text())
    block = document["locations"][location]["spinal_dose"]
    assert list(block) == KEYS and block["location"] == location
    assert block["method"] == "Formula 2 (FFT over the record)" and block["sample_rate_hz"] == 200.0
    assert block["note"].startswith("seat-surface" if location == "seat" else "seat-floor") and block["peak_count"]
    _hand_checks(block)
    for other in set(document["locations"]) - {location}:  # head and trunk: the model's, no ISO 2631-5 dose
        assert "spinal_dose" not in document["locations"][other]
    typed = ProcessReport.read(processed[name].folder / "report.json").locations[location]
    assert typed.spinal is not None and typed.spinal_dose == block["D_z"]["value"] == typed.spinal.dose
    assert (typed.spinal.daily_dose, typed.spinal.risk_factor, typed.spinal.peak_count) == (
        block["D_zd"]["value"], block["R"]["value"], block["peak_count"])
    assert document["messages_written"]["/car1/comfort/" + location + "/spinal_dose"] > 0


def test_the_fleet_row_copies_the_dose(processed: dict, tmp_path: Path) -> None:
    from seated_occupant.fleet.inputs import recording_at
    from seated_occupant.fleet.rows import RunTime, rows_from_report
    from seated_occupant.fleet.tasks import make_tasks, run_identity
    from seated_occupant.occupant.parameters import default_occupant_file

    recording = processed["road_floor"]
    run = run_identity({"topic": None}, occupant_file=default_occupant_file(), processor="m:f")
    task = make_tasks((recording_at(recording.bag),), run, parts_dir=tmp_path, reports_dir=None)[0]
    rows = rows_from_report(task, recording.report, RunTime("test", datetime(2026, 1, 1, tzinfo=timezone.utc), 0.5))
    by_location = {row["location"]: row for row in rows}
    spinal = recording.report.locations["floor"].spinal
    floor = by_location["floor"]
    assert (floor["spinal_dose_z"], floor["spinal_daily_dose_z"], floor["spinal_stress_mpa"]) == (
        spinal.dose, spinal.daily_dose, spinal.compressive_stress_mpa)
    assert (floor["spinal_risk_factor"], floor["spinal_injury_probability"], floor["spinal_peak_count"]) == (
        spinal.risk_factor, spinal.injury_probability, spinal.peak_count)
    assert all(by_location[name][column] is None for name in ("head", "trunk")
               for column in ("spinal_dose_z", "spinal_risk_factor"))


def test_comfort_on_a_bag_prints_the_dose(processed: dict, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import comfort

    bag = processed["sine_short"].bag
    assert comfort.main([str(bag), "--json", "--sex", "female", "--days-per-year", "200"]) == 0
    block = json.loads(capsys.readouterr().out)["locations"]["floor"]["spinal_dose"]
    assert block["occupant"]["sex"] == "female" and block["occupant"]["days_per_year"] == 200
    _hand_checks(block)
    assert comfort.main([str(bag)]) == 0
    text = capsys.readouterr().out
    assert f"ISO 2631-5 spinal dose ({SPINAL_LOCATION_NOTES['floor']}; Formula 2" in text
    assert "recursive path (the live node's)" in text


def test_comfort_on_a_csv_record_gives_formula_2s_dose(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import comfort
    from seated_occupant.comfort.spinal_dose import record_spinal_dose

    fs = 400.0
    t = np.arange(int(6 * fs)) / fs
    z = np.where((t >= 3) & (t <= 3.05), 10 * np.sin(np.pi * (t - 3) / 0.05), 0.0)
    path = tmp_path / "shock.csv"
    path.write_text("time,x,y,z\n" + "".join(f"{a:.6f},0,0,{b:.9f}\n" for a, b in zip(t, z, strict=True)))
    assert comfort.main([str(path), "--json", "--location", "seat-surface", "--exposure-hours", "2"]) == 0
    block = json.loads(capsys.readouterr().out)["spinal_dose"]
    assert list(block) == KEYS and block["location"] == "seat" and block["D_zd"]["daily_exposure_h"] == 2
    assert block["D_z"]["value"] == pytest.approx(record_spinal_dose(z, fs).dose, rel=1e-6)
    assert block["D_z"]["value"] == pytest.approx(10.1827, rel=0.01)  # the continuous 50 ms shock's
    _hand_checks(block)
    assert comfort.main([str(path), "--location", "head"]) == 0
    assert "ISO 2631-5 spinal dose: none (ISO 2631-5 applies at the seat surface" in capsys.readouterr().out


def test_exposure_takes_the_dose_of_a_report_json(processed: dict) -> None:
    from seated_occupant.analysis.exposure_day import exposure_day
    from seated_occupant.io.day_plan import plan_from_words

    report = processed["road_floor"].folder / "report.json"
    block = json.loads(report.read_text())["locations"]["floor"]["spinal_dose"]
    day = exposure_day(plan_from_words([f"{report}:2h"]))
    assert day.measured[0].operation.spinal_dose == block["D_z"]["value"]
    spinal = day.exposure.spinal
    assert spinal is not None and not spinal.missing
    # Formula 5 with one condition: D_z (t_d / t_m)^(1/6), t_m the report's measured time
    measured = json.loads(report.read_text())["locations"]["floor"]["measured_s"]
    assert spinal.daily_dose == pytest.approx(block["D_z"]["value"] * (7200 / measured) ** (1 / 6), rel=1e-12)
