"""One operator's working day from its recordings: the library call under the ``exposure`` command.

    plan = read_day_file("day.csv")                          # or plan_from_words(["drive_a:2h", ...])
    day = exposure_day(plan, location=MeasurementLocation.SEAT_SURFACE, details=SheetDetails(operator="A. N."))
    day.exposure.daily_a8, day.exposure.governing_axis     # comfort.daily_exposure.DailyExposure
    day.as_dict()                                          # exposure.json

Each operation's recording is measured where it is:

- a bag: the acceleration topic (given, else the bag's only IMU; of a bag with the standard sensor topics, the
  seat surface ``/seat_imu`` where it has one, since ISO 2631-1 clause 7 assesses health there, else the floor
  ``/imu``, the choice said in the notes) read with
  :class:`~seated_occupant.io.accel_reader.AccelerationReader`, put on a uniform grid at the median stamp
  spacing (a drop-out is an error, never bridged), then the ISO 2631-1 metrics of the record
  (:func:`~seated_occupant.comfort.assessment.assess_record`: Wd x, y, Wk z) and, at 160 Hz or more, the
  ISO 2631-5 dose D_z of z by Formula 2 (the FFT path, :func:`~seated_occupant.comfort.spinal_dose.record_spinal_dose`);
- a CSV record: the same on the record as :func:`~seated_occupant.io.records.read_acceleration_csv` reads it;
- a ``process`` report.json: its sensor location's a_w, VDV, measured time and D_z where it has one, read
  by :meth:`~seated_occupant.offline.report.ProcessReport.read` (:mod:`~seated_occupant.analysis.report_measurement`).

The day is :func:`~seated_occupant.comfort.daily_exposure.daily_exposure` of the operations. Every error
names the operation (:class:`OperationError`, a :class:`~seated_occupant.errors.InputSignalError`); a
recording used by two operations is a warning, not an error (a measured drive is often reused).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant import __version__
from seated_occupant.comfort.assessment import (
    EU_A8_ACTION,
    EU_A8_LIMIT,
    EU_VDV_ACTION,
    EU_VDV_LIMIT,
    MeasurementLocation,
    assess_record,
)
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.daily_exposure import (
    POINTS_AT_ACTION,
    DailyExposure,
    Operation,
    OperationExposure,
    daily_exposure,
)
from seated_occupant.comfort.spinal_dose import SpinalMethod, record_spinal_dose
from seated_occupant.comfort.spinal_response import MIN_SAMPLE_RATE_HZ
from seated_occupant.comfort.spinal_risk import SpinalOccupant
from seated_occupant.errors import InputSignalError, SeatedOccupantError
from seated_occupant.io.day_plan import DayPlan, PlannedOperation, RecordingKind

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.comfort.metrics import AxisMetrics

__all__ = ["ExposureDay", "MeasuredOperation", "OperationError", "SheetDetails", "exposure_day", "measure_operation"]

#: The command's location spellings (io.day_plan.LOCATIONS) as measurement locations.
LOCATION_OF = {"seat-surface": MeasurementLocation.SEAT_SURFACE, "seat-floor": MeasurementLocation.SEAT_FLOOR}
SEAT_TOPIC = "/seat_imu"
"""The seat-surface sensor's standard topic (make_bag --sensors): read from a multi-sensor bag for health."""
SEAT_FLOOR_LINE = ("Seat-floor data only: Directive 2002/44/EC and ISO 2631-1 assess the seat surface; these "
                   "values describe the floor input, not the operator's exposure.")


class OperationError(InputSignalError):
    """An operation of the day could not be measured (the message names it)."""


@dataclass(frozen=True)
class SheetDetails:
    """The exposure sheet's heading block, as given (free text; empty: not given)."""

    operator: str = ""
    machine: str = ""
    date: str = ""
    measurement_location: str = ""
    instrument: str = ""

    def as_dict(self) -> dict[str, str]:
        """JSON-ready, in the sheet's order."""
        return {"operator": self.operator, "machine": self.machine, "date": self.date,
                "measurement_location": self.measurement_location, "instrument": self.instrument}


@dataclass(frozen=True)
class MeasuredOperation:
    """One operation measured: what the day needs, what was read, and why it has no dose where it has none."""

    planned: PlannedOperation
    operation: Operation
    source: Mapping[str, Any]  # file, its SHA-256 (a bag folder: files, each name and SHA-256), topic, rate
    spinal_method: SpinalMethod | None
    spinal_note: str | None  # why there is no D_z


def _digest(path: Path) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
    from seated_occupant.io.digest import file_sha256

    try:
        if path.is_dir():  # a rosbag2 folder: each of its files
            return {"files": [{"name": p.name, "sha256": file_sha256(p)} for p in sorted(path.iterdir())
                              if p.is_file()]}
        return {"sha256": file_sha256(path)}
    except OSError as error:
        raise InputSignalError(f"{str(error.filename or path)!r} cannot be read ({error.strerror or error})") from None


