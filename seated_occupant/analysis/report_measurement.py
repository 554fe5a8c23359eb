"""What the daily exposure needs from a ``process`` report.json: the sensor location's a_w, VDV, time and dose.

The one place that reads report.json for ``exposure`` (replace its body when report.json gets a typed
reader). It reads, at ``locations[<sensor>]`` (``sensor`` is ``floor`` or ``seat``): ``measured_s`` and
``axes.<x|y|z>.metrics.rms.value`` / ``.vdv.value``; and, where present, the ISO 2631-5 dose
``spinal_dose.D_z`` (a number, or ``{"value": number}``) of the same location. A missing key is an
error naming the file and the key's path.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.errors import RecordFormatError

__all__ = ["ReportMeasurement", "read_report_measurement"]

_SENSORS = {"floor": MeasurementLocation.SEAT_FLOOR, "seat": MeasurementLocation.SEAT_SURFACE}


@dataclass(frozen=True)
class ReportMeasurement:
    """The sensor location's ISO 2631-1 values of one processed recording (a_w m/s^2, VDV m/s^1.75, s)."""

    file: Path
    recording: str  # the bag the report is of
    location: MeasurementLocation
    weighted_rms: dict[Axis, float]
    vdv: dict[Axis, float]
    measured_s: float
    spinal_dose: float | None  # D_z, m/s^2, where the report has one


def _at(document: Any, file: Path, *path: str) -> Any:  # Any: a parsed JSON document
    node = document
    for depth, part in enumerate(path):
        if not isinstance(node, dict) or part not in node:
            raise RecordFormatError(f"{file}: no {'.'.join(path[:depth + 1])} in this process report.json")
        node = node[part]
    return node


def _number(document: Any, file: Path, *path: str) -> float:  # Any: a parsed JSON document
    value = _at(document, file, *path)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise RecordFormatError(f"{file}: {'.'.join(path)} is {json.dumps(value)}, expected a number >= 0")
    return float(value)


def read_report_measurement(path: str | Path) -> ReportMeasurement:
    """The measurement of the report.json at ``path``; RecordFormatError naming the file and the key."""
    file = Path(path)
    try:
        document = json.loads(file.read_text(encoding="utf-8"))
    except OSError as error:
        raise RecordFormatError(f"{file}: cannot read the report ({error.strerror or error})") from None
    except ValueError as error:
        raise RecordFormatError(f"{file}: not a JSON report ({error})") from None
    sensor = _at(document, file, "sensor")
    if sensor not in _SENSORS:
        raise RecordFormatError(f"{file}: sensor is {json.dumps(sensor)}, expected one of {', '.join(_SENSORS)}")
    entry = _at(document, file, "locations", sensor)
    axes = _at(document, file, "locations", sensor, "axes")
    if not isinstance(axes, dict) or not axes:
        raise RecordFormatError(f"{file}: locations.{sensor}.axes holds no axis")
    rms, vdv = {}, {}
    for name in axes:
        try:
            axis = Axis(name)
        except ValueError:
            raise RecordFormatError(f"{file}: locations.{sensor}.axes.{name} is not an axis x, y or z") from None
        base = ("locations", sensor, "axes", name, "metrics")
        rms[axis] = _number(document, file, *base, "rms", "value")
        vdv[axis] = _number(document, file, *base, "vdv", "value")
    dose = None
    if isinstance(entry, dict) and "spinal_dose" in entry:
        value = _at(document, file, "locations", sensor, "spinal_dose", "D_z")
        dose = _number(document, file, "locations", sensor, "spinal_dose", "D_z", *(
            ("value",) if isinstance(value, dict) else ()))
    return ReportMeasurement(file=file, recording=str(document.get("file", "")), location=_SENSORS[sensor],
                             weighted_rms=rms, vdv=vdv,
                             measured_s=_number(document, file, "locations", sensor, "measured_s"), spinal_dose=dose)
