"""The daily exposure's reading of a process report.json: the sensor location's values, and errors naming the key.

The reports are whole ones made by ``ProcessReport`` (``write_process_report``, test/conftest.py), read
through the one reader of report.json; the broken ones are those with one value changed."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from seated_occupant.analysis.report_measurement import read_report_measurement
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.errors import ReportFormatError


def _report(write: Callable[..., Path], tmp_path: Path, **given: Any) -> Path:
    values: dict[str, Any] = {"sensor": "seat", "rms": {"x": 0.2, "z": 0.6}, "vdv": {"x": 1.5, "z": 4.0},
                              "measured_s": 300.0, "recording": "/data/drive_a", **given}
    return write(tmp_path / "report.json", **values)


def test_the_sensor_locations_values_and_dose(tmp_path: Path, write_process_report: Callable[..., Path]) -> None:
    read = read_report_measurement(_report(write_process_report, tmp_path, spinal_dose=12.5))
    assert read.location is MeasurementLocation.SEAT_SURFACE and read.recording == "/data/drive_a"
    assert read.weighted_rms == {Axis.X: 0.2, Axis.Z: 0.6} and read.vdv == {Axis.X: 1.5, Axis.Z: 4.0}
    assert read.measured_s == 300.0 and read.spinal_dose == 12.5
    assert read_report_measurement(_report(write_process_report, tmp_path)).spinal_dose is None


def _seat(document: dict[str, Any]) -> dict[str, Any]:
    location: dict[str, Any] = document["locations"]["seat"]
    return location


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: _seat(d)["axes"]["z"]["metrics"].pop("vdv"),
     "no locations.seat.axes.z.metrics.vdv.value in this process report.json"),
    (lambda d: d.update(sensor="head"), 'sensor is "head", expected one of floor, seat'),
    (lambda d: _seat(d).update(measured_s=-1.0), "locations.seat.measured_s is -1.0, expected a number >= 0"),
    (lambda d: _seat(d).update(spinal_dose={}), "locations.seat.spinal_dose.D_z is missing"),
    (lambda d: _seat(d).update(spinal_dose={"D_z": 12.5}) or _seat(d).update(measured_s="long"),
     "locations.seat.measured_s: 'long' (a str), expected a number"),
    (lambda d: d.pop("locations"), "locations is missing"),
    (lambda d: d.pop("sensor"), "sensor is missing"),
])
def test_errors_name_the_file_and_the_key(tmp_path: Path, write_process_report: Callable[..., Path],
                                          change: Any, message: str) -> None:
    path = _report(write_process_report, tmp_path)
    document = json.loads(path.read_text(encoding="utf-8"))
    change(document)
    path.write_text(json.dumps(document), encoding="utf-8")
    with pytest.raises(ReportFormatError) as caught:
        read_report_measurement(path)
    assert str(caught.value).startswith(f"{path}: ") and message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_file_that_is_no_report_is_named(tmp_path: Path) -> None:
    path = tmp_path / "report.json"
    for text, message in [("{", "not JSON"), ("[]", "expected an object")]:
        path.write_text(text, encoding="utf-8")
        with pytest.raises(ReportFormatError, match=f"^{path}: .*{message}"):
            read_report_measurement(path)
    with pytest.raises(ReportFormatError, match=f"^{tmp_path / 'none.json'}: cannot read the report"):
        read_report_measurement(tmp_path / "none.json")
