"""First start of ``occupant_node`` after a fresh ``colcon build``: main's code and this one in the same run.

Run from the repository root with the venv of ``scripts/setup_env.sh`` (colcon and the ros2 CLI):
    source .venv/bin/activate && export AMENT_PREFIX_PATH=$VIRTUAL_ENV
    python benchmarks/bench_cold_start.py                      # about 10 minutes on the loaded machine
    python benchmarks/bench_cold_start.py --kernels-only       # section 2 only (--rounds N, default 2)
    python benchmarks/bench_cold_start.py --symlink-install    # section 1 with colcon build --symlink-install

1. For each code (``--before``, default the merge base with main, and ``--after``, default HEAD): ``git
   archive`` into a fresh colcon workspace (so every kernel cache folder starts empty), ``colcon build``
   (timed: any compiling it does itself is in this time), then ``ros2 run seated_occupant occupant_node``
   twice, each timed from the spawn to its ``ready:`` log line, with the CPU seconds of the node's process
   tree at that moment (psutil) and the kernel time the node logs. NUMBA_CACHE_DIR is unset, so the
   caches are the ones an install uses. The builds and starts of the two codes alternate.
2. Where the time goes: ``warm_up`` (every kernel the node runs, default settings) in a fresh interpreter
   with an empty NUMBA_CACHE_DIR, for each code; numba's compile events give each compiled function's
   CPU seconds (compiling thread), exclusive of the functions compiled inside it.

Wall times depend on the machine's load (printed with each figure); CPU seconds much less.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tarfile
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
READY = "ready:"
START_TIMEOUT_S = 900.0

# Section 2's child: numba compile events around warm_up, as JSON on the last line of stdout.
_KERNELS = r"""
import json, time
t0, w0 = time.thread_time(), time.perf_counter()
import numba.core.event as ev
records, stack = [], []
class Listener(ev.Listener):
    def on_start(self, event):
        stack.append([time.thread_time(), 0.0])
    def on_end(self, event):
        start, inner = stack.pop()
        spent = time.thread_time() - start
        if stack:
            stack[-1][1] += spent
        f = event.data["dispatcher"].py_func
        records.append([f.__module__, f.__qualname__, spent - inner, spent])
ev.register("numba:compile", Listener())
from seated_occupant.live.pipeline import warm_up
t1 = time.thread_time()
warm_up()
print(json.dumps({"import_cpu": t1 - t0, "warm_up_cpu": time.thread_time() - t1,
                  "wall": time.perf_counter() - w0, "records": records}))
"""


def _load() -> str:
    return "load " + " / ".join(f"{x:.1f}" for x in os.getloadavg())


def _ros_env(domain: int) -> dict[str, str]:
    """An activated venv's environment (as test/package/conftest.py), without NUMBA_CACHE_DIR."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    bin_dir = str(Path(sys.executable).parent)
    env["PATH"] = os.pathsep.join([bin_dir, env.get("PATH", "")])
    if sys.prefix != sys.base_prefix:
        env["VIRTUAL_ENV"] = sys.prefix
        prefixes = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
        if sys.prefix not in prefixes:
            env["AMENT_PREFIX_PATH"] = os.pathsep.join([sys.prefix, *prefixes])
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return env


