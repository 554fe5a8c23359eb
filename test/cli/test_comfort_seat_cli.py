"""``comfort FILE.csv --seat-z COLUMN``: field SEAT from floor and seat-surface columns, against independent values.

References: a seat column that is g x the floor's (SEAT = g exactly on every axis); a seat made from the
floor by a documented linear cushion (SDOF base excitation, ``scipy.signal.lsim``), against the SEAT
computed from the transfer and the floor PSD with the weighting's analog definition,
``sqrt(int |W H|^2 S df / int |W|^2 S df)``; a floor below the threshold (no SEAT, with the reason).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from comfort_run import run_comfort
from scipy import integrate, signal

from seated_occupant.comfort.seat_factor import DEFAULT_MIN_FLOOR_RMS_MPS2, FIELD_SEAT_LABEL
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.io.signals import band_random

BIN = Path(sys.executable).parent
FS = 500.0
LOW_HZ, HIGH_HZ = 0.5, 20.0  # the floor's flat band
# The documented cushion (docs/comfort.md section 7): SDOF base excitation, floor to seat-surface acceleration.
CUSHION_FN_HZ, CUSHION_ZETA = 4.0, 0.25


def _cushion() -> tuple[list[float], list[float]]:
    """H_c(s) = (2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2): numerator and denominator."""
    w = 2 * math.pi * CUSHION_FN_HZ
    return [2 * CUSHION_ZETA * w, w * w], [1.0, 2 * CUSHION_ZETA * w, w * w]


def _analog_seat(weighting: Weighting) -> float:
    """sqrt(int |W H|^2 S df / int |W|^2 S df) over the floor's flat band (S constant), from the analog W."""
    num, den = _cushion()

    def h2(f: float) -> float:
        return float(abs(np.polyval(num, 2j * math.pi * f) / np.polyval(den, 2j * math.pi * f)) ** 2)

    def w2(f: float) -> float:
        return float(abs(analog_response(weighting, f)) ** 2)

    top = integrate.quad(lambda f: w2(f) * h2(f), LOW_HZ, HIGH_HZ, limit=200, points=[CUSHION_FN_HZ])[0]
    bottom = integrate.quad(w2, LOW_HZ, HIGH_HZ, limit=200)[0]
    return math.sqrt(top / bottom)


def _floor(seed: int, duration_s: float, rms: float = 1.0) -> np.ndarray:
    return band_random(low_hz=LOW_HZ, high_hz=HIGH_HZ, rms_mps2=rms, duration_s=duration_s, rate_hz=FS,
                       rng=np.random.default_rng(seed)).acceleration


def _write(path: Path, columns: dict[str, np.ndarray]) -> Path:
    n = next(iter(columns.values())).size
    np.savetxt(path, np.column_stack([np.arange(n) / FS, *columns.values()]), delimiter=",",
               header=",".join(["time", *columns]), comments="", fmt="%.10g")
    return path


