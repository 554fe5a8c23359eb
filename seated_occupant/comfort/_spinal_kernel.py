"""Compiled (numba) kernels of the ISO 2631-5 spinal response and its peaks (private).

Every filter here is a sum of complex one-pole sections ``w <- q w + c u`` whose doubled real part is the
section's output (each stands for a conjugate pair of real-signal poles). The rotating state keeps its
size near the signal's and passes a rounding error on with gain ``1 / |1 - q|`` only, where a direct-form
biquad with poles near z = 1 would amplify it by ``1 / |1 - q|^2``: the 0.01 Hz high pass stays exact to
about 1e-9 up to 1 MHz. The kernels process one chunk per call and keep their state in caller-owned
arrays, so any chunking gives the same bits.

Peaks (ISO 2631-5 clause 5.3): a run of samples > 0 is one positive half-cycle; its largest sample is
the peak, final when a sample <= 0 ends the run. Every peak enters the sum of the sixth powers, which
is compensated (Knuth's TwoSum, as comfort/streaming.py does for the ISO 2631-1 sums); the peak count
takes those above :data:`COUNT_FLOOR` only (docs/exposure.md section 2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from seated_occupant import limits
from seated_occupant._jit_cache import cache_kernels
from seated_occupant.comfort import streaming
from seated_occupant.comfort.streaming import _compensated_add

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = ["BAD_SHAPE", "COUNT_FLOOR", "DIRECT", "IN_RUN", "LARGEST", "LEVEL", "PEAKS", "RUN_MAX", "SAMPLES",
           "SECTIONS_AT", "SUM6", "SUM6_C", "close_run", "condition_chunk", "first_bad", "new_state", "peaks_chunk",
           "response_chunk"]

# state (float64; few arrays, since numba's dispatch costs time per array argument): the start level
# subtracted from the input; the peak tracking: whether a run is open (0/1), the open run's maximum, the
# compensated sum of the closed peaks' sixth powers, the largest closed peak, the closed peaks counted
# (above COUNT_FLOOR), the samples filtered (counts are exact in float64 up to 2^53); then (re, im) of
# each section, row order.
LEVEL, IN_RUN, RUN_MAX, SUM6, SUM6_C, LARGEST, PEAKS, SAMPLES, SECTIONS_AT = 0, 1, 2, 3, 4, 5, 6, 7, 8
# coefficients (1 + S, 5): q.real, q.imag, c.real, c.imag and a direct term d: the section outputs
# d u + 2 Re w. Row 0 is the high pass (the only row with a direct term), rows 1 ... S the band-limited
# Formula 1, summed.
DIRECT = 4
BAD_SHAPE = -2
# Peaks up to 0.1 m/s^2, the clause 5.1 offset tolerance at rest, are not counted: they are sensor noise,
# the ring of the response and the FFT path's non-causal ripple, and weigh nothing in D_z ((0.1 / 10)^6
# = 1e-12 of a 10 m/s^2 peak), but would swamp the count.
COUNT_FLOOR = 0.1
_LIMIT = limits.MAX_ACCELERATION_MPS2


def new_state(sections: int) -> NDArray[np.float64]:
    """A zero state for ``sections`` rows of coefficients (0: peak tracking alone)."""
    return np.zeros(SECTIONS_AT + 2 * sections)


@njit()
def first_bad(x: NDArray[np.float64]) -> int:
    """Index of the first sample that is not finite or beyond the physical limit, or -1."""
    for i in range(x.shape[0]):
        if not abs(x[i]) <= _LIMIT:  # also true for NaN
            return i
    return -1


@njit()
def _peak_step(v: float, in_run: bool, run_max: float, total: float, compensation: float, largest: float,
               peaks: float) -> tuple[bool, float, float, float, float, float]:
    """One sample ``v`` of the response through the peak rule (see the module docstring)."""
    if v > 0.0:
        return True, max(run_max, v), total, compensation, largest, peaks
    if in_run:
        square = run_max * run_max
        total, compensation = _compensated_add(total, compensation, square * square * square)
        counted = peaks + 1.0 if run_max > COUNT_FLOOR else peaks
        return False, 0.0, total, compensation, max(largest, run_max), counted
    return False, run_max, total, compensation, largest, peaks


@njit()
def condition_chunk(x: NDArray[np.float64], coefficients: NDArray[np.float64], state: NDArray[np.float64],
                    out: NDArray[np.float64]) -> int:
    """Offset and 0.01 Hz high pass of ``x`` (n,) into ``out`` (n,): ``x - state[LEVEL]`` through row 0.

    Returns -1, the index of the first bad sample (nothing changed) or BAD_SHAPE."""
    n = x.shape[0]
    if out.shape[0] < n or state.shape[0] < SECTIONS_AT + 2:
        return BAD_SHAPE
    bad = first_bad(x)
    if bad >= 0:
        return bad
    qr, qi, cr, ci = coefficients[0, 0], coefficients[0, 1], coefficients[0, 2], coefficients[0, 3]
    direct, level = coefficients[0, DIRECT], state[LEVEL]
    hr, hi = state[SECTIONS_AT], state[SECTIONS_AT + 1]
    for i in range(n):
        v = x[i] - level
        hr, hi = qr * hr - qi * hi + cr * v, qr * hi + qi * hr + ci * v
        out[i] = direct * v + 2.0 * hr
    state[SECTIONS_AT], state[SECTIONS_AT + 1] = hr, hi
    return -1


@njit()
def response_chunk(x: NDArray[np.float64], coefficients: NDArray[np.float64], state: NDArray[np.float64],
                   out: NDArray[np.float64]) -> int:
    """Condition, filter and peak-track one chunk ``x`` (n,) of vertical acceleration (m/s^2).

    ``out``: (n,) receives the spinal response A_z (m/s^2), or pass a (0,) array to skip it. Returns -1,
    the index of the first bad sample (nothing changed) or BAD_SHAPE (``out`` too short or ``state`` not
    sized for the coefficients; numba does no bounds checks).
    """
    n = x.shape[0]
    rows = coefficients.shape[0]
    store = out.shape[0] > 0
    if (store and out.shape[0] < n) or state.shape[0] != SECTIONS_AT + 2 * rows:
        return BAD_SHAPE
    bad = first_bad(x)
    if bad >= 0:
        return bad
    direct, level = coefficients[0, DIRECT], state[LEVEL]
    w = state[SECTIONS_AT:].copy()  # a local copy: the loop's stores cannot alias the caller's arrays
    in_run = state[IN_RUN] != 0.0
    run_max, total, compensation = state[RUN_MAX], state[SUM6], state[SUM6_C]
    largest, peaks = state[LARGEST], state[PEAKS]
    for i in range(n):
        v = x[i] - level
        qr, qi, cr, ci = coefficients[0, 0], coefficients[0, 1], coefficients[0, 2], coefficients[0, 3]
        hr, hi = w[0], w[1]
        hr, hi = qr * hr - qi * hi + cr * v, qr * hi + qi * hr + ci * v
        w[0], w[1] = hr, hi
        u = direct * v + 2.0 * hr
        y = 0.0
        for k in range(1, rows):
            qr, qi, cr, ci = coefficients[k, 0], coefficients[k, 1], coefficients[k, 2], coefficients[k, 3]
            sr, si = w[2 * k], w[2 * k + 1]
            sr, si = qr * sr - qi * si + cr * u, qr * si + qi * sr + ci * u
            w[2 * k], w[2 * k + 1] = sr, si
            y += sr
        y *= 2.0
        if store:
            out[i] = y
        in_run, run_max, total, compensation, largest, peaks = _peak_step(
            y, in_run, run_max, total, compensation, largest, peaks)
    state[SECTIONS_AT:] = w
    state[IN_RUN] = 1.0 if in_run else 0.0
    state[RUN_MAX], state[SUM6], state[SUM6_C], state[LARGEST], state[PEAKS] = run_max, total, compensation, \
        largest, peaks
    state[SAMPLES] += n
    return -1


@njit()
def peaks_chunk(y: NDArray[np.float64], state: NDArray[np.float64], out: NDArray[np.float64]) -> int:
    """The peak rule over a response ``y`` (n,) already computed (the FFT path); each peak closed here is
    also written to ``out`` in order (pass (0,) to skip; (n // 2 + 1,) always suffices). Returns the
    number of peaks closed, or BAD_SHAPE when ``out`` is too short for them (the state is updated all the
    same)."""
    in_run = state[IN_RUN] != 0.0
    run_max, total, compensation = state[RUN_MAX], state[SUM6], state[SUM6_C]
    largest, peaks = state[LARGEST], state[PEAKS]
    closed = 0
    store = out.shape[0] > 0
    short = False
    for i in range(y.shape[0]):
        v = y[i]
        if in_run and not v > 0.0:  # this sample closes the run: its maximum is a peak
            if store and closed < out.shape[0]:
                out[closed] = run_max
            elif store:
                short = True
            closed += 1
        in_run, run_max, total, compensation, largest, peaks = _peak_step(
            v, in_run, run_max, total, compensation, largest, peaks)
    state[IN_RUN] = 1.0 if in_run else 0.0
    state[RUN_MAX], state[SUM6], state[SUM6_C], state[LARGEST], state[PEAKS] = run_max, total, compensation, \
        largest, peaks
    state[SAMPLES] += y.shape[0]
    return BAD_SHAPE if short else closed


@njit()
def close_run(state: NDArray[np.float64]) -> None:
    """Count an open run as a final peak (end of a record, or a gap)."""
    if state[IN_RUN] != 0.0:
        _, run_max, total, compensation, largest, peaks = _peak_step(
            0.0, True, state[RUN_MAX], state[SUM6], state[SUM6_C], state[LARGEST], state[PEAKS])
        state[IN_RUN] = 0.0
        state[RUN_MAX], state[SUM6], state[SUM6_C], state[LARGEST], state[PEAKS] = run_max, total, compensation, \
            largest, peaks


# The package's cache (not numba's cache=True, which raises at import where the install is read-only).
cache_kernels(__file__, globals(), depends_on=(streaming.__file__, limits.__file__))
