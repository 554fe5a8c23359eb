"""The SHA-256 of a file's bytes: the one digest that identifies an occupant file in every provenance
block (``process``'s report, the analyses, the fleet's run digest) and the files this package added to a
folder of the user's. Light: no numpy."""

from __future__ import annotations

import hashlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import os

__all__ = ["file_sha256"]

_BLOCK = 1 << 20  # bytes read at a time: a large file is never held whole


def file_sha256(path: str | os.PathLike[str]) -> str:
    """SHA-256 (hex) of the bytes of the file at ``path``; OSError when it cannot be read."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(_BLOCK), b""):
            digest.update(block)
    return digest.hexdigest()
