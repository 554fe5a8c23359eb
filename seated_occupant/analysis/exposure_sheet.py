"""The exposure sheet as a self-contained HTML page (htmlpage), built from exposure.json's document.

One source: every number on the page is a :class:`~seated_occupant.htmlpage.Value` keyed by its path in
the document (``day.a8.z``), so a test compares the page with exposure.json. The page prints on one A4
page (:attr:`~seated_occupant.htmlpage.PrintLayout.ONE_PAGE`); the PNG and PDF of the same sheet are
drawn by :mod:`~seated_occupant.analysis.exposure_figure`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from seated_occupant.htmlpage import (
    Cell,
    Column,
    Facts,
    Notice,
    Page,
    Paragraph,
    PrintLayout,
    Provenance,
    Section,
    Table,
    Tone,
    Value,
    Verdict,
    join_key,
)
from seated_occupant.offline.verdicts import verdict_tone

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["AXES", "TITLE", "sheet_page"]

TITLE = "Whole-body vibration: daily exposure"
AXES = ("x", "y", "z")
def _details(document: Mapping[str, Any]) -> Facts:  # Any: JSON/YAML-ready values of mixed types
    labels = {"operator": "operator", "machine": "machine", "date": "date",
              "measurement_location": "measurement location", "instrument": "instrument"}
    items: list[tuple[str, Cell]] = [(label, Value(document["sheet"][k], join_key("sheet", k))
                                      if document["sheet"][k] else "not given") for k, label in labels.items()]
    items.append(("sensor at", Value(document["location"], "location")))
    items.append(("time exposed in the day", Value(document["day"]["total_h"], "day.total_h", unit="h")))
    return Facts(items)


def _operations(document: Mapping[str, Any]) -> Table:  # Any: JSON/YAML-ready values of mixed types
    axes = [a for a in AXES if a in document["day"]["a8"]]
    governing = document["day"]["governing_axis"]
    columns: list[str | Column] = ["operation", Column("time", "h"), Column("measured", "s")]
    columns += [Column(f"a_w {a}", "m/s^2") for a in axes] + [Column(f"VDV {a}", "m/s^1.75") for a in axes]
    columns += [Column(f"A(8) part {governing}", "m/s^2"), Column(f"points {governing}"), Column("D_z", "m/s^2")]
    rows = []
    for i, op in enumerate(document["operations"]):
        def key(*path: str | int, index: int = i) -> str:
            return join_key("operations", index, *path)

        cells: list[Cell] = [Value(op["name"], key("name")), Value(op["exposure_h"], key("exposure_h")),
                             Value(op["measured_s"], key("measured_s"))]
        cells += [Value(op["a_w"][a], key("a_w", a)) for a in axes] + [Value(op["vdv"][a], key("vdv", a)) for a in axes]
        cells += [Value(op["partial_a8"][governing], key("partial_a8", governing)),
                  Value(op["points"][governing], key("points", governing)),
                  Value(op["spinal_dose"], key("spinal_dose"))]
        rows.append(cells)
    return Table(columns, rows)


def _day(document: Mapping[str, Any]) -> list[Any]:  # Any: JSON/YAML-ready values of mixed types
    day = document["day"]
    axes = [a for a in AXES if a in day["a8"]]
    table = Table(["axis", Column("A(8)", "m/s^2"), Column("points"), Column("daily VDV", "m/s^1.75")],
                  [[a, Value(day["a8"][a], join_key("day", "a8", a)),
                    Value(day["points"][a], join_key("day", "points", a)),
                    Value(day["vdv"][a], join_key("day", "vdv", a))] for a in axes])
    facts = Facts([
        ("A(8), EU basis", Value(day["daily_a8"], "day.daily_a8", unit="m/s^2")),
        ("governing axis (A(8))", Value(day["governing_axis"], "day.governing_axis")),
        ("A(8) against 0.5 / 1.15", Verdict(verdict_tone(day["a8_zone"]), day["a8_zone"], "day.a8_zone")),
        ("exposure points", Value(day["daily_points"], "day.daily_points")),
        ("daily VDV", Value(day["daily_vdv"], "day.daily_vdv", unit="m/s^1.75")),
        ("governing axis (VDV)", Value(day["governing_vdv_axis"], "day.governing_vdv_axis")),
        ("VDV against 9.1 / 21", Verdict(verdict_tone(day["vdv_zone"]), day["vdv_zone"], "day.vdv_zone")),
        ("time to the action value (A(8), this mix)", Value(day["time_to_action_h"], "day.time_to_action_h", unit="h")),
        ("time to the limit value (A(8), this mix)", Value(day["time_to_limit_h"], "day.time_to_limit_h", unit="h")),
        ("ISO 2631-1 Annex B (r.m.s.)", Verdict(verdict_tone(day["rms_caution_zone"]), day["rms_caution_zone"],
                                                "day.rms_caution_zone")),
        ("ISO 2631-1 Annex B (VDV)", Verdict(verdict_tone(day["vdv_caution_zone"]), day["vdv_caution_zone"],
                                             "day.vdv_caution_zone")),
    ])
    return [table, facts]


def _shock(document: Mapping[str, Any]) -> list[Any]:  # Any: JSON/YAML-ready values of mixed types
    spinal = document["spinal"]
    if spinal is None:
        return [Paragraph("No operation has an ISO 2631-5 dose (a recording at 160 Hz or more with a vertical axis "
                          "is needed).")]
    occupant = spinal["occupant"]
    return [Facts([
        ("daily dose D_zd (Formula 5)", Value(spinal["daily_dose"], "spinal.daily_dose", unit="m/s^2")),
        ("compressive stress S_d", Value(spinal["compressive_stress_mpa"], "spinal.compressive_stress_mpa",
                                         unit="MPa")),
        ("risk factor R (Annex C)", Value(spinal["risk_factor"], "spinal.risk_factor")),
        ("injury probability P", Value(spinal["injury_probability"], "spinal.injury_probability")),
        ("occupant", Value(occupant["sex"], "spinal.occupant.sex")),
        ("age at the start", Value(occupant["start_age_years"], "spinal.occupant.start_age_years", unit="years")),
        ("years of exposure", Value(occupant["exposure_years"], "spinal.occupant.exposure_years")),
        ("days a year", Value(occupant["days_per_year"], "spinal.occupant.days_per_year")),
    ])]


def sheet_page(document: Mapping[str, Any]) -> Page:  # Any: JSON/YAML-ready values of mixed types
    """The sheet of an exposure.json ``document`` (ExposureDay.as_dict, as written)."""
    notices = [Notice(Tone.BAD, line) for line in document["notes"]]
    notices += [Notice(Tone.CAUTION, line) for line in document["warnings"]]
    return Page(TITLE, [
        *notices,
        Section("Operator and measurement", [_details(document)]),
        Section("Operations of the day", [_operations(document)]),
        Section("Daily exposure (Directive 2002/44/EC, ISO 2631-1)", _day(document)),
        Section("Shock dose (ISO 2631-5)", _shock(document)),
        Provenance(document["provenance"]),
    ], subtitle=document["sheet"]["date"] or "", print_layout=PrintLayout.ONE_PAGE)
