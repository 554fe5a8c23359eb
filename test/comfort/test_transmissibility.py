"""Tests of seated_occupant.comfort.transmissibility against scipy.signal and known linear filters."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest
import scipy.signal

from seated_occupant.comfort.transmissibility import (
    Detrend,
    RecordTransmissibility,
    SpectralWindow,
    StreamingTransmissibility,
    TransmissibilityEstimate,
    TransmissibilitySettings,
    estimate_transmissibility,
)
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import NDArray

RATE_HZ = 100.0


def base_excitation_filter(natural_hz: float, damping_ratio: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Digital (b, a) of the 1-DOF base-excitation transmissibility (2 z w s + w^2) / (s^2 + 2 z w s + w^2)."""
    w = 2.0 * np.pi * natural_hz
    b, a = scipy.signal.bilinear([2.0 * damping_ratio * w, w**2], [1.0, 2.0 * damping_ratio * w, w**2], RATE_HZ)
    return np.asarray(b), np.asarray(a)


DEFAULT_SETTINGS = TransmissibilitySettings()


def filter_response(
    b: NDArray[np.float64], a: NDArray[np.float64]
) -> Callable[[NDArray[np.float64]], NDArray[np.complex128]]:
    """(frequencies Hz -> complex response) of a digital filter at RATE_HZ, the independent reference."""
    return lambda frequencies_hz: scipy.signal.freqz(b, a, worN=frequencies_hz, fs=RATE_HZ)[1]


def check_h1_recovers_response(
    response: Callable[[NDArray[np.float64]], NDArray[np.complex128]],
    seat: NDArray[np.float64],
    head: NDArray[np.float64],
    sample_rate_hz: float,
    *,
    settings: TransmissibilitySettings = DEFAULT_SETTINGS,
    rel_tol: float = 0.02,
    min_coherence: float = 0.95,
    min_bins: int = 10,
) -> TransmissibilityEstimate:
    """Assert |H1 - H| <= rel_tol |H| on every bin of settings.band_hz with coherence > min_coherence.

    ``response`` maps frequencies (F,) in Hz to the true complex head/seat response (F,); ``seat`` and
    ``head`` are (n,) simulated accelerations (or displacements: the ratio is the same) at
    ``sample_rate_hz``. For the occupant model, pass its linear STH and its simulated seat/head data.
    Lightly damped resonances need a fine resolution: the Welch H1 bias near a peak shrinks about
    linearly with the segment length (damping 0.15 at 0.125 Hz is about 2 % off even without noise).
    """
    estimate = estimate_transmissibility(seat, head, sample_rate_hz, settings=settings)
    mask = estimate.coherent_mask(coherence_threshold=min_coherence)
    assert mask.sum() >= min_bins, f"only {mask.sum()} bins have coherence > {min_coherence}"
    expected = response(estimate.frequencies_hz[mask])
    error = np.abs(estimate.h1[mask] - expected) / np.abs(expected)
    worst = int(np.argmax(error))
    assert error[worst] <= rel_tol, (
        f"H1 is {error[worst]:.2%} off at {estimate.frequencies_hz[mask][worst]:.3f} Hz "
        f"(coherence {estimate.coherence[mask][worst]:.4f})"
    )
    return estimate


def noise_record(seconds: float, seed: int, *, output_noise: float = 0.0, input_noise: float = 0.0, b=None, a=None):
    """(measured seat, measured head, true seat): white seat noise through (b, a), plus white noise."""
    rng = np.random.default_rng(seed)
    n = int(seconds * RATE_HZ)
    seat = rng.standard_normal(n)
    if b is None:
        b, a = base_excitation_filter(5.0, 0.5)
    head = scipy.signal.lfilter(b, a, seat) + output_noise * rng.standard_normal(n)
    return seat + input_noise * rng.standard_normal(n), head, seat


# --- agreement with scipy.signal (independent Welch implementation) -------------------------------


