"""Compiled (numba) kernels behind the weightings and the ISO 2631-1 metrics.

Batch and streaming forms both call these kernels (batch: once on the whole record), so they agree
sample for sample by construction, whatever the chunking. The kernels process one chunk per call and
keep their state in caller-owned numpy arrays (constant memory apart from the 1 s window buffers).

Start of the filters: the callers buffer the first ``start_window_s`` of input (:class:`StartWindow`)
and start every filter in the steady state of a constant input at the mean of that window
(:func:`start_level`, :func:`start_metrics_state`); only then do the kernels run, on the buffered rows
first. A batch run goes through the same buffer, so both forms start from the same bits.

Long sums (integral of a^2 for r.m.s., of a^4 for VDV, the sliding 1 s window of the running r.m.s.)
use compensated summation (Neumaier's scheme, with Knuth's branch-free TwoSum for the exact rounding
error of each addition): (sum, compensation) pairs whose error stays at a few ulp of the result
instead of growing with the number of samples, so hours of streaming equal an exact sum to about
1e-15 of the overall r.m.s. No fastmath: it would let the compiler remove the compensation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np
from numba import njit  # applied as @njit(): numba's stubs type a kernel's calls from its annotations then

from seated_occupant._jit_cache import cache_kernels
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = [
    "ChannelTotals",
    "MetricsState",
    "StartWindow",
    "copy_state",
    "metrics_chunk",
    "new_metrics_state",
    "run_chunk",
    "sos_filter_chunk",
    "start_level",
    "start_metrics_state",
    "totals",
]

# The kernel takes few, packed arrays: numba's dispatch costs time per array argument and more per Python
# scalar, which is what a chunk of one sample pays (benchmarks/README.md has the streaming costs).
SECTIONS = 4  # every weighting has at most four second-order sections; shorter ones are padded
# MetricsState.coefficients[c, s]: scipy sos row b0 b1 b2 1 a1 a2, then the unit steady state zi0 zi1.
ZI = 6
# MetricsState.accumulators[c]: filter state (2 per section), then sums; "+1" columns hold Neumaier
# compensations.
SUM_SQ, SUM_4TH, WINDOW_SUM, RAW_SUM, RAW_SUM_SQ = 8, 10, 12, 14, 16
# Running r.m.s. are kept squared (MAX_MS_*: MTVV^2, RUNNING_MS: latest value^2): the square root is
# monotonic, so it is taken once at the end, not per sample.
PEAK, MAX_MS_LINEAR, EXP_MEAN_SQ, MAX_MS_EXPONENTIAL = 18, 19, 20, 21
RAW_REFERENCE, RAW_MIN, RAW_MAX, RUNNING_MS = 22, 23, 24, 25
N_ACCUMULATORS = 26
# MetricsState.counters: STARTED (filters started, see start_metrics_state), COUNT samples fed to the kernel,
# ACCUMULATED of them in the metrics (after the SETTLE ones), EXPONENTIAL running r.m.s. flag, then the
# input column of each channel.
STARTED, WINDOW_POS, COUNT, ACCUMULATED, SETTLE, EXPONENTIAL, COLUMNS = 0, 1, 2, 3, 4, 5, 6
BAD_SHAPE = -2  # metrics_chunk: the arrays do not fit (see there)


@njit()
def sos_filter_chunk(x: NDArray[np.float64], sos: NDArray[np.float64], state: NDArray[np.float64],
                     out: NDArray[np.float64]) -> int:
    """Transposed-direct-form-II cascade over one chunk ``x`` (n,), written to ``out`` (n,).

    ``sos`` (S, 6) scipy layout; ``state`` (S, 2) is updated (the caller sets its start, see
    :func:`start_level`). Returns -1, or the index of the first non-finite sample, in which case nothing
    is changed.
    """
    n = x.shape[0]
    for i in range(n):
        if not math.isfinite(x[i]):
            return i
    for i in range(n):
        v = x[i]
        for s in range(sos.shape[0]):
            y = sos[s, 0] * v + state[s, 0]
            state[s, 0] = sos[s, 1] * v - sos[s, 4] * y + state[s, 1]
            state[s, 1] = sos[s, 2] * v - sos[s, 5] * y
            v = y
        out[i] = v
    return -1


def start_level(samples: NDArray[np.float64]) -> NDArray[np.float64]:
    """Start level of each column of ``samples`` (k, m), k >= 1: the correctly rounded mean (math.fsum),
    so that a batch and a streaming run that buffered the same samples start from the same bits."""
    k = samples.shape[0]
    return np.array([math.fsum(samples[:, j]) / k for j in range(samples.shape[1])], dtype=np.float64)


@njit()
def _compensated_add(total: float, compensation: float, value: float) -> tuple[float, float]:
    """One compensated step on a (total, compensation) pair held in locals: Knuth's branch-free TwoSum
    gives the exact rounding error of ``total + value`` (Neumaier's result, without a branch)."""
    t = total + value
    back = t - total
    compensation += (total - (t - back)) + (value - back)
    return t, compensation


@njit()
def metrics_chunk(x: NDArray[np.float64], counters: NDArray[np.int64], coefficients: NDArray[np.float64],
                  acc: NDArray[np.float64], window: NDArray[np.float64], params: NDArray[np.float64],
                  out_weighted: NDArray[np.float64], out_running: NDArray[np.float64]) -> int:
    """Weight and accumulate every channel over one chunk.

    ``x`` (n, n_inputs) raw acceleration; channel ``c`` reads column ``counters[COLUMNS + c]``, filters
    it with the four sections ``coefficients[c]`` (layout at the top of the module) and accumulates into
    ``acc[c]``; ``window`` (C, W) holds the last W squared weighted samples (linear running r.m.s.,
    ISO 2631-1 Eq. 2); the exponential running mean square (Eq. 3) is ``m = keep m + gain a^2`` with
    ``params = [keep, gain]``. Outputs ``out_weighted`` and ``out_running``
    (n, C; pass (0, C) arrays to skip them): weighted acceleration and the linear (``exponential``
    false) or exponential running r.m.s. The first ``counters[SETTLE]`` samples are filtered but left
    out of every metric (running r.m.s. output 0). The filter states must have been started
    (:func:`start_metrics_state`). Returns -1; the row of the first non-finite input sample; or
    ``BAD_SHAPE`` if ``x`` lacks a channel's column or the outputs are not both (0, C) or both (>= n, C)
    (numba does no bounds checks). Nothing is changed unless -1 is returned.

    Channel-major loops with the state in local scalars: the compiler cannot keep array elements in
    registers across stores (the arrays might alias), which made a sample-major loop twice as slow.
    """
    n = x.shape[0]
    n_channels = coefficients.shape[0]
    width = window.shape[1]
    exp_keep, exp_gain = params[0], params[1]
    exponential = counters[EXPONENTIAL] != 0
    store = out_weighted.shape[0] > 0
    if out_weighted.shape[1] != n_channels or out_running.shape[1] != n_channels or (
            store != (out_running.shape[0] > 0)) or (store and (out_weighted.shape[0] < n or out_running.shape[0] < n)):
        return BAD_SHAPE
    for c in range(n_channels):
        if counters[COLUMNS + c] >= x.shape[1]:
            return BAD_SHAPE
    for i in range(n):
        for c in range(n_channels):
            if not math.isfinite(x[i, counters[COLUMNS + c]]):
                return i
    if n == 0:
        return -1
    settle = counters[SETTLE]
    for c in range(n_channels):
        column = counters[COLUMNS + c]
        k = coefficients[c]
        b00, b01, b02, a01, a02 = k[0, 0], k[0, 1], k[0, 2], k[0, 4], k[0, 5]
        b10, b11, b12, a11, a12 = k[1, 0], k[1, 1], k[1, 2], k[1, 4], k[1, 5]
        b20, b21, b22, a21, a22 = k[2, 0], k[2, 1], k[2, 2], k[2, 4], k[2, 5]
        b30, b31, b32, a31, a32 = k[3, 0], k[3, 1], k[3, 2], k[3, 4], k[3, 5]
        z00, z01, z10, z11 = acc[c, 0], acc[c, 1], acc[c, 2], acc[c, 3]
        z20, z21, z30, z31 = acc[c, 4], acc[c, 5], acc[c, 6], acc[c, 7]
        sum_sq, sum_sq_c = acc[c, SUM_SQ], acc[c, SUM_SQ + 1]
        sum_4th, sum_4th_c = acc[c, SUM_4TH], acc[c, SUM_4TH + 1]
        win, win_c = acc[c, WINDOW_SUM], acc[c, WINDOW_SUM + 1]
        raw_sum, raw_sum_c = acc[c, RAW_SUM], acc[c, RAW_SUM + 1]
        raw_sq, raw_sq_c = acc[c, RAW_SUM_SQ], acc[c, RAW_SUM_SQ + 1]
        peak, max_ms_linear, max_ms_exponential = acc[c, PEAK], acc[c, MAX_MS_LINEAR], acc[c, MAX_MS_EXPONENTIAL]
        exp_mean_square = acc[c, EXP_MEAN_SQ]
        raw_reference, raw_min, raw_max = acc[c, RAW_REFERENCE], acc[c, RAW_MIN], acc[c, RAW_MAX]
        pos, count = counters[WINDOW_POS], counters[COUNT]
        for i in range(n):
            raw = x[i, column]
            y = b00 * raw + z00
            z00 = b01 * raw - a01 * y + z01
            z01 = b02 * raw - a02 * y
            v = b10 * y + z10
            z10 = b11 * y - a11 * v + z11
            z11 = b12 * y - a12 * v
            y = b20 * v + z20
            z20 = b21 * v - a21 * y + z21
            z21 = b22 * v - a22 * y
            v = b30 * y + z30
            z30 = b31 * y - a31 * v + z31
            z31 = b32 * y - a32 * v
            count += 1
            if count <= settle:
                if store:
                    out_weighted[i, c] = v
                    out_running[i, c] = 0.0
                continue
            square = v * v
            sum_sq, sum_sq_c = _compensated_add(sum_sq, sum_sq_c, square)
            sum_4th, sum_4th_c = _compensated_add(sum_4th, sum_4th_c, square * square)
            peak = max(peak, abs(v))
            # Sliding window: add the new square, remove the one leaving (zero while filling, i.e. the
            # signal is taken as zero before the record starts, which can only lower the early values).
            win, win_c = _compensated_add(win, win_c, square)
            win, win_c = _compensated_add(win, win_c, -window[c, pos])
            window[c, pos] = square
            pos = pos + 1 if pos + 1 < width else 0
            mean_square = (win + win_c) / width
            max_ms_linear = max(max_ms_linear, mean_square)
            exp_mean_square = exp_keep * exp_mean_square + exp_gain * square
            max_ms_exponential = max(max_ms_exponential, exp_mean_square)
            if store:
                out_weighted[i, c] = v
                running = exp_mean_square if exponential else mean_square
                out_running[i, c] = math.sqrt(running) if running > 0.0 else 0.0
            # Unweighted statistics about the start level (avoids cancellation with a gravity offset).
            deviation = raw - raw_reference
            raw_sum, raw_sum_c = _compensated_add(raw_sum, raw_sum_c, deviation)
            raw_sq, raw_sq_c = _compensated_add(raw_sq, raw_sq_c, deviation * deviation)
            raw_min = min(raw_min, raw)
            raw_max = max(raw_max, raw)
        acc[c, 0], acc[c, 1], acc[c, 2], acc[c, 3] = z00, z01, z10, z11
        acc[c, 4], acc[c, 5], acc[c, 6], acc[c, 7] = z20, z21, z30, z31
        acc[c, SUM_SQ], acc[c, SUM_SQ + 1] = sum_sq, sum_sq_c
        acc[c, SUM_4TH], acc[c, SUM_4TH + 1] = sum_4th, sum_4th_c
        acc[c, WINDOW_SUM], acc[c, WINDOW_SUM + 1] = win, win_c
        acc[c, RAW_SUM], acc[c, RAW_SUM + 1] = raw_sum, raw_sum_c
        acc[c, RAW_SUM_SQ], acc[c, RAW_SUM_SQ + 1] = raw_sq, raw_sq_c
        acc[c, PEAK], acc[c, MAX_MS_LINEAR], acc[c, MAX_MS_EXPONENTIAL] = peak, max_ms_linear, max_ms_exponential
        acc[c, EXP_MEAN_SQ] = exp_mean_square
        acc[c, RUNNING_MS] = exp_mean_square if exponential else (win + win_c) / width
        acc[c, RAW_MIN], acc[c, RAW_MAX] = raw_min, raw_max
    measured = max(0, min(n, counters[COUNT] + n - settle))
    counters[COUNT] += n
    counters[ACCUMULATED] += measured
    counters[WINDOW_POS] = (counters[WINDOW_POS] + measured) % width
    return -1


@dataclass(frozen=True, eq=False)
class MetricsState:
    """Everything :func:`metrics_chunk` needs for C channels and a W-sample window."""

    counters: NDArray[np.int64]  # (COLUMNS + C,)
    coefficients: NDArray[np.float64]  # (C, SECTIONS, 8)
    accumulators: NDArray[np.float64]  # (C, N_ACCUMULATORS)
    window: NDArray[np.float64]  # (C, W)
    params: NDArray[np.float64]  # (2,) exponential keep and gain


_IDENTITY_SECTION = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])


