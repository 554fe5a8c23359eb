"""Where a fleet runs: a Dask LocalCluster on this machine, or an existing Dask scheduler.

LocalCluster: one worker *process* per core by default (``--workers N``, at most :data:`WORKERS_PER_CORE`
per core and one per :data:`WORKER_MEMORY_BYTES` of available memory), each with a single thread and with
numba, OpenMP and BLAS held at one thread, so N recordings are processed at once with no
oversubscription. It runs in a process of its own session (:mod:`seated_occupant.fleet.local_host`), so
that Ctrl-C reaches the command alone and the command stops the cluster within seconds. Dask restarts a
worker process that dies and reruns its task; a task that has killed ``allowed_failures`` + 1 workers fails
with KilledWorker (the recording's row then says "worker died").

A scheduler address: the workers must see the recordings and the output folder under the same paths
(shared storage) and run the same seated_occupant version as the client, which is checked before any task
is sent.
"""

from __future__ import annotations

import importlib.util
import math
import os
import re
from dataclasses import dataclass
from typing import Any, NamedTuple

from seated_occupant import __version__
from seated_occupant.errors import ClusterError, ParameterError
from seated_occupant.fleet.worker import worker_versions

__all__ = ["Cluster", "ClusterSettings", "WorkerLimit", "check_settings", "connect", "default_workers",
           "worker_limit"]

