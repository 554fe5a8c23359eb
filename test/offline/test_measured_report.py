"""report.json's measured-motion blocks and locations from the measured stages' last snapshots (fed merged blocks
of synthetic sensors), read back through ProcessReport, and the fleet's columns copied from them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.fleet import rows as fleet_rows
from seated_occupant.fleet.schema import COLUMN_NAMES, MEASURED_PATHS
from seated_occupant.live.measured_block import MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.measured_stages import MEASURED_STAGES, MeasuredContext
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.offline.measured_report import MEASURED_KEYS, location_entries, report_blocks, stage_notes
from seated_occupant.offline.report import ProcessReport
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import (
    CUSHION,
    SensorSpec,
    SyntheticSensor,
    expected_seat_factor,
    synthetic_sensors,
)

FS = 500.0
GOLDEN = Path(__file__).resolve().parent / "golden" / "road_floor.json"


@pytest.fixture(scope="module")
def latest() -> dict[object, object]:
    rng = np.random.default_rng(7)
    floor = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=60.0, rate_hz=FS, rng=rng)
    head = floor.acceleration * 0.5
    made = synthetic_sensors(floor, rng=rng, head_acceleration=head,
                             sensors={SyntheticSensor.SEAT: SensorSpec(FS, 1e-3), SyntheticSensor.BACKREST:
                                      SensorSpec(FS, 1e-3), SyntheticSensor.HEAD: SensorSpec(100.0, 1e-3)})
    rows = {Sensor.FLOOR: (FS, np.column_stack([np.zeros((floor.acceleration.size, 2)), floor.acceleration])),
            Sensor.SEAT: (FS, made[SyntheticSensor.SEAT].acceleration),
            Sensor.BACKREST: (FS, made[SyntheticSensor.BACKREST].acceleration),
            Sensor.HEAD: (100.0, made[SyntheticSensor.HEAD].acceleration)}
    sensors = frozenset(rows)
    settings = LiveSettings()
    stages = [s.build(MeasuredContext(settings, sensors, None, keep_records=True)) for s in MEASURED_STAGES
              if s.applies(sensors)]
    for k in range(60):  # 1 s blocks
        blocks = {sensor: SensorBlock(rate, k * 10**9, a[int(k * rate):int((k + 1) * rate)])
                  for sensor, (rate, a) in rows.items()}
        for stage in stages:
            stage.push_block(MeasuredBlock(k * 10**9, (k + 1) * 10**9, blocks))
    found: dict[object, object] = {"stages": stages}
    for stage in stages:
        stage.snapshot(0, settings)
        snapshot = stage.snapshot(60 * 10**9, settings)
        found[type(snapshot)] = snapshot
    found["expected_seat"] = expected_seat_factor(floor.acceleration, FS, CUSHION)
    return found


def test_report_blocks_round_trip_and_fill_the_fleet_columns(latest) -> None:
    document = json.loads(GOLDEN.read_text())
    entries = location_entries(latest["stages"], 8 * 3600.0)
    assert set(entries) == {"seat", "backrest", "head_measured"}
    assert "health" in entries["seat"] and "health" not in entries["backrest"]
    document["locations"].update(entries)
    assert stage_notes(latest["stages"]) == ()  # every path ran (1 kHz and 100 Hz: an integer ratio)
    document.update(report_blocks(latest.get))
    assert [k for k in document if k in MEASURED_KEYS] == list(MEASURED_KEYS)
    report = ProcessReport.from_json(json.dumps(document))
    assert json.loads(report.to_json()) == json.loads(json.dumps(document))  # written as read
    seat = report.measured_value("seat_factor", "cumulative", "z", "seat_factor")
    assert seat == pytest.approx(latest["expected_seat"], rel=0.03)
    assert report.measured_value("seat_factor", "cumulative", "x", "seat_factor") is None  # a quiet floor axis
    fields = fleet_rows._measured_fields(report)
    assert set(fields) <= set(COLUMN_NAMES)
    assert fields["seat_factor_z"] == seat and fields["seat_factor_x"] is None
    overall = report.measured["overall_comfort"]
    assert fields["overall_total_value"] == overall["total_value"]["value"] > 0
    points = overall["points"]
    assert set(points) == {"seat", "backrest"}  # the head is not a comfort point; the floor is the seat's input
    assert fields["overall_total_value"] == pytest.approx(math.hypot(points["seat"]["value"],
                                                                     points["backrest"]["value"]))
    for path in MEASURED_PATHS:
        assert fields[f"{path}_peak_frequency_hz"] is not None, path
    assert 3.0 < fields["floor_to_seat_peak_frequency_hz"] < 4.5  # the cushion's resonance, 3.79 Hz
