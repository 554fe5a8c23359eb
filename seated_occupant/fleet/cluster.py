"""Where a fleet runs: a Dask LocalCluster on this machine, or an existing Dask scheduler.

LocalCluster: one worker *process* per core (``--workers N``), each with a single thread and with numba,
OpenMP and BLAS held at one thread, so N recordings are processed at once with no oversubscription. Dask
restarts a worker process that dies and reruns its task; a task that has killed ``allowed_failures`` + 1
workers fails with KilledWorker (the recording's row then says "worker died").

A scheduler address: the workers must see the recordings and the output folder under the same paths
(shared storage) and run the same seated_occupant version as the client, which is checked before any task
is sent.
"""

from __future__ import annotations

import importlib.util
import logging
import os
from dataclasses import dataclass
from typing import Any

from seated_occupant import __version__
from seated_occupant.errors import ClusterError
from seated_occupant.fleet.worker import THREAD_LIMIT_ENV, worker_versions

__all__ = ["Cluster", "ClusterSettings", "connect"]


@dataclass(frozen=True, kw_only=True)
class ClusterSettings:
    """How to get workers.

    Attributes:
        scheduler: ``tcp://HOST:8786`` of an existing scheduler, or None for a LocalCluster.
        workers: LocalCluster worker processes (None: one per core).
        allowed_failures: worker deaths one task may cause before it is given up (LocalCluster only; an
            existing scheduler applies its own ``distributed.scheduler.allowed-failures``).
        connect_timeout_s: how long to try the scheduler, and to wait for its first worker.
    """

    scheduler: str | None = None
    workers: int | None = None
    allowed_failures: int = 3
    connect_timeout_s: float = 10.0


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


class Cluster:
    """A connected Dask client (and the LocalCluster it owns, if any); close() releases both."""

    def __init__(self, client: Any, local: Any | None, description: str) -> None:
        self.client = client
        self.local = local
        self.description = description

    @property
    def dashboard(self) -> str | None:
        """The dashboard address, where bokeh is installed (Dask serves no dashboard without it)."""
        if importlib.util.find_spec("bokeh") is None:
            return None
        link = getattr(self.client, "dashboard_link", None)
        return str(link) if link else None

    def worker_pids(self) -> dict[str, int]:
        """Process id of every worker (tests kill one)."""
        return dict(self.client.run(os.getpid))

    def close(self) -> None:
        """Disconnect; a LocalCluster is shut down with its workers."""
        try:
            self.client.close(timeout=10)
        finally:
            if self.local is not None:
                self.local.close(timeout=10)


def _check_versions(client: Any, where: str) -> int:
    versions = client.run(worker_versions)
    if not versions:
        raise ClusterError(f"{where}: no worker is connected")
    other = {address: v for address, v in versions.items() if v["version"] != __version__}
    if other:
        listed = ", ".join(f"{address} ({v['host']}) has {v['version']}" for address, v in sorted(other.items()))
        raise ClusterError(f"{where}: seated_occupant {__version__} here, but worker {listed}; install the same "
                           "version on every worker")
    return len(versions)


def connect(settings: ClusterSettings) -> Cluster:
    """Start a LocalCluster or connect to the scheduler; ClusterError with one line if that fails."""
    import dask
    from distributed import Client, LocalCluster

    if settings.scheduler is None:
        workers = settings.workers or default_workers()
        with dask.config.set({"distributed.scheduler.allowed-failures": settings.allowed_failures,
                              "distributed.worker.daemon": False}):
            local = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, env=dict(THREAD_LIMIT_ENV),
                                 dashboard_address=":0", silence_logs=logging.ERROR, host="127.0.0.1")
            client = Client(local, set_as_default=False)
        _check_versions(client, "local cluster")
        return Cluster(client, local, f"local cluster, {workers} single-threaded worker process(es)")
    address = settings.scheduler
    try:
        client = Client(address, timeout=f"{settings.connect_timeout_s}s", set_as_default=False)
    except (OSError, TimeoutError) as error:
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ClusterError(f"--scheduler {address}: cannot reach the Dask scheduler ({reason})") from None
    try:
        try:
            client.wait_for_workers(1, timeout=settings.connect_timeout_s)
        except (TimeoutError, OSError):
            raise ClusterError(f"--scheduler {address}: no worker connected within {settings.connect_timeout_s:g} s "
                               "(start some with `dask worker " + address + "`)") from None
        count = _check_versions(client, f"--scheduler {address}")
    except BaseException:
        client.close()
        raise
    return Cluster(client, None, f"scheduler {address}, {count} worker(s)")
