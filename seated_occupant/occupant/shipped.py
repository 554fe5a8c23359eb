"""The occupants the package ships, and how an occupant given by name or by file is found.

Two occupant files are installed in ``share/seated_occupant/config/`` (and sit in the source tree's
``config/``): :data:`SHIPPED_OCCUPANTS` names them. Everything that takes an occupant (the node's
``occupant_file`` parameter, ``--occupant`` of every command, ``io.occupant_file.load_occupant``) accepts either a
path to a YAML file or one of these names, through :func:`resolve_occupant_file`, so every caller gets
the same rule and the same error. Imports no numpy.
"""

from __future__ import annotations

import difflib
import os
import sys
from pathlib import Path
from typing import NamedTuple

from seated_occupant.errors import ConfigFileError

__all__ = ["DEFAULT_OCCUPANT", "SHIPPED_OCCUPANTS", "ShippedOccupant", "config_folders", "resolve_occupant_file",
           "shipped_occupant_file"]


class ShippedOccupant(NamedTuple):
    """One shipped occupant: its name, the file in ``config/`` and what it stands for."""

    name: str
    file_name: str
    stands_for: str


#: The shipped occupants by name, the default first.
SHIPPED_OCCUPANTS: dict[str, ShippedOccupant] = {o.name: o for o in (
    ShippedOccupant("bae_kang_2018", "occupant_bae_kang_2018.yaml",
                    "one laboratory subject: the paper's model fitted to its own experiment with a backrest"),
    ShippedOccupant("iso5982_mean", "occupant_iso5982_mean.yaml",
                    "the population mean: a 75 kg adult identified to the ISO 5982:2001 mean seat-to-head "
                    "transmissibility (upright, no backrest)"),
)}
#: The occupant used when none is given.
DEFAULT_OCCUPANT = "bae_kang_2018"


def config_folders() -> list[Path]:
    """Where an install puts ``config/``, in search order: each ``AMENT_PREFIX_PATH`` entry's
    ``share/seated_occupant/config`` (colcon or ROS), this interpreter's ``share/`` (pip), the source tree."""
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    folders = [prefix / "share" / "seated_occupant" / "config" for prefix in prefixes]
    folders.append(Path(sys.prefix) / "share" / "seated_occupant" / "config")
    folders.append(Path(__file__).resolve().parents[2] / "config")
    return folders


def shipped_occupant_file(name: str = DEFAULT_OCCUPANT) -> Path:
    """Path of the shipped occupant ``name`` (see :data:`SHIPPED_OCCUPANTS`).

    Raises:
        ConfigFileError: ``name`` is not shipped (the message lists the names), or its file is not installed.
    """
    if name not in SHIPPED_OCCUPANTS:
        raise ConfigFileError(f"occupant {name!r} is not a shipped occupant; shipped: {_names()}")
    file_name = SHIPPED_OCCUPANTS[name].file_name
    folders = config_folders()
    for folder in folders:
        if (folder / file_name).is_file():
            return folder / file_name
    raise ConfigFileError(f"shipped occupant file {file_name!r} not found in " + ", ".join(map(str, folders)))


def resolve_occupant_file(occupant: str | Path | None) -> Path:
    """The file of ``occupant``: None or empty is the default occupant, a shipped name its file, else a path.

    A shipped name (``iso5982_mean``) always means that occupant (a file of the same name in the current
    folder is ``./iso5982_mean``); anything else is taken as a file, which must exist.

    Raises:
        ConfigFileError: neither a shipped name nor an existing file (the message lists the shipped names).
    """
    text = "" if occupant is None else str(occupant)
    if not text:
        return shipped_occupant_file(DEFAULT_OCCUPANT)
    if text in SHIPPED_OCCUPANTS:
        return shipped_occupant_file(text)
    path = Path(text).expanduser()
    if path.is_file():
        return path
    if path.is_dir():
        raise ConfigFileError(f"occupant file {text!r}: cannot be read (a folder); give an occupant YAML file "
                              f"or a shipped occupant ({_names()})")
    close = difflib.get_close_matches(text, list(SHIPPED_OCCUPANTS), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ConfigFileError(f"occupant file {text!r}: cannot be read (no such file), and it is not a shipped "
                          f"occupant ({_names()}){hint}")


def _names() -> str:
    return ", ".join(SHIPPED_OCCUPANTS)
