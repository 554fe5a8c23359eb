"""Resampling of irregularly stamped signals onto a uniform time grid.

Spectral estimators (Welch transmissibility, frequency weighting) need a constant sample interval, while
ROS messages arrive with jittered stamps and occasional drop-outs. Everything here takes dt from the
stamps and never assumes a rate.

Method: linear interpolation onto the grid ``t_k = start_s + k / rate_hz`` for the integers ``k`` whose
``t_k`` lies inside ``[stamps_s[0], stamps_s[-1]]``. Linear interpolation is not an anti-aliasing
filter: resampling to a rate well below the input rate aliases the content above the new Nyquist
frequency, so low-pass first if you downsample. Near the output Nyquist frequency it also attenuates
(at most a factor sinc^2(f / rate_hz), about 3 % at f = rate_hz / 10); signals that share the same
stamps get the same interpolation, so a ratio such as a transmissibility is much less affected.

Gaps: an interval between consecutive stamps longer than ``max_gap_factor`` times the median interval
(default 5) is a drop-out, not jitter. It is never bridged silently: `resample_uniform` raises
`InputSignalError` naming the first gap; use `find_gaps` / `contiguous_spans` to cut the record into
gap-free pieces and resample each on its own.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from seated_occupant import _checks
from seated_occupant.errors import InputSignalError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_MAX_GAP_FACTOR",
    "Gap",
    "StreamingResampler",
    "UniformSignal",
    "contiguous_spans",
    "find_gaps",
    "median_rate_hz",
    "resample_uniform",
]

DEFAULT_MAX_GAP_FACTOR = 5.0
# Grid points may sit this fraction of a grid period outside the stamp range (float round-off of
# k / rate), so that an already uniform record keeps its last sample.
_GRID_TOLERANCE = 1e-9


class UniformSignal(NamedTuple):
    """A uniformly sampled signal: ``stamps_s`` (n,) s, ``values`` (n,) or (n, channels), rate in Hz."""

    stamps_s: NDArray[np.float64]
    values: NDArray[np.float64]
    rate_hz: float


class Gap(NamedTuple):
    """A drop-out between ``stamps_s[stop_index - 1]`` (``start_s``) and ``stamps_s[stop_index]`` (``stop_s``)."""

    stop_index: int
    start_s: float
    stop_s: float

    @property
    def duration_s(self) -> float:
        """Length of the drop-out, s."""
        return self.stop_s - self.start_s


def _checked_stamps(stamps_s: ArrayLike, *, minimum: int, name: str = "stamps") -> NDArray[np.float64]:
    stamps = _checks.as_float_array(name, stamps_s)
    if stamps.ndim != 1:
        raise InputSignalError(f"{name}: shape {stamps.shape}, expected a 1-D array of times in s")
    if stamps.size < minimum:
        raise InputSignalError(f"{name}: {stamps.size} sample(s), expected at least {minimum}")
    _checks.finite_samples(name, stamps)
    steps = np.diff(stamps)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        kind = "duplicate" if steps[i - 1] == 0.0 else "decreasing"
        raise InputSignalError(
            f"{name}: stamp {i - 1} is {float(stamps[i - 1])!r} s and stamp {i} is {float(stamps[i])!r} s ({kind}), "
            "expected strictly increasing stamps"
        )
    return stamps


def _checked_values(values: ArrayLike, n: int, *, name: str = "values") -> NDArray[np.float64]:
    array = _checks.as_float_array(name, values)
    if array.ndim not in (1, 2) or array.shape[0] != n:
        raise InputSignalError(f"{name}: shape {array.shape}, expected ({n},) or ({n}, channels) to match the stamps")
    _checks.finite_samples(name, array)
    return array


def median_rate_hz(stamps_s: ArrayLike) -> float:
    """Sample rate in Hz from the median interval of strictly increasing stamps (n,) in s, n >= 2."""
    stamps = _checked_stamps(stamps_s, minimum=2)
    return _checks.sample_rate(1.0 / float(np.median(np.diff(stamps))), what="stamps: median sample rate",
                               error=InputSignalError)


def find_gaps(stamps_s: ArrayLike, *, max_gap_factor: float = DEFAULT_MAX_GAP_FACTOR) -> tuple[Gap, ...]:
    """Intervals longer than ``max_gap_factor`` median intervals in strictly increasing stamps (n,) s."""
    factor = _checks.within("max_gap_factor", max_gap_factor, low=1.0, low_inclusive=False)
    stamps = _checked_stamps(stamps_s, minimum=2)
    steps = np.diff(stamps)
    limit = factor * float(np.median(steps))
    return tuple(Gap(int(i) + 1, float(stamps[i]), float(stamps[i + 1])) for i in np.flatnonzero(steps > limit))


def contiguous_spans(stamps_s: ArrayLike, *, max_gap_factor: float = DEFAULT_MAX_GAP_FACTOR) -> tuple[slice, ...]:
    """Index slices of the gap-free pieces of a record, in order; one slice if it has no gap."""
    gaps = find_gaps(stamps_s, max_gap_factor=max_gap_factor)
    edges = [0, *(gap.stop_index for gap in gaps), len(np.asarray(stamps_s))]
    return tuple(slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True))


def _grid_indices(origin_s: float, rate_hz: float, first_s: float, last_s: float) -> tuple[int, int]:
    """Integers k_lo..k_hi-1 with origin + k / rate inside [first, last] (with round-off tolerance)."""
    k_lo = math.ceil((first_s - origin_s) * rate_hz - _GRID_TOLERANCE)
    k_hi = math.floor((last_s - origin_s) * rate_hz + _GRID_TOLERANCE) + 1
    return k_lo, k_hi


def resample_uniform(
    stamps_s: ArrayLike,
    values: ArrayLike,
    *,
    rate_hz: float | None = None,
    start_s: float | None = None,
    max_gap_factor: float = DEFAULT_MAX_GAP_FACTOR,
) -> UniformSignal:
    """Linearly interpolate an irregularly stamped record onto a uniform grid.

    Args:
        stamps_s: (n,) strictly increasing times in s, n >= 2.
        values: (n,) or (n, channels) finite samples at those times (any unit, kept).
        rate_hz: output rate in Hz; default ``1 / median(diff(stamps_s))``.
        start_s: grid origin in s (grid ``start_s + k / rate_hz``); default ``stamps_s[0]``. Give two
            records the same origin and rate to put them on one common grid.
        max_gap_factor: an interval longer than this many median intervals is a gap.

    Returns:
        `UniformSignal` of the grid stamps (m,) s inside the stamp range, the interpolated values
        (m,) or (m, channels) and the rate in Hz.

    Raises:
        InputSignalError: fewer than 2 samples, non-finite stamp or value (the index is named),
            non-increasing stamps (both stamps named), a gap (the first is named), no grid point in range.
        ParameterError: ``rate_hz``, ``start_s`` or ``max_gap_factor`` out of range.
        InputSignalError: the median rate of the stamps is above MAX_SAMPLE_RATE_HZ.
    """
    stamps = _checked_stamps(stamps_s, minimum=2)
    array = _checked_values(values, stamps.size)
    gaps = find_gaps(stamps, max_gap_factor=max_gap_factor)
    if gaps:
        first = gaps[0]
        raise InputSignalError(
            f"stamps: {len(gaps)} gap(s) longer than {max_gap_factor:g} median intervals; the first is "
            f"{first.duration_s:.6g} s between stamp {first.stop_index - 1} ({first.start_s!r} s) and stamp "
            f"{first.stop_index} ({first.stop_s!r} s). Split the record with contiguous_spans() instead of "
            "bridging the gap"
        )
    rate = median_rate_hz(stamps) if rate_hz is None else _checks.sample_rate(rate_hz, what="rate_hz")
    origin = float(stamps[0]) if start_s is None else _checks.number("start_s", start_s, unit="s")
    k_lo, k_hi = _grid_indices(origin, rate, float(stamps[0]), float(stamps[-1]))
    if k_hi <= k_lo:
        raise InputSignalError(
            f"stamps: no point of the grid {origin!r} s + k / {rate:g} Hz lies in "
            f"[{float(stamps[0])!r}, {float(stamps[-1])!r}] s"
        )
    grid = origin + np.arange(k_lo, k_hi, dtype=np.float64) / rate
    return UniformSignal(grid, _interpolate(grid, stamps, array), rate)


def _interpolate(
    grid: NDArray[np.float64], stamps: NDArray[np.float64], values: NDArray[np.float64]
) -> NDArray[np.float64]:
    if values.ndim == 1:
        return np.interp(grid, stamps, values)
    return np.stack([np.interp(grid, stamps, column) for column in values.T], axis=1)


class StreamingResampler:
    """Chunk-by-chunk `resample_uniform` for live input: the concatenated output of `push` equals
    `resample_uniform` of the concatenated input with the same ``rate_hz`` and ``start_s``.

    The rate must be known up front (take it from the stamps of a first buffer with `median_rate_hz`).
    Memory is constant: only the last input sample is kept between chunks. A chunk that fails a check
    raises `InputSignalError` and leaves the state unchanged; after a gap, call `reset` and carry on.

    Args:
        rate_hz: output rate in Hz.
        start_s: grid origin in s; default the first stamp received after construction or `reset`.
        max_gap_s: longest accepted interval between consecutive stamps in s, across chunks too;
            default ``DEFAULT_MAX_GAP_FACTOR / rate_hz`` (assumes the output rate is about the input rate).
    """

    def __init__(self, *, rate_hz: float, start_s: float | None = None, max_gap_s: float | None = None) -> None:
        self._rate = _checks.sample_rate(rate_hz, what="rate_hz")
        self._max_gap = (DEFAULT_MAX_GAP_FACTOR / self._rate if max_gap_s is None
                         else _checks.positive("max_gap_s", max_gap_s, unit="s"))
        self._start_s = None if start_s is None else _checks.number("start_s", start_s, unit="s")
        self.reset()

    @property
    def rate_hz(self) -> float:
        """Output rate, Hz."""
        return self._rate

    def reset(self) -> None:
        """Forget the previous samples; the next chunk starts a new record (grid origin kept if given)."""
        self._origin: float | None = self._start_s
        # Last input sample (stamp s, value) of the previous chunk: the interpolation bridges chunks.
        self._last: tuple[float, NDArray[np.float64]] | None = None
        self._next_k: int | None = None

    def push(self, stamps_s: ArrayLike, values: ArrayLike) -> UniformSignal:
        """Add a chunk (k,) s and (k,) or (k, channels); return the grid samples it completes (maybe none)."""
        stamps = _checked_stamps(stamps_s, minimum=0, name="chunk stamps")
        array = _checked_values(values, stamps.size, name="chunk values")
        if stamps.size == 0:
            return UniformSignal(np.empty(0), array.copy(), self._rate)
        if self._last is not None:
            last_stamp, last_value = self._last
            if last_value.shape != array.shape[1:]:
                raise InputSignalError(
                    f"chunk values: shape {array.shape} does not continue the previous channels {last_value.shape}"
                )
            if stamps[0] <= last_stamp:
                raise InputSignalError(
                    f"chunk stamps: stamp 0 is {float(stamps[0])!r} s, not after the previous chunk's last stamp "
                    f"{last_stamp!r} s"
                )
            stamps = np.concatenate(([last_stamp], stamps))
            array = np.concatenate((last_value[np.newaxis], array))
        steps = np.diff(stamps)
        long = np.flatnonzero(steps > self._max_gap)
        if long.size:
            i = int(long[0])
            raise InputSignalError(
                f"chunk stamps: gap of {steps[i]:.6g} s (> max_gap_s {self._max_gap:.6g} s) between "
                f"{float(stamps[i])!r} s and {float(stamps[i + 1])!r} s; call reset() to start a new record"
            )
        origin = float(stamps[0]) if self._origin is None else self._origin
        k_lo, k_hi = _grid_indices(origin, self._rate, float(stamps[0]), float(stamps[-1]))
        if self._next_k is not None:
            k_lo = self._next_k
        grid = origin + np.arange(k_lo, max(k_hi, k_lo), dtype=np.float64) / self._rate
        out = _interpolate(grid, stamps, array) if grid.size else np.empty((0, *array.shape[1:]))
        self._origin = origin
        self._next_k = max(k_hi, k_lo)
        self._last = (float(stamps[-1]), array[-1].copy())
        return UniformSignal(grid, out, self._rate)
