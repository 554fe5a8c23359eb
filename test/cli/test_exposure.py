"""The exposure command as users type it: a day of operations, its exposure.json and sheet, and the refusals.

The day's numbers are checked against the formulas worked by hand (docs/exposure.md section 4): the
operations are process report.json files written here with chosen a_w, VDV and measured times, so the
expected A(8), daily VDV and points follow from the formulas alone. A bag operation is checked against the
ISO 2631-1 metrics and the ISO 2631-5 dose of the same samples.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

BIN = Path(sys.executable).parent
HOUR = 3600.0


def _run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(BIN / "exposure"), *map(str, args)], capture_output=True, text=True, timeout=300)


def _report(write: Callable[..., Path], folder: Path, **values: Any) -> Path:
    """``folder``/report.json, a whole report made by ``ProcessReport`` as ``process`` writes one
    (``write_process_report``, test/conftest.py) with the given sensor, a_w, VDV, measured time and D_z."""
    folder.mkdir(parents=True)
    written: Path = write(folder / "report.json", recording=f"/data/{folder.name}", **values)
    return written


# The day of docs/exposure.md section 4 (a_w without k; VDV over T_meas), with small values on the other axes.
DAY: dict[str, dict[str, Any]] = {
    "A": dict(time_h=2.0, rms={"x": 0.05, "y": 0.05, "z": 0.8}, vdv={"x": 0.4, "y": 0.4, "z": 6.0}, measured_s=1800.0,
              spinal_dose=20.0),
    "B": dict(time_h=0.5, rms={"x": 1.0, "y": 0.05, "z": 0.1}, vdv={"x": 5.0, "y": 0.3, "z": 0.7}, measured_s=600.0),
    "C": dict(time_h=1.5, rms={"x": 0.05, "y": 0.05, "z": 0.4}, vdv={"x": 0.3, "y": 0.3, "z": 3.0}, measured_s=900.0,
              spinal_dose=10.0)}


@pytest.fixture(scope="module")
def day(tmp_path_factory: pytest.TempPathFactory,
        write_process_report: Callable[..., Path]) -> tuple[Path, dict[str, Any]]:
    """exposure day.csv --out OUT --operator ... on the three operations; (OUT, exposure.json)."""
    root = tmp_path_factory.mktemp("day")
    rows = []
    for name, op in DAY.items():
        _report(write_process_report, root / "p" / name, sensor="floor", rms=op["rms"], vdv=op["vdv"],
                measured_s=op["measured_s"], spinal_dose=op.get("spinal_dose"))
        rows.append(f"p/{name}/report.json,{op['time_h'] * 60:g}min")
    (root / "day.csv").write_text("# the worked day\nrecording,duration,days_per_year\n" + f"{rows[0]},220\n"
                                  + "\n".join(rows[1:]) + "\n", encoding="utf-8")
    out = root / "out"
    done = _run(root / "day.csv", "--out", out, "--operator", "A. Driver", "--machine", "loader 7", "--date",
                "2026-12-19", "--start-age", "30", "--years", "10")
    assert done.returncode == 0, done.stderr
    return out, json.loads((out / "exposure.json").read_text(encoding="utf-8"))


def test_the_day_equals_the_formulas_worked_by_hand(day: tuple[Path, dict[str, Any]]) -> None:
    _, document = day
    k = {"x": 1.4, "y": 1.4, "z": 1.0}
    for axis in "xyz":  # A_j(8) = k_j sqrt(sum a_w^2 T / 8 h); VDV_j = k_j (sum VDV^4 T / T_meas)^(1/4)
        a8 = k[axis] * math.sqrt(sum(op["rms"][axis] ** 2 * op["time_h"] for op in DAY.values()) / 8.0)
        vdv = k[axis] * sum(op["vdv"][axis] ** 4 * op["time_h"] * HOUR / op["measured_s"]
                            for op in DAY.values()) ** 0.25
        assert document["day"]["a8"][axis] == pytest.approx(a8, rel=1e-12)
        assert document["day"]["vdv"][axis] == pytest.approx(vdv, rel=1e-12)
    day_ = document["day"]
    # z: sqrt(0.64 * 2 / 8 + 0.01 * 0.5 / 8 + 0.16 * 1.5 / 8) = sqrt(0.190625); x: 1.4 sqrt(0.50875 / 8)
    assert day_["a8"]["z"] == pytest.approx(math.sqrt(0.190625), rel=1e-12)
    assert day_["governing_axis"] == "z" and day_["daily_a8"] == pytest.approx(0.436606, abs=1e-6)
    assert day_["a8_zone"] == "below the exposure action value"
    assert day_["daily_points"] == pytest.approx(100 * 0.190625 / 0.25, rel=1e-12)  # 76.25
    # VDV governs on x, above the 9.1 action value while A(8) is below it: (7^4 * 3 + small)^(1/4) ~ 9.2125
    assert day_["governing_vdv_axis"] == "x" and day_["daily_vdv"] == pytest.approx(9.2125, abs=1e-3)
    assert day_["vdv_zone"] == "at or above the exposure action value, below the limit value"
    assert day_["time_to_action_h"] == pytest.approx(4.0 * 0.25 / 0.190625, rel=1e-12)
    ops = document["operations"]
    assert [op["name"] for op in ops] == ["A", "B", "C"]
    assert ops[0]["partial_a8"]["z"] == pytest.approx(0.4, rel=1e-12)
    assert ops[1]["time_to_action_s"] == pytest.approx(8 * HOUR * (0.5 / 1.4) ** 2, rel=1e-12)  # 1.0204 h
    # ISO 2631-5 Formula 5: (20^6 * 2 h / 30 min + 10^6 * 1.5 h / 15 min)^(1/6); B has no dose and is named.
    spinal = document["spinal"]
    assert spinal["daily_dose"] == pytest.approx(25.2959, abs=1e-4) and spinal["missing"] == ["B"]
    assert spinal["compressive_stress_mpa"] == pytest.approx(0.029 * 25.2959, abs=1e-5)
    assert spinal["risk_factor"] == pytest.approx(0.56835, abs=1e-5)  # male, b 30, n 10, N 220 (the day file's)
    assert spinal["occupant"]["days_per_year"] == 220


def test_the_outputs_carry_the_sheet_block_provenance_and_the_seat_floor_line(day: tuple[Path, dict[str, Any]]) -> None:
    out, document = day
    assert sorted(p.name for p in out.iterdir()) == [".seated_occupant_output", "exposure.html", "exposure.json",
                                                     "exposure.pdf", "exposure.png"]
    assert document["sheet"]["operator"] == "A. Driver" and document["sheet"]["machine"] == "loader 7"
    assert document["seat_floor_only"] and "Seat-floor data only" in document["notes"][0]
    inputs = document["provenance"]["inputs"]
    assert [len(i["sha256"]) for i in inputs] == [64, 64, 64] and document["provenance"]["day_file"]["sha256"]
    assert document["provenance"]["version"] and document["provenance"]["options"]["start_age"] == 30
    html = (out / "exposure.html").read_text(encoding="utf-8")
    assert "Seat-floor data only" in html and "A. Driver" in html
    assert (out / "exposure.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pdf = (out / "exposure.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", pdf)) == 1  # one A4 page


def test_the_sheet_opens_with_every_number_equal_to_exposure_json_on_one_a4_page(
        day: tuple[Path, dict[str, Any]], open_page: Callable[..., Any]) -> None:
    out, document = day
    sheet = open_page(out / "exposure.html", wait_for_plots=False)
    assert sheet.problems() == []
    assert sheet.key_mismatches(document) == []
    assert len(sheet.keyed_values()) > 40
    assert sheet.pdf_pages() == 1


def test_a_bag_operation_is_measured_from_its_samples(tmp_path: Path, imu_bag: Callable[..., Path],
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """exposure BAG:2h BAG:1h --location seat-surface; the reused recording is a warning, not an error."""
    from seated_occupant.comfort.metrics import axis_metrics
    from seated_occupant.comfort.spinal_dose import record_spinal_dose
    from seated_occupant.comfort.weighting import Weighting

    rate, n = 500.0, 5000
    t = np.arange(n) / rate
    z = 9.80665 + 1.5 * np.sin(2 * np.pi * 4.0 * t) + 6.0 * np.exp(-(((t - 5.0) / 0.02) ** 2))  # vibration and a shock
    bag = imu_bag(tmp_path / "drive", n, z, rate_hz=rate, speed=False)
    out = tmp_path / "out"
    done = _in_process(capsys, f"{bag}:2h", f"{bag}:1h", "--out", out, "--location", "seat-surface", "--json")
    assert done.returncode == 0, done.stderr
    document = json.loads(done.stdout)
    assert document == json.loads((out / "exposure.json").read_text(encoding="utf-8"))
    expected = axis_metrics(z, rate, weighting=Weighting.WK)
    op = document["operations"][0]
    assert op["a_w"]["z"] == pytest.approx(expected.rms, rel=1e-9)
    assert op["vdv"]["z"] == pytest.approx(expected.vdv, rel=1e-9)
    assert op["measured_s"] == pytest.approx(n / rate)
    assert op["spinal_dose"] == pytest.approx(record_spinal_dose(z, rate).dose, rel=1e-9)
    # Both operations are the same measurement: A_z(8) = a_w sqrt(3 h / 8 h)
    assert document["day"]["a8"]["z"] == pytest.approx(expected.rms * math.sqrt(3 / 8), rel=1e-9)
    assert not document["seat_floor_only"] and document["notes"] == []
    assert len(document["warnings"]) == 1 and "used by 2 operations (drive, drive (2))" in document["warnings"][0]
    assert "used by 2 operations" in (out / "exposure.html").read_text(encoding="utf-8")


def _one_line(done: subprocess.CompletedProcess[str], code: int, *fragments: str) -> None:
    assert done.returncode == code, (done.returncode, done.stderr)
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr, done.stderr
    for fragment in fragments:
        assert fragment in done.stderr, done.stderr


def _in_process(capsys: pytest.CaptureFixture[str], *args: object) -> subprocess.CompletedProcess[str]:
    """The command's main() on ``args`` in this process (the same code as the executable, without its start-up)."""
    from seated_occupant.cli.exposure import main

    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(["exposure", *map(str, args)], code, captured.out, captured.err)


