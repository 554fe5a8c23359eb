"""``ros2 run seated_occupant process BAG... --out DIR``: the live pipeline over recorded bags, offline.

For each bag, ``DIR/<bag name>/`` gets ``outputs/`` (a rosbag2 MCAP bag with the input topic and every
output topic of the occupant node: same names under ``--namespace``, types and stamps), ``report.json``
and PNG plots; ``DIR/summary.json`` and ``DIR/summary.txt`` hold one row per bag. ``DIR`` is an
:class:`~seated_occupant.io.outdir.OutputCollection` and each bag's folder an
:class:`~seated_occupant.io.outdir.OutputFolder` (built under a temporary name and swapped in when
complete, so it is whole or absent): an earlier output is replaced only with ``--force``; a folder this
package did not make (``DIR`` or a bag's) is refused, or with ``--force`` gets the new files beside the
user's, and a file or folder of theirs with the name of one of ours is refused (none of theirs is
deleted or replaced). Every folder and name is checked before the first bag starts, and a failed or
interrupted run leaves no ``DIR`` where there was none. No ROS is needed (rclpy is never imported).
``--jobs N`` processes N bags at once in worker processes.

Exit codes: 0 done, 2 unusable input or option (one line naming the file, topic or value), 130 on
SIGINT or SIGTERM (the bags finished so far are complete; the one in progress is not written).
"""

from __future__ import annotations

import json
import os
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.cli._common import Parser, file_argument, occupant_argument, path_argument
from seated_occupant.cli._sensor_option import add_sensor_option
from seated_occupant.names import namespace_option, topic_option

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable
    from types import FrameType

    from seated_occupant.io.outdir import OutputCollection
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.offline.report import ProcessReport

_PROG = "process"
#: Bags processed at once per core at most: each job is CPU-bound, so more only queue for the cores and hold
#: memory (fleet's LocalCluster workers have the same limit).
_JOBS_PER_CORE = 2


