"""The exposure sheet as one A4 page for filing: PNG and PDF drawn with matplotlib from exposure.json's document.

The same content as the HTML sheet (:mod:`~seated_occupant.analysis.exposure_sheet`): the operator and
measurement block, the seat-floor line where it applies, the warnings, the day's table of operations,
A(8) and daily VDV per axis against the action and limit values (bars with the values marked), the
governing axis and verdicts, the shock dose and the provenance. A figure object of its own (no pyplot
state), A4 portrait.
"""

from __future__ import annotations

import math
import textwrap
from typing import TYPE_CHECKING, Any

from seated_occupant.analysis.exposure_sheet import AXES, TITLE

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence
    from pathlib import Path

__all__ = ["A4_INCHES", "write_sheet_figure"]

A4_INCHES = (8.27, 11.69)
PNG_DPI = 150
_RED, _AMBER, _GREEN = "#b00020", "#b26a00", "#2e7d32"


def _number(value: float | None, digits: int = 3) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.{digits}g}"


def _hours(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "never"
    minutes = round(value * 60.0)
    return f"{minutes // 60} h {minutes % 60:02d} min"


def _zone_colour(zone: str) -> str:
    return _GREEN if zone.startswith("below") else _RED if "limit value" in zone and "below" not in zone else _AMBER


# Any: matplotlib objects are untyped
def _bars(ax: Any, values: Mapping[str, float], action: float, limit: float, title: str, unit: str) -> None:
    axes = [a for a in AXES if a in values]
    heights = [values[a] for a in axes]
    colours = [_GREEN if v < action else _AMBER if v < limit else _RED for v in heights]
    ax.barh(axes, heights, color=colours, height=0.55)
    ax.axvline(action, color=_AMBER, linestyle="--", linewidth=1.2, label=f"action {action:g}")
    ax.axvline(limit, color=_RED, linestyle="--", linewidth=1.2, label=f"limit {limit:g}")
    for i, v in enumerate(heights):
        ax.text(v, i, f" {v:.3g}", va="center", fontsize=7)
    ax.set_xlim(0, max(limit, *heights) * 1.2)
    ax.invert_yaxis()
    ax.set_title(title, fontsize=8)
    ax.set_xlabel(unit, fontsize=7)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="lower right")


