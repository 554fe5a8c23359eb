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

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import NamedTuple

import numpy as np
import scipy.fft
import scipy.signal
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

from seated_occupant import _checks
from seated_occupant.errors import InputSignalError, ParameterError

__all__ = [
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


class _SpectraSums(NamedTuple):
    seat_power: NDArray[np.float64]  # (F,) sum of |X|^2 over segments
    head_power: NDArray[np.float64]
    cross: NDArray[np.complex128]  # sum of conj(X) Y


def _segment_spectra(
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


def _taper(settings: TransmissibilitySettings, plan: SegmentPlan) -> NDArray[np.float64]:
    return np.asarray(scipy.signal.get_window(settings.window.value, plan.segment_samples), dtype=np.float64)


def _estimate_from_sums(
    sums: _SpectraSums,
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


def _checked_signal(name: str, values: ArrayLike, *, offset: int = 0, allow_empty: bool = False) -> NDArray[np.float64]:
    array = _checks.as_float_array(name, values)
    if array.ndim != 1:
        raise InputSignalError(f"{name}: shape {array.shape}, expected a 1-D array of samples")
    if array.size == 0 and not allow_empty:
        raise InputSignalError(f"{name}: the array is empty, expected samples")
    _checks.finite_samples(name, array, offset=offset)
    return array


def estimate_transmissibility(
    seat: ArrayLike,
    head: ArrayLike,
    sample_rate_hz: float,
    *,
    settings: TransmissibilitySettings = TransmissibilitySettings(),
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
    x = _checked_signal("seat acceleration", seat)
    y = _checked_signal("head acceleration", head)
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
    taper = _taper(settings, plan)
    seat_power, head_power, cross = _segment_spectra(segments, taper, settings.detrend)
    sums = _SpectraSums(seat_power.sum(axis=0), head_power.sum(axis=0), cross.sum(axis=0))
    return _estimate_from_sums(sums, n_segments, plan, taper, settings)


def _checked_chunks(
    seat_chunk: ArrayLike, head_chunk: ArrayLike, offset: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    seat = _checked_signal("seat chunk", seat_chunk, offset=offset, allow_empty=True)
    head = _checked_signal("head chunk", head_chunk, offset=offset, allow_empty=True)
    if seat.size != head.size:
        raise InputSignalError(
            f"seat and head chunks must have the same length, got {seat.size} and {head.size} samples"
        )
    return seat, head


_Spectra = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]


class _SegmentStream:
    """Cuts a seat/head stream into segments on the grid 0, step, 2 step, ... and transforms each once.

    Between pushes it holds fewer than a segment of samples (a chunk longer than a segment grows the
    buffer only while it is cut).
    """

    def __init__(self, plan: SegmentPlan, taper: NDArray[np.float64], detrend: Detrend) -> None:
        self._plan, self._taper, self._detrend = plan, taper, detrend
        self.reset()

    def reset(self) -> None:
        # Seat (row 0) and head (row 1) samples from the start of the next segment.
        self._buffer = np.empty((2, 2 * self._plan.segment_samples))
        self.fill = 0

    def push(self, seat: NDArray[np.float64], head: NDArray[np.float64], *,
             newest: int | None = None) -> tuple[int, _Spectra | None]:
        """Add checked (k,) seat and head samples; return how many segments they completed and the spectra
        (:func:`_segment_spectra`, (m, F) each) of the last ``newest`` of those (all when None; None when
        none completed). Segments older than the newest ``newest`` are not transformed at all."""
        plan = self._plan
        filled = self.fill + seat.size
        if filled > self._buffer.shape[1]:
            grown = np.empty((2, max(filled, 2 * self._buffer.shape[1])))
            grown[:, : self.fill] = self._buffer[:, : self.fill]
            self._buffer = grown
        self._buffer[0, self.fill : filled] = seat
        self._buffer[1, self.fill : filled] = head
        available = (filled - plan.segment_samples) // plan.step_samples + 1 if filled >= plan.segment_samples else 0
        spectra = None
        if available:
            first = 0 if newest is None else max(0, available - newest)
            segments = sliding_window_view(self._buffer[:, :filled], plan.segment_samples, axis=-1)[
                :, np.arange(first, available) * plan.step_samples
            ]
            spectra = _segment_spectra(segments, self._taper, self._detrend)
            consumed = available * plan.step_samples
            remaining = self._buffer[:, consumed:filled].copy()
            if self._buffer.shape[1] > 2 * plan.segment_samples:
                self._buffer = np.empty((2, 2 * plan.segment_samples))
            filled -= consumed
            self._buffer[:, :filled] = remaining
        self.fill = filled
        return available, spectra


class _ChunkedEstimator:
    """What the chunked estimators share: settings, segmentation, taper, the segment stream, samples fed."""

    def __init__(self, sample_rate_hz: float, settings: TransmissibilitySettings) -> None:
        if not isinstance(settings, TransmissibilitySettings):
            raise ParameterError(f"settings: {_checks.describe(settings)}, expected a TransmissibilitySettings")
        self._settings = settings
        self._plan = settings.segment_plan(sample_rate_hz)
        self._taper = _taper(settings, self._plan)
        self._segments = _SegmentStream(self._plan, self._taper, settings.detrend)
        self._samples_received = 0

    @property
    def settings(self) -> TransmissibilitySettings:
        """The Welch settings of every estimate."""
        return self._settings

    @property
    def plan(self) -> SegmentPlan:
        """Segmentation at this stream's sample rate."""
        return self._plan

    @property
    def samples_received(self) -> int:
        """Samples fed since construction (or the last reset)."""
        return self._samples_received

    def _take(self, seat_chunk: ArrayLike, head_chunk: ArrayLike, *,
              newest: int | None = None) -> tuple[int, _Spectra | None]:
        """Check and cut a chunk (:meth:`_SegmentStream.push`); a chunk failing a check is not taken in."""
        seat, head = _checked_chunks(seat_chunk, head_chunk, self._samples_received)
        completed = self._segments.push(seat, head, newest=newest)
        self._samples_received += seat.size
        return completed


class WindowedEstimate(NamedTuple):
    """A streaming estimate and the samples it covers: stream indices [start, stop), times [start, stop) s."""

    estimate: TransmissibilityEstimate
    start_sample: int
    stop_sample: int
    start_time_s: float
    stop_time_s: float


class StreamingTransmissibility(_ChunkedEstimator):
    """Sliding-window transmissibility of a live, uniformly sampled seat/head stream.

    Segments sit on the fixed grid 0, step, 2 step, ... of the stream. The window is the last
    ``K`` completed segments, K the largest count fitting in ``window_s`` (so the window is at most
    ``window_s`` long); while fewer than K have completed it holds all of them. `estimate_transmissibility`
    on the window's samples (``stop_sample - start_sample`` of them) gives the same curve, to round-off.
    An update falls due once ``min_averages`` segments exist and then whenever
    ``update_interval_s`` (rounded to whole steps, at least one) worth of segments has completed since
    the last update. Each push costs the FFTs of its new segments plus a sum over K stored spectra;
    memory is constant (K x F spectra and less than one segment of samples).

    Args:
        sample_rate_hz: stream rate in Hz (from the stamps).
        settings: as for `estimate_transmissibility`.
        window_s: window length in s.
        update_interval_s: time between updates in s.
        start_time_s: time of stream sample 0 in s, used for the window times.
    """

    def __init__(
        self,
        sample_rate_hz: float,
        *,
        settings: TransmissibilitySettings = TransmissibilitySettings(),
        window_s: float = 60.0,
        update_interval_s: float = 5.0,
        start_time_s: float = 0.0,
    ) -> None:
        super().__init__(sample_rate_hz, settings)
        plan, rate = self._plan, self._plan.sample_rate_hz
        window_samples = round(_checks.number("window_s", window_s, unit="s") * rate)
        capacity = (
            (window_samples - plan.segment_samples) // plan.step_samples + 1
            if window_samples >= plan.segment_samples
            else 0
        )
        if capacity < settings.min_averages:
            raise ParameterError(
                f"window_s {window_s!r} s holds {capacity} segment(s) of {plan.segment_samples} samples; "
                f"min_averages {settings.min_averages} needs window_s >= {plan.min_record_samples / rate:.6g} s"
            )
        interval = _checks.positive("update_interval_s", update_interval_s, unit="s")
        self._update_every = max(1, math.floor(interval * rate / plan.step_samples + 0.5))  # round half up
        self._capacity = int(capacity)
        self._start_time_s = _checks.number("start_time_s", start_time_s, unit="s")
        bins = plan.segment_samples // 2 + 1
        self._seat_power = np.zeros((capacity, bins))
        self._head_power = np.zeros((capacity, bins))
        self._cross = np.zeros((capacity, bins), dtype=np.complex128)
        self.reset()

    @property
    def window_segments(self) -> int:
        """K, the segments averaged once the window is full."""
        return self._capacity

    @property
    def update_interval_s(self) -> float:
        """Actual time between updates in s (a whole number of segment steps)."""
        return self._update_every * self._plan.step_samples / self._plan.sample_rate_hz

    @property
    def buffered_samples(self) -> int:
        """Samples held for the next, incomplete segment (always fewer than a segment)."""
        return self._segments.fill

    @property
    def latest(self) -> WindowedEstimate | None:
        """The estimate of the last update, or None before the first."""
        return self._latest

    def reset(self) -> None:
        """Drop all data (e.g. after an input gap); sample indices and times restart at 0 / start_time_s."""
        self._segments_done = 0
        self._samples_received = 0
        self._segments.reset()
        self._segments_at_update: int | None = None
        self._latest: WindowedEstimate | None = None

    def push(self, seat_chunk: ArrayLike, head_chunk: ArrayLike) -> WindowedEstimate | None:
        """Add (k,) seat and (k,) head samples (k may be 0); return a new estimate if an update fell due.

        If several updates fell due within one chunk, only the latest window is estimated. A chunk that
        fails a check raises InputSignalError and is not taken in.
        """
        # Segments that would leave the window within this same chunk are not transformed at all.
        available, spectra = self._take(seat_chunk, head_chunk, newest=self._capacity)
        if spectra is not None:
            slots = (self._segments_done + np.arange(available - spectra[0].shape[0], available)) % self._capacity
            self._seat_power[slots], self._head_power[slots], self._cross[slots] = spectra
            self._segments_done += available
        due = self._segments_done >= self._settings.min_averages and (
            self._segments_at_update is None or self._segments_done - self._segments_at_update >= self._update_every
        )
        if not due:
            return None
        self._segments_at_update = self._segments_done
        self._latest = self.current()
        return self._latest

    def current(self) -> WindowedEstimate | None:
        """Estimate of the present window regardless of the update schedule; None below min_averages segments."""
        count = min(self._segments_done, self._capacity)
        if count < self._settings.min_averages:
            return None
        rows = slice(None) if count == self._capacity else slice(0, count)
        sums = _SpectraSums(
            self._seat_power[rows].sum(axis=0), self._head_power[rows].sum(axis=0), self._cross[rows].sum(axis=0)
        )
        estimate = _estimate_from_sums(sums, count, self._plan, self._taper, self._settings)
        start = (self._segments_done - count) * self._plan.step_samples
        stop = (self._segments_done - 1) * self._plan.step_samples + self._plan.segment_samples
        rate = self._plan.sample_rate_hz
        return WindowedEstimate(
            estimate, start, stop, self._start_time_s + start / rate, self._start_time_s + stop / rate
        )


class RecordTransmissibility(_ChunkedEstimator):
    """Whole-record transmissibility of a uniformly sampled seat/head stream fed in chunks.

    Segments sit on the grid 0, step, 2 step, ... of the stream; each is transformed once as it
    completes and added to running sums, so :meth:`estimate` equals `estimate_transmissibility` on all
    samples pushed so far (a trailing part shorter than a segment is left out, as there), to round-off.
    Memory is constant: three (F,) sums and less than one segment of samples.

    Args:
        sample_rate_hz: stream rate in Hz (from the stamps).
        settings: as for `estimate_transmissibility` (its ``min_averages`` and peak rule apply).
    """

    def __init__(self, sample_rate_hz: float, *,
                 settings: TransmissibilitySettings = TransmissibilitySettings()) -> None:
        super().__init__(sample_rate_hz, settings)
        bins = self._plan.segment_samples // 2 + 1
        self._sums = _SpectraSums(np.zeros(bins), np.zeros(bins), np.zeros(bins, dtype=np.complex128))
        self._n_averages = 0

    @property
    def n_averages(self) -> int:
        """Segments summed so far."""
        return self._n_averages

    def push(self, seat_chunk: ArrayLike, head_chunk: ArrayLike) -> None:
        """Add (k,) seat and (k,) head samples (k may be 0). A chunk that fails a check raises
        InputSignalError and is not taken in."""
        completed, spectra = self._take(seat_chunk, head_chunk)
        if spectra is not None:
            for total, part in zip(self._sums, spectra, strict=True):
                total += part.sum(axis=0)
            self._n_averages += completed

    def estimate(self) -> TransmissibilityEstimate | None:
        """The estimate over every completed segment; None below ``settings.min_averages`` segments."""
        if self._n_averages < self._settings.min_averages:
            return None
        return _estimate_from_sums(self._sums, self._n_averages, self._plan, self._taper, self._settings)
