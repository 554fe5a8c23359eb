"""comfort BAG on a bag with extra sensors: the measured-motion lines say what report.json (``--json``) holds,
health is read at the seat surface, and the model check names the command that fits the occupant."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import pytest
from comfort_run import run_comfort

from seated_occupant.cli import make_bag

if TYPE_CHECKING:
    from pathlib import Path


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sensors") / "road"
    assert make_bag.main([str(out), "--signal", "road", "--class", "C", "--speed", "20", "--duration", "30",
                          "--sensors", "seat,backrest,feet,head", "--sensor-rate", "head=200", "--quiet"]) == 0
    return out


def test_the_lines_say_what_the_report_holds(bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run_comfort([str(bag), "--json"], capsys)
    assert code == 0, err
    report = json.loads(out)
    code, table, err = run_comfort([str(bag)], capsys)
    assert code == 0, err
    lines = {line.split(":", 1)[0].split(" (")[0]: line for line in table.splitlines()}
    overall = report["overall_comfort"]
    assert overall["health_location"] == "seat surface"
    assert set(overall["points"]) == {"seat", "seat_rotation", "backrest", "feet"}  # the head is no comfort point
    assert f"{overall['total_value']['value']:.4g} m/s^2" in lines["overall vibration total value a_v"]
    a8 = report["locations"]["seat"]["health"]["a8"]["value"]
    assert f"A(8) {a8:.4g} m/s^2" in lines["health at the seat surface"]
    seat_z = report["seat_factor"]["cumulative"]["z"]["seat_factor"]
    assert 0.5 < seat_z < 1.0 and f"z {seat_z:.3g}" in lines["field SEAT, seat surface / floor a_w"]
    assert set(report["measured_transmissibility"]["paths"]) == {"floor_to_seat", "floor_to_head", "seat_to_head"}
    ratio = report["model_check"]["head_rms"]["window"]["ratio"]
    assert abs(ratio["z"] - 1.0) < 0.05  # make_bag's head is the model's own prediction (plus noise)
    assert "within [1/1.5, 1.5]" in lines["model check, measured / predicted head a_w over the window"]
    assert "analyze identify --bag" in table and "--head-topic /head_imu" in table
    assert "head_measured z" in table  # the location column holds the longest name
