"""Size, write time and open+draw time of the HTML pages (seated_occupant.htmlpage), against issue 21's targets.

Run from the repository root: PYTHONPATH=. .venv/bin/python benchmarks/bench_html.py [--runs 5] [--keep DIR]
[--synthetic]

Pages:
  report 1 h   process's report.html (seated_occupant.offline.report_page) of 1 h of 1 kHz road (make_bag
               --signal road, class C, 20 m/s), processed once beforehand (process_bag, no output bag; about
               a minute): verdicts, every metric of three locations, three min/max envelopes of 2000 bins,
               running r.m.s. every 0.1 s (36 000 values x 3), STH with coherence and model, weighted spectra
               (2000 bins), accounting, provenance
  report 10 h  the same page with the result's time series stretched to 10 h (envelope times x 10, the
               running r.m.s. repeated ten times: 360 000 values, drawn as min/max bands); a page's size does
               not depend on the rate
  --synthetic  both from the demo pages of test/htmlpage/demo_pages.py instead (synthetic data at the real
               reports' sizes; no processing)
  fleet 1000   the fleet's report.html (seated_occupant.fleet.report_page, the page `fleet` writes) of a
               synthetic results table of 1000 recordings (floor, trunk and head rows; every 37th failed;
               road class and speed): the sortable, filterable, paged table (50 rows in the DOM, the rest
               as data), A(8) and daily VDV distributions
  fleet all    the same page with every row of its table in the DOM at once (rows per page "all"), as the
               table was before it was paged: the baseline of the paging

  write        median of N runs of building the page from its data and writing it (wall, and CPU of this
               process); baseline: writing the same bytes to a file in one call (ratio page / baseline)
  open+draw    median of N runs (one warm-up discarded) in headless Chromium, the pages in turn (run 1 of
               every page, then run 2, ...: a change of the machine's load hits them alike), one browser, a
               fresh context per run (test/htmlpage/harness.py: Debian's /usr/bin/chromium, network blocked): from goto
               until every plot drew plus two frames (the context's creation before it not counted); CPU
               is user+sys of Chromium's processes over the run.
               Baseline: a blank page opened the same way (ratio page / blank).

The machine is shared: the load average (1 min) is printed beside each figure. Wall times under load are
upper bounds; the CPU times and ratios move less.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.fleet.report_page import fleet_page

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.htmlpage import Page

REPO = Path(__file__).resolve().parents[1]
MB = 1e6
TARGETS = {"report 1 h": (5 * MB, 2.0), "report 10 h": (5 * MB, 2.0), "fleet 1000": (10 * MB, None),
           "fleet all": (10 * MB, None)}
OPEN_TARGET_S = 2.0


def _load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def _median_runs(run: Callable[[], object], runs: int) -> tuple[float, float, list[float]]:
    """(median wall, median CPU of this process, wall of each run), s."""
    walls, cpus = [], []
    for _ in range(runs):
        wall, cpu = time.perf_counter(), time.process_time()
        run()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus), walls


def _descendants_cpu() -> float:
    """User+sys CPU seconds of every live descendant of this process (the driver and Chromium's processes)."""
    tick, children = os.sysconf("SC_CLK_TCK"), {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            children.setdefault(int(fields[1]), []).append((int(entry), (int(fields[11]) + int(fields[12])) / tick))
    total, todo = 0.0, [os.getpid()]
    while todo:
        for pid, cpu in children.get(todo.pop(), []):
            total += cpu
            todo.append(pid)
    return total


def _test_module(name: str) -> Any:
    """test/htmlpage/NAME.py (the demo pages, the browser harness), loaded by path as the tests load them."""
    spec = importlib.util.spec_from_file_location(name, REPO / "test" / "htmlpage" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = sys.modules[spec.name] = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fleet_results(recordings: int, seed: int = 21) -> list[dict[str, Any]]:
    """Rows shaped as results.parquet holds them: floor, trunk and head per recording, every 37th failed."""
    import numpy as np

    from seated_occupant.comfort.assessment import EU_A8_ACTION, EU_A8_LIMIT, EU_VDV_ACTION, EU_VDV_LIMIT
    from seated_occupant.comfort.assessment import ExposureZone as Zone
    from seated_occupant.fleet.schema import COLUMN_NAMES

    rng = np.random.default_rng(seed)
    rows = []
    for i in range(recordings):
        common = {"recording": f"/data/week{i % 7}/drive_{i:04d}", "task_key": f"{i:032x}", "error": "",
                  "road_class": "ABCDE"[i % 5], "speed_mps": float(rng.uniform(5, 35))}
        if i % 37 == 36:
            rows.append({**dict.fromkeys(COLUMN_NAMES), **common, "status": "failed",
                         "error": f"{common['recording']}: topic /imu holds no message"})
            continue
        a8, vdv = float(rng.lognormal(-1.0, 0.5)), float(rng.lognormal(1.6, 0.4))
        common.update(status="ok", duration_s=float(rng.uniform(600, 7200)), sth_peak_frequency_hz=float(
            rng.uniform(4, 6)), sth_peak_gain=float(rng.uniform(1.2, 2)), dropped_samples=int(rng.integers(0, 9)),
            model_restarts=0)
        for location, gain in (("floor", 1.0), ("trunk", 0.9), ("head", 0.7)):
            row = {**dict.fromkeys(COLUMN_NAMES), **common, "location": location, "a_w_z": a8 * gain}
            if location == "floor":
                row.update(a8=a8, a8_eu_zone=Zone.of(a8, EU_A8_ACTION, EU_A8_LIMIT).value, daily_vdv=vdv,
                           daily_vdv_eu_zone=Zone.of(vdv, EU_VDV_ACTION, EU_VDV_LIMIT).value, total_value=a8 * 1.2)
            rows.append(row)
    return rows


def processed_recording(folder: Path) -> tuple[Any, Any]:
    """(ProcessReport, ProcessResult) of 1 h of 1 kHz road through process's pipeline (no output bag)."""
    from seated_occupant.cli import make_bag
    from seated_occupant.offline.bag_process import ProcessOptions, process_bag
    from seated_occupant.offline.report import ProcessReport

    bag = folder / "road_1h"
    start = time.perf_counter()
    if make_bag.main([str(bag), "--signal", "road", "--class", "C", "--speed", "20", "--duration", "3600", "--rate",
                      "1000", "--seed", "21", "--quiet"]) != 0:
        raise SystemExit("bench_html: make_bag failed")
    made = time.perf_counter()
    result = process_bag(bag, None, ProcessOptions(), provenance={})
    print(f"  1 h of 1 kHz road: make_bag {made - start:.0f} s, process_bag {time.perf_counter() - made:.0f} s "
          f"(once, not timed below)  {_load()}")
    return ProcessReport.from_result(result, options={}, tool="bench_html"), result


def stretched(result: Any, factor: int) -> Any:
    """``result`` with its time series ``factor`` times as long (what a longer recording's page draws)."""
    import numpy as np

    envelopes = {k: (t * factor, low, high) for k, (t, low, high) in result.envelopes.items()}
    running = {}
    for k, (t, values) in result.running_rms.items():
        step = float(np.median(np.diff(t)))
        running[k] = (t[0] + step * np.arange(t.size * factor), np.tile(values, factor))
    return dataclasses.replace(result, envelopes=envelopes, running_rms=running)


def every_row_shown(page: Page) -> Page:
    """``page`` with every interactive table showing all its rows at once (rows per page "all")."""
    from seated_occupant.htmlpage import Section, Table

    def shown(block: Any) -> Any:
        if isinstance(block, Section):
            return dataclasses.replace(block, blocks=[shown(b) for b in block.blocks])
        if isinstance(block, Table) and block.interactive:
            return dataclasses.replace(block, page_rows=0)
        return block

    return dataclasses.replace(page, blocks=[shown(b) for b in page.blocks])


def bench_writes(folder: Path, runs: int, synthetic: bool) -> dict[str, Path]:
    print(f"write (median of {runs}; data made beforehand, as process and fleet have it)")
    recording: dict[str, Callable[[], Page]]
    if synthetic:
        demo = _test_module("demo_pages")
        signals_1h = demo.recording_signals(duration_s=3600.0, rate_hz=1000.0)
        signals_10h = demo.recording_signals(duration_s=36000.0, rate_hz=100.0)
        recording = {"report 1 h": lambda: demo.recording_page(signals_1h),
                     "report 10 h": lambda: demo.recording_page(signals_10h)}
    else:
        from seated_occupant.offline.report_page import recording_page

        report, result = processed_recording(folder)
        result_10h = stretched(result, 10)
        recording = {"report 1 h": lambda: recording_page(report, result),
                     "report 10 h": lambda: recording_page(report, result_10h)}
    fleet = fleet_results(1000)
    manifest = {"tool": "seated_occupant fleet", "recordings": 1000, "state": "complete",
                "counts": {"ok": sum(r["location"] == "floor" for r in fleet), "failed": 1000 // 37}}
    links = {r["task_key"]: f"reports/{Path(r['recording']).name}-{r['task_key'][:8]}/report.html" for r in fleet
             if r["location"] == "floor"}  # as --reports gives them (the benchmark opens the fleet page only)
    builders: dict[str, Callable[[], Page]] = {**recording, "fleet 1000": lambda: fleet_page(fleet, manifest, links),
                                               "fleet all": lambda: every_row_shown(fleet_page(fleet, manifest, links))}
    written = {}
    for name, build in builders.items():
        path = folder / f"{name.replace(' ', '_')}.html"
        wall, cpu, walls = _median_runs(lambda: build().write(path), runs)  # noqa: B023 - run at once
        size = path.stat().st_size
        data = path.read_bytes()
        raw = folder / "raw.bin"
        base, _, _ = _median_runs(lambda: raw.write_bytes(data), runs)  # noqa: B023
        size_target, time_target = TARGETS[name]
        verdict = f"target < {size_target / MB:g} MB" + (f", < {time_target:g} s" if time_target else "")
        print(f"  {name:12s} {size / MB:6.3f} MB  write {wall * 1e3:6.0f} ms (CPU {cpu * 1e3:5.0f} ms; runs "
              f"{[round(w * 1e3) for w in walls]}), one-call write of the bytes {base * 1e3:5.1f} ms "
              f"(x {wall / base:.0f})  [{verdict}]  {_load()}")
        written[name] = path
    return written


def bench_open(pages: dict[str, Path], folder: Path, runs: int) -> None:
    harness = _test_module("harness")
    reason = harness.browser_unavailable()
    if reason:
        print(f"open+draw: skipped, {reason}")
        return
    from playwright.sync_api import sync_playwright

    blank = folder / "blank.html"
    blank.write_text("<!DOCTYPE html><title>blank</title><p>blank</p>", encoding="utf-8")
    print(f"open+draw in headless Chromium (median of {runs} after a warm-up; target < {OPEN_TARGET_S:g} s each)")
    with sync_playwright() as driver:
        start = time.perf_counter()
        chromium = driver.chromium.launch(executable_path=str(harness.CHROMIUM), args=list(harness.LAUNCH_FLAGS),
                                          headless=True, timeout=harness.TIMEOUT_MS)
        print(f"  launch {time.perf_counter() - start:.2f} s  {_load()}")
        browser = harness.Browser(chromium)
        named = {"blank page": blank, **pages}
        walls: dict[str, list[float]] = {name: [] for name in named}
        cpus: dict[str, list[float]] = {name: [] for name in named}
        for run in range(runs + 1):  # the pages in turn; run 0 is the warm-up (page cache, first context)
            for name, path in named.items():
                opened, context = browser.new_page()
                cpu = _descendants_cpu()
                wall = time.perf_counter()
                opened.goto(path)
                took, used = time.perf_counter() - wall, _descendants_cpu() - cpu
                problems = opened.problems()
                context.close()
                if problems:
                    raise SystemExit(f"bench_html: {name}: {problems}")
                if run:
                    walls[name].append(took)
                    cpus[name].append(used)
        baseline = statistics.median(walls["blank page"])
        for name in named:
            wall, cpu = statistics.median(walls[name]), statistics.median(cpus[name])
            print(f"  {name:12s} open+draw {wall * 1e3:6.0f} ms (Chromium CPU {cpu * 1e3:5.0f} ms; runs "
                  f"{[round(w * 1e3) for w in walls[name]]}), x {wall / baseline:.1f} the blank page  {_load()}")
        chromium.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="timed runs per figure (median)")
    parser.add_argument("--keep", type=Path, help="write the pages into this folder and keep them")
    parser.add_argument("--synthetic", action="store_true", help="the recording pages from the demo pages' synthetic "
                        "data instead of process's page of a processed 1 h recording")
    args = parser.parse_args()
    print(f"bench_html: {os.cpu_count()} cores, {_load()}")
    with tempfile.TemporaryDirectory(prefix="bench-html-") as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        pages = bench_writes(folder, args.runs, args.synthetic)
        bench_open(pages, folder, args.runs)
    print(f"bench_html: done, {_load()}")


if __name__ == "__main__":
    main()
