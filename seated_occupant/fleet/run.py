"""A fleet run: check, discover, skip what is done, process the rest on Dask, consolidate, summarise.

Output folder layout (``--out DIR``; what may be written where is :mod:`seated_occupant.fleet.outfolder`'s)::

    fleet.json        manifest: the run's provenance, counts and state
    parts/KEY.parquet one part file per finished recording (see parts.py)
    results.parquet   the consolidated table (schema.py), results.csv the same rows
    report.html       the fleet report: recordings table, distributions, links to reports/ (report_page.py)
    summary/          plots and summary.txt (summary.py)
    reports/NAME-KEY/NAME/ process's output folder per recording: outputs/, report.json, plots (--reports)

Order: the cluster settings and processing options are checked first (one line each, at once), then the
recordings are found and the output folder checked, then the cluster is started or reached; only then is
the output folder created, so a run refused or failing before that leaves nothing behind. SIGINT (and
SIGTERM, which the command turns into the same) stops the run: running tasks are cancelled, the cluster
is stopped within seconds, every finished part is kept, the table is consolidated from them and the run
returns :data:`INTERRUPTED` (exit 130). A run that created the output and finished no recording removes
what it created. Every count printed or written comes from :mod:`seated_occupant.fleet.tally`.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import TYPE_CHECKING, Any, TextIO

from seated_occupant import __version__
from seated_occupant.errors import ClusterError, OutputFolderError, ParameterError
from seated_occupant.fleet.adapter import DEFAULT_PROCESSOR, PROCESS_OPTIONS
from seated_occupant.fleet.cluster import Cluster, ClusterSettings, check_settings, connect
from seated_occupant.fleet.inputs import discover
from seated_occupant.fleet.outfolder import MANIFEST_NAME, FleetOutput
from seated_occupant.fleet.parts import part_path, part_state, remove_parts, write_part
from seated_occupant.fleet.rows import RunTime, failure_row
from seated_occupant.fleet.schema import Status
from seated_occupant.fleet.tally import Tally, tally
from seated_occupant.fleet.tasks import FleetTask, make_tasks, run_identity
from seated_occupant.fleet.worker import TaskOutcome, run_task
from seated_occupant.occupant.shipped import DEFAULT_OCCUPANT

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator, Mapping, Sequence
    from pathlib import Path

__all__ = ["INTERRUPTED", "MANIFEST_NAME", "FleetConfig", "FleetResult", "run_fleet"]

INTERRUPTED = 130
_HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@dataclass(frozen=True, kw_only=True)
class FleetConfig:
    """One fleet command.

    Attributes:
        inputs: bag folders, .mcap files and folders to search.
        list_files: text files naming more inputs, one per line.
        out_dir: the output folder.
        options: process options for every recording (:data:`~seated_occupant.fleet.adapter.PROCESS_OPTIONS`:
            topic, namespace, param, salvage); left out ones take process's defaults.
        occupant_file: occupant parameter file (None: the shipped one).
        processor: ``module:function`` processing one recording (default: the process pipeline).
        reports: also write each recording's output bag, report and plots.
        force: redo every recording; into a folder of the user's, add fleet's files beside the user's (refused
            before any work where one of its names is taken; see :mod:`seated_occupant.fleet.outfolder`).
        retry_failed: redo recordings whose earlier run failed or killed its workers (otherwise skip them too).
        cluster: where to run.
        progress: progress line on stderr (None: when stderr is a terminal).
    """

    inputs: Sequence[str] = ()
    list_files: Sequence[str] = ()
    out_dir: str
    options: Mapping[str, Any] = field(default_factory=dict)
    occupant_file: str | None = None
    processor: str = DEFAULT_PROCESSOR
    reports: bool = False
    force: bool = False
    retry_failed: bool = True
    cluster: ClusterSettings = field(default_factory=ClusterSettings)
    progress: bool | None = None


@dataclass(frozen=True, kw_only=True)
class FleetResult:
    """What a run did; every count comes from its :class:`~seated_occupant.fleet.tally.Tally`."""

    tally: Tally
    elapsed_s: float
    interrupted: bool
    table: Path | None  # None: nothing written (interrupted before any recording finished)

    @property
    def recordings(self) -> int:
        """Recordings named by the run."""
        return self.tally.recordings

    @property
    def skipped(self) -> int:
        """Recordings already done by an earlier run."""
        return self.tally.already_done

    @property
    def processed(self) -> int:
        """Recordings finished by this run (ok or not)."""
        return self.tally.processed

    @property
    def counts(self) -> Mapping[str, int]:
        """Recordings in the table by status."""
        return self.tally.counts

    @property
    def signal_hours(self) -> float:
        """Hours of signal processed ok by this run."""
        return self.tally.signal_s / 3600

    @property
    def exit_code(self) -> int:
        """0 when every recording is in the table as ok, 1 when some failed, 130 when interrupted."""
        if self.interrupted:
            return INTERRUPTED
        return 0 if self.tally.all_ok else 1


class _Progress:
    """One updating line on a terminal: recordings done / total, signal hours per second."""

    def __init__(self, total: int, *, stream: TextIO, enabled: bool) -> None:
        self.total, self.stream, self.enabled = total, stream, enabled
        self.done = self.not_ok = 0
        self.signal_s = 0.0
        self.start = time.perf_counter()
        self.shown = False

    def _show(self) -> None:
        elapsed = max(time.perf_counter() - self.start, 1e-9)
        self.stream.write(f"\rfleet: {self.done}/{self.total} recordings ({self.not_ok} not ok), "
                          f"{self.signal_s / 3600:.3g} h of signal, {self.signal_s / 3600 / elapsed:.3g} h/s, "
                          f"{self.done / elapsed:.3g} recordings/s ")
        self.stream.flush()
        self.shown = True

    def update(self, outcome_status: str, duration_s: float) -> None:
        self.done += 1
        self.not_ok += outcome_status != Status.OK.value
        self.signal_s += duration_s if outcome_status == Status.OK.value else 0.0
        if self.enabled:
            self._show()

    def close(self, final: Tally) -> None:
        """The line's last state, from the run's tally (what the closing line says too), then a newline."""
        if not self.enabled or not (self.shown or final.processed):
            return
        not_ok = final.processed - final.processed_counts.get(Status.OK.value, 0)
        if (self.done, self.not_ok) != (final.processed, not_ok):  # a part that landed after the last update
            self.done, self.not_ok, self.signal_s = final.processed, not_ok, final.signal_s
            self._show()
        self.stream.write("\n")
        self.stream.flush()


def _outcome_of(future: Any, task: FleetTask) -> TaskOutcome:  # Any: Dask and pyarrow objects are untyped
    """The task's outcome; an error Dask raised instead (KilledWorker, a lost task) becomes its row."""
    from distributed import KilledWorker

    if future.status != "error":
        outcome: TaskOutcome = future.result()
        return outcome
    error = future.exception()
    worker_died = isinstance(error, KilledWorker)
    status = Status.WORKER_DIED if worker_died else Status.FAILED
    text = (f"{task.recording.path}: the worker processing it died each time it was tried (Dask KilledWorker; out "
            "of memory or a crash in native code)") if worker_died else f"{type(error).__name__}: {error}"
    row = failure_row(task, status, text, RunTime("", datetime.now(timezone.utc), 0.0))
    return TaskOutcome(task.key, status.value, 0.0, [row], False)


