"""The comfort command run in-process as a user types it: exit code, standard output and standard error."""

from __future__ import annotations

from typing import TYPE_CHECKING

from seated_occupant.cli.comfort import main

if TYPE_CHECKING:
    import pytest


def run_comfort(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``comfort ARGV``: (exit code, stdout, stderr); an argparse refusal's SystemExit is its exit code."""
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse rejects option values by exiting
        code = int(stop.code or 0)
    out, err = capsys.readouterr()
    return code, out, err
