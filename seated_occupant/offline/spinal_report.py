"""The ISO 2631-5 spinal dose of a location's entry in a report (report.json, ``comfort --json``), typed.

:func:`spinal_entry` writes the ``spinal_dose`` block of the sensor location from the doses of one record:
Formula 2 (the FFT path, the reported value) with the recursive path's value beside it (the live node's
``comfort/<location>/spinal_dose``) and their difference; where there is no dose, ``spinal_dose_missing``
says why. :meth:`SpinalDoseValues.read` reads the block back (report.json's one reader,
:class:`~seated_occupant.offline.location_report.LocationReport`). The layout::

    "spinal_dose": {"standard", "location", "note", "method", "sample_rate_hz", "measured_s", "segments",
                    "peak_count", "largest_peak", "D_z", "D_zd" (with daily_exposure_h), "S_d", "R", "P",
                    "occupant": {sex, start_age_years, exposure_years, days_per_year, source},
                    "recursive": {"method", "D_z", "D_zd", "peak_count", "D_z_difference"}}

Values are ``{"value", "unit"}`` objects as the ISO 2631-1 metrics are. Light: no numpy.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant.live.parameters import PARAMETERS
from seated_occupant.live.spinal_notes import spinal_location_note

if TYPE_CHECKING:
    from seated_occupant.comfort.spinal_dose import SpinalDose
    from seated_occupant.offline._json import JsonValue, Reader

__all__ = ["OCCUPANT_SOURCE", "SPINAL_FACTS", "SpinalDoseValues", "spinal_entry", "spinal_facts"]

STANDARD = "ISO 2631-5:2018 clause 5 and Annex C, vertical axis"
#: Where the occupant defaults come from (docs/exposure.md section 3): the node's spinal_* parameters'.
OCCUPANT_SOURCE = ("defaults: the ISO 2631-5:2018 Annex C worked example ({sex}, from {b} for {n} years, {N} days a "
                   "year)").format(sex=PARAMETERS["spinal_sex"].default, b=PARAMETERS["spinal_start_age_years"].default,
                                   n=PARAMETERS["spinal_exposure_years"].default,
                                   N=PARAMETERS["spinal_days_per_year"].default)


#: What a page shows of the block: (label, path in the block, unit), every number of it.
SPINAL_FACTS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("ISO 2631-5 dose D_z", ("D_z", "value"), "m/s^2"),
    ("ISO 2631-5 daily dose D_zd", ("D_zd", "value"), "m/s^2"),
    ("D_zd daily exposure", ("D_zd", "daily_exposure_h"), "h"),
    ("ISO 2631-5 stress S_d", ("S_d", "value"), "MPa"),
    ("ISO 2631-5 risk factor R", ("R", "value"), ""),
    ("ISO 2631-5 injury probability P", ("P", "value"), ""),
    ("spinal response peaks", ("peak_count",), ""),
    ("largest spinal response peak", ("largest_peak", "value"), "m/s^2"),
    ("spinal dose sample rate", ("sample_rate_hz",), "Hz"),
    ("spinal dose measured", ("measured_s",), "s"),
    ("spinal dose segments", ("segments",), ""),
    ("Annex C start age b", ("occupant", "start_age_years"), "years"),
    ("Annex C years n", ("occupant", "exposure_years"), "years"),
    ("Annex C days per year N", ("occupant", "days_per_year"), "days"),
    ("recursive path D_z", ("recursive", "D_z", "value"), "m/s^2"),
    ("recursive path D_zd", ("recursive", "D_zd", "value"), "m/s^2"),
    ("recursive path peaks", ("recursive", "peak_count"), ""),
    ("recursive path vs Formula 2", ("recursive", "D_z_difference", "value"), ""),
)


def spinal_facts(block: Mapping[str, object]) -> list[tuple[str, tuple[str, ...], str]]:
    """The :data:`SPINAL_FACTS` that ``block`` (a ``spinal_dose`` block) holds."""
    def held(path: tuple[str, ...]) -> bool:
        node: object = block
        for key in path:
            if not isinstance(node, Mapping) or key not in node:
                return False
            node = node[key]
        return True

    return [fact for fact in SPINAL_FACTS if held(fact[1])]


def _quantity(value: float, unit: str) -> dict[str, JsonValue]:
    return {"value": value, "unit": unit}


def spinal_entry(location: str, fft: SpinalDose | None, recursive: SpinalDose | None,
                 missing: str | None) -> dict[str, JsonValue]:
    """The location entry's ``spinal_dose`` block (``location`` ``seat`` or ``floor``): ``fft`` reported,
    ``recursive`` beside it (or reported alone where there is no FFT value); ``spinal_dose_missing`` with
    ``missing`` (why) where there is neither."""
    main = fft if fft is not None else recursive
    if main is None:
        return {"spinal_dose_missing": missing or "no ISO 2631-5 dose"}
    risk, who = main.risk, main.risk.occupant
    block: dict[str, JsonValue] = {
        "standard": STANDARD, "location": location, "note": spinal_location_note(location),
        "method": main.method.value, "sample_rate_hz": main.sample_rate_hz, "measured_s": main.measured_s,
        "segments": main.segments, "peak_count": main.peak_count,
        "largest_peak": _quantity(main.largest_peak, "m/s^2"), "D_z": _quantity(main.dose, "m/s^2"),
        "D_zd": {**_quantity(main.daily_dose, "m/s^2"), "daily_exposure_h": main.daily_exposure_s / 3600.0},
        "S_d": _quantity(risk.compressive_stress_mpa, "MPa"), "R": _quantity(risk.risk_factor, "1"),
        "P": _quantity(risk.injury_probability, "1"),
        "occupant": {"sex": who.sex.value, "start_age_years": who.start_age_years,
                     "exposure_years": who.exposure_years, "days_per_year": who.days_per_year,
                     "source": OCCUPANT_SOURCE},
    }
    if fft is not None and recursive is not None:
        difference = recursive.dose / fft.dose - 1.0 if fft.dose > 0.0 else 0.0
        block["recursive"] = {"method": recursive.method.value, "D_z": _quantity(recursive.dose, "m/s^2"),
                              "D_zd": _quantity(recursive.daily_dose, "m/s^2"), "peak_count": recursive.peak_count,
                              "D_z_difference": _quantity(difference, "1")}
    return {"spinal_dose": block}


@dataclass(frozen=True)
class SpinalDoseValues:
    """A location's ``spinal_dose`` block, read (m/s^2, MPa; R, P and the difference dimensionless)."""

    location: str | None
    method: str | None
    peak_count: int | None
    dose: float  # D_z
    daily_dose: float | None  # D_zd
    compressive_stress_mpa: float | None  # S_d
    risk_factor: float | None  # R
    injury_probability: float | None  # P
    recursive_dose: float | None  # the recursive path's D_z beside the FFT's
    difference: float | None  # recursive / FFT - 1

    @classmethod
    def read(cls, block: Reader) -> SpinalDoseValues:
        """From a ``spinal_dose`` block; ``D_z`` a number or an object with its ``value``."""
        recursive = block.child("recursive")

        def value(reader: Reader | None, key: str) -> float | None:
            inner = None if reader is None else reader.child(key)
            return None if inner is None else inner.number("value")

        nested = isinstance(block.value.get("D_z"), Mapping)
        dose = block.require("D_z").required_number("value") if nested else block.required_number("D_z")
        return cls(location=block.text("location"), method=block.text("method"),
                   peak_count=block.integer("peak_count"), dose=dose, daily_dose=value(block, "D_zd"),
                   compressive_stress_mpa=value(block, "S_d"), risk_factor=value(block, "R"),
                   injury_probability=value(block, "P"), recursive_dose=value(recursive, "D_z"),
                   difference=value(recursive, "D_z_difference"))