def _ignore_signals() -> None:
    if threading.current_thread() is threading.main_thread():
        for number in _HELD_SIGNALS:
            signal.signal(number, signal.SIG_IGN)


@contextmanager
def _signal_handlers_kept() -> Iterator[None]:
    """Restore SIGINT and SIGTERM handlers on the way out (the run ignores them while it stops cleanly)."""
    main = threading.current_thread() is threading.main_thread()
    saved = {number: signal.getsignal(number) for number in _HELD_SIGNALS} if main else {}
    try:
        yield
    finally:
        for number, handler in saved.items():
            signal.signal(number, handler)


# Any: JSON/YAML-ready values of mixed types
def _check_processing(options: Mapping[str, Any], occupant_file: Path) -> None:
    """Refuse bad --param and --occupant values before any cluster starts (process's own checks)."""
    from seated_occupant.io.occupant_file import load_occupant

    if options["param"]:
        from seated_occupant.offline.bag_process import live_settings

        live_settings(list(options["param"]), occupant_file=occupant_file)
    load_occupant(occupant_file)


def _plan(tasks: Sequence[FleetTask], parts_dir: Path, *, force: bool, retry_failed: bool
          ) -> tuple[list[FleetTask], list[str]]:
    """Tasks to run (all with ``force``; those without a readable part; those not ok, to retry), and a
    note for each damaged part (its recording is redone)."""
    todo, notes = [], []
    for task in tasks:
        path = part_path(parts_dir, task.key)
        if force or not path.exists():
            todo.append(task)
            continue
        state = part_state(path)
        if state.status is None:
            notes.append(f"{path}: damaged part of {task.recording.path} ({state.damage}); that recording is redone")
            todo.append(task)
        elif state.status != Status.OK.value and retry_failed:
            todo.append(task)
    return todo, notes


