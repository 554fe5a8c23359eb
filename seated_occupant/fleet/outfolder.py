"""The fleet's output folder under the package-wide overwrite rule.

Fleet writes these names in ``--out DIR`` (:data:`FLEET_NAMES`): ``fleet.json``, ``results.parquet``,
``results.csv``, ``report.html``, ``summary/``, ``parts/`` and, with ``--reports``, ``reports/``. Unlike the
other commands' output it is updated in place (a run resumes from ``parts/``), so the rule is applied name by
name:

* A folder carrying the package's marker (:func:`~seated_occupant.io.outdir.is_package_output`) is the
  package's own: fleet replaces its names there and resumes. A missing or empty folder becomes fleet's own
  (created and marked). Nothing else makes a folder fleet's own: a ``fleet.json`` in it does not.
* Any other folder is the user's: refused without ``force``. With ``force`` fleet adds its files beside the
  user's, and each fleet name already there must be fleet's own from an earlier forced run: a folder that
  carries the marker (fleet marks its subfolders there), or a file whose SHA-256 fleet recorded in
  ``parts/`` (:data:`OWN_FILES_NAME`). Anything else under a fleet name, a user's file, folder or symlink,
  is refused before any work, naming the path: nothing of the user's is deleted or replaced.

Nothing is created before :meth:`FleetOutput.create` (called once the inputs and the cluster are known
good), and until the run has finished a recording :meth:`FleetOutput.rollback` removes what it created.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant import __version__
from seated_occupant.errors import OutputFolderError, ParameterError
from seated_occupant.fleet.table import CSV_NAME, TABLE_NAME
from seated_occupant.io.digest import file_sha256
from seated_occupant.io.outdir import MARKER_NAME, is_package_output

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

__all__ = ["FLEET_NAMES", "MANIFEST_NAME", "OWN_FILES_NAME", "FleetOutput", "OutputKind"]

MANIFEST_NAME = "fleet.json"
PARTS_NAME, SUMMARY_NAME, REPORTS_NAME = "parts", "summary", "reports"
REPORT_PAGE_NAME = "report.html"  # written by fleet/report_page.py
FILE_NAMES = (MANIFEST_NAME, TABLE_NAME, CSV_NAME, REPORT_PAGE_NAME)
FOLDER_NAMES = (PARTS_NAME, SUMMARY_NAME, REPORTS_NAME)
FLEET_NAMES = FILE_NAMES + FOLDER_NAMES
#: In ``parts/`` of a user's folder: the SHA-256 of each top-level file fleet wrote there.
OWN_FILES_NAME = ".fleet_own_files.json"


class OutputKind(str, Enum):
    """What ``--out`` was when the run started."""

    NEW = "new"  # missing or empty: becomes fleet's own
    OWN = "own"  # carries the package's marker
    USERS = "user's"  # a folder of the user's, written into with force


def _write_marker(folder: Path) -> None:
    (folder / MARKER_NAME).write_text(json.dumps({"tool": "fleet", "package": "seated_occupant",
                                                  "version": __version__}) + "\n", encoding="utf-8")


def _check_parent(out_dir: Path, given: str) -> None:
    """The first existing ancestor of a new ``out_dir`` must be a folder this process may write in."""
    ancestor = out_dir
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputFolderError(f"--out {given!r}: {str(ancestor)!r} is a file, so no folder can be made in it")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputFolderError(f"--out {given!r}: cannot create it, {str(ancestor)!r} is not writable")


class FleetOutput:
    """The ``--out`` folder of one run: checked at construction, created by :meth:`create`."""

    def __init__(self, out_dir: str | os.PathLike[str], *, force: bool, reports: bool) -> None:
        given = str(out_dir)
        if not given.strip():
            raise ParameterError("--out '': empty; name the output folder")
        self.root = Path(out_dir).expanduser().resolve()
        self.reports = reports
        self.parts_dir = self.root / PARTS_NAME
        self.summary_dir = self.root / SUMMARY_NAME
        self.reports_dir = self.root / REPORTS_NAME if reports else None
        self._created: list[Path] = []
        self._first_run = not (self.root / MANIFEST_NAME).exists()
        self._own_files: dict[str, list[str]] = {}
        if self.root.exists() and not self.root.is_dir():
            raise OutputFolderError(f"--out {given!r}: exists and is not a folder")
        if not self.root.exists():
            _check_parent(self.root, given)
            self.kind = OutputKind.NEW
        elif is_package_output(self.root):
            self.kind = OutputKind.OWN
        elif not any(self.root.iterdir()):
            self.kind = OutputKind.NEW
        elif not force:
            raise OutputFolderError(f"--out {given!r}: a folder that holds files this package did not make (no "
                                    f"{MARKER_NAME} marker); choose another folder, or --force to add fleet's files "
                                    "beside them (none of yours is replaced)")
        else:
            self.kind = OutputKind.USERS
            self._check_users_folder()

    def _names(self) -> tuple[str, ...]:
        return tuple(n for n in FLEET_NAMES if n != REPORTS_NAME or self.reports)

    def _check_users_folder(self) -> None:
        """Every fleet name in the user's folder is fleet's own from an earlier forced run, or absent."""
        ledger = self.parts_dir / OWN_FILES_NAME
        if self.parts_dir.is_dir() and not self.parts_dir.is_symlink() and is_package_output(self.parts_dir):
            try:
                self._own_files = {str(k): [str(d) for d in v] for k, v in json.loads(ledger.read_text()).items()}
            except (OSError, ValueError, AttributeError, TypeError):
                self._own_files = {}
        for name in self._names():
            self._check_name(name)

    def _check_name(self, name: str) -> None:
        """In a user's folder: ``name`` is absent or fleet's own, else OutputFolderError naming the path."""
        path = self.root / name
        if self.kind is not OutputKind.USERS or not (path.exists() or path.is_symlink()):
            return
        if name in FOLDER_NAMES:
            ours = path.is_dir() and not path.is_symlink() and is_package_output(path)
        else:
            ours = path.is_file() and not path.is_symlink() and file_sha256(path) in self._own_files.get(name, [])
        if not ours:
            what = "symlink" if path.is_symlink() else "folder" if path.is_dir() else "file"
            raise OutputFolderError(f"--out {str(self.root)!r}: --force adds fleet's files beside yours, but "
                                    f"{str(path)!r} is a {what} fleet did not make and would be replaced; move it "
                                    "away or choose another folder")

    # -- creating and writing ------------------------------------------------------------------------------

    def _mkdir(self, folder: Path, *, mark: bool) -> None:
        missing = []
        step = folder
        while not step.exists():
            missing.append(step)
            step = step.parent
        folder.mkdir(parents=True, exist_ok=True)
        self._created.extend(reversed(missing))
        if mark and not is_package_output(folder):
            _write_marker(folder)
            self._created.append(folder / MARKER_NAME)

    def create(self) -> None:
        """Create the folder (marked, when new) and ``parts/`` (and ``reports/``); OutputFolderError if it fails."""
        users = self.kind is OutputKind.USERS
        try:
            self._mkdir(self.root, mark=self.kind is OutputKind.NEW)
            for folder in (self.parts_dir, self.reports_dir):
                if folder is not None:
                    self._mkdir(folder, mark=users)
        except OSError as error:
            raise OutputFolderError(f"--out {str(self.root)!r}: cannot create {str(error.filename or self.root)!r} "
                                    f"({error.strerror or error})") from None

    def summary_folder(self) -> Path:
        """``summary/``, created (and marked in a user's folder) on first use."""
        self._check_name(SUMMARY_NAME)  # again: the user may have made one while the run was going on
        self._mkdir(self.summary_dir, mark=self.kind is OutputKind.USERS)
        return self.summary_dir

    def replace_file(self, name: str, write: Callable[[Path], object]) -> None:
        """Write top-level file ``name`` through a temporary file, atomically; recorded in a user's folder."""
        final = self.root / name
        existed = final.exists()
        temporary = final.with_name(f".{name}.{uuid.uuid4().hex}.tmp")
        try:
            write(temporary)
            self._check_name(name)  # again, just before: the user may have made one while the run was going on
            if self.kind is OutputKind.USERS:
                # Recorded before the rename, beside the digest of what is there now: an interruption between
                # the two leaves a file that a later forced run still knows as fleet's own.
                current = self._own_files.get(name, [])[-1:]
                self._save_own_files({**self._own_files, name: [*current, file_sha256(temporary)]})
            os.replace(temporary, final)
        finally:
            temporary.unlink(missing_ok=True)
        if not existed:
            self._created.append(final)
        if self.kind is OutputKind.USERS:
            self._save_own_files({**self._own_files, name: self._own_files[name][-1:]})

    def write_manifest(self, content: Mapping[str, Any]) -> None:  # Any: JSON/YAML-ready values of mixed types
        """Write ``fleet.json``."""
        text = json.dumps(content, indent=2) + "\n"
        self.replace_file(MANIFEST_NAME, lambda path: path.write_text(text, encoding="utf-8"))

    def _save_own_files(self, own: dict[str, list[str]]) -> None:
        ledger = self.parts_dir / OWN_FILES_NAME
        temporary = ledger.with_name(f"{ledger.name}.{uuid.uuid4().hex}.tmp")
        temporary.write_text(json.dumps(own, indent=2) + "\n", encoding="utf-8")
        os.replace(temporary, ledger)
        self._own_files = own

    @property
    def is_first_run(self) -> bool:
        """Whether there was no fleet output here before this run (no ``fleet.json``)."""
        return self._first_run

    def rollback(self) -> None:
        """Remove what this run created (a run that finished no recording leaves no trace)."""
        for path in reversed(self._created):
            if not path.is_dir() or path.is_symlink():
                path.unlink(missing_ok=True)
            elif path == self.root or path in self.root.parents:
                try:
                    path.rmdir()  # only if empty: never anything that is not this run's
                except OSError:
                    pass
            else:
                shutil.rmtree(path, ignore_errors=True)  # parts/, summary/ or reports/, made by this run
        self._created.clear()
