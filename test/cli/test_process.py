"""``process`` and ``comfort`` on bags, without ROS: output bag topics, types and stamps as the node's, the
report against independent references (ISO weighting of a sine, the linear model's STH), provenance,
--force rules, bad input named, damaged bags, bad samples counted, signals, --jobs; and no rclpy import.
"""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

BIN = Path(sys.executable).parent
T0 = 1_767_225_600_000_000_000


def _run(*args: object, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout)


def _make(path: Path, *args: str) -> Path:
    made = _run(BIN / "make_bag", path, *args, "--quiet")
    assert made.returncode == 0, made.stderr
    return path


@pytest.fixture(scope="module")
def sine_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _make(tmp_path_factory.mktemp("bags") / "sine", "--signal", "sine", "--frequency", "4",
                 "--amplitude-mps2", "1.0", "--duration", "20")


@pytest.fixture(scope="module")
def processed(sine_bag: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("out")
    done = _run(BIN / "process", sine_bag, "--out", out, "--namespace", "car1")
    assert done.returncode == 0, done.stderr
    return out


def _read(bag: Path) -> dict[str, list]:
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for c, t, raw in reader.messages():
            out.setdefault(c.topic, []).append((c.msgtype, t, reader.deserialize(raw, c.msgtype)))
    return out


def test_output_bag_has_the_nodes_topics_types_and_stamps(sine_bag: Path, processed: Path) -> None:
    from seated_occupant.live.topics import DIAGNOSTICS, output_topics

    outputs = _read(processed / "sine" / "outputs")
    expected = {f"/car1/{t.name}": t.ros_type for t in output_topics() if t is not DIAGNOSTICS}
    assert {name: msgs[0][0] for name, msgs in outputs.items() if name != "/imu"} == {
        k: v for k, v in expected.items() if k in outputs}
    for name in ("occupant/joint_states", "occupant/head/accel", "comfort/floor/rms", "comfort/head/vdv"):
        assert f"/car1/{name}" in outputs
    imu_stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, _, m in outputs["/imu"]]
    assert len(imu_stamps) == 20000
    head = outputs["/car1/occupant/head/accel"]
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, _, m in head] == imu_stamps
    assert all(t == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, t, m in head[:50])


def test_report_agrees_with_iso_weighting_and_the_linear_model(processed: Path) -> None:
    from seated_occupant.comfort.weighting import Weighting, analog_response
    from seated_occupant.io.occupant_file import load_model
    from seated_occupant.occupant.linear import frequency_response, linearize
    from seated_occupant.occupant.parameters import default_occupant_file

    report = json.loads((processed / "sine" / "report.json").read_text())
    expected_floor = abs(analog_response(Weighting.WK, np.array([4.0]))[0]) / np.sqrt(2)
    floor_z = report["locations"]["floor"]["axes"]["z"]["metrics"]["rms"]["value"]
    assert floor_z == pytest.approx(expected_floor, rel=0.01)
    sth = abs(frequency_response(linearize(load_model()), np.array([4.0]))[0])
    head_z = report["locations"]["head"]["axes"]["z"]["metrics"]["rms"]["value"]
    assert head_z == pytest.approx(expected_floor * sth, rel=0.03)  # after the start transient, the linear gain
    assert report["input"]["used"] == 20000 and report["input"]["dropped_backwards"] == 0
    assert report["accounting"] == {"dropped_samples": 0, "invalid_samples": 0, "gaps_bridged": 0,
                                    "model_restarts": 0, "resets": 0,
                                    "interruptions": {"total": 0, "listed_max": 1000, "listed": []}}
    # the comfort command's health assessment at the floor (ISO 2631-1 k = 1.4, 1.4, 1; 8 h; EU 2002/44/EC)
    floor = report["locations"]["floor"]
    rms = {a: floor["axes"][a]["metrics"]["rms"]["value"] for a in "xyz"}
    health = floor["health"]
    assert health["a8"]["value"] == pytest.approx(max(1.4 * rms["x"], 1.4 * rms["y"], rms["z"]), rel=1e-12)
    assert health["a8_eu_2002_44"] == ("below the exposure action value" if health["a8"]["value"] < 0.5 else
                                       "at or above the exposure action value, below the limit value")
    vdv = max(k * floor["axes"][a]["metrics"]["vdv"]["value"] for a, k in zip("xyz", (1.4, 1.4, 1.0), strict=True))
    assert health["daily_vdv"]["value"] == pytest.approx(vdv * (8 * 3600 / floor["measured_s"]) ** 0.25, rel=1e-9)
    assert floor["total_value"]["value"] == pytest.approx(np.sqrt(sum(v * v for v in rms.values())), rel=1e-12)
    assert floor["comfort"]["reactions"] and floor["motion_sickness"]["msdv"]["value"] > 0
    for occupant in ("head", "trunk"):  # the comfort command's verdict rules: none on the occupant
        entry = report["locations"][occupant]
        assert sorted(entry["axes"]) == ["x", "z"]
        assert "health" not in entry and "comfort" not in entry and "total_value" not in entry
        assert entry["weighted_rss"]["iso_total_value"] is False
    provenance = report["provenance"]
    assert provenance["version"] and provenance["options"]["namespace"] == "car1"
    assert provenance["occupant"]["sha256"] == hashlib.sha256(Path(default_occupant_file()).read_bytes()).hexdigest()
    assert provenance["input_file"].endswith("sine")
    for png in ("time_history.png", "running_rms.png", "sth.png", "weighted_spectra.png"):
        assert (processed / "sine" / png).stat().st_size > 10_000
    assert "sine" in (processed / "summary.txt").read_text()
    assert "seated_occupant.version" in (processed / "sine" / "outputs" / "metadata.yaml").read_text()


