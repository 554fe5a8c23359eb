"""Welch spectra of a seat/head pair: the estimator's settings, the segment plan, the estimate and its peak.

The shared arithmetic of :mod:`seated_occupant.comfort.transmissibility` (its module docstring states the
definitions): the batch estimator there and the chunked ones in :mod:`._welch_streams` cut segments, take
their spectra with :func:`segment_spectra` and turn the summed spectra into a
:class:`TransmissibilityEstimate` with :func:`estimate_from_sums`, so the three agree to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import scipy.fft
import scipy.signal

from seated_occupant import _checks
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = ["DEFAULT_RESOLUTION_HZ", "DEFAULT_SETTINGS", "EXCITATION_FLOOR", "MIN_SEGMENT_SAMPLES", "Detrend",
           "SegmentPlan", "SpectraSums", "SpectralWindow", "TransmissibilityEstimate", "TransmissibilityPeak",
           "TransmissibilitySettings", "checked_signal", "estimate_from_sums", "segment_spectra", "segment_taper"]
DEFAULT_RESOLUTION_HZ = 0.25
MIN_SEGMENT_SAMPLES = 8


#: A bin counts for the STH only where the seat input has at least this fraction of the band's largest
#: power density (40 dB below it): below that, H1 divides by leakage and noise.
EXCITATION_FLOOR = 1e-4


class SpectralWindow(str, Enum):
    """Segment taper; values are ``scipy.signal.get_window`` names (periodic form)."""

    HANN = "hann"
    HAMMING = "hamming"
    BLACKMAN = "blackman"
    BOXCAR = "boxcar"


class Detrend(str, Enum):
    """What is removed from each segment before windowing (``constant`` removes gravity offsets)."""

    NONE = "none"
    CONSTANT = "constant"
    LINEAR = "linear"


class SegmentPlan(NamedTuple):
    """Segmentation of a record at one sample rate (all counts in samples)."""

    segment_samples: int
    step_samples: int
    min_record_samples: int
    sample_rate_hz: float

    @property
    def resolution_hz(self) -> float:
        """Frequency bin spacing, Hz."""
        return self.sample_rate_hz / self.segment_samples


def _enum(kind: type[Enum], name: str, value: object) -> Enum:
    try:
        return kind(value)
    except ValueError:
        allowed = ", ".join(repr(member.value) for member in kind)
        raise ParameterError(f"{name}: {_checks.describe(value)}, expected one of {allowed}") from None


@dataclass(frozen=True, kw_only=True)
class TransmissibilitySettings:
    """Welch estimator settings, validated on construction (ParameterError names field and value).

    Attributes:
        resolution_hz: frequency bin spacing in Hz; the segment is ``round(rate / resolution_hz)``
            samples. Give this or ``segment_s``, not both; if neither, 0.25 Hz.
        segment_s: segment length in s (``round(segment_s * rate)`` samples).
        overlap: fraction of a segment shared with the next, 0 <= overlap < 1.
        window: segment taper (enum or its name).
        detrend: per-segment detrending (enum or its name).
        band_hz: (low, high) band in Hz searched by `TransmissibilityEstimate.peak`.
        coherence_threshold: a bin is coherent if its coherence is strictly above this, in [0, 1].
        min_averages: fewest segments accepted (>= 2). With n averages an uncorrelated bin still shows
            coherence above c with probability (1 - c)^(n - 1), so 8 keeps the 0.8 default meaningful.
    """

    resolution_hz: float | None = None
    segment_s: float | None = None
    overlap: float = 0.5
    window: SpectralWindow = SpectralWindow.HANN
    detrend: Detrend = Detrend.CONSTANT
    band_hz: tuple[float, float] = (0.5, 20.0)
    coherence_threshold: float = 0.8
    min_averages: int = 8

    def __post_init__(self) -> None:
        if self.resolution_hz is not None and self.segment_s is not None:
            raise ParameterError(
                f"give resolution_hz or segment_s, not both (got resolution_hz={self.resolution_hz!r}, "
                f"segment_s={self.segment_s!r})"
            )
        for name in ("resolution_hz", "segment_s"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(
                    self, name, _checks.positive(name, value, unit="Hz" if name == "resolution_hz" else "s")
                )
        object.__setattr__(self, "overlap", _checks.within("overlap", self.overlap, low=0.0, high=1.0,
                                                           high_inclusive=False))
        object.__setattr__(self, "window", _enum(SpectralWindow, "window", self.window))
        object.__setattr__(self, "detrend", _enum(Detrend, "detrend", self.detrend))
        band = tuple(self.band_hz) if isinstance(self.band_hz, (tuple, list)) else ()
        if len(band) != 2:
            raise ParameterError(f"band_hz: {_checks.describe(self.band_hz)}, expected a (low, high) pair in Hz")
        low, high = _checks.number("band_hz[0]", band[0], unit="Hz"), _checks.number("band_hz[1]", band[1], unit="Hz")
        if not 0.0 <= low < high:
            raise ParameterError(f"band_hz: {_checks.describe(self.band_hz)}, expected 0 <= low < high")
        object.__setattr__(self, "band_hz", (low, high))
        object.__setattr__(self, "coherence_threshold",
                           _checks.within("coherence_threshold", self.coherence_threshold, low=0.0, high=1.0))
        object.__setattr__(self, "min_averages", _checks.integer("min_averages", self.min_averages, minimum=2))

    def segment_plan(self, sample_rate_hz: float) -> SegmentPlan:
        """Segment, step and minimum record length in samples at ``sample_rate_hz`` (Hz).

        Raises ParameterError if the segment is shorter than 8 samples or the band reaches above Nyquist.
        """
        rate = _positive_rate(sample_rate_hz)
        if self.segment_s is not None:
            segment, asked = round(self.segment_s * rate), f"segment_s {self.segment_s!r} s"
        else:
            resolution = DEFAULT_RESOLUTION_HZ if self.resolution_hz is None else self.resolution_hz
            segment, asked = round(rate / resolution), f"resolution_hz {resolution!r}"
        if segment < MIN_SEGMENT_SAMPLES:
            raise ParameterError(
                f"{asked} gives a segment of {segment} samples at {rate:g} Hz; at least {MIN_SEGMENT_SAMPLES} "
                "are needed"
            )
        if self.band_hz[1] > rate / 2.0:
            raise ParameterError(
                f"band_hz {self.band_hz!r} reaches above the Nyquist frequency {rate / 2.0:g} Hz of {rate:g} Hz"
            )
        step = segment - int(self.overlap * segment)
        return SegmentPlan(int(segment), int(step), int(segment + (self.min_averages - 1) * step), rate)


#: The estimator's default settings (frozen: one shared instance is every function's default).
DEFAULT_SETTINGS = TransmissibilitySettings()


def _positive_rate(sample_rate_hz: float) -> float:
    return _checks.sample_rate(sample_rate_hz, what="sample_rate_hz")


class TransmissibilityPeak(NamedTuple):
    """Largest |H1| among the coherent bins of a band: frequency in Hz, gain, phase in rad, coherence."""

    frequency_hz: float
    gain: float
    phase_rad: float
    coherence: float


@dataclass(frozen=True, eq=False)
class TransmissibilityEstimate:
    """Welch transmissibility estimate; every array is (F,) over ``frequencies_hz`` and read-only.

    ``h1``, ``h2`` are head/seat ratios (dimensionless, complex); ``seat_psd``, ``head_psd`` are one-sided
    densities in unit^2/Hz, ``cross_psd`` is G_xy = <conj(X) Y> in unit^2/Hz.
    """

    frequencies_hz: NDArray[np.float64]
    h1: NDArray[np.complex128]
    h2: NDArray[np.complex128]
    coherence: NDArray[np.float64]
    seat_psd: NDArray[np.float64]
    head_psd: NDArray[np.float64]
    cross_psd: NDArray[np.complex128]
    n_averages: int
    sample_rate_hz: float
    segment_samples: int
    step_samples: int
    settings: TransmissibilitySettings = field(repr=False)

    @property
    def resolution_hz(self) -> float:
        """Bin spacing in Hz (the requested resolution after rounding the segment to whole samples)."""
        return self.sample_rate_hz / self.segment_samples

    @property
    def record_samples(self) -> int:
        """Samples covered by the averaged segments."""
        return self.segment_samples + (self.n_averages - 1) * self.step_samples

    def coherent_mask(
        self, *, band_hz: tuple[float, float] | None = None, coherence_threshold: float | None = None,
        excitation_floor: float = EXCITATION_FLOOR,
    ) -> NDArray[np.bool_]:
        """(F,) bins inside the band (inclusive) whose coherence is above the threshold (settings by default)
        and whose input is excited: seat PSD at least ``excitation_floor`` of the band's largest.

        Coherence alone is not enough: where the seat input has no power (a sine's harmonics, a notch),
        H1 divides by almost nothing, while a nonlinear response at that frequency can still be coherent.
        """
        low, high = self.settings.band_hz if band_hz is None else band_hz
        threshold = self.settings.coherence_threshold if coherence_threshold is None else coherence_threshold
        in_band = (self.frequencies_hz >= low) & (self.frequencies_hz <= high)
        strongest = float(np.max(self.seat_psd[in_band], initial=0.0))
        with np.errstate(invalid="ignore"):
            return (
                in_band
                & (self.coherence > threshold)
                & (self.seat_psd >= excitation_floor * strongest)
                & (self.seat_psd > 0.0)
                & np.isfinite(self.h1)
            )

    def masked_h1(
        self, *, band_hz: tuple[float, float] | None = None, coherence_threshold: float | None = None
    ) -> NDArray[np.complex128]:
        """(F,) H1 with NaN on every bin outside `coherent_mask` (for publishing only trustworthy bins)."""
        return np.where(self.coherent_mask(band_hz=band_hz, coherence_threshold=coherence_threshold), self.h1, np.nan)

    def peak(
        self, *, band_hz: tuple[float, float] | None = None, coherence_threshold: float | None = None,
        excitation_floor: float = EXCITATION_FLOOR,
    ) -> TransmissibilityPeak | None:
        """Peak of |H1| over the coherent, excited bins of the band (:meth:`coherent_mask`), or None if no bin
        qualifies (documented, not raised)."""
        candidates = np.flatnonzero(self.coherent_mask(band_hz=band_hz, coherence_threshold=coherence_threshold,
                                                       excitation_floor=excitation_floor))
        if candidates.size == 0:
            return None
        i = int(candidates[np.argmax(np.abs(self.h1[candidates]))])
        value = complex(self.h1[i])
        return TransmissibilityPeak(
            float(self.frequencies_hz[i]), abs(value), math.atan2(value.imag, value.real), float(self.coherence[i])
        )


class SpectraSums(NamedTuple):
    seat_power: NDArray[np.float64]  # (F,) sum of |X|^2 over segments
    head_power: NDArray[np.float64]
    cross: NDArray[np.complex128]  # sum of conj(X) Y


def segment_spectra(
    both: NDArray[np.float64], taper: NDArray[np.float64], detrend: Detrend
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Per-segment |X|^2, |Y|^2, conj(X) Y, each (m, F), of (2, m, nperseg) seat and head segments."""
    if detrend is Detrend.CONSTANT:
        both = both - both.mean(axis=-1, keepdims=True)
    elif detrend is Detrend.LINEAR:
        both = scipy.signal.detrend(both, axis=-1, type="linear")
    spectra = scipy.fft.rfft(both * taper, axis=-1)
    seat, head = spectra[0], spectra[1]
    return seat.real**2 + seat.imag**2, head.real**2 + head.imag**2, np.conj(seat) * head


def segment_taper(settings: TransmissibilitySettings, plan: SegmentPlan) -> NDArray[np.float64]:
    return np.asarray(scipy.signal.get_window(settings.window.value, plan.segment_samples), dtype=np.float64)


def estimate_from_sums(
    sums: SpectraSums,
    n_averages: int,
    plan: SegmentPlan,
    taper: NDArray[np.float64],
    settings: TransmissibilitySettings,
) -> TransmissibilityEstimate:
    # One-sided density scaling as scipy.signal.csd: 1 / (fs sum w^2), doubled except DC and Nyquist.
    scale = np.full(sums.seat_power.shape, 2.0 / (plan.sample_rate_hz * float(np.sum(taper**2)) * n_averages))
    scale[0] /= 2.0
    if plan.segment_samples % 2 == 0:
        scale[-1] /= 2.0
    g_xx, g_yy, g_xy = sums.seat_power * scale, sums.head_power * scale, sums.cross * scale
    nan = np.full(g_xx.shape, np.nan)
    h1 = np.divide(g_xy, g_xx, out=nan.astype(np.complex128), where=g_xx > 0.0)
    h2 = np.divide(g_yy, np.conj(g_xy), out=nan.astype(np.complex128), where=np.abs(g_xy) > 0.0)
    coherence = np.divide(np.abs(g_xy) ** 2, g_xx * g_yy, out=nan.copy(), where=(g_xx > 0.0) & (g_yy > 0.0))
    frequencies = np.fft.rfftfreq(plan.segment_samples, d=1.0 / plan.sample_rate_hz).astype(np.float64)
    for array in (frequencies, h1, h2, coherence, g_xx, g_yy, g_xy):
        array.setflags(write=False)
    return TransmissibilityEstimate(
        frequencies_hz=frequencies,
        h1=h1,
        h2=h2,
        coherence=coherence,
        seat_psd=g_xx,
        head_psd=g_yy,
        cross_psd=g_xy,
        n_averages=n_averages,
        sample_rate_hz=plan.sample_rate_hz,
        segment_samples=plan.segment_samples,
        step_samples=plan.step_samples,
        settings=settings,
    )


def checked_signal(name: str, values: ArrayLike, *, offset: int = 0, allow_empty: bool = False) -> NDArray[np.float64]:
    array = _checks.as_float_array(name, values)
    if array.ndim != 1:
        raise InputSignalError(f"{name}: shape {array.shape}, expected a 1-D array of samples")
    if array.size == 0 and not allow_empty:
        raise InputSignalError(f"{name}: the array is empty, expected samples")
    _checks.finite_samples(name, array, offset=offset)
    return array

