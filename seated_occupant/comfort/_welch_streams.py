"""The chunked Welch estimators: a sliding window over a live stream, and the whole record fed in chunks.

Both cut the stream into segments on the grid 0, step, 2 step, ... as they complete and keep only their
spectra (:mod:`._welch`), so each curve equals
:func:`~seated_occupant.comfort.transmissibility.estimate_transmissibility` over the same samples to
round-off. Imported from :mod:`seated_occupant.comfort.transmissibility`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

from seated_occupant import _checks
from seated_occupant.comfort._welch import (
    DEFAULT_SETTINGS,
    Detrend,
    SegmentPlan,
    SpectraSums,
    TransmissibilityEstimate,
    TransmissibilitySettings,
    checked_signal,
    estimate_from_sums,
    segment_spectra,
    segment_taper,
)
from seated_occupant.errors import InputSignalError, ParameterError

__all__ = ["RecordTransmissibility", "StreamingTransmissibility", "WindowedEstimate"]


def _checked_chunks(
    seat_chunk: ArrayLike, head_chunk: ArrayLike, offset: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    seat = checked_signal("seat chunk", seat_chunk, offset=offset, allow_empty=True)
    head = checked_signal("head chunk", head_chunk, offset=offset, allow_empty=True)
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
        (:func:`segment_spectra`, (m, F) each) of the last ``newest`` of those (all when None; None when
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
            spectra = segment_spectra(segments, self._taper, self._detrend)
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
        self._taper = segment_taper(settings, self._plan)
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

    def _take(self, seat_chunk: ArrayLike, head_chunk: ArrayLike, *, newest: int | None = None,
              checked: bool = False) -> tuple[int, _Spectra | None]:
        """Check (unless ``checked``: finite (k,) float64 arrays of one length already) and cut a chunk
        (:meth:`_SegmentStream.push`); a chunk failing a check is not taken in."""
        if checked:
            seat, head = np.asarray(seat_chunk, np.float64), np.asarray(head_chunk, np.float64)
        else:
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
        settings: TransmissibilitySettings = DEFAULT_SETTINGS,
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
        return self._push(seat_chunk, head_chunk, checked=False)

    def push_finite(self, seat: NDArray[np.float64], head: NDArray[np.float64]) -> WindowedEstimate | None:
        """:meth:`push` of samples the caller has checked already: (k,) float64 each, finite, one length (the
        live pipeline's merged blocks, whose input stages check every sample); not checked again."""
        return self._push(seat, head, checked=True)

    def _push(self, seat_chunk: ArrayLike, head_chunk: ArrayLike, *, checked: bool) -> WindowedEstimate | None:
        # Segments that would leave the window within this same chunk are not transformed at all.
        available, spectra = self._take(seat_chunk, head_chunk, newest=self._capacity, checked=checked)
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
        sums = SpectraSums(
            self._seat_power[rows].sum(axis=0), self._head_power[rows].sum(axis=0), self._cross[rows].sum(axis=0)
        )
        estimate = estimate_from_sums(sums, count, self._plan, self._taper, self._settings)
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
                 settings: TransmissibilitySettings = DEFAULT_SETTINGS) -> None:
        super().__init__(sample_rate_hz, settings)
        bins = self._plan.segment_samples // 2 + 1
        self._sums = SpectraSums(np.zeros(bins), np.zeros(bins), np.zeros(bins, dtype=np.complex128))
        self._n_averages = 0

    @property
    def n_averages(self) -> int:
        """Segments summed so far."""
        return self._n_averages

    def push(self, seat_chunk: ArrayLike, head_chunk: ArrayLike) -> None:
        """Add (k,) seat and (k,) head samples (k may be 0). A chunk that fails a check raises
        InputSignalError and is not taken in."""
        self._add(*self._take(seat_chunk, head_chunk))

    def push_finite(self, seat: NDArray[np.float64], head: NDArray[np.float64]) -> None:
        """:meth:`push` of samples the caller has checked already (as :meth:`StreamingTransmissibility.push_finite`);
        not checked again."""
        self._add(*self._take(seat, head, checked=True))

    def _add(self, completed: int, spectra: _Spectra | None) -> None:
        if spectra is not None:
            for total, part in zip(self._sums, spectra, strict=True):
                total += part.sum(axis=0)
            self._n_averages += completed

    def restart(self) -> None:
        """The stream was interrupted: drop the incomplete segment; the completed segments' sums stay."""
        self._segments.reset()

    def estimate(self) -> TransmissibilityEstimate | None:
        """The estimate over every completed segment; None below ``settings.min_averages`` segments."""
        if self._n_averages < self._settings.min_averages:
            return None
        return estimate_from_sums(self._sums, self._n_averages, self._plan, self._taper, self._settings)
