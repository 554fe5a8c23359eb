"""``ros2 run seated_occupant exposure``: one operator's working day over several operations, and its sheet.

    exposure day.csv --out out/day
    exposure drive_a:2h drive_b:30min out/p/drive_c/report.json:1.5h --out out/day

Writes into ``--out`` (the package's output-folder rule: a folder of its own is replaced whole, a folder of
the user's only with ``--force`` and then beside the user's files): ``exposure.json`` (the day, each
operation, the shock dose, provenance), the sheet as ``exposure.html``, ``exposure.png`` and
``exposure.pdf`` (one A4 page). Bad input (a duration of 0 or over 24 h, an operation that cannot be
measured, mixed sensor locations) exits 2 with one line naming the operation; SIGINT exits 130.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import (
    EXIT_OUTPUT,
    EXIT_USAGE,
    Parser,
    emit,
    file_argument,
    path_argument,
    run,
    to_json,
)
from seated_occupant.live.parameters import PARAMETERS
from seated_occupant.names import topic_option

if TYPE_CHECKING:
    import argparse

OUTPUT_FILES = ("exposure.json", "exposure.html", "exposure.png", "exposure.pdf")
# The Annex C defaults of the node's spinal_* parameters (the table loads no numerics, so --help stays light;
# a test keeps them equal to SpinalOccupant's)
_SPINAL_DEFAULTS = {option: PARAMETERS[f"spinal_{name}"].default for option, name in
                    (("sex", "sex"), ("start_age", "start_age_years"), ("years", "exposure_years"),
                     ("days_per_year", "days_per_year"))}


def _parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="exposure",
        description="Daily whole-body vibration exposure of one operator over the day's operations: A(8) per axis "
                    "and the EU basis, daily VDV, HSE exposure points, time to the action and limit values, the "
                    "ISO 2631-1 Annex B zone and the ISO 2631-5 daily shock dose with its Annex C risk; written as "
                    "exposure.json and an exposure sheet (HTML, PNG, PDF).",
        epilog="A day file has a header line (recording,duration and optionally name, location, topic, "
               "days_per_year, time_column, rate_hz, x_column, y_column, z_column; lines starting with # are "
               "comments); the recording is a bag, a CSV record or a process report.json, relative to the day "
               "file. Durations: 2h, 1.5h, 30min, 5400s (more than 0, at most 24 h; 1:30 is refused). On the "
               "command line RECORDING:DURATION takes bags and report.json files. See docs/exposure.md.")
    parser.add_argument("operations", nargs="+", type=file_argument,
                        metavar="DAY_FILE | RECORDING:DURATION",
                        help="a day file (day.csv), or one RECORDING:DURATION per operation")
    parser.add_argument("--out", "--output", dest="out", type=path_argument, required=True,
                        help="folder for the outputs (replaced whole if this package made it or it is empty)")
    parser.add_argument("--force", action="store_true",
                        help="write into a folder of yours, beside its files (a file of yours with an output's name "
                             "is refused, never replaced)")
    reading = parser.add_argument_group("measurements")
    reading.add_argument("--location", choices=("seat-surface", "seat-floor"), default=None,
                         help="where the sensors of bags and CSV records were, unless the day file says (default: "
                              "of a bag with the standard sensor topics, its seat surface /seat_imu where it has "
                              "one, else its floor /imu; seat-floor otherwise; the directive assesses the seat "
                              "surface); of such a bag it picks the topic")
    reading.add_argument("--topic", type=topic_option,
                         help="acceleration topic of every bag, unless the day file says (default: the "
                              "bag's only IMU)")
    sheet = parser.add_argument_group("the sheet's heading (free text)")
    for name, what in (("operator", "the operator"), ("machine", "the machine or vehicle"),
                       ("date", "the day assessed"), ("measured-at", "the measurement location, in words"),
                       ("instrument", "the instrument (sensor, logger, calibration)")):
        sheet.add_argument(f"--{name}", default="", metavar="TEXT", help=what)
    spinal = parser.add_argument_group("ISO 2631-5 Annex C occupant (defaults: the standard's worked example)")
    spinal.add_argument("--sex", choices=("male", "female"), default=None,
                        help=f"selects the Annex C constants (default {_SPINAL_DEFAULTS['sex']})")
    spinal.add_argument("--start-age", type=int, default=None, metavar="YEARS",
                        help=f"age at the start of exposure, b (default {_SPINAL_DEFAULTS['start_age']})")
    spinal.add_argument("--years", type=int, default=None, metavar="N",
                        help=f"years of exposure, n (default {_SPINAL_DEFAULTS['years']})")
    spinal.add_argument("--days-per-year", type=int, default=None, metavar="N",
                        help="exposure days a year, N (default: the day file's days_per_year, else "
                             f"{_SPINAL_DEFAULTS['days_per_year']})")
    parser.add_argument("--json", action="store_true", help="print exposure.json instead of the summary")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 done, 1 output not written, 2 unusable input, 130 SIGINT)."""
    args = _parser().parse_args(argv)
    return run("exposure", lambda: _main(args))