def run_fleet(config: FleetConfig, *, stream: TextIO | None = None,
              on_cluster: Callable[[Cluster], None] | None = None) -> FleetResult:
    """Run a fleet command, its lines on ``stream`` (default: stderr); ``on_cluster`` is called once the cluster
    is up (tests use it to kill a worker)."""
    from seated_occupant.occupant.shipped import resolve_occupant_file

    start = time.perf_counter()
    stream = sys.stderr if stream is None else stream
    check_settings(config.cluster)
    unknown = sorted(set(config.options) - set(PROCESS_OPTIONS))
    if unknown:
        raise ParameterError(f"fleet options {', '.join(unknown)}: unknown; known: {', '.join(PROCESS_OPTIONS)}")
    # Defaults filled in, so that leaving an option out and giving its default are the same run.
    options = {**PROCESS_OPTIONS, **config.options}
    if config.occupant_file is not None and not str(config.occupant_file).strip():
        raise ParameterError("--occupant '': empty; name an occupant file or a shipped occupant, or leave the "
                             "option out for the default one")
    occupant_file = resolve_occupant_file(config.occupant_file)
    _check_processing(options, occupant_file)
    recordings = discover(config.inputs, list_files=config.list_files)
    output = FleetOutput(config.out_dir, force=config.force, reports=config.reports)
    run = run_identity(options, occupant_file=occupant_file, processor=config.processor)
    tasks = make_tasks(recordings, run, parts_dir=output.parts_dir, reports_dir=output.reports_dir)
    todo, damaged = _plan(tasks, output.parts_dir, force=config.force, retry_failed=config.retry_failed)
    for note in damaged:
        print(f"fleet: {note}", file=stream, flush=True)
    manifest: dict[str, Any] = {
        "tool": "seated_occupant fleet", "package_version": __version__, "run_digest": run.digest,
        "options": dict(run.options), "occupant_file": run.occupant_file, "occupant_sha256": run.occupant_sha256,
        "processor": run.processor, "inputs": list(config.inputs), "list_files": list(config.list_files),
        "recordings": len(tasks), "started_utc": datetime.now(timezone.utc).isoformat(), "state": "running",
    }
    show = stream.isatty() if config.progress is None else config.progress
    progress = _Progress(len(todo), stream=stream, enabled=show)
    with _signal_handlers_kept():
        cluster = connect(config.cluster) if todo else None  # before anything is created
        interrupted = completed = False
        try:
            try:
                output.create()
                output.write_manifest(manifest)
                remove_parts(part_path(output.parts_dir, t.key) for t in todo)  # to redo: failed, damaged, forced
                if cluster is not None:
                    interrupted = _run_on_cluster(cluster, todo, output.parts_dir, progress, stream, on_cluster,
                                                  occupant=str(config.occupant_file or DEFAULT_OCCUPANT))
                completed = not interrupted
            finally:
                if cluster is not None:
                    _ignore_signals()  # stopping the cluster takes seconds: never leave it half done
                    cluster.close(prompt=not completed)
        except BaseException as error:
            _ignore_signals()
            _abandon(output, manifest, tasks, error)
            raise
        _ignore_signals()  # consolidation is short: never leave it half done
        return _finish(output, manifest, tasks, todo, interrupted=interrupted, progress=progress, start=start)


def _finished_any(output: FleetOutput, tasks: Sequence[FleetTask]) -> bool:
    return any(part_path(output.parts_dir, t.key).exists() for t in tasks)


# Any: JSON/YAML-ready values of mixed types
def _abandon(output: FleetOutput, manifest: dict[str, Any], tasks: Sequence[FleetTask], error: BaseException) -> None:
    """After a failure: remove what a run that finished nothing created, else say in fleet.json why it stopped."""
    if output.is_first_run and not _finished_any(output, tasks):
        output.rollback()
        return
    try:
        state = "interrupted" if isinstance(error, KeyboardInterrupt) else f"failed: {error}"
        output.write_manifest({**manifest, "state": state, "finished_utc": datetime.now(timezone.utc).isoformat()})
    except OSError:
        pass  # the error being raised says more than this one


