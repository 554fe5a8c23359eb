"""Output folders that a tool replaces only where it made them itself; nothing of the user's is ever touched.

The rule, for every command that writes a folder (model_report, analyze, process):

* A target that does not exist, an empty folder, or a folder carrying the marker file
  :data:`MARKER_NAME` (a folder this package wrote) is built in a temporary folder beside it (same file
  system, so the final rename is atomic), marked, and swapped in whole. A tool whose outputs are costly
  to redo (``process``) passes ``own_needs_force``: then its own earlier output needs ``force`` too.
* Any other folder is refused without ``force``. With ``force`` the new files are added beside the
  user's, and nothing of the user's is deleted or replaced: an entry of the folder with the name of one
  of ours is replaced only where it is ours (a folder with the marker, an empty folder, or a file this
  package added earlier, listed in the folder's :data:`ADDED_NAME` with its SHA-256 and still those
  bytes); any other clash is refused, naming the path, before the work when the tool says which names
  it writes (``names``) and in any case before anything moves. Files this package added earlier and this
  run did not write again (a plot left out now) are removed, as the tool's own output.
* A file, a symlink, or a path inside a file is never a target.
* An interrupted (SIGINT, or SIGTERM while writing) or failed run leaves the target as it was, removes
  its temporary folder and the parent folders it created.

    check_output_folder(target, force=args.force, names=("modes.json",))   # before the work: refuse early
    with OutputFolder(target, tool="analyze modes", version=v, force=args.force) as tmp:
        (tmp / "modes.json").write_text(...)       # on normal exit: marker written, folder swapped in

:class:`OutputCollection` is a folder that gathers outputs and is never replaced as a whole (``process
--out DIR``: one folder per bag and a summary): the same rule for each file it writes into it.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.errors import OutputExistsError, OutputFolderError
from seated_occupant.io.digest import file_sha256
from seated_occupant.io.staging import signals_deferred, staging_folder, swap_in

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping
    from types import FrameType, TracebackType

__all__ = ["ADDED_NAME", "MARKER_NAME", "OutputCollection", "OutputFolder", "check_output_folder",
           "is_package_output"]

#: Name of the marker file in every output folder this package writes.
MARKER_NAME = ".seated_occupant_output"
#: In a folder of the user's that this package added files to (``--force``): which files, and their SHA-256.
ADDED_NAME = ".seated_occupant_added"


def is_package_output(folder: Path) -> bool:
    """Whether ``folder`` is a folder this package wrote (it holds the marker file)."""
    return not folder.is_symlink() and (folder / MARKER_NAME).is_file()


def _made_by(folder: Path) -> str:
    try:
        return str(json.loads((folder / MARKER_NAME).read_text(encoding="utf-8"))["tool"])
    except (OSError, ValueError, KeyError, TypeError):
        return "seated_occupant"


def _exists(path: Path) -> bool:
    return path.is_symlink() or path.exists()


def _added(folder: Path) -> dict[str, dict[str, str]] | None:
    """The files this package added to ``folder`` (name -> {"tool", "sha256"}): {} when it added none, None
    when an entry named :data:`ADDED_NAME` is there but is not this package's list (then it is the user's)."""
    path = folder / ADDED_NAME
    if not _exists(path):
        return {}
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
        entries = document["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if path.is_symlink() or document.get("package") != "seated_occupant" or not isinstance(entries, dict):
        return None
    return {str(k): v for k, v in entries.items() if isinstance(v, dict) and isinstance(v.get("sha256"), str)}


def _is_ours(folder: Path, name: str, added: Mapping[str, Mapping[str, str]], *, marked: bool = False,
             as_file: bool = False) -> bool:
    """Whether the entry ``name`` of ``folder`` may be replaced (by a file with ``as_file``): absent, or this
    package's. In a folder of the user's a file is ours when :data:`ADDED_NAME` lists it with its current
    SHA-256; in a marked folder (``marked``) every file is; a folder is ours when it carries the marker
    or is empty (and then only a folder takes its place)."""
    entry = folder / name
    if not _exists(entry):
        return True
    if entry.is_symlink():
        return False
    if entry.is_dir():
        return not as_file and (is_package_output(entry) or not any(entry.iterdir()))
    if marked:
        return True
    recorded = added.get(name)
    try:
        return recorded is not None and entry.is_file() and file_sha256(entry) == recorded["sha256"]
    except OSError:
        return False


def _clash(folder: Path, names: Iterable[str], *, marked: bool = False, files: Iterable[str] = ()) -> str | None:
    """What is wrong with writing ``names`` into ``folder`` (a user's entry would be replaced), or None;
    ``files``: those of the names that are written as files."""
    added = _added(folder)
    if added is None and not marked:
        names = [*names, ADDED_NAME]  # a file of that name that is not this package's list is the user's
    files = set(files)
    for name in sorted(set(names)):
        if not _is_ours(folder, name, added or {}, marked=marked, as_file=name in files):
            entry = folder / name
            kind = "folder" if entry.is_dir() and not entry.is_symlink() else "file"
            return (f"output folder {str(folder)!r}: --force adds this tool's files beside yours, but {str(entry)!r} "
                    f"is a {kind} it did not make and would be replaced (nothing of yours ever is); move it away or "
                    "choose another output folder")
    return None


def _check_path(path: Path) -> None:
    """Refuse a target that is a file, a symlink or lies inside a file (before anything is created)."""
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        msg = f"output {str(path)!r} exists and is not a folder; give a folder path"
        raise OutputFolderError(msg)
    for ancestor in path.parents:
        if _exists(ancestor):
            if not ancestor.is_dir():
                msg = f"output {str(path)!r}: {str(ancestor)!r} is a file, not a folder; give a folder path"
                raise OutputFolderError(msg)
            return


def check_output_folder(target: str | Path, *, force: bool = False, own_needs_force: bool = False,
                        names: Iterable[str] = ()) -> Path:
    """Return ``target`` as a Path if a tool may write it, else raise :class:`OutputFolderError`.

    Allowed: a path that does not exist (its parents are created later), an empty folder, a folder with
    the marker (with ``own_needs_force`` only with ``force``, else :class:`OutputExistsError`); with
    ``force`` also a folder of the user's, provided none of ``names`` (what the tool will write) is an
    entry there that is not this package's. A file, or a path inside one, is never allowed.
    """
    path = Path(target)
    _check_path(path)
    if not path.is_dir():
        return path
    if is_package_output(path):
        if own_needs_force and not force:
            msg = (f"output folder {str(path)!r} holds an earlier output (made by {_made_by(path)}); give --force "
                   "to replace it")
            raise OutputExistsError(msg)
        return path
    if any(path.iterdir()):
        if not force:
            msg = (f"output folder {str(path)!r} holds files this package did not make (no {MARKER_NAME} "
                   "marker); choose another folder, or give --force to add the new files beside them (none of "
                   "yours is replaced)")
            raise OutputFolderError(msg)
        problem = _clash(path, names)
        if problem is not None:
            raise OutputFolderError(problem)
    return path


def _has_foreign_files(folder: Path) -> bool:
    return folder.is_dir() and not is_package_output(folder) and any(folder.iterdir())


def _write_marker(folder: Path, tool: str, version: str) -> None:
    (folder / MARKER_NAME).write_text(json.dumps({"tool": tool, "package": "seated_occupant", "version": version})
                                      + "\n", encoding="utf-8")


def _record_added(folder: Path, tool: str, written: Mapping[str, str], removed: Iterable[str] = ()) -> None:
    """Update the folder's list of files this package added (name -> SHA-256), atomically."""
    entries = {k: v for k, v in (_added(folder) or {}).items() if k not in set(removed)}
    entries.update({name: {"tool": tool, "sha256": digest} for name, digest in written.items()})
    text = json.dumps({"package": "seated_occupant", "note": "files seated_occupant added to this folder of "
                       "yours (--force); it replaces or removes only these, and only while they hold these bytes",
                       "files": dict(sorted(entries.items()))}, indent=2) + "\n"
    staged = folder / f".{ADDED_NAME}.partial-{os.getpid()}"
    staged.write_text(text, encoding="utf-8")
    staged.replace(folder / ADDED_NAME)


def _missing_parents(path: Path) -> list[Path]:
    """The ancestors of ``path`` that do not exist yet, outermost first (created, and removed on failure)."""
    missing = []
    for ancestor in path.parents:
        if _exists(ancestor):
            break
        missing.append(ancestor)
    return missing[::-1]


def _remove_empty(folders: Iterable[Path]) -> None:
    for folder in sorted(folders, key=lambda p: len(p.parts), reverse=True):
        try:
            folder.rmdir()  # only while empty: never anything that appeared meanwhile
        except OSError:
            pass


class _TermAsInterrupt:
    """SIGTERM raises KeyboardInterrupt while active (so the temporary folder is removed), where nothing else
    handles it: the main thread with the default handler."""

    def __init__(self) -> None:
        self._previous: Any = None

    def __enter__(self) -> None:
        if threading.current_thread() is threading.main_thread() \
                and signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            self._previous = signal.signal(signal.SIGTERM, _raise_interrupt)

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGTERM, self._previous)
            self._previous = None


