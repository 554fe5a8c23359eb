"""Speed and peak memory of the CSV record reader on a long file, clean and with one bad text cell.

Run from the repository root: PYTHONPATH=. .venv/bin/python benchmarks/bench_records.py [--hours 1] [--rate-hz 1000]

Writes a time, x, y, z CSV of the given length to a temporary folder and reads it three ways, each in a
fresh process so that peak memory (ru_maxrss) is that run's own:
  clean       the whole file (numpy's C parser);
  bad cell    the same file with one text cell in the middle: found on the fast path, reported with its
              line (the exact Python scan, which took 18 s and 1.8 GB for 1 h at 1 kHz, is not run);
  baseline    np.loadtxt of the same clean file alone, the floor any reader of this format pays.
Ratios are baseline time / ours (1 means as fast as numpy alone).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

_CHILD = """
import resource, sys, time
import numpy as np
from seated_occupant.io.records import read_acceleration_csv
from seated_occupant.errors import RecordFormatError
path, mode = sys.argv[1], sys.argv[2]
start = time.perf_counter()
if mode == "baseline":
    np.loadtxt(path, delimiter=",", skiprows=1)
    outcome = "loaded"
else:
    try:
        outcome = f"{read_acceleration_csv(path).n_samples} samples"
    except RecordFormatError as error:
        outcome = str(error).rsplit("/", 1)[-1]
elapsed = time.perf_counter() - start
print(f"{elapsed:.3f} {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2:.2f} {outcome}")
"""


def _write(path: Path, n: int, rate_hz: float, bad_row: int | None) -> None:
    t = np.arange(n) / rate_hz
    data = np.column_stack([t, 0.3 * np.sin(7 * t), 0.2 * np.cos(5 * t), 9.81 + np.sin(31 * t)])
    with path.open("w") as out:
        out.write("time,ax,ay,az\n")
        np.savetxt(out, data[: bad_row if bad_row is not None else n], delimiter=",", fmt="%.6f")
        if bad_row is not None:
            out.write(f"{t[bad_row]:.6f},0.1,oops,9.81\n")
            np.savetxt(out, data[bad_row + 1:], delimiter=",", fmt="%.6f")


def _run(path: Path, mode: str) -> tuple[float, float, str]:
    result = subprocess.run([sys.executable, "-c", _CHILD, str(path), mode], capture_output=True, text=True,
                            check=True)
    seconds, gigabytes, outcome = result.stdout.strip().split(" ", 2)
    return float(seconds), float(gigabytes), outcome


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--rate-hz", type=float, default=1000.0)
    args = parser.parse_args()
    n = int(args.hours * 3600 * args.rate_hz)
    with tempfile.TemporaryDirectory() as folder:
        clean, bad = Path(folder) / "clean.csv", Path(folder) / "bad.csv"
        _write(clean, n, args.rate_hz, None)
        _write(bad, n, args.rate_hz, n // 2)
        base, base_gb, _ = _run(clean, "baseline")
        print(f"{n} rows ({args.hours:g} h at {args.rate_hz:g} Hz, {clean.stat().st_size / 1e6:.0f} MB)")
        print(f"  baseline np.loadtxt: {base:.2f} s, {base_gb:.2f} GB peak")
        for label, path in (("clean", clean), ("bad cell", bad)):
            seconds, gigabytes, outcome = _run(path, "read")
            print(f"  {label:<9} {seconds:6.2f} s, {gigabytes:.2f} GB peak, ratio {base / seconds:.2f}: {outcome}")


if __name__ == "__main__":
    main()