# Any: JSON/YAML-ready values of mixed types
def _finish(output: FleetOutput, manifest: dict[str, Any], tasks: Sequence[FleetTask], todo: Sequence[FleetTask], *,
            interrupted: bool, progress: _Progress, start: float) -> FleetResult:
    """Consolidate, summarise and write the manifest; the result with the run's tally."""
    todo_keys = {t.key for t in todo}
    if interrupted and output.is_first_run and not _finished_any(output, tasks):
        output.rollback()  # interrupted before any recording finished: no trace of this run
        final = tally([], recordings=len(tasks), todo_keys=todo_keys)
        progress.close(final)
        return FleetResult(tally=final, elapsed_s=time.perf_counter() - start, interrupted=True, table=None)
    from seated_occupant.fleet.report_page import REPORT_PAGE_NAME, write_report_page
    from seated_occupant.fleet.summary import write_summary

    rows = _table(output, [t.key for t in tasks], fresh=bool(todo)).to_pylist()
    final = tally(rows, recordings=len(tasks), todo_keys=todo_keys)
    progress.close(final)
    finished = {**manifest, "state": "interrupted" if interrupted else "complete", "counts": dict(final.counts),
                "finished_utc": datetime.now(timezone.utc).isoformat()}
    try:
        write_summary(rows, output.summary_folder(), counts=final.counts)
        output.replace_file(REPORT_PAGE_NAME, lambda path: write_report_page(rows, path, manifest=finished,
                                                                             out_dir=output.root))
        output.write_manifest(finished)
    except OSError as error:
        raise OutputFolderError(f"--out {str(output.root)!r}: cannot write {str(error.filename or output.root)!r} "
                                f"({error.strerror or error})") from None
    return FleetResult(tally=final, elapsed_s=time.perf_counter() - start, interrupted=interrupted,
                       table=output.root / "results.parquet")


# Any: Dask and pyarrow objects are untyped
def _table(output: FleetOutput, keys: Sequence[str], *, fresh: bool) -> Any:
    """The consolidated table: rebuilt from the parts unless the one on disk already holds exactly ``keys``."""
    from seated_occupant.fleet.table import TABLE_NAME, consolidate, read_table

    if not fresh and (output.root / TABLE_NAME).exists():
        try:
            table = read_table(output.root)
            if set(table.column("task_key").to_pylist()) == set(keys):
                return table
        except Exception:  # noqa: BLE001 - the cluster is being stopped anyway
            pass
    try:
        return consolidate(output.root, output.parts_dir, keys, replace=output.replace_file)
    except OSError as error:
        raise OutputFolderError(f"--out {str(output.root)!r}: cannot write the table ({error.strerror or error})"
                                ) from None


def _run_on_cluster(cluster: Cluster, todo: Sequence[FleetTask], parts_dir: Path, progress: _Progress,
                    stream: TextIO, on_cluster: Callable[[Cluster], None] | None, *, occupant: str) -> bool:
    """Process ``todo`` on the cluster (``occupant`` named on the first line), writing each outcome's part;
    True if SIGINT stopped it."""
    from distributed import as_completed
    from distributed.comm.core import CommClosedError

    by_key = {t.key: t for t in todo}
    futures: list[Any] = []
    try:
        print(f"fleet: {len(todo)} recording(s) to process on the {cluster.description} (occupant "
              f"{occupant})", file=stream, flush=True)
        if cluster.dashboard:
            print(f"fleet: Dask dashboard at {cluster.dashboard}", file=stream, flush=True)
        if on_cluster is not None:
            on_cluster(cluster)
        futures = cluster.client.map(run_task, list(todo), key=[f"fleet-{t.key}" for t in todo], pure=False)
        for future in as_completed(futures, loop=cluster.client.loop):
            task = by_key[future.key.removeprefix("fleet-")]
            outcome = _outcome_of(future, task)
            if not part_path(parts_dir, task.key).exists():
                try:
                    write_part(parts_dir, task.key, outcome.rows)
                except OSError as error:
                    raise OutputFolderError(f"{parts_dir}: cannot write the part of {task.recording.path} "
                                            f"({error.strerror or error})") from None
            progress.update(outcome.status, outcome.duration_s)
            future.release()
    except CommClosedError as error:  # the scheduler went away mid-run
        done = sum(1 for t in todo if part_path(parts_dir, t.key).exists())
        raise ClusterError(f"{cluster.description}: lost the connection ({type(error).__name__}: {error}); "
                           f"{done} recording(s) finished and kept in {parts_dir}; run the same command "
                           "again to resume") from None
    except KeyboardInterrupt:
        _ignore_signals()  # a second Ctrl-C must not break the clean stop
        logging.getLogger("distributed").setLevel(logging.CRITICAL)  # the teardown's complaints are expected
        try:
            cluster.client.cancel(futures, force=True)
        except Exception:  # noqa: BLE001 - the cluster is being stopped anyway
            pass
        return True
    return False
