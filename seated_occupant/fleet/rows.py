"""Rows of the results table from one recording's report (or from its failure).

The report is process's JSON report (see :mod:`seated_occupant.fleet.adapter` for the fields read): per
location and axis the comfort metrics, the input counts, the total value and comfort reactions, the STH
peak, plus the recording's own metadata. A row holds what the report says, so a recording's rows equal what
``process`` reports for it. The one derived pair is A(8) and daily VDV of the sensor location, which the
report does not carry: they follow from its a_w and VDV by the ISO 2631-1 rule (:func:`_health`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from datetime import datetime, timezone
from typing import Any, NamedTuple

from seated_occupant.fleet.schema import AXES, COLUMN_NAMES, LOCATIONS, Status
from seated_occupant.fleet.tasks import FleetTask

__all__ = ["RunTime", "failure_row", "rows_from_report"]

Row = dict[str, Any]


class RunTime(NamedTuple):
    """Where and when a task ran (the run-time columns)."""

    worker: str
    started_utc: datetime
    elapsed_s: float


def _number(value: Any) -> float | None:
    """A finite float, or None (JSON null, NaN, a missing value); a {"value": v, "unit": u} is unwrapped."""
    if isinstance(value, Mapping):
        value = value.get("value")
    if value is None or isinstance(value, bool):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def _count(value: Any) -> int | None:
    return None if value is None else int(value)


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


def _axis_value(entry: Mapping[str, Any], axis: str, metric: str) -> float | None:
    return _number(entry.get("axes", {}).get(axis, {}).get(metric))


def _health(entry: Mapping[str, Any], daily_exposure_s: float) -> Row:
    """A(8) and daily VDV of the sensor location, from process's a_w and VDV (ISO 2631-1 k factors).

    The same arithmetic as :func:`seated_occupant.comfort.assessment.assess_health` (and the node's A(8)):
    the governing k-weighted axis, the record taken as representative of ``daily_exposure_s``.
    """
    from seated_occupant.comfort.assessment import (
        EU_A8_ACTION,
        EU_A8_LIMIT,
        EU_VDV_ACTION,
        EU_VDV_LIMIT,
        HEALTH_K,
        REFERENCE_DURATION_S,
        Axis,
        ExposureZone,
    )

    k_rms = [HEALTH_K[Axis(a)] * v for a in AXES if (v := _axis_value(entry, a, "rms")) is not None]
    k_vdv = [HEALTH_K[Axis(a)] * v for a in AXES if (v := _axis_value(entry, a, "vdv")) is not None]
    measured_s = _number(entry.get("exposure_s"))
    if not k_rms or not k_vdv or not measured_s:
        return {}
    a8 = max(k_rms) * math.sqrt(daily_exposure_s / REFERENCE_DURATION_S)
    daily_vdv = max(k_vdv) * (daily_exposure_s / measured_s) ** 0.25
    return {"a8": a8, "a8_eu_zone": ExposureZone.of(a8, EU_A8_ACTION, EU_A8_LIMIT).value,
            "daily_vdv": daily_vdv, "daily_vdv_eu_zone": ExposureZone.of(daily_vdv, EU_VDV_ACTION, EU_VDV_LIMIT).value}


def _location_fields(entry: Mapping[str, Any]) -> Row:
    """Per-axis columns of one location from process's report entry."""
    fields: Row = {}
    for axis in AXES:
        fields[f"a_w_{axis}"] = _axis_value(entry, axis, "rms")
        fields[f"vdv_{axis}"] = _axis_value(entry, axis, "vdv")
        fields[f"mtvv_{axis}"] = _axis_value(entry, axis, "mtvv")
        fields[f"crest_factor_{axis}"] = _axis_value(entry, axis, "crest_factor")
    fields["msdv_z"] = _axis_value(entry, "z", "msdv")
    return fields


def rows_from_report(task: FleetTask, report: Mapping[str, Any], runtime: RunTime) -> list[Row]:
    """One row per location of a processed recording (floor, seat, trunk, head order; those reported).

    A report without metrics (a recording shorter than the metrics' 1 s) raises ValueError, and the task
    fails with that text: a processed recording always has its location rows.
    """
    locations = report.get("locations") or {}
    if not locations:
        raise ValueError(f"{task.recording.path}: process reported no metrics ({report.get('samples', 0)} samples, "
                         f"{report.get('duration_s', 0)} s; the metrics need at least 1 s of signal)")
    unknown = sorted(set(locations) - set(LOCATIONS))
    if unknown:
        raise KeyError(f"the report has location(s) {', '.join(unknown)}, which fleet does not know")
    counts = report.get("input", {})
    sth = report.get("sth_peak_whole_record") or report.get("sth_peak") or {}
    vehicle = report.get("recording_metadata") or {}
    total = report.get("total_value") or {}
    sensor = total.get("location", "floor")
    settings = report.get("provenance", {}).get("settings", {})
    daily_exposure_s = 3600.0 * float(settings.get("daily_exposure_h", 8.0))
    shared = {
        "status": Status.OK.value, "duration_s": _number(report.get("duration_s")),
        "sample_rate_hz": _number(report.get("grid_rate_hz")), "n_samples": _count(report.get("samples")),
        "dropped_samples": sum(int(counts.get(k, 0)) for k in ("dropped_backwards", "dropped_duplicate",
                                                               "dropped_no_stamp")),
        "invalid_samples": sum(int(counts.get(k, 0)) for k in ("dropped_non_finite", "dropped_out_of_range")),
        "gaps_bridged": _count(counts.get("gaps_bridged")),
        "model_restarts": int(counts.get("gap_restarts", 0)) + int(counts.get("divergence_restarts", 0)),
        "sth_peak_frequency_hz": _number(sth.get("frequency_hz")), "sth_peak_gain": _number(sth.get("gain")),
        "road_class": vehicle.get("road_class") or None, "speed_mps": _number(vehicle.get("speed_mps")),
    }
    rows = []
    for name in (n for n in LOCATIONS if n in locations):
        row = _common(task, runtime)
        row.update(shared)
        row.update(_location_fields(locations[name]))
        row["location"] = name
        if name == sensor:
            row["total_value"] = _number(total)
            comfort = report.get("comfort")
            row["comfort_band"] = "; ".join(comfort) if comfort else None
            row.update(_health(locations[name], daily_exposure_s))
        rows.append(row)
    return rows
