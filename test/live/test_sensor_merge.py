"""The extra sensors and their merge in stamp order (live.sensor_merge, live.sensor_grid, live.sensor_inputs):
each sensor through its own input rules and counts, blocks identical whatever the arrival order within
sensor_timeout_s and however the input is chunked, silence judged on stamp time, the gyro differentiated on
the grid. A recording stage registered in MEASURED_STAGES stands in for the real measured stages."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.errors import ParameterError
from seated_occupant.live import sensor_merge
from seated_occupant.live.measured_block import MeasuredBlock, Sensor
from seated_occupant.live.measured_stages import MeasuredContext, MeasuredStageSpec
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline

if TYPE_CHECKING:
    from seated_occupant.live.snapshots import Snapshot

G = 9.80665
T0 = 1_700_000_000_000_000_000  # absolute stamps (ns): the grid is anchored on them


class Recorder:
    """A measured stage that records every block it gets and when it was read."""

    built: list[Recorder] = []

    def __init__(self, context: MeasuredContext) -> None:
        self.context = context
        self.blocks: list[MeasuredBlock] = []
        self.read_at: list[int] = []
        Recorder.built.append(self)

    def push_block(self, block: MeasuredBlock) -> None:
        self.blocks.append(block)

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> Snapshot | None:
        self.read_at.append(stamp_ns)
        return None


@pytest.fixture(autouse=True)
def recorder(monkeypatch: pytest.MonkeyPatch) -> None:
    Recorder.built = []
    spec = MeasuredStageSpec("recorder", frozenset(), frozenset(), (), Recorder)
    monkeypatch.setattr(sensor_merge, "MEASURED_STAGES", (spec,))


def _stream(rate_hz: float, seconds: float, *, offset_ns: int = 0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (n,) and specific force (n, 3): a 4 Hz vertical sine on gravity plus a little noise."""
    n = int(rate_hz * seconds)
    stamps = T0 + offset_ns + np.round(np.arange(n) * 1e9 / rate_hz).astype(np.int64)
    t = (stamps - T0) * 1e-9
    accel = np.random.default_rng(seed).normal(0.0, 0.01, (n, 3))
    accel[:, 2] += G + np.sin(2 * math.pi * 4.0 * t)
    return stamps, accel


def _settings(**changes: object) -> LiveSettings:
    return LiveSettings(seat_input_type="imu", head_input_type="accel_stamped", **changes)  # type: ignore[arg-type]


def test_extra_sensor_samples_are_taken_and_counted_one_by_one_and_in_columns() -> None:
    pipeline = LivePipeline(_settings())
    assert pipeline.sensors == (Sensor.SEAT, Sensor.HEAD)
    stamps, accel = _stream(200.0, 1.0)
    for k in range(100):
        pipeline.push_sensor(Sensor.SEAT, int(stamps[k]), *accel[k], angular_velocity=(0.0, 0.0, 0.0))
    pipeline.push_sensor_columns(Sensor.SEAT, stamps[100:], accel[100:], angular_velocity=np.zeros((100, 3)))
    pipeline.push_sensor_columns(Sensor.HEAD, stamps, accel)
    seat, head = pipeline.status.sensors[Sensor.SEAT], pipeline.status.sensors[Sensor.HEAD]
    assert (seat.received, seat.used, head.received, head.used) == (200, 200, 200, 200)
    assert pipeline.status.received == 0  # the floor's counts are the floor's
    with pytest.raises(ParameterError, match="'feet'.*feet_input_type"):
        pipeline.push_sensor(Sensor.FEET, int(stamps[0]), 0.0, 0.0, G)
    with pytest.raises(ParameterError, match="'seat'.*seat_input_type"):
        LivePipeline().push_sensor(Sensor.SEAT, int(stamps[0]), 0.0, 0.0, G)
    assert LivePipeline().sensors == ()