def _raise_interrupt(number: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt(signal.Signals(number).name)


class OutputFolder:
    """Context manager: a temporary folder swapped into ``target`` on success, removed on any error.

    ``owned_names``: the names this tool may write into the folder, checked before the work when the
    target is a folder of the user's (``force``): a clash with one of the user's entries is refused then
    (it is refused in any case before anything moves). ``own_needs_force``: the package's own earlier
    output is replaced only with ``force`` too.
    """

    def __init__(self, target: str | Path, *, tool: str, version: str, force: bool = False,
                 owned_names: tuple[str, ...] = (), own_needs_force: bool = False) -> None:
        self.target = check_output_folder(target, force=force, own_needs_force=own_needs_force, names=owned_names)
        self.tool = tool
        self.version = version
        self.force = force
        self.owned_names = owned_names
        self.own_needs_force = own_needs_force
        self._tmp: Path | None = None
        self._created: list[Path] = []
        self._signals = _TermAsInterrupt()

    def __enter__(self) -> Path:
        parent = self.target.parent
        self._created = _missing_parents(self.target)
        self._signals.__enter__()
        try:
            parent.mkdir(parents=True, exist_ok=True)
            # The staging folder becomes the output folder: the user's umask decides its mode (a 0700
            # temporary folder made every output unreadable to the user's group).
            self._tmp = staging_folder(parent, self.target.name)
        except OSError as exc:
            self._signals.__exit__()
            _remove_empty(self._created)
            msg = f"output folder {str(self.target)!r}: cannot create it ({exc.strerror or exc})"
            raise OutputFolderError(msg) from None
        return self._tmp

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        tmp = self._tmp
        assert tmp is not None
        try:
            if kind is not None:
                return
            try:
                if _has_foreign_files(self.target):
                    self._merge(tmp)
                else:
                    _write_marker(tmp, self.tool, self.version)
                    self._swap(tmp)
            except OSError as exc:
                if isinstance(exc, OutputFolderError):
                    raise
                where = exc.filename2 or exc.filename or self.target
                msg = f"output folder {str(self.target)!r}: cannot write {str(where)!r} ({exc.strerror or exc})"
                raise OutputFolderError(msg) from None
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
            if not self.target.exists():
                _remove_empty(self._created)
            self._signals.__exit__()

    def _merge(self, tmp: Path) -> None:
        # --force on a folder of the user's: add our files, replace only ours, leave no marker (it stays theirs).
        written = sorted(entry.name for entry in tmp.iterdir())
        problem = _clash(self.target, written, files=[n for n in written if not (tmp / n).is_dir()])  # before moving
        if problem is not None:
            raise OutputFolderError(problem)
        added = _added(self.target) or {}
        # Files an earlier run of this tool added and this one did not write again (a plot left out now):
        # removed while they still hold the bytes written then (else they are the user's now).
        stale = [name for name, entry in added.items() if entry.get("tool") == self.tool and name not in written
                 and _is_ours(self.target, name, added) and (self.target / name).is_file()]
        digests: dict[str, str] = {}
        with signals_deferred():
            for name in written:
                new, old = tmp / name, self.target / name
                if new.is_dir():
                    _write_marker(new, self.tool, self.version)  # so that a later forced run knows it as ours
                    if old.is_dir() and any(old.iterdir()):
                        old.rename(tmp / f".replaced-{name}")  # ours (checked above); removed with tmp
                else:
                    digests[name] = file_sha256(new)
                new.replace(old)
            for name in stale:
                (self.target / name).unlink(missing_ok=True)
            _record_added(self.target, self.tool, digests, removed=stale)

    def _swap(self, tmp: Path) -> None:
        # Checked again: another process may have put something there while this one was working.
        check_output_folder(self.target, force=self.force, own_needs_force=self.own_needs_force)
        swap_in(tmp, self.target)


class OutputCollection:
    """Context manager: a folder that gathers outputs (``process --out DIR``) and is never replaced whole.

    The same rule as :class:`OutputFolder`: a folder that does not exist, or is empty, becomes this
    package's (marked); a folder with the marker is written into; a folder of the user's only with
    ``force``, and then ``names`` (the files :meth:`write` will write) must not clash with the user's.
    Subfolders are :class:`OutputFolder` targets of their own. On an error or an interrupt, a folder
    that this run created and that holds nothing but the marker is removed again (and the marker taken
    out of a folder that was empty), so a failed run leaves no trace.
    """

    def __init__(self, target: str | Path, *, tool: str, version: str, force: bool = False,
                 names: tuple[str, ...] = ()) -> None:
        self.target = check_output_folder(target, force=force, names=names)
        if self.target.is_dir() and any(self.target.iterdir()):  # the names are files (in a folder of ours too)
            problem = _clash(self.target, names, marked=is_package_output(self.target), files=names)
            if problem is not None:
                raise OutputFolderError(problem)
        self.tool, self.version, self.force, self.names = tool, version, force, names
        self._created: list[Path] = []
        self._marked = False
        self._signals = _TermAsInterrupt()

    def __enter__(self) -> OutputCollection:
        self._created = _missing_parents(self.target) + ([] if _exists(self.target) else [self.target])
        self._signals.__enter__()
        try:
            self.target.mkdir(parents=True, exist_ok=True)
            if not is_package_output(self.target) and not any(self.target.iterdir()):
                _write_marker(self.target, self.tool, self.version)
                self._marked = True
        except OSError as exc:
            self._signals.__exit__()
            _remove_empty(self._created)
            msg = f"output folder {str(self.target)!r}: cannot create it ({exc.strerror or exc})"
            raise OutputFolderError(msg) from None
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        try:
            if kind is not None and self._marked and [p.name for p in self.target.iterdir()] == [MARKER_NAME]:
                (self.target / MARKER_NAME).unlink()
                _remove_empty(self._created)
        except OSError:
            pass
        finally:
            self._signals.__exit__()

    def write(self, files: Mapping[str, bytes]) -> None:
        """Write ``files`` (name -> bytes) into the folder, each atomically; OutputFolderError on a clash."""
        foreign = not is_package_output(self.target)
        problem = _clash(self.target, files, marked=not foreign, files=files)
        if problem is not None:
            raise OutputFolderError(problem)
        try:
            with signals_deferred():
                for name, data in files.items():
                    staged = self.target / f".{name}.partial-{os.getpid()}"
                    try:
                        staged.write_bytes(data)
                        staged.replace(self.target / name)
                    finally:
                        staged.unlink(missing_ok=True)
                if foreign:
                    _record_added(self.target, self.tool, {n: hashlib.sha256(d).hexdigest() for n, d in files.items()})
        except OSError as exc:
            msg = (f"output folder {str(self.target)!r}: cannot write {str(exc.filename or self.target)!r} "
                   f"({exc.strerror or exc})")
            raise OutputFolderError(msg) from None
