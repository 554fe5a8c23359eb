"""report.json's measured-motion blocks: the last snapshots of the measured stages as JSON. No ROS.

With extra sensors (``seat``, ``backrest``, ``feet``, ``head``) a report gains:

* in ``locations``, one entry per measured location (``seat``, ``backrest``, ``feet``, ``head_measured``),
  the comfort command's assessment of the stage's metrics there (:func:`location_entries`; the seat
  surface with its health assessment, the head with Wk by convention and no verdict), so the summary and
  the fleet's rows take them as they take the floor (from the stage's records at the end of the record);
* ``overall_comfort`` (:func:`report_blocks`): the point and overall vibration total values (ISO 2631-1
  8.2; ``points`` per point with each axis's weighting, a_w, k and k a_w, the seat rotations included), the
  Annex C reactions, the health location and the notes;
* ``seat_factor``: field SEAT per axis, cumulative and over the last window, with the VDV ratios, both a_w
  and VDV, the floor threshold's reason where an axis has none, the path's grid rate and the label;
* ``measured_transmissibility``: per path (``floor_to_seat``, ``floor_to_head``, ``seat_to_head``) the
  peak of the last live window and of the whole record (largest |H1| over the excited, coherent bins of the
  STH band), the whole record's segments, and the path's grid rate; ``notes`` say why a path has none.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seated_occupant.live.measured_snapshots import (
    MeasuredComfortSnapshot,
    MeasuredSeatSnapshot,
    MeasuredTransferSnapshot,
)
from seated_occupant.offline._json import finite

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.offline._json import JsonValue

__all__ = ["MEASURED_KEYS", "MEASURED_LOCATIONS", "location_entries", "report_blocks", "stage_notes"]

#: Where each measured location is, in the comfort command's terms (it decides the verdicts).
MEASURED_LOCATIONS = {"seat": "SEAT_SURFACE", "backrest": "BACKREST", "feet": "FEET",
                      "head_measured": "OCCUPANT_HEAD"}
#: report.json's top-level keys of the measured blocks, in their order.
MEASURED_KEYS = ("overall_comfort", "seat_factor", "measured_transmissibility")


def location_entries(stages: Iterable[object], daily_exposure_s: float) -> dict[str, dict[str, JsonValue]]:
    """The measured locations' report entries (``measured_s`` and the comfort command's assessment) from the
    measured comfort stage among ``stages`` (its per-axis records at the end of the record); {} without one."""
    from seated_occupant.comfort.assessment import Axis, MeasurementLocation, assess_metrics
    from seated_occupant.live.measured_comfort_stage import MeasuredComfortStage

    stage = next((s for s in stages if isinstance(s, MeasuredComfortStage)), None)
    if stage is None:
        return {}
    records = stage.records()
    out: dict[str, dict[str, JsonValue]] = {}
    for name, where in MEASURED_LOCATIONS.items():
        metrics = records.get(name)
        if metrics is None or not metrics.axes:
            continue
        location = MeasurementLocation[where]
        assessment = assess_metrics({Axis(a): m for a, m in metrics.axes.items()}, location=location,
                                    motion_sickness=metrics.motion_sickness if location.has_health else None,
                                    exposure_s=daily_exposure_s)
        out[name] = {"measured_s": metrics.exposure_s, **assessment.as_dict()}
    return out


def stage_notes(stages: Iterable[object]) -> tuple[str, ...]:
    """Why a measured path gives nothing (rates not in an integer ratio, a rate too low for the STH band), from
    the SEAT and transmissibility stages among ``stages``."""
    from seated_occupant.live.measured_pair_stages import MeasuredTransferStage, SeatFactorStage

    notes: list[str] = []
    for stage in stages:
        if isinstance(stage, SeatFactorStage) and stage.refusal is not None:
            notes.append(f"seat_factor: {stage.refusal}")
        elif isinstance(stage, MeasuredTransferStage):
            notes += stage.refusals
    return tuple(notes)


def _peak(estimate: TransmissibilityEstimate | None) -> dict[str, JsonValue] | None:
    peak = None if estimate is None else estimate.peak()
    if estimate is None or peak is None:
        return None
    return {"frequency_hz": peak.frequency_hz, "gain": peak.gain, "phase_rad": peak.phase_rad,
            "coherence": finite(peak.coherence), "segments": estimate.n_averages}


def report_blocks(latest: Callable[[type], object | None], *, notes: tuple[str, ...] = ()) -> dict[str, JsonValue]:
    """The ``overall_comfort``, ``seat_factor`` and ``measured_transmissibility`` blocks of the last snapshots
    (each only where its stage gave one); ``notes``: why a path or a sensor gave nothing."""
    out: dict[str, JsonValue] = {}
    comfort = latest(MeasuredComfortSnapshot)
    if isinstance(comfort, MeasuredComfortSnapshot) and comfort.overall is not None:
        health = "seat surface" if comfort.exposure is not None else "seat floor (floor values)"
        out["overall_comfort"] = {**comfort.overall.as_dict(), "health_location": health,
                                  "sensor_notes": list(comfort.notes)}
    seat = latest(MeasuredSeatSnapshot)
    if isinstance(seat, MeasuredSeatSnapshot):
        out["seat_factor"] = {**seat.seat.as_dict(), "rate_hz": seat.rate_hz}
    transfer = latest(MeasuredTransferSnapshot)
    if isinstance(transfer, MeasuredTransferSnapshot) or notes:
        paths: dict[str, JsonValue] = {}
        for path, t in (transfer.paths.items() if isinstance(transfer, MeasuredTransferSnapshot) else ()):
            window = None
            if t.window is not None:
                window = {"window_s": [t.window.start_time_s, t.window.stop_time_s], "peak": _peak(t.window.estimate)}
            paths[path.value] = {"rate_hz": t.rate_hz, "window": window, "whole_record": _peak(t.whole_record),
                                 "method": "H1 and coherence, vertical axes, the STH's settings; excited, coherent "
                                           "bins only"}
        out["measured_transmissibility"] = {"paths": paths, "notes": list(notes)}
    return out
