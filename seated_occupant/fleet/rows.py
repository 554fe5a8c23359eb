"""Rows of the results table from one recording's report (or from its failure).

The report is process's (:class:`~seated_occupant.offline.report.ProcessReport`): per location the comfort
command's assessment (per-axis metrics, MSDV, total value and comfort reactions, and at the sensor location
the health assessment: A(8) and daily VDV with their EU 2002/44/EC zones), the pipeline's accounting, the
recording's STH peak (the report's one rule: the whole record's, else the live last window's), plus the
recording's own metadata. A row holds what the report says, copied, never recomputed, so a recording's rows
equal what ``process`` reports for it.
"""

from __future__ import annotations

from datetime import datetime, timezone
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.comfort.axes import Axis
from seated_occupant.errors import InputSignalError
from seated_occupant.fleet.schema import AXES, COLUMN_NAMES, LOCATIONS, MEASURED_PATHS, Status
from seated_occupant.offline.model_check_report import fleet_values
from seated_occupant.offline.report import ProcessReport

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.fleet.tasks import FleetTask
    from seated_occupant.offline.location_report import LocationReport

__all__ = ["RunTime", "failure_row", "rows_from_report"]

Row = dict[str, Any]


class RunTime(NamedTuple):
    """Where and when a task ran (the run-time columns)."""

    worker: str
    started_utc: datetime
    elapsed_s: float


def _common(task: FleetTask, runtime: RunTime) -> Row:
    recording, run = task.recording, task.run
    row: Row = dict.fromkeys(COLUMN_NAMES)
    row.update(
        recording=recording.path, recording_size_bytes=recording.size_bytes,
        recording_mtime=datetime.fromtimestamp(recording.mtime_ns / 1e9, tz=timezone.utc), task_key=task.key,
        error="", package_version=run.package_version, occupant_file=run.occupant_file,
        occupant_sha256=run.occupant_sha256, options=run.options_json, run_digest=run.digest,
        worker=runtime.worker, started_utc=runtime.started_utc, elapsed_s=runtime.elapsed_s,
    )
    return row


def failure_row(task: FleetTask, status: Status, error: str, runtime: RunTime) -> Row:
    """The single row of a recording that did not produce a report."""
    row = _common(task, runtime)
    row.update(status=status.value, error=error or status.value, location=None)
    return row


def _location_fields(entry: LocationReport) -> Row:
    """The columns of one location, copied from process's report entry (the comfort command's layout)."""
    fields: Row = {}
    for name in AXES:
        axis = entry.axes.get(Axis(name))
        fields[f"a_w_{name}"] = None if axis is None else axis.rms
        fields[f"vdv_{name}"] = None if axis is None else axis.vdv
        fields[f"mtvv_{name}"] = None if axis is None else axis.mtvv
        fields[f"crest_factor_{name}"] = None if axis is None else axis.crest_factor
    fields["msdv_z"] = entry.msdv
    fields["total_value"] = entry.total_value
    fields["comfort_band"] = "; ".join(entry.comfort_reactions) or None
    health = entry.health
    fields["a8"] = None if health is None else health.a8
    fields["a8_eu_zone"] = None if health is None else health.a8_zone
    fields["daily_vdv"] = None if health is None else health.daily_vdv
    fields["daily_vdv_eu_zone"] = None if health is None else health.vdv_zone
    spinal = entry.spinal
    fields["spinal_dose_z"] = None if spinal is None else spinal.dose
    fields["spinal_daily_dose_z"] = None if spinal is None else spinal.daily_dose
    fields["spinal_stress_mpa"] = None if spinal is None else spinal.compressive_stress_mpa
    fields["spinal_risk_factor"] = None if spinal is None else spinal.risk_factor
    fields["spinal_injury_probability"] = None if spinal is None else spinal.injury_probability
    fields["spinal_peak_count"] = None if spinal is None else spinal.peak_count
    return fields


def _measured_fields(report: ProcessReport) -> Row:
    """The recording's measured-motion columns, copied from its report's measured blocks (null where absent)."""
    value = report.measured_value
    reactions = report.measured.get("overall_comfort")
    band = reactions.get("reactions") if isinstance(reactions, dict) else None
    fields: Row = {"overall_total_value": value("overall_comfort", "total_value", "value"),
                   "overall_comfort_band": "; ".join(band) if isinstance(band, list) and band else None}
    for a in AXES:
        fields[f"seat_factor_{a}"] = value("seat_factor", "cumulative", a, "seat_factor")
        fields[f"seat_vdv_ratio_{a}"] = value("seat_factor", "cumulative", a, "vdv_ratio")
    for path in MEASURED_PATHS:
        for name, key in (("frequency_hz", "frequency_hz"), ("gain", "gain")):
            whole = value("measured_transmissibility", "paths", path, "whole_record", key)
            fields[f"{path}_peak_{name}"] = whole if whole is not None else value(
                "measured_transmissibility", "paths", path, "window", "peak", key)
    return fields


def _nothing_usable(path: str, report: ProcessReport) -> str:
    """Why a report holds no metrics: the topic, what it held and what of it was usable."""
    counts = report.input
    received, used = counts.get("received", report.samples), counts.get("used", report.samples)
    dropped = report.dropped().describe()
    held = f"{received} message(s), {used} usable" + (f" ({dropped})" if dropped else "")
    return (f"{path}: topic {report.topic or '?'}: {held}, {report.duration_s} s of signal; "
            "nothing to assess (the metrics need at least 1 s of usable samples)")


def rows_from_report(task: FleetTask, report: ProcessReport | Mapping[str, object], runtime: RunTime) -> list[Row]:
    """One row per location of a processed recording (floor, seat, trunk, head order; those reported).

    ``report``: the processor's report, or report.json's content (read with ``ProcessReport.from_json``).
    A report without metrics, or whose sensor location holds no value (nothing usable: an empty topic,
    too short a record, every sample dropped), raises InputSignalError naming the topic and what it lacks,
    and the task fails with that text: an ``ok`` row always carries values.
    """
    if not isinstance(report, ProcessReport):
        report = ProcessReport.from_json(report, source=f"{task.recording.path}: its report")
    locations = report.locations
    sensor = report.sensor_location() or next(iter(locations.values()), None)
    if sensor is None or all(axis.rms is None for axis in sensor.axes.values()):
        raise InputSignalError(_nothing_usable(task.recording.path, report))
    unknown = sorted(set(locations) - set(LOCATIONS))
    if unknown:
        raise KeyError(f"the report has location(s) {', '.join(unknown)}, which fleet does not know")
    counts = report.accounting
    peak = report.sth_peak()
    vehicle = report.recording_metadata
    shared = {
        "status": Status.OK.value, "duration_s": report.duration_s, "sample_rate_hz": report.grid_rate_hz,
        "n_samples": report.samples, "dropped_samples": counts.dropped_samples,
        "invalid_samples": counts.invalid_samples, "gaps_bridged": counts.gaps_bridged,
        "model_restarts": counts.model_restarts,
        "sth_peak_frequency_hz": None if peak is None else peak.frequency_hz,
        "sth_peak_gain": None if peak is None else peak.gain,
        "road_class": None if vehicle is None else vehicle.road_class or None,
        "speed_mps": None if vehicle is None else vehicle.speed_mps,
        **_measured_fields(report),
        **fleet_values(report.model_check),  # the measured head against the model, with a head sensor
    }
    rows = []
    for name in (n for n in LOCATIONS if n in locations):
        row = _common(task, runtime)
        row.update(shared)
        row.update(_location_fields(locations[name]))
        row["location"] = name
        rows.append(row)
    return rows
