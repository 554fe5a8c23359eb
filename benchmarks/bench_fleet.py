"""Fleet throughput on Dask: recordings/s and hours of signal/s with 1 and 2 workers, against baselines.

Run from the repository root: PYTHONPATH=. .venv/bin/python benchmarks/bench_fleet.py [--recordings 200]

Measured in one run, on the same recordings (make_bag ISO 8608 road bags, IMU at --rate-hz, --seconds each):
  serial      the fleet's processor (process_recording) in a plain loop in this process (no Dask): the baseline.
  fleet 1     the fleet on a LocalCluster with 1 worker process (Dask overhead = fleet 1 / serial).
  fleet 2     the same with 2 worker processes (scaling = fleet 2 / fleet 1; aim >= 1.8 on 2 free cores).
  process -j2 `process --jobs 2` on the same recordings, where the process command exists.
  no-op       a processor that returns a fixed report at once, 2 workers: tasks/s the scheduler and the
              fleet bookkeeping (part file per task) sustain, i.e. the per-task overhead.
and, on paper, the bytes a task moves (pickled task to the worker, pickled outcome back).

Each fleet run starts its own cluster (start-up included, as a user sees it; also given from the cluster
being up) and writes a fresh output folder. The processor is the process pipeline (fleet's default).
"""

from __future__ import annotations

import argparse
import io
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
# LocalCluster workers import the no-op processor by name (benchmarks.bench_fleet)
os.environ["PYTHONPATH"] = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])

NOOP_PROCESSOR = "benchmarks.bench_fleet:noop_process"


def noop_process(path: str, *, options: Any, occupant_file: str, report_dir: str | None) -> dict[str, Any]:
    """A processor doing nothing: the fleet's own cost per task (a report of process's shape)."""
    location = {"measured_s": 0.0, "axes": {a: {"metrics": {"rms": {"value": 0.0}}} for a in "xz"}}
    return {"duration_s": 0.0, "samples": 0, "grid_rate_hz": 0.0, "input": {},
            "locations": dict.fromkeys(("floor", "trunk", "head"), location)}


def _make(folder: Path, count: int, seconds: float, rate_hz: float) -> list[Path]:
    from seated_occupant.cli import make_bag

    paths = []
    for i in range(count):
        path = folder / f"drive_{i:04d}"
        code = make_bag.main([str(path), "--signal", "road", "--class", "ABCDE"[i % 5], "--speed",
                              f"{10 + 2 * (i % 10)}", "--duration", f"{seconds:g}", "--rate", f"{rate_hz:g}",
                              "--seed", str(i), "--quiet"])
        if code != 0:
            raise SystemExit(f"make_bag {path} exited {code}")
        paths.append(path)
    return paths


def _fleet(recordings: list[Path], out: Path, processor: str, workers: int) -> tuple[float, float, float]:
    """Wall time of one fleet run, the same from the cluster being up, and the hours of signal processed."""
    from seated_occupant.fleet.cluster import ClusterSettings
    from seated_occupant.fleet.run import FleetConfig, run_fleet

    config = FleetConfig(inputs=[str(p) for p in recordings], out_dir=str(out), processor=processor,
                         cluster=ClusterSettings(workers=workers), progress=False)
    ready: list[float] = []
    start = time.perf_counter()
    result = run_fleet(config, stream=io.StringIO(), on_cluster=lambda cluster: ready.append(time.perf_counter()))
    end = time.perf_counter()
    if result.counts.get("ok") != len(recordings):
        raise SystemExit(f"fleet run with {workers} worker(s) did not process every recording: {result.counts}")
    return end - start, end - ready[0], result.signal_hours


def _serial(recordings: list[Path], processor: str) -> tuple[float, float]:
    from seated_occupant.fleet.adapter import load_processor
    from seated_occupant.occupant.parameters import default_occupant_file

    function = load_processor(processor)
    occupant = str(default_occupant_file())
    function(str(recordings[0]), options={}, occupant_file=occupant, report_dir=None)  # numba cache loaded
    start = time.perf_counter()
    seconds = sum(function(str(p), options={}, occupant_file=occupant, report_dir=None)["duration_s"]
                  for p in recordings)
    return time.perf_counter() - start, seconds / 3600


def _process_jobs(recordings: list[Path], out: Path) -> float | None:
    command = [sys.executable, "-m", "seated_occupant.cli.process", *map(str, recordings), "--out", str(out),
               "--jobs", "2", "--no-plots"]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        print(f"  process --jobs 2 failed ({done.returncode}): {done.stderr.strip().splitlines()[-1:]}")
        return None
    return time.perf_counter() - start


