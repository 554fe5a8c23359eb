"""ISO 2631-1 metrics against analytic values of sines and bursts, and streaming against batch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from seated_occupant.comfort.metrics import (
    ChannelSpec,
    RunningRmsMethod,
    WeightedMetricsStream,
    axis_metrics,
    crest_factor,
    motion_sickness_dose_value,
    mtvv,
    peak,
    running_rms,
    vibration_dose_value,
    weighted_rms,
)
from seated_occupant.comfort.weighting import Weighting, analog_response, design_weighting
from seated_occupant.errors import InputSignalError, ParameterError


def _sine(amplitude: float, f_hz: float, fs: float, duration_s: float, phase: float = 0.0) -> np.ndarray:
    return amplitude * np.sin(2 * np.pi * f_hz * np.arange(int(round(duration_s * fs))) / fs + phase)


# --- metric definitions on given (already weighted) signals -------------------------------------------

@pytest.mark.parametrize(("fs", "f_hz", "duration_s"), [(100.0, 2.5, 10.0), (1000.0, 5.0, 30.0), (500.0, 12.5, 4.0)])
def test_sine_metrics_are_analytic(fs: float, f_hz: float, duration_s: float) -> None:
    amplitude = 1.7
    x = _sine(amplitude, f_hz, fs, duration_s)
    assert weighted_rms(x) == pytest.approx(amplitude / math.sqrt(2), rel=1e-9)
    assert vibration_dose_value(x, fs) == pytest.approx(amplitude * (3 * duration_s / 8) ** 0.25, rel=1e-9)
    assert crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-6)  # samples hit the crests here
    assert peak(x) == pytest.approx(amplitude, rel=1e-9)
    assert motion_sickness_dose_value(x, fs) == pytest.approx(amplitude * math.sqrt(duration_s / 2), rel=1e-9)
    # Whole cycles in every 1 s window: the linear running r.m.s. is exactly the r.m.s. once full.
    assert mtvv(x, fs) == pytest.approx(amplitude / math.sqrt(2), rel=1e-9)


def _burst(amplitude: float, f_hz: float, fs: float, start_s: float, stop_s: float, total_s: float) -> np.ndarray:
    t = np.arange(int(round(total_s * fs))) / fs
    inside = (t >= start_s) & (t < stop_s)
    return np.where(inside, amplitude * np.sin(2 * np.pi * f_hz * (t - start_s)), 0.0)


def _burst_linear_reference(t: np.ndarray, amplitude: float, f_hz: float, start: float, stop: float) -> np.ndarray:
    def energy(u: np.ndarray) -> np.ndarray:  # integral of a^2 from the burst start to u
        v = np.clip(u, start, stop) - start
        return amplitude**2 * (v / 2 - np.sin(4 * np.pi * f_hz * v) / (8 * np.pi * f_hz))

    return np.sqrt(np.maximum(energy(t) - energy(t - 1.0), 0.0))  # tau = 1 s


def _burst_exponential_reference(t: np.ndarray, amplitude: float, f_hz: float, start: float, stop: float) -> np.ndarray:
    omega = 4 * np.pi * f_hz  # sin^2 = (1 - cos(omega v)) / 2

    def inside(s: np.ndarray) -> np.ndarray:  # (1/tau) int_0^s a^2(v) e^{(v-s)/tau} dv, tau = 1
        cos_part = (np.cos(omega * s) + omega * np.sin(omega * s) - np.exp(-s)) / (1 + omega**2)
        return amplitude**2 / 2 * (1 - np.exp(-s)) - amplitude**2 / 2 * cos_part

    s = np.clip(t, start, stop) - start
    mean_square = np.where(t < start, 0.0, inside(s)) * np.exp(-np.clip(t - stop, 0.0, None))
    return np.sqrt(np.maximum(mean_square, 0.0))


@pytest.mark.parametrize("method", list(RunningRmsMethod))
def test_running_rms_of_a_sine_burst(method: RunningRmsMethod) -> None:
    fs, f_hz, amplitude, start, stop = 2000.0, 4.0, 2.0, 2.0, 5.0
    x = _burst(amplitude, f_hz, fs, start, stop, 9.0)
    t = (np.arange(x.size) + 1) / fs  # the value at sample n covers samples up to and including n
    reference = (_burst_linear_reference if method is RunningRmsMethod.LINEAR else _burst_exponential_reference)(
        t, amplitude, f_hz, start, stop)
    running = running_rms(x, fs, method=method)
    # Discrete sums against continuous integrals: O(1/fs) of the amplitude.
    np.testing.assert_allclose(running, reference, atol=3e-3 * amplitude)
    if method is RunningRmsMethod.LINEAR:
        assert mtvv(x, fs) == pytest.approx(amplitude / math.sqrt(2), rel=1e-3)


def test_flags_for_a_short_burst_in_a_quiet_record() -> None:
    fs, amplitude = 500.0, 1.0
    x = _burst(amplitude, 5.0, fs, 50.0, 51.0, 100.0)
    m = axis_metrics(x, fs, weighting=None)
    # Analytic: a_w = A/sqrt(2) sqrt(1/100); MTVV = A/sqrt(2); VDV = A (3/8)^(1/4).
    assert m.mtvv_ratio == pytest.approx(10.0, rel=1e-3)
    assert m.vdv_ratio == pytest.approx((3 / 8) ** 0.25 / (0.1 / math.sqrt(2) * 100**0.25), rel=1e-3)
    assert m.additional_methods_apply and len(m.additional_methods_reasons) == 3  # crest factor 14 > 9 too
    steady = axis_metrics(_sine(amplitude, 5.0, fs, 100.0), fs, weighting=None)
    assert not steady.additional_methods_apply


# --- weighted end to end ---------------------------------------------------------------------------------

@pytest.mark.parametrize(("weighting", "fs", "f_hz"), [(Weighting.WK, 1000.0, 5.0), (Weighting.WD, 200.0, 1.0),
                                                     (Weighting.WK, 50.0, 12.0), (Weighting.WB, 100.0, 8.0)])
def test_weighted_sine_end_to_end(weighting: Weighting, fs: float, f_hz: float) -> None:
    amplitude, settle, measured = 1.3, 10.0, 40.0
    x = 9.81 + _sine(amplitude, f_hz, fs, settle + measured, phase=0.3)
    m = axis_metrics(x, fs, weighting=weighting, settle_s=settle)
    gain = abs(analog_response(weighting, f_hz))
    assert m.duration_s == pytest.approx(measured)
    assert m.rms == pytest.approx(gain * amplitude / math.sqrt(2), rel=0.02)
    assert m.vdv == pytest.approx(gain * amplitude * (3 * measured / 8) ** 0.25, rel=0.02)
    assert m.crest_factor == pytest.approx(math.sqrt(2), rel=0.01)
    assert m.mtvv == pytest.approx(m.rms, rel=0.01)
    assert m.unweighted_mean == pytest.approx(9.81, abs=1e-3)
    assert m.unweighted_rms_about_mean == pytest.approx(amplitude / math.sqrt(2), rel=1e-3)


@pytest.mark.parametrize(("fs", "f_hz"), [(50.0, 0.2), (10.0, 0.125)])
def test_msdv_of_a_sine(fs: float, f_hz: float) -> None:
    amplitude, settle, measured = 0.8, 60.0, 400.0
    m = axis_metrics(_sine(amplitude, f_hz, fs, settle + measured), fs, weighting=Weighting.WF, settle_s=settle)
    expected = abs(analog_response(Weighting.WF, f_hz)) * amplitude * math.sqrt(measured / 2)
    assert m.msdv == pytest.approx(expected, rel=0.01)
    with pytest.raises(ParameterError, match="MSDV is defined with Wf"):
        _ = axis_metrics(_sine(1.0, 5.0, 100.0, 5.0), 100.0, weighting=Weighting.WK).msdv


def test_gravity_offset_does_not_change_weighted_metrics() -> None:
    fs = 400.0
    rng = np.random.default_rng(5)
    vibration = rng.normal(scale=0.5, size=int(30 * fs))
    for weighting in (Weighting.WK, Weighting.WD, Weighting.WF):
        plain = axis_metrics(vibration, fs, weighting=weighting)
        shifted = axis_metrics(vibration + 9.81, fs, weighting=weighting)
        for name in ("rms", "mtvv", "vdv", "peak", "crest_factor"):
            # Only filter round-off of the offset differs (Wf, poles nearest z = 1, about 1e-9).
            assert getattr(shifted, name) == pytest.approx(getattr(plain, name), rel=1e-7), (weighting, name)


# --- start-up: no weighted spike from the first sample or a gravity offset ---------------------------------

def _zero_state_reference(x: np.ndarray, weighting: Weighting, fs: float) -> dict[str, float]:
    """Plain scipy: sosfilt from rest on zero-mean noise, the first second (its start transient) excluded.
    MTVV from windows lying wholly in the rest of the record."""
    w = signal.sosfilt(np.array(design_weighting(weighting, fs).sos), x)[int(fs):]
    cumulative = np.concatenate([[0.0], np.cumsum(w * w)])
    window = int(fs)
    running = np.sqrt((cumulative[window:] - cumulative[:-window]) / window)
    rms = math.sqrt(np.mean(w * w))
    return {"rms": rms, "mtvv": float(running.max()), "vdv_rate": float(np.mean(w**4)) ** 0.25,
            "peak": float(np.abs(w).max())}


def _reviewer_noise() -> tuple[np.ndarray, float]:
    # The reported case: 60 s at 1 kHz of 0.3 N(0, 1), seed 1 (MTVV 0.0515 and MTVV/a_w 2.08 from the first
    # sample's steady state, 0.0347 from rest).
    return 0.3 * np.random.default_rng(1).normal(size=60_000), 1000.0


@pytest.mark.parametrize("weighting", [Weighting.WD, Weighting.WK])
def test_noise_record_has_no_start_up_spike(weighting: Weighting) -> None:
    x, fs = _reviewer_noise()
    reference = _zero_state_reference(x, weighting, fs)
    m = axis_metrics(x, fs, weighting=weighting)
    assert m.mtvv == pytest.approx(reference["mtvv"], rel=0.03)
    assert m.rms == pytest.approx(reference["rms"], rel=0.03)
    assert m.peak == pytest.approx(reference["peak"], rel=0.05)
    assert m.vdv == pytest.approx(reference["vdv_rate"] * m.duration_s**0.25, rel=0.03)
    assert m.mtvv_ratio < 1.5 and not m.additional_methods_apply


@pytest.mark.parametrize("weighting", [Weighting.WD, Weighting.WK, Weighting.WF])
def test_gravity_offset_gives_the_metrics_of_the_noise_alone(weighting: Weighting) -> None:
    x, fs = _reviewer_noise()
    plain = axis_metrics(x, fs, weighting=weighting)
    shifted = axis_metrics(9.81 + x, fs, weighting=weighting)
    for name in ("rms", "mtvv", "vdv", "peak", "crest_factor", "mtvv_ratio", "vdv_ratio"):
        assert getattr(shifted, name) == pytest.approx(getattr(plain, name), rel=1e-6), (weighting, name)
    assert shifted.unweighted_mean == pytest.approx(9.81 + plain.unweighted_mean, abs=1e-12)
    assert shifted.unweighted_rms_about_mean == pytest.approx(plain.unweighted_rms_about_mean, rel=1e-9)


def test_streaming_equals_batch_through_the_start_window() -> None:
    fs = 250.0  # start window: 250 samples
    rng = np.random.default_rng(21)
    data = 0.4 * rng.normal(size=(int(12 * fs), 3)) + [0.0, 0.0, 9.81]
    channels = _three_axis_channels()
    stream = WeightedMetricsStream(fs, channels)
    released, weighted_parts = 0, []
    for start, stop in [(0, 1), (1, 40), (40, 249), (249, 250), (250, 251), (251, 600), (600, 3000)]:
        chunk = data[start:stop]
        expected_rows = stream.released_rows(len(chunk))
        weighted, running = stream.update(chunk)
        assert weighted.shape == running.shape == (expected_rows, 4)
        released += expected_rows
        weighted_parts.append(weighted)
        assert stream.n_samples == stop and stream.pending_samples == stop - released
        if stop >= fs:  # metrics at any point (during the start-up too) = batch of the prefix, bit for bit
            batch = WeightedMetricsStream(fs, channels)
            batch.update(data[:stop], outputs=False)
            batch.flush(outputs=False)
            assert stream.metrics() == batch.metrics()
    assert [len(p) for p in weighted_parts[:3]] == [0, 0, 0] and len(weighted_parts[3]) == 250
    batch = WeightedMetricsStream(fs, channels)
    all_weighted, _ = batch.update(data)
    np.testing.assert_array_equal(np.concatenate(weighted_parts), all_weighted)


def test_short_record_and_flush() -> None:
    fs = 100.0
    x = np.random.default_rng(4).normal(size=180)
    stream = WeightedMetricsStream(fs, [ChannelSpec("z", 0, Weighting.WK)], start_window_s=5.0)
    weighted, _ = stream.update(x)
    assert weighted.shape == (0, 1) and stream.pending_samples == 180 and not stream.started
    before = stream.metrics()  # measures as if flushed, without flushing
    assert not stream.started
    weighted, running = stream.flush()
    assert weighted.shape == running.shape == (180, 1) and stream.started
    assert stream.metrics() == before
    # Reference: scipy from the steady state of the whole (short) record's mean.
    sos = np.array(design_weighting(Weighting.WK, fs).sos)
    reference = signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * np.mean(x))[0]
    np.testing.assert_allclose(weighted[:, 0], reference, atol=1e-12)
    assert before["z"].rms == pytest.approx(math.sqrt(np.mean(reference**2)), rel=1e-12)


def test_update_into_sizes() -> None:
    fs = 100.0
    stream = WeightedMetricsStream(fs, [ChannelSpec("z", 0, Weighting.WK)])
    data = np.random.default_rng(3).normal(size=(300, 1))
    small = np.empty((50, 1))
    assert stream.update_into(np.ascontiguousarray(data[:60]), small, small.copy()) == 0
    with pytest.raises(ParameterError, match=r"weighted output: shape \(50, 1\); need \(110 or more"):
        stream.update_into(np.ascontiguousarray(data[60:110]), small, small.copy())
    big = np.empty((50 + stream.start_window_samples, 1))
    assert stream.update_into(np.ascontiguousarray(data[60:110]), big, big.copy()) == 110
    with pytest.raises(ParameterError, match="both"):  # after the start: the kernel's own shape check
        stream.update_into(np.ascontiguousarray(data[110:120]), big, np.empty((0, 1)))
    with pytest.raises(ParameterError, match=r"running output: shape \(5, 1\); need \(10 or more"):
        stream.update_into(np.ascontiguousarray(data[110:120]), big, np.empty((5, 1)))
    three = WeightedMetricsStream(fs, [ChannelSpec("z", 2, Weighting.WK)], start_window_s=0.0)
    with pytest.raises(InputSignalError, match=r"shape \(10, 2\); expected \(n, 3\)"):
        three.update_into(np.zeros((10, 2)), np.empty((0, 1)), np.empty((0, 1)))
    three.update(np.zeros((10, 3)))
    with pytest.raises(InputSignalError, match=r"shape \(10, 2\); expected \(n, 3\)"):
        three.update_into(np.zeros((10, 2)), np.empty((0, 1)), np.empty((0, 1)))
    assert stream.n_samples == 110 and three.n_samples == 10  # rejected calls changed nothing


def test_constant_record_has_no_weighted_content() -> None:
    m = axis_metrics(np.full(2000, 9.81), 1000.0, weighting=Weighting.WK)
    assert m.rms < 1e-10 and math.isnan(m.crest_factor) and math.isnan(m.mtvv_ratio)
    assert not m.additional_methods_apply
    assert m.unweighted_rms == pytest.approx(9.81) and m.unweighted_rms_about_mean == 0.0


# --- streaming equals batch -------------------------------------------------------------------------------

def _three_axis_channels() -> list[ChannelSpec]:
    return [ChannelSpec("x", 0, Weighting.WD), ChannelSpec("y", 1, Weighting.WD), ChannelSpec("z", 2, Weighting.WK),
            ChannelSpec("z (Wf)", 2, Weighting.WF)]


def test_streaming_equals_batch_in_random_chunks() -> None:
    fs = 250.0
    rng = np.random.default_rng(11)
    data = rng.normal(size=(int(20 * fs), 3)) + [0.0, 0.0, 9.81]
    batch = WeightedMetricsStream(fs, _three_axis_channels(), running_method=RunningRmsMethod.EXPONENTIAL)
    weighted, running = batch.update(data)
    stream = WeightedMetricsStream(fs, _three_axis_channels(), running_method=RunningRmsMethod.EXPONENTIAL)
    edges = np.sort(rng.choice(np.arange(1, data.shape[0]), size=200, replace=False))
    parts = [stream.update(chunk) for chunk in np.split(data, edges)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), weighted)
    np.testing.assert_array_equal(np.concatenate([p[1] for p in parts]), running)
    assert stream.metrics() == batch.metrics()
    assert stream.latest_running_rms == {c.name: running[-1, i] for i, c in enumerate(_three_axis_channels())}


def test_one_hour_streamed_equals_exact_sums() -> None:
    fs, hours = 1000.0, 1.0
    n = int(hours * 3600 * fs)
    rng = np.random.default_rng(2)
    data = np.empty((n, 3))
    data[:, :2] = rng.normal(scale=0.3, size=(n, 2))
    data[:, 2] = 9.81 + rng.normal(scale=0.6, size=n)
    data[n // 3: n // 3 + 2000, 2] += 20.0 * np.sin(np.linspace(0, 20 * np.pi, 2000))  # a shock
    channels = _three_axis_channels()[:3]
    batch = WeightedMetricsStream(fs, channels)
    weighted, _ = batch.update(data)
    stream = WeightedMetricsStream(fs, channels)
    for start in range(0, n, 100):
        stream.update(data[start:start + 100])
    streamed, batched = stream.metrics(), batch.metrics()
    assert streamed == batched
    window = int(fs)
    for c, spec in enumerate(channels):
        w = weighted[:, c]
        # References in extended precision (64-bit mantissa), independent of the kernel's compensation.
        squares = (w * w).astype(np.longdouble)
        overall = math.sqrt(float(np.sum(squares)) / n)
        m = streamed[spec.name]
        tolerance = 1e-9 * overall
        assert abs(m.rms - overall) < tolerance
        vdv = (float(np.sum(squares * squares)) / fs) ** 0.25
        assert abs(m.vdv - vdv) < 1e-9 * vdv
        cumulative = np.concatenate([[0.0], np.cumsum(squares)])
        exact_running = np.sqrt((cumulative[window:] - cumulative[:-window]) / window).astype(np.float64)
        assert abs(m.mtvv - exact_running.max()) < tolerance
        assert m.peak == np.abs(w).max()


# --- bad input --------------------------------------------------------------------------------------------

def test_bad_records() -> None:
    with pytest.raises(InputSignalError, match="non-empty"):
        weighted_rms([])
    with pytest.raises(InputSignalError, match="sample 3 is nan"):
        vibration_dose_value([0.0, 1.0, 2.0, math.nan], 100.0)
    with pytest.raises(InputSignalError, match="too short"):
        axis_metrics(np.ones(99), 100.0, weighting=Weighting.WK)
    with pytest.raises(InputSignalError, match=r"settle time 2 s leaves 0.5 s \(50 samples\) of the 2.5 s record"):
        axis_metrics(np.ones(250), 100.0, weighting=Weighting.WK, settle_s=2.0)
    with pytest.raises(InputSignalError, match=r"settle time 3 s \(300 samples\) is not shorter than the record"):
        axis_metrics(np.ones(250), 100.0, weighting=Weighting.WK, settle_s=3.0)
    with pytest.raises(InputSignalError, match="all samples are zero"):
        crest_factor(np.zeros(10))
    with pytest.raises(ParameterError, match="sample rate"):
        vibration_dose_value([1.0, 2.0], -5.0)


def test_stream_rejects_a_bad_chunk_whole() -> None:
    fs = 100.0
    good = np.random.default_rng(0).normal(size=(300, 3))
    stream = WeightedMetricsStream(fs, _three_axis_channels())
    reference = WeightedMetricsStream(fs, _three_axis_channels())
    stream.update(good[:150])
    reference.update(good[:150])
    bad = good[150:160].copy()
    bad[4, 1] = math.inf
    with pytest.raises(InputSignalError, match=r"row 4 is \[[-0-9.e]+, inf, [-0-9.e]+\]"):
        stream.update(bad)
    stream.update(good[150:])
    reference.update(good[150:])
    assert stream.metrics() == reference.metrics()
    with pytest.raises(InputSignalError, match="shape"):
        stream.update(np.ones((5, 2)))


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"tau_s": 0.0}, "tau_s: 0.0 s"), ({"settle_s": np.float64(-1.0)}, "settle_s: -1.0 s"),
    ({"start_window_s": -1.0}, "start_window_s: -1.0 s"), ({"start_window_s": math.nan}, "start_window_s: nan s"),
])
def test_bad_options(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ParameterError) as caught:
        WeightedMetricsStream(100.0, [ChannelSpec("z", 0, Weighting.WK)], **kwargs)
    assert message in str(caught.value) and "np." not in str(caught.value)
    with pytest.raises(ParameterError, match="unique"):
        WeightedMetricsStream(100.0, [ChannelSpec("z", 0, None), ChannelSpec("z", 1, None)])



@pytest.mark.parametrize("width", [2, 4])
def test_stream_refuses_a_chunk_of_the_wrong_width_before_it_starts(width: int) -> None:
    # Three inputs: a narrower or wider chunk is refused naming its shape (a wider one used to fail inside
    # the start window with a numpy broadcasting error).
    stream = WeightedMetricsStream(250.0, _three_axis_channels())
    with pytest.raises(InputSignalError, match=rf"shape \(10, {width}\); expected \(n, 3\)"):
        stream.update(np.zeros((10, width)))
    assert stream.n_samples == 0


def test_metrics_over_segments_equal_those_of_the_joined_record() -> None:
    from seated_occupant.comfort.metrics import AxisMetrics

    fs = 200.0
    first = np.random.default_rng(3).normal(0.5, 1.0, 800)
    second = 3.0 * np.sin(2 * math.pi * 2.0 * np.arange(1200) / fs) - 1.0
    joined = np.concatenate([first, second])
    parts = [axis_metrics(first, fs, weighting=None), axis_metrics(second, fs, weighting=None)]
    whole = AxisMetrics.over_segments(parts)
    assert whole.n_samples == joined.size and whole.duration_s == pytest.approx(joined.size / fs)
    assert whole.rms == pytest.approx(np.sqrt(np.mean(joined ** 2)), rel=1e-9)
    assert whole.vdv == pytest.approx((np.sum(joined ** 4) / fs) ** 0.25, rel=1e-9)
    assert whole.peak == pytest.approx(np.max(np.abs(joined)), rel=1e-12)
    assert whole.mtvv == max(p.mtvv for p in parts)  # the running r.m.s. restarts with each segment
    assert whole.unweighted_mean == pytest.approx(np.mean(joined), rel=1e-9)
    assert whole.unweighted_rms_about_mean == pytest.approx(np.std(joined), rel=1e-9)
    assert whole.unweighted_peak_about_mean >= np.max(np.abs(joined - np.mean(joined))) * (1 - 1e-12)
    assert AxisMetrics.over_segments(parts[:1]) is parts[0]
    with pytest.raises(InputSignalError, match="at least one segment"):
        AxisMetrics.over_segments([])
