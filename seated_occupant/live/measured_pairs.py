"""Two sensors' rows on one grid, for the measured paths (SEAT, transmissibilities). No ROS.

Sensors may run at different rates (a 200 Hz head IMU beside a 1 kHz floor IMU). A path runs at the **lower**
of its two rates: the faster sensor is decimated by the integer factor M = fast / slow through a
linear-phase FIR anti-alias low-pass (Kaiser window, 60 dB stop band, cut-off at 0.4 x the common rate, so
flat to the weightings' and the transmissibility band's upper ends; length 2 D M + 1 with D =
:data:`DELAY_SAMPLES`), whose delay of D common-grid samples is taken out exactly (the output sample j is
the filtered value at the fast sensor's sample j M). Rates whose ratio is not an integer (within
:data:`RATE_TOLERANCE`) are refused with a reason: resampling between unrelated rates
(:mod:`seated_occupant.comfort.resample`, linear interpolation) would lower the faster signal's high
frequencies by its own response, which biases SEAT and H1.

The two grids are paired sample by sample from their first common time: the earlier sensor's leading samples
are dropped so the first pair is within half a common-grid period (the sensors' grids are not phase-locked:
the residual offset delta, at most half a period, is a delay that leaves |H| and the r.m.s. untouched and
shifts the phase of H1 by 360 f delta degrees, e.g. 9 deg at 20 Hz for 1.25 ms). A block without either
sensor, or in which either restarts, restarts the path: the unpaired rows and the filter states are
dropped, and the stages start their windows again (:attr:`PairedRows.restarted`). Pairing and filtering are
exact under re-chunking.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from scipy import signal

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from seated_occupant.live.measured_block import MeasuredBlock, Sensor, SensorBlock

__all__ = ["DELAY_SAMPLES", "RATE_TOLERANCE", "PairedRows", "PathGrid", "fir_filter"]

DELAY_SAMPLES = 24
"""D: the anti-alias filter's delay in common-grid samples (its length is 2 D M + 1 fast samples)."""
RATE_TOLERANCE = 1e-3
"""Relative tolerance on an integer rate ratio (the grids' rates come from the stamps)."""
_CUTOFF = 0.4  # x the common rate: 80 % of its Nyquist frequency
_KAISER_BETA = 5.65  # 60 dB stop-band attenuation


class PairedRows(NamedTuple):
    """Rows of both sensors on the common grid, (m, 3) each, m/s^2; ``restarted``: the path restarted before
    them (the stages drop their windows)."""

    first: np.ndarray
    second: np.ndarray
    restarted: bool


def fir_filter(taps: np.ndarray, rows: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.signal.lfilter(taps, [1.0], rows, axis=0, zi=state)`` of (n, c) rows, the same arithmetic (a
    full convolution per column, the state added to its head) without its per-call overhead: the filtered
    rows (n, c) and the next state (len(taps) - 1, c)."""
    n = rows.shape[0]
    full = np.empty((n + taps.shape[0] - 1, rows.shape[1]))
    for c in range(rows.shape[1]):
        full[:, c] = np.convolve(taps, rows[:, c])
    full[: state.shape[0]] += state
    return full[:n], full[n:]


class _Decimator:
    """Streaming anti-alias FIR and keep-every-M-th of one sensor's (n, 3) rows."""

    def __init__(self, factor: int, fast_rate_hz: float) -> None:
        self.factor = factor
        if factor == 1:
            return
        taps = 2 * DELAY_SAMPLES * factor + 1
        self._h = signal.firwin(taps, _CUTOFF * fast_rate_hz / factor, window=("kaiser", _KAISER_BETA),
                                fs=fast_rate_hz)
        self._zi = np.zeros((taps - 1, 3))
        self._seen = 0  # fast samples filtered so far

    def push(self, rows: np.ndarray) -> np.ndarray:
        if self.factor == 1 or rows.shape[0] == 0:
            return rows
        filtered, self._zi = fir_filter(self._h, rows, self._zi)
        delay = DELAY_SAMPLES * self.factor
        index = self._seen + np.arange(rows.shape[0])
        keep = (index >= delay) & ((index - delay) % self.factor == 0)
        self._seen += rows.shape[0]
        return np.asarray(filtered[keep])


class PathGrid:
    """The rows of sensors ``first`` and ``second`` paired on one grid (module docstring)."""

    def __init__(self, first: Sensor, second: Sensor) -> None:
        self.sensors = (first, second)
        self.rate_hz: float | None = None
        self.refusal: str | None = None
        self._restart()

    def _restart(self) -> None:
        self._decimators: tuple[_Decimator, _Decimator] | None = None
        self._queues: list[list[np.ndarray]] = [[], []]
        self._skip = [0, 0]
        self._restarted = True

    def _start(self, blocks: tuple[SensorBlock, SensorBlock]) -> None:
        rates = [b.rate_hz for b in blocks]
        slow = min(rates)
        factors = []
        for sensor, rate in zip(self.sensors, rates, strict=True):
            ratio = rate / slow
            if abs(ratio - round(ratio)) > RATE_TOLERANCE * ratio:
                raise ParameterError(f"{self.sensors[0].value} to {self.sensors[1].value}: rates {rates[0]:.6g} and "
                                     f"{rates[1]:.6g} Hz are not in an integer ratio; {sensor.value} cannot be "
                                     "decimated onto the other's grid")
            factors.append(round(ratio))
        self.rate_hz = slow
        self._decimators = (_Decimator(factors[0], rates[0]), _Decimator(factors[1], rates[1]))
        # Drop the earlier sensor's leading samples: the first pair within half a common-grid period.
        lead = (blocks[1].first_ns - blocks[0].first_ns) * 1e-9 * slow
        steps = round(lead)
        self._skip = [max(0, steps), max(0, -steps)]

    def push(self, block: MeasuredBlock) -> PairedRows | None:
        """The block's new pairs; None while the path is paused (a sensor absent) or refused (:attr:`refusal`)."""
        if self.refusal is not None:
            return None
        blocks = tuple(block.sensors.get(s) for s in self.sensors)
        first, second = blocks
        if first is None or second is None:
            if self._decimators is not None:
                self._restart()
            return None
        if self._decimators is None or first.restarted or second.restarted:
            self._restart()
            try:
                self._start((first, second))
            except ParameterError as error:
                self.refusal = str(error)
                return None
        assert self._decimators is not None
        for k, (rows, decimator) in enumerate(zip((first.accel, second.accel), self._decimators, strict=True)):
            out = decimator.push(np.asarray(rows, dtype=np.float64))
            drop = min(self._skip[k], out.shape[0])
            self._skip[k] -= drop
            if out.shape[0] > drop:
                self._queues[k].append(out[drop:])
        queued = [np.concatenate(q) if q else np.empty((0, 3)) for q in self._queues]
        m = min(q.shape[0] for q in queued)
        self._queues = [[q[m:]] if q.shape[0] > m else [] for q in queued]
        restarted, self._restarted = self._restarted, False
        return PairedRows(queued[0][:m], queued[1][:m], restarted)
