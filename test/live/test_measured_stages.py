"""The measured-motion stages fed merged blocks built here from synthetic sensors with known truth: SEAT against
the cushion transfer and the floor spectrum, the transmissibilities against the transfers, the 12-axis overall
total value against the weightings' analog definitions, chunking independence, a silent sensor, the messages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.comfort.axes import Axis, RotationAxis
from seated_occupant.comfort.locations import COMFORT_TABLE, ComfortPoint
from seated_occupant.comfort.seat_factor import DEFAULT_MIN_FLOOR_RMS_MPS2
from seated_occupant.comfort.transfer_paths import MeasuredPath
from seated_occupant.comfort.weighting import analog_response
from seated_occupant.live import measured_emission
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.measured_comfort_stage import MeasuredComfortStage
from seated_occupant.live.measured_emission import MeasuredEmitter
from seated_occupant.live.measured_pair_stages import MeasuredTransferStage, SeatFactorStage
from seated_occupant.live.measured_pairs import fir_filter
from seated_occupant.live.measured_stages import MEASURED_STAGES, MeasuredContext
from seated_occupant.live.parameters import PARAMETERS, LiveSettings
from seated_occupant.synthetic import signals
from seated_occupant.synthetic.sensors import (
    CUSHION,
    SdofTransfer,
    SensorSpec,
    SyntheticSensor,
    expected_seat_factor,
    synthetic_sensors,
)

FS = 1000.0
HEAD_RATE = 200.0
DURATION_S = 120.0
HEAD_TRANSFER = SdofTransfer(5.0, 0.3)  # a stand-in for the occupant's STH: a known truth for floor_to_head
SETTINGS = LiveSettings()
START_NS = 1_000_000_000
MEMS = 100e-6 * 9.80665


def _blocks(records: dict[Sensor, tuple[float, np.ndarray, np.ndarray | None]], block_ns: int = MERGE_BLOCK_NS,
            absent: dict[Sensor, tuple[float, float]] | None = None) -> list[MeasuredBlock]:
    """Merged blocks of ``block_ns`` from per-sensor (rate, accel (n, 3), angular_accel) records starting at
    START_NS; ``absent``: a sensor left out of the blocks in [t0, t1) s (silent)."""
    end = max(START_NS + round(rows.shape[0] / rate * 1e9) for rate, rows, _ in records.values())
    out = []
    for start in range(START_NS, end, block_ns):
        sensors = {}
        for sensor, (rate, rows, angular) in records.items():
            t0, t1 = (start - START_NS) * 1e-9, (start + block_ns - START_NS) * 1e-9
            gap = (absent or {}).get(sensor)
            if gap is not None and gap[0] <= t0 < gap[1]:
                continue
            first, last = math.ceil(t0 * rate - 1e-9), math.ceil(t1 * rate - 1e-9)
            last = min(last, rows.shape[0])
            if last <= first:
                continue
            sensors[sensor] = SensorBlock(rate, START_NS + round(first / rate * 1e9), rows[first:last],
                                          None if angular is None else angular[first:last],
                                          restarted=gap is not None and t0 >= gap[1] and t0 - gap[1] < block_ns * 1e-9)
        out.append(MeasuredBlock(start, start + block_ns, sensors))
    return out


@pytest.fixture(scope="module")
def rig() -> dict[str, object]:
    rng = np.random.default_rng(18)
    floor = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=DURATION_S, rate_hz=FS, rng=rng)
    f = np.fft.rfftfreq(floor.acceleration.size, 1 / FS)
    head_z = np.fft.irfft(np.fft.rfft(floor.acceleration) * HEAD_TRANSFER.response(f), floor.acceleration.size)
    sensors = synthetic_sensors(floor, rng=rng, head_acceleration=head_z, seat_rotation_rms=(0.5, 0.4, 0.3),
                                sensors={SyntheticSensor.SEAT: SensorSpec(FS, MEMS, math.radians(0.005)),
                                         SyntheticSensor.FEET: SensorSpec(FS, MEMS),
                                         SyntheticSensor.HEAD: SensorSpec(HEAD_RATE, 1.5 * MEMS)})
    floor_rows = np.column_stack([np.zeros_like(floor.acceleration)] * 2 + [floor.acceleration])
    seat = sensors[SyntheticSensor.SEAT]
    records = {Sensor.FLOOR: (FS, floor_rows, None),
               Sensor.SEAT: (FS, seat.acceleration, seat.true_angular_acceleration),
               Sensor.FEET: (FS, sensors[SyntheticSensor.FEET].acceleration, None),
               Sensor.HEAD: (HEAD_RATE, sensors[SyntheticSensor.HEAD].acceleration, None)}
    return {"floor": floor.acceleration, "records": records}


def _run(stage: object, blocks: list[MeasuredBlock], stamp_every: int = 10) -> list[object]:
    snapshots = []
    for k, block in enumerate(blocks):
        stage.push_block(block)  # type: ignore[attr-defined]
        if (k + 1) % stamp_every == 0:
            snapshot = stage.snapshot(block.end_ns, SETTINGS)  # type: ignore[attr-defined]
            if snapshot is not None:
                snapshots.append(snapshot)
    return snapshots


def test_seat_factor_within_two_percent_of_the_cushion_and_floor_spectrum(rig) -> None:
    stage = SeatFactorStage(SETTINGS)
    last = _run(stage, _blocks(rig["records"]))[-1].seat
    expected = expected_seat_factor(rig["floor"], FS, CUSHION)
    assert last.seat(Axis.Z) == pytest.approx(expected, rel=0.02)
    assert last.seat(Axis.Z, windowed=True) == pytest.approx(expected, rel=0.06)  # a 60 s window: +-4 % scatter
    assert last.seat(Axis.X) is None and last.seat(Axis.Y) is None  # the floor does not move on x, y
    z = next(v for v in last.cumulative if v.axis is Axis.Z)
    assert z.vdv_ratio == pytest.approx(expected, rel=0.05)  # Gaussian-like input: VDV ratio ~ SEAT


def test_min_floor_rms_parameter_defaults_to_the_seat_factor_constant() -> None:
    assert PARAMETERS["seat_min_floor_rms_mps2"].default == DEFAULT_MIN_FLOOR_RMS_MPS2


def test_transmissibilities_against_the_transfers(rig) -> None:
    sensors = frozenset({Sensor.FLOOR, Sensor.SEAT, Sensor.HEAD})
    stage = MeasuredTransferStage(SETTINGS, sensors, keep_records=True)
    last = _run(stage, _blocks(rig["records"]), stamp_every=50)[-1]
    assert set(last.paths) == set(MeasuredPath)
    truth = {MeasuredPath.FLOOR_TO_SEAT: CUSHION.response,
             MeasuredPath.FLOOR_TO_HEAD: HEAD_TRANSFER.response,
             MeasuredPath.SEAT_TO_HEAD: lambda f: HEAD_TRANSFER.response(f) / CUSHION.response(f)}
    for path, transfer in last.paths.items():
        assert transfer.rate_hz == (FS if path is MeasuredPath.FLOOR_TO_SEAT else HEAD_RATE)
        f, gain = transfer.curve[0], transfer.curve[1]
        assert f.size > 40 and f.min() >= SETTINGS.sth_band_low_hz and f.max() <= SETTINGS.sth_band_high_hz
        assert np.all(transfer.curve[3] > SETTINGS.sth_coherence_threshold)
        np.testing.assert_allclose(gain, np.abs(truth[path](f)), rtol=0.05, err_msg=path.value)
        whole = transfer.whole_record
        assert whole is not None
        keep = whole.coherent_mask()
        np.testing.assert_allclose(np.abs(whole.h1[keep]), np.abs(truth[path](whole.frequencies_hz[keep])), rtol=0.04)
        assert transfer.peak is not None


def test_overall_total_value_of_twelve_axes_against_the_analog_weightings() -> None:
    """Seat x, y, z, rx, ry, rz, backrest x, y, z and feet x, y, z, each an independent flat multisine of unit
    r.m.s. over 0.5-20 Hz: a_w from the analog weighting on the realised spectrum, a_v = sqrt(sum (k a_w)^2)."""
    rng = np.random.default_rng(2631)
    n = int(60 * FS)
    f = np.fft.rfftfreq(n, 1 / FS)
    axes = [(row.point, row.axis) for row in COMFORT_TABLE if row.point is not ComfortPoint.FLOOR]
    assert len(axes) == 12
    signals12, expected_sq = {}, 0.0
    for point, axis in axes:
        x = signals.band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=60, rate_hz=FS, rng=rng)
        signals12[point, axis] = x.acceleration
        row = next(r for r in COMFORT_TABLE if r.point is point and r.axis is axis)
        spectrum = np.abs(np.fft.rfft(x.acceleration)) ** 2
        a_w = math.sqrt(float(np.sum(spectrum * np.abs(analog_response(row.weighting, f)) ** 2) / np.sum(spectrum)))
        expected_sq += (row.k * a_w) ** 2

    def rows(point: ComfortPoint, names: tuple[Axis, ...] | tuple[RotationAxis, ...]) -> np.ndarray:
        return np.column_stack([signals12[point, a] for a in names])
    records = {Sensor.FLOOR: (FS, np.zeros((n, 3)), None),
               Sensor.SEAT: (FS, rows(ComfortPoint.SEAT, tuple(Axis)), rows(ComfortPoint.SEAT_ROTATION,
                                                                            tuple(RotationAxis))),
               Sensor.BACKREST: (FS, rows(ComfortPoint.BACKREST, tuple(Axis)), None),
               Sensor.FEET: (FS, rows(ComfortPoint.FEET, tuple(Axis)), None)}
    stage = MeasuredComfortStage(SETTINGS, frozenset(records))
    snapshot = _run(stage, _blocks(records, block_ns=10 * MERGE_BLOCK_NS), stamp_every=60)[-1]
    assert snapshot.overall is not None
    assert [p.point for p in snapshot.overall.points] == [ComfortPoint.SEAT, ComfortPoint.SEAT_ROTATION,
                                                          ComfortPoint.BACKREST, ComfortPoint.FEET]
    assert snapshot.overall.total_value == pytest.approx(math.sqrt(expected_sq), rel=0.01)
    assert snapshot.reactions == snapshot.overall.reactions and snapshot.exposure is not None


def test_one_block_or_many_give_the_same_values(rig) -> None:
    records = rig["records"]
    sensors = frozenset(records)
    every = []
    for block_ns in (MERGE_BLOCK_NS, 600 * MERGE_BLOCK_NS):
        blocks = _blocks(records, block_ns=block_ns)
        stages = [MeasuredComfortStage(SETTINGS, sensors), SeatFactorStage(SETTINGS),
                  MeasuredTransferStage(SETTINGS, sensors, keep_records=True)]
        for block in blocks:
            for stage in stages:
                stage.push_block(block)
        comfort = stages[0].snapshot(blocks[-1].end_ns, SETTINGS)
        seat = stages[1].snapshot(blocks[-1].end_ns, SETTINGS)
        stages[2].snapshot(0, SETTINGS)
        transfer = stages[2].snapshot(blocks[-1].end_ns, SETTINGS)
        every.append((comfort, seat, transfer))
    (c1, s1, t1), (c2, s2, t2) = every
    assert c1.overall.total_value == pytest.approx(c2.overall.total_value, rel=1e-12)
    for location in c1.metrics:
        np.testing.assert_allclose(c1.metrics[location].vdv, c2.metrics[location].vdv, rtol=1e-12)
    assert s1.seat.seat(Axis.Z) == pytest.approx(s2.seat.seat(Axis.Z), rel=1e-12)
    for path in t1.paths:
        np.testing.assert_allclose(t1.paths[path].curve, t2.paths[path].curve, rtol=1e-9, atol=1e-12)


def test_a_silent_sensor_pauses_only_its_own_outputs(rig) -> None:
    records = rig["records"]
    sensors = frozenset(records)
    blocks = _blocks(records, absent={Sensor.HEAD: (30.0, 60.0), Sensor.FEET: (30.0, 60.0)})
    comfort, transfer = MeasuredComfortStage(SETTINGS, sensors), MeasuredTransferStage(SETTINGS, sensors)
    seen = {}
    for block in blocks:
        comfort.push_block(block)
        transfer.push_block(block)
        t = round((block.end_ns - START_NS) * 1e-9, 6)
        if t in (30.0, 59.0, 119.0):
            seen[t] = comfort.snapshot(block.end_ns, SETTINGS)
            transfer.snapshot(block.end_ns - 10**10, SETTINGS)
            seen[t, "sth"] = transfer.snapshot(block.end_ns + 10**10, SETTINGS)
    held, during, after = seen[30.0], seen[59.0], seen[119.0]
    assert during.metrics["feet"] == held.metrics["feet"]  # nothing added while silent
    assert during.metrics["seat"].exposure_s == pytest.approx(held.metrics["seat"].exposure_s + 29.0)
    assert after.metrics["feet"].exposure_s == pytest.approx(89.0, abs=0.01)  # 0-30 s and 60-119 s: not the silence
    paused = seen[59.0, "sth"].paths
    assert MeasuredPath.FLOOR_TO_SEAT in paused
    assert paused[MeasuredPath.FLOOR_TO_HEAD].window.stop_time_s == \
        seen[30.0, "sth"].paths[MeasuredPath.FLOOR_TO_HEAD].window.stop_time_s
    assert seen[119.0, "sth"].paths[MeasuredPath.FLOOR_TO_HEAD].window.stop_time_s <= 60.0  # restarted at 60 s


def test_messages_and_topics(rig) -> None:
    records = rig["records"]
    sensors = frozenset(records)
    emitter = MeasuredEmitter(SETTINGS, sensors)
    names = [t.name for t in emitter.topics]
    assert "comfort/overall/total_value" in names and "comfort/seat/seat_factor" in names
    assert "transmissibility/seat_to_head/curve" in names and "comfort/floor/total_value" not in names
    assert MeasuredEmitter(SETTINGS).topics == ()  # no extra sensor configured: no new topic
    blocks = _blocks(records)
    # The model check needs the occupant model (its own tests run it): these are the stages of the measurement.
    stages = [spec.build(MeasuredContext(SETTINGS, sensors, None)) for spec in MEASURED_STAGES
              if spec.applies(sensors) and spec.name != "model_check"]
    emissions, events = [], []
    for block in blocks:
        for stage in stages:
            stage.push_block(block)
    for stage in stages:
        stage.snapshot(0, SETTINGS)
        snapshot = stage.snapshot(blocks[-1].end_ns, SETTINGS)
        assert emitter.emit(snapshot, emissions, events)
    by_topic = {e.topic.name: e.payload for e in emissions}
    assert set(by_topic) <= set(names)
    seat = by_topic["comfort/seat/seat_factor"]
    assert math.isnan(seat.x) and math.isnan(seat.y) and 0.5 < seat.z < 1.2
    overall = by_topic["comfort/overall/total_value"]
    assert overall.z == 3.0  # seat, seat rotation and feet: the head is not a comfort point
    assert "comfort/head_measured/rms" in by_topic and "comfort/seat_rotation/rms" in by_topic
    assert "transmissibility/floor_to_head/peak" in by_topic


def test_topic_table_in_the_docs() -> None:
    text = (Path(__file__).parents[2] / "docs" / "ros_interface.md").read_text()
    assert measured_emission.markdown_table() in text


def test_through_the_pipeline_the_measured_topics_carry_seat_and_the_total_values(rig) -> None:
    """Floor, seat and head pushed into LivePipeline in 0.2 s chunks (floor first; within sensor_timeout_s):
    SEAT within 2 % on the published topic, the total values published, and only the pipeline's own topics."""
    from seated_occupant.live.measured_snapshots import MeasuredSeatSnapshot
    from seated_occupant.live.pipeline import LivePipeline

    settings = LiveSettings(input_kind="acceleration", seat_input_type="imu", seat_input_kind="acceleration",
                            head_input_type="imu", head_input_kind="acceleration", metrics_period_s=1.0)
    pipeline = LivePipeline(settings)
    records = rig["records"]
    names = {t.name for t in pipeline.topics}
    assert {"comfort/seat/seat_factor", "comfort/overall/total_value", "transmissibility/floor_to_head/curve"} <= names
    published: dict[str, list[object]] = {}
    t0 = 1_700_000_000_000_000_000
    for chunk in range(int(DURATION_S * 5)):
        for sensor in (Sensor.FLOOR, Sensor.SEAT, Sensor.HEAD):
            rate, rows, _ = records[sensor]
            k = np.arange(round(chunk * rate / 5), round((chunk + 1) * rate / 5))
            stamps = t0 + np.round(k / rate * 1e9).astype(np.int64)
            out = (pipeline.push_columns(stamps, rows[k]) if sensor is Sensor.FLOOR else
                   pipeline.push_sensor_columns(sensor, stamps, rows[k]))
            for emission in out.emissions:
                published.setdefault(emission.topic.name, []).append(emission.payload)
    assert set(published) <= names
    seat = published["comfort/seat/seat_factor"][-1]
    assert seat.z == pytest.approx(expected_seat_factor(rig["floor"], FS, CUSHION), rel=0.02)
    assert math.isnan(seat.x) and math.isnan(seat.y)
    overall = published["comfort/overall/total_value"][-1]
    points = published["comfort/seat/total_value"][-1]
    assert overall.x == pytest.approx(points.x) and overall.z == 1.0  # seat alone (no gyro given: no rotation)
    assert "comfort/seat/exposure" in published and "comfort/head_measured/rms" in published
    assert "transmissibility/floor_to_head/peak" in published
    assert pipeline.latest(MeasuredSeatSnapshot) is not None
    # What process's report takes from the same run (offline.measured_report).
    from seated_occupant.offline.measured_report import MEASURED_KEYS, location_entries, report_blocks

    assert set(location_entries(pipeline.measured_stages, 8 * 3600.0)) == {"seat", "head_measured"}
    assert tuple(report_blocks(pipeline.latest)) == MEASURED_KEYS


