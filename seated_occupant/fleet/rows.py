"""Rows of the results table from one recording's report (or from its failure).

The report is the dictionary the per-recording processing returns (see
:mod:`seated_occupant.fleet.adapter` for its shape): per location the comfort command's JSON fields, the
signal counts, the STH peak, the recording's own metadata. Nothing is recomputed here: a row holds what
the report says, so a recording's rows equal what ``process`` reports for it.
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


def _location_fields(entry: Mapping[str, Any]) -> Row:
    """Columns of one location from its comfort-command JSON fields."""
    fields: Row = {}
    axes = entry.get("axes", {})
    for axis in AXES:
        metrics = axes.get(axis, {}).get("metrics", {})
        fields[f"a_w_{axis}"] = _number(metrics.get("rms"))
        fields[f"vdv_{axis}"] = _number(metrics.get("vdv"))
        fields[f"mtvv_{axis}"] = _number(metrics.get("mtvv"))
        fields[f"crest_factor_{axis}"] = _number(metrics.get("crest_factor"))
    fields["msdv_z"] = _number(entry.get("motion_sickness", {}).get("msdv"))
    total = entry.get("total_value")
    fields["total_value"] = _number(total)
    fields["weighted_rss"] = _number(total if total is not None else entry.get("weighted_rss"))
    comfort = entry.get("comfort")
    fields["comfort_band"] = "; ".join(comfort["reactions"]) if comfort else None
    health = entry.get("health")
    fields["a8"] = _number(health["a8"]) if health else None
    fields["a8_eu_zone"] = health["a8_eu_2002_44"] if health else None
    fields["daily_vdv"] = _number(health["daily_vdv"]) if health else None
    fields["daily_vdv_eu_zone"] = health["vdv_eu_2002_44"] if health else None
    return fields


def rows_from_report(task: FleetTask, report: Mapping[str, Any], runtime: RunTime) -> list[Row]:
    """One row per location (floor, trunk, head) of a processed recording, in that order.

    A report without one of the locations raises KeyError naming it (the task then fails with that text):
    a recording must end in the table exactly once per location, never with a location silently missing.
    """
    locations = report["locations"]
    missing = [name for name in LOCATIONS if name not in locations]
    if missing:
        raise KeyError(f"the report has no {', '.join(missing)} metrics (it has {', '.join(locations) or 'none'})")
    samples = report.get("samples", {})
    sth = report.get("sth_peak") or {}
    vehicle = report.get("recording_metadata") or {}
    speed = vehicle.get("speed_mps")
    road_class = vehicle.get("road_class")
    shared = {
        "status": Status.OK.value, "duration_s": _number(report.get("duration_s")),
        "sample_rate_hz": _number(report.get("sample_rate_hz")), "n_samples": _count(samples.get("processed")),
        "dropped_samples": _count(samples.get("dropped")), "invalid_samples": _count(samples.get("invalid")),
        "sth_peak_frequency_hz": _number(sth.get("frequency_hz")), "sth_peak_gain": _number(sth.get("gain")),
        "road_class": None if road_class is None else str(road_class), "speed_mps": _number(speed),
    }
    rows = []
    for name in LOCATIONS:
        row = _common(task, runtime)
        row.update(shared)
        row.update(_location_fields(locations[name]))
        row["location"] = name
        rows.append(row)
    return rows
