"""The fleet command: one-line errors, SIGINT and resume, and a `dask scheduler` with two `dask worker`s over TCP.

Each recording runs the process pipeline (fleet_testing.process: the pipeline plus test hooks).
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import fleet_testing
import pytest
from conftest import HERE, Fleet, comparable

from seated_occupant.cli.fleet import main, run
from seated_occupant.errors import ClusterError
from seated_occupant.fleet import cluster as fleet_cluster
from seated_occupant.fleet.table import read_table

if TYPE_CHECKING:
    from collections.abc import Iterator

    from seated_occupant.fleet.run import FleetResult

RUNNER = HERE / "run_fleet_testing.py"


def _one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith("fleet: error: ")
    return lines[0]


def test_workers_with_scheduler_is_refused(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["x", "--out", str(tmp_path), "--workers", "3", "--scheduler", "tcp://head:8786"])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--workers 3" in err and "tcp://head:8786" in err


@pytest.mark.parametrize("case, words", [
    ("no_input", ["no input"]),
    ("not_a_recording", ["not a recording", "notes.txt"]),
    ("foreign_out", ["did not make", "--force"]),
])
def test_bad_input_exits_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], fleet: Fleet,
                                         case: str, words: list[str]) -> None:
    out = tmp_path / "out"
    argv = ["--out", str(out)]
    if case == "not_a_recording":
        (tmp_path / "notes.txt").write_text("hello")
        argv.append(str(tmp_path / "notes.txt"))
    elif case == "foreign_out":
        out.mkdir()
        (out / "thesis.tex").write_text("mine")
        argv.append(str(fleet.good[0]))
    assert main(argv) == 2
    line = _one_error_line(capsys)
    for word in words:
        assert word in line
    if case == "foreign_out":
        assert sorted(p.name for p in out.iterdir()) == ["thesis.tex"]


def test_unreachable_scheduler_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], fleet: Fleet) -> None:
    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    code = run([str(fleet.good[0]), "--out", str(tmp_path / "out"), "--scheduler", f"tcp://127.0.0.1:{port}",
                "--connect-timeout", "2"], processor=fleet_testing.PROCESSOR)
    assert code == 2
    line = _one_error_line(capsys)
    assert f"tcp://127.0.0.1:{port}" in line and "cannot reach the Dask scheduler" in line


def test_workers_of_another_version_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    class Client:
        def run(self, function: object) -> dict[str, dict[str, str]]:
            return {"tcp://10.0.0.2:4000": {"version": "0.0.1", "host": "rig2", "location": "/opt"},
                    "tcp://10.0.0.3:4000": {"version": fleet_cluster.__version__, "host": "rig3", "location": "/opt"}}

    with pytest.raises(ClusterError, match=r"worker tcp://10\.0\.0\.2:4000 \(rig2\) has 0\.0\.1") as error:
        fleet_cluster._check_versions(Client(), "--scheduler tcp://head:8786")
    assert "rig3" not in str(error.value)


def test_sigint_stops_cleanly_and_resume_equals_uninterrupted(
        fleet: Fleet, first_run: tuple[Path, FleetResult], tmp_path: Path) -> None:
    out = tmp_path / "out"
    chosen = [*fleet.good[:11], *fleet.corrupt]  # 14 recordings, named in a list file
    listing = tmp_path / "drives.txt"
    listing.write_text("".join(f"{p}\n" for p in chosen))
    command = [sys.executable, str(RUNNER), "--list", str(listing), "--out", str(out), "--workers", "2",
               "--no-progress"]
    env = {**os.environ, fleet_testing.DELAY_ENV: "0.1"}
    # its own process group, signalled as a whole: what Ctrl-C on a terminal does (workers get it too)
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and len(list((out / "parts").glob("*.parquet"))) < 4:
            assert process.poll() is None, process.communicate()
            time.sleep(0.05)
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, err
    assert "interrupted" in err.splitlines()[-1] and len(err.splitlines()) == 2  # start line, closing line
    partial = read_table(out).to_pylist()  # a valid table of the finished recordings
    recordings = {r["recording"] for r in partial}
    assert 4 <= len(recordings) < len(chosen)
    # the closing line's counts agree with each other and with the table (one tally)
    counts = re.search(r"(\d+) recording\(s\): (\d+) already done, (\d+) processed now .*?(?:, (\d+) not started)?; "
                       r"table: (\d+) ok, (\d+) failed, (\d+) worker died", err.splitlines()[-1])
    assert counts is not None, err
    total, done, now, left, ok, failed, died = (int(n or 0) for n in counts.groups())
    assert (total, done, now) == (len(chosen), 0, len(recordings)) and now + left == total
    assert ok + failed + died == now
    assert ok == len({r["recording"] for r in partial if r["status"] == "ok"})
    assert len(partial) == len({(r["recording"], r["location"]) for r in partial})
    assert sorted(p.name for p in (out / "parts").iterdir()) == sorted(f"{r['task_key']}.parquet" for r in partial
                                                                         if r["location"] in (None, "floor"))
    resumed = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert resumed.returncode == 1, resumed.stderr  # complete; the corrupt recordings failed
    done_ok = len({r["recording"] for r in partial if r["status"] == "ok"})  # failed ones are retried
    assert f"{done_ok} already done" in resumed.stderr
    names = {str(p.resolve()) for p in chosen}
    uninterrupted = [r for r in read_table(first_run[0]).to_pylist() if r["recording"] in names]
    assert comparable(read_table(out).to_pylist()) == comparable(uninterrupted)


def _descendants(pid: int) -> list[int]:
    import psutil

    try:
        return [child.pid for child in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def _all_gone(pids: list[int], timeout_s: float) -> bool:
    import psutil

    def alive(pid: int) -> bool:
        try:
            return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not any(alive(pid) for pid in pids):
            return True
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("sig, when", [(signal.SIGINT, "while its workers start"),
                                       (signal.SIGTERM, "while recordings are processed")])
def test_a_signal_before_any_recording_finished_stops_at_once_and_leaves_nothing(
        fleet: Fleet, tmp_path: Path, sig: signal.Signals, when: str) -> None:
    out = tmp_path / "out"
    command = [sys.executable, str(RUNNER), str(fleet.good[0]), "--out", str(out), "--workers", "1", "--no-progress"]
    env = {**os.environ, fleet_testing.DELAY_ENV: "120"}  # no recording finishes
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    started: list[int] = []
    try:
        assert process.stderr is not None
        if sig == signal.SIGINT:  # Ctrl-C on a terminal: the whole foreground process group
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and len(started := _descendants(process.pid)) < 2:
                assert process.poll() is None, process.communicate()
                time.sleep(0.02)  # the cluster's host is up and its workers are starting
            os.killpg(process.pid, sig)
        else:  # `kill PID`
            first = process.stderr.readline()
            assert "to process on the local cluster" in first, first
            started = _descendants(process.pid)
            process.send_signal(sig)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    lines = [line for line in err.splitlines() if line.strip()]
    assert process.returncode == 130, err
    assert "Traceback" not in err and 1 <= len(lines) <= 2, err  # the start line at most, then one line
    assert "interrupted" in lines[-1] and "nothing written" in lines[-1]
    assert not out.exists()
    assert len(started) >= 2 and _all_gone(started, timeout_s=10)  # the cluster's host and workers with it


@pytest.fixture
def tcp_cluster(tmp_path: Path) -> Iterator[str]:
    """`dask scheduler` and two `dask worker` processes on localhost TCP; yields the scheduler address."""
    dask = Path(sys.executable).parent / "dask"
    if not dask.exists():
        pytest.skip(f"no dask command beside {sys.executable}")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path / "dask_logs"
    logs.mkdir()
    started = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                 "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler", "w"))]
    try:
        for i in range(2):
            started.append(subprocess.Popen([str(dask), "worker", address, "--nthreads", "1", "--no-dashboard",
                                             "--name", f"rig{i}", "--no-nanny"], stdout=subprocess.DEVNULL,
                                            stderr=open(logs / f"worker{i}", "w")))
        # The command waits for one worker only; on a loaded machine the second may still be starting, so the
        # fixture hands over the cluster once both have joined.
        from distributed import Client

        with Client(address, timeout="60s", set_as_default=False) as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for process in started[1:]:
            process.kill()  # single-process workers (no nanny): nothing left behind
        started[0].terminate()
        for process in started:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()


def test_dask_scheduler_and_two_workers_over_tcp(fleet: Fleet, first_run: tuple[Path, FleetResult],
                                                 tmp_path: Path, tcp_cluster: str) -> None:
    out = tmp_path / "out"
    command = [sys.executable, str(RUNNER), str(fleet.root), "--out", str(out), "--scheduler", tcp_cluster,
               "--connect-timeout", "30", "--no-progress"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert done.returncode == 1, done.stderr
    assert f"scheduler {tcp_cluster}, 2 worker(s)" in done.stderr
    rows = read_table(out).to_pylist()
    assert comparable(rows) == comparable(read_table(first_run[0]).to_pylist())
    assert len({r["worker"] for r in rows if r["status"] == "ok"}) == 2  # both workers took recordings
