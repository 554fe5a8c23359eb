"""The LocalCluster of a fleet run, hosted by a process in a session of its own.

Ctrl-C on a terminal signals the whole foreground process group. The worker processes of a LocalCluster
started inside the command belonged to that group, so they got SIGINT as well: while importing, while
starting, after a restart. They printed tracebacks, and tearing them down took minutes with many workers.
Here the scheduler and its workers live in a child process started in a new session (and ignoring SIGINT,
which its workers inherit): SIGINT reaches the fleet client only, and the client stops the cluster itself.

Protocol: ``python -m seated_occupant.fleet.local_host WORKERS ALLOWED_FAILURES`` starts the cluster,
prints the scheduler's address on stdout, and then waits until stdin is closed (the client finished, or
died), closes the cluster and exits. The client (:class:`LocalHost`) closes the pipe and, if the host has
not exited within a grace time, kills the host's process group (the host and its workers, nothing else).
"""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
from typing import IO

from seated_occupant.errors import ClusterError
from seated_occupant.fleet.worker import THREAD_LIMIT_ENV

__all__ = ["START_TIMEOUT_S", "LocalHost"]

#: How long the host may take to start its workers (imports and a first compile on a loaded machine).
START_TIMEOUT_S = 180.0


class LocalHost:
    """A running host process (client side); :meth:`stop` ends it and every process it started."""

    def __init__(self, workers: int, allowed_failures: int) -> None:
        self._log: IO[str] = tempfile.TemporaryFile(mode="w+", encoding="utf-8", errors="replace")  # noqa: SIM115 - open while the host runs
        self.process = subprocess.Popen(
            [sys.executable, "-m", __name__, str(workers), str(allowed_failures)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=self._log, text=True, start_new_session=True)
        self.address = ""

    def wait_address(self, timeout_s: float = START_TIMEOUT_S) -> str:
        """The scheduler address once the workers are up; ClusterError naming the host's last line if not."""
        stdout = self.process.stdout
        assert stdout is not None
        deadline = time.monotonic() + timeout_s
        with selectors.DefaultSelector() as selector:
            selector.register(stdout, selectors.EVENT_READ)
            while not selector.select(timeout=0.2):  # short waits: Ctrl-C is handled at once
                if time.monotonic() > deadline:
                    raise ClusterError(f"local cluster: its workers did not start within {timeout_s:g} s")
        self.address = stdout.readline().strip()
        if not self.address:
            self.process.wait()
            raise ClusterError(f"local cluster: could not start ({self._last_log_line()})")
        return self.address

    def _last_log_line(self) -> str:
        self._log.seek(0)
        lines = [line.strip() for line in self._log.read().splitlines() if line.strip()]
        return lines[-1] if lines else f"exit code {self.process.returncode}"

    def stop(self, grace_s: float) -> None:
        """Let the host close its cluster within ``grace_s``, then kill whatever of its session is left."""
        process = self.process
        try:
            if process.stdin is not None:
                process.stdin.close()
        except OSError:  # the host is gone already
            pass
        deadline = time.monotonic() + grace_s
        # Wait without reaping: while the host is alive or a zombie, its process group id cannot be reused.
        while time.monotonic() < deadline and os.waitid(os.P_PID, process.pid,
                                                        os.WEXITED | os.WNOHANG | os.WNOWAIT) is None:
            time.sleep(0.05)
        try:
            os.killpg(process.pid, signal.SIGKILL)  # the host's session: its scheduler and workers only
        except (ProcessLookupError, PermissionError):
            pass
        process.wait()
        if process.stdout is not None:
            process.stdout.close()
        self._log.close()


def _host(workers: int, allowed_failures: int) -> None:
    import logging

    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": allowed_failures,
                          "distributed.worker.daemon": False}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, env=dict(THREAD_LIMIT_ENV),
                               dashboard_address=":0", silence_logs=logging.ERROR, host="127.0.0.1")
    try:
        print(cluster.scheduler_address, flush=True)
        sys.stdin.read()  # returns when the client closes the pipe, or exits in any way
    finally:
        cluster.close(timeout=5)


if __name__ == "__main__":
    # Its own session already keeps the terminal's Ctrl-C away; ignoring SIGINT as well makes every worker
    # process (they inherit the disposition) ignore it from its first instruction on.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda number, frame: sys.exit(0))
    _host(int(sys.argv[1]), int(sys.argv[2]))