#: LocalCluster workers per core at most: each is single-threaded and CPU-bound, so more only queue for the
#: cores (2 leaves room for workers waiting on storage).
WORKERS_PER_CORE = 2
#: Memory one LocalCluster worker is given at least (the pipeline's imports and one recording in process).
WORKER_MEMORY_BYTES = 512 * 2**20
#: Largest ``allowed_failures``: each failure is a worker process killed and restarted.
MAX_ALLOWED_FAILURES = 20
#: Longest ``connect_timeout_s``.
MAX_CONNECT_TIMEOUT_S = 3600.0
#: Address schemes of the Dask comms a fleet client can reach a scheduler by.
SCHEMES = ("tcp", "tls", "ws", "wss")
_ADDRESS = re.compile(r"(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r":(?P<port>[0-9]{1,5})")


@dataclass(frozen=True, kw_only=True)
class ClusterSettings:
    """How to get workers (checked by :func:`check_settings`).

    Attributes:
        scheduler: ``tcp://HOST:8786`` of an existing scheduler, or None for a LocalCluster.
        workers: LocalCluster worker processes (None: one per core, within :func:`worker_limit`).
        allowed_failures: worker deaths one task may cause before it is given up (LocalCluster only; an
            existing scheduler applies its own ``distributed.scheduler.allowed-failures``).
        connect_timeout_s: how long to try the scheduler, and to wait for its first worker.
    """

    scheduler: str | None = None
    workers: int | None = None
    allowed_failures: int = 3
    connect_timeout_s: float = 10.0


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _available_memory() -> int | None:
    """Bytes of memory available to new processes (Linux MemAvailable), None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as stream:
            for line in stream:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


class WorkerLimit(NamedTuple):
    """The most LocalCluster workers this machine takes, and why."""

    workers: int
    cores: int
    available_bytes: int | None

    def describe(self) -> str:
        """What the limit comes from, for a message."""
        memory = "" if self.available_bytes is None else (
            f", one per {WORKER_MEMORY_BYTES / 2**30:g} GiB of the {self.available_bytes / 2**30:.1f} GiB of memory "
            "available")
        return f"{WORKERS_PER_CORE} per core on {self.cores} core(s){memory}"


def worker_limit(cores: int | None = None, available_bytes: int | None = None) -> WorkerLimit:
    """The LocalCluster worker limit: :data:`WORKERS_PER_CORE` per core, one per :data:`WORKER_MEMORY_BYTES`."""
    cores = _cores() if cores is None else cores
    available = _available_memory() if available_bytes is None else available_bytes
    limit = WORKERS_PER_CORE * cores
    if available is not None:
        limit = min(limit, available // WORKER_MEMORY_BYTES)
    return WorkerLimit(max(1, limit), cores, available)


def default_workers() -> int:
    """One worker per core this process may use, within :func:`worker_limit`."""
    return min(_cores(), worker_limit().workers)


def check_scheduler_address(address: str) -> str:
    """``address`` if it has the form of a Dask scheduler address (``[SCHEME://]HOST:PORT``), else ParameterError."""
    match = _ADDRESS.fullmatch(address.strip())
    if match is None:
        raise ParameterError(f"--scheduler {address!r}: not a Dask scheduler address; expected SCHEME://HOST:PORT, "
                             f"e.g. tcp://head:8786 (schemes {', '.join(SCHEMES)})")
    scheme = (match["scheme"] or "tcp").lower()
    if scheme not in SCHEMES:
        raise ParameterError(f"--scheduler {address!r}: unknown address scheme {scheme!r}; a Dask scheduler is "
                             f"reached by {', '.join(s + '://' for s in SCHEMES)}")
    if not 1 <= int(match["port"]) <= 65535:
        raise ParameterError(f"--scheduler {address!r}: port {int(match['port'])} is not in 1-65535")
    return address.strip()


def check_settings(settings: ClusterSettings) -> None:
    """Refuse settings that cannot work or would swamp the machine, with one line naming the option."""
    if settings.scheduler is not None:
        check_scheduler_address(settings.scheduler)
    if settings.workers is not None:
        limit = worker_limit()
        if not 1 <= settings.workers <= limit.workers:
            raise ParameterError(f"--workers {settings.workers}: {settings.workers} worker process(es); this machine "
                                 f"takes 1 to {limit.workers} ({limit.describe()})")
    if not 0 <= settings.allowed_failures <= MAX_ALLOWED_FAILURES:
        raise ParameterError(f"--allowed-failures {settings.allowed_failures}: must be 0 to {MAX_ALLOWED_FAILURES} "
                             "(each failure kills and restarts a worker process)")
    timeout = settings.connect_timeout_s
    if not (math.isfinite(timeout) and 0 < timeout <= MAX_CONNECT_TIMEOUT_S):
        raise ParameterError(f"--connect-timeout {timeout:g}: must be more than 0 and at most "
                             f"{MAX_CONNECT_TIMEOUT_S:g} s")


class Cluster:
    """A connected Dask client (and the local host it owns, if any); close() releases both."""

    # Any: Dask and pyarrow objects are untyped
    def __init__(self, client: Any, host: Any | None, description: str) -> None:
        self.client = client
        self.host = host  # a local_host.LocalHost, or None with an existing scheduler
        self.description = description

    @property
    def is_local(self) -> bool:
        """Whether the cluster is this command's own LocalCluster."""
        return self.host is not None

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

    def close(self, *, prompt: bool = False) -> None:
        """Disconnect; a LocalCluster is stopped with its workers, within about 3 s with ``prompt`` (after an
        interruption or a failure: every task is finished or cancelled, nothing is lost by not waiting)."""
        try:
            self.client.close(timeout=2 if prompt else 5)
        except Exception:  # noqa: BLE001 - the host is stopped below whatever the client says
            pass
        finally:
            if self.host is not None:
                self.host.stop(grace_s=1.0 if prompt else 3.0)


def _check_versions(client: Any, where: str) -> int:  # Any: Dask and pyarrow objects are untyped
    versions = client.run(worker_versions)
    if not versions:
        raise ClusterError(f"{where}: no worker is connected")
    other = {address: v for address, v in versions.items() if v["version"] != __version__}
    if other:
        listed = ", ".join(f"{address} ({v['host']}) has {v['version']}" for address, v in sorted(other.items()))
        raise ClusterError(f"{where}: seated_occupant {__version__} here, but worker {listed}; install the same "
                           "version on every worker")
    return len(versions)


def _reason(error: BaseException) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _probe(address: str, timeout_s: float) -> None:
    """Open and close one comm to the scheduler: a failure is one line, and leaves no half-made Client behind
    (whose finaliser would print a traceback at exit)."""
    import asyncio

    from distributed.comm.core import connect as open_comm
    from distributed.security import Security

    async def probe() -> None:
        comm = await open_comm(address, timeout=timeout_s, **Security().get_connection_args("client"))
        await comm.close()

    try:
        asyncio.run(probe())
    except Exception as error:  # noqa: BLE001 - whatever Dask raises, one line naming the address
        raise ClusterError(f"--scheduler {address}: cannot reach the Dask scheduler ({_reason(error)})") from None


def _connect_local(settings: ClusterSettings) -> Cluster:
    from distributed import Client

    from seated_occupant.fleet.local_host import LocalHost

    workers = settings.workers or default_workers()
    host = LocalHost(workers, settings.allowed_failures)
    try:
        address = host.wait_address()
        client = Client(address, timeout="30s", set_as_default=False)
        cluster = Cluster(client, host, f"local cluster, {workers} single-threaded worker process(es)")
    except BaseException:
        host.stop(grace_s=1.0)
        raise
    try:
        _check_versions(client, "local cluster")
    except BaseException:
        cluster.close(prompt=True)
        raise
    return cluster


def connect(settings: ClusterSettings) -> Cluster:
    """Start a LocalCluster or connect to the scheduler; ClusterError with one line if that fails."""
    check_settings(settings)
    if settings.scheduler is None:
        return _connect_local(settings)
    from distributed import Client

    address = settings.scheduler
    _probe(address, settings.connect_timeout_s)
    try:
        client = Client(address, timeout=f"{settings.connect_timeout_s}s", set_as_default=False)
    except Exception as error:  # noqa: BLE001 - whatever Dask raises, one line naming the address
        raise ClusterError(f"--scheduler {address}: cannot reach the Dask scheduler ({_reason(error)})") from None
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