def test_a_seat_column_g_times_the_floor_gives_seat_g_on_every_axis(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    gains = {"x": 0.7, "y": 1.3, "z": 0.85}
    floors = {a: _floor(i, 30.0) for i, a in enumerate("xyz")}
    path = _write(tmp_path / "ride.csv", {**{f"a{a}": v for a, v in floors.items()},
                                          **{f"seat_a{a}": gains[a] * v for a, v in floors.items()}})
    seat = ["--seat-x", "seat_ax", "--seat-y", "seat_ay", "--seat-z", "seat_az"]
    code, out, err = run_comfort([str(path), "--x", "ax", "--y", "ay", "--z", "az", *seat, "--json"], capsys)
    assert code == 0, err
    report = json.loads(out)
    factor = report["seat_factor"]
    assert factor["label"] == FIELD_SEAT_LABEL and factor["min_floor_rms"]["unit"] == "m/s^2"
    assert factor["min_floor_rms"]["value"] == DEFAULT_MIN_FLOOR_RMS_MPS2 and factor["min_floor_rms"]["default"]
    for axis, g in gains.items():
        entry = factor["axes"][axis]
        assert entry["weighting"] == ("Wk" if axis == "z" else "Wd") and "reason" not in entry
        assert entry["seat_factor"] == pytest.approx(g, rel=1e-9) and entry["vdv_ratio"] == pytest.approx(g, rel=1e-9)
        assert entry["floor_rms"]["unit"] == "m/s^2" and entry["seat_vdv"]["unit"] == "m/s^1.75"
        assert (entry["floor_column"], entry["seat_column"]) == (f"a{axis}", f"seat_a{axis}")
        # The SEAT's a_w are the printed metrics' a_w of the floor and of the seat surface.
        assert entry["floor_rms"]["value"] == pytest.approx(report["axes"][axis]["metrics"]["rms"]["value"], rel=1e-9)
        surface = report["seat_surface"]["axes"][axis]
        assert entry["seat_rms"]["value"] == pytest.approx(surface["metrics"]["rms"]["value"], rel=1e-9)
        assert surface["column"] == f"seat_a{axis}"
    assert report["location"] == "seat floor" and report["seat_surface"]["location"] == "seat surface"
    assert "health" in report["seat_surface"] and "total_value" in report["seat_surface"]
    # The same through the installed executable, as a user types it: the table.
    done = subprocess.run([str(BIN / "comfort"), str(path), "--x", "ax", "--y", "ay", "--z", "az", *seat],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert "seat surface (the --seat-* columns):" in done.stdout and "field SEAT (ISO 10326-1:2016" in done.stdout
    rows = {line.split()[0]: line.split() for line in done.stdout.splitlines()[-3:]}
    for axis, g in gains.items():
        assert float(rows[axis][4]) == pytest.approx(g, abs=5e-4) and float(rows[axis][7]) == pytest.approx(g, abs=5e-4)


def test_seat_through_a_linear_cushion_matches_the_transfer_and_the_floor_psd(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    duration = 120.0
    floor_z, floor_x = _floor(7, duration), _floor(8, duration, rms=0.5)
    t = np.arange(floor_z.size) / FS
    cushion = signal.lti(*_cushion())
    _, seat_z, _ = signal.lsim(cushion, floor_z, t)  # a causal, time-domain cushion
    _, seat_x, _ = signal.lsim(cushion, floor_x, t)
    path = _write(tmp_path / "cushion.csv", {"floor_z [g]": floor_z / 9.80665, "pad_z": seat_z,
                                             "floor_x": floor_x, "pad_x": seat_x})
    code, out, err = run_comfort([str(path), "--z", "floor_z [g]", "--x", "floor_x", "--seat-z", "pad_z",
                                  "--seat-x", "pad_x", "--json"], capsys)
    assert code == 0, err
    axes = json.loads(out)["seat_factor"]["axes"]
    expected = {"z": _analog_seat(Weighting.WK), "x": _analog_seat(Weighting.WD)}
    assert expected["z"] == pytest.approx(0.8822, abs=1e-3)  # the research's worked value for this cushion
    for axis, value in expected.items():
        assert axes[axis]["weighting"] == ("Wk" if axis == "z" else "Wd")
        assert axes[axis]["seat_factor"] == pytest.approx(value, rel=0.02), axis
        assert axes[axis]["vdv_ratio"] == pytest.approx(value, rel=0.05), axis  # Gaussian-like: about the SEAT


def test_a_floor_below_the_threshold_gives_no_seat_with_the_reason(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    z, y = _floor(1, 20.0), _floor(2, 20.0, rms=0.01)  # y's Wd a_w is far below 0.05 m/s^2
    path = _write(tmp_path / "quiet.csv", {"ay": y, "az": z, "seat_ay": 2 * y, "seat_az": 0.5 * z})
    argv = [str(path), "--y", "ay", "--z", "az", "--seat-y", "seat_ay", "--seat-z", "seat_az"]
    code, out, err = run_comfort([*argv, "--json"], capsys)
    assert code == 0, err
    axes = json.loads(out)["seat_factor"]["axes"]
    assert axes["z"]["seat_factor"] == pytest.approx(0.5, rel=1e-9)
    assert axes["y"]["seat_factor"] is None and axes["y"]["vdv_ratio"] is None
    assert "below min_floor_rms 0.05 m/s^2: no SEAT" in axes["y"]["reason"]
    assert axes["y"]["floor_rms"]["value"] < DEFAULT_MIN_FLOOR_RMS_MPS2
    code, table, _ = run_comfort(argv, capsys)
    assert code == 0 and "  y: floor a_w on y is" in table and "below 0.05 m/s^2 (default" in table
    y_row = next(line for line in table.splitlines() if line.startswith("y    Wd") and len(line.split()) == 8)
    assert y_row.split()[4] == "-"
    # A threshold above z's a_w: no SEAT on z either, and the table says the threshold was given.
    code, out, err = run_comfort([*argv, "--seat-min-floor-rms", "100", "--json"], capsys)
    factor = json.loads(out)["seat_factor"]
    assert code == 0 and factor["axes"]["z"]["seat_factor"] is None and not factor["min_floor_rms"]["default"]
    assert "min_floor_rms 100 m/s^2" in factor["axes"]["z"]["reason"]


def test_settle_is_left_out_of_the_seat_too(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    z = _floor(3, 20.0)
    seat = 0.5 * z
    seat[: int(5 * FS)] *= 4.0  # the first 5 s (left out by --settle 5) transmit 2 x instead of 0.5 x
    path = _write(tmp_path / "settle.csv", {"az": z, "seat_az": seat})
    code, out, err = run_comfort([str(path), "--z", "az", "--seat-z", "seat_az", "--settle", "5", "--json"], capsys)
    factor = json.loads(out)["seat_factor"]
    assert code == 0 and factor["span_s"] == [5.0, 20.0]
    assert factor["axes"]["z"]["seat_factor"] == pytest.approx(0.5, rel=0.01)


def _one_line(code: int, out: str, err: str, *fragments: str) -> None:
    assert code == 2 and out == "", (code, out, err)
    assert err.count("\n") == 1 and err.startswith("comfort: error:") and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


@pytest.mark.parametrize(("argv", "fragments"), [
    (["--z", "az", "--seat-z", "pad_z"], ["--seat-z", "no column 'pad_z'", "seat surface"]),
    (["--z", "az", "--seat-y", "seat_az"], ["--seat-y 'seat_az': the floor has no y column", "give --y"]),
    (["--z", "az", "--seat-z", "az"], ["--seat-z 'az': that is the floor's z column", "--z"]),
    (["--seat-z", "seat_az"], ["ambiguous axis columns", "'seat_az'", "--x/--y/--z"]),  # the floor's z unnamed
    (["--z", "az", "--seat-z", "time"], ["--seat-z", "'time' is the time column"]),
    (["--z", "az", "--seat-z", "seat_az", "--location", "head"], ["--location head", "--seat-z", "seat-floor"]),
    (["--seat-min-floor-rms", "0.1"], ["--seat-min-floor-rms 0.1", "without --seat-x/--seat-y/--seat-z"]),
    (["--z", "az", "--seat-z", "seat_az", "--seat-min-floor-rms", "0"], ["--seat-min-floor-rms", "0.0 m/s^2"]),
    (["--z", "az", "--seat-z", "seat_az", "--seat-min-floor-rms", "x"], ["--seat-min-floor-rms", "'x'"]),
])
def test_bad_seat_input_is_one_line_naming_the_option(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      argv: list[str], fragments: list[str]) -> None:
    z = _floor(4, 3.0)
    path = _write(tmp_path / "bad.csv", {"az": z, "seat_az": z})
    _one_line(*run_comfort([str(path), *argv], capsys), *fragments)


def test_a_bad_seat_cell_names_the_line_and_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = "".join(f"{i / 100:.2f},{math.sin(i):.4f},{'abc' if i == 150 else '0.5'}\n" for i in range(400))
    path = tmp_path / "cell.csv"
    path.write_text("time,az,seat_az\n" + rows)
    _one_line(*run_comfort([str(path), "--z", "az", "--seat-z", "seat_az"], capsys), f"{path}:152: column 'seat_az'")


def test_a_seat_option_on_a_bag_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = tmp_path / "drive.mcap"
    _one_line(*run_comfort([str(bag), "--seat-z", "seat_az"], capsys),
              f"--seat-z applies to a CSV record, not to a bag ({bag})")


def test_help_states_the_library_default_threshold() -> None:
    from seated_occupant.cli import comfort_seat

    assert float(comfort_seat._DEFAULT_THRESHOLD_TEXT) == DEFAULT_MIN_FLOOR_RMS_MPS2
    assert comfort_seat.SEAT_DESTS == ("seat_x", "seat_y", "seat_z", "seat_min_floor_rms")


def test_stdin_and_per_column_units_apply_to_the_seat_columns(tmp_path: Path) -> None:
    z = _floor(5, 10.0)
    text = _write(tmp_path / "units.csv", {"az [m/s^2]": 9.81 + z, "pad_z [g]": (9.81 + 0.6 * z) / 9.80665}).read_text()
    done = subprocess.run([str(BIN / "comfort"), "-", "--z", "az [m/s^2]", "--seat-z", "pad_z [g]", "--json",
                           "--remove-gravity"], input=text, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["seat_factor"]["axes"]["z"]["seat_factor"] == pytest.approx(0.6, rel=1e-6)
    surface = report["seat_surface"]
    assert surface["file"] == "<stdin>" and surface["unit_in_file"] == "g"
    assert surface["gravity_removal"] == "record mean"
    assert surface["axes"]["z"]["metrics"]["unweighted_mean"]["value"] == pytest.approx(0.0, abs=1e-9)