def _export(ref: str, dest: Path) -> None:
    """The tree of git ``ref`` into ``dest`` (nothing of the working tree, no caches)."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", "--format=tar", ref], capture_output=True,
                             check=True).stdout
    dest.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(dest, filter="data")


def _commit(ref: str) -> str:
    return subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", ref], capture_output=True, text=True,
                          check=True).stdout.strip()


@dataclass
class Start:
    wall_s: float
    cpu_s: float
    logged: str  # the ready line's own account


def _tree_cpu(pid: int) -> float:
    """User + system CPU seconds of ``pid`` and its descendants (NaN without psutil)."""
    try:
        import psutil
    except ImportError:
        return float("nan")
    try:
        root = psutil.Process(pid)
        total = 0.0
        for proc in [root, *root.children(recursive=True)]:
            times = proc.cpu_times()
            total += times.user + times.system
        return total
    except psutil.Error:
        return float("nan")


def start_node(root: Path, env: dict[str, str]) -> Start:
    """``ros2 run seated_occupant occupant_node`` in the sourced workspace until its ready line, then SIGINT."""
    begin = time.perf_counter()
    proc = subprocess.Popen(["bash", "-c", "source install/setup.bash && exec ros2 run seated_occupant occupant_node"],
                            cwd=root, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    found = threading.Event()
    lines: list[str] = []

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line.rstrip())
            if READY in line:
                found.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    ok = found.wait(START_TIMEOUT_S)
    wall = time.perf_counter() - begin
    cpu = _tree_cpu(proc.pid)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    reader.join(timeout=5)
    if not ok:
        raise RuntimeError("occupant_node never logged 'ready:':\n" + "\n".join(lines[-30:]))
    ready = next(line for line in lines if READY in line)
    return Start(wall, cpu, ready[ready.index("after"):] if "after" in ready else ready)


def build(root: Path, env: dict[str, str], symlink: bool) -> tuple[float, str]:
    """``colcon build`` in ``root``; returns its wall seconds and the package's kernel line, if any."""
    command = ["colcon", "build", "--event-handlers", "console_cohesion+"] + (["--symlink-install"] if symlink else [])
    begin = time.perf_counter()
    done = subprocess.run(command, cwd=root, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          check=False)
    wall = time.perf_counter() - begin
    if done.returncode != 0:
        raise RuntimeError(f"colcon build failed in {root}:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    said = [line.strip() for line in done.stdout.splitlines() if "seated_occupant: kernels" in line]
    return wall, said[-1] if said else "(no kernel line: nothing compiled at build)"


def section_starts(codes: dict[str, str], work: Path, env: dict[str, str], symlink: bool) -> None:
    print(f"\n1. colcon build{' --symlink-install' if symlink else ''}, then the first and second start "
          f"(ROS_DOMAIN_ID {env['ROS_DOMAIN_ID']})")
    roots = {}
    for name, ref in codes.items():
        roots[name] = work / f"ws_{name}"
        _export(ref, roots[name] / "src" / "seated_occupant")
    builds = {}
    for name, root in roots.items():  # the builds alternate with nothing else running in between
        load = _load()
        builds[name] = build(root, env, symlink)
        print(f"  {name:6s} colcon build {builds[name][0]:6.1f} s ({load}); {builds[name][1]}")
    for attempt in ("first", "second"):
        for name, root in roots.items():
            load = _load()
            started = start_node(root, env)
            print(f"  {name:6s} {attempt} start: ready after {started.wall_s:6.1f} s wall, {started.cpu_s:5.1f} s CPU "
                  f"({load}); node: {started.logged}")


def _group(module: str, name: str) -> str:
    if module.startswith("seated_occupant"):
        return f"{module.rsplit('.', 1)[-1]}.{name}"
    return f"numba {module.rsplit('.', 1)[-1]} (compiled in by the kernels)"


def _compile_profile(src: Path, work: Path) -> dict[str, object]:
    """warm_up of the code in ``src`` in a fresh interpreter with an empty NUMBA_CACHE_DIR (section 2)."""
    cache = Path(tempfile.mkdtemp(prefix="numba-empty-", dir=work))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache))
    done = subprocess.run([sys.executable, "-c", _KERNELS], cwd=src, env=env, capture_output=True, text=True,
                          check=True)
    shutil.rmtree(cache, ignore_errors=True)
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def section_kernels(codes: dict[str, str], work: Path, rounds: int) -> None:
    print(f"\n2. where the time goes: warm_up with an empty NUMBA_CACHE_DIR, compile CPU seconds per function "
          f"({rounds} rounds, the codes alternating; the table has each function's least disturbed round)")
    sources = {}
    for name, ref in codes.items():
        sources[name] = work / f"kernels_{name}"
        _export(ref, sources[name])
    best: dict[str, dict[str, float]] = {}
    counts: dict[str, dict[str, int]] = {}
    for round_ in range(rounds):
        for name, src in sources.items():
            load = _load()
            r = _compile_profile(src, work)
            records = r["records"]
            assert isinstance(records, list)
            print(f"  round {round_ + 1} {name:6s} import {r['import_cpu']:.1f} s CPU, warm_up "
                  f"{r['warm_up_cpu']:.1f} s CPU, {r['wall']:.1f} s wall ({load}); {len(records)} functions compiled, "
                  f"{sum(rec[2] for rec in records):.1f} s CPU compiling")
            totals: dict[str, float] = {}
            number: dict[str, int] = {}
            for module, qualname, exclusive, _inclusive in records:
                key = _group(module, qualname)
                totals[key] = totals.get(key, 0.0) + exclusive
                number[key] = number.get(key, 0) + 1
            for key, spent in totals.items():
                seen = best.setdefault(key, {})
                seen[name] = min(seen.get(name, spent), spent)
                counts.setdefault(key, {})[name] = number[key]
    names = list(codes)
    print("  | function (exclusive CPU s, specialisations) | " + " | ".join(names) + " |")
    print("  | --- | " + " | ".join("---" for _ in names) + " |")
    for key in sorted(best, key=lambda k: -max(best[k].values())):
        cells = [f"{best[key][n]:.1f} ({counts[key][n]})" if n in best[key] else "-" for n in names]
        print(f"  | {key} | " + " | ".join(cells) + " |")
    sums = [sum(t.get(n, 0.0) for t in best.values()) for n in names]
    print("  | all compiling | " + " | ".join(f"{s:.1f}" for s in sums) + " |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default=None, help="git ref of the code before (default: merge base with main)")
    parser.add_argument("--after", default="HEAD", help="git ref of the code after (default: HEAD)")
    parser.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "92")))
    parser.add_argument("--symlink-install", action="store_true", help="section 1 with --symlink-install")
    parser.add_argument("--kernels-only", action="store_true", help="section 2 only")
    parser.add_argument("--no-kernels", action="store_true", help="section 1 only")
    parser.add_argument("--rounds", type=int, default=2, help="section 2: compile profiles per code")
    parser.add_argument("--keep", action="store_true", help="keep the workspaces (printed)")
    args = parser.parse_args()
    before = args.before or subprocess.run(["git", "-C", str(REPO), "merge-base", "HEAD", "main"],
                                           capture_output=True, text=True, check=True).stdout.strip()
    codes = {"before": before, "after": args.after}
    print(f"before {_commit(before)}, after {_commit(args.after)}; {os.cpu_count()} cores; {_load()}")
    if shutil.which("colcon") is None and not args.kernels_only:
        print("colcon not found: activate the venv of scripts/setup_env.sh", file=sys.stderr)
        return 2
    work = Path(tempfile.mkdtemp(prefix="bench-cold-start-"))
    try:
        if not args.kernels_only:
            section_starts(codes, work, _ros_env(args.domain), args.symlink_install)
        if not args.no_kernels:
            section_kernels(codes, work, args.rounds)
    finally:
        if args.keep:
            print(f"workspaces kept in {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    print(f"done; {_load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