def test_whole_record_sth_is_the_comfort_estimate_of_the_recorded_signals(processed: Path) -> None:
    """The report's whole-record STH is the comfort module's H1 (and its peak rule) over the whole recorded
    floor z and published head vertical acceleration, and near the linear model's gain at the sine's 4 Hz (a
    sine's leakage bins share its H1)."""
    from seated_occupant.comfort.transmissibility import TransmissibilitySettings, estimate_transmissibility
    from seated_occupant.io.occupant_file import load_model
    from seated_occupant.occupant.linear import frequency_response, linearize

    report = json.loads((processed / "sine" / "report.json").read_text())
    outputs = _read(processed / "sine" / "outputs")
    floor = np.array([m.linear_acceleration.z for _, _, m in outputs["/imu"]])
    head = np.array([m.accel.linear.z for _, _, m in outputs["/car1/occupant/head/accel"]])
    settings = TransmissibilitySettings(resolution_hz=0.25, band_hz=(0.5, 20.0), coherence_threshold=0.8)
    estimate = estimate_transmissibility(floor, head, report["grid_rate_hz"], settings=settings)
    peak = estimate.peak()
    whole = report["sth_peak_whole_record"]
    assert peak is not None and whole["segments"] == estimate.n_averages == 9  # (20000 - 4000) // 2000 + 1
    assert whole["frequency_hz"] == peak.frequency_hz and abs(peak.frequency_hz - 4.0) <= 0.25  # a leakage bin
    assert whole["gain"] == pytest.approx(peak.gain, rel=1e-9)
    assert whole["coherence"] == pytest.approx(peak.coherence, rel=1e-9)
    assert whole["gain"] == pytest.approx(abs(frequency_response(linearize(load_model()), np.array([4.0]))[0]),
                                          rel=0.03)


def test_outputs_are_never_overwritten_without_force(sine_bag: Path, processed: Path, tmp_path: Path) -> None:
    before = (processed / "sine" / "report.json").read_bytes()
    again = _run(BIN / "process", sine_bag, "--out", processed, "--no-plots")
    assert again.returncode == 2 and "earlier output (made by process); give --force" in again.stderr
    assert (processed / "sine" / "report.json").read_bytes() == before
    foreign = tmp_path / "sine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    refused = _run(BIN / "process", sine_bag, "--out", tmp_path, "--no-plots")
    assert refused.returncode == 2 and "did not make" in refused.stderr and "--force" in refused.stderr
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]
    forced = _run(BIN / "process", sine_bag, "--out", tmp_path, "--force", "--no-plots")
    assert forced.returncode == 0, forced.stderr
    assert (foreign / "notes.txt").read_text() == "mine" and (foreign / "report.json").is_file()


def test_bad_input_is_named(sine_bag: Path, tmp_path: Path) -> None:
    missing = _run(BIN / "process", sine_bag, "--out", tmp_path, "--topic", "/nope")
    assert missing.returncode == 2 and "'/nope'" in missing.stderr
    assert "/imu (sensor_msgs/msg/Imu, 20000 messages)" in missing.stderr
    wrong = _run(BIN / "process", sine_bag, "--out", tmp_path, "--topic", "/ground_truth/floor_displacement")
    assert wrong.returncode == 2 and "geometry_msgs/msg/Vector3Stamped" in wrong.stderr
    assert "not read as acceleration" in wrong.stderr
    param = _run(BIN / "process", sine_bag, "--out", tmp_path, "--param", "sth_window_s=-3")
    assert param.returncode == 2 and "sth_window_s" in param.stderr


