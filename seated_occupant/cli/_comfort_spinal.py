"""The comfort command's ISO 2631-5 part: the Annex C occupant options, the dose of a CSV record, the text lines.

A CSV record's vertical axis at the seat (``--location seat-surface``, or ``seat-floor`` labelled floor)
gets the ``spinal_dose`` block of report.json (:func:`~seated_occupant.offline.spinal_report.spinal_entry`):
Formula 2 over the whole record (``--settle`` does not apply: the dose's own conditioning starts from the
first second's mean), the recursive path's value beside it. A bag gets it from the pipeline
(``comfort_bag``); both print it with :func:`spinal_lines`.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import cell
from seated_occupant.live.parameters import PARAMETERS
from seated_occupant.live.spinal_notes import spinal_location_note

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.offline.spinal_report import SpinalDoseValues

__all__ = ["SPINAL_OPTIONS", "add_spinal_options", "record_spinal_block", "settings_changes", "spinal_lines"]

#: The options' destinations, which apply to a CSV record and to a bag alike.
SPINAL_OPTIONS = ("sex", "start_age", "years", "days_per_year")
_PARAMETER = {"sex": "spinal_sex", "start_age": "spinal_start_age_years", "years": "spinal_exposure_years",
              "days_per_year": "spinal_days_per_year"}
_LABELS = {"seat-surface": "seat", "seat-floor": "floor"}


def add_spinal_options(parser: argparse.ArgumentParser) -> None:
    """``--sex``, ``--start-age``, ``--years``, ``--days-per-year``: the node's ``spinal_*`` parameters."""
    group = parser.add_argument_group("ISO 2631-5 Annex C occupant (defaults: the standard's worked example, "
                                      "docs/exposure.md section 3)")
    spec = PARAMETERS["spinal_sex"]
    group.add_argument("--sex", choices=spec.choices, default=spec.default,
                       help=f"selects the Annex C constants (default {spec.default})")
    for dest, flag, meaning in (("start_age", "--start-age", "age at the start of exposure, b"),
                                ("years", "--years", "years of exposure, n"),
                                ("days_per_year", "--days-per-year", "exposure days per year, N")):
        spec = PARAMETERS[_PARAMETER[dest]]
        group.add_argument(flag, dest=dest, type=_in_range(_PARAMETER[dest]), default=spec.default, metavar="N",
                           help=f"{meaning}, an integer in {spec.range_text} {spec.unit} (default {spec.default})")


def _in_range(name: str) -> Callable[[str], int]:
    """argparse type: an integer within the node parameter ``name``'s range (one range for both); the error
    names the value as typed, so that a CSV record (which may have no dose to compute) refuses it too."""
    spec = PARAMETERS[name]
    expected = f"expected an integer in {spec.range_text} {spec.unit}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer, {expected}") from None
        if (spec.low is not None and value < spec.low) or (spec.high is not None and value > spec.high):
            raise argparse.ArgumentTypeError(f"{text!r} is out of range, {expected}")
        return value

    return parse


def settings_changes(args: argparse.Namespace) -> dict[str, Any]:  # Any: parameter values of mixed types
    """The options as the pipeline's ``spinal_*`` settings."""
    return {_PARAMETER[dest]: getattr(args, dest) for dest in SPINAL_OPTIONS}


# Any: the record type of the lazily imported io.records (keep --help light)
def record_spinal_block(record: Any, location: str, args: argparse.Namespace) -> dict[str, Any]:
    """The ``spinal_dose`` block (or ``spinal_dose_missing``) of a CSV record measured at ``location``."""
    from seated_occupant.comfort.axes import Axis
    from seated_occupant.comfort.spinal_dose import SpinalMethod, record_spinal_dose
    from seated_occupant.comfort.spinal_response import MIN_SAMPLE_RATE_HZ
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.offline.spinal_report import spinal_entry

    label = _LABELS.get(location)
    if label is None:
        return spinal_entry("", None, None, f"ISO 2631-5 applies at the seat surface (or the floor, labelled), "
                                            f"not at the {location}")
    if Axis.Z not in record.axes:
        return spinal_entry(label, None, None, "no vertical (z) axis in the record")
    rate = float(record.sample_rate_hz)
    if rate < MIN_SAMPLE_RATE_HZ:
        return spinal_entry(label, None, None, f"no spinal dose at {rate:.6g} Hz: ISO 2631-5 needs at least "
                                               f"{MIN_SAMPLE_RATE_HZ:g} Hz (its 80 Hz band limit)")
    settings = LiveSettings(daily_exposure_h=args.exposure_hours, **settings_changes(args))
    options = {"occupant": settings.spinal_occupant(), "daily_exposure_s": args.exposure_hours * 3600.0}
    z = record.axes[Axis.Z]
    fft = record_spinal_dose(z, rate, method=SpinalMethod.FFT, **options)
    recursive = record_spinal_dose(z, rate, method=SpinalMethod.RECURSIVE, **options)
    return spinal_entry(label, fft, recursive, None)


def spinal_lines(values: SpinalDoseValues | None, missing: str | None) -> list[str]:
    """The dose as the command's text: D_z, D_zd, S_d, R, P, the peaks and the method (or why none)."""
    if values is None:
        return [] if missing is None else [f"ISO 2631-5 spinal dose: none ({missing})"]

    where = spinal_location_note(values.location)
    lines = [f"ISO 2631-5 spinal dose ({where}; {values.method}): D_z {cell(values.dose)} m/s^2, "
             f"{values.peak_count} peaks; D_zd {cell(values.daily_dose)} m/s^2; S_d "
             f"{cell(values.compressive_stress_mpa)} MPa; R {cell(values.risk_factor, 3)}, "
             f"P {cell(values.injury_probability, 3)}"]
    if values.recursive_dose is not None:
        lines.append(f"  recursive path (the live node's): D_z {cell(values.recursive_dose)} m/s^2, "
                     f"{cell(100 * (values.difference or 0.0), 2)} % from Formula 2")
    return lines
