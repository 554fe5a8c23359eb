"""Tests of seated_occupant.comfort.resample against analytic signals."""

from __future__ import annotations

import numpy as np
import pytest

from seated_occupant.comfort.resample import (
    Gap,
    StreamingResampler,
    contiguous_spans,
    find_gaps,
    median_rate_hz,
    resample_uniform,
)
from seated_occupant.errors import InputSignalError, ParameterError


def jittered_stamps(n: int, period_s: float, seed: int, *, jitter: float = 0.3, start_s: float = 12.0) -> np.ndarray:
    """n strictly increasing stamps: period_s apart, each moved by up to +-jitter/2 periods."""
    rng = np.random.default_rng(seed)
    return start_s + period_s * (np.arange(n) + jitter * (rng.random(n) - 0.5))


def test_linear_signals_are_reproduced_exactly() -> None:
    stamps = jittered_stamps(500, 0.01, 1)
    values = np.column_stack((2.0 + 3.0 * stamps, -stamps))
    out = resample_uniform(stamps, values, rate_hz=100.0)
    np.testing.assert_allclose(out.values[:, 0], 2.0 + 3.0 * out.stamps_s, rtol=1e-12)
    np.testing.assert_allclose(out.values[:, 1], -out.stamps_s, rtol=1e-12)
    np.testing.assert_allclose(np.diff(out.stamps_s), 0.01, rtol=1e-9)
    assert out.stamps_s[0] == stamps[0] and out.stamps_s[-1] <= stamps[-1] + 1e-12


def test_sinusoid_error_is_within_the_linear_interpolation_bound() -> None:
    stamps = jittered_stamps(4000, 0.005, 2, jitter=0.8)
    omega = 2.0 * np.pi * 3.0
    out = resample_uniform(stamps, np.sin(omega * stamps))
    # |error| <= h^2 / 8 * max|f''| for linear interpolation over intervals of at most h.
    bound = np.diff(stamps).max() ** 2 / 8.0 * omega**2
    assert np.max(np.abs(out.values - np.sin(omega * out.stamps_s))) <= bound


def test_rate_is_the_median_stamp_spacing() -> None:
    intervals = np.full(999, 0.01)
    intervals[::5] = 0.013  # a minority of late messages does not move the median
    intervals[1::5] = 0.007
    stamps = np.concatenate(([3.0], 3.0 + np.cumsum(intervals)))
    assert median_rate_hz(stamps) == pytest.approx(100.0, rel=1e-9)
    out = resample_uniform(stamps, np.zeros_like(stamps))
    assert out.rate_hz == pytest.approx(100.0, rel=1e-9)
    np.testing.assert_allclose(np.diff(out.stamps_s), 0.01, rtol=1e-9)


def test_uniform_input_comes_back_unchanged() -> None:
    stamps = 5.0 + 0.005 * np.arange(1000)
    values = np.random.default_rng(3).standard_normal(1000)
    out = resample_uniform(stamps, values)
    assert out.stamps_s.size == 1000
    np.testing.assert_allclose(out.stamps_s, stamps, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out.values, values, rtol=0, atol=1e-9)


def test_a_common_origin_puts_two_records_on_one_grid() -> None:
    first = resample_uniform(jittered_stamps(300, 0.01, 4), np.zeros(300), rate_hz=50.0, start_s=0.0)
    second = resample_uniform(jittered_stamps(300, 0.011, 5, start_s=12.3), np.zeros(300), rate_hz=50.0, start_s=0.0)
    for out in (first, second):
        k = out.stamps_s * 50.0
        np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    common = np.intersect1d(np.round(first.stamps_s * 50.0), np.round(second.stamps_s * 50.0))
    assert common.size > 100


