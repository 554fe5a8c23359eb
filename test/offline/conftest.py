"""Fixtures of the offline tests: small recordings made with make_bag and processed once per session."""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import pytest

if TYPE_CHECKING:
    from pathlib import Path

#: make_bag arguments and node parameters of each recording (200 Hz keeps them quick; 70 s give the live STH
#: its 60 s window and the whole-record STH its 8 Welch segments, 12 s give neither).
RECORDINGS: dict[str, tuple[list[str], list[str]]] = {
    "road_floor": (["--signal", "road", "--class", "C", "--speed", "20", "--duration", "70", "--rate", "200",
                    "--seed", "3"], []),
    "sine_short": (["--signal", "sine", "--frequency", "4", "--amplitude-mps2", "1.0", "--duration", "12",
                    "--rate", "200"], []),
    "road_seat_surface": (["--signal", "road", "--class", "C", "--speed", "20", "--duration", "70", "--rate",
                           "200", "--seed", "3"], ["sensor_location=seat_surface"]),
}


class Processed(NamedTuple):
    """A recording, the folder ``process`` wrote for it and the report ``process_recording`` returned."""

    bag: Path
    folder: Path
    report: object  # a ProcessReport


@pytest.fixture(scope="session")
def processed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Processed]:
    from seated_occupant.cli import make_bag
    from seated_occupant.offline.recording import process_recording

    work = tmp_path_factory.mktemp("offline")
    done = {}
    for name, (bag_args, params) in RECORDINGS.items():
        bag = work / "bags" / name
        assert make_bag.main([str(bag), *bag_args, "--quiet"]) == 0
        folder = work / "out" / name
        report = process_recording(bag, out_dir=folder, namespace="car1", params=params, plots=False)
        done[name] = Processed(bag, folder, report)
    return done