def new_metrics_state(sections: list[tuple[NDArray[np.float64], NDArray[np.float64]] | None],
                      columns: list[int], *, sample_rate_hz: float, tau_s: float, exponential: bool,
                      settle_samples: int = 0) -> MetricsState:
    """Fresh state; ``sections[c]`` is ``(sos, zi_unit)`` of channel c or None (unweighted); the first
    ``settle_samples`` samples are filtered but not measured."""
    n_sections = SECTIONS
    if any(pair is not None and pair[0].shape[0] > SECTIONS for pair in sections):
        raise ParameterError(f"sections: a weighting has more than {SECTIONS} second-order sections")
    n_channels = len(sections)
    coefficients = np.tile(_IDENTITY_SECTION, (n_channels, n_sections, 1))
    for c, pair in enumerate(sections):
        if pair is not None:
            coefficients[c, : pair[0].shape[0], :ZI] = pair[0]
            coefficients[c, : pair[1].shape[0], ZI:] = pair[1]
    width = max(1, int(round(tau_s * sample_rate_hz)))
    exp_gain = -math.expm1(-1.0 / (tau_s * sample_rate_hz))
    counters = np.zeros(COLUMNS + n_channels, dtype=np.int64)
    counters[SETTLE] = settle_samples
    counters[EXPONENTIAL] = int(exponential)
    counters[COLUMNS:] = columns
    return MetricsState(counters=counters, coefficients=coefficients,
                        accumulators=np.zeros((n_channels, N_ACCUMULATORS)), window=np.zeros((n_channels, width)),
                        params=np.array([1.0 - exp_gain, exp_gain]))


