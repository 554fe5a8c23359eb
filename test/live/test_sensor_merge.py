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
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor
from seated_occupant.live.measured_stages import MeasuredContext, MeasuredStageSpec
from seated_occupant.live.outputs import EventKind, EventLevel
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


Stream = tuple[Sensor, np.ndarray, np.ndarray, "np.ndarray | None"]


def _five(seconds: float = 3.0) -> list[Stream]:
    """Floor and seat at 1 kHz (seat with a gyro), head at 200 Hz (AccelStamped, angular acceleration), feet at
    500 Hz starting later, each with its own noise."""
    floor = _stream(1000.0, seconds, seed=1)
    seat = _stream(1000.0, seconds, offset_ns=137_000, seed=2)
    head = _stream(200.0, seconds, offset_ns=2_500_000, seed=3)
    feet = _stream(500.0, seconds - 1.0, offset_ns=700_000_000, seed=4)
    gyro = np.random.default_rng(5).normal(0.0, 0.1, (seat[0].size, 3))
    turn = np.random.default_rng(6).normal(0.0, 1.0, (head[0].size, 3))
    return [(Sensor.FLOOR, *floor, None), (Sensor.SEAT, *seat, gyro), (Sensor.HEAD, *head, turn),
            (Sensor.FEET, *feet, None)]


