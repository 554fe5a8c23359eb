"""The ``comfort`` command: table and JSON output, options, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import math
import signal as signal_module
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from comfort_run import run_comfort
from scipy import signal

from seated_occupant.comfort.weighting import Weighting, analog_response, design_weighting

REPO = Path(__file__).resolve().parents[2]


def _sine_csv(tmp_path: Path, *, fs: float = 200.0, duration_s: float = 40.0, unit_scale: float = 1.0) -> Path:
    t = np.arange(int(duration_s * fs)) / fs
    columns = np.column_stack([t, 0.4 * np.sin(2 * np.pi * 1.0 * t), 9.81 + 0.8 * np.sin(2 * np.pi * 5.0 * t + 1)])
    columns[:, 1:] /= unit_scale
    path = tmp_path / "ride.csv"
    np.savetxt(path, columns, delimiter=",", header="time,acc_x,acc_z", comments="", fmt="%.9f")
    return path


def _one_line_error(code: int, out: str, err: str) -> None:
    assert code == 2 and out == "", (code, out, err)
    assert err.count("\n") == 1 and err.startswith("comfort: error:") and "Traceback" not in err, err


def test_json_has_every_metric_with_units_and_analytic_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = run_comfort([str(_sine_csv(tmp_path)), "--json", "--settle", "10"], capsys)
    assert code == 0
    report = json.loads(out)
    assert set(report["axes"]) == {"x", "z"} and report["location"] == "seat floor"
    z = report["axes"]["z"]
    assert z["weighting"] == "Wk" and report["axes"]["x"]["weighting"] == "Wd"
    units = {k: v["unit"] for k, v in z["metrics"].items()}
    assert units["rms"] == "m/s^2" and units["vdv"] == "m/s^1.75" and units["crest_factor"] == "1"
    expected_z = 0.8 * abs(analog_response(Weighting.WK, 5.0)) / math.sqrt(2)
    expected_x = 0.4 * abs(analog_response(Weighting.WD, 1.0)) / math.sqrt(2)
    assert z["metrics"]["rms"]["value"] == pytest.approx(expected_z, rel=0.02)
    assert z["metrics"]["vdv"]["value"] == pytest.approx(
        0.8 * abs(analog_response(Weighting.WK, 5.0)) * (3 * 30 / 8) ** 0.25, rel=0.02
    )
    assert z["metrics"]["crest_factor"]["value"] == pytest.approx(math.sqrt(2), rel=0.01)
    assert report["total_value"]["value"] == pytest.approx(math.hypot(expected_x, expected_z), rel=0.02)
    assert report["total_value"]["unit"] == "m/s^2"
    assert report["motion_sickness"]["msdv"]["unit"] == "m/s^1.5"
    assert report["health"]["governing_axis"] == "z" and report["health"]["a8"]["unit"] == "m/s^2"
    assert report["comfort"]["reactions"]  # at least one band
    assert report["duration_s"] == pytest.approx(40.0)


def test_table_and_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _sine_csv(tmp_path, unit_scale=9.80665)  # the file is in g
    code, out, _ = run_comfort(
        [
            str(path),
            "--unit",
            "g",
            "--remove-gravity",
            "--weighting-z",
            "wb",
            "--location",
            "seat-surface",
            "--running",
            "exponential",
            "--exposure-hours",
            "4",
        ],
        capsys,
    )
    assert code == 0
    lines = out.splitlines()
    z_row = next(line for line in lines if line.startswith("z "))
    assert "Wb" in z_row and "seat-surface values" in out and "exponential" in out and "exposure 4 h" in out
    code, out, _ = run_comfort([str(path), "--unit", "g", "--json", "--subtract", "z=1"], capsys)
    report = json.loads(out)
    assert report["axes"]["z"]["metrics"]["unweighted_mean"]["value"] == pytest.approx(0.0, abs=0.01)
    assert report["unit_in_file"] == "g"


def test_fixed_rate_and_column_mapping(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "plain.csv"
    values = 0.5 * np.sin(2 * np.pi * 4 * np.arange(2000) / 100.0)
    path.write_text("vertical\n" + "\n".join(f"{v:.6f}" for v in values) + "\n")
    code, out, _ = run_comfort([str(path), "--rate", "100", "--z", "vertical", "--json"], capsys)
    report = json.loads(out)
    assert code == 0 and report["sample_rate_hz"] == 100.0 and report["time_column"] is None
    assert report["axes"]["z"]["column"] == "vertical"


def test_head_location_reports_no_health_verdict(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_comfort([str(_sine_csv(tmp_path, duration_s=5.0)), "--location", "head", "--json"], capsys)
    report = json.loads(out)
    assert code == 0 and "health" not in report and "comfort" not in report
    assert {a["weighting"] for a in report["axes"].values()} == {"Wk"}


@pytest.mark.parametrize(("text", "argv", "fragments"), [
    ("t,z\n0,1\n0.01,abc\n0.02,1\n" + "".join(f"{0.03 + i / 100:.2f},1\n" for i in range(200)), [],
     [":3:", "'z'", "'abc'"]),
    ("t,z\n0,1\n0.01,1\n", ["--z", "az"], ["no column 'az'"]),
    ("t,z\n" + "".join(f"{i / 100:.2f},1\n" for i in range(50)), [], ["too short"]),
    ("t,z\n" + "".join(f"{i / 20:.2f},1\n" for i in range(200)), [], ["sample rate: 20.0 Hz", "[50, 1e+06] Hz"]),
    ("t,z\n0,1\n", ["--subtract", "q=3"], ["--subtract"]),
])
def test_errors_are_one_line_with_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str,
                                              argv: list[str], fragments: list[str]) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    code, out, err = run_comfort([str(path), *argv], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("comfort: error:") and "Traceback" not in err
    assert str(path) in err or "--subtract" in err
    for fragment in fragments:
        assert fragment in err


def test_help_is_fast_to_import(tmp_path: Path) -> None:
    # --help parses arguments before any numerical import: numpy must not be loaded.
    code = ("import sys\nfrom seated_occupant.cli import comfort\ntry:\n    comfort.main(['--help'])\n"
            "except SystemExit as e:\n    assert e.code == 0\nassert 'numpy' not in sys.modules, 'numpy imported'\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert "usage: comfort" in result.stdout and "--json" in result.stdout


# --- start-up spike (the reviewer's repro) ----------------------------------------------------------------

def _noise_csv(tmp_path: Path, *, offset: float = 0.0, name: str = "f.csv") -> tuple[Path, np.ndarray]:
    fs = 1000.0
    ax = 0.3 * np.random.default_rng(1).normal(size=60_000)
    path = tmp_path / name
    np.savetxt(path, np.column_stack([np.arange(ax.size) / fs, offset + ax]), delimiter=",", header="time,ax",
               comments="", fmt="%.9f")
    return path, ax


def test_noise_record_reports_no_start_up_spike(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path, ax = _noise_csv(tmp_path)
    code, out, _ = run_comfort([str(path), "--json"], capsys)
    assert code == 0
    x = json.loads(out)["axes"]["x"]
    # Reference: plain scipy from rest, the first second (the zero start's own transient) left out.
    w = signal.sosfilt(np.array(design_weighting(Weighting.WD, 1000.0).sos), np.round(ax, 9))[1000:]
    cumulative = np.concatenate([[0.0], np.cumsum(w * w)])
    reference_mtvv = np.sqrt((cumulative[1000:] - cumulative[:-1000]) / 1000).max()
    assert x["metrics"]["mtvv"]["value"] == pytest.approx(reference_mtvv, rel=0.03)  # was 0.0515 vs 0.0347
    assert x["metrics"]["mtvv_ratio"]["value"] < 1.5 and x["additional_methods"] == []
    code, table, _ = run_comfort([str(path)], capsys)
    assert code == 0 and "additional methods apply" not in table
    shifted, _ = _noise_csv(tmp_path, offset=9.81, name="g.csv")
    code, out, _ = run_comfort([str(shifted), "--json"], capsys)
    with_gravity = json.loads(out)["axes"]["x"]["metrics"]
    for name in ("rms", "mtvv", "vdv", "peak", "crest_factor"):
        assert with_gravity[name]["value"] == pytest.approx(x["metrics"][name]["value"], rel=1e-6), name


# --- units in the header ------------------------------------------------------------------------------------

def test_header_units_are_applied(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    reference = json.loads(run_comfort([str(_sine_csv(tmp_path)), "--json"], capsys)[1])
    fs = 200.0
    t = np.arange(int(40 * fs)) / fs
    z_g = (9.81 + 0.8 * np.sin(2 * np.pi * 5.0 * t + 1)) / 9.80665
    path = tmp_path / "units.csv"
    np.savetxt(path, np.column_stack([1000 * t, 0.4 * np.sin(2 * np.pi * 1.0 * t), z_g]), delimiter=",",
               header="time [ms],acc_x [m/s^2],acc_z [g]", comments="", fmt="%.9f")
    code, out, _ = run_comfort([str(path), "--json"], capsys)
    report = json.loads(out)
    assert code == 0 and report["sample_rate_hz"] == pytest.approx(200.0) and report["time_unit"] == "ms"
    assert report["unit_in_file"] == {"x": "m/s^2", "z": "g"} and report["axes"]["z"]["unit_from_header"]
    for axis in ("x", "z"):
        assert report["axes"][axis]["metrics"]["rms"]["value"] == pytest.approx(
            reference["axes"][axis]["metrics"]["rms"]["value"], rel=1e-6)
    code, table, _ = run_comfort([str(path)], capsys)
    assert "file unit x m/s^2, z g (from the header); time in ms" in table
    # --subtract is in the column's own unit: z=1 (g) removes gravity from the g column.
    code, out, _ = run_comfort([str(path), "--json", "--subtract", "z=1"], capsys)
    mean = json.loads(out)["axes"]["z"]["metrics"]["unweighted_mean"]["value"]
    assert mean == pytest.approx(9.81 - 9.80665, abs=1e-3)


@pytest.mark.parametrize(("header", "argv", "fragments"), [
    ("time [s],az [g]", ["--unit", "m/s^2"], ["bad.csv:1:", "'az [g]'", "header says g", "--unit"]),
    ("time [s],az [mg]", [], ["bad.csv:1:", "'az [mg]'", "field 2", "'mg'"]),
    ("time [min],az", [], ["bad.csv:1:", "'time [min]'", "field 1", "'min'"]),
])
def test_header_unit_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], header: str, argv: list[str],
                            fragments: list[str]) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(header + "\n" + "".join(f"{i / 100:.2f},1\n" for i in range(300)))
    code, out, err = run_comfort([str(path), *argv], capsys)
    _one_line_error(code, out, err)
    for fragment in fragments:
        assert fragment in err, err


# --- option values ------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("argv", "fragments"), [
    (["--stamp-tolerance", "-1"], ["--stamp-tolerance", "-1"]),
    (["--stamp-tolerance", "nan"], ["--stamp-tolerance", "nan"]),
    (["--exposure-hours", "-1"], ["--exposure-hours", "-1.0 h, expected a finite number in [0.01, 24] h"]),
    (["--exposure-hours", "0"], ["--exposure-hours", "0.0 h"]),
    (["--exposure-hours", "1e9"], ["--exposure-hours", "1000000000.0 h"]),  # the node's range: 0.01 to 24 h
    (["--exposure-hours", "25"], ["--exposure-hours", "25.0 h, expected a finite number in [0.01, 24] h"]),
    (["--settle", "-1"], ["--settle", "-1.0 s, expected a finite number >= 0 s"]),
    (["--settle", "inf"], ["--settle", "inf s"]),
    (["--settle", "10"], ["settle time: 10 s exceeds the record (3 s, 600 samples)", "(option --settle)"]),
    (["--settle", "2.5"], ["settle time: 2.5 s leaves 0.5 s of the 3 s record", "(option --settle)"]),
    (["--rate", "0"], ["--rate", "0 Hz"]),
    (["--rate", "fast"], ["--rate", "'fast'"]),
    (["--weighting-z", "Wq"], ["--weighting-z", "'Wq'"]),
])
def test_bad_option_values(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                           fragments: list[str]) -> None:
    path = _sine_csv(tmp_path, duration_s=3.0)
    code, out, err = run_comfort([str(path), *argv], capsys)
    _one_line_error(code, out, err)
    assert "-3600" not in err and "settle_s" not in err and "np." not in err
    for fragment in fragments:
        assert fragment in err, err


# --- total value --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("argv", "iso"), [
    ([], True), (["--location", "seat-surface"], True), (["--location", "head"], False),
    (["--location", "trunk"], False), (["--weighting-z", "Wf"], False), (["--weighting-x", "Wk"], False),
])
def test_total_value_only_where_iso_defines_it(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                               iso: bool) -> None:
    path = _sine_csv(tmp_path)
    code, out, _ = run_comfort([str(path), "--json", *argv], capsys)
    report = json.loads(out)
    rss = math.sqrt(sum(a["metrics"]["rms"]["value"] ** 2 for a in report["axes"].values()))
    code, table, _ = run_comfort([str(path), *argv], capsys)
    assert code == 0
    if iso:
        assert report["total_value"]["value"] == pytest.approx(rss, rel=1e-12) and "weighted_rss" not in report
        assert "comfort" in report and "total value a_v" in table and "not an ISO total value" not in table
    else:
        assert "total_value" not in report and "comfort" not in report
        assert report["weighted_rss"]["value"] == pytest.approx(rss, rel=1e-12)
        assert report["weighted_rss"]["iso_total_value"] is False and report["weighted_rss"]["reason"]
        assert "total value a_v" not in table and "not an ISO total value" in table and "comfort:" not in table


def test_help_documents_units_and_total_value() -> None:
    code = ("from seated_occupant.cli import comfort\ntry:\n    comfort.main(['--help'])\n"
            "except SystemExit as e:\n    assert e.code == 0\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=False)
    text = " ".join(result.stdout.split())
    assert "'time [ms]'" in text and "'az [g]'" in text and "contradicts --unit" in text
    assert "not an ISO total value" in text and "weighted_rss" in text


# --- pipes and unreadable files -----------------------------------------------------------------------------

@pytest.mark.parametrize("extra", [[], ["--json"]])
def test_output_pipe_closed_early(tmp_path: Path, extra: list[str]) -> None:
    path = _sine_csv(tmp_path)
    process = subprocess.Popen([sys.executable, "-m", "seated_occupant.cli.comfort", str(path), *extra], cwd=REPO,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()  # the reader is gone before the command writes (like `| head -1`, deterministically)
    err = process.stderr.read().decode()
    assert process.wait(timeout=120) == 0 and err == ""


def test_unusable_files_give_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    binary = tmp_path / "binary.csv"
    binary.write_bytes(bytes(range(256)) * 4)
    cases = [(tmp_path / "absent.csv", "No such file or directory"),
             (tmp_path, "not a rosbag2 bag (no metadata.yaml"),  # a folder is read as a bag, and says why not
             (binary, "not a UTF-8 text file")]
    for path, fragment in cases:
        code, out, err = run_comfort([str(path)], capsys)
        _one_line_error(code, out, err)
        assert str(path) in err and fragment in err, err
    readable = _sine_csv(tmp_path)

    def denied(self: Path) -> bytes:
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", denied)  # chmod 000 does not stop root
    code, out, err = run_comfort([str(readable)], capsys)
    _one_line_error(code, out, err)
    assert err == f"comfort: error: {readable}: cannot read the file: Permission denied\n"


# --- new-user inputs that once gave tracebacks or wrong answers ----------------------------------------------

def test_stdin_is_read_with_a_dash(tmp_path: Path) -> None:
    text = _sine_csv(tmp_path).read_text()
    result = subprocess.run([sys.executable, "-m", "seated_occupant.cli.comfort", "-", "--json"], cwd=REPO,
                            input=text, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["file"] == "<stdin>"
    bad = subprocess.run([sys.executable, "-m", "seated_occupant.cli.comfort", "-"], cwd=REPO, input="t,z\n0,x\n",
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and bad.stderr.startswith("comfort: error: <stdin>:2: column 'z'"), bad.stderr


def test_sigint_exits_130_with_one_line() -> None:
    process = subprocess.Popen([sys.executable, "-m", "seated_occupant.cli.comfort", "-"], cwd=REPO,
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(3.0)  # imported and blocked reading stdin
        process.send_signal(signal_module.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 130 and out == "" and err == "comfort: interrupted\n", err


def test_stdout_that_cannot_be_written_is_one_line(tmp_path: Path) -> None:
    path = _sine_csv(tmp_path)
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-m", "seated_occupant.cli.comfort", str(path), "--json"], cwd=REPO,
                                stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    assert result.returncode == 1 and result.stderr == (
        "comfort: error: cannot write the output to stdout: No space left on device\n"), result.stderr


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--rate", "1e8"], "sample rate: 100000000.0 Hz, expected a finite number in (0, 1e+06] Hz"),
    (["--rate", "1" * 400], "beyond the float range"),
    (["--rate", "1e400"], "beyond the float range"),
    (["--exposure-hours", "9" * 400], "beyond the float range"),
])
def test_huge_option_values_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                         fragment: str) -> None:
    code, out, err = run_comfort([str(_sine_csv(tmp_path)), *argv], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and fragment in err, err
    assert len(err) < 300


@pytest.mark.parametrize(("cell", "fragment"), [("1e80", "1e+80 m/s^2, expected at most 1e+06"),
                                                ("1e155", "1e+155 m/s^2, expected at most 1e+06")])
def test_a_cell_beyond_the_physical_limit_is_refused_naming_it(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                               cell: str, fragment: str) -> None:
    rows = "".join(f"{i / 100:.2f},0.1,{cell if i == 150 else '9.81'}\n" for i in range(400))
    path = tmp_path / "spike.csv"
    path.write_text("time,ax,az\n" + rows)
    for extra in ([], ["--json"]):
        code, out, err = run_comfort([str(path), *extra], capsys)
        _one_line_error(code, out, err)
        assert f"{path}:152: column 'az' (field 3)" in err and fragment in err, err
        assert "nan" not in err.lower()


@pytest.mark.parametrize(("argv", "fragment"), [
    (["--x", "acc_z", "--y", "acc_z", "--z", "acc_z"], "column 'acc_z' is given for axes x, y, z, expected one column"),
    (["--z", "time"], "column 'time' is the time column and axis z"),
])
def test_nonsense_mappings_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                       fragment: str) -> None:
    code, out, err = run_comfort([str(_sine_csv(tmp_path)), *argv], capsys)
    _one_line_error(code, out, err)
    assert fragment in err and "(option" in err, err


def test_stamps_one_nanosecond_apart_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "ns.csv"
    path.write_text("time,az\n" + "".join(f"{i * 1e-9!r},{9.81 + (i % 3)}\n" for i in range(3000)))
    code, out, err = run_comfort([str(path)], capsys)
    _one_line_error(code, out, err)
    assert "apart (a sample rate of 1e+09 Hz), expected at most 1e+06 Hz" in err, err


def test_option_vocabulary_matches_the_library() -> None:
    from seated_occupant.cli import comfort as command
    from seated_occupant.comfort.assessment import MeasurementLocation

    assert set(command._WEIGHTINGS) == {w.label for w in Weighting}
    assert {MeasurementLocation[name] for name in command._LOCATIONS.values()} == set(MeasurementLocation)
