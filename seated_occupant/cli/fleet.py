"""``ros2 run seated_occupant fleet INPUT... --out DIR``: every recording of a fleet through ``process`` on Dask.

Exit codes: 0 every recording processed, 1 the table is complete but some recordings failed (their rows say
why), 2 unusable input, option, output folder or cluster (one line on stderr, nothing written), 130
interrupted by SIGINT or SIGTERM (finished rows kept, table valid; one line). Heavy modules (dask, pyarrow,
the pipeline) are imported after argument parsing so ``--help`` is fast.
"""

from __future__ import annotations

import argparse
import importlib.util
import signal
import sys
from typing import TYPE_CHECKING

from seated_occupant.cli._common import EXIT_INTERRUPTED, EXIT_USAGE, Parser
from seated_occupant.cli.process import add_pipeline_options
from seated_occupant.fleet.adapter import DEFAULT_PROCESSOR

if TYPE_CHECKING:
    from collections.abc import Callable
    from types import FrameType

_EXTRA = ("dask", "distributed", "pyarrow")


def _whole_number(minimum: int) -> Callable[[str], int]:
    """argparse type: a whole number of at least ``minimum``, errors naming the value."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value}: must be {minimum} or more")
        return value

    return parse


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{value:g} s: must be more than 0")
    return value


def _parser() -> argparse.ArgumentParser:
    # Imported here, inside run()'s interrupt handling: as little as possible runs before it (Ctrl-C at start).
    from seated_occupant.fleet.cluster import (
        MAX_ALLOWED_FAILURES,
        MAX_CONNECT_TIMEOUT_S,
        WORKER_MEMORY_BYTES,
        WORKERS_PER_CORE,
    )

    parser = Parser(
        prog="fleet",
        description="Process every recording of a fleet (bag folders, .mcap files, folders searched recursively, "
                    "lists) with the process pipeline on a Dask cluster, into one Parquet table (and CSV) of "
                    "comfort results with one row per recording and location, and a summary folder of plots.",
        epilog="Resumable: each finished recording is one part file in DIR/parts; running the same command again "
               "skips recordings already done (same path, size and modification time, same options, occupant "
               "file and package version) and retries failed ones (--skip-failed: not); --force redoes all. On a "
               "cluster (--scheduler) every worker must see the recordings and DIR under the same paths and run the "
               "same "
               "seated_occupant version. DIR is replaced only where it is empty or carries the package's marker "
               "file (.seated_occupant_output): a folder of yours is refused, and with --force fleet's files are "
               "added beside yours, refused before any work if one of its names is taken by a file or folder of "
               "yours. Exit codes: 0 all ok, 1 some recordings failed (see their rows), 2 bad input, option, "
               "output folder or cluster (nothing written), 130 interrupted (SIGINT or SIGTERM).",
    )
    parser.add_argument("inputs", nargs="*", metavar="INPUT",
                        help="bag folder (with metadata.yaml), .mcap file, or folder searched recursively")
    parser.add_argument("--list", action="append", default=[], metavar="FILE", dest="list_files",
                        help="text file naming inputs, one per line (# comments; relative to the file); repeatable")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="output folder (created; resumed if it is this package's output)")
    processing = parser.add_argument_group("processing (the options of process, applied to every recording)")
    add_pipeline_options(processing)
    processing.add_argument("--reports", action="store_true",
                            help="also write each recording's output bag, report and plots to DIR/reports/")
    processing.add_argument("--force", action="store_true",
                            help="redo every recording; into a folder this package did not make, add fleet's files "
                                 "beside the ones there (none of them replaced)")
    processing.add_argument("--skip-failed", action="store_true",
                            help="do not retry recordings that failed in an earlier run (default: retry them)")
    where = parser.add_argument_group("where it runs")
    where.add_argument("--workers", type=_whole_number(1), metavar="N",
                       help="LocalCluster worker processes, one thread each (default: one per core); at most "
                            f"{WORKERS_PER_CORE} per core and one per {WORKER_MEMORY_BYTES / 2**30:g} GiB of available "
                            "memory, more is refused")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://HOST:8786, instead of a LocalCluster")
    where.add_argument("--allowed-failures", type=_whole_number(0), metavar="N",
                       help="worker deaths one recording may cause before its row says 'worker died' (LocalCluster; "
                            f"default 3, as Dask; at most {MAX_ALLOWED_FAILURES})")
    where.add_argument("--connect-timeout", type=_seconds, metavar="S",
                       help="seconds to reach the --scheduler and see its first worker (default 10, at most "
                            f"{MAX_CONNECT_TIMEOUT_S:g})")
    shown = parser.add_mutually_exclusive_group()
    shown.add_argument("--progress", action="store_true", default=None, help="progress line even when not a terminal")
    shown.add_argument("--no-progress", action="store_false", dest="progress", help="no progress line")
    return parser


def _interrupt(number: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(signal.Signals(number).name)


def run(argv: list[str] | None = None, *, processor: str = DEFAULT_PROCESSOR) -> int:
    """The command with a chosen processor (``module:function``); :func:`main` uses the process pipeline."""
    previous = signal.signal(signal.SIGTERM, _interrupt)  # SIGTERM stops the run as cleanly as Ctrl-C
    try:
        parser = _parser()
        args = parser.parse_args(argv)
        if args.scheduler is not None and args.workers is not None:
            parser.error(f"--workers {args.workers}: sets the LocalCluster's size; with --scheduler {args.scheduler} "
                         "the cluster's own workers are used (start more with `dask worker`)")
        if args.scheduler is not None and args.allowed_failures is not None:
            parser.error(f"--allowed-failures {args.allowed_failures}: applies to the LocalCluster; with --scheduler "
                         f"{args.scheduler} set distributed.scheduler.allowed-failures in its configuration")
        if args.scheduler is None and args.connect_timeout is not None:
            parser.error(f"--connect-timeout {args.connect_timeout:g}: applies to --scheduler only (the LocalCluster "
                         "is started here)")
        missing = [name for name in _EXTRA if importlib.util.find_spec(name) is None]
        if missing:
            print(f"fleet: error: needs {', '.join(missing)}: pip install 'seated_occupant[fleet]'", file=sys.stderr)
            return EXIT_USAGE
        return _run(args, processor)
    except KeyboardInterrupt as interrupt:
        which = interrupt.args[0] if interrupt.args else "SIGINT"
        print(f"fleet: interrupted by {which} before processing started; nothing written (rows of earlier runs are "
              "kept)", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run(args: argparse.Namespace, processor: str) -> int:
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.fleet.cluster import ClusterSettings
    from seated_occupant.fleet.run import FleetConfig, run_fleet

    options = {"topic": args.topic, "namespace": args.namespace, "param": list(args.param), "salvage": args.salvage}
    given = {"allowed_failures": args.allowed_failures, "connect_timeout_s": args.connect_timeout}  # None: default
    config = FleetConfig(
        options=options, inputs=tuple(args.inputs), list_files=tuple(args.list_files), out_dir=args.out,
        occupant_file=args.occupant,
        processor=processor, reports=args.reports, force=args.force, retry_failed=not args.skip_failed,
        progress=args.progress,
        cluster=ClusterSettings(scheduler=args.scheduler, workers=args.workers,
                                **{name: value for name, value in given.items() if value is not None}),
    )
    try:
        result = run_fleet(config)
    except SeatedOccupantError as error:
        print(f"fleet: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    if result.table is None:
        line = "interrupted before any recording finished; nothing written (rows of earlier runs are kept)"
    else:
        state = "interrupted; run the same command again to resume" if result.interrupted else "done"
        line = f"{state}: {result.tally.describe(result.elapsed_s)}; {result.table} and .csv"
    print(f"fleet: {line}", file=sys.stderr)
    return result.exit_code


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