def _bytes_per_task(recording: Path) -> tuple[int, int]:
    import cloudpickle

    from seated_occupant.fleet.inputs import recording_at
    from seated_occupant.fleet.rows import RunTime, rows_from_report
    from seated_occupant.fleet.tasks import make_tasks, run_identity
    from seated_occupant.fleet.worker import TaskOutcome
    from seated_occupant.occupant.parameters import default_occupant_file

    run = run_identity({}, occupant_file=default_occupant_file(), processor=NOOP_PROCESSOR)
    task = make_tasks((recording_at(recording),), run, parts_dir=Path("/shared/fleet/out/parts"), reports_dir=None)[0]
    from seated_occupant.fleet.adapter import process_recording

    report = process_recording(str(recording), options={}, occupant_file=str(default_occupant_file()),
                               report_dir=None)
    rows = rows_from_report(task, report, RunTime("tcp://10.0.0.1:40000", datetime.now(timezone.utc), 1.0))
    outcome = TaskOutcome(task.key, "ok", 60.0, rows, True)
    return len(cloudpickle.dumps(task, protocol=pickle.HIGHEST_PROTOCOL)), len(pickle.dumps(outcome, protocol=5))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recordings", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=20.0, help="signal per recording (default 20 s)")
    parser.add_argument("--rate-hz", type=float, default=200.0, help="IMU rate (default 200 Hz)")
    parser.add_argument("--noop-tasks", type=int, default=400)
    args = parser.parse_args()
    from seated_occupant.fleet.adapter import DEFAULT_PROCESSOR

    processor = DEFAULT_PROCESSOR
    print(f"processor: {processor} (process's process_recording per recording)")
    work = Path(tempfile.mkdtemp(prefix="bench_fleet_"))
    try:
        start = time.perf_counter()
        recordings = _make(work / "in", args.recordings, args.seconds, args.rate_hz)
        print(f"{len(recordings)} recordings of {args.seconds:g} s at {args.rate_hz:g} Hz "
              f"({len(recordings) * args.seconds / 3600:.3g} h) made in {time.perf_counter() - start:.1f} s")
        serial_s, hours = _serial(recordings, processor)
        one_s, one_up_s, _ = _fleet(recordings, work / "out1", processor, 1)
        two_s, two_up_s, _ = _fleet(recordings, work / "out2", processor, 2)
        jobs_s = _process_jobs(recordings, work / "process")
        n = len(recordings)
        print(f"{'run':<22}{'wall s':>9}{'recordings/s':>14}{'h signal/s':>12}{'vs serial':>11}")
        for name, seconds in (("serial loop (no Dask)", serial_s), ("fleet, 1 worker", one_s),
                              ("  from cluster up", one_up_s), ("fleet, 2 workers", two_s),
                              ("  from cluster up", two_up_s), ("process --jobs 2", jobs_s)):
            if seconds is None:
                print(f"{name:<22}{'failed':>46}")
                continue
            print(f"{name:<22}{seconds:>9.2f}{n / seconds:>14.3g}{hours / seconds:>12.3g}{serial_s / seconds:>11.3g}")
        print(f"scaling: fleet 2 workers / 1 worker = {one_s / two_s:.3g} x with start-up, "
              f"{one_up_s / two_up_s:.3g} x from cluster up (aim >= 1.8 on 2 free cores)")
        print(f"Dask overhead with 1 worker: {(one_up_s - serial_s) / n * 1e3:.1f} ms per recording from cluster up "
              f"(worker imports included), cluster start-up {one_s - one_up_s:.2f} s once")
        noop_inputs = recordings[: min(len(recordings), args.noop_tasks)]
        noop_s, noop_up_s, _ = _fleet(noop_inputs, work / "noop", NOOP_PROCESSOR, 2)
        print(f"no-op processor, {len(noop_inputs)} tasks on 2 workers: {noop_up_s:.2f} s from cluster up, "
              f"{len(noop_inputs) / noop_up_s:.3g} tasks/s ({noop_up_s / len(noop_inputs) * 1e3:.1f} ms per task: "
              "scheduler, transfer, part file, bookkeeping)")
        task_bytes, outcome_bytes = _bytes_per_task(recordings[0])
        print(f"bytes per recording: task to worker {task_bytes} B, outcome (3 rows) back {outcome_bytes} B; "
              "the recording itself is read by the worker from shared storage, never sent")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