def test_truncated_bag_is_named_and_salvaged_on_request(sine_bag: Path, tmp_path: Path) -> None:
    import shutil

    broken = tmp_path / "broken"
    shutil.copytree(sine_bag, broken)
    mcap = next(broken.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: int(mcap.stat().st_size * 0.6)])
    failed = _run(BIN / "process", broken, "--out", tmp_path / "a", "--no-plots")
    assert failed.returncode == 2 and str(mcap.name) in failed.stderr and "--salvage" in failed.stderr
    assert not (tmp_path / "a" / "broken").exists()
    salvaged = _run(BIN / "process", broken, "--out", tmp_path / "b", "--no-plots", "--salvage")
    assert salvaged.returncode == 0, salvaged.stderr
    report = json.loads((tmp_path / "b" / "broken" / "report.json").read_text())
    assert report["damage"] and 0 < report["samples"] < 20000
    # Duration and count are what was read (1 kHz); what metadata.yaml claims stands beside them, labelled.
    assert report["duration_s"] == pytest.approx((report["samples"] - 1) / 1000.0)
    assert report["bag_claims"]["source"] == "metadata.yaml" and report["bag_claims"]["messages"] == 20000
    assert report["bag_claims"]["duration_s"] == pytest.approx(19.999)
    summary = (tmp_path / "b" / "summary.txt").read_text().splitlines()
    assert f"{report['duration_s']:.1f}" in summary[1] and " 20.0 " not in summary[1]
    assert summary[2].strip().startswith(f"broken: read {report['samples']} samples") and "metadata.yaml lists" \
        in summary[2]


def _stamped_imu_bag(bag: Path, stamps: np.ndarray, z: np.ndarray) -> Path:
    """An IMU topic logged every 1 ms from T0, with the header ``stamps`` given (as a bad clock would stamp)."""
    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    log_times = T0 + np.arange(stamps.size, dtype=np.int64) * 1_000_000
    with BagWriter(bag) as writer:
        writer.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu"))
        writer.write_columns("/imu", log_times, {"header.stamp": stamps, "linear_acceleration.z": z,
                                                 "orientation.w": 1.0}, strings={"header.frame_id": "imu"})
    return bag


def test_bad_samples_are_counted_as_the_node_counts_them(tmp_path: Path) -> None:
    n = 12000
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    stamps[5000] = stamps[4990]  # backwards
    stamps[6001] = stamps[6000]  # duplicate
    stamps[8000:] += 2_000_000_000  # a 2 s gap: restart
    z = 9.80665 + np.sin(2 * np.pi * 3.0 * np.arange(n) / 1000.0)
    z[7000] = np.nan
    bag = _stamped_imu_bag(tmp_path / "bad", stamps, z)
    done = _run(BIN / "process", bag, "--out", tmp_path / "out", "--no-plots")
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "out" / "bad" / "report.json").read_text())
    counts = report["input"]
    # 14 s of stamps hold 6 Welch segments of 4 s: too few for a whole-record STH, and the report says why.
    assert "sth_peak_whole_record" not in report
    assert "fewer than 8 Welch segments of 4 s" in report["sth_whole_record_missing"]
    assert counts["dropped_backwards"] == 1 and counts["dropped_duplicate"] == 1
    assert counts["dropped_non_finite"] == 1 and counts["gap_restarts"] == 1
    restart = report["accounting"]["interruptions"]["listed"][-1]  # where: the first sample after the 2 s gap
    assert restart["kind"] == "gap_restart" and restart["stamp_ns"] == int(stamps[8000])
    assert restart["length_s"] == pytest.approx(2.001) and restart["t_s"] == pytest.approx(8.0 + 2.0, abs=1e-6)
    assert counts["used"] == n - 3