def add_pipeline_options(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """The options of the live pipeline over a bag, shared by ``process`` and ``fleet`` (one spelling)."""
    parser.add_argument("--topic", type=topic_option,
                        help="acceleration topic (sensor_msgs/Imu or geometry_msgs/AccelStamped); "
                        "default: the bag's only one")
    parser.add_argument("--namespace", default="", type=namespace_option,
                        help="namespace of the output topics, as the node would run in (a valid ROS 2 namespace)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="a node parameter (repeatable), e.g. sth_window_s=30; YAML values")
    parser.add_argument("--occupant", type=occupant_argument, metavar="FILE_OR_NAME",
                        help="occupant parameter file or shipped occupant "
                        "(bae_kang_2018, iso5982_mean; the occupant_file parameter; default bae_kang_2018)")
    parser.add_argument("--salvage", action="store_true", help="process what can be read from a damaged bag")


def _parser() -> argparse.ArgumentParser:
    parser = Parser(prog=_PROG, description="Run the occupant node's live pipeline over recorded bags as fast as "
                     "possible: output bag, JSON report and plots per bag, and a summary table.")
    parser.add_argument("bags", nargs="+", type=file_argument, metavar="BAG",
                        help="rosbag2 folder (MCAP or sqlite3) or .mcap file")
    parser.add_argument("--out", required=True, type=path_argument, metavar="DIR", help="output folder")
    add_pipeline_options(parser)
    add_sensor_option(parser)
    parser.add_argument("--force", action="store_true", help="replace an earlier output for a bag; into a folder "
                        "this package did not make, add the new files beside the ones there (none of those is "
                        "deleted or replaced: a name clash is refused)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N", help="bags processed at once (default 1, at most "
                        f"{_JOBS_PER_CORE} per core)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots and report.html")
    parser.add_argument("--compare", type=path_argument, metavar="LIVE_BAG",
                        help="afterwards, compare a live node's recorded outputs (replay --record) of the same bag "
                             "with the offline ones: same stamps, max difference / r.m.s. per topic (exit 1 if "
                             "stamps differ or a difference exceeds 1e-9 of the r.m.s.)")
    return parser


def _say(text: str) -> None:
    print(f"{_PROG}: {text}", file=sys.stderr, flush=True)


def _settings(args: argparse.Namespace) -> LiveSettings:
    from seated_occupant.offline.bag_process import live_settings

    return live_settings(args.param, occupant_file=args.occupant)


def _target(out: Path, bag: str) -> Path:
    from seated_occupant.offline.files import output_name

    return out / output_name(bag)


def _check_targets(args: argparse.Namespace) -> None:
    from seated_occupant.errors import ParameterError
    from seated_occupant.io.outdir import check_output_folder
    from seated_occupant.offline.files import SUMMARY_FILES, owned_names

    names = [_target(args.out, b).name for b in args.bags]
    if len(set(names)) != len(names):
        twice = ", ".join(sorted({n for n in names if names.count(n) > 1}))
        raise ParameterError(f"two bags have the same name ({twice}); their outputs would collide in --out; "
                             "process them into different folders")
    if set(names) & set(SUMMARY_FILES):
        raise ParameterError(f"a bag named {sorted(set(names) & set(SUMMARY_FILES))[0]} would collide with the "
                             "summary in --out; rename it")
    # The rule OutputCollection and process_recording's OutputFolder apply, before any bag starts.
    check_output_folder(args.out, force=args.force, names=SUMMARY_FILES)
    for bag in args.bags:
        check_output_folder(_target(args.out, bag), force=args.force, own_needs_force=True,
                            names=owned_names(plots=not args.no_plots))


def _check_bags(args: argparse.Namespace) -> None:
    """Every bag (and the --compare bag) opens, before any folder is made (its summary only: cheap)."""
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.io.bag_reader import open_bag

    for bag in args.bags:
        open_bag(bag, salvage=args.salvage)
    if args.compare is not None:
        try:  # refused before the processing, not after it
            open_bag(args.compare)
        except SeatedOccupantError as error:
            raise SeatedOccupantError(f"--compare: {error}") from None


class _Progress:
    def __init__(self, name: str, total_s: float, enabled: bool) -> None:
        self.name, self.total_s, self.enabled = name, max(total_s, 1e-9), enabled

    def __call__(self, done_s: float, total_s: float | None = None) -> None:
        if total_s is not None:
            self.total_s = max(total_s, 1e-9)
        if self.enabled:
            fraction = min(1.0, done_s / self.total_s)
            bar = "#" * int(30 * fraction)
            sys.stderr.write(f"\r{_PROG}: {self.name} [{bar:<30}] {100 * fraction:5.1f} %")
            sys.stderr.flush()

    def done(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def process_one(bag: str, args: argparse.Namespace, show_progress: bool) -> ProcessReport:
    """Process one bag into its output folder (atomically, ``process_recording``); returns its report."""
    from seated_occupant.offline.recording import process_recording

    progress = _Progress(Path(bag).name, 0.0, show_progress)
    report = process_recording(bag, out_dir=_target(args.out, bag), topic=args.topic, namespace=args.namespace,
                               params=args.param, occupant_file=args.occupant, salvage=args.salvage,
                               plots=not args.no_plots, force=args.force, tool=_PROG,
                               progress=progress if show_progress else None, sensors=args.sensor)
    progress.done()
    return report


def _worker(bag: str, args: argparse.Namespace) -> ProcessReport:
    signal.signal(signal.SIGTERM, _raise_interrupt)
    return process_one(bag, args, False)


def _raise_interrupt(number: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(signal.Signals(number).name)


def _run(args: argparse.Namespace, done: Callable[[ProcessReport], None]) -> None:
    if args.jobs <= 1 or len(args.bags) == 1:
        for bag in args.bags:
            done(process_one(bag, args, sys.stderr.isatty()))
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(max_workers=args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(_worker, bag, args) for bag in args.bags]
        try:
            for future in as_completed(futures):
                done(future.result())
        except BaseException:
            for child in multiprocessing.active_children():
                child.terminate()  # SIGTERM: each worker aborts its bag and removes its partial folder
            pool.shutdown(wait=True, cancel_futures=True)
            raise


def _summary(finished: list[ProcessReport], out: OutputCollection) -> str:
    """Write summary.json and summary.txt into ``out``; returns the table."""
    from seated_occupant.offline.summary import SUMMARY_HEADER, claims_note, summary_document, summary_row

    notes = [f"  {note}" for r in finished if (note := claims_note(r)) is not None]
    table = "\n".join([SUMMARY_HEADER] + [summary_row(r) for r in finished] + notes)
    summary = summary_document(finished, tool=_PROG)
    out.write({"summary.json": (json.dumps(summary, indent=2) + "\n").encode(), "summary.txt": (table + "\n").encode()})
    return table


def main(argv: list[str] | None = None) -> int:
    """Entry point; 0 done, 2 unusable input, 130 interrupted."""
    args = _parser().parse_args(argv)
    from seated_occupant.errors import SeatedOccupantError

    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    finished: list[ProcessReport] = []

    def done(report: ProcessReport) -> None:
        finished.append(report)
        occupant = report.provenance.occupant if report.provenance is not None else None
        _say(f"{report.file}: occupant {occupant.name if occupant else '?'!r}, {report.samples} samples in "
             f"{report.processing_s or 0.0:.1f} s -> {_folder(report)}")
        if (note := report.sensors_note()) is not None:
            _say(note)

    try:
        if args.compare is not None and len(args.bags) != 1:
            raise SeatedOccupantError("--compare takes one input bag (the one the live run replayed)")
        cores = os.cpu_count() or 1
        if not 1 <= args.jobs <= _JOBS_PER_CORE * cores:
            raise SeatedOccupantError(f"--jobs {args.jobs}: expected 1 to {_JOBS_PER_CORE * cores} ({_JOBS_PER_CORE} "
                                      f"per core on {cores} core(s))")
        _check_targets(args)  # first: it needs no numpy
        _check_bags(args)
        _settings(args)  # a bad --param or --occupant is refused before any bag starts
        from seated_occupant import __version__
        from seated_occupant.io.outdir import OutputCollection
        from seated_occupant.offline.files import SUMMARY_FILES

        with OutputCollection(args.out, tool=_PROG, version=__version__, force=args.force,
                              names=SUMMARY_FILES) as out:
            _run(args, done)
            table = _summary(finished, out)
    except SeatedOccupantError as error:
        _say(f"error: {error}")
        return 2
    except KeyboardInterrupt as interrupt:
        which = f"by {interrupt.args[0]}" if interrupt.args else "by SIGINT"
        complete = ", ".join(_folder(r).name for r in finished) or "none"
        _say(f"interrupted {which}: the bag in progress left no output; complete outputs: {complete}")
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(table)
    return _compare(args.compare, Path(finished[0].output_bag or ".")) if args.compare is not None else 0


def _folder(report: ProcessReport) -> Path:
    """The recording's output folder (the output bag's parent)."""
    return Path(report.output_bag or ".").parent


def _compare(live: Path, offline: Path) -> int:
    """Print the live-versus-offline comparison; 1 when stamps differ or a value is off by over 1e-9 r.m.s."""
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.offline.compare import compare_output_bags

    try:
        results = compare_output_bags(live, offline)
    except SeatedOccupantError as error:
        _say(f"error: --compare: {error}")
        return 2
    bad = [r for r in results if not r.same_stamps or r.relative_difference > 1e-9]
    print(f"\nlive node outputs ({live}) against offline processing, {len(results)} topic(s):")
    for r in results:
        verdict = "same stamps" if r.same_stamps else "STAMPS DIFFER"
        print(f"  {r.topic:<36} {r.live:>7} live {r.offline:>7} offline  {verdict}, max difference "
              f"{r.relative_difference:.2g} x r.m.s.")
    if not results:
        _say(f"error: --compare: {live} shares no topic with the offline outputs")
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
