"""What every command shares: one-line argument errors, SIGINT handling and safe printing.

Kept free of heavy imports so that ``--help`` stays fast and loads no numba.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

EXIT_OK, EXIT_OUTPUT, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2), like every other error of the commands."""

    def error(self, message: str) -> NoReturn:
        """Print one line naming the option and exit 2."""
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def file_argument(text: str) -> str:
    """argparse type of a file or folder argument, as typed; an empty one is refused: ``Path('')`` is the
    current folder, so an unset shell variable (``--out "$OUT"``) would read or write there."""
    if not text:
        raise argparse.ArgumentTypeError("'' is an empty path; give a file or folder")
    return text


def path_argument(text: str) -> Path:
    """:func:`file_argument` as a Path."""
    return Path(file_argument(text))


def occupant_argument(text: str) -> str:
    """argparse type of ``--occupant``: a file or a shipped occupant's name; an empty one is refused (leave the
    option out for the default occupant)."""
    if not text:
        from seated_occupant.occupant.shipped import SHIPPED_OCCUPANTS

        raise argparse.ArgumentTypeError(f"'' is empty; give an occupant file or a shipped occupant "
                                         f"({', '.join(SHIPPED_OCCUPANTS)}), or leave the option out for the default")
    return text


def run(prog: str, main: Callable[[], int]) -> int:
    """Call ``main``; Ctrl-C (SIGINT) becomes one line on stderr and exit code 130, never a traceback."""
    try:
        return main()
    except KeyboardInterrupt:
        _silence_stdout()
        print(f"{prog}: interrupted", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED


def with_options(message: str, parameters: tuple[str, ...], options: Mapping[str, str]) -> str:
    """``message`` followed by the command's options for the library ``parameters`` that would fix it."""
    flags = [options[p] for p in parameters if p in options]
    return f"{message} (option{'s' if len(flags) > 1 else ''} {', '.join(flags)})" if flags else message


def cell(value: float | None, digits: int = 4) -> str:
    """A table cell: ``value`` to ``digits`` significant digits, or "-" where there is none."""
    return "-" if value is None else f"{value:.{digits}g}"


def to_json(document: Any) -> str:  # Any: any value to make JSON-ready
    """``document`` as indented JSON; a non-finite number becomes null (JSON has no NaN), never ``NaN``."""

    def finite(value: Any) -> Any:  # Any: any value to make JSON-ready
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {key: finite(item) for key, item in value.items()}
        if isinstance(value, (list, tuple)):
            return [finite(item) for item in value]
        return value

    return json.dumps(finite(document), indent=2, allow_nan=False)


def emit(prog: str, text: str) -> int:
    """Print ``text`` to stdout; a reader that left early (``| head``) is fine, a failed write is one line."""
    try:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_stdout()
    except OSError as error:  # e.g. `> /dev/full`
        _silence_stdout()
        print(f"{prog}: error: cannot write the output to stdout: {error.strerror or error}", file=sys.stderr)
        return EXIT_OUTPUT
    return EXIT_OK


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that what is still buffered, and the interpreter's final flush, go
    there instead of failing a second time (with a traceback at exit)."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # not a real file (e.g. captured by a test)
        pass
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