def test_bad_input_exits_2_in_one_line_naming_the_operation(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                            write_process_report: Callable[..., Path]) -> None:
    a, s, broken = (_report(write_process_report, tmp_path / "p" / name, sensor=sensor, rms={"z": 0.5},
                            vdv={"z": 4.0}, measured_s=600.0)
                    for name, sensor in (("drive_a", "floor"), ("drive_s", "seat"), ("drive_b", "floor")))
    document = json.loads(broken.read_text(encoding="utf-8"))
    del document["locations"]["floor"]["axes"]["z"]["metrics"]["vdv"]
    broken.write_text(json.dumps(document), encoding="utf-8")
    partial = tmp_path / "p" / "drive_p" / "report.json"  # not one process writes: no samples, no accounting
    partial.parent.mkdir()
    partial.write_text(json.dumps({"sensor": "floor", "locations": document["locations"]}), encoding="utf-8")
    out = tmp_path / "out"
    _one_line(_run(f"{a}:30h", "--out", out), 2, "operation drive_a", "'30h' is 30 h, expected at most 24 h")
    _one_line(_in_process(capsys, f"{a}:0min", "--out", out), 2, "operation drive_a", "is zero")
    _one_line(_in_process(capsys, f"{a}:2h", f"{s}:2h", "--out", out), 2, "operation drive_s", "seat surface",
              "one sensor location")
    _one_line(_in_process(capsys, f"{a}:2h", f"{broken}:1h", "--out", out), 2, "operation drive_b", str(broken),
              "no locations.floor.axes.z.metrics.vdv")
    _one_line(_in_process(capsys, f"{a}:2h", f"{partial}:1h", "--out", out), 2, "operation drive_p", str(partial),
              "accounting is missing")
    _one_line(_in_process(capsys, f"{a}:2h", f"{tmp_path / 'missing'}:1h", "--out", out), 2, "operation missing",
              "does not exist")
    assert not out.exists()


