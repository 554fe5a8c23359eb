"""``ros2 run seated_occupant comfort FILE``: ISO 2631-1 metrics of an acceleration record (CSV).

Prints a table for people or, with ``--json``, every metric with its unit per axis and the total value.
Errors (malformed file, missing column, bad cell, unusable signal, a bad option value) exit with code 2
and one line on stderr naming the file, line and column, or the option and its value; so does an option
that does not apply to the input (a CSV-only one on a bag, a bag-only one on a CSV). Heavy modules are
imported after argument parsing so that ``--help`` stays fast.

Total value: ``a_v`` (``total_value`` in ``--json``) is printed only where it is the ISO 2631-1 total
value: a seat location (seat-surface, or seat-floor labelled as floor values) with the ISO weightings
Wd (x, y) and Wk (z). Otherwise (head, trunk, or another weighting chosen) the root-sum-square of the
weighted r.m.s. is printed labelled "not an ISO total value" with the reason (``weighted_rss`` in
``--json``, which then has no ``total_value`` and no ``comfort``).

SEAT: with ``--seat-x/--seat-y/--seat-z`` the CSV's seat-surface columns are read beside the floor's and
the field SEAT of ISO 10326-1 is printed per axis (``cli/comfort_seat.py``).
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING, Any

from seated_occupant.cli._comfort_spinal import SPINAL_OPTIONS, add_spinal_options, record_spinal_block, spinal_lines
from seated_occupant.cli._common import (
    EXIT_USAGE,
    Parser,
    cell,
    emit,
    file_argument,
    run,
    to_json,
    with_options,
)
from seated_occupant.cli.comfort_seat import SEAT_DESTS, add_seat_options, check_seat_options, seat_section, seat_table
from seated_occupant.errors import ParameterError
from seated_occupant.limits import MAX_SAMPLE_RATE_HZ, MAX_STAMP_TOLERANCE
from seated_occupant.live.parameters import PARAMETERS

if TYPE_CHECKING:
    from collections.abc import Callable

# The weighting names and location spellings of this command; checked against the library by a test.
_WEIGHTINGS = ("Wk", "Wd", "Wf", "Wc", "We", "Wb")
_LOCATIONS = {"seat-floor": "SEAT_FLOOR", "seat-surface": "SEAT_SURFACE", "head": "OCCUPANT_HEAD",
              "trunk": "OCCUPANT_TRUNK", "backrest": "BACKREST", "feet": "FEET"}
# The library arguments named in an error, as this command's options.
_OPTIONS = {"time_column": "--time-column", "sample_rate_hz": "--rate", "axis_columns": "--x/--y/--z",
            "unit": "--unit", "settle_s": "--settle"}
# Which options apply to which input (a test keeps every option in exactly one of the three).
_CSV_ONLY = ("rate", "time_column", "x", "y", "z", "unit", "stamp_tolerance", "remove_gravity", "subtract",
             "weighting_x", "weighting_y", "weighting_z", "location", "settle", *SEAT_DESTS)
_BAG_ONLY = ("topic", "sensor", "axes", "salvage", "occupant")  # the occupant model runs on a bag only
_BOTH = ("file", "exposure_hours", "running", "json", *SPINAL_OPTIONS)
_EXPOSURE = PARAMETERS["daily_exposure_h"]  # the one range of the daily exposure (the node's parameter)


def _number(*, unit: str, what: str, minimum: float, inclusive: bool,
            maximum: float = math.inf) -> Callable[[str], float]:
    """argparse type: a finite float above (or at) ``minimum``; the error names the value and its unit."""

    def parse(text: str) -> float:
        from seated_occupant import _checks  # numpy: not imported for --help

        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what}: {_checks.describe(text)}, expected a number") from None
        try:
            return _checks.within(what, value, low=minimum, low_inclusive=inclusive, high=maximum, unit=unit)
        except ParameterError as error:
            if math.isinf(value) and text.strip().lstrip("+-").lower() not in ("inf", "infinity"):
                raise argparse.ArgumentTypeError(
                    f"{what}: {_checks.describe(text)}, beyond the float range") from None
            raise argparse.ArgumentTypeError(str(error)) from None

    return parse


def _parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="comfort",
        description="ISO 2631-1 whole-body vibration metrics (a_w, MTVV, VDV, MSDV, crest factor, health and "
                    "comfort assessment) of an acceleration record in a CSV file with a header line.",
        epilog="Units: a header name may carry its unit, 'time [ms]', 'az [g]', 'Seat_Z (m/s^2)' (or time_ms, "
               "time_s): time in s or ms, acceleration in m/s^2 or g, per column; any other unit on a column read "
               "is an error, and so is a header unit that contradicts --unit. "
               "Default weightings: Wd for x and y, Wk for z (Wk on every axis for head/trunk signals). "
               "Weightings block DC, so gravity never reaches the weighted values; --remove-gravity and "
               "--subtract change the unweighted statistics only. The filters start from the mean of the first "
               "second (the whole record if shorter), so neither a gravity offset nor the first sample's noise "
               "shows as a start-up spike. The total value a_v is printed only for a seat location (seat-surface, "
               "or seat-floor as floor values) with the ISO weightings Wd, Wd, Wk; otherwise the root-sum-square "
               "of the weighted r.m.s. is printed, labelled as not an ISO total value (--json: weighted_rss "
               "instead of total_value, and no comfort reactions). Irregular time stamps are resampled "
               "(linear interpolation at the median spacing) and the report says so; drop-outs (a spacing over "
               "5 x the median) are rejected, never bridged.",
    )
    parser.add_argument("file", type=file_argument, metavar="FILE",
                        help="CSV file: a header line, a time column in s or ms "
                        "(or --rate) and one to three acceleration columns; - reads the CSV from stdin")
    source = parser.add_argument_group("reading the file")
    source.add_argument("--rate", type=_number(unit="Hz", what="sample rate", minimum=0.0, inclusive=False,
                                               maximum=MAX_SAMPLE_RATE_HZ),
                        metavar="HZ", help=f"fixed sample rate, at most {MAX_SAMPLE_RATE_HZ:g} Hz; no time column "
                                           "needed")
    source.add_argument("--time-column", metavar="NAME", help="name of the time column (s, or ms with a [ms] unit)")
    for axis in "xyz":
        source.add_argument(f"--{axis}", metavar="COLUMN", help=f"column holding the {axis} acceleration")
    source.add_argument("--unit", default=None, choices=("m/s^2", "g"),
                        help="unit of acceleration columns whose header names none (default m/s^2); it must "
                             "agree with any unit the header names")
    source.add_argument("--stamp-tolerance", type=_number(unit="", what="stamp tolerance", minimum=0.0,
                                                          inclusive=True, maximum=MAX_STAMP_TOLERANCE),
                        default=0.01, metavar="FRACTION",
                        help="stamp spacing deviation, a fraction of the median spacing, beyond which the record is "
                             f"resampled, 0 to {MAX_STAMP_TOLERANCE:g} (default 0.01)")
    source.add_argument("--remove-gravity", action="store_true", help="subtract each axis's record mean")
    source.add_argument("--subtract", action="append", default=[], metavar="AXIS=VALUE",
                        help="subtract a constant from an axis, in the file's unit of that column (header "
                             "unit, else --unit, else m/s^2), e.g. z=1 for a column in g; repeatable")
    evaluation = parser.add_argument_group("evaluation")
    for axis in "xyz":
        evaluation.add_argument(f"--weighting-{axis}", type=str.capitalize, choices=_WEIGHTINGS, metavar="W",
                                help=f"weighting of {axis}: {', '.join(_WEIGHTINGS)}")
    evaluation.add_argument("--location", default="seat-floor", choices=tuple(_LOCATIONS),
                            help="where the signal was measured (default seat-floor: reported as floor values)")
    evaluation.add_argument("--exposure-hours", type=_number(unit="h", what="daily exposure", minimum=float(
                                _EXPOSURE.low or 0.0), inclusive=True, maximum=float(_EXPOSURE.high or math.inf)),
                            default=_EXPOSURE.default, metavar="H",
                            help=f"daily exposure the record represents, for A(8) and daily VDV, "
                                 f"{_EXPOSURE.low:g} to {_EXPOSURE.high:g} h (default {_EXPOSURE.default:g})")
    evaluation.add_argument("--settle", type=_number(unit="s", what="settle time", minimum=0.0, inclusive=True),
                            default=0.0, metavar="SECONDS",
                            help="leading seconds weighted but left out of the metrics (default 0: whole record); "
                                 "must leave at least 1 s")
    evaluation.add_argument("--running", default="linear", choices=("linear", "exponential"),
                            help="running r.m.s. for MTVV: ISO 2631-1 Eq. 2 (linear, default) or Eq. 3")
    add_seat_options(parser, _number(unit="m/s^2", what="SEAT floor threshold", minimum=0.0, inclusive=False))
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    from seated_occupant.cli.comfort_bag import add_bag_options

    add_spinal_options(parser)  # ISO 2631-5 Annex C occupant (cli/_comfort_spinal.py)
    add_bag_options(parser)  # FILE may be a bag: run through the node's live pipeline (cli/comfort_bag.py)
    return parser


def _offsets(items: list[str]) -> dict[str, float]:
    """``--subtract`` values by axis, in the file's unit of that axis (scaled once the file is read)."""
    from seated_occupant import _checks

    offsets = {}
    for item in items:
        axis, _, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if axis.strip().lower() not in ("x", "y", "z") or not math.isfinite(number):
            raise ParameterError(f"--subtract: {_checks.describe(item)}, expected AXIS=VALUE with AXIS x, y or z and a "
                                 "finite number")
        offsets[axis.strip().lower()] = number
    return offsets


