"""Formula 2 of ISO 2631-5 in blocks: the offline dose of a record of any length in constant memory.

:func:`~seated_occupant.comfort.spinal_response.fft_spinal_response` transforms a whole record at once:
about 90 bytes per sample at its peak (320 MB for an hour at 1 kHz). :class:`BlockSpinalDose` gives the
same response by overlap-save: the record is conditioned as there (the start-window offset and the
0.01 Hz high pass, the same compiled kernel), then convolved in FFT blocks with the impulse response of
``H B_80`` on the bins, ``g = F^-1[H B_80]``, taken over ``-T ... T`` samples, ``T`` the 5.3 s in which the
causal part decays to 1e-15; the record is zero-padded at both ends, as the whole-record transform is.
The band-limited product is not causal, and its non-causal part decays as 1/k (the response is cut at
the Nyquist frequency): taps beyond ``T`` are 4e-6 of the largest at 160 Hz, 5e-17 at 1 kHz, so D_z
agrees with the whole-record transform within 1e-5 at 160 Hz and 1e-12 at 1 kHz, and the peak count within
one peak near the count floor at low rates (``test/comfort/test_spinal_blocks.py``). Memory: a few arrays
of one FFT block, about 8 (2 T + 1) samples (an hour at 1 kHz: 10 MB in all, where the whole-record
transform takes 255 MB more).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort import _spinal_kernel as kernel
from seated_occupant.comfort import streaming
from seated_occupant.comfort.spinal_dose import SpinalDose, SpinalMethod, dose_of_state
from seated_occupant.comfort.spinal_response import (
    acceleration_record,
    check_sample_rate,
    conditioned_response,
    design_spinal_filter,
    fft_pad_s,
)
from seated_occupant.comfort.spinal_risk import SpinalOccupant
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, start_window_samples

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = ["BlockSpinalDose"]

_BLOCK_PER_TAPS = 8  # FFT length about this many times the taps: the work per sample stays near its least


@lru_cache(maxsize=8)
def _taps(fs: float) -> tuple[int, int, NDArray[np.complex128]]:
    """(T, FFT length, the spectrum of the taps g[-T ... T] shifted to start at 0) at ``fs``."""
    from scipy import fft

    half = math.ceil(fft_pad_s() * fs)
    taps = 2 * half + 1
    long = fft.next_fast_len(16 * taps, real=True)  # the bins g is read from: its periodic copies negligible
    g = fft.irfft(conditioned_response(fft.rfftfreq(long, 1 / fs)), long)
    h = np.concatenate([g[long - half:], g[:half + 1]])
    size = fft.next_fast_len(_BLOCK_PER_TAPS * taps, real=True)
    spectrum = fft.rfft(h, size)
    spectrum.setflags(write=False)
    return half, size, spectrum


class BlockSpinalDose:
    """The Formula 2 dose of one record fed in chunks (see the module docstring); options as
    :class:`~seated_occupant.comfort.spinal_dose.SpinalDoseStream`. :meth:`current` reads the dose of
    the record so far (as if it ended there) without changing the stream."""

    def __init__(self, sample_rate_hz: float, *, occupant: SpinalOccupant | None = None,
                 daily_exposure_s: float = 8 * 3600.0, start_window_s: float = DEFAULT_START_WINDOW_S) -> None:
        self.sample_rate_hz = fs = check_sample_rate(sample_rate_hz)
        self.occupant = occupant if occupant is not None else SpinalOccupant()
        self.daily_exposure_s = daily_exposure_s
        self._design = design_spinal_filter(fs)
        self._half, self._size, self._spectrum = _taps(fs)
        self._taps = 2 * self._half + 1
        self._block = self._size - self._taps + 1  # new samples per FFT
        self._start: streaming.StartWindow | None = streaming.StartWindow(start_window_samples(start_window_s, fs), 1)
        self._condition = kernel.new_state(self._design.coefficients.shape[0])
        self._peaks = kernel.new_state(0)
        self._history = np.zeros(self._taps - 1)  # the conditioned samples before the pending ones (zeros first)
        self._pending: list[NDArray[np.float64]] = []
        self._pending_n = 0
        self._skip = self._half  # outputs before the record's first sample (the taps' non-causal part)
        self._samples = 0

    def push(self, chunk: ArrayLike) -> None:
        """Feed a chunk (n,) of vertical acceleration (m/s^2, on the uniform grid)."""
        if type(chunk) is np.ndarray and chunk.dtype == np.float64 and chunk.ndim == 1 and chunk.flags.c_contiguous \
                and chunk.size and kernel.first_bad(chunk) < 0:
            x = chunk  # the stage's grid blocks: the compiled check alone
        else:
            x = acceleration_record(chunk, "vertical acceleration chunk")
        self._samples += x.size
        if self._start is not None:
            taken = self._start.take(x.reshape(-1, 1))
            if self._start.missing:
                return
            self._begin()
            x = x[taken:]
        self._conditioned(x)

    def _begin(self) -> None:
        assert self._start is not None
        start, self._start = self._start, None
        self._condition[kernel.LEVEL] = start.level()[0]
        self._conditioned(np.ascontiguousarray(start.rows[:, 0]))

    def _conditioned(self, x: NDArray[np.float64]) -> None:
        if not x.size:
            return
        out = np.empty_like(x)
        code = kernel.condition_chunk(x, self._design.coefficients, self._condition, out)
        assert code == -1, code  # checked on entry
        self._pending.append(out)
        self._pending_n += out.size
        while self._pending_n >= self._block:
            self._convolve(self._block)

    def _convolve(self, count: int) -> None:
        """Convolve the first ``count`` pending samples and track the peaks of their outputs."""
        from scipy import fft

        pending = np.concatenate(self._pending) if len(self._pending) > 1 else self._pending[0]
        block, rest = pending[:count], pending[count:]
        self._pending, self._pending_n = ([rest] if rest.size else []), rest.size
        segment = np.concatenate([self._history, block])
        y = fft.irfft(fft.rfft(segment, self._size) * self._spectrum, self._size)[self._taps - 1:segment.size]
        self._history = segment[segment.size - (self._taps - 1):]
        if self._skip:
            skipped = min(self._skip, y.size)
            y, self._skip = y[skipped:], self._skip - skipped
        kernel.peaks_chunk(np.ascontiguousarray(y), self._peaks, np.empty(0))

    def current(self) -> SpinalDose:
        """The dose of the record so far: its end zero-padded, the open run closed (InputSignalError before
        a sample)."""
        saved = (self._start, self._condition.copy(), self._peaks.copy(), self._history, list(self._pending),
                 self._pending_n, self._skip)
        try:
            if self._start is not None and self._start.count:
                self._begin()
            self._pending.append(np.zeros(self._half))
            self._pending_n += self._half
            while self._pending_n:
                self._convolve(min(self._block, self._pending_n))
            self._peaks[kernel.SAMPLES] = self._samples
            return dose_of_state(self._peaks, method=SpinalMethod.FFT, sample_rate_hz=self.sample_rate_hz,
                                 segments=1, occupant=self.occupant, daily_exposure_s=self.daily_exposure_s)
        finally:
            (self._start, self._condition, self._peaks, self._history, self._pending, self._pending_n,
             self._skip) = saved
