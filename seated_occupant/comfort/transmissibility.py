"""Seat-to-head transmissibility (STH) from seat input and head output, by Welch averaging.

With x the seat acceleration, y the head acceleration (same unit, e.g. m/s^2) and X, Y the FFTs of the
windowed, detrended segments:

    G_xx = <|X|^2>, G_yy = <|Y|^2>, G_xy = <conj(X) Y>   (one-sided densities, unit^2/Hz)
    H1 = G_xy / G_xx   (unbiased by output noise)      H2 = G_yy / G_yx   (unbiased by input noise)
    coherence = |G_xy|^2 / (G_xx G_yy) = H1 / H2

Segments start at 0, step, 2 step, ... and a trailing part shorter than a segment is dropped, exactly as
in ``scipy.signal.csd`` / ``welch`` (same periodic window, density scaling and detrending), so the
spectra agree with scipy to round-off. Three estimators share that code:

    estimate_transmissibility(seat, head, rate)   # one record in memory -> TransmissibilityEstimate
    StreamingTransmissibility(rate, window_s=60)  # live: push chunks, estimate over the last window_s
    RecordTransmissibility(rate)                  # push chunks, estimate() over everything pushed

The two chunked ones cut the stream into segments on the grid 0, step, 2 step, ... as they complete
and keep only their spectra (the sliding window K of them, the whole record their sums), so each curve
equals ``estimate_transmissibility`` over the same samples to round-off.

Input must be uniformly sampled; resample irregular stamps first with
`seated_occupant.comfort.resample.resample_uniform` (the rate always comes from the stamps).

Resolution: near a lightly damped resonance the Welch H1 bias shrinks about linearly with the
segment length. For a 1-DOF base-excitation filter at 4.2 Hz (noise-free, 600-1200 s records, largest
error over 0.5-20 Hz): damping 0.3 is 1.8 % off at 0.25 Hz and 0.9 % at 0.125 Hz; damping 0.15 is
5.5 % off at 0.25 Hz, 2.2 % at 0.125 Hz and 1.6 % at 0.1 Hz. Finer resolution costs averages (random error).

Bins where G_xx (or G_yy, or |G_xy|) is exactly zero give NaN in H1 (H2, coherence) rather than a
number; NaN bins never count as coherent, so `TransmissibilityEstimate.peak` ignores them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from seated_occupant.comfort._welch import (
    DEFAULT_RESOLUTION_HZ,
    DEFAULT_SETTINGS,
    EXCITATION_FLOOR,
    MIN_SEGMENT_SAMPLES,
    Detrend,
    SegmentPlan,
    SpectralWindow,
    SpectraSums,
    TransmissibilityEstimate,
    TransmissibilityPeak,
    TransmissibilitySettings,
    checked_signal,
    estimate_from_sums,
    segment_spectra,
    segment_taper,
)
from seated_occupant.comfort._welch_streams import RecordTransmissibility, StreamingTransmissibility, WindowedEstimate
from seated_occupant.errors import InputSignalError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = [
    "DEFAULT_RESOLUTION_HZ",
    "EXCITATION_FLOOR",
    "MIN_SEGMENT_SAMPLES",
    "Detrend",
    "RecordTransmissibility",
    "SegmentPlan",
    "SpectralWindow",
    "StreamingTransmissibility",
    "TransmissibilityEstimate",
    "TransmissibilityPeak",
    "TransmissibilitySettings",
    "WindowedEstimate",
    "estimate_transmissibility",
]


def estimate_transmissibility(
    seat: ArrayLike,
    head: ArrayLike,
    sample_rate_hz: float,
    *,
    settings: TransmissibilitySettings = DEFAULT_SETTINGS,
) -> TransmissibilityEstimate:
    """H1, H2 and coherence of ``head`` over ``seat`` by Welch averaging.

    Args:
        seat: (n,) uniformly sampled seat acceleration (any unit).
        head: (n,) head acceleration sampled at the same instants, same unit.
        sample_rate_hz: the common sample rate in Hz (from the stamps).
        settings: segmentation, window, band and coherence threshold.

    Raises:
        InputSignalError: empty, non-1-D, non-finite (index named) or unequal-length input, or a record
            shorter than ``min_averages`` segments (the minimum is stated in samples and seconds).
        ParameterError: a bad sample rate, or settings that do not fit it (segment < 8 samples, band above Nyquist).
    """
    plan = settings.segment_plan(sample_rate_hz)
    x = checked_signal("seat acceleration", seat)
    y = checked_signal("head acceleration", head)
    if x.size != y.size:
        raise InputSignalError(
            f"seat and head acceleration must have the same length, got {x.size} and {y.size} samples"
        )
    if x.size < plan.min_record_samples:
        rate = plan.sample_rate_hz
        raise InputSignalError(
            f"seat/head record: {x.size} samples ({x.size / rate:.6g} s at {rate:g} Hz) is too short. A resolution of "
            f"{plan.resolution_hz:.6g} Hz uses {plan.segment_samples}-sample segments, and {settings.min_averages} "
            f"averages at overlap {settings.overlap:g} need at least {plan.min_record_samples} samples "
            f"({plan.min_record_samples / rate:.6g} s); use a longer record, a coarser resolution or fewer min_averages"
        )
    n_segments = (x.size - plan.segment_samples) // plan.step_samples + 1
    segments = sliding_window_view(np.stack((x, y)), plan.segment_samples, axis=-1)[:, :: plan.step_samples][
        :, :n_segments
    ]
    taper = segment_taper(settings, plan)
    seat_power, head_power, cross = segment_spectra(segments, taper, settings.detrend)
    sums = SpectraSums(seat_power.sum(axis=0), head_power.sum(axis=0), cross.sum(axis=0))
    return estimate_from_sums(sums, n_segments, plan, taper, settings)