def start_metrics_state(state: MetricsState, levels: NDArray[np.float64]) -> None:
    """Start every channel's filters in the steady state of a constant input ``levels[column]`` (one per
    input column, m/s^2): a constant input gives zero weighted output and no start-up transient. The
    unweighted statistics are then accumulated about that level."""
    level = levels[state.counters[COLUMNS:]]
    acc = state.accumulators
    for s in range(SECTIONS):
        acc[:, 2 * s] = state.coefficients[:, s, ZI] * level
        acc[:, 2 * s + 1] = state.coefficients[:, s, ZI + 1] * level
    acc[:, RAW_REFERENCE] = level
    acc[:, RAW_MIN] = math.inf
    acc[:, RAW_MAX] = -math.inf
    state.counters[STARTED] = 1


def copy_state(state: MetricsState) -> MetricsState:
    """An independent copy of ``state`` (the coefficients and parameters, never written, are shared)."""
    return MetricsState(counters=state.counters.copy(), coefficients=state.coefficients,
                        accumulators=state.accumulators.copy(), window=state.window.copy(), params=state.params)


class StartWindow:
    """The first ``capacity`` input rows (``width`` columns), held until full; their mean is the level the
    filters start from (:func:`start_level`). Constant memory: one (capacity, width) array."""

    def __init__(self, capacity: int, width: int) -> None:
        if capacity < 1:
            raise ParameterError(f"start window: {capacity} samples; it must hold at least 1")
        self._buffer = np.empty((capacity, width))
        self.count = 0

    @property
    def capacity(self) -> int:
        """Rows the window holds."""
        return self._buffer.shape[0]

    @property
    def missing(self) -> int:
        """Rows still needed to fill the window."""
        return self.capacity - self.count

    def take(self, rows: NDArray[np.float64]) -> int:
        """Copy as many leading ``rows`` as still fit; returns how many were taken."""
        taken = min(self.missing, rows.shape[0])
        self._buffer[self.count:self.count + taken] = rows[:taken]
        self.count += taken
        return cast("int", taken)

    @property
    def rows(self) -> NDArray[np.float64]:
        """The buffered rows (a C-contiguous view)."""
        return self._buffer[:self.count]

    def level(self) -> NDArray[np.float64]:
        """Mean of each column over the buffered rows (at least one row must be buffered)."""
        return start_level(self.rows)


