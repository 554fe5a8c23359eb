"""The daily exposure's reading of a process report.json: the sensor location's values, and errors naming the key."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import pytest

from seated_occupant.analysis.report_measurement import read_report_measurement
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.errors import RecordFormatError

if TYPE_CHECKING:
    from pathlib import Path


def _document(**location: Any) -> dict[str, Any]:
    entry = {"measured_s": 300.0, "axes": {
        "x": {"metrics": {"rms": {"value": 0.2}, "vdv": {"value": 1.5}}},
        "z": {"metrics": {"rms": {"value": 0.6}, "vdv": {"value": 4.0}}}}, **location}
    return {"file": "/data/drive_a", "sensor": "seat", "locations": {"seat": entry, "head": {"measured_s": 1.0}}}


def _write(tmp_path: Path, document: Any) -> Path:
    path = tmp_path / "report.json"
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


@pytest.mark.parametrize("dose", [12.5, {"value": 12.5, "unit": "m/s^2"}])
def test_the_sensor_locations_values_and_dose(tmp_path: Path, dose: Any) -> None:
    read = read_report_measurement(_write(tmp_path, _document(spinal_dose={"D_z": dose})))
    assert read.location is MeasurementLocation.SEAT_SURFACE and read.recording == "/data/drive_a"
    assert read.weighted_rms == {Axis.X: 0.2, Axis.Z: 0.6} and read.vdv == {Axis.X: 1.5, Axis.Z: 4.0}
    assert read.measured_s == 300.0 and read.spinal_dose == 12.5
    assert read_report_measurement(_write(tmp_path, _document())).spinal_dose is None


def test_errors_name_the_file_and_the_key(tmp_path: Path) -> None:
    document = _document()
    del document["locations"]["seat"]["axes"]["z"]["metrics"]["vdv"]
    path = _write(tmp_path, document)
    with pytest.raises(RecordFormatError, match=f"^{path}: no locations.seat.axes.z.metrics.vdv in this process"):
        read_report_measurement(path)
    for broken, message in [({**_document(), "sensor": "head"}, 'sensor is "head", expected one of floor, seat'),
                            (_document(measured_s=-1.0), "locations.seat.measured_s is -1.0, expected a number >= 0"),
                            (_document(spinal_dose={}), "no locations.seat.spinal_dose.D_z"),
                            ([], "no sensor"), ("{", "not a JSON report")]:
        path.write_text(broken if isinstance(broken, str) else json.dumps(broken), encoding="utf-8")
        with pytest.raises(RecordFormatError, match="report.json") as caught:
            read_report_measurement(path)
        assert message in str(caught.value)
