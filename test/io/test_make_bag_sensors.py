"""make_bag --sensors: the seat, backrest, feet and head topics beside the floor, against the documented transfers
and the occupant model's linear STH; their truth in the bag's custom data; process picks the floor and names them."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.cli import make_bag
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.synthetic.sensors import BACKREST_FORE_AFT_GAIN, BACKREST_VERTICAL, CUSHION

if TYPE_CHECKING:
    from pathlib import Path

G = 9.80665
DURATION_S = 20.0
SENSORS = ("seat", "backrest", "feet", "head")


def _read(bag: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    chunks = list(AccelerationReader(bag, topic))
    return np.concatenate([c.stamps_ns for c in chunks]), np.concatenate([c.values for c in chunks])


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sensors") / "five"
    assert make_bag.main([str(out), "--signal", "random", "--rms", "0.5", "--duration", f"{DURATION_S:g}",
                          "--sensors", ",".join(SENSORS), "--seed", "4", "--quiet"]) == 0
    return out


def _spectra(bag: Path, topic: str, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """FFT of the topic's vertical (gravity taken out) on the record's 1/T bins, scaled to the floor's grid."""
    _, values = _read(bag, topic)
    z = values[:, 2] - G * (topic != "ground_truth/floor_acceleration")
    return np.fft.rfftfreq(z.size, 1 / rate_hz), np.fft.rfft(z) / z.size


def test_each_topic_at_its_rate_with_the_count_expected(bag: Path) -> None:
    info = open_bag(bag)
    counts = {t.name: t.message_count for t in info.topics}
    rates = {"/imu": 1000.0, "/seat_imu": 1000.0, "/backrest_imu": 1000.0, "/feet_imu": 1000.0, "/head_imu": 200.0}
    truth = json.loads(info.custom_data["sensors"])
    for topic, rate in rates.items():
        assert counts[topic] == round(DURATION_S * rate), topic
        stamps, _ = _read(bag, topic)
        np.testing.assert_array_equal(np.unique(np.diff(stamps)), [round(1e9 / rate)])
        assert stamps[0] == info.start_ns
    assert truth["head"]["rate_hz"] == 200.0 and truth["seat"]["topic"] == "/seat_imu"
    cushion = truth["seat"]["transfer_from_floor_acceleration"]["z"]
    assert (cushion["natural_frequency_hz"], cushion["damping_ratio"]) == (CUSHION.natural_frequency_hz,
                                                                         CUSHION.damping_ratio)
    assert truth["head"]["transfer_from_floor_acceleration"]["occupant"]["name"]
    assert truth["feet"]["noise_std_mps2"] == pytest.approx(100e-6 * G * np.sqrt(500.0))


def test_seat_backrest_and_feet_against_the_documented_transfers(bag: Path) -> None:
    f, floor = _spectra(bag, "ground_truth/floor_acceleration", 1000.0)
    excited = (f >= 0.5) & (f <= 20.0)
    wk = analog_response(Weighting.WK, f)
    for topic, transfer in (("seat_imu", CUSHION.response(f)), ("backrest_imu", BACKREST_VERTICAL.response(f)),
                            ("feet_imu", np.ones(f.size))):
        _, sensor = _spectra(bag, topic, 1000.0)
        ratio = sensor[excited] / floor[excited]
        # Per bin, H within 0.03 and within 0.012 r.m.s. over the bins: the 100 ug/sqrt(Hz) noise (0.022 m/s^2 per
        # sample) over a bin of the 0.5 m/s^2 floor (390 bins) gives an expected r.m.s. error of 0.0087.
        error = np.abs(ratio - transfer[excited])
        assert np.max(error) < 0.03 and np.sqrt(np.mean(error**2)) < 0.012, topic
        # The Wk-weighted r.m.s. ratio (SEAT for the seat) against the transfer's, over the same bins: within 0.5 %.
        measured = np.sqrt(np.sum(np.abs(sensor * wk) ** 2) / np.sum(np.abs(floor * wk) ** 2))
        expected = np.sqrt(np.sum(np.abs(floor * wk * transfer) ** 2) / np.sum(np.abs(floor * wk) ** 2))
        assert measured == pytest.approx(expected, rel=0.005), topic
    _, backrest = _read(bag, "backrest_imu")
    np.testing.assert_allclose(np.std(backrest[:, 0]), BACKREST_FORE_AFT_GAIN * np.std(backrest[:, 2]), rtol=0.01)


