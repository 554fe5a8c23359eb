"""What the daily exposure needs from a ``process`` report.json: the sensor location's a_w, VDV, time and dose.

The report is read by the one reader of report.json (:meth:`~seated_occupant.offline.report.ProcessReport.read`,
which checks every value's type and names the file and the key's path); this module takes from it, at
``locations[<sensor>]`` (``sensor`` is ``floor`` or ``seat``), ``measured_s``, each axis's ``rms`` and ``vdv``
and, where present, the ISO 2631-5 dose ``spinal_dose.D_z``. A value the day needs that the report lacks, or
a negative one, is a :class:`~seated_occupant.errors.ReportFormatError` naming the file and the key's path.
Light: no numpy.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.errors import ReportFormatError
from seated_occupant.offline.report import ProcessReport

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


def _needed(file: Path, where: str, value: float | None) -> float:
    """``value`` (the report's value at ``where``) if it is there and not negative."""
    if value is None:
        raise ReportFormatError(f"{file}: no {where} in this process report.json (the daily exposure needs it)")
    if value < 0:
        raise ReportFormatError(f"{file}: {where} is {json.dumps(value)}, expected a number >= 0")
    return value


def read_report_measurement(path: str | Path) -> ReportMeasurement:
    """The measurement of the report.json at ``path``; ReportFormatError naming the file and the key."""
    file = Path(path)
    report = ProcessReport.read(file)
    sensor = report.sensor
    if sensor not in _SENSORS:
        raise ReportFormatError(f"{file}: sensor is {json.dumps(sensor)}, expected one of {', '.join(_SENSORS)}")
    where = f"locations.{sensor}"
    location = report.locations.get(sensor)
    if location is None:
        raise ReportFormatError(f"{file}: no {where} in this process report.json (the daily exposure needs it)")
    if not location.axes:
        raise ReportFormatError(f"{file}: {where}.axes holds no axis")
    rms, vdv = {}, {}
    for axis, values in location.axes.items():
        metrics = f"{where}.axes.{axis.value}.metrics"
        rms[axis] = _needed(file, f"{metrics}.rms.value", values.rms)
        vdv[axis] = _needed(file, f"{metrics}.vdv.value", values.vdv)
    dose = location.spinal_dose
    return ReportMeasurement(file=file, recording=report.file or "", location=_SENSORS[sensor], weighted_rms=rms,
                             vdv=vdv, measured_s=_needed(file, f"{where}.measured_s", location.measured_s),
                             spinal_dose=None if dose is None else _needed(file, f"{where}.spinal_dose.D_z", dose))