def run_chunk(state: MetricsState, x: NDArray[np.float64], out_weighted: NDArray[np.float64],
              out_running: NDArray[np.float64]) -> int:
    """One :func:`metrics_chunk` call on ``state``; returns its -1 / bad-row / BAD_SHAPE code."""
    return int(metrics_chunk(x, state.counters, state.coefficients, state.accumulators, state.window, state.params,
                             out_weighted, out_running))


class ChannelTotals(NamedTuple):
    """Accumulated sums of one channel (weighted values in m/s^2, sums over samples)."""

    n_samples: int  # samples measured (after the settling ones)
    window_samples: int
    sum_sq: float  # sum of a_w^2
    sum_4th: float  # sum of a_w^4
    peak: float  # max |a_w|
    mtvv_linear: float
    mtvv_exponential: float
    running: float  # latest running r.m.s. (chosen method)
    samples_fed: int  # samples weighted, settling ones included
    settle_samples: int  # leading samples weighted but not measured
    raw_reference: float  # start level of the channel's input (m/s^2)
    raw_sum_deviation: float  # sum of (x - raw_reference)
    raw_sum_sq_deviation: float  # sum of (x - raw_reference)^2
    raw_min: float
    raw_max: float


def totals(state: MetricsState) -> tuple[ChannelTotals, ...]:
    """Compensated totals of every channel."""
    acc = state.accumulators
    n = int(state.counters[ACCUMULATED])
    return tuple(
        ChannelTotals(
            n_samples=n, window_samples=state.window.shape[1],
            sum_sq=float(acc[c, SUM_SQ] + acc[c, SUM_SQ + 1]), sum_4th=float(acc[c, SUM_4TH] + acc[c, SUM_4TH + 1]),
            peak=float(acc[c, PEAK]), mtvv_linear=math.sqrt(max(acc[c, MAX_MS_LINEAR], 0.0)),
            mtvv_exponential=math.sqrt(max(acc[c, MAX_MS_EXPONENTIAL], 0.0)),
            running=math.sqrt(max(acc[c, RUNNING_MS], 0.0)), samples_fed=int(state.counters[COUNT]),
            settle_samples=int(state.counters[SETTLE]), raw_reference=float(acc[c, RAW_REFERENCE]),
            raw_sum_deviation=float(acc[c, RAW_SUM] + acc[c, RAW_SUM + 1]),
            raw_sum_sq_deviation=float(acc[c, RAW_SUM_SQ] + acc[c, RAW_SUM_SQ + 1]),
            raw_min=float(acc[c, RAW_MIN]), raw_max=float(acc[c, RAW_MAX]),
        )
        for c in range(acc.shape[0])
    )


# The kernels above compile in no other module of the package: their cache is stamped with this file.
cache_kernels(__file__, globals())
