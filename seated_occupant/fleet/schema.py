"""The fleet results table: one column table drives the Parquet schema, the CSV header and docs/fleet.md.

Exactly one row per (recording, location) for a processed recording (the locations ``process`` reports:
``floor``, ``trunk`` and ``head``, or ``seat`` alone for a seat-surface sensor; with extra sensors also
``seat``, ``backrest``, ``feet`` and ``head_measured``), and one row with an empty
location for a recording that failed (``status`` says how, ``error`` says why). Values are SI; a quantity a
location does not define (A(8) and daily VDV on the head, the total value on the trunk) is null, never zero.
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["COLUMNS", "COLUMN_NAMES", "LOCATIONS", "MEASURED_PATHS", "RUN_TIME_COLUMNS", "Column", "Status",
           "arrow_schema"]

LOCATIONS = ("floor", "seat", "backrest", "feet", "trunk", "head", "head_measured")  # row order within a recording
MEASURED_PATHS = ("floor_to_seat", "floor_to_head", "seat_to_head")  # the measured transmissibilities' columns
AXES = ("x", "y", "z")


class Status(str, Enum):
    """How a recording ended."""

    OK = "ok"
    FAILED = "failed"  # the recording could not be processed (corrupt, truncated, wrong topics, ...)
    WORKER_DIED = "worker died"  # it kept killing the worker processing it (Dask's KilledWorker)


class Column(NamedTuple):
    """One column of the results table."""

    name: str
    kind: str  # string, float64, int64, timestamp (UTC, microseconds)
    unit: str
    meaning: str


def _per_axis(name: str, unit: str, meaning: str) -> list[Column]:
    return [Column(f"{name}_{a}", "float64", unit, f"{meaning}, {a} axis") for a in AXES]


COLUMNS: tuple[Column, ...] = (
    Column("recording", "string", "", "resolved path of the recording (bag folder or .mcap file)"),
    Column("recording_size_bytes", "int64", "B", "size of the recording's files when processed"),
    Column("recording_mtime", "timestamp", "", "latest modification time of the recording's files"),
    Column("task_key", "string", "", "hash of the recording identity and the run digest (the part file's name)"),
    Column("location", "string", "", "floor, seat, backrest, feet, trunk, head or head_measured; empty on a failed "
           "recording's row"),
    Column("status", "string", "", "ok, failed or worker died"),
    Column("error", "string", "", "why the recording failed (empty when ok)"),
    Column("duration_s", "float64", "s", "duration of the processed signal"),
    Column("sample_rate_hz", "float64", "Hz", "sample rate of the floor signal"),
    Column("n_samples", "int64", "", "floor samples processed"),
    Column("dropped_samples", "int64", "", "samples dropped for their stamps (out of order, duplicate, none)"),
    Column("invalid_samples", "int64", "", "samples dropped as invalid (non-finite, beyond physical limits)"),
    Column("gaps_bridged", "int64", "", "gaps in the stamps bridged by the pipeline"),
    Column("model_restarts", "int64", "", "restarts of the model (long gaps, divergence)"),
    *_per_axis("a_w", "m/s^2", "frequency-weighted r.m.s."),
    *_per_axis("vdv", "m/s^1.75", "vibration dose value"),
    *_per_axis("mtvv", "m/s^2", "maximum transient vibration value"),
    *_per_axis("crest_factor", "1", "crest factor"),
    Column("msdv_z", "float64", "m/s^1.5", "motion sickness dose value (Wf), vertical axis, at the sensor "
           "location; null at head and trunk (as the comfort command)"),
    Column("total_value", "float64", "m/s^2", "total value a_v of the sensor location (floor or seat); null elsewhere"),
    Column("comfort_band", "string", "", "ISO 2631-1 C.2.3 reactions containing a_v, joined with '; '"),
    Column("a8", "float64", "m/s^2", "daily exposure A(8) at the sensor location (k = 1.4, 1.4, 1; the "
           "daily_exposure_h setting); null at head and trunk"),
    Column("a8_eu_zone", "string", "", "A(8) against the EU 2002/44/EC action and limit values"),
    Column("daily_vdv", "float64", "m/s^1.75", "daily VDV at the sensor location; null at head and trunk"),
    Column("daily_vdv_eu_zone", "string", "", "daily VDV against the EU 2002/44/EC action and limit values"),
    Column("spinal_dose_z", "float64", "m/s^2", "ISO 2631-5 acceleration dose D_z of the sensor location's vertical "
           "axis (Formula 2 over the recording; floor values are outside the standard's seat surface); null "
           "elsewhere or below a 160 Hz rate"),
    Column("spinal_daily_dose_z", "float64", "m/s^2", "ISO 2631-5 daily dose D_zd (the daily_exposure_h setting)"),
    Column("spinal_stress_mpa", "float64", "MPa", "ISO 2631-5 Annex C compressive stress S_d (the spinal_* occupant)"),
    Column("spinal_risk_factor", "float64", "1", "ISO 2631-5 Annex C risk factor R"),
    Column("spinal_injury_probability", "float64", "1", "ISO 2631-5 Annex C injury probability P"),
    Column("spinal_peak_count", "int64", "", "positive peaks of the spinal response above 0.1 m/s^2"),
    Column("sth_peak_frequency_hz", "float64", "Hz", "seat-to-head transmissibility peak frequency over the whole "
           "recording (process's whole-record H1, else its last live window), on each of the recording's rows"),
    Column("sth_peak_gain", "float64", "1", "STH peak magnitude, as the frequency"),
    Column("overall_total_value", "float64", "m/s^2", "ISO 2631-1 8.2 overall vibration total value of the "
           "measured points (extra sensors; the floor stands in for the seat surface without a seat sensor), on each "
           "of the recording's rows; null without an extra sensor"),
    Column("overall_comfort_band", "string", "", "ISO 2631-1 Annex C reactions containing the overall value, "
           "joined with '; '"),
    *_per_axis("seat_factor", "1", "field SEAT (ISO 10326-1 Formula 2, seat surface over floor a_w) over the "
               "recording; null below seat_min_floor_rms_mps2 or without a seat sensor"),
    *_per_axis("seat_vdv_ratio", "1", "VDV seat over VDV floor beside SEAT"),
    *(column for path in MEASURED_PATHS for column in (
        Column(f"{path}_peak_frequency_hz", "float64", "Hz", f"measured {path.replace('_', ' ')} transmissibility "
               "peak (vertical, whole-record H1, excited and coherent bins of the STH band)"),
        Column(f"{path}_peak_gain", "float64", "1", f"measured {path.replace('_', ' ')} peak magnitude"))),
    Column("head_rms_ratio_x", "float64", "1", "with a head sensor: measured / predicted head a_w (Wk) over the "
           "recording, fore-aft (report.json model_check), on each of the recording's rows"),
    Column("head_rms_ratio_z", "float64", "1", "as head_rms_ratio_x, vertical"),
    Column("sth_gain_error_0_5_2_hz", "float64", "1", "with a head sensor: measured STH (floor z to head z) against "
           "the model's, r.m.s. of measured gain / model gain - 1 over the excited, coherent bins of 0.5-2 Hz"),
    Column("sth_gain_error_2_8_hz", "float64", "1", "as sth_gain_error_0_5_2_hz, 2-8 Hz"),
    Column("sth_gain_error_8_20_hz", "float64", "1", "as sth_gain_error_0_5_2_hz, 8-20 Hz"),
    Column("road_class", "string", "", "ISO 8608 road class the recording carries in its metadata, if any"),
    Column("speed_mps", "float64", "m/s", "vehicle speed the recording carries in its metadata, if any"),
    Column("package_version", "string", "", "seated_occupant version that produced the row"),
    Column("occupant_file", "string", "", "occupant parameter file"),
    Column("occupant_sha256", "string", "", "SHA-256 of the occupant file"),
    Column("options", "string", "", "processing options as canonical JSON"),
    Column("run_digest", "string", "", "hash of options, occupant file, package version and processor"),
    Column("worker", "string", "", "Dask worker that processed the recording"),
    Column("started_utc", "timestamp", "", "when processing started"),
    Column("elapsed_s", "float64", "s", "wall time of the processing"),
)
COLUMN_NAMES = tuple(c.name for c in COLUMNS)
#: Columns that differ between two runs of the same work (ignore them when comparing tables).
RUN_TIME_COLUMNS = ("worker", "started_utc", "elapsed_s")


def arrow_schema() -> pa.Schema:
    """The table's pyarrow schema (timestamps in microseconds, UTC)."""
    import pyarrow as pa

    types = {"string": pa.string(), "float64": pa.float64(), "int64": pa.int64(),
             "timestamp": pa.timestamp("us", tz="UTC")}
    return pa.schema([pa.field(c.name, types[c.kind], nullable=True) for c in COLUMNS])
