"""LivePipeline without ROS: identical chunked and one-at-a-time results, the model equal to the offline
simulation, the metrics equal to the batch ISO 2631-1 metrics, every kind of bad input dropped and counted."""

from __future__ import annotations

import math
import subprocess
import sys
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.comfort.metrics import axis_metrics
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.io.occupant_file import load_model
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.occupant.stepper import simulate_base_acceleration

if TYPE_CHECKING:
    from seated_occupant.live.outputs import Emission

G = 9.80665
T0_NS = 1_700_000_000_000_000_000  # an epoch-like stamp: ns arithmetic must not lose precision


@pytest.fixture(scope="module")
def model():  # type: ignore[no-untyped-def]
    return load_model()


def road_like(n: int, rate: float, seed: int = 3) -> np.ndarray:
    """Band-limited random vertical floor acceleration (m/s^2) with a little fore-aft and lateral motion."""
    rng = np.random.default_rng(seed)
    white = rng.standard_normal((n, 3))
    spectrum = np.fft.rfft(white, axis=0)
    f = np.fft.rfftfreq(n, 1 / rate)
    spectrum *= (1.0 / (1.0 + (f / 8.0) ** 4))[:, None]
    signal = np.fft.irfft(spectrum, n=n, axis=0)
    return signal / signal.std(axis=0) * np.array([0.2, 0.1, 0.8])


def stamps_of(t: np.ndarray) -> np.ndarray:
    return T0_NS + np.round(t * 1e9).astype(np.int64)


def same(a: Emission, b: Emission) -> bool:
    if a.topic != b.topic or a.stamp_ns != b.stamp_ns or a.frame_id != b.frame_id:
        return False
    for x, y in zip(a.payload, b.payload, strict=True):
        if isinstance(x, np.ndarray):
            if not np.array_equal(x, y):
                return False
        elif isinstance(x, tuple) and x and hasattr(x[0], "points"):
            if any(not np.array_equal(m.points, k.points) or m[:3] != k[:3] for m, k in zip(x, y, strict=True)):
                return False
        elif x != y:
            return False
    return True