@pytest.mark.parametrize(
    "settings",
    [
        TransmissibilitySettings(),
        TransmissibilitySettings(resolution_hz=0.5, overlap=0.0, window=SpectralWindow.BOXCAR, detrend=Detrend.NONE),
        TransmissibilitySettings(segment_s=3.0, overlap=0.75, window=SpectralWindow.HAMMING, detrend=Detrend.LINEAR),
        TransmissibilitySettings(resolution_hz=0.3, window=SpectralWindow.BLACKMAN),  # 333.3 -> 333 samples, odd length
    ],
)
def test_spectra_match_scipy_welch(settings: TransmissibilitySettings) -> None:
    seat, head, _ = noise_record(60.0, 1, output_noise=0.3)
    seat = seat + 9.81  # a gravity offset, removed by the detrending (or not) exactly as scipy does
    estimate = estimate_transmissibility(seat, head, RATE_HZ, settings=settings)
    options = dict(
        fs=RATE_HZ,
        window=settings.window.value,
        nperseg=estimate.segment_samples,
        noverlap=estimate.segment_samples - estimate.step_samples,
        detrend=False if settings.detrend is Detrend.NONE else settings.detrend.value,
    )
    frequencies, g_xy = scipy.signal.csd(seat, head, **options)
    _, g_xx = scipy.signal.welch(seat, **options)
    _, g_yy = scipy.signal.welch(head, **options)
    _, coherence = scipy.signal.coherence(seat, head, **options)
    np.testing.assert_allclose(estimate.frequencies_hz, frequencies, rtol=1e-12)
    np.testing.assert_allclose(estimate.seat_psd, g_xx, rtol=1e-9)
    np.testing.assert_allclose(estimate.head_psd, g_yy, rtol=1e-9)
    np.testing.assert_allclose(estimate.cross_psd, g_xy, rtol=1e-9, atol=1e-12 * np.abs(g_xy).max())
    np.testing.assert_allclose(estimate.coherence, coherence, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(estimate.h1, g_xy / g_xx, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(estimate.h2, g_yy / np.conj(g_xy), rtol=1e-9)
    assert estimate.n_averages == (seat.size - estimate.segment_samples) // estimate.step_samples + 1


def test_resolution_and_segment_length_are_two_spellings_of_one_setting() -> None:
    seat, head, _ = noise_record(30.0, 2, output_noise=0.1)
    by_resolution = estimate_transmissibility(
        seat, head, RATE_HZ, settings=TransmissibilitySettings(resolution_hz=0.25)
    )
    by_length = estimate_transmissibility(seat, head, RATE_HZ, settings=TransmissibilitySettings(segment_s=4.0))
    default = estimate_transmissibility(seat, head, RATE_HZ)
    for other in (by_length, default):
        np.testing.assert_array_equal(other.h1, by_resolution.h1)
    assert by_resolution.segment_samples == 400 and by_resolution.resolution_hz == 0.25


# --- known linear systems --------------------------------------------------------------------------


def test_h1_of_a_linear_filter_equals_its_response_where_coherent() -> None:
    # 1 h of white seat noise and white output noise: coherence falls below 0.95 above ~8 Hz, so the
    # mask matters; 1799 averages keep the random error of the bins just above 0.95 under ~0.6 %.
    b, a = base_excitation_filter(5.0, 0.5)
    seat, head, _ = noise_record(3600.0, 3, output_noise=0.2, b=b, a=a)
    estimate = check_h1_recovers_response(filter_response(b, a), seat, head, RATE_HZ, min_bins=20)
    in_band = estimate.coherent_mask(coherence_threshold=0.0)
    assert (in_band & ~estimate.coherent_mask(coherence_threshold=0.95)).sum() >= 20  # some bins masked out
    masked = estimate.masked_h1()
    np.testing.assert_array_equal(np.isnan(masked), ~estimate.coherent_mask())


def test_h2_is_unbiased_by_input_noise_and_h1_over_h2_is_the_coherence() -> None:
    b, a = base_excitation_filter(5.0, 0.5)
    seat, head, _ = noise_record(1200.0, 4, input_noise=0.2, b=b, a=a)
    estimate = estimate_transmissibility(seat, head, RATE_HZ)
    np.testing.assert_allclose(estimate.h1 / estimate.h2, estimate.coherence, rtol=1e-10)
    band = estimate.coherent_mask(coherence_threshold=0.0)
    expected = filter_response(b, a)(estimate.frequencies_hz[band])
    np.testing.assert_allclose(np.abs(estimate.h2[band] / expected), 1.0, atol=0.03)
    # White measurement noise on the seat biases H1 by G_xx / (G_xx + G_nn) = 1 / 1.04.
    np.testing.assert_allclose(np.abs(estimate.h1[band] / expected), 1.0 / 1.04, atol=0.03)


def test_peak_is_the_resonance_and_ignores_incoherent_bins() -> None:
    b, a = base_excitation_filter(6.0, 0.25)
    dense_hz = np.linspace(0.5, 20.0, 195_001)
    dense_gain = np.abs(filter_response(b, a)(dense_hz))
    true_frequency, true_gain = dense_hz[np.argmax(dense_gain)], dense_gain.max()
    # A deep 10-14 Hz stop band in the seat input leaves bins with almost no input power, where the
    # output noise makes |H1| large but incoherent: the default threshold must skip them.
    rng = np.random.default_rng(5)
    stop_band = scipy.signal.butter(6, [10.0, 14.0], "bandstop", fs=RATE_HZ, output="sos")
    seat = scipy.signal.sosfilt(stop_band, rng.standard_normal(120_000))
    head = scipy.signal.lfilter(b, a, seat) + 0.1 * rng.standard_normal(seat.size)
    estimate = estimate_transmissibility(seat, head, RATE_HZ, settings=TransmissibilitySettings(resolution_hz=0.125))
    peak = estimate.peak()
    assert peak is not None
    assert abs(peak.frequency_hz - true_frequency) <= estimate.resolution_hz
    assert peak.gain == pytest.approx(true_gain, rel=0.02)
    assert peak.coherence > estimate.settings.coherence_threshold
    unmasked = estimate.peak(coherence_threshold=0.0, excitation_floor=0.0)
    assert unmasked is not None and 10.0 <= unmasked.frequency_hz <= 14.0
    # The input's stop band alone also keeps those bins out, whatever their coherence.
    unexcited = estimate.peak(coherence_threshold=0.0)
    assert unexcited is not None and abs(unexcited.frequency_hz - true_frequency) <= estimate.resolution_hz


def test_a_sine_harmonic_is_not_taken_for_the_peak() -> None:
    # A 4 Hz sine through a filter plus its own square (a nonlinear 8 Hz harmonic): coherent at 8 Hz, but
    # the input has no power there, so H1 = Gxy/Gxx is meaningless and must not be the peak.
    t = np.arange(60_000) / RATE_HZ
    seat = np.sin(2 * np.pi * 4.0 * t)
    head = 2.0 * seat + 0.5 * np.sin(2 * np.pi * 8.0 * t)
    estimate = estimate_transmissibility(seat, head, RATE_HZ)
    peak = estimate.peak()
    assert peak is not None and abs(peak.frequency_hz - 4.0) <= estimate.resolution_hz
    assert peak.gain == pytest.approx(2.0, rel=0.02)


def test_peak_is_none_when_no_bin_is_coherent() -> None:
    rng = np.random.default_rng(6)
    estimate = estimate_transmissibility(rng.standard_normal(12_000), rng.standard_normal(12_000), RATE_HZ)
    assert estimate.peak() is None
    assert not estimate.coherent_mask().any()


def test_zero_seat_input_gives_nan_bins_not_numbers() -> None:
    estimate = estimate_transmissibility(np.full(3000, 9.81), np.random.default_rng(7).standard_normal(3000), RATE_HZ)
    assert np.isnan(estimate.h1).all() and np.isnan(estimate.coherence).all()
    assert estimate.peak() is None


def test_result_arrays_are_read_only() -> None:
    seat, head, _ = noise_record(30.0, 8)
    estimate = estimate_transmissibility(seat, head, RATE_HZ)
    with pytest.raises(ValueError):
        estimate.h1[0] = 0.0


# --- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("seat", "head", "match"),
    [
        (np.array([]), np.array([]), "seat acceleration: the array is empty"),
        (np.r_[np.ones(5000), np.nan, np.ones(10)], np.ones(5011), r"seat acceleration: sample 5000 is nan"),
        (np.ones(5000), np.r_[np.ones(17), np.inf, np.ones(4982)], r"head acceleration: sample 17 is inf"),
        (np.ones(5000), np.ones(4999), "same length, got 5000 and 4999"),
        (np.ones((2, 5000)), np.ones((2, 5000)), r"shape \(2, 5000\), expected a 1-D array"),
    ],
)
def test_bad_signals_raise_input_signal_error(seat, head, match: str) -> None:
    with pytest.raises(InputSignalError, match=match):
        estimate_transmissibility(seat, head, RATE_HZ)


def test_too_short_record_error_states_the_minimum() -> None:
    # 0.25 Hz at 100 Hz: 400-sample segments, step 200; 8 averages need 400 + 7 * 200 = 1800 samples.
    signal = np.random.default_rng(9).standard_normal(1800)
    assert estimate_transmissibility(signal, signal, RATE_HZ).n_averages == 8
    with pytest.raises(InputSignalError, match=r"1799 samples .*at least 1800 samples \(18 s\)"):
        estimate_transmissibility(signal[:-1], signal[:-1], RATE_HZ)


def test_settings_take_enum_names_as_strings() -> None:
    settings = TransmissibilitySettings(window="hamming", detrend="linear", band_hz=[1, 10])  # type: ignore[arg-type]
    assert settings.window is SpectralWindow.HAMMING and settings.detrend is Detrend.LINEAR
    assert settings.band_hz == (1.0, 10.0)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (dict(resolution_hz=0.25, segment_s=4.0), "not both"),
        (dict(resolution_hz=-1.0), "resolution_hz: -1.0 Hz, expected a finite number > 0 Hz"),
        (dict(segment_s=float("nan")), "segment_s: nan s, expected a finite number"),
        (dict(overlap=1.0), r"overlap: 1.0, expected a finite number in \[0, 1\)"),
        (dict(window="kaiser"), "window: 'kaiser', expected one of"),
        (dict(detrend="quadratic"), "detrend: 'quadratic', expected one of"),
        (dict(band_hz=(20.0, 0.5)), r"band_hz: \(20.0, 0.5\), expected 0 <= low < high"),
        (dict(band_hz=(1.0,)), r"band_hz: .*expected a \(low, high\) pair"),
        (dict(coherence_threshold=1.5), r"coherence_threshold: 1.5, expected a finite number in \[0, 1\]"),
        (dict(min_averages=1), "min_averages: 1, expected an integer >= 2"),
    ],
)
def test_settings_are_validated_on_construction(options: dict, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        TransmissibilitySettings(**options)


@pytest.mark.parametrize(
    ("rate_hz", "settings", "match"),
    [
        (0.0, TransmissibilitySettings(), "sample_rate_hz: 0.0 Hz, expected a finite number in \\(0, 1e\\+06\\] Hz"),
        (float("inf"), TransmissibilitySettings(), "sample_rate_hz: inf Hz, expected a finite number"),
        (30.0, TransmissibilitySettings(), r"band_hz \(0.5, 20.0\) reaches above the Nyquist frequency 15 Hz"),
        (30.0, TransmissibilitySettings(resolution_hz=5.0, band_hz=(0.5, 10.0)), "segment of 6 samples at 30 Hz"),
    ],
)
def test_settings_that_do_not_fit_the_rate_raise(rate_hz: float, settings, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        estimate_transmissibility(np.ones(10_000), np.ones(10_000), rate_hz, settings=settings)


# --- streaming -------------------------------------------------------------------------------------


def stream_in_chunks(stream: StreamingTransmissibility, seat, head, seed: int, max_chunk: int = 700):
    """Push random-length chunks (including empty ones); return every estimate produced."""
    rng = np.random.default_rng(seed)
    updates, i = [], 0
    while i < seat.size:
        k = int(rng.integers(0, max_chunk))
        update = stream.push(seat[i : i + k], head[i : i + k])
        assert stream.buffered_samples < stream.plan.segment_samples  # constant memory
        if update is not None:
            updates.append(update)
        i += k
    return updates


@pytest.mark.parametrize(
    "settings",
    [TransmissibilitySettings(), TransmissibilitySettings(segment_s=3.0, overlap=0.6, detrend=Detrend.LINEAR)],
)
def test_streaming_equals_batch_over_the_same_window(settings: TransmissibilitySettings) -> None:
    seat, head, _ = noise_record(150.0, 10, output_noise=0.3)
    stream = StreamingTransmissibility(
        RATE_HZ, settings=settings, window_s=30.0, update_interval_s=5.0, start_time_s=100.0
    )
    updates = stream_in_chunks(stream, seat, head, seed=11)
    assert len(updates) >= 10
    assert updates[-1] is stream.latest
    for update in updates:
        window = slice(update.start_sample, update.stop_sample)
        batch = estimate_transmissibility(seat[window], head[window], RATE_HZ, settings=settings)
        streamed = update.estimate
        assert streamed.n_averages == batch.n_averages
        assert update.stop_sample - update.start_sample <= 30.0 * RATE_HZ
        assert update.start_time_s == pytest.approx(100.0 + update.start_sample / RATE_HZ)
        for name in ("h1", "h2", "coherence", "seat_psd", "head_psd", "cross_psd"):
            np.testing.assert_allclose(getattr(streamed, name), getattr(batch, name), rtol=1e-9, atol=0, err_msg=name)
    full = [u for u in updates if u.estimate.n_averages == stream.window_segments]
    assert full and all(u.stop_sample - u.start_sample == full[0].stop_sample - full[0].start_sample for u in full)


def test_streaming_window_matches_scipy_directly() -> None:
    seat, head, _ = noise_record(80.0, 12, output_noise=0.2)
    stream = StreamingTransmissibility(RATE_HZ, window_s=60.0, update_interval_s=4.0)
    update = stream_in_chunks(stream, seat, head, seed=13)[-1]
    window = slice(update.start_sample, update.stop_sample)
    _, g_xy = scipy.signal.csd(seat[window], head[window], fs=RATE_HZ, nperseg=400)
    _, g_xx = scipy.signal.welch(seat[window], fs=RATE_HZ, nperseg=400)
    np.testing.assert_allclose(update.estimate.h1, g_xy / g_xx, rtol=1e-9)
    assert update.estimate.n_averages == 29  # (6000 - 400) // 200 + 1: the 60 s window is full


def test_streaming_update_schedule_and_one_huge_chunk() -> None:
    seat, head, _ = noise_record(200.0, 14, output_noise=0.2)
    stream = StreamingTransmissibility(RATE_HZ, window_s=20.0, update_interval_s=5.0)
    assert stream.update_interval_s == 6.0  # 5 s is 2.5 steps of 2 s, rounded half up to 3 steps
    assert stream.window_segments == 9  # (2000 - 400) // 200 + 1
    assert stream.push(seat[:1799], head[:1799]) is None  # 7 segments < min_averages
    first = stream.push(seat[1799:1800], head[1799:1800])
    assert first is not None and (first.start_sample, first.stop_sample) == (0, 1800)
    assert stream.push(seat[1800:2399], head[1800:2399]) is None  # 2 more segments < 3 steps
    assert stream.push(seat[2399:2400], head[2399:2400]) is not None
    # A chunk far longer than the window: one update, over the last 9 segments of all data so far.
    update = stream.push(seat[2400:], head[2400:])
    assert update is not None and update.stop_sample == seat.size and update.estimate.n_averages == 9
    batch = estimate_transmissibility(seat[update.start_sample :], head[update.start_sample :], RATE_HZ)
    np.testing.assert_allclose(update.estimate.h1, batch.h1, rtol=1e-9)


def test_streaming_rejects_bad_chunks_without_taking_them_in() -> None:
    seat, head, _ = noise_record(40.0, 15, output_noise=0.2)
    stream = StreamingTransmissibility(RATE_HZ, window_s=30.0, update_interval_s=2.0)
    stream.push(seat[:1000], head[:1000])
    bad = seat[1000:1100].copy()
    bad[40] = np.nan
    with pytest.raises(InputSignalError, match=r"seat chunk: sample 40 \(sample 1040 of the stream\) is nan"):
        stream.push(bad, head[1000:1100])
    with pytest.raises(InputSignalError, match="same length, got 100 and 99"):
        stream.push(seat[1000:1100], head[1000:1099])
    assert stream.samples_received == 1000
    update = stream.push(seat[1000:], head[1000:])
    assert update is not None
    batch = estimate_transmissibility(
        seat[update.start_sample : update.stop_sample], head[update.start_sample : update.stop_sample], RATE_HZ
    )
    np.testing.assert_allclose(update.estimate.h1, batch.h1, rtol=1e-9)
    stream.reset()
    assert stream.samples_received == 0 and stream.latest is None and stream.current() is None


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (dict(window_s=10.0), r"window_s 10.0 s holds 4 segment\(s\).*needs window_s >= 18 s"),
        (dict(update_interval_s=0.0), "update_interval_s: 0.0 s, expected a finite number > 0 s"),
        (dict(settings="hann"), "settings: 'hann', expected a TransmissibilitySettings"),
    ],
)
def test_streaming_options_are_validated(options: dict, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        StreamingTransmissibility(RATE_HZ, **options)


# --- whole record, pushed in chunks -----------------------------------------------------------------


@pytest.mark.parametrize("chunk", [1, 37, 400, 1999, 20_000])
@pytest.mark.parametrize(
    "settings",
    [
        TransmissibilitySettings(),
        TransmissibilitySettings(segment_s=3.0, overlap=0.6, window=SpectralWindow.HAMMING, detrend=Detrend.LINEAR),
    ],
)
def test_record_estimate_equals_batch_on_the_concatenated_record(chunk: int, settings) -> None:
    seat, head, _ = noise_record(149.37, 16, output_noise=0.3)  # a trailing part shorter than a segment
    seat = seat + 9.81
    record = RecordTransmissibility(RATE_HZ, settings=settings)
    for i in range(0, seat.size, chunk):
        record.push(seat[i : i + chunk], head[i : i + chunk])
    streamed, batch = record.estimate(), estimate_transmissibility(seat, head, RATE_HZ, settings=settings)
    assert streamed is not None and record.samples_received == seat.size
    assert streamed.n_averages == batch.n_averages == record.n_averages
    assert streamed.peak() == pytest.approx(batch.peak(), rel=1e-12)
    np.testing.assert_array_equal(streamed.frequencies_hz, batch.frequencies_hz)
    for name in ("h1", "h2", "coherence", "seat_psd", "head_psd", "cross_psd"):
        np.testing.assert_allclose(getattr(streamed, name), getattr(batch, name), rtol=1e-9, atol=0, err_msg=name)


def test_record_estimate_matches_scipy_and_waits_for_min_averages() -> None:
    seat, head, _ = noise_record(100.0, 17, output_noise=0.2)
    record = RecordTransmissibility(RATE_HZ)
    record.push(seat[:1799], head[:1799])
    assert record.n_averages == 7 and record.estimate() is None  # below min_averages (8)
    record.push(seat[1799:], head[1799:])
    estimate = record.estimate()
    _, g_xy = scipy.signal.csd(seat, head, fs=RATE_HZ, nperseg=400)
    _, g_xx = scipy.signal.welch(seat, fs=RATE_HZ, nperseg=400)
    assert estimate is not None and estimate.n_averages == 49  # (10000 - 400) // 200 + 1
    np.testing.assert_allclose(estimate.h1, g_xy / g_xx, rtol=1e-9)
    record.push(seat[:100], head[:100])  # estimates are snapshots: later pushes do not change them
    assert estimate.n_averages == 49 and record.n_averages == 49


def test_record_rejects_bad_chunks_without_taking_them_in() -> None:
    seat, head, _ = noise_record(40.0, 18, output_noise=0.2)
    record = RecordTransmissibility(RATE_HZ)
    record.push(seat[:1000], head[:1000])
    bad = seat[1000:1100].copy()
    bad[5] = np.inf
    with pytest.raises(InputSignalError, match=r"seat chunk: sample 5 \(sample 1005 of the stream\) is inf"):
        record.push(bad, head[1000:1100])
    with pytest.raises(InputSignalError, match="same length, got 100 and 99"):
        record.push(seat[1000:1100], head[1000:1099])
    assert record.samples_received == 1000
    record.push(seat[1000:], head[1000:])
    estimate = record.estimate()
    assert estimate is not None
    np.testing.assert_allclose(estimate.h1, estimate_transmissibility(seat, head, RATE_HZ).h1, rtol=1e-9)
    with pytest.raises(ParameterError, match="settings: 'hann', expected a TransmissibilitySettings"):
        RecordTransmissibility(RATE_HZ, settings="hann")  # type: ignore[arg-type]


def test_h1_of_simulated_occupant_recovers_its_linear_sth() -> None:
    """Issue 3, section 5: the nonlinear occupant driven by small band-limited floor noise (the seat never
    lifts off) gives floor/head data whose H1 is the linear model's STH where coherent. The expected
    response includes, analytically, what the stepper documents it does to the raw floor signal: the
    third-order Butterworth high-pass before integration and the first-order hold between samples."""
    from seated_occupant.occupant.integration import butterworth3_coefficients
    from seated_occupant.occupant.linear import Output, frequency_response, linearize
    from seated_occupant.occupant.model import build_model
    from seated_occupant.occupant.stepper import StepperSettings, simulate_base_acceleration

    model = build_model()
    settings = StepperSettings()
    rate_hz = 200.0
    rng = np.random.default_rng(7)
    n = int(400 * rate_hz)
    sos = scipy.signal.butter(4, [0.3, 40.0], btype="bandpass", fs=rate_hz, output="sos")
    floor = scipy.signal.sosfilt(sos, rng.standard_normal(n))
    floor *= 0.3 / np.std(floor)  # m/s^2 r.m.s.: small enough to stay in the linear range
    stamps = np.arange(n) / rate_hz
    response = simulate_base_acceleration(model, stamps, floor, settings=settings)
    assert response.seat_contact.all()
    linear = linearize(model)
    d0, d1, d2 = butterworth3_coefficients(settings.highpass_hz)

    def expected(f: NDArray[np.float64]) -> NDArray[np.complex128]:
        s = 2j * np.pi * f
        highpass = s ** 3 / (s ** 3 + d2 * s ** 2 + d1 * s + d0)
        hold = np.sinc(f / rate_hz) ** 2  # first-order hold, relative to the sampled values
        return frequency_response(linear, f, Output.HEAD_VERTICAL) * highpass * hold

    check_h1_recovers_response(
        expected, floor, response["head_vertical_accel"], rate_hz,
        settings=TransmissibilitySettings(resolution_hz=0.1), rel_tol=0.02, min_bins=150)


def test_push_finite_gives_the_bits_of_push() -> None:
    # The live pipeline's trusted path (samples checked by its input stages) skips the checks, nothing else.
    seat, head, _ = noise_record(80.0, 19, output_noise=0.2)
    checked, trusted = RecordTransmissibility(RATE_HZ), RecordTransmissibility(RATE_HZ)
    window, window_trusted = (StreamingTransmissibility(RATE_HZ, window_s=30.0) for _ in range(2))
    for i in range(0, seat.size, 137):
        checked.push(seat[i : i + 137], head[i : i + 137])
        trusted.push_finite(seat[i : i + 137], head[i : i + 137])
        window.push(seat[i : i + 137], head[i : i + 137])
        window_trusted.push_finite(seat[i : i + 137], head[i : i + 137])
    a, b, c, d = checked.estimate(), trusted.estimate(), window.current(), window_trusted.current()
    assert a is not None and b is not None and c is not None and d is not None
    np.testing.assert_array_equal(a.h1, b.h1)
    np.testing.assert_array_equal(c.estimate.h1, d.estimate.h1)
    assert trusted.samples_received == window_trusted.samples_received == seat.size
