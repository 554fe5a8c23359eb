"""``model_report``: natural frequencies, mode shapes and STH of an occupant, as text, JSON and PNG.

    ros2 run seated_occupant model_report [--occupant FILE_OR_NAME] [--reference iso5982] [--out DIR] [--json]

The report is built in a temporary folder beside ``--out`` and then takes its place, so an interrupted
or failed run leaves the last report whole and never mixes files of two runs. The target is replaced
only where it does not exist, is empty, or is a folder this package made (it holds the marker
file ``.seated_occupant_output``); any other existing folder is refused unless ``--force`` is given,
and then the report's files are added beside the user's: a file or folder of theirs with the name of
one of the report's is refused before anything is computed, and nothing of theirs is replaced.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.cli._common import (
    EXIT_OUTPUT,
    EXIT_USAGE,
    Parser,
    emit,
    occupant_argument,
    path_argument,
    run,
    to_json,
)
from seated_occupant.occupant.shipped import SHIPPED_OCCUPANTS

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable

REPORT_FILES = ("report.txt", "report.json", "sth.png", "modes.png")


def _parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="model_report",
        description="Report the 5-DOF occupant model: static equilibrium, natural frequencies and mode shapes, "
                    "seat-to-head transmissibility. Writes report.txt, report.json, sth.png and modes.png.")
    parser.add_argument("--occupant", default=None, type=occupant_argument, metavar="FILE_OR_NAME",
                        help="occupant YAML file or shipped occupant (" + ", ".join(SHIPPED_OCCUPANTS) + "; default: "
                        "bae_kang_2018, config/occupant_bae_kang_2018.yaml)")
    parser.add_argument("--backrest", choices=("fixed", "moving"), default=None,
                        help="override the file's backrest option for the equilibrium and modes")
    parser.add_argument("--out", "--output", dest="out", type=path_argument, default=Path("out/model_report"),
                        help="folder for the report (default out/model_report); replaced as a whole if it is a "
                             "report folder made by this command or empty, otherwise refused (see --force)")
    parser.add_argument("--force", action="store_true",
                        help="write into an existing folder that is not a report folder, beside the files "
                             "there (a file of yours with a report file's name is refused, never replaced)")
    parser.add_argument("--json", action="store_true", help="print the JSON report instead of the text one")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--reference", choices=("iso5982",), default=None,
                        help="draw this reference STH beside the occupant's in sth.png and compare them in the "
                        "report (iso5982: the ISO 5982:2001 mean, upright, no backrest)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 success, 1 output not written, 2 bad input, 130 SIGINT)."""
    args = _parser().parse_args(argv)
    return run("model_report", lambda: _main(args))


def _main(args: argparse.Namespace) -> int:
    from seated_occupant.errors import SeatedOccupantError

    target: Path = args.out
    from seated_occupant.errors import OutputFolderError
    from seated_occupant.io.outdir import check_output_folder

    names = REPORT_FILES if not args.no_plots else REPORT_FILES[:2]
    try:
        check_output_folder(target, force=args.force, names=names)
    except OutputFolderError as exc:
        print(f"model_report: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        from seated_occupant.analysis.report import make_report
        from seated_occupant.io.occupant_file import load_occupant
        from seated_occupant.occupant.model import build_model

        params = load_occupant(args.occupant or "")
        if args.backrest is not None:
            params = params.replace(backrest=args.backrest)
        report = make_report(build_model(params))
    except SeatedOccupantError as exc:
        print(f"model_report: {exc}", file=sys.stderr)
        return EXIT_USAGE
    text = report.text() + ("" if args.reference is None else "\n" + report.reference_text(args.reference))
    content = report.as_dict()
    if args.reference is not None:
        content["reference_sth"] = report.reference_dict(args.reference)
    document = to_json(content)
    writers: dict[str, Callable[[Path], object]] = {
        "report.txt": lambda path: path.write_text(text + "\n", encoding="utf-8"),
        "report.json": lambda path: path.write_text(document + "\n", encoding="utf-8"),
    }
    if not args.no_plots:
        from seated_occupant.analysis.plots import plot_modes, plot_sth

        writers["sth.png"] = lambda path: plot_sth(report, path, reference=args.reference)
        writers["modes.png"] = lambda path: plot_modes(report, path)
    from seated_occupant import __version__
    from seated_occupant.errors import OutputFolderError
    from seated_occupant.io.outdir import OutputFolder

    try:
        with OutputFolder(target, tool="model_report", version=__version__, force=args.force,
                          owned_names=tuple(writers)) as staging:
            for name, write in writers.items():
                write(staging / name)
    except OutputFolderError as exc:
        print(f"model_report: {exc}", file=sys.stderr)
        return EXIT_OUTPUT
    except OSError as exc:
        print(f"model_report: cannot write the report into {str(target)!r}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_OUTPUT
    written = [target / name for name in writers]
    shown = document if args.json else text + "\n\nwrote " + ", ".join(str(p) for p in written)
    return emit("model_report", shown)


if __name__ == "__main__":
    sys.exit(main())
