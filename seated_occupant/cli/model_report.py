"""``model_report``: natural frequencies, mode shapes and STH of an occupant, as text, JSON and PNG.

    ros2 run seated_occupant model_report [--occupant FILE] [--out DIR] [--json] [--force]

The report is built in a temporary folder beside ``--out`` and then takes its place, so an interrupted
or failed run leaves the last report whole and never mixes files of two runs. The target is replaced
only where it does not exist, is empty, or is a report folder this command made (it holds the marker
file ``.seated_occupant_report``); any other existing folder is refused unless ``--force`` is given,
and then only the report's own files in it are replaced, nothing else is touched.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from seated_occupant.cli._common import EXIT_OUTPUT, EXIT_USAGE, Parser, emit, run, to_json

MARKER = ".seated_occupant_report"
REPORT_FILES = ("report.txt", "report.json", "sth.png", "modes.png")


def _parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="model_report",
        description="Report the 5-DOF occupant model: static equilibrium, natural frequencies and mode shapes, "
                    "seat-to-head transmissibility. Writes report.txt, report.json, sth.png and modes.png.")
    parser.add_argument("--occupant", type=Path, default=None,
                        help="occupant YAML file (default: the shipped config/occupant_bae_kang_2018.yaml)")
    parser.add_argument("--backrest", choices=("fixed", "moving"), default=None,
                        help="override the file's backrest option for the equilibrium and modes")
    parser.add_argument("--out", "--output", dest="out", type=Path, default=Path("out/model_report"),
                        help="folder for the report (default out/model_report); replaced as a whole if it is a "
                             "report folder made by this command or empty, otherwise refused (see --force)")
    parser.add_argument("--force", action="store_true",
                        help="write into an existing folder that is not a report folder, replacing only the "
                             "report's own files in it")
    parser.add_argument("--json", action="store_true", help="print the JSON report instead of the text one")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 success, 1 output not written, 2 bad input, 130 SIGINT)."""
    args = _parser().parse_args(argv)
    return run("model_report", lambda: _main(args))


def _main(args: argparse.Namespace) -> int:
    from seated_occupant.errors import SeatedOccupantError

    target: Path = args.out
    refusal = _refusal(target, force=args.force)
    if refusal:
        print(f"model_report: {refusal}", file=sys.stderr)
        return EXIT_USAGE
    try:
        from seated_occupant.analysis.report import make_report
        from seated_occupant.occupant.model import build_model
        from seated_occupant.occupant.parameters import default_occupant_file, load_occupant

        params = load_occupant(args.occupant if args.occupant is not None else default_occupant_file())
        if args.backrest is not None:
            params = params.replace(backrest=args.backrest)
        report = make_report(build_model(params))
    except SeatedOccupantError as exc:
        print(f"model_report: {exc}", file=sys.stderr)
        return EXIT_USAGE
    text = report.text()
    document = to_json(report.as_dict())
    writers: dict[str, Callable[[Path], object]] = {
        "report.txt": lambda path: path.write_text(text + "\n", encoding="utf-8"),
        "report.json": lambda path: path.write_text(document + "\n", encoding="utf-8"),
    }
    if not args.no_plots:
        from seated_occupant.analysis.plots import plot_modes, plot_sth

        writers["sth.png"] = lambda path: plot_sth(report, path)
        writers["modes.png"] = lambda path: plot_modes(report, path)
    try:
        written = _publish(target, writers, merge=args.force and _has_foreign_files(target))
    except OSError as exc:
        where = exc.filename2 or exc.filename or target
        print(f"model_report: cannot write {str(where)!r}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_OUTPUT
    shown = document if args.json else text + "\n\nwrote " + ", ".join(str(p) for p in written)
    return emit("model_report", shown)


def _refusal(target: Path, *, force: bool) -> str | None:
    """Why ``target`` must not be written, or None."""
    if target.exists() and not target.is_dir():
        return f"output {str(target)!r} exists and is not a folder"
    if _has_foreign_files(target) and not force:
        return (f"output {str(target)!r} is an existing folder that this command did not make (no {MARKER} file); "
                "choose another folder with --out, or give --force to write the report files into it")
    return None


def _has_foreign_files(target: Path) -> bool:
    """True where ``target`` is a non-empty folder without this command's marker file."""
    return target.is_dir() and not (target / MARKER).is_file() and any(target.iterdir())


def _marker_text() -> str:
    from seated_occupant import __version__

    return json.dumps({"made_by": "seated_occupant model_report", "version": __version__}) + "\n"


def _publish(target: Path, writers: dict[str, Callable[[Path], object]], *, merge: bool) -> list[Path]:
    """Write every file in a temporary folder beside ``target``, then put it in place.

    ``merge``: move the files one by one into the existing folder (``--force`` on a folder that holds
    other files, which stay), instead of replacing the whole folder.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    try:
        for name, write in writers.items():
            write(staging / name)
        if merge:
            for name in REPORT_FILES:
                if name in writers:
                    (staging / name).replace(target / name)
                elif (target / name).is_file():
                    (target / name).unlink()  # no plot of an earlier run beside this report
        else:
            (staging / MARKER).write_text(_marker_text(), encoding="utf-8")
            _swap(staging, target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return [target / name for name in writers]


def _swap(staging: Path, target: Path) -> None:
    """Put the ``staging`` folder at ``target``; an old report folder there is removed afterwards."""
    if not target.exists():
        staging.replace(target)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
    old.rmdir()
    target.replace(old)
    try:
        staging.replace(target)
    except BaseException:
        old.replace(target)  # put the last report back
        raise
    shutil.rmtree(old, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