def test_stamps_that_go_back_restart_and_the_output_bag_is_written(tmp_path: Path) -> None:
    """A clock reset (stamps 5 s back) restarts the pipeline; the outputs stamped before and after it are
    written, each topic in log-time order, none lost."""
    from mcap.reader import make_reader

    n = 12000
    stamps = T0 + np.arange(n, dtype=np.int64) * 1_000_000
    stamps[6000:] -= 5_000_000_000
    z = 9.80665 + np.sin(2 * np.pi * 3.0 * np.arange(n) / 1000.0)
    bag = _stamped_imu_bag(tmp_path / "reset", stamps, z)
    done = _run(BIN / "process", bag, "--out", tmp_path / "out", "--no-plots")
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "out" / "reset" / "report.json").read_text())
    assert report["input"]["backward_restarts"] == 1 and report["input"]["used"] == n
    restart = report["accounting"]["interruptions"]["listed"][0]
    assert restart["kind"] == "backward_restart" and restart["stamp_ns"] == int(stamps[6000])
    by_topic: dict[str, list[int]] = {}
    (mcap_file,) = (tmp_path / "out" / "reset" / "outputs").glob("*.mcap")
    with mcap_file.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            by_topic.setdefault(channel.topic, []).append(message.log_time)
    assert len(by_topic["/imu"]) == n
    assert report["messages_written"] == {k: len(v) for k, v in by_topic.items()}
    joint = np.asarray(by_topic["/occupant/joint_states"])
    assert joint.min() < int(stamps[6000]) < int(stamps[5999]) <= joint.max()  # both sides of the reset


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_leaves_no_partial_output_and_exits_130(sig: signal.Signals, tmp_path: Path) -> None:
    bag = _make(tmp_path / "long", "--signal", "random", "--duration", "900")  # processing takes ~10 s
    out = tmp_path / "out"
    proc = subprocess.Popen([str(BIN / "process"), str(bag), "--out", str(out), "--no-plots"],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(out.glob(".long.partial-*/outputs*")) \
            and not list(out.glob(".long.partial-*/.outputs*")):
        time.sleep(0.2)
    time.sleep(2.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "left no output" in err
    assert not out.exists(), list(out.iterdir())  # no --out folder where there was none


def test_jobs_process_bags_in_parallel_with_a_summary(sine_bag: Path, tmp_path: Path) -> None:
    import shutil

    other = tmp_path / "second"
    shutil.copytree(sine_bag, other)
    done = _run(BIN / "process", sine_bag, other, "--out", tmp_path / "out", "--jobs", "2", "--no-plots")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert sorted(Path(b["file"]).name for b in summary["bags"]) == ["second", "sine"]
    assert len((tmp_path / "out" / "summary.txt").read_text().splitlines()) == 3


def test_comfort_on_a_bag_uses_the_pipeline(sine_bag: Path) -> None:
    from seated_occupant.comfort.weighting import Weighting, analog_response

    done = _run(BIN / "comfort", sine_bag, "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    expected = abs(analog_response(Weighting.WK, np.array([4.0]))[0]) / np.sqrt(2)
    assert report["locations"]["floor"]["axes"]["z"]["metrics"]["rms"]["value"] == pytest.approx(expected, rel=0.01)
    assert report["input"]["used"] == 20000 and "as the occupant node" in report["input_handling"]
    table = _run(BIN / "comfort", sine_bag, "--axes", "z")
    assert table.returncode == 0 and "same pipeline" in table.stdout and "head" in table.stdout
    missing = _run(BIN / "comfort", sine_bag, "--topic", "/nope")
    assert missing.returncode == 2 and "/imu (sensor_msgs/msg/Imu, 20000 messages)" in missing.stderr


def test_bag_tools_import_no_rclpy(sine_bag: Path, tmp_path: Path) -> None:
    code = ("import sys\nfrom seated_occupant.cli import process, comfort, bag_info\n"
            f"assert process.main([{str(sine_bag)!r}, '--out', {str(tmp_path)!r}, '--no-plots']) == 0\n"
            f"assert comfort.main([{str(sine_bag)!r}]) == 0\n"
            f"assert bag_info.main([{str(sine_bag)!r}]) == 0\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py'))\n"
            "print('ROS:', ','.join(bad))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "ROS:"


def test_process_recording_is_the_library_call_of_process(sine_bag: Path, processed: Path, tmp_path: Path) -> None:
    from seated_occupant.analysis.bag_process import process_recording
    from seated_occupant.errors import OutputExistsError

    before = sorted(p.name for p in sine_bag.parent.iterdir())
    only = process_recording(sine_bag, namespace="car1")  # no out_dir: the report only, nothing written
    assert only["output_bag"] is None and "plots" not in only and only["provenance"]["tool"] == "process"
    assert sorted(p.name for p in sine_bag.parent.iterdir()) == before
    command = json.loads((processed / "sine" / "report.json").read_text())
    assert only["locations"] == command["locations"] and only["accounting"] == command["accounting"]
    folder = tmp_path / "sine"
    process_recording(sine_bag, out_dir=folder, write_bag=False, plots=False)
    assert sorted(p.name for p in folder.iterdir()) == [".seated_occupant_output", "report.json"]  # no bag, plots
    with pytest.raises(OutputExistsError, match="--force"):
        process_recording(sine_bag, out_dir=folder)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sine"]  # no staging folder left behind
