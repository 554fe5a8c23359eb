"""Finding the recordings of a fleet run: bag folders, bare .mcap files, folders searched recursively, lists.

A rosbag2 recording is a folder holding ``metadata.yaml`` (and its storage files, .mcap or .db3); a bare
MCAP file (``*.mcap`` outside such a folder) is a recording too. A folder that is neither is searched
recursively, in sorted order, and never below a bag folder (its .mcap files belong to that bag) nor in a
folder this package wrote (its output, e.g. a fleet's own ``reports/``). Every path is resolved (symlinks
followed), so the same recording named twice is processed once.

Named directly, a bag folder without its storage file is bad input (ParameterError). Found by a search it
is a recording all the same, one that fails with the bag reader's message naming the missing file: a drive
whose .mcap was lost in copying is a ``failed`` row, never silently absent from the table.

A recording's identity for resuming is its resolved path, total size and latest modification time
(the bag folder's files summed and maxed), see :mod:`seated_occupant.fleet.tasks`.
"""

from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from seated_occupant.errors import ConfigFileError, ParameterError
from seated_occupant.io.outdir import is_package_output

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = ["Recording", "RecordingKind", "discover", "read_list_file", "recording_at"]

BAG_METADATA = "metadata.yaml"
STORAGE_SUFFIXES = (".mcap", ".db3")
LIST_FILE_MAX_BYTES = 64 * 2**20


class RecordingKind(str, Enum):
    """What a recording on disk is."""

    BAG_FOLDER = "bag folder"
    MCAP_FILE = "mcap file"


class Recording(NamedTuple):
    """One recording as found on disk (the identity a task is keyed by)."""

    path: str  # resolved, absolute
    kind: RecordingKind
    size_bytes: int  # a bag folder: its metadata.yaml and storage files together
    mtime_ns: int  # latest modification time of those files, ns since the epoch


def _is_bag_folder(folder: Path) -> bool:
    return (folder / BAG_METADATA).is_file()


def _folder_files(folder: Path) -> list[Path]:
    """metadata.yaml and the storage files of a bag folder (what its content is)."""
    return [folder / BAG_METADATA, *sorted(p for p in folder.iterdir() if p.suffix in STORAGE_SUFFIXES)]


def _bag_folder(folder: Path) -> Recording:
    """The recording of a bag folder, whatever storage files it holds (none: it fails when processed)."""
    stats = [f.stat() for f in _folder_files(folder)]
    return Recording(str(folder), RecordingKind.BAG_FOLDER, sum(s.st_size for s in stats),
                     max(s.st_mtime_ns for s in stats))


def recording_at(path: str | os.PathLike[str], *, origin: str = "") -> Recording:
    """The recording at ``path`` (a bag folder or an .mcap file); ParameterError naming it otherwise.

    ``origin`` (for example ``"list.txt line 4"``) is put in front of the message.
    """
    where = f"{origin}: " if origin else ""
    given = Path(path).expanduser()
    try:
        resolved = given.resolve(strict=True)
    except (OSError, RuntimeError):
        raise ParameterError(f"{where}{str(path)!r}: no such file or folder") from None
    try:
        if resolved.is_dir():
            if not _is_bag_folder(resolved):
                raise ParameterError(f"{where}{str(path)!r}: a folder without {BAG_METADATA}, not a rosbag2 "
                                     "recording")
            if len(_folder_files(resolved)) == 1:
                raise ParameterError(f"{where}{str(path)!r}: a bag folder with {BAG_METADATA} but no storage file "
                                     f"({', '.join(STORAGE_SUFFIXES)})")
            return _bag_folder(resolved)
        if resolved.suffix != ".mcap":
            raise ParameterError(f"{where}{str(path)!r}: not a recording (expected a rosbag2 bag folder or an .mcap "
                                 "file)")
        stat = resolved.stat()
    except PermissionError as error:
        raise ParameterError(f"{where}{str(path)!r}: cannot be read ({error.strerror})") from None
    return Recording(str(resolved), RecordingKind.MCAP_FILE, stat.st_size, stat.st_mtime_ns)


def _search(folder: Path) -> Iterable[Recording]:
    """Every recording below ``folder``: bag folders (not descended into) and bare .mcap files."""
    for root, dirs, files in os.walk(folder, followlinks=False):
        here = Path(root)
        if BAG_METADATA in files:
            dirs[:] = []
            try:
                yield _bag_folder(here)
            except PermissionError as error:
                raise ParameterError(f"{str(here)!r}: cannot be read ({error.strerror})") from None
            continue
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and not is_package_output(here / d))
        for name in sorted(files):
            if name.endswith(".mcap") and not name.startswith("."):
                yield recording_at(here / name)


def read_list_file(path: str | os.PathLike[str]) -> list[tuple[str, str]]:
    """Paths named in a list file, one per line, with where each came from (``FILE line N``).

    Blank lines and lines starting with ``#`` are skipped; a relative path is relative to the list file's
    folder, so a list travels with the recordings it names.
    """
    list_path = Path(path).expanduser()
    try:
        with open(list_path, "rb") as stream:  # a pipe (`--list <(find ...)`) works too
            data = stream.read(LIST_FILE_MAX_BYTES + 1)
        if len(data) > LIST_FILE_MAX_BYTES:  # a recording, /dev/zero, ... given by mistake: never read it whole
            raise ConfigFileError(f"--list {str(path)!r}: more than {LIST_FILE_MAX_BYTES // 2**20} MiB, not a list of "
                                  "paths (about a million paths at most)")
        text = data.decode("utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
        raise ConfigFileError(f"--list {str(path)!r}: cannot be read ({reason})") from None
    entries = []
    for number, line in enumerate(text.splitlines(), start=1):
        item = line.strip()
        if not item or item.startswith("#"):
            continue
        target = Path(item).expanduser()
        if not target.is_absolute():
            target = list_path.parent / target
        entries.append((str(target), f"{path} line {number}"))
    return entries


def discover(inputs: Sequence[str | os.PathLike[str]], *, list_files: Sequence[str | os.PathLike[str]] = ()
             ) -> tuple[Recording, ...]:
    """The recordings named by ``inputs`` and ``list_files``, each once, in the order first found.

    A path that does not exist or is not a recording (named directly or in a list) raises ParameterError
    naming it; so does an input that yields no recording at all.
    """
    named: list[tuple[str, str]] = [(str(p), "") for p in inputs]
    for list_file in list_files:
        entries = read_list_file(list_file)
        if not entries:
            raise ParameterError(f"--list {str(list_file)!r}: names no recording (empty, or only comments)")
        named.extend(entries)
    if not named:
        raise ParameterError("no input: name bag folders, .mcap files, folders to search or --list FILE")
    found: dict[str, Recording] = {}
    for text, origin in named:
        if not text.strip():
            raise ParameterError(f"{origin + ': ' if origin else ''}'': an empty path, not a recording")
        candidate = Path(text).expanduser()
        if candidate.is_dir() and not _is_bag_folder(candidate):
            below = list(_search(candidate.resolve()))
            if not below:
                where = f"{origin}: " if origin else ""
                raise ParameterError(f"{where}{text!r}: no recording in this folder or below (no bag folder with "
                                     f"{BAG_METADATA}, no .mcap file)")
            for recording in below:
                found.setdefault(recording.path, recording)
        else:
            recording = recording_at(text, origin=origin)
            found.setdefault(recording.path, recording)
    return tuple(found.values())
