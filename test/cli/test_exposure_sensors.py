"""exposure on a bag with several sensors (make_bag --sensors): it reads the seat surface where the bag has one
(health is assessed there, ISO 2631-1 clause 7), else the floor, and says which sensor it read."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.cli import make_bag
from seated_occupant.comfort.assessment import MeasurementLocation, assess_record
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.resample import resample_uniform
from seated_occupant.io.accel_reader import AccelerationReader

BIN = Path(sys.executable).parent


def _bag(folder: Path, name: str, sensors: str) -> Path:
    out = folder / name
    assert make_bag.main([str(out), "--signal", "random", "--duration", "8", "--sensors", sensors, "--seed", "2",
                          "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("exposure_sensors")
    return _bag(folder, "seat_head", "seat,head"), _bag(folder, "head_only", "head")


def _z_rms(bag: Path, topic: str, location: MeasurementLocation) -> float:
    """The Wk a_w of the topic's z, as the exposure command measures a bag (the same samples, independently)."""
    chunks = list(AccelerationReader(bag, topic))
    stamps = np.concatenate([c.stamps_ns for c in chunks])
    uniform = resample_uniform((stamps - stamps[0]) * 1e-9, np.concatenate([c.values for c in chunks]))
    axes = {axis: np.ascontiguousarray(uniform.values[:, i]) for i, axis in enumerate(Axis)}
    return assess_record(axes, uniform.rate_hz, location=location).axes[Axis.Z].rms


def _exposure(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(BIN / "exposure"), *map(str, args)], capture_output=True, text=True, timeout=300)


def test_the_seat_surface_is_read_and_labelled(bags: tuple[Path, Path], tmp_path: Path) -> None:
    seat_head, _ = bags
    done = _exposure(f"{seat_head}:2h", "--out", tmp_path / "day")
    assert done.returncode == 0, done.stderr
    assert "read /seat_imu, the seat surface, of the sensors /imu, /seat_imu, /head_imu" in done.stdout
    document = json.loads((tmp_path / "day" / "exposure.json").read_text())
    assert document["location"] == "seat surface" and not document["seat_floor_only"]
    operation = document["operations"][0]
    assert operation["location"] == "seat surface"
    assert document["provenance"]["inputs"][0]["topic"] == "/seat_imu"
    assert any("ISO 2631-1 clause 7" in note for note in document["notes"])
    seat = _z_rms(seat_head, "/seat_imu", MeasurementLocation.SEAT_SURFACE)
    assert operation["a_w"]["z"] == pytest.approx(seat, rel=1e-9)
    # The cushion (4 Hz, damping 0.25) takes the floor's a_w down: the floor was not read.
    assert operation["a_w"]["z"] < 0.95 * _z_rms(seat_head, "/imu", MeasurementLocation.SEAT_FLOOR)


def test_the_floor_is_read_where_asked_or_where_there_is_no_seat_sensor(bags: tuple[Path, Path], tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli.exposure import main

    seat_head, head_only = bags
    for bag, extra, note in ((seat_head, ["--location", "seat-floor"], "(as the location asked for)"),
                             (head_only, [], "; no seat-surface sensor")):
        out = tmp_path / bag.name
        assert main([f"{bag}:1h", "--out", str(out), *extra]) == 0
        document = json.loads((out / "exposure.json").read_text())
        assert document["location"] == "seat floor" and document["seat_floor_only"]
        assert document["provenance"]["inputs"][0]["topic"] == "/imu"
        assert document["notes"][0].startswith(f"{bag.name}: read /imu, the seat floor, of the sensors /imu")
        assert document["notes"][0].endswith(note) and "Seat-floor data only" in document["notes"][1]
        assert document["operations"][0]["a_w"]["z"] == pytest.approx(
            _z_rms(bag, "/imu", MeasurementLocation.SEAT_FLOOR), rel=1e-9)
    capsys.readouterr()
    # The seat surface asked for where the bag has no seat sensor: one line, exit 2, naming the topic.
    assert main([f"{head_only}:1h", "--out", str(tmp_path / "refused"), "--location", "seat-surface"]) == 2
    error = capsys.readouterr().err
    assert len(error.strip().splitlines()) == 1 and "has no /seat_imu (sensors: /imu, /head_imu)" in error