def _plan(args: argparse.Namespace) -> Any:  # Any: types from lazily imported modules (keep --help light)
    from seated_occupant.io.day_plan import plan_from_words, read_day_file

    words = args.operations
    if len(words) == 1 and (":" not in words[0] or Path(words[0]).is_file()):
        return read_day_file(words[0])
    return plan_from_words(words)


# Any: types from lazily imported modules (keep --help light)
def _occupant(args: argparse.Namespace, plan: Any) -> Any:
    from seated_occupant.comfort.spinal_risk import SpinalOccupant
    from seated_occupant.errors import ParameterError

    days = args.days_per_year
    if days is not None and plan.days_per_year is not None and days != plan.days_per_year:
        raise ParameterError(f"--days-per-year {days}: the day file {plan.source} says {plan.days_per_year}; give "
                             "one of them")
    chosen = {"sex": args.sex, "start_age_years": args.start_age, "exposure_years": args.years,
              "days_per_year": days if days is not None else plan.days_per_year}
    try:
        return SpinalOccupant(**{k: v for k, v in chosen.items() if v is not None})
    except ParameterError as error:  # the library names its fields; the user typed the options
        given = [f"{flag} {value}" for flag, value in (("--start-age", args.start_age), ("--years", args.years),
                                                        ("--days-per-year", days)) if value is not None]
        raise ParameterError(f"{', '.join(given)}: {error}" if given else str(error)) from None


def _summary(document: dict[str, Any], target: Path) -> str:  # Any: JSON/YAML-ready values of mixed types
    day = document["day"]
    lines = [f"{len(document['operations'])} operation(s), {day['total_h']:.4g} h at the {document['location']}",
             *(f"  {line}" for line in document["notes"] + [f"warning: {w}" for w in document["warnings"]]),
             f"A(8) {day['daily_a8']:.3g} m/s^2 (axis {day['governing_axis']}, {day['daily_points']:.3g} points): "
             f"{day['a8_zone']}",
             f"daily VDV {day['daily_vdv']:.3g} m/s^1.75 (axis {day['governing_vdv_axis']}): {day['vdv_zone']}"]
    spinal = document["spinal"]
    if spinal is not None:
        lines.append(f"ISO 2631-5: D_zd {spinal['daily_dose']:.4g} m/s^2, R {spinal['risk_factor']:.3g}, "
                     f"P {spinal['injury_probability']:.3g}")
    lines.append("wrote " + ", ".join(str(target / name) for name in OUTPUT_FILES))
    return "\n".join(lines)


def _main(args: argparse.Namespace) -> int:
    import json

    from seated_occupant.errors import OutputFolderError, SeatedOccupantError
    from seated_occupant.io.outdir import check_output_folder

    target: Path = args.out
    try:
        check_output_folder(target, force=args.force, names=OUTPUT_FILES)
    except OutputFolderError as error:
        print(f"exposure: {error}", file=sys.stderr)
        return EXIT_USAGE
    try:
        from seated_occupant.analysis.exposure_day import LOCATION_OF, SheetDetails, exposure_day

        plan = _plan(args)
        if args.topic is not None:
            from dataclasses import replace

            plan = replace(plan, operations=tuple(op if op.topic else replace(op, topic=args.topic)
                                                  for op in plan.operations))
        details = SheetDetails(operator=args.operator, machine=args.machine, date=args.date,
                               measurement_location=args.measured_at, instrument=args.instrument)
        options = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k != "json"}
        day = exposure_day(plan, location=LOCATION_OF[args.location] if args.location else None, details=details,
                           occupant=_occupant(args, plan), options=options)
    except SeatedOccupantError as error:
        print(f"exposure: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    text = to_json(day.as_dict())
    document = json.loads(text)  # the sheet is drawn from exposure.json as written (nulls for no limit reached)
    from seated_occupant import __version__
    from seated_occupant.analysis.exposure_figure import write_sheet_figure
    from seated_occupant.analysis.exposure_sheet import sheet_page
    from seated_occupant.io.outdir import OutputFolder

    try:
        with OutputFolder(target, tool="exposure", version=__version__, force=args.force,
                          owned_names=OUTPUT_FILES) as staging:
            (staging / "exposure.json").write_text(text + "\n", encoding="utf-8")
            sheet_page(document).write(staging / "exposure.html")
            write_sheet_figure(document, staging / "exposure.png", staging / "exposure.pdf")
    except OutputFolderError as error:
        print(f"exposure: {error}", file=sys.stderr)
        return EXIT_OUTPUT
    except OSError as error:
        print(f"exposure: cannot write into {str(target)!r}: {error.strerror or error}", file=sys.stderr)
        return EXIT_OUTPUT
    return emit("exposure", text if args.json else _summary(document, target))


if __name__ == "__main__":
    sys.exit(main())
