"""The `analyze` command: JSON numbers against the paper, figures, provenance, output folders, errors."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant import __version__
from seated_occupant.cli.analyze import main
from seated_occupant.io.occupant_file import load_occupant
from seated_occupant.occupant.parameters import default_occupant_file

if TYPE_CHECKING:
    from pathlib import Path

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TABLE_2_HZ = (4.20, 7.50, 9.99, 19.70, 21.35)


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_modes_json_holds_table_2_and_provenance(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "modes", "--out", str(tmp_path / "m"), "--json")
    assert code == 0
    document = json.loads(out)
    frequencies = document["results"]["natural_frequencies_hz"]
    for ours, paper, tolerance in zip(frequencies, TABLE_2_HZ, (0.01, 0.01, 0.01, 0.01, 0.03), strict=True):
        assert ours == pytest.approx(paper, rel=tolerance)
    provenance = document["provenance"]
    occupant_file = default_occupant_file()
    assert provenance["version"] == __version__ and provenance["command"] == "analyze modes"
    assert provenance["occupant"]["sha256"] == hashlib.sha256(occupant_file.read_bytes()).hexdigest()
    assert provenance["occupant"]["parameters"]["backrest"] == "fixed"  # the paper's model by default
    assert "backrest fixed" in document["occupant"]
    assert json.loads((tmp_path / "m" / "modes.json").read_text()) == document
    assert (tmp_path / "m" / "modes.png").read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize(("argv", "figures"), [
    (["frf", "--outputs", "head_vertical,head_pitch"], ["frf.png", "sth.png"]),
    (["posture", "--step", "5"], ["posture.png"]),
    (["stiffness", "--points", "9"], ["stiffness.png"]),
    (["veering", "--points", "15"], ["veering.png"]),
])
def test_each_linear_study_writes_json_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   argv: list[str], figures: list[str]) -> None:
    out = tmp_path / argv[0]
    code, text, err = _run(capsys, *argv, "--out", str(out))
    assert code == 0, err
    assert text.startswith("occupant 'bae_kang_2018'") and f"wrote {out}" in text
    for name in figures:
        assert (out / name).read_bytes()[:8] == PNG_MAGIC
    document = json.loads((out / f"{argv[0]}.json").read_text())
    assert document["provenance"]["options"]


def test_posture_reports_the_model_beside_the_paper(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "posture", "--out", str(tmp_path), "--json", "--no-plots")
    comparison = json.loads(out)["results"]["paper_comparison"]
    # docs/model.md section 3: 5.048 -> 3.054 Hz, +20 % / -27 % about the baseline, -40 % end to end.
    assert comparison["model_f1_80_deg_hz"] == pytest.approx(5.048, rel=2e-3)
    assert comparison["model_f1_130_deg_hz"] == pytest.approx(3.054, rel=2e-3)
    assert comparison["model_f1_change_80_to_130"] == pytest.approx(-0.40, abs=0.01)
    assert "20 %" in comparison["paper"]


def test_sweep_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = _run(capsys, "sweep", "--amplitudes", "3,12", "--frequencies", "3,4.6,0.2", "--dwell", "2",
                          "--out", str(tmp_path / "s"), "--json")
    assert code == 0, err
    summary = json.loads(out)["results"]["summary"]
    head = summary["coordinates"]["head_vertical"]
    assert head["peak_hz_up"][1] < head["peak_hz_up"][0]
    assert (tmp_path / "s" / "sweep.png").is_file() and (tmp_path / "s" / "sweep_peaks.png").is_file()


def test_identify_from_a_csv_writes_an_occupant_every_command_reads(tmp_path: Path,
                                                                    capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.analysis.frf import frequency_responses
    from seated_occupant.occupant.linear import Output, linearize
    from seated_occupant.occupant.model import build_model

    true = load_occupant(default_occupant_file()).replace(backrest="fixed", seat_spring_1_stiffness=75e3,
                                                          seat_spring_2_stiffness=75e3, seat_damper_1=1.2e3,
                                                          seat_damper_2=1.2e3)
    f = np.arange(0.5, 20.01, 0.25)
    gain = np.abs(frequency_responses(linearize(build_model(true)), f, [Output.HEAD_VERTICAL])[0])
    target = tmp_path / "target.csv"
    target.write_text("frequency_hz,magnitude\n" + "".join(f"{a},{b}\n" for a, b in zip(f, gain, strict=True)))
    out = tmp_path / "id"
    code, text, err = _run(capsys, "identify", "--target", str(target), "--fit-stiffness", "seat", "--out", str(out))
    assert code == 0, err
    fitted = load_occupant(out / "identified_occupant.yaml")
    assert fitted.seat_spring_1_stiffness == pytest.approx(75e3, rel=0.02)
    assert fitted.name == "bae_kang_2018_identified"
    code, _, err = _run(capsys, "modes", "--occupant", str(out / "identified_occupant.yaml"), "--out",
                        str(tmp_path / "m2"), "--no-plots")
    assert code == 0, err
    assert (out / "identify.png").read_bytes()[:8] == PNG_MAGIC


def test_a_fit_that_does_not_converge_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(capsys, "identify", "--frequencies", "40", "--fit-stiffness", "seat", "--out",
                        str(tmp_path / "id"))
    assert code == 1 and "did not converge" in err and "nothing written" in err
    assert not (tmp_path / "id").exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["sweep", "--amplitudes", "-3"], "'-3': floor amplitudes must be finite and > 0 mm"),
    (["frf", "--outputs", "knee"], "'knee' is not an output"),
    (["identify", "--fit-stiffness", "elbow", "--frequencies", "4"], "'elbow' is not a group"),
    (["identify"], "give --frequencies, --target CSV or --bag"),
    (["identify", "--bag", "."], "--bag needs --floor-topic and --head-topic"),
    (["modes", "--occupant", "/nonexistent.yaml"], "/nonexistent.yaml"),
])
def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                      message: str) -> None:
    code, _, err = _run(capsys, *argv, "--out", str(tmp_path / "out"))
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("content", "message"), [
    ("time,az\n" + "1,1\n" * 9, "no frequency column"),
    ("frequency,magnitude\n1,1\n2,2\n", "at least 8"),
    ("frequency,magnitude\n" + "".join(f"{f},1\n" for f in (1, 2, 3, 3, 4, 5, 6, 7, 8)), "frequencies must increase"),
])
def test_bad_target_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, message: str) -> None:
    target = tmp_path / "t.csv"
    target.write_text(content)
    code, _, err = _run(capsys, "identify", "--target", str(target), "--out", str(tmp_path / "out"))
    assert code == 2 and message in err and str(target) in err
    assert not (tmp_path / "out").exists()


def test_a_bag_without_the_topics(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    with Writer(tmp_path / "bag", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        writer.add_connection("other", "std_msgs/msg/String", typestore=store)
    code, _, err = _run(capsys, "identify", "--bag", str(tmp_path / "bag"), "--floor-topic", "floor", "--head-topic",
                        "head", "--out", str(tmp_path / "out"))
    assert code == 2 and "no topic 'floor', 'head'" in err and "other (std_msgs/msg/String, 0 messages)" in err


def test_output_folders_this_package_did_not_write_are_refused(tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    code, _, err = _run(capsys, "modes", "--out", str(mine), "--no-plots")
    assert code == 2 and "--force" in err and (mine / "notes.txt").read_text() == "keep"
    # Forced, the results go in beside the user's file, which stays.
    assert _run(capsys, "modes", "--out", str(mine), "--no-plots", "--force")[0] == 0
    assert (mine / "notes.txt").read_text() == "keep" and (mine / "modes.json").is_file()
    # Its own folder it replaces without --force.
    own = tmp_path / "own"
    assert _run(capsys, "modes", "--out", str(own), "--no-plots")[0] == 0
    assert _run(capsys, "frf", "--out", str(own), "--no-plots")[0] == 0
    assert (own / "frf.json").is_file() and not (own / "modes.json").exists()


def test_sigint_exits_130_with_one_line_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "seated_occupant.cli.analyze", "sweep", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(4.0)  # imports done, workers busy with the 50 s steps
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err.strip().splitlines() == ["analyze: interrupted; nothing written"]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_identify_from_a_bag_of_a_simulated_subject(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # The "subject" is the model with stiffer seat damping, shaken by broadband floor motion; its floor and
    # head accelerations go into a bag, and identify recovers the damping from it.
    pytest.importorskip("rosbags")
    import scipy.signal
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from seated_occupant.occupant.model import build_model
    from seated_occupant.occupant.stepper import simulate_base_acceleration

    subject = load_occupant(default_occupant_file()).replace(backrest="fixed", seat_damper_1=1.2e3, seat_damper_2=1.2e3)
    rate = 200.0
    t = np.arange(int(240 * rate)) / rate
    sos = scipy.signal.butter(4, [0.5, 15.0], btype="band", fs=rate, output="sos")
    floor = scipy.signal.sosfilt(sos, np.random.default_rng(5).standard_normal(t.size))
    head = simulate_base_acceleration(build_model(subject), t, floor)["head_vertical_accel"]
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    with Writer(tmp_path / "bag", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, values in (("rig/floor_accel", floor), ("subject/head_accel", head)):
            connection = writer.add_connection(topic, "geometry_msgs/msg/AccelStamped", typestore=store)
            for k in range(t.size):
                stamp = types["builtin_interfaces/msg/Time"](sec=int(t[k]), nanosec=int(round((t[k] % 1) * 1e9)))
                vector = types["geometry_msgs/msg/Vector3"]
                message = types["geometry_msgs/msg/AccelStamped"](
                    header=types["std_msgs/msg/Header"](stamp=stamp, frame_id=topic.split("/")[0]),
                    accel=types["geometry_msgs/msg/Accel"](linear=vector(x=0.0, y=0.0, z=float(values[k])),
                                                          angular=vector(x=0.0, y=0.0, z=0.0)))
                writer.write(connection, int(round(t[k] * 1e9)),
                             store.serialize_cdr(message, "geometry_msgs/msg/AccelStamped"))
    out = tmp_path / "id"
    code, _, err = _run(capsys, "identify", "--bag", str(tmp_path / "bag"), "--floor-topic", "rig/floor_accel",
                        "--head-topic", "subject/head_accel", "--fit-stiffness", "none", "--fit-damping", "seat",
                        "--band", "1,12", "--out", str(out))
    assert code == 0, err
    fitted = load_occupant(out / "identified_occupant.yaml")
    assert fitted.seat_damper_1 == pytest.approx(1.2e3, rel=0.1)


@pytest.mark.parametrize(("argv", "message"), [
    (["frf", "--max-frequency", "1e6"], "--max-frequency 1e+06 Hz: 19999999 frequencies; the limit is 3999"),
    (["frf", "--max-frequency", "1e-9"], "--max-frequency 1e-09 Hz: the curve starts at 0.1 Hz"),
    (["posture", "--step", "1e-6"], "--step 1e-06 deg: 130000009 linear analyses; the limit is 30000"),
    (["stiffness", "--points", "100000"], "--points 100000: 600030 linear analyses; the limit is 30000"),
    (["veering", "--points", "100000"], "--points 100000: 30000600003 linear analyses; the limit is 30000"),
    (["sweep", "--frequencies", "0.1,5,1e-6"], "--frequencies 0.1,5,1e-06: 4900001 frequency steps; the limit is 1000"),
    (["sweep", "--frequencies", "0.1,5,1e-9"], "--frequencies 0.1,5,1e-09: 4900000001 frequency steps"),
    (["sweep", "--dwell", "1e9"], "--dwell 1e+09: 1000000000 s per step; the limit is 600 s per step"),
    (["sweep", "--dwell", "500"], "200008 s simulated; the limit is 100000 s simulated"),
    (["sweep", "--amplitudes", ",".join(["1"] * 17)], "17 amplitudes; the limit is 16 amplitudes"),
    (["sweep", "--workers", "1000"], "--workers 1000: 1000 processes; the limit is"),
    (["identify", "--frequencies", "4", "--band", "0.5,1e9"], "--band 0.5,1e+09: upper edge: 1000000000 Hz"),
    (["identify", "--bag", ".", "--resolution", "1e-9"], "--resolution 1e-09 Hz: segments of 1e+09 s"),
])
def test_work_beyond_a_limit_is_refused_at_once(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                                message: str) -> None:
    started = time.perf_counter()
    code, _, err = _run(capsys, *argv, "--out", str(tmp_path / "out"))
    assert code == 2 and len(err.strip().splitlines()) == 1 and message in err, err
    assert time.perf_counter() - started < 30  # refused before any work (a loose bound: no timing test)
    assert not (tmp_path / "out").exists()


def test_help_states_the_limits(capsys: pytest.CaptureFixture[str]) -> None:
    for command, limit in (("frf", "0.15 to 200"), ("sweep", "at most 1000 steps"), ("posture", "30000"),
                           ("veering", "at most 99"), ("identify", "at most 100")):
        assert _run(capsys, command, "--help")[0] == 0
        assert limit in " ".join(capsys.readouterr().out.split()) or limit in _help(capsys, command)


def _help(capsys: pytest.CaptureFixture[str], command: str) -> str:
    main([command, "--help"])
    return " ".join(capsys.readouterr().out.split())


def test_a_fit_that_misses_its_target_curve_exits_1_and_writes_nothing(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.analysis.iso5982 import iso5982_sth

    f = np.arange(0.5, 20.01, 0.25)
    target = tmp_path / "gains_x_1e12.csv"
    target.write_text("frequency,magnitude\n" + "".join(f"{a},{1e12 * abs(b)}\n" for a, b in zip(f, iso5982_sth(f),
                                                                                               strict=True)))
    code, _, err = _run(capsys, "identify", "--target", str(target), "--fit-stiffness", "none", "--fit-damping", "seat",
                        "--out", str(tmp_path / "id"))
    assert code == 1 and "misses the target curve" in err and "100.00 % r.m.s." in err and "nothing written" in err
    assert not (tmp_path / "id").exists()


def test_a_target_no_occupant_can_reach_is_a_fit_failure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(capsys, "identify", "--frequencies", "0.01", "--fit-stiffness", "seat", "--out",
                        str(tmp_path / "id"))
    assert code == 1 and "no occupant within the parameter bounds reaches the target frequencies 0.01 Hz" in err
    assert "line" not in err and not (tmp_path / "id").exists()  # not blamed on the shipped file


def test_identify_to_the_built_in_iso5982_curve_reports_each_band(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.analysis.frf import frequency_responses
    from seated_occupant.analysis.iso5982 import iso5982_sth
    from seated_occupant.occupant.linear import Output, linearize
    from seated_occupant.occupant.model import build_model

    out = tmp_path / "id"
    code, text, err = _run(capsys, "identify", "--target", "iso5982", "--occupant", "iso5982_mean", "--fit-stiffness",
                           "none", "--fit-damping", "seat", "--out", str(out), "--json")
    assert code == 0, err
    results = json.loads(text)["results"]
    assert results["determined"] == ["damping:seat"] and results["curve_tolerance"] == 0.3
    assert results["target_curve"]["phase_deg"] is not None
    # Each band's numbers from the written occupant's linear STH and the closed form, independently.
    fitted = load_occupant(out / "identified_occupant.yaml")
    for band, entry in results["sth_error_per_band"].items():
        low, high = (float(v) for v in band.removesuffix(" Hz").split("-"))
        f = np.round(np.arange(low, high + 1e-9, 0.1), 6)
        model = np.abs(frequency_responses(linearize(build_model(fitted)), f, [Output.HEAD_VERTICAL])[0])
        relative = model / np.abs(iso5982_sth(f)) - 1
        assert entry["rms_relative_error"] == pytest.approx(np.sqrt(np.mean(relative ** 2)), rel=1e-6)
        assert entry["largest_relative_error"] == pytest.approx(relative[np.argmax(np.abs(relative))], rel=1e-6)
    assert abs(results["sth_error_per_band"]["0.5-6.3 Hz"]["largest_relative_error"]) < 0.10


def test_frf_draws_the_iso5982_curve_beside_the_occupant(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.analysis.iso5982 import iso5982_sth

    code, text, err = _run(capsys, "frf", "--occupant", "iso5982_mean", "--outputs", "head_vertical", "--reference",
                           "iso5982", "--out", str(tmp_path / "f"), "--json")
    assert code == 0, err
    results = json.loads(text)["results"]
    reference = results["reference_sth"]
    f = np.array(reference["frequencies_hz"])
    assert f[0] == 0.5 and f[-1] == 20.0
    assert reference["gain"] == pytest.approx(np.abs(iso5982_sth(f)).tolist(), rel=1e-12)
    assert set(reference["errors_per_band"]) == {"fixed backrest", "moving backrest"}
    assert (tmp_path / "f" / "sth.png").read_bytes()[:8] == PNG_MAGIC
    code, text, _ = _run(capsys, "frf", "--occupant", "iso5982_mean", "--out", str(tmp_path / "g"), "--no-plots")
    assert code == 0 and text.startswith("occupant 'iso5982_mean'")
    assert "reference_sth" not in json.loads((tmp_path / "g" / "frf.json").read_text())["results"]
