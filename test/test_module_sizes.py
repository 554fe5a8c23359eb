"""No module of the package is over 450 lines, so each stays readable in a sitting; the modules still over it
are listed (they are split by the live pipeline's and the comfort layer's own changes) and may only shrink
off the list."""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "seated_occupant"
MAX_LINES = 450
#: Over the cap today, each to be split where its own layer changes (none left).
STILL_OVER: frozenset[str] = frozenset()


def test_no_module_is_over_450_lines() -> None:
    over = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(PACKAGE).as_posix()
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > MAX_LINES and name not in STILL_OVER:
            over[name] = lines
    assert not over, f"modules over {MAX_LINES} lines: {over}"