def test_head_against_the_occupant_models_linear_sth(bag: Path) -> None:
    from seated_occupant.io.occupant_file import load_model
    from seated_occupant.occupant.linear import frequency_response, linearize

    f, floor = _spectra(bag, "ground_truth/floor_acceleration", 1000.0)
    fh, head = _spectra(bag, "head_imu", 200.0)
    f = f[: fh.size]
    band = (fh >= 1.0) & (fh <= 20.0)
    sth = frequency_response(linearize(load_model()), fh[band])
    ratio = head[band] / floor[: fh.size][band]
    # Per 1 Hz band, the r.m.s. gain over the model's |STH| (the start from rest and the nonlinearity scatter bins).
    edges = np.arange(1.0, 21.0, 1.0)
    for low in edges[:-1]:
        sel = (fh[band] >= low) & (fh[band] < low + 1)
        gain = np.sqrt(np.sum(np.abs(ratio[sel] * floor[: fh.size][band][sel]) ** 2)
                       / np.sum(np.abs(floor[: fh.size][band][sel]) ** 2))
        model = np.sqrt(np.sum(np.abs(sth[sel] * floor[: fh.size][band][sel]) ** 2)
                        / np.sum(np.abs(floor[: fh.size][band][sel]) ** 2))
        assert gain == pytest.approx(model, rel=0.05), low


def test_same_seed_same_messages(bag: Path, tmp_path: Path) -> None:
    argv = ["--signal", "random", "--rms", "0.5", "--duration", f"{DURATION_S:g}", "--sensors", ",".join(SENSORS),
            "--quiet"]
    assert make_bag.main([str(tmp_path / "again"), *argv, "--seed", "4"]) == 0
    assert make_bag.main([str(tmp_path / "other"), *argv, "--seed", "5"]) == 0
    messages = [(m.topic, m.log_time_ns, m.data) for m in iter_messages(bag)]
    assert messages == [(m.topic, m.log_time_ns, m.data) for m in iter_messages(tmp_path / "again")]
    last = {m.topic: m.data for m in iter_messages(bag)}
    other = {m.topic: m.data for m in iter_messages(tmp_path / "other")}
    assert all(other[t] != last[t] for t in ("/seat_imu", "/backrest_imu", "/feet_imu", "/head_imu"))