def test_a_folder_of_the_users_is_kept_and_force_adds_beside(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                            write_process_report: Callable[..., Path]) -> None:
    a = _report(write_process_report, tmp_path / "p" / "drive_a", sensor="seat", rms={"z": 0.5}, vdv={"z": 4.0},
                measured_s=600.0)
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    _one_line(_in_process(capsys, f"{a}:2h", "--out", out), 2, "did not make", "--force")
    (out / "exposure.json").write_text("mine too\n")
    _one_line(_in_process(capsys, f"{a}:2h", "--out", out, "--force"), 2, str(out / "exposure.json"))
    (out / "exposure.json").unlink()
    done = _in_process(capsys, f"{a}:2h", "--out", out, "--force")
    assert done.returncode == 0, done.stderr
    assert (out / "notes.txt").read_text() == "mine\n" and (out / "exposure.json").is_file()
    assert not (out / ".seated_occupant_output").exists()  # the folder stays the user's


def test_sigint_exits_130_in_one_line(tmp_path: Path) -> None:
    fifo = tmp_path / "day.csv"
    os.mkfifo(fifo)  # reading it blocks until a writer comes: the command is busy when the signal arrives
    proc = subprocess.Popen([str(BIN / "exposure"), str(fifo), "--out", str(tmp_path / "out")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert stderr.strip() == "exposure: interrupted"
    assert not (tmp_path / "out").exists()


def test_the_help_names_the_annex_c_defaults_of_the_library() -> None:
    from seated_occupant.cli import exposure
    from seated_occupant.comfort.spinal_risk import SpinalOccupant

    who = SpinalOccupant()
    assert exposure._SPINAL_DEFAULTS == {"sex": who.sex.value, "start_age": who.start_age_years,  # noqa: SLF001
                                         "years": who.exposure_years, "days_per_year": who.days_per_year}


def test_a_csv_record_of_a_day_file_is_read_with_its_columns(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    """A day file naming a CSV record's columns; its a_w and D_z are those of the samples."""
    from seated_occupant.comfort.metrics import axis_metrics
    from seated_occupant.comfort.spinal_dose import record_spinal_dose
    from seated_occupant.comfort.weighting import Weighting

    rate = 500.0  # the bag test's rate: the filter designs are made once per process
    t = np.arange(int(8 * rate)) / rate
    z = 0.9 * np.sin(2 * np.pi * 6.0 * t) + 4.0 * np.exp(-(((t - 5.0) / 0.03) ** 2))
    rows = "\n".join(f"{a:.6f},{b!r}" for a, b in zip(t.tolist(), z.tolist(), strict=True))
    (tmp_path / "grading.csv").write_text(f"clock_s,seat_vertical\n{rows}\n", encoding="utf-8")
    (tmp_path / "day.csv").write_text("recording,duration,time_column,z_column,location\n"
                                      "grading.csv,6h,clock_s,seat_vertical,seat-surface\n", encoding="utf-8")
    done = _in_process(capsys, tmp_path / "day.csv", "--out", tmp_path / "out", "--json")
    assert done.returncode == 0, done.stderr
    op = json.loads(done.stdout)["operations"][0]
    assert list(op["a_w"]) == ["z"] and op["location"] == "seat surface"
    assert op["a_w"]["z"] == pytest.approx(axis_metrics(z, rate, weighting=Weighting.WK).rms, rel=1e-9)
    assert op["spinal_dose"] == pytest.approx(record_spinal_dose(z, rate).dose, rel=1e-9)
    assert op["partial_a8"]["z"] == pytest.approx(op["a_w"]["z"] * math.sqrt(6 / 8), rel=1e-12)
