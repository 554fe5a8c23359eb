"""Fleet tasks and their keys: what makes a recording's result reusable on a rerun.

A task is one recording processed with one set of options. Its key hashes the recording's identity
(resolved path, size, modification time) together with the *run digest*: a hash of the processing options,
the occupant file's bytes, the package version and the processing function. Anything that could change a
row changes the key, so a rerun with another occupant, option or release redoes the work, while a rerun of
the same command finds every finished part file and skips it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant import __version__
from seated_occupant.errors import ConfigFileError
from seated_occupant.io.digest import file_sha256 as _file_sha256

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.fleet.inputs import Recording

__all__ = ["FleetTask", "RunIdentity", "file_sha256", "make_tasks", "report_folder_name", "run_identity", "task_key"]

KEY_HEX_DIGITS = 32  # 128 bits: collisions are not a concern for any fleet size


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes (hex, :func:`seated_occupant.io.digest.file_sha256`); ConfigFileError naming
    the file when it cannot be read."""
    try:
        return _file_sha256(path)
    except OSError as error:
        raise ConfigFileError(f"{str(path)!r}: cannot be read ({error.strerror or error})") from None


def _canonical(value: Any) -> str:  # Any: parsed YAML/JSON values of mixed types
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


@dataclass(frozen=True, kw_only=True)
class RunIdentity:
    """Everything besides the recording that decides a result (its hash is the run digest).

    Attributes:
        options: the processing options as plain JSON values (the same ones ``process`` takes).
        occupant_file: resolved path of the occupant parameter file.
        occupant_sha256: hash of its bytes (a file edited in place changes it).
        package_version: seated_occupant version of the client (workers are checked against it).
        processor: ``module:function`` that processes one recording.
    """

    options: Mapping[str, Any]
    occupant_file: str
    occupant_sha256: str
    package_version: str
    processor: str
    digest: str = field(init=False)

    def __post_init__(self) -> None:
        text = _canonical({"options": dict(self.options), "occupant_sha256": self.occupant_sha256,
                           "package_version": self.package_version, "processor": self.processor})
        object.__setattr__(self, "digest", hashlib.sha256(text.encode()).hexdigest())

    @property
    def options_json(self) -> str:
        """The options as canonical JSON (sorted keys), as stored in every row."""
        return _canonical(dict(self.options))


# Any: JSON/YAML-ready values of mixed types
def run_identity(options: Mapping[str, Any], *, occupant_file: str | Path, processor: str) -> RunIdentity:
    """The run identity of these options and occupant file with this package version."""
    resolved = Path(occupant_file).expanduser().resolve()
    return RunIdentity(options=dict(options), occupant_file=str(resolved), occupant_sha256=file_sha256(resolved),
                       package_version=__version__, processor=processor)


def task_key(recording: Recording, run: RunIdentity) -> str:
    """Key of one recording under one run identity (hex, also the part file's name)."""
    text = _canonical([recording.path, recording.size_bytes, recording.mtime_ns, run.digest])
    return hashlib.sha256(text.encode()).hexdigest()[:KEY_HEX_DIGITS]


@dataclass(frozen=True, kw_only=True)
class FleetTask:
    """One unit of work sent to a Dask worker: small (a path and a few strings), cheap to ship."""

    recording: Recording
    key: str
    run: RunIdentity
    parts_dir: str  # where the worker writes the part file (shared storage on a cluster)
    reports_dir: str | None  # per-recording report folder, or None without --reports


def report_folder_name(recording: Recording | str, key: str) -> str:
    """Folder name of a recording's report (a Recording or its path): its name and the key's first digits
    (names repeat across drives)."""
    name = Path(recording if isinstance(recording, str) else recording.path).name
    for suffix in (".mcap",):
        name = name.removesuffix(suffix)
    return f"{name}-{key[:8]}"


def make_tasks(recordings: tuple[Recording, ...], run: RunIdentity, *, parts_dir: Path,
               reports_dir: Path | None) -> tuple[FleetTask, ...]:
    """One task per recording."""
    tasks = []
    for recording in recordings:
        key = task_key(recording, run)
        tasks.append(FleetTask(recording=recording, key=key, run=run, parts_dir=str(parts_dir),
                               reports_dir=None if reports_dir is None else str(reports_dir / report_folder_name(
                                   recording, key))))
    return tuple(tasks)
