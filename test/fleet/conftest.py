"""Fleet test fixtures: a fleet of small recordings made with make_bag (a few corrupt), runs of it."""

from __future__ import annotations

import io
import logging
import os
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import pytest

HERE = Path(__file__).resolve().parent
# Dask workers import the stand-in by name: this folder must be importable here and in worker processes.
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))
os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(HERE), os.environ.get("PYTHONPATH", "")) if p)

pytest.importorskip("distributed", reason="fleet tests need the fleet extra: pip install -e .[fleet]")
pytest.importorskip("pyarrow", reason="fleet tests need the fleet extra: pip install -e .[fleet]")

import fleet_testing  # noqa: E402

from seated_occupant.fleet.cluster import ClusterSettings  # noqa: E402
from seated_occupant.fleet.run import FleetConfig, FleetResult, run_fleet  # noqa: E402
from seated_occupant.fleet.schema import RUN_TIME_COLUMNS  # noqa: E402

if TYPE_CHECKING:
    from collections.abc import Iterator

ROAD_CLASSES = ("A", "B", "C", "D", "E")


class Fleet(NamedTuple):
    root: Path
    good: tuple[Path, ...]  # recordings the stand-in processes
    corrupt: dict[Path, str]  # recording -> a word its error text contains


def _make_fleet(root: Path) -> Fleet:
    good = []
    for i in range(25):
        road_class = ROAD_CLASSES[i % len(ROAD_CLASSES)]
        speed = 10.0 + 5.0 * (i % 5)
        drive = root / f"week{i % 3}" / f"drive_{i:02d}_{road_class}"
        drive.parent.mkdir(parents=True, exist_ok=True)
        good.append(fleet_testing.make_road_bag(drive, duration_s=10.0 + (i % 11), road_class=road_class,
                                                speed_mps=speed, seed=i))
    bare = root / "bare"
    bare.mkdir()
    for i in range(2):  # bare .mcap files: no metadata.yaml, so no road class or speed
        target = bare / f"loose_{i}.mcap"
        shutil.copy(next((good[i]).glob("*.mcap")), target)
        good.append(target)
    corrupt: dict[Path, str] = {}
    truncated = fleet_testing.make_road_bag(root / "bad" / "truncated", duration_s=12.0, road_class="C",
                                            speed_mps=20.0, seed=90)
    storage = next(truncated.glob("*.mcap"))
    storage.write_bytes(storage.read_bytes()[: storage.stat().st_size // 2])
    corrupt[truncated] = "truncated"
    garbage = root / "bad" / "garbage.mcap"
    garbage.write_bytes(b"this is not an mcap file\n" * 100)
    corrupt[garbage] = "garbage.mcap"
    corrupt[fleet_testing.make_bag_without_acceleration(root / "bad" / "no_imu")] = "/driver/notes"
    return Fleet(root, tuple(good), corrupt)


@pytest.fixture(scope="session")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Fleet:
    """30 recordings of 10-20 s at 100 Hz: 25 make_bag road bags (ISO 8608 classes A-E, 10-30 m/s), 2 bare .mcap
    files, and 3 corrupt ones (truncated, not MCAP, no acceleration topic). Read-only: tests copy it if they
    modify it."""
    return _make_fleet(tmp_path_factory.mktemp("fleet"))


@pytest.fixture(scope="session")
def crash_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recording whose processing kills the worker each time (the test processor's 'crash' name)."""
    return fleet_testing.make_road_bag(tmp_path_factory.mktemp("crash") / "crash_drive", duration_s=10.0,
                                       road_class="B", speed_mps=15.0, seed=7)


@pytest.fixture(scope="session")
def shared_cluster() -> Iterator[ClusterSettings]:
    """A LocalCluster kept warm for the session, reached as an existing scheduler (saves a start per run)."""
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                           host="127.0.0.1", silence_logs=logging.ERROR)
    try:
        yield ClusterSettings(scheduler=cluster.scheduler_address)
    finally:
        cluster.close()


def fleet_config(fleet: Fleet, out: Path, **changes: Any) -> FleetConfig:
    """The fleet over every recording with the test processor, on a 2-worker LocalCluster unless changed."""
    settings: dict[str, Any] = {"inputs": [str(fleet.root)], "out_dir": str(out), "processor": fleet_testing.PROCESSOR,
                                "cluster": ClusterSettings(workers=2), "progress": False}
    settings.update(changes)
    return FleetConfig(**settings)


def comparable(rows: list[dict[str, Any]], *, ignore: tuple[str, ...] = ()) -> list[tuple[Any, ...]]:
    """Rows without the run-time columns (and ``ignore``), in a fixed order (row order is not a result)."""
    names = sorted(k for k in rows[0] if k not in RUN_TIME_COLUMNS + ignore) if rows else []
    return sorted((tuple(row[n] for n in names) for row in rows), key=repr)


@pytest.fixture(scope="session")
def first_run(fleet: Fleet, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, FleetResult]:
    """The whole fleet once on a fresh 2-worker LocalCluster (the uninterrupted reference)."""
    out = tmp_path_factory.mktemp("fleet_out") / "out"
    return out, run_fleet(fleet_config(fleet, out), stream=io.StringIO())