# Any: types from lazily imported modules (keep --help light)
def _report(record: Any, result: Any, gravity: Any) -> dict[str, Any]:
    """The record's description and the assessment's layout, merged in the order the command prints."""
    source, assessment = record.as_dict(), result.as_dict()
    axes = {axis: {"column": entry["column"], "weighting": assessment["axes"][axis]["weighting"],
                   "unit_in_file": entry["unit_in_file"], "unit_from_header": entry["unit_from_header"],
                   "metrics": assessment["axes"][axis]["metrics"],
                   "additional_methods": assessment["axes"][axis]["additional_methods"]}
            for axis, entry in source["axes"].items()}
    report = {"file": source["file"], "location": assessment["location"], "notes": assessment["notes"]}
    report.update({k: v for k, v in source.items() if k not in ("file", "axes")})
    report.update({"gravity_removal": gravity, "running_rms": assessment["running_rms"], "axes": axes})
    report.update({k: v for k, v in assessment.items() if k not in ("location", "notes", "running_rms", "axes")})
    return report


def _table(report: dict[str, Any]) -> str:  # Any: JSON/YAML-ready values of mixed types
    from seated_occupant.comfort import assessment as iso

    def zone(verdict: str | None) -> str:
        return verdict if verdict is not None else "no verdict (value not finite)"

    units = report["unit_in_file"]
    unit_text = units if isinstance(units, str) else ", ".join(f"{a} {u}" for a, u in units.items())
    if any(entry["unit_from_header"] for entry in report["axes"].values()):
        unit_text += " (from the header)"
    if report["time_unit"] == "ms":
        unit_text += "; time in ms"
    out = [f"{report['file']}: {len(report['axes'])} axis(es), {report['sample_rate_hz']:.6g} Hz, "
           f"{report['duration_s']:.6g} s ({report['n_samples']} samples), file unit {unit_text}"]
    if report["resampled"]:
        out.append(f"  irregular stamps (spread {100 * report['stamp_spread']:.3g} %, largest gap "
                   f"{report['largest_gap_s']:.4g} s): resampled by linear interpolation at the median spacing")
    out.append(f"  location: {report['location']}; " + "; ".join(report["notes"]))
    out.append(f"  running r.m.s.: {report['running_rms']}, tau 1 s; gravity removal: {report['gravity_removal']}")
    out.append("")
    head = (f"{'axis':<5}{'W':<4}{'a_w':>10}{'MTVV':>10}{'VDV':>10}{'peak':>10}{'CF':>7}{'MTVV/aw':>9}"
            f"{'VDVratio':>9}{'rms raw':>10}")
    units = f"{'':<9}{'m/s^2':>10}{'m/s^2':>10}{'m/s^1.75':>10}{'m/s^2':>10}{'':>7}{'':>9}{'':>9}{'m/s^2':>10}"
    out += [head, units]
    for axis, entry in report["axes"].items():
        m = {k: v["value"] for k, v in entry["metrics"].items()}
        out.append(f"{axis:<5}{entry['weighting'] or '-':<4}{cell(m['rms']):>10}{cell(m['mtvv']):>10}"
                   f"{cell(m['vdv']):>10}{cell(m['peak']):>10}{cell(m['crest_factor'], 3):>7}"
                   f"{cell(m['mtvv_ratio'], 3):>9}{cell(m['vdv_ratio'], 3):>9}"
                   f"{cell(m['unweighted_rms_about_mean']):>10}")
    for axis, entry in report["axes"].items():
        if entry["additional_methods"]:
            out.append(f"  {axis}: additional methods apply ({'; '.join(entry['additional_methods'])})")
    out.append("")
    if "total_value" in report:
        total = report["total_value"]
        used = ", ".join(f"{a} {w}" for a, w in total["weightings"].items())
        factors = "1" if set(total["k"].values()) == {1.0} else ", ".join(f"{a} {k:g}" for a, k in total["k"].items())
        out.append(f"total value a_v (k = {factors}; {used}): {cell(total['value'])} m/s^2")
    else:
        rss = report["weighted_rss"]
        out.append(f"RSS of the weighted r.m.s.: {cell(rss['value'])} m/s^2, not an ISO total value ({rss['reason']})")
    if "motion_sickness" in report:
        out.append(f"MSDV z (Wf): {cell(report['motion_sickness']['msdv']['value'])} m/s^1.5")
    if "comfort" in report:
        out.append(f"comfort: {', '.join(report['comfort']['reactions'])}")
    if "health" in report:
        h = report["health"]
        low, high = h["iso_caution_zone_rms"]["bounds"]
        k_text = ", ".join(f"{a} {k:g}" for a, k in h["k"].items())
        out.append(f"health (k = {k_text}; exposure {h['exposure_h']:g} h): governing axis {h['governing_axis']}")
        vdv_low, vdv_high = h["iso_caution_zone_vdv"]["bounds"]
        out.append(f"  A(8) {cell(h['a8']['value'])} m/s^2: {zone(h['a8_eu_2002_44'])} "
                   f"(EU 2002/44/EC: {iso.EU_A8_ACTION:g} / {iso.EU_A8_LIMIT:g})")
        out.append(f"  daily VDV {cell(h['daily_vdv']['value'])} m/s^1.75 ({h['daily_vdv_axis']}): "
                   f"{zone(h['vdv_eu_2002_44'])} (EU: {iso.EU_VDV_ACTION:g} / {iso.EU_VDV_LIMIT:g})")
        out.append(f"  ISO 2631-1 Annex B: r.m.s. {zone(h['iso_caution_zone_rms']['zone'])} ({low:.3g}-{high:.3g} "
                   f"m/s^2 at {h['exposure_h']:g} h); VDV {zone(h['iso_caution_zone_vdv']['zone'])} "
                   f"({vdv_low:g}-{vdv_high:g} m/s^1.75)")
    from seated_occupant.offline._json import Reader
    from seated_occupant.offline.spinal_report import SpinalDoseValues

    block = report.get("spinal_dose")
    values = None if block is None else SpinalDoseValues.read(Reader(block, source="comfort", where="spinal_dose"))
    out += spinal_lines(values, report.get("spinal_dose_missing"))
    return "\n".join(out)