def _measure_axes(axes: Mapping[Axis, np.ndarray], rate_hz: float, location: MeasurementLocation
                  ) -> tuple[Mapping[Axis, AxisMetrics], float | None, str | None]:
    metrics = assess_record(axes, rate_hz, location=location).axes
    if Axis.Z not in axes:
        return metrics, None, "no vertical axis: no ISO 2631-5 dose"
    if rate_hz < MIN_SAMPLE_RATE_HZ:
        return metrics, None, (f"sampled at {rate_hz:g} Hz, below the {MIN_SAMPLE_RATE_HZ:g} Hz that the ISO 2631-5 "
                               "band needs: no dose")
    return metrics, record_spinal_dose(axes[Axis.Z], rate_hz, method=SpinalMethod.FFT).dose, None


def _bag_topic(op: PlannedOperation, location: MeasurementLocation | None
               ) -> tuple[str, str, MeasurementLocation | None, str | None]:
    """The topic to read, its type, the location it decides (None: the operation's or the command's) and a note
    saying which sensor of a multi-sensor bag was read: of a bag with the standard sensor topics (make_bag
    --sensors), the seat surface (/seat_imu) where there is one, since health is assessed there (ISO 2631-1
    clause 7), unless the location asked for is the seat floor; else /imu, the floor."""
    from seated_occupant.offline.bag_process import FLOOR_TOPIC, choose_topic, sensors_not_used

    topic, msgtype = choose_topic(op.recording, op.topic)
    others = () if op.topic is not None or topic != FLOOR_TOPIC else sensors_not_used(op.recording, topic)
    if not others:
        return topic, msgtype, None, None
    present = ", ".join((FLOOR_TOPIC, *others))
    if location is MeasurementLocation.SEAT_FLOOR or (location is None and SEAT_TOPIC not in others):
        return topic, msgtype, MeasurementLocation.SEAT_FLOOR, (
            f"read {FLOOR_TOPIC}, the seat floor, of the sensors {present}"
            + (" (as the location asked for)" if SEAT_TOPIC in others else "; no seat-surface sensor"))
    if SEAT_TOPIC not in others:
        raise InputSignalError(f"{op.recording}: location {location.value if location else ''}, but the bag has no "
                               f"{SEAT_TOPIC} (sensors: {present})")
    topic, msgtype = choose_topic(op.recording, SEAT_TOPIC)
    return topic, msgtype, MeasurementLocation.SEAT_SURFACE, (
        f"read {SEAT_TOPIC}, the seat surface, of the sensors {present}: health is assessed at the seat surface "
        "(ISO 2631-1 clause 7)")


# Any: JSON/YAML-ready values of mixed types
def _bag(op: PlannedOperation, location: MeasurementLocation | None
         ) -> tuple[Mapping[Axis, np.ndarray], float, dict[str, Any], MeasurementLocation | None]:
    from seated_occupant.comfort.resample import resample_uniform
    from seated_occupant.io.accel_reader import AccelerationReader

    topic, msgtype, decided, note = _bag_topic(op, location)
    chunks = list(AccelerationReader(op.recording, topic))
    if not chunks:
        raise InputSignalError(f"{op.recording}: topic {topic} holds no messages")
    stamps = np.concatenate([c.stamps_ns for c in chunks])
    values = np.concatenate([c.values for c in chunks])
    uniform = resample_uniform((stamps - stamps[0]) * 1e-9, values)
    axes = {axis: np.ascontiguousarray(uniform.values[:, i]) for i, axis in enumerate(Axis)}
    read: dict[str, Any] = {"topic": topic, "type": msgtype, "samples": int(stamps.size),
                            "sample_rate_hz": uniform.rate_hz}
    if note is not None:
        read["sensor_note"] = note
    return axes, uniform.rate_hz, read, decided


# Any: JSON/YAML-ready values of mixed types
def _csv(op: PlannedOperation) -> tuple[Mapping[Axis, np.ndarray], float, dict[str, Any]]:
    from seated_occupant import _checks
    from seated_occupant.errors import ParameterError
    from seated_occupant.io.records import read_acceleration_csv

    given = op.csv_options
    columns = {axis: given[f"{axis.value}_column"] for axis in Axis if given.get(f"{axis.value}_column")}
    rate = None
    if "rate_hz" in given:
        try:
            rate = float(given["rate_hz"])
        except ValueError:
            raise ParameterError(f"rate_hz: {_checks.describe(given['rate_hz'])}, expected a number") from None
    record = read_acceleration_csv(op.recording, sample_rate_hz=rate, time_column=given.get("time_column"),
                                   axis_columns=columns or None)
    return record.axes, record.sample_rate_hz, {"samples": record.n_samples, "sample_rate_hz": record.sample_rate_hz,
                                                "columns": {a.value: c for a, c in record.columns.items()}}


