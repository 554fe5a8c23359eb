"""``ros2 run seated_occupant fleet INPUT... --out DIR``: every recording of a fleet through ``process`` on Dask.

Exit codes: 0 every recording processed, 1 the table is complete but some recordings failed (their rows say
why), 2 unusable input or cluster (one line on stderr), 130 interrupted (finished rows kept, table valid).
Heavy modules (dask, pyarrow, the pipeline) are imported after argument parsing so ``--help`` is fast.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Callable

from seated_occupant.cli._common import Parser
from seated_occupant.cli.process import add_pipeline_options
from seated_occupant.fleet.adapter import DEFAULT_PROCESSOR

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
               "seated_occupant version. Exit codes: 0 all ok, 1 some recordings failed (see their rows), "
               "2 bad input or cluster, 130 interrupted.",
    )
    parser.add_argument("inputs", nargs="*", metavar="INPUT",
                        help="bag folder (with metadata.yaml), .mcap file, or folder searched recursively")
    parser.add_argument("--list", action="append", default=[], metavar="FILE", dest="list_files",
                        help="text file naming inputs, one per line (# comments; relative to the file); repeatable")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (created; resumed if fleet output)")
    processing = parser.add_argument_group("processing (the options of process, applied to every recording)")
    add_pipeline_options(processing)
    processing.add_argument("--reports", action="store_true",
                            help="also write each recording's output bag, report and plots to DIR/reports/")
    processing.add_argument("--force", action="store_true",
                            help="redo every recording, and write into a folder that is not fleet output")
    processing.add_argument("--skip-failed", action="store_true",
                            help="do not retry recordings that failed in an earlier run (default: retry them)")
    where = parser.add_argument_group("where it runs")
    where.add_argument("--workers", type=_whole_number(1), metavar="N",
                       help="LocalCluster worker processes, one thread each (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://HOST:8786, instead of a LocalCluster")
    where.add_argument("--allowed-failures", type=_whole_number(0), default=3, metavar="N",
                       help="worker deaths one recording may cause before its row says 'worker died' (LocalCluster; "
                            "default 3, as Dask)")
    where.add_argument("--connect-timeout", type=_seconds, default=10.0, metavar="S",
                       help="seconds to reach the scheduler and see its first worker (default 10)")
    shown = parser.add_mutually_exclusive_group()
    shown.add_argument("--progress", action="store_true", default=None, help="progress line even when not a terminal")
    shown.add_argument("--no-progress", action="store_false", dest="progress", help="no progress line")
    return parser


def run(argv: list[str] | None = None, *, processor: str = DEFAULT_PROCESSOR) -> int:
    """The command with a chosen processor (``module:function``); :func:`main` uses the process pipeline."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.scheduler is not None and args.workers is not None:
        parser.error(f"--workers {args.workers}: sets the LocalCluster's size; with --scheduler {args.scheduler} the "
                     "cluster's own workers are used (start more with `dask worker`)")
    missing = [name for name in _EXTRA if importlib.util.find_spec(name) is None]
    if missing:
        print(f"fleet: error: needs {', '.join(missing)}: pip install 'seated_occupant[fleet]'", file=sys.stderr)
        return 2
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.fleet.cluster import ClusterSettings
    from seated_occupant.fleet.run import INTERRUPTED, FleetConfig, run_fleet

    options = {"topic": args.topic, "namespace": args.namespace, "param": list(args.param), "salvage": args.salvage}
    config = FleetConfig(
        options=options, inputs=tuple(args.inputs), list_files=tuple(args.list_files), out_dir=args.out,
        occupant_file=args.occupant,
        processor=processor, reports=args.reports, force=args.force, retry_failed=not args.skip_failed,
        progress=args.progress,
        cluster=ClusterSettings(scheduler=args.scheduler, workers=args.workers, allowed_failures=args.allowed_failures,
                                connect_timeout_s=args.connect_timeout),
    )
    try:
        result = run_fleet(config)
    except SeatedOccupantError as error:
        print(f"fleet: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fleet: interrupted before processing started; rows of earlier runs are kept", file=sys.stderr)
        return INTERRUPTED
    counts = ", ".join(f"{n} {status}" for status, n in result.counts.items())
    rate = result.signal_hours / result.elapsed_s if result.elapsed_s else 0.0
    state = "interrupted; run the same command again to resume" if result.interrupted else "done"
    print(f"fleet: {state}: {result.recordings} recording(s) ({result.skipped} already done, {result.processed} "
          f"processed now: {result.signal_hours:.3g} h of signal in {result.elapsed_s:.3g} s, {rate:.3g} h/s); "
          f"table: {counts}; {result.table} and .csv", file=sys.stderr)
    return result.exit_code


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