def _inapplicable(parser: argparse.ArgumentParser, args: argparse.Namespace, bag: bool) -> str | None:
    """The first option given that does not apply to the input (a CSV-only one on a bag, or the reverse)."""
    for action in parser._actions:  # noqa: SLF001 - argparse has no public list of its options
        given = action.dest in vars(args) and getattr(args, action.dest) != action.default
        if given and action.dest in (_CSV_ONLY if bag else _BAG_ONLY):
            kind = "a CSV record, not to a bag" if bag else "a bag, not to a CSV record"
            return f"{action.option_strings[0]} applies to {kind} ({args.file})"
    return None


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 success, 1 output not written, 2 unusable input, 130 SIGINT)."""
    parser = _parser()
    args = parser.parse_args(argv)
    return run("comfort", lambda: _main(args, parser))


def _main(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from seated_occupant.cli.comfort_bag import is_bag, main_bag

    bag = is_bag(args.file)
    wrong = _inapplicable(parser, args, bag)
    if wrong is not None:
        print(f"comfort: error: {wrong}", file=sys.stderr)
        return EXIT_USAGE
    if bag:
        return main_bag(args)
    from seated_occupant.cli.comfort_seat import read_csv
    from seated_occupant.comfort.assessment import Axis, MeasurementLocation, assess_record
    from seated_occupant.comfort.metrics import RunningRmsMethod
    from seated_occupant.comfort.weighting import parse_weighting
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.io.records import AccelerationUnit, remove_offsets

    try:
        check_seat_options(args)
        unit = AccelerationUnit.parse(args.unit) if args.unit is not None else None
        given_offsets = _offsets(args.subtract)
        mapping = {Axis(a): getattr(args, a) for a in "xyz" if getattr(args, a) is not None}
        options = {"sample_rate_hz": args.rate, "time_column": args.time_column, "axis_columns": mapping or None,
                   "unit": unit, "stamp_tolerance": args.stamp_tolerance}
        stdin = sys.stdin.buffer.read() if args.file == "-" else None
        record = read_csv(args.file, stdin, options)

        def constants(read: Any, every: bool) -> dict[Any, float]:  # --subtract, each in its column's unit
            return {Axis(a): v * read.units.get(Axis(a), AccelerationUnit.MPS2).to_mps2
                    for a, v in given_offsets.items() if every or Axis(a) in read.axes}

        def shift(read: Any, *, every: bool = True) -> Any:  # the constants, then the mean
            if args.remove_gravity or given_offsets:
                return remove_offsets(read, mean=args.remove_gravity, constants=constants(read, every))
            return read

        record = shift(record)
        weightings = {Axis(a): parse_weighting(getattr(args, f"weighting_{a}")) for a in "xyz"
                      if getattr(args, f"weighting_{a}")}

        def assess(read: Any, location: Any, *, every: bool = True) -> dict[str, Any]:
            offsets = constants(read, every)
            gravity: Any = "record mean" if args.remove_gravity else "none"
            if offsets:
                gravity = {**{a.value: f"{v:g} m/s^2" for a, v in offsets.items()},
                           **({"then": "record mean"} if args.remove_gravity else {})}
            try:
                result = assess_record(read.axes, read.sample_rate_hz, location=location, weightings=weightings,
                                       exposure_s=args.exposure_hours * 3600.0,
                                       running_method=RunningRmsMethod(args.running), settle_s=args.settle)
            except SeatedOccupantError as error:
                raise type(error)(f"{read.source}: {error}", parameters=error.parameters) from None
            return _report(read, result, gravity)

        report = assess(record, MeasurementLocation[_LOCATIONS[args.location]])
        report.update(record_spinal_block(record, args.location, args))
        report.update(seat_section(args, record, stdin, options, lambda read, at: assess(read, at, every=False),
                                   lambda read: shift(read, every=False)))
        text = to_json(report) if args.json else _table(report) + seat_table(report, _table)
    except SeatedOccupantError as error:
        print(f"comfort: error: {with_options(str(error), error.parameters, _OPTIONS)}", file=sys.stderr)
        return EXIT_USAGE
    return emit("comfort", text)


if __name__ == "__main__":
    sys.exit(main())
