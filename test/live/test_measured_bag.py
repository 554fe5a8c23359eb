"""The measured stages on a make_bag --sensors bag through LivePipeline (its topics read back as the offline
processor reads them, pushed in stamp order in 0.2 s pieces): field SEAT against the bag's documented cushion
transfer and the realised floor spectrum, floor to seat against the cushion, the measured head present."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.cli import make_bag
from seated_occupant.comfort.transfer_paths import MeasuredPath
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.measured_snapshots import (
    MeasuredComfortSnapshot,
    MeasuredSeatSnapshot,
    MeasuredTransferSnapshot,
)
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.synthetic.sensors import CUSHION, expected_seat_factor

if TYPE_CHECKING:
    from pathlib import Path

G = 9.80665
DURATION_S = 90.0
TOPICS = {Sensor.FLOOR: "/imu", Sensor.SEAT: "/seat_imu", Sensor.FEET: "/feet_imu", Sensor.HEAD: "/head_imu"}


def _read(bag: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    chunks = list(AccelerationReader(bag, topic))
    return np.concatenate([c.stamps_ns for c in chunks]), np.concatenate([c.values for c in chunks])


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[LivePipeline, np.ndarray]:
    bag = tmp_path_factory.mktemp("measured") / "rig"
    assert make_bag.main([str(bag), "--signal", "random", "--duration", f"{DURATION_S:g}", "--sensors",
                          "seat,feet,head", "--seed", "18", "--quiet"]) == 0
    settings = LiveSettings(seat_input_type="imu", feet_input_type="imu", head_input_type="imu", sth_update_s=10.0,
                            metrics_period_s=1.0)
    pipeline = LivePipeline(settings)
    data = {sensor: _read(bag, topic) for sensor, topic in TOPICS.items()}
    start = min(int(stamps[0]) for stamps, _ in data.values())
    piece = 200_000_000
    for at in range(start, start + int(DURATION_S * 1e9) + piece, piece):
        for sensor, (stamps, values) in data.items():
            k = (stamps >= at) & (stamps < at + piece)
            if not k.any():
                continue
            if sensor is Sensor.FLOOR:
                pipeline.push_columns(stamps[k], values[k])
            else:
                pipeline.push_sensor_columns(sensor, stamps[k], values[k])
    return pipeline, data[Sensor.FLOOR][1][:, 2] - G


def test_seat_factor_from_a_bag_within_two_percent(run) -> None:
    pipeline, floor_z = run
    seat = pipeline.latest(MeasuredSeatSnapshot)
    assert seat is not None
    assert seat.seat.seat() == pytest.approx(expected_seat_factor(floor_z, 1000.0, CUSHION), rel=0.02)


def test_floor_to_seat_from_a_bag_is_the_cushion(run) -> None:
    pipeline, _ = run
    transfer = pipeline.latest(MeasuredTransferSnapshot)
    assert transfer is not None and set(transfer.paths) == set(MeasuredPath)
    cushion = transfer.paths[MeasuredPath.FLOOR_TO_SEAT]
    f, gain = cushion.curve[0], cushion.curve[1]
    assert f.size > 40
    np.testing.assert_allclose(gain, np.abs(CUSHION.response(f)), rtol=0.05)
    comfort = pipeline.latest(MeasuredComfortSnapshot)
    assert comfort is not None and {"seat", "feet", "head_measured"} <= set(comfort.metrics)
    # The feet read the floor itself (H = 1): their vertical a_w is the floor's Wk a_w, factor 0.4 aside.
    floor = pipeline.metrics()
    assert floor is not None
    assert comfort.metrics["feet"].rms[2] == pytest.approx(floor["floor"].rms[2], rel=0.02)


def test_diagnostics_say_the_overall_comfort(run) -> None:
    from seated_occupant.live.diagnostics import DiagnosticsReporter

    pipeline, _ = run
    measured = pipeline.latest(MeasuredComfortSnapshot)
    assert measured is not None and measured.overall is not None
    values = dict(DiagnosticsReporter("occupant_node", "imu").report(pipeline.status, 0.1).values)
    text = values["overall_comfort"]
    assert text.startswith(f"a_v {measured.overall.total_value:.4g} m/s^2") and "seat" in text and "feet" in text
    assert all(r.label in text for r in measured.overall.reactions)