def measure_operation(op: PlannedOperation, *, location: MeasurementLocation | None = None) -> MeasuredOperation:
    """Measure ``op``'s recording (``location``: where the sensor was, unless the operation says; None: where a
    multi-sensor bag's topics say, else the seat floor); every error is an :class:`OperationError` naming the
    operation."""
    where = LOCATION_OF[op.location] if op.location else location
    try:
        if not op.recording.exists():
            raise InputSignalError(f"{str(op.recording)!r} does not exist")
        source: dict[str, Any] = {"file": str(op.recording.resolve()), **_digest(op.recording),
                                  "kind": op.kind.value}
        if op.kind is RecordingKind.PROCESS_REPORT:
            from seated_occupant.analysis.report_measurement import read_report_measurement

            report = read_report_measurement(op.recording)
            if where is not None and op.location and report.location is not where:  # a day file's location only
                raise InputSignalError(f"the report was measured at the {report.location.value}, the day says "
                                       f"{where.value}")
            operation = Operation(name=op.name, exposure_s=op.exposure_s, location=report.location,
                                  weighted_rms=report.weighted_rms, vdv=report.vdv, measured_s=report.measured_s,
                                  spinal_dose=report.spinal_dose)
            source["recording"] = report.recording
            note = None if report.spinal_dose is not None else "the report holds no ISO 2631-5 dose"
            return MeasuredOperation(op, operation, source, None, note)
        if op.kind is RecordingKind.BAG:
            axes, rate_hz, read, decided = _bag(op, where)
            where = decided or where
        else:
            axes, rate_hz, read = _csv(op)
        where = where or MeasurementLocation.SEAT_FLOOR
        source.update(read)
        metrics, dose, note = _measure_axes(axes, rate_hz, where)
        operation = Operation.from_metrics(op.name, metrics, exposure_s=op.exposure_s, location=where,
                                           spinal_dose=dose)
        return MeasuredOperation(op, operation, source, SpinalMethod.FFT if dose is not None else None, note)
    except OperationError:
        raise
    except SeatedOccupantError as error:
        raise OperationError(f"{op.label}: {error}") from None


@dataclass(frozen=True)
class ExposureDay:
    """The day: its operations as measured, the daily exposure, the sheet's details, warnings, provenance."""

    plan: DayPlan
    measured: tuple[MeasuredOperation, ...]
    exposure: DailyExposure
    details: SheetDetails
    occupant: SpinalOccupant
    warnings: tuple[str, ...]
    provenance: Mapping[str, Any] = field(default_factory=dict)

    @property
    def seat_floor_only(self) -> bool:
        """Whether the day rests on seat-floor data alone (the directive assesses the seat surface)."""
        return self.exposure.location is MeasurementLocation.SEAT_FLOOR

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """exposure.json: the sheet's details, each operation, the day, the shock dose, warnings, provenance."""
        e = self.exposure
        spinal = None
        if e.spinal is not None:
            risk = e.spinal.risk
            spinal = {"standard": "ISO 2631-5:2018 Formula 5 and Annex C", "operations": list(e.spinal.operations),
                      "missing": list(e.spinal.missing), "daily_dose": e.spinal.daily_dose,
                      "compressive_stress_mpa": risk.compressive_stress_mpa, "risk_factor": risk.risk_factor,
                      "injury_probability": risk.injury_probability,
                      "occupant": {"sex": self.occupant.sex.value, "start_age_years": self.occupant.start_age_years,
                                   "exposure_years": self.occupant.exposure_years,
                                   "days_per_year": self.occupant.days_per_year}}
        return {
            "sheet": self.details.as_dict(), "location": e.location.value, "seat_floor_only": self.seat_floor_only,
            "notes": [f"{m.operation.name}: {m.source['sensor_note']}" for m in self.measured
                      if "sensor_note" in m.source] + ([SEAT_FLOOR_LINE] if self.seat_floor_only else []),
            "warnings": list(self.warnings),
            "units": {"acceleration": "m/s^2", "vdv": "m/s^1.75", "time": "s", "spinal_dose": "m/s^2",
                      "stress": "MPa"},
            "operations": [_operation_dict(m, share) for m, share in zip(self.measured, e.operations, strict=True)],
            "day": _day_dict(e), "spinal": spinal, "provenance": dict(self.provenance),
        }


def _axes(values: Mapping[Axis, float]) -> dict[str, float]:
    return {a.value: float(v) for a, v in values.items()}