# Any: matplotlib objects are untyped
def _table(ax: Any, header: Sequence[str], rows: Sequence[Sequence[str]], font: float = 6.5) -> None:
    ax.axis("off")
    if not rows:
        return
    table = ax.table(cellText=[list(r) for r in rows], colLabels=list(header), loc="upper center", cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(font)
    table.scale(1.0, 1.25)
    for (row, _), cell in table.get_celld().items():
        cell.set_linewidth(0.3)
        if row == 0:
            cell.set_facecolor("#e8e8e8")


# Any: matplotlib objects are untyped
def _lines(fig: Any, top: float, lines: Sequence[tuple[str, str, float]], step: float = 0.0135) -> float:
    """Text lines (text, colour, size) from ``top`` down; the y below the last."""
    y = top
    for text, colour, size in lines:
        for part in textwrap.wrap(text, 120) or [""]:
            fig.text(0.06, y, part, fontsize=size, color=colour, va="top")
            y -= step * size / 7.0
    return y


# Any: JSON/YAML-ready values of mixed types
def _operation_rows(document: Mapping[str, Any]) -> tuple[list[str], list[list[str]]]:
    day = document["day"]
    axes = [a for a in AXES if a in day["a8"]]
    gov = day["governing_axis"]
    header = ["operation", "time h", "meas. s", *(f"a_w {a}" for a in axes), *(f"VDV {a}" for a in axes),
              f"A(8) part {gov}", f"points {gov}", "D_z"]
    rows = []
    for op in document["operations"]:
        rows.append([op["name"][:22], _number(op["exposure_h"]), _number(op["measured_s"], 4),
                     *(_number(op["a_w"][a]) for a in axes), *(_number(op["vdv"][a]) for a in axes),
                     _number(op["partial_a8"][gov]), _number(op["points"][gov]), _number(op["spinal_dose"])])
    return header, rows


# Any: JSON/YAML-ready values of mixed types
def _shock_lines(document: Mapping[str, Any]) -> list[tuple[str, str, float]]:
    spinal = document["spinal"]
    if spinal is None:
        return [("Shock dose (ISO 2631-5): no operation has a dose (needs z at 160 Hz or more).", "black", 7.5)]
    o = spinal["occupant"]
    return [(f"Shock dose (ISO 2631-5, Formula 5): D_zd {_number(spinal['daily_dose'], 4)} m/s^2; S_d "
             f"{_number(spinal['compressive_stress_mpa'])} MPa; Annex C: R {_number(spinal['risk_factor'])}, P "
             f"{_number(spinal['injury_probability'])} ({o['sex']}, from age {o['start_age_years']} for "
             f"{o['exposure_years']} years, {o['days_per_year']} days a year)", "black", 7.5)]


# Any: JSON/YAML-ready values of mixed types
def _provenance_lines(document: Mapping[str, Any]) -> list[tuple[str, str, float]]:
    p = document["provenance"]
    lines = [(f"Provenance: seated_occupant {p['version']}, written {p['created_utc']}", "#333333", 6.0)]
    if p.get("day_file"):
        lines.append((f"day file {p['day_file']['file']} sha256 {p['day_file'].get('sha256', '')[:16]}", "#333333",
                      6.0))
    for entry in p["inputs"]:
        digest = entry.get("sha256") or ", ".join(f"{f['name']} {f['sha256'][:12]}" for f in entry.get("files", []))
        lines.append((f"{entry['operation']}: {entry['file']} ({entry['kind']}) sha256 {digest[:60]}", "#333333", 6.0))
    options = ", ".join(f"{k}={v}" for k, v in p["options"].items() if v not in (None, "", False))
    if options:
        lines.append((f"options: {options}", "#333333", 6.0))
    return lines


# Any: JSON/YAML-ready values of mixed types
def write_sheet_figure(document: Mapping[str, Any], png: Path, pdf: Path) -> tuple[Path, Path]:
    """Draw the sheet of an exposure.json ``document`` on one A4 page and save it as ``png`` and ``pdf``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=A4_INCHES)
    day = document["day"]
    fig.text(0.06, 0.965, TITLE, fontsize=14, weight="bold", va="top")
    sheet = document["sheet"]
    details = [("operator", sheet["operator"]), ("machine", sheet["machine"]), ("date", sheet["date"]),
               ("measurement location", sheet["measurement_location"]), ("instrument", sheet["instrument"]),
               ("sensor at", document["location"]), ("time exposed", _hours(day["total_h"]))]
    for i, (label, value) in enumerate(details):
        column, row = divmod(i, 4)
        fig.text(0.06 + 0.47 * column, 0.935 - 0.016 * row, f"{label}: {value or '-'}", fontsize=8, va="top")
    lines = [(line, _RED, 9.0) for line in document["notes"]] + [(f"Warning: {w}", _AMBER, 7.5)
                                                                  for w in document["warnings"]]
    y = _lines(fig, 0.87, lines)
    fig.text(0.06, y - 0.005, "Operations of the day", fontsize=10, weight="bold", va="top")
    header, rows = _operation_rows(document)
    height = 0.022 * (len(rows) + 1)
    _table(fig.add_axes((0.04, y - 0.03 - height, 0.92, height)), header, rows)
    y = y - 0.05 - height
    fig.text(0.06, y, "Daily exposure (Directive 2002/44/EC, ISO 2631-1)", fontsize=10, weight="bold", va="top")
    _bars(fig.add_axes((0.09, y - 0.19, 0.37, 0.15)), day["a8"], day["a8_action"], day["a8_limit"],
          "A(8) per axis", "m/s^2")
    _bars(fig.add_axes((0.58, y - 0.19, 0.37, 0.15)), day["vdv"], day["vdv_action"], day["vdv_limit"],
          "daily VDV per axis", "m/s^1.75")
    verdicts = [
        (f"A(8) {_number(day['daily_a8'])} m/s^2 (governing axis {day['governing_axis']}, "
         f"{_number(day['daily_points'])} points): {day['a8_zone']}", _zone_colour(day["a8_zone"]), 8.5),
        (f"Daily VDV {_number(day['daily_vdv'])} m/s^1.75 (governing axis {day['governing_vdv_axis']}): "
         f"{day['vdv_zone']}", _zone_colour(day["vdv_zone"]), 8.5),
        (f"At this mix of operations: action value after {_hours(day['time_to_action_h'])}, limit value after "
         f"{_hours(day['time_to_limit_h'])}", "black", 7.5),
        (f"ISO 2631-1 Annex B: r.m.s. {day['rms_caution_zone']}; VDV {day['vdv_caution_zone']}", "black", 7.5),
    ]
    y = _lines(fig, y - 0.225, [*verdicts, *_shock_lines(document)])
    _lines(fig, min(y - 0.02, 0.16), _provenance_lines(document), step=0.0125)
    fig.savefig(png, dpi=PNG_DPI)
    fig.savefig(pdf)
    return png, pdf
