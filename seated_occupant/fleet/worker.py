"""What a Dask worker runs for one recording: process it, turn the report into rows, write the part file.

The task returns its rows as well (a few kB), so the client can write the part itself where the worker's
copy is not visible to it; the write is idempotent either way (:mod:`seated_occupant.fleet.parts`). A task
whose part already exists (Dask running it a second time) returns the stored rows without processing.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.errors import SeatedOccupantError
from seated_occupant.fleet.adapter import load_processor
from seated_occupant.fleet.parts import part_path, read_part, write_part
from seated_occupant.fleet.rows import RunTime, failure_row, rows_from_report
from seated_occupant.fleet.schema import Status

if TYPE_CHECKING:
    from seated_occupant.fleet.tasks import FleetTask

__all__ = ["THREAD_LIMIT_ENV", "TaskOutcome", "run_task", "worker_versions"]

#: Each worker is one single-threaded process: numerical libraries must not start thread pools of their own
#: (2 workers x 2 BLAS threads on 2 cores would oversubscribe the machine).
THREAD_LIMIT_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                    "MKL_NUM_THREADS": "1"}


class TaskOutcome(NamedTuple):
    """What a task sends back to the client (small: the rows of one recording and a few numbers)."""

    key: str
    status: str
    duration_s: float  # of signal processed (0 for a failed recording)
    rows: list[dict[str, Any]]
    written: bool  # this run created the part file (False: it existed, or could not be written here)


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def _error_text(path: str, error: BaseException) -> str:
    """The row's error text: names the recording, and for an unexpected error its type and where it rose."""
    text = str(error)
    if not isinstance(error, SeatedOccupantError):
        frame = traceback.extract_tb(error.__traceback__)[-1] if error.__traceback__ else None
        where = f" (at {Path(frame.filename).name}:{frame.lineno})" if frame else ""
        text = f"{type(error).__name__}: {text}{where}"
    return text if path in text else f"{path}: {text}"


def _process(task: FleetTask) -> list[dict[str, Any]]:  # Any: JSON/YAML-ready values of mixed types
    started_utc = datetime.now(timezone.utc)
    start = time.perf_counter()
    recording = task.recording

    def runtime() -> RunTime:
        return RunTime(_worker_name(), started_utc, time.perf_counter() - start)

    if not os.path.exists(recording.path):
        message = (f"{recording.path}: not found on worker host {socket.gethostname()} (on a cluster every worker "
                   "must see the recordings under the same path)")
        return [failure_row(task, Status.FAILED, message, runtime())]
    try:
        processor = load_processor(task.run.processor)
        report = processor(recording.path, options=task.run.options, occupant_file=task.run.occupant_file,
                           report_dir=task.reports_dir)
        return rows_from_report(task, report, runtime())
    except Exception as error:  # noqa: BLE001 - any failure of one recording becomes its row, never a stopped fleet
        return [failure_row(task, Status.FAILED, _error_text(recording.path, error), runtime())]


def run_task(task: FleetTask) -> TaskOutcome:
    """Process one recording (the Dask task function)."""
    existing = part_path(task.parts_dir, task.key)
    if existing.exists():
        rows = read_part(existing).to_pylist()
        return TaskOutcome(task.key, rows[0]["status"], _signal_seconds(rows), rows, False)
    rows = _process(task)
    try:
        written = write_part(task.parts_dir, task.key, rows)
    except OSError:
        written = False  # the client writes it from the returned rows (out dir not visible here)
    return TaskOutcome(task.key, rows[0]["status"], _signal_seconds(rows), rows, written)


def _signal_seconds(rows: list[dict[str, Any]]) -> float:  # Any: JSON/YAML-ready values of mixed types
    duration = rows[0].get("duration_s")
    return float(duration) if rows[0]["status"] == Status.OK.value and duration is not None else 0.0


def worker_versions() -> dict[str, str]:
    """seated_occupant's version and install location on this worker (checked against the client's)."""
    import seated_occupant

    return {"version": seated_occupant.__version__, "host": socket.gethostname(),
            "location": str(Path(seated_occupant.__file__).parent)}