@pytest.mark.parametrize(
    ("stamps", "values", "match"),
    [
        ([], [], r"stamps: 0 sample\(s\), expected at least 2"),
        ([1.0], [0.0], r"stamps: 1 sample\(s\), expected at least 2"),
        ([0.0, 0.01, float("nan"), 0.03], [0.0] * 4, "stamps: sample 2 is nan, expected finite samples"),
        ([0.0, 0.01, 0.02, 0.03], [0.0, float("inf"), 0.0, 0.0], "values: sample 1 is inf"),
        ([0.0, 0.01, 0.02], [[0.0, 1.0], [0.0, 1.0], [0.0, float("nan")]], "values: sample 2, channel 1 is nan"),
        ([0.0, 0.01, 0.02, 0.015], [0.0] * 4, r"stamp 2 is 0.02 s and stamp 3 is 0.015 s \(decreasing\)"),
        ([0.0, 0.01, 0.01, 0.02], [0.0] * 4, r"stamp 1 is 0.01 s and stamp 2 is 0.01 s \(duplicate\)"),
        ([0.0, 0.01, 0.02], [0.0, 1.0], r"values: shape \(2,\), expected \(3,\)"),
        ([[0.0, 0.01]], [0.0, 1.0], r"stamps: shape \(1, 2\), expected a 1-D array"),
    ],
)
def test_bad_records_raise_input_signal_error(stamps, values, match: str) -> None:
    with pytest.raises(InputSignalError, match=match):
        resample_uniform(stamps, values)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (dict(rate_hz=0.0), r"rate_hz: 0.0 Hz, expected a finite number in \(0, 1e\+06\] Hz"),
        (dict(rate_hz=float("nan")), "rate_hz: nan Hz, expected a finite number"),
        (dict(max_gap_factor=1.0), "max_gap_factor: 1.0, expected a finite number > 1"),
        (dict(start_s=float("inf")), "start_s: inf s, expected a finite number"),
    ],
)
def test_bad_options_raise_parameter_error(options: dict, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        resample_uniform([0.0, 0.01, 0.02], [0.0, 1.0, 2.0], **options)


def test_gaps_are_reported_never_bridged() -> None:
    stamps = np.concatenate((0.01 * np.arange(100), 2.0 + 0.01 * np.arange(100), 3.5 + 0.01 * np.arange(50)))
    assert find_gaps(stamps) == (Gap(100, 0.99, 2.0), Gap(200, 2.99, 3.5))
    assert find_gaps(stamps)[0].duration_s == pytest.approx(1.01)
    with pytest.raises(
        InputSignalError, match=r"2 gap\(s\).*1.01 s between stamp 99 \(0.99 s\) and stamp 100 \(2.0 s\)"
    ):
        resample_uniform(stamps, np.zeros_like(stamps))
    spans = contiguous_spans(stamps)
    assert spans == (slice(0, 100), slice(100, 200), slice(200, 250))
    pieces = [resample_uniform(stamps[span], stamps[span]) for span in spans]
    assert [piece.values.size for piece in pieces] == [100, 100, 50]
    # A spacing of 4 median intervals is jitter, not a gap, at the default factor of 5.
    assert find_gaps(np.r_[0.01 * np.arange(50), 0.53 + 0.01 * np.arange(50)]) == ()


@pytest.mark.parametrize("channels", [None, 3])
def test_streaming_resampler_equals_batch(channels: int | None) -> None:
    stamps = jittered_stamps(3000, 0.01, 6, jitter=0.5)
    rng = np.random.default_rng(7)
    values = rng.standard_normal(3000 if channels is None else (3000, channels))
    batch = resample_uniform(stamps, values, rate_hz=100.0, start_s=0.0)
    resampler = StreamingResampler(rate_hz=100.0, start_s=0.0)
    outputs, i = [], 0
    while i < stamps.size:
        k = int(rng.integers(0, 60))
        outputs.append(resampler.push(stamps[i : i + k], values[i : i + k]))
        i += k
    streamed_stamps = np.concatenate([out.stamps_s for out in outputs])
    streamed_values = np.concatenate([out.values for out in outputs])
    np.testing.assert_allclose(streamed_stamps, batch.stamps_s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(streamed_values, batch.values, rtol=0, atol=1e-9)


def test_streaming_resampler_rejects_bad_chunks_and_restarts_after_reset() -> None:
    resampler = StreamingResampler(rate_hz=100.0)
    first = resampler.push([0.0, 0.01, 0.02], [0.0, 1.0, 2.0])
    np.testing.assert_allclose(first.values, [0.0, 1.0, 2.0])
    with pytest.raises(InputSignalError, match="stamp 0 is 0.02 s, not after the previous chunk's last stamp 0.02 s"):
        resampler.push([0.02, 0.03], [2.0, 3.0])
    with pytest.raises(InputSignalError, match=r"gap of 0.98 s .*between 0.02 s and 1.0 s; call reset\(\)"):
        resampler.push([1.0, 1.01], [0.0, 0.0])
    with pytest.raises(InputSignalError, match="chunk values: sample 1 is nan"):
        resampler.push([0.03, 0.04], [3.0, float("nan")])
    # The rejected chunks were not taken in: the record continues from 0.02 s.
    np.testing.assert_allclose(resampler.push([0.03, 0.045], [3.0, 4.5]).values, [3.0, 4.0])
    resampler.reset()
    restarted = resampler.push([1.0, 1.01], [7.0, 8.0])
    np.testing.assert_allclose(restarted.stamps_s, [1.0, 1.01])