def test_the_floor_stands_in_for_the_seat_surface_only_without_a_seat_sensor(rig) -> None:
    records = {s: r for s, r in rig["records"].items() if s in (Sensor.FLOOR, Sensor.FEET)}
    stage = MeasuredComfortStage(SETTINGS, frozenset(records))
    snapshot = _run(stage, _blocks(records))[-1]
    assert [p.point for p in snapshot.overall.points] == [ComfortPoint.FEET, ComfortPoint.FLOOR]
    assert snapshot.exposure is None  # health stays with the floor stage (comfort/floor/exposure)
    floor = snapshot.overall.point(ComfortPoint.FLOOR)
    assert floor is not None and floor.value == pytest.approx(snapshot.metrics["floor"].rms[2])  # z alone moves
    emissions: list = []
    MeasuredEmitter(SETTINGS, frozenset(records)).emit(snapshot, emissions, [])
    names = {e.topic.name for e in emissions}
    assert "comfort/floor/total_value" in names and "comfort/floor/rms" not in names  # the floor stage's own


def test_rates_not_in_an_integer_ratio_give_no_path_and_say_why() -> None:
    from seated_occupant.offline.measured_report import stage_notes

    n = 3000
    records = {Sensor.FLOOR: (FS, np.zeros((n, 3)), None), Sensor.HEAD: (300.0, np.zeros((900, 3)), None)}
    stage = MeasuredTransferStage(SETTINGS, frozenset(records))
    for block in _blocks(records):
        stage.push_block(block)
    assert stage.snapshot(0, SETTINGS) is None and stage.snapshot(10**12, SETTINGS) is None
    (note,) = stage_notes([stage])
    assert "floor to head" in note and "integer ratio" in note and "1000" in note and "300" in note


def test_the_decimators_fir_is_scipys_lfilter_bit_for_bit() -> None:
    import scipy.signal

    taps = scipy.signal.firwin(241, 80.0, fs=1000.0, window=("kaiser", 5.65))
    rng = np.random.default_rng(3)
    state = expected_state = np.zeros((240, 3))
    for n in (100, 1, 7, 300, 100, 250):  # blocks shorter and longer than the filter
        rows = rng.standard_normal((n, 3))
        expected, expected_state = scipy.signal.lfilter(taps, [1.0], rows, axis=0, zi=expected_state)
        got, state = fir_filter(taps, rows, state)
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_array_equal(state, expected_state)