def messy_input(rate: float = 500.0, seconds: float = 30.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Jittered stamps with every bad input of the issue: NaN, Inf, too large, backwards, duplicate, zero
    stamps, a bridged gap and a long gap."""
    n = int(rate * seconds)
    rng = np.random.default_rng(7)
    t = np.arange(n) / rate + rng.uniform(-0.1, 0.1, n) / rate
    t[n // 2:] += 1.0  # a long gap (restart)
    t[n // 4:] += 0.03  # a bridged gap
    accel = road_like(n, rate)
    accel[:, 2] += G
    stamps = stamps_of(t)
    receive = stamps + 100_000  # 0.1 ms transport delay
    accel[100] = [np.nan, 0, G]
    accel[101] = [0, np.inf, G]
    accel[102] = [0, 0, 2e6]
    stamps[200] = stamps[198]  # backwards
    stamps[301] = stamps[300]  # duplicate
    stamps[400] = 0  # zero stamp: receive time
    stamps[401] = 0
    return stamps, accel, receive


def test_chunked_and_single_sample_input_give_identical_emissions() -> None:
    stamps, accel, receive = messy_input()
    settings = LiveSettings(metrics_period_s=0.2, sth_update_s=2.0, sth_window_s=12.0, sth_resolution_hz=1.0,
                            publish_every_n_samples=3)
    chunked = LivePipeline(settings)
    out_chunks = []
    for chunk in np.array_split(np.arange(stamps.size), 37):
        out_chunks.append(chunked.push_many(stamps[chunk], accel[chunk], receive_ns=receive[chunk]))
    single = LivePipeline(settings)
    out_single = [single.push(int(s), *a, receive_ns=int(r)) for s, a, r in zip(stamps, accel, receive, strict=True)]
    a = [e for o in out_chunks for e in o.emissions]
    b = [e for o in out_single for e in o.emissions]
    assert len(a) == len(b) > 1000
    assert all(same(x, y) for x, y in zip(a, b, strict=True))
    # The live node's way: each sample's own messages handed over first, the rest returned; same sequence.
    early = LivePipeline(settings)
    c: list[Emission] = []
    for s, acc, r in zip(stamps, accel, receive, strict=True):
        rest = early.push(int(s), *acc, receive_ns=int(r), on_sample=c.extend)
        c.extend(rest.emissions)
    assert len(c) == len(b) and all(same(x, y) for x, y in zip(c, b, strict=True))
    assert [e.text for o in out_chunks for e in o.events] == [e.text for o in out_single for e in o.events]
    names = {e.topic.name for e in a}
    assert {"occupant/joint_states", "occupant/sth/curve", "occupant/sth/peak", "occupant/markers",
            "comfort/floor/exposure", "comfort/head/floor_ratio"} <= names
    st = chunked.status
    assert (st.dropped_non_finite, st.dropped_out_of_range, st.dropped_backwards, st.dropped_duplicate) == (2, 1, 1, 1)
    # Bridged: the 30 ms gap, and the hole the three dropped samples 100-102 leave.
    assert st.zero_stamps == 2 and st.gap_restarts == 1 and st.gaps_bridged == 2
    # Where they were: the same list either way, each with the interval before the sample after it.
    assert st.interruptions == single.status.interruptions
    listed = st.interruptions.listed
    assert sorted(i.kind.value for i in listed) == ["gap_bridged", "gap_bridged", "gap_restart"]
    restart = next(i for i in listed if i.kind.value == "gap_restart")
    assert restart.stamp_ns == int(stamps[stamps.size // 2])
    assert restart.length_s == pytest.approx(1.0 + 1 / 500.0, abs=0.3 / 500.0)
    assert st.used == stamps.size - 5
    for e in a:  # never a non-finite number
        for field in e.payload:
            if isinstance(field, (float, np.ndarray)) or (isinstance(field, tuple) and field and
                                                         isinstance(field[0], float)):
                assert np.all(np.isfinite(np.asarray(field, dtype=float)))


@pytest.mark.parametrize("signal", ["sine", "road"])
def test_head_acceleration_equals_the_offline_simulation(model, signal: str) -> None:  # type: ignore[no-untyped-def]
    rate, n = 1000.0, 8000
    t = np.arange(n) / rate
    z = np.sin(2 * math.pi * 4.0 * t) if signal == "sine" else road_like(n, rate)[:, 2]
    pipeline = LivePipeline(LiveSettings(input_kind="acceleration"), model=model)
    out = pipeline.push_many(stamps_of(t), np.column_stack([np.zeros(n), np.zeros(n), z]))
    head = np.array([e.payload.linear[2] for e in out.emissions if e.topic.name == "occupant/head/accel"])
    reference = simulate_base_acceleration(model, t, z).head_vertical_accel
    assert head.shape == reference.shape
    assert np.max(np.abs(head - reference)) < 1e-9 * np.sqrt(np.mean(reference ** 2))


def test_floor_metrics_equal_the_batch_iso_metrics(model) -> None:  # type: ignore[no-untyped-def]
    rate, n = 1000.0, 20000
    t = np.arange(n) / rate
    accel = road_like(n, rate)
    pipeline = LivePipeline(LiveSettings(input_kind="acceleration"), model=model)
    pipeline.push_many(stamps_of(t), accel)
    live = pipeline.metrics()
    assert live is not None
    for i, (axis, weighting) in enumerate((("x", Weighting.WD), ("y", Weighting.WD), ("z", Weighting.WK))):
        batch = axis_metrics(accel[:, i], rate, weighting=weighting)
        floor = live["floor"]
        assert floor.rms[i] == pytest.approx(batch.rms, rel=1e-9), axis
        assert floor.vdv[i] == pytest.approx(batch.vdv, rel=1e-9), axis
        assert floor.mtvv[i] == pytest.approx(batch.mtvv, rel=1e-9), axis
        assert floor.crest_factor[i] == pytest.approx(batch.crest_factor, rel=1e-9), axis
        wf = axis_metrics(accel[:, i], rate, weighting=Weighting.WF)
        assert floor.msdv[i] == pytest.approx(wf.rms * math.sqrt(wf.duration_s), rel=1e-9), axis


def test_mounting_rotation_and_gravity(model) -> None:  # type: ignore[no-untyped-def]
    rate, n = 1000.0, 3000
    t = np.arange(n) / rate
    floor = road_like(n, rate)
    level = LivePipeline(LiveSettings(), model=model).push_many(stamps_of(t), floor + [0, 0, G])
    # Upside down (roll pi) and turned (yaw pi / 2): the sensor reads the floor vector rotated back.
    roll, yaw = math.pi, math.pi / 2
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    sensor = (floor + [0, 0, G]) @ (rz @ rx)  # v_sensor = R^T v_floor, row-wise
    mounted = LivePipeline(LiveSettings(mounting_roll=roll, mounting_yaw=yaw), model=model).push_many(
        stamps_of(t), sensor)
    a = np.array([e.payload.linear for e in level.emissions if e.topic.name == "occupant/head/accel"])
    b = np.array([e.payload.linear for e in mounted.emissions if e.topic.name == "occupant/head/accel"])
    assert np.allclose(a, b, rtol=0, atol=1e-9)


def test_a_shock_that_diverges_restarts_the_occupant_and_outputs_resume(model) -> None:  # type: ignore[no-untyped-def]
    rate, n = 1000.0, 4000
    t = np.arange(n) / rate
    z = 0.5 * np.sin(2 * math.pi * 5 * t)
    z[1000:1010] = 5e4  # a 5000 g shock: the occupant leaves the physical range
    pipeline = LivePipeline(LiveSettings(input_kind="acceleration"), model=model)
    out = pipeline.push_many(stamps_of(t), np.column_stack([np.zeros(n), np.zeros(n), z]))
    assert pipeline.status.divergence_restarts >= 1
    assert any("restarted from equilibrium" in e.text for e in out.events)
    head = [e for e in out.emissions if e.topic.name == "occupant/head/accel"]
    assert len(head) == n and head[-1].stamp_ns == stamps_of(t)[-1]
    assert all(math.isfinite(v) for e in head for v in e.payload.linear)


def test_seat_surface_sensor_gives_seat_metrics_and_no_model_outputs() -> None:
    rate, n = 1000.0, 3000
    t = np.arange(n) / rate
    pipeline = LivePipeline(LiveSettings(sensor_location="seat_surface"))
    out = pipeline.push_many(stamps_of(t), road_like(n, rate) + [0, 0, G])
    names = {e.topic.name for e in out.emissions}
    assert "comfort/seat/rms" in names and "comfort/seat/exposure" in names
    assert not any(name.startswith("occupant/") or "head" in name for name in names)
    assert pipeline.model is None and "seat surface" in pipeline.status.model


def test_schedules_run_on_stamp_time_and_runtime_changes_apply() -> None:
    rate, n = 200.0, 2000  # 10 s
    t = np.arange(n) / rate
    pipeline = LivePipeline(LiveSettings(metrics_period_s=1.0, marker_period_s=0.5))
    out = pipeline.push_many(stamps_of(t), road_like(n, rate) + [0, 0, G])
    markers = [e.stamp_ns for e in out.emissions if e.topic.name == "occupant/markers"]
    assert np.all(np.diff(markers) == 500_000_000)
    assert any("below 270 Hz" in e.text for e in out.events)
    pipeline.update_settings(marker_period_s=0.1)
    more = pipeline.push_many(stamps_of(t + 10.0), road_like(n, rate) + [0, 0, G])
    markers = [e.stamp_ns for e in more.emissions if e.topic.name == "occupant/markers"]
    assert np.all(np.diff(markers) == 100_000_000)
    with pytest.raises(ValueError, match="max_gap_s.*read-only"):
        pipeline.update_settings(max_gap_s=0.5)
    with pytest.raises(ValueError, match="metrics_period_s.*out of range"):
        pipeline.update_settings(metrics_period_s=-1.0)


def test_reset_returns_to_equilibrium_and_zeroes_the_metrics(model) -> None:  # type: ignore[no-untyped-def]
    rate, n = 1000.0, 3000
    t = np.arange(n) / rate
    pipeline = LivePipeline(LiveSettings(input_kind="acceleration"), model=model)
    pipeline.push_many(stamps_of(t), road_like(n, rate))
    assert pipeline.metrics() is not None
    pipeline.reset()
    assert pipeline.metrics() is None and pipeline.status.resets == 1
    out = pipeline.push(int(stamps_of(t)[-1]) + 1_000_000, 0.0, 0.0, 0.0)
    joint = next(e for e in out.emissions if e.topic.name == "occupant/joint_states")
    assert np.allclose(joint.payload.position, model.equilibrium.q) and not joint.payload.velocity.any()


def test_live_package_imports_no_ros() -> None:
    code = ("import sys\nimport seated_occupant.live.pipeline, seated_occupant.live.topics\n"
            "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in ('rclpy', 'rosidl_runtime_py', "
            "'std_msgs', 'sensor_msgs', 'geometry_msgs', 'rosbags'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert out.stdout.strip() == ""


def test_an_input_rate_too_low_for_the_metrics_is_an_error_not_a_crash(model) -> None:  # type: ignore[no-untyped-def]
    rate, n = 30.0, 300  # the STH band reaches 20 Hz, above this Nyquist frequency
    t = np.arange(n) / rate
    pipeline = LivePipeline(LiveSettings(input_kind="acceleration"), model=model)
    out = pipeline.push_many(stamps_of(t), road_like(n, rate))
    assert any(e.level.name == "ERROR" and "no comfort metrics" in e.text for e in out.events)
    assert pipeline.status.metrics.startswith("no comfort metrics") and pipeline.metrics() is None
    assert sum(e.topic.name == "occupant/head/accel" for e in out.emissions) == n  # the model still runs


def test_metrics_carry_each_axis_over_the_whole_record_across_a_restart() -> None:
    stamps, accel, receive = messy_input()
    pipeline = LivePipeline(LiveSettings())
    pipeline.push_many(stamps, accel, receive_ns=receive)
    assert pipeline.status.gap_restarts == 1
    metrics = pipeline.metrics()
    assert metrics is not None
    for name, location in metrics.items():
        axes = "xyz" if name == "floor" else "xz"
        assert "".join(sorted(location.axes)) == axes
        for axis in axes:
            i, whole = "xyz".index(axis), location.axes[axis]
            assert whole.rms == pytest.approx(location.rms[i], rel=1e-12)
            assert whole.vdv == pytest.approx(location.vdv[i], rel=1e-12)
            assert whole.mtvv == pytest.approx(location.mtvv[i], rel=1e-12)
            assert whole.duration_s == pytest.approx(location.exposure_s, rel=1e-12)
    sickness = metrics["floor"].motion_sickness
    assert sickness is not None and sickness.msdv == pytest.approx(metrics["floor"].msdv[2], rel=1e-12)
    assert metrics["head"].motion_sickness is None and metrics["trunk"].motion_sickness is None
    import pickle

    copy = pickle.loads(pickle.dumps(metrics))  # worker processes hand metrics back (weightings by name)
    assert copy["floor"].axes["z"] == metrics["floor"].axes["z"] and copy["floor"].rms == metrics["floor"].rms


@pytest.mark.parametrize("method", ["linear", "exponential"])
def test_comfort_stage_current_values_are_the_metrics_bit_for_bit(method: str) -> None:
    """The numbers emitted every metrics period (ComfortStage.current) are metrics()'s, to the last bit,
    before tau (None), within a segment and over doses carried across a restart."""
    from seated_occupant.live.comfort_stage import COLUMNS, ComfortStage

    rate = 400.0
    stage = ComfortStage(LiveSettings(running_rms_method=method), rate, "floor")
    rng = np.random.default_rng(5)
    n = 6000
    t = np.arange(n) / rate + rng.uniform(-0.2, 0.2, n) / rate
    rows = rng.standard_normal((n, len(COLUMNS))) * np.linspace(0.1, 2.0, len(COLUMNS))
    rows[:, 2] += G
    checked = 0
    for k, part in enumerate(np.array_split(np.arange(n), 60)):
        if k == 35:
            stage.restart()
            t = t + 5.0
        stage.push_many(t[part], rows[part])
        full, quick = stage.metrics(), stage.current()
        if full is None:
            assert quick is None
            continue
        assert quick is not None and quick.keys() == full.keys()
        for location, m in full.items():
            q = quick[location]
            assert q[:7] == m[:7]  # rms, running_rms, mtvv, vdv, crest_factor, msdv, exposure_s: equal floats
            assert q.axes == {} and q.motion_sickness is None
        checked += 1
    assert checked > 40