def _arrival(streams: list[Stream], *, late_s: float, seed: int) -> list[tuple[int, int]]:
    """(stream, sample) in arrival order: each sensor late by up to ``late_s`` of its stamps, varying every
    50 samples, its own order kept (a shuffle between sensors); late_s 0: log (stamp) order."""
    rng = np.random.default_rng(seed)
    keys = []
    for i, (_, stamps, _, _) in enumerate(streams):
        delay = np.repeat(rng.uniform(0.0, late_s * 1e9, stamps.size // 50 + 1), 50)[: stamps.size]
        arrive = np.maximum.accumulate(stamps + delay.astype(np.int64))
        keys += [(int(a), i, k) for k, a in enumerate(arrive.tolist())]
    return [(i, k) for _, i, k in sorted(keys)]


def _run(streams: list[Stream], order: list[tuple[int, int]], *, one_by_one: bool = False,
         settings: LiveSettings | None = None) -> tuple[LivePipeline, list]:
    """Push the samples in ``order``: runs of one sensor as columns, or every sample by itself."""
    pipeline = LivePipeline(settings or _settings(feet_input_type="imu"))
    events = []
    start = 0
    while start < len(order):
        i = order[start][0]
        end = start + 1
        while not one_by_one and end < len(order) and order[end][0] == i:
            end += 1
        sensor, stamps, accel, angular = streams[i]
        rows = np.array([k for _, k in order[start:end]])
        keyword = "angular_velocity" if sensor is Sensor.SEAT else "angular_accel"
        extra = {} if angular is None else {keyword: angular[rows]}
        if one_by_one and sensor is Sensor.FLOOR:
            out = pipeline.push(int(stamps[rows[0]]), *accel[rows[0]])
        elif one_by_one:
            extra = {key: tuple(v[0]) for key, v in extra.items()}
            out = pipeline.push_sensor(sensor, int(stamps[rows[0]]), *accel[rows[0]], **extra)
        elif sensor is Sensor.FLOOR:
            out = pipeline.push_columns(stamps[rows], accel[rows]).expand()
        else:
            out = pipeline.push_sensor_columns(sensor, stamps[rows], accel[rows], **extra).expand()
        events += out.events
        start = end
    return pipeline, events


def _blocks() -> list[tuple]:
    """What the recording stage got, as comparable values (bits of every array)."""
    (stage,) = Recorder.built[-1:]
    out = []
    for b in stage.blocks:
        sensors = {s: (v.rate_hz, v.first_ns, v.accel.tobytes(), None if v.angular_accel is None else
                       v.angular_accel.tobytes(), v.restarted) for s, v in b.sensors.items()}
        head = None if b.predicted_head is None else (b.predicted_head.first_ns, b.predicted_head.accel.tobytes())
        out.append((b.start_ns, b.end_ns, sensors, head))
    return out


def test_blocks_are_the_same_whatever_the_arrival_order_within_the_timeout_and_however_chunked() -> None:
    streams = _five()
    _run(streams, _arrival(streams, late_s=0.0, seed=0))
    reference = _blocks()
    assert len(reference) >= 25  # 3 s of 0.1 s blocks, less the last ones the slowest sensor has not passed
    for seed in (1, 2):
        _, events = _run(streams, _arrival(streams, late_s=0.4, seed=seed))
        assert _blocks() == reference, seed
        # Only the feet, which start 0.7 s late, are silent (until they send): no one else ever was.
        silent = [e for e in events if e.kind in (EventKind.SENSOR_SILENT, EventKind.SENSOR_BACK)]
        assert [(e.level, e.text.split(" (")[0]) for e in silent] == [(EventLevel.WARN, "sensor feet"),
                                                                       (EventLevel.INFO, "sensor feet")], silent
    _run(streams, _arrival(streams, late_s=0.4, seed=3), one_by_one=True)
    assert _blocks() == reference
    # Every block holds each sensor on its own uniform grid, anchored on absolute time.
    seen: set[Sensor] = set()
    for start, end, sensors, head in reference:
        assert end - start == MERGE_BLOCK_NS and start % MERGE_BLOCK_NS == 0 and head is not None
        for sensor, (rate, first, accel, angular, restarted) in sensors.items():
            period = round(1e9 / rate)
            assert first % period == 0 and start <= first < end and not restarted
            if sensor in seen:  # after its first block (which starts at its first grid point): whole blocks
                assert first == start and len(accel) // 24 == MERGE_BLOCK_NS // period
            seen.add(sensor)
            assert (angular is None) == (sensor in (Sensor.FLOOR, Sensor.FEET))
    assert {r for b in reference for r in (v[0] for v in b[2].values())} == {1000.0, 200.0, 500.0}
    assert Sensor.FEET not in reference[0][2] and Sensor.FEET in reference[-1][2]  # feet start at 0.7 s


def _log_order(streams: list[Stream]) -> list[tuple[int, int]]:
    return _arrival(streams, late_s=0.0, seed=0)


def test_a_sensor_that_stops_is_silent_after_the_timeout_of_stamp_time_named_in_a_warn_and_its_return_logged() -> None:
    floor = _stream(1000.0, 5.0, seed=1)
    seat = _stream(500.0, 5.0, seed=2)
    keep = ((seat[0] - T0) < 2_000_000_000) | ((seat[0] - T0) >= 3_500_000_000)  # stops at 2 s, back at 3.5 s
    streams: list[Stream] = [(Sensor.FLOOR, *floor, None), (Sensor.SEAT, seat[0][keep], seat[1][keep], None)]
    pipeline, events = _run(streams, _log_order(streams), settings=LiveSettings(seat_input_type="imu"))
    warn = [e for e in events if e.kind is EventKind.SENSOR_SILENT]
    back = [e for e in events if e.kind is EventKind.SENSOR_BACK]
    assert len(warn) == 1 and len(back) == 1
    assert warn[0].level is EventLevel.WARN and "sensor seat (seat_imu) silent" in warn[0].text
    last_seat = int(seat[0][keep][(seat[0][keep] - T0) < 2_000_000_000][-1])
    assert warn[0].stamp_ns - last_seat == 500_000_000 and f"after stamp {last_seat}" in warn[0].text
    assert back[0].level is EventLevel.INFO and back[0].stamp_ns == T0 + 3_500_000_000
    status = pipeline.status.sensors[Sensor.SEAT]
    assert status.silences == 1 and not status.silent and status.gap_restarts == 1
    blocks = Recorder.built[-1].blocks
    with_seat = [b.start_ns - T0 for b in blocks if Sensor.SEAT in b.sensors]
    assert [b.start_ns - T0 for b in blocks if Sensor.SEAT not in b.sensors] == [
        k * MERGE_BLOCK_NS for k in range(20, 35)]  # the floor's blocks went on while the seat was silent
    assert with_seat[:20] == [k * MERGE_BLOCK_NS for k in range(20)]
    first_back = next(b for b in blocks if b.start_ns - T0 == 3_500_000_000)
    assert first_back.sensors[Sensor.SEAT].restarted and not blocks[19].sensors[Sensor.SEAT].restarted
    # The silent flag is what diagnostics report while it lasts.
    pipeline2, _ = _run(streams[:1], _log_order(streams[:1]), settings=LiveSettings(seat_input_type="imu"))
    assert pipeline2.status.sensors[Sensor.SEAT].silent  # never sent: silent once the floor is 0.5 s on


def test_bad_samples_of_an_extra_sensor_are_dropped_and_counted_there_and_never_stop_the_pipeline() -> None:
    floor = _stream(1000.0, 3.0, seed=1)
    stamps, accel = _stream(500.0, 3.0, seed=2)
    gyro = np.zeros((stamps.size, 3))
    accel[100, 1] = np.nan  # a non-finite value
    gyro[200, 2] = np.inf  # a non-finite angular velocity drops its sample too
    accel[300, 0] = 2e6  # out of range
    stamps[400] = stamps[399]  # a duplicate stamp
    stamps[500] = stamps[500] - 30_000_000  # one stamp behind the stream (jitter of 30 ms back)
    stamps[600] = 0  # a zero stamp without a receive time
    jitter = np.random.default_rng(3).integers(-400_000, 400_000, stamps.size)
    stamps[700:900] += jitter[700:900]  # jitter within the interval: still increasing, used
    streams: list[Stream] = [(Sensor.FLOOR, *floor, None), (Sensor.SEAT, stamps, accel, gyro)]
    for one_by_one in (False, True):
        pipeline, _ = _run(streams, _log_order(streams), one_by_one=one_by_one,
                           settings=LiveSettings(seat_input_type="imu"))
        st = pipeline.status.sensors[Sensor.SEAT]
        assert (st.dropped_non_finite, st.dropped_out_of_range, st.dropped_duplicate, st.dropped_backwards,
                st.dropped_no_stamp) == (2, 1, 1, 1, 1), one_by_one
        assert st.received == stamps.size and st.used == stamps.size - 6 and not st.silent
        assert pipeline.status.dropped == 0 and pipeline.status.used == floor[0].size  # the floor's own
        blocks = Recorder.built[-1].blocks
        assert len(blocks) >= 25 and all(Sensor.SEAT in b.sensors for b in blocks)
        assert all(np.isfinite(b.sensors[Sensor.SEAT].accel).all() for b in blocks)


def test_the_gyro_is_differentiated_on_the_grid_against_the_analytic_derivative_of_a_sine() -> None:
    rate, amplitude, f = 1000.0, 0.2, 3.0  # rad/s, Hz
    floor = _stream(rate, 3.0, seed=1)
    stamps, accel = _stream(rate, 3.0, offset_ns=250_000, seed=2)  # off the grid: interpolated first
    w = 2 * math.pi * f
    t = (stamps - T0) * 1e-9
    gyro = np.column_stack([amplitude * np.sin(w * t), np.zeros_like(t), -amplitude * np.sin(w * t)])
    # Mounted rolled by 90 degrees: sensor z is floor -y, so the floor frame's y gets the sensor's z.
    settings = LiveSettings(seat_input_type="imu", seat_mounting_roll=math.pi / 2)
    streams: list[Stream] = [(Sensor.FLOOR, *floor, None), (Sensor.SEAT, stamps, accel, gyro)]
    _run(streams, _log_order(streams), settings=settings)
    blocks = [b.sensors[Sensor.SEAT] for b in Recorder.built[-1].blocks]
    grid_t = np.concatenate([(b.first_ns - T0) * 1e-9 + np.arange(b.accel.shape[0]) / b.rate_hz for b in blocks])
    alpha = np.concatenate([b.angular_accel for b in blocks])
    exact = amplitude * w * np.cos(w * grid_t)  # d/dt of A sin(wt)
    # The backward difference is the derivative half a period earlier, scaled by sinc(w T / 2): 1e-4 here.
    assert np.max(np.abs(alpha[1:, 0] - exact[1:])) < 0.01 * amplitude * w
    delayed = amplitude * w * np.cos(w * (grid_t - 0.5 / rate)) * np.sinc(f / rate)
    assert np.max(np.abs(alpha[1:, 0] - delayed[1:])) < 1e-4 * amplitude * w  # the interpolation's error
    assert np.max(np.abs(alpha[1:, 1] - exact[1:])) < 0.01 * amplitude * w  # turned by the mounting
    assert np.max(np.abs(alpha[:, 2])) < 1e-9 and alpha[0, 0] == 0.0  # none to take at the segment's start


def test_measured_stages_are_read_on_the_metrics_schedule_and_start_again_at_a_reset() -> None:
    streams = _five(3.0)[:2]
    settings = _settings(metrics_period_s=0.3)
    pipeline, _ = _run(streams, _log_order(streams), settings=settings)
    stage = Recorder.built[-1]
    ends = [b.end_ns for b in stage.blocks]
    assert stage.read_at == [e for e in ends if (e - stage.blocks[0].start_ns) % 300_000_000 == 0]
    assert Sensor.SEAT in stage.context.sensors and Sensor.FLOOR in stage.context.sensors
    received = pipeline.status.sensors[Sensor.SEAT].received
    pipeline.reset()
    assert len(Recorder.built) == 2 and not Recorder.built[-1].blocks  # the stages start again
    assert pipeline.status.sensors[Sensor.SEAT].received == received  # counts carry on, as the floor's
    sensor, stamps, accel, gyro = streams[1]
    pipeline.push_columns(*streams[0][1:3])
    assert gyro is not None
    pipeline.push_sensor_columns(sensor, stamps, accel, angular_velocity=gyro)
    assert len(Recorder.built[-1].blocks) >= 25
