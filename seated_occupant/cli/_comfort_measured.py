"""comfort BAG's lines for a bag with extra sensors: the report's measured-motion blocks in words.

The overall vibration total value of every instrumented point (ISO 2631-1 8.2) and its comfort reactions,
health at the seat surface where one is measured (ISO 2631-1 clause 7), the field SEAT per axis (ISO 10326-1
Formula 2, with the VDV ratio), the measured transmissibility peaks over the whole record, and the model
check (measured / predicted head a_w) with the command that fits the occupant to the recording. The values
are the report's (:mod:`seated_occupant.offline.measured_report`, :mod:`seated_occupant.offline.model_check_report`),
so the table, ``--json`` and ``process`` say the same.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import cell

if TYPE_CHECKING:
    from seated_occupant.offline.report import ProcessReport

__all__ = ["measured_lines"]


def _number(block: Any, *path: str) -> float | None:  # Any: a JSON document
    for key in path:
        block = block.get(key) if isinstance(block, dict) else None
    if isinstance(block, dict):
        block = block.get("value")
    return float(block) if isinstance(block, (int, float)) else None


def measured_lines(report: ProcessReport) -> list[str]:
    """The lines (none for a bag of the floor alone)."""
    out: list[str] = []
    overall = report.measured.get("overall_comfort")
    if isinstance(overall, dict):
        points = ", ".join(str(p) for p in overall.get("points", {}))
        reactions = ", ".join(str(r) for r in overall.get("reactions", ()))
        out.append(f"overall vibration total value a_v (ISO 2631-1 8.2, points {points}): "
                   f"{cell(_number(overall, 'total_value'))} m/s^2; comfort: {reactions or '-'}")
        seat = report.locations.get("seat")
        if overall.get("health_location") == "seat surface" and seat is not None and seat.health is not None:
            h = seat.health
            out.append(f"health at the seat surface ({h.exposure_h or 0.0:g} h): A(8) {cell(h.a8)} m/s^2, {h.a8_zone}; "
                       f"daily VDV {cell(h.daily_vdv)} m/s^1.75, {h.vdv_zone}; ISO 2631-1 Annex B: {h.caution_zone}")
    seat_factor = report.measured.get("seat_factor")
    if isinstance(seat_factor, dict):
        axes = seat_factor.get("cumulative", {})
        parts = [f"{axis} {cell(_number(entry, 'seat_factor'), 3)} (VDV ratio {cell(_number(entry, 'vdv_ratio'), 3)})"
                 for axis, entry in axes.items() if isinstance(entry, dict)]
        out.append(f"field SEAT, seat surface / floor a_w (ISO 10326-1 Formula 2 on the road, not a laboratory "
                   f"SEAT): {'; '.join(parts)}")
    paths = report.measured.get("measured_transmissibility", {})
    paths = paths.get("paths", {}) if isinstance(paths, dict) else {}
    peaks = [f"{path} {cell(_number(entry, 'whole_record', 'gain'), 3)} at "
             f"{cell(_number(entry, 'whole_record', 'frequency_hz'), 3)} Hz"
             for path, entry in paths.items()
             if isinstance(entry, dict) and isinstance(entry.get("whole_record"), dict)]
    if peaks:
        out.append(f"measured transmissibility peaks (vertical, whole record): {'; '.join(peaks)}")
    check = report.model_check
    if isinstance(check, dict):
        window = check.get("head_rms", {}).get("window", {}) if isinstance(check.get("head_rms"), dict) else {}
        ratio = window.get("ratio", {}) if isinstance(window, dict) else {}
        ratios = ", ".join(f"{axis} {'-' if value is None else f'{value:.3f}'}" for axis, value in ratio.items()
                           if isinstance(value, (int, float)) or value is None)
        verdict = {True: "within", False: "outside", None: "not judged:"}.get(check.get("in_range"), "not judged:")
        out.append(f"model check, measured / predicted head a_w over the window: {ratios} ({verdict} "
                   f"[1/{check.get('ratio_limit')}, {check.get('ratio_limit')}])")
        identify = check.get("identify")
        if isinstance(identify, dict) and identify.get("command"):
            out.append(f"  to fit the occupant to this recording: {identify['command']}")
    return out