@pytest.mark.parametrize(("argv", "message"), [
    (["--sensors", "seat,knee"], "--sensors 'seat,knee': unknown sensor 'knee'; known: seat, backrest, feet, head"),
    (["--sensors", "seat,seat"], "--sensors 'seat,seat': a sensor named twice"),
    (["--sensor-rate", "head=200"], "--sensor-rate 'head=200': sensor head is not in --sensors"),
    (["--sensors", "head", "--sensor-rate", "head=50"], "--sensor-rate head=50: 50 Hz, expected 100 to 2000 Hz"),
    (["--sensors", "head", "--sensor-rate", "hand=200"], "--sensor-rate 'hand=200': expected NAME=HZ"),
    (["--sensors", "seat", "--topic", "seat_imu"], "--topic seat_imu: the seat sensor of --sensors has that topic"),
    (["--sensors", "head", "--sensor-rate", "head=300", "--duration", "1.005"],
     "--sensors head at 300 Hz: the 1.005 s record is 301.5 of its samples, expected a whole number"),
])
def test_bad_sensor_options_exit_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 argv: list[str], message: str) -> None:
    out = tmp_path / "bad"
    assert make_bag.main([str(out), "--signal", "random", "--duration", "1", *argv, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()


def test_process_and_comfort_read_every_standard_sensor_topic_without_options(bag: Path, tmp_path: Path,
                                                                           capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import comfort, process

    read = "/imu (the floor), /seat_imu (seat), /backrest_imu (backrest), /feet_imu (feet), /head_imu (head)"
    assert process.main([str(bag), "--out", str(tmp_path / "out"), "--no-plots"]) == 0
    err = capsys.readouterr().err
    assert f"read {read}" in err and "not processed" not in err
    report = json.loads(next((tmp_path / "out").rglob("report.json")).read_text())
    assert report["topic"] == "/imu" and "sensors_not_used" not in report
    assert {name: entry["topic"] for name, entry in report["sensors"].items()} == {
        s: f"/{s}_imu" for s in SENSORS}
    for name, entry in report["sensors"].items():
        rate = 200.0 if name == "head" else 1000.0
        assert entry["input"]["used"] == entry["messages"] == round(DURATION_S * rate) and entry["grid_rate_hz"] == rate
    written = report["messages_written"]
    assert all(written[f"/{s}_imu"] == report["sensors"][s]["messages"] for s in SENSORS)  # copied to the bag
    assert comfort.main([str(bag), "--json"]) == 0
    captured = capsys.readouterr()
    assert sorted(json.loads(captured.out)["sensors"]) == sorted(SENSORS)
    assert f"comfort: {bag}: read {read}" in captured.err
    # A floor of another topic reads no standard sensor unless named; the rest are listed, never silently.
    assert comfort.main([str(bag), "--topic", "/head_imu", "--json"]) == 0
    err = capsys.readouterr().err
    assert "read /head_imu; sensors present but not processed: /imu, /seat_imu, /backrest_imu, /feet_imu" in err
    assert comfort.main([str(bag), "--topic", "/head_imu", "--sensor", "seat=/imu", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["sensors"]["seat"]["topic"] == "/imu"
    assert "read /head_imu, /imu (seat); sensors present but not processed: /seat_imu" in captured.err


def test_unrecognised_topics_stay_refused(bag: Path, tmp_path: Path) -> None:
    from seated_occupant.errors import BagError
    from seated_occupant.offline.bag_process import choose_topic

    out = tmp_path / "two"
    assert make_bag.main([str(out), "--signal", "random", "--duration", "2", "--topic", "floor_imu",
                          "--sensors", "seat", "--quiet"]) == 0
    with pytest.raises(BagError, match="more than one acceleration topic.*topics present: .*/floor_imu"):
        choose_topic(out, None)
    assert choose_topic(out, "/seat_imu") == ("/seat_imu", "sensor_msgs/msg/Imu")


def test_sensors_beyond_what_make_bag_holds_are_refused() -> None:
    import argparse

    from seated_occupant.cli._make_bag_sensors import check_whole_samples, sensor_specs
    from seated_occupant.errors import ParameterError
    from seated_occupant.synthetic.signals import MAX_SAMPLES

    specs = sensor_specs(SENSORS, {})
    n = 3_600_000  # 1 h at 1 kHz: the floor alone is within the limit, with four sensors 15.1 million samples
    assert n < MAX_SAMPLES
    with pytest.raises(ParameterError, match=r"--sensors seat,backrest,feet,head: 1\.512e\+07 samples with the floor's "
                                             "3600000, more than the"):
        check_whole_samples(argparse.Namespace(rate=1000.0), n, specs)


def test_a_road_bag_with_sensors_at_other_rates(tmp_path: Path) -> None:
    out = tmp_path / "road"
    assert make_bag.main([str(out), "--signal", "road", "--class", "C", "--duration", "4", "--sensors", "feet,head",
                          "--sensor-rate", "head=250", "--sensor-rate", "feet=1000", "--no-gravity", "--quiet"]) == 0
    info = open_bag(out)
    counts = {t.name: t.message_count for t in info.topics}
    assert (counts["/feet_imu"], counts["/head_imu"]) == (4000, 1000) and "/seat_imu" not in counts
    truth = json.loads(info.custom_data["sensors"])
    assert sorted(truth) == ["feet", "head"] and truth["feet"]["periodic_floor"] is False
    _, floor = _read(out, "ground_truth/floor_acceleration")
    _, feet = _read(out, "feet_imu")
    # A road is not periodic: the feet (H = 1) are the floor plus their own noise alone, ends included.
    assert np.std(feet[:, 2] - floor[:, 2]) == pytest.approx(truth["feet"]["noise_std_mps2"], rel=0.05)
    _, head = _read(out, "head_imu")
    assert np.all(np.isfinite(head)) and np.std(head[:, 2]) > 0.1 * np.std(floor[:, 2])


def test_the_sensor_names_of_the_options_are_the_library_s() -> None:
    """``--sensors`` spells its names out (so --help loads no numerics): they are SyntheticSensor's, in order."""
    from seated_occupant.cli._make_bag_sensors import SENSOR_NAMES
    from seated_occupant.synthetic.sensors import SyntheticSensor

    assert tuple(s.name.lower() for s in SyntheticSensor) == SENSOR_NAMES
