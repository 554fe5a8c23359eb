"""``analyze SUBCOMMAND``: the paper's analyses of the occupant model, as PNG figures and JSON.

    ros2 run seated_occupant analyze modes|frf|sweep|posture|stiffness|veering|identify [options]

Each subcommand writes ``<subcommand>.json`` (numbers and provenance) and its PNG figures into
``--out DIR`` (default ``out/analyze/<subcommand>``), replacing that folder only if this package wrote it
(or it is empty; anything else needs ``--force``), and prints a summary, or the JSON with ``--json``.
The default occupant is the paper's model: the shipped occupant file with a fixed backrest.

Exit codes: 0 done; 1 a solver or fit failed (nothing written); 2 bad input or output folder (one line
naming the thing and its value); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.analysis import budget
from seated_occupant.cli._common import Parser, file_argument, occupant_argument, path_argument
from seated_occupant.errors import ParameterError
from seated_occupant.names import topic_option
from seated_occupant.occupant.shipped import SHIPPED_OCCUPANTS

if TYPE_CHECKING:
    from collections.abc import Callable

_SUBCOMMANDS = ("modes", "frf", "sweep", "posture", "stiffness", "veering", "identify")


def _number_list(*, unit: str, what: str, positive: bool = True) -> Callable[[str], list[float]]:
    """argparse type: comma-separated finite numbers (positive unless told), error naming the value."""
    def parse(text: str) -> list[float]:
        try:
            values = [float(v) for v in text.split(",") if v.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers ({what}, {unit})"
                                             ) from None
        if not values or not all(math.isfinite(v) and (v > 0 or not positive) for v in values):
            raise argparse.ArgumentTypeError(f"{text!r}: {what} must be finite{' and > 0' if positive else ''} {unit}")
        return values
    return parse


def _positive(*, unit: str, what: str, integer: bool = False) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if integer else 'a number'} ({what})"
                                             ) from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"{text!r}: {what} must be finite and > 0 {unit}".rstrip())
        return value
    return parse


def _parser() -> argparse.ArgumentParser:
    common = Parser(add_help=False)
    common.add_argument("--occupant", default=None, type=occupant_argument, metavar="FILE_OR_NAME",
                        help="occupant YAML file or shipped occupant (" + ", ".join(SHIPPED_OCCUPANTS) + "; default: "
                        "bae_kang_2018 with a fixed backrest, the paper's model)")
    common.add_argument("--backrest", choices=("fixed", "moving"), default=None,
                        help="override the occupant's backrest option")
    common.add_argument("--out", type=path_argument, default=None,
                        help="output folder (default out/analyze/SUBCOMMAND)")
    common.add_argument("--json", action="store_true", help="print the JSON document instead of the summary")
    common.add_argument("--force", action="store_true",
                        help="write into the output folder even if this package did not make it (its files stay)")
    common.add_argument("--no-plots", action="store_true", help="write the JSON only")
    parser = Parser(prog="analyze", description="The analyses of Bae & Kang (2018) on the occupant model, "
                     "with PNG figures and JSON.",
                     epilog="Each subcommand writes SUBCOMMAND.json and its PNG figures into --out (default "
                     "out/analyze/SUBCOMMAND), replacing a folder only if this package wrote it (or it is empty) "
                     "unless --force. Exit codes: 0 done, 1 solver or fit failed (nothing written), 2 bad input, "
                     "130 interrupted. 'analyze SUBCOMMAND --help' lists its options.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND", parser_class=Parser)
    sub.add_parser("modes", parents=[common], help="natural frequencies, damping, energy shares, mode shapes (Fig. 3)")
    frf = sub.add_parser("frf", parents=[common], help="linear frequency responses, both backrests (Fig. 4)")
    frf.add_argument("--outputs", default=None, help="comma-separated outputs (default all): head_vertical "
                     "(STH), head_fore_aft, head_pitch, trunk_vertical, trunk_fore_aft, trunk_pitch, hip_vertical, "
                     "hip_fore_aft")
    frf.add_argument("--max-frequency", type=_positive(unit="Hz", what="highest frequency"), default=20.0,
                     help=f"highest frequency, Hz (default 20; {budget.FRF_START_HZ + budget.FRF_STEP_HZ:g} to "
                     f"{budget.FRF_MAX_FREQUENCY_HZ:g}: the curve runs from {budget.FRF_START_HZ:g} Hz in "
                     f"{budget.FRF_STEP_HZ:g} Hz steps)")
    frf.add_argument("--reference", choices=("iso5982",), default=None,
                     help="draw this reference STH beside the occupant's (iso5982: the ISO 5982:2001 mean, upright, "
                     "no backrest) and add it to the JSON")
    sweep = sub.add_parser("sweep", parents=[common], help="nonlinear stepped-sine response up and down (Figs. 9-10)")
    sweep.add_argument("--amplitudes", type=_number_list(unit="mm", what="floor amplitudes"), default=[3, 6, 9, 12],
                       help=f"floor displacement amplitudes, mm (default 3,6,9,12; at most "
                       f"{budget.SWEEP_MAX_AMPLITUDES}, each up to {budget.SWEEP_MAX_AMPLITUDE_M * 1000:g} mm)")
    sweep.add_argument("--frequencies", type=_number_list(unit="Hz", what="low,high,step"), default=[0.1, 5.0, 0.1],
                       help=f"low,high,step in Hz (default 0.1,5,0.1; at most {budget.SWEEP_MAX_STEPS} steps)")
    sweep.add_argument("--dwell", type=_positive(unit="s", what="dwell per step"), default=50.0,
                       help=f"seconds at each frequency step (default 50, the paper's; at most "
                       f"{budget.SWEEP_MAX_DWELL_S:g}); the whole study, every amplitude up and down, at most "
                       f"{budget.SWEEP_MAX_SIMULATED_S:g} s simulated")
    sweep.add_argument("--measure", type=_positive(unit="s", what="measurement window"), default=None,
                       help="seconds at the end of each step the amplitude is fitted over (default dwell/5, >= 2)")
    sweep.add_argument("--seat-preload", choices=("equal_compression", "unstressed_at_posture"), default=None,
                       help="free-length choice (default: the occupant's)")
    sweep.add_argument("--contact-model", choices=("clipped_force", "gap", "bilateral"), default=None,
                       help="seat-pan contact law (default: the occupant's)")
    sweep.add_argument("--workers", type=_positive(unit="", what="worker processes", integer=True), default=None,
                       help="processes (default and limit: one per core; at most one per amplitude)")
    posture = sub.add_parser("posture", parents=[common], help="natural frequencies against posture angles (Fig. 5)")
    posture.add_argument("--step", type=_positive(unit="deg", what="angle step"), default=None,
                         help="angle step, deg (default 1 for the seat pan, 2 for backrest and head; at most "
                         f"{budget.MAX_LINEAR_ANALYSES} linear analyses in all, a step of about 0.0044 deg)")
    stiffness = sub.add_parser("stiffness", parents=[common], help="natural frequencies against stiffness (Fig. 6)")
    stiffness.add_argument("--points", type=_positive(unit="", what="points per stiffness", integer=True), default=61,
                           help="factors from 1/1000 to 2 per stiffness, logarithmic (default 61; at most "
                           f"{_largest(budget.stiffness_analyses)})")
    veering = sub.add_parser("veering", parents=[common],
                             help="modes 4 and 5 over k2 and kt2, veering index (Figs. 7-8)")
    veering.add_argument("--points", type=_positive(unit="", what="grid points per axis", integer=True), default=61,
                         help="grid points per axis, 1/1000 to 2 x baseline, linear (default 61; at most "
                         f"{_largest(budget.veering_analyses)})")
    _identify_parser(sub, common)
    return parser


def _identify_parser(sub: Any, common: Parser) -> None:  # Any: argparse's subparsers type is private
    identify = sub.add_parser("identify", parents=[common],
                              help="fit stiffness and damping to target frequencies and an STH curve (Eqs. 10-13)")
    source = identify.add_mutually_exclusive_group()
    source.add_argument("--target", type=file_argument, default=None, metavar="CSV_OR_NAME",
                        help="target STH curve: CSV with frequency (Hz), magnitude and optional phase columns, or "
                        "iso5982 (built in: the ISO 5982:2001 mean modulus and phase, 0.5-20 Hz; a file of that name "
                        f"is ./iso5982); at most {budget.IDENTIFY_MAX_CURVE_POINTS} points in the band")
    source.add_argument("--bag", type=path_argument, default=None,
                        help="rosbag2 folder with seat-floor and head vertical accelerations (not a seat pad)")
    identify.add_argument("--floor-topic", type=topic_option, default=None,
                          help="seat-floor acceleration topic in --bag")
    identify.add_argument("--head-topic", type=topic_option, default=None, help="head acceleration topic in --bag")
    identify.add_argument("--resolution", type=_positive(unit="Hz", what="frequency resolution"), default=None,
                          help="frequency resolution of the STH estimated from --bag, Hz (default "
                          f"{budget.IDENTIFY_RESOLUTION_HZ:g}, at least "
                          f"{budget.IDENTIFY_MIN_RESOLUTION_HZ:g})")
    identify.add_argument("--frequencies", type=_number_list(unit="Hz", what="target natural frequencies"),
                          default=None, help="target natural frequencies, Hz, ascending (default: the peaks of "
                          "the target curve, matched to the model's STH peaks)")
    identify.add_argument("--fit-stiffness", default="seat,backrest,hip,neck",
                          help="stiffness groups to fit: seat (k1 = k2), backrest (k3 = k4), hip (kt1), neck (kt2), "
                          "or none (default all four, as the paper)")
    identify.add_argument("--fit-damping", default="seat,backrest",
                          help="damper groups to fit (same names; default seat,backrest, as the paper's Table 3)")
    identify.add_argument("--start", choices=("occupant", "paper-initial"), default="occupant",
                          help="start the fit from the occupant's values or the paper's Table 3 initial values")
    identify.add_argument("--band", type=_number_list(unit="Hz", what="band low,high", positive=False),
                          default=[0.5, 20.0], help="band of the curve fit, Hz (default 0.5,20; high at most "
                          f"{budget.IDENTIFY_MAX_BAND_HZ:g})")
    identify.add_argument("--curve-tolerance", type=_positive(unit="%", what="curve tolerance"), default=30.0,
                          help="largest r.m.s. relative error of the fitted |STH| over the band, %%, at most 100; a "
                          "fit that misses the target curve by more exits 1 and writes nothing (default 30)")
    identify.add_argument("--name", default=None, help="name of the identified occupant (default: NAME_identified)")
    identify.add_argument("--occupant-out", default="identified_occupant.yaml",
                          help="file name of the identified occupant in the output folder")


def _largest(analyses: Callable[[float], float]) -> int:
    """The largest point count whose study stays within :data:`budget.MAX_LINEAR_ANALYSES`."""
    points = 1
    while analyses(points + 1) <= budget.MAX_LINEAR_ANALYSES:
        points += 1
    return points


def _check_work(args: argparse.Namespace) -> None:
    """Refuse, before anything is loaded, an option whose work exceeds its limit (one line: the option, the
    size it implies, the limit)."""
    command = args.command
    if command == "frf":
        value = f"--max-frequency {args.max_frequency:g} Hz"
        if budget.frf_points(args.max_frequency) < 2:
            raise ParameterError(f"{value}: the curve starts at {budget.FRF_START_HZ:g} Hz in "
                                 f"{budget.FRF_STEP_HZ:g} Hz steps; give at least "
                                 f"{budget.FRF_START_HZ + budget.FRF_STEP_HZ:g} Hz")
        budget.require(value, budget.frf_points(args.max_frequency), budget.frf_points(budget.FRF_MAX_FREQUENCY_HZ),
                       "frequencies", hint=f"--max-frequency at most {budget.FRF_MAX_FREQUENCY_HZ:g} Hz")
    elif command == "posture" and args.step is not None:
        budget.require(f"--step {args.step:g} deg", args.step, budget.POSTURE_MAX_STEP_DEG, "deg",
                       hint="the seat-pan angle range; a larger step adds no angle to it")
        budget.require(f"--step {args.step:g} deg", budget.posture_analyses(args.step), budget.MAX_LINEAR_ANALYSES,
                       "linear analyses")
    elif command in ("stiffness", "veering"):
        analyses = budget.stiffness_analyses if command == "stiffness" else budget.veering_analyses
        budget.require(f"--points {args.points}", analyses(args.points), budget.MAX_LINEAR_ANALYSES,
                       "linear analyses", hint=f"at most {_largest(analyses)} points")
    elif command == "sweep":
        _check_sweep(args)
    elif command == "identify":
        _check_identify(args)


def _check_identify(args: argparse.Namespace) -> None:
    if args.bag is None:  # the options of a bag do not apply without one
        bag_options = (("--floor-topic", args.floor_topic), ("--head-topic", args.head_topic),
                       ("--resolution", args.resolution))
        given = [(flag, value) for flag, value in bag_options if value is not None]
        if given:
            raise ParameterError(f"{given[0][0]} {given[0][1]!r}: applies to --bag only (the STH estimated from a bag)")
    if args.name is not None and not args.name.strip():
        raise ParameterError(f"--name {args.name!r}: empty; give the identified occupant a name (or leave the option "
                             "out for OCCUPANT_identified)")
    if args.frequencies is not None:
        budget.require(f"--frequencies {','.join(f'{v:g}' for v in args.frequencies)}: highest", max(args.frequencies),
                       budget.IDENTIFY_MAX_BAND_HZ, "Hz", hint="the highest band edge")
    budget.require(f"--curve-tolerance {args.curve_tolerance:g}", args.curve_tolerance, 100.0, "%",
                   hint="an error of 100 % is a model that does not move")
    budget.require(f"--band {','.join(f'{v:g}' for v in args.band)}: upper edge", max(args.band),
                   budget.IDENTIFY_MAX_BAND_HZ, "Hz")
    if args.resolution is not None and args.resolution < budget.IDENTIFY_MIN_RESOLUTION_HZ:
        raise ParameterError(f"--resolution {args.resolution:g} Hz: segments of {1 / args.resolution:.3g} s; the "
                             f"finest resolution is {budget.IDENTIFY_MIN_RESOLUTION_HZ:g} Hz")


def _check_sweep(args: argparse.Namespace) -> None:
    amplitudes = f"--amplitudes {','.join(f'{a:g}' for a in args.amplitudes)}"
    budget.require(amplitudes, len(args.amplitudes), budget.SWEEP_MAX_AMPLITUDES, "amplitudes")
    budget.require(f"{amplitudes}: largest", max(args.amplitudes), budget.SWEEP_MAX_AMPLITUDE_M * 1000, "mm")
    if args.measure is not None and args.measure > args.dwell:
        raise ParameterError(f"--measure {args.measure:g} s: longer than --dwell {args.dwell:g} s (the amplitude is "
                             "fitted over the end of each step)")
    budget.require(f"--dwell {args.dwell:g}", args.dwell, budget.SWEEP_MAX_DWELL_S, "s per step",
                   hint="the samples of a step are held in memory")
    if args.workers is not None:
        budget.require(f"--workers {args.workers}", args.workers, budget.max_workers(), "processes",
                       hint="one per core")
    if len(args.frequencies) != 3 or not args.frequencies[0] < args.frequencies[1]:
        return  # the sweep's own check names what is wrong
    low, high, step = args.frequencies
    steps = budget.sweep_steps(low, high, step)
    budget.require(f"--frequencies {low:g},{high:g},{step:g}", steps, budget.SWEEP_MAX_STEPS, "frequency steps")
    simulated = len(args.amplitudes) * (2 * steps * args.dwell + 2.0)
    budget.require(f"--amplitudes, --frequencies, --dwell ({len(args.amplitudes)} amplitudes x {steps:.0f} steps up "
                   f"and down x {args.dwell:g} s)", simulated, budget.SWEEP_MAX_SIMULATED_S, "s simulated")


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0, 1 solver failure, 2 bad input, 130 interrupted)."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("analyze: interrupted; nothing written", file=sys.stderr)
        return 130


def _main(argv: list[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, one line already printed)
        return exc.code if isinstance(exc.code, int) else 2
    from seated_occupant.errors import SeatedOccupantError, SolverError

    out = args.out if args.out is not None else Path("out/analyze") / args.command
    try:
        _check_work(args)
        from seated_occupant.io.outdir import check_output_folder

        known = (f"{args.command}.json", *(() if args.no_plots else (f"{args.command}.png",)),
                 *((args.occupant_out,) if args.command == "identify" else ()))  # the rest: checked before moving
        check_output_folder(out, force=args.force, names=known)
        from seated_occupant.cli import analyze_runs

        run = getattr(analyze_runs, f"run_{args.command}")
        result = run(args)
        _write(out, args, result)
    except SolverError as exc:
        print(f"analyze {args.command}: {_without_prefix(exc, args.command)}; nothing written", file=sys.stderr)
        return 1
    except SeatedOccupantError as exc:
        print(f"analyze {args.command}: {_without_prefix(exc, args.command)}", file=sys.stderr)
        return 2
    except OSError as exc:  # a figure or file that cannot be written; the temporary folder is gone
        print(f"analyze {args.command}: cannot write {str(exc.filename or out)!r}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    try:
        print(json.dumps(result.document, indent=2, allow_nan=False) if args.json else result.summary)
        if not args.json:
            print(f"\nwrote {out}: " + ", ".join(sorted([f"{args.command}.json", *result.extra_files,
                                                         *([] if args.no_plots else result.figures)])))
        sys.stdout.flush()
    except BrokenPipeError:
        sys.stdout = None  # the reader left early; the files are written
    return 0


def _without_prefix(error: Exception, command: str) -> str:
    """The message without a leading ``command:`` that the library put there (the line already says it)."""
    text = str(error)
    for prefix in (f"{command}: ", "stepped sine: "):
        if text.startswith(prefix):
            return text[len(prefix):]
    return text


def _write(out: Path, args: argparse.Namespace, result: Any) -> None:  # Any: any analysis result
    from seated_occupant import __version__
    from seated_occupant.io.outdir import OutputFolder

    with OutputFolder(out, tool=f"analyze {args.command}", version=__version__, force=args.force) as tmp:
        (tmp / f"{args.command}.json").write_text(json.dumps(result.document, indent=2, allow_nan=False) + "\n",
                                                  encoding="utf-8")
        for name, write in result.extra_files.items():
            write(tmp / name)
        if not args.no_plots:
            for name, draw in result.figures.items():
                draw(tmp / name)


if __name__ == "__main__":
    sys.exit(main())