# Any: JSON/YAML-ready values of mixed types
def _operation_dict(measured: MeasuredOperation, share: OperationExposure) -> dict[str, Any]:
    op, planned = measured.operation, measured.planned
    return {
        "name": op.name, "recording": str(planned.recording), "kind": planned.kind.value, "given_at": planned.where,
        "exposure_s": op.exposure_s, "exposure_h": op.exposure_s / 3600.0, "measured_s": op.measured_s,
        "location": op.location.value,
        "a_w": _axes(op.weighted_rms), "vdv": _axes(op.vdv), "partial_a8": _axes(share.partial_a8),
        "points": _axes(share.points), "points_per_hour": _axes(share.points_per_hour),
        "partial_vdv": _axes(share.partial_vdv), "governing_axis": share.governing_axis.value,
        "time_to_action_s": share.time_to_action_s, "time_to_limit_s": share.time_to_limit_s,
        "vdv_time_to_action_s": share.vdv_time_to_action_s, "vdv_time_to_limit_s": share.vdv_time_to_limit_s,
        "spinal_dose": op.spinal_dose,
        "spinal_method": measured.spinal_method.value if measured.spinal_method else None,
        "spinal_note": measured.spinal_note,
    }


def _day_dict(e: DailyExposure) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
    return {
        "total_s": e.total_s, "total_h": e.total_s / 3600.0, "a8": _axes(e.a8), "vdv": _axes(e.vdv),
        "points": _axes(e.points),
        "governing_axis": e.governing_axis.value, "daily_a8": e.daily_a8, "a8_zone": e.a8_zone.value,
        "governing_vdv_axis": e.governing_vdv_axis.value, "daily_vdv": e.daily_vdv, "vdv_zone": e.vdv_zone.value,
        "daily_points": e.daily_points, "points_at_action": POINTS_AT_ACTION, "points_at_limit": e.points_at_limit,
        "time_to_action_s": e.time_to_action_s, "time_to_limit_s": e.time_to_limit_s,
        "vdv_time_to_action_s": e.vdv_time_to_action_s, "vdv_time_to_limit_s": e.vdv_time_to_limit_s,
        "time_to_action_h": e.time_to_action_s / 3600.0, "time_to_limit_h": e.time_to_limit_s / 3600.0,
        "a8_action": EU_A8_ACTION, "a8_limit": EU_A8_LIMIT, "vdv_action": EU_VDV_ACTION, "vdv_limit": EU_VDV_LIMIT,
        "energy_equivalent_rms": e.energy_equivalent_rms, "rms_caution_bounds": list(e.rms_caution_bounds),
        "rms_caution_zone": e.rms_caution_zone.value, "vdv_caution_zone": e.vdv_caution_zone.value,
    }


def exposure_day(plan: DayPlan, *, location: MeasurementLocation | None = None,
                 details: SheetDetails | None = None, occupant: SpinalOccupant | None = None,
                 options: Mapping[str, Any] | None = None) -> ExposureDay:  # Any: JSON/YAML-ready values of mixed types
    """Measure every operation of ``plan`` and assess the day (see the module docstring).

    ``location``: where the sensors were, unless an operation says (a report.json says itself; None: a
    multi-sensor bag's seat surface where it has one, else the seat floor); ``occupant``:
    for the Annex C risk (default the worked example's, with the plan's days per year where it gives them);
    ``options``: the command's options, for the provenance.
    """
    who = occupant if occupant is not None else SpinalOccupant()
    measured = tuple(measure_operation(op, location=location) for op in plan.operations)
    first = measured[0]
    for m in measured[1:]:  # named here, before the arithmetic's generic message
        if m.operation.location is not first.operation.location:
            raise OperationError(f"{m.planned.label}: measured at the {m.operation.location.value}, but "
                                 f"{first.planned.label} at the {first.operation.location.value}; one day's "
                                 "operations must share one sensor location")
    try:
        exposure = daily_exposure([m.operation for m in measured], occupant=who)
    except SeatedOccupantError as error:
        raise OperationError(str(error)) from None
    warnings = [f"recording {str(path)!r} is used by {len(names)} operations ({', '.join(names)}): the same "
                "measurement stands for each" for path, names in plan.reused_recordings().items()]
    if exposure.spinal is not None and exposure.spinal.missing:
        warnings.append(f"the ISO 2631-5 daily dose leaves out {', '.join(exposure.spinal.missing)} (no dose: "
                        + "; ".join(m.spinal_note or "" for m in measured if m.operation.spinal_dose is None) + ")")
    day_file = None
    if plan.source != "command line":
        day_file = {"file": str(Path(plan.source).resolve()), **_digest(Path(plan.source))}
    provenance = {
        "package": "seated_occupant", "version": __version__,
        "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "day_file": day_file,
        "inputs": [{"operation": m.operation.name, **m.source} for m in measured],
        "options": dict(options or {}),
    }
    return ExposureDay(plan, measured, exposure, details or SheetDetails(), who, tuple(warnings), provenance)

