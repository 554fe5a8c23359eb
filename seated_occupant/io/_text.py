"""Reading a small text input file with one-line errors that name it (shared by the file readers)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pathlib import Path

    from seated_occupant.errors import SeatedOccupantError


def read_text_file(file: Path, *, where: str, error: type[SeatedOccupantError]) -> str:
    """The UTF-8 text of ``file``; ``error`` naming ``where`` (e.g. "target file 'x.csv'") if it cannot be read."""
    try:
        return file.read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{where}: cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise error(f"{where}: not a UTF-8 text file (byte {exc.start})") from None
