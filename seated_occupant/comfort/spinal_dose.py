"""ISO 2631-5:2018 spinal dose of a vertical seat acceleration, streaming and offline (docs/exposure.md section 2).

The spinal response A_z (:mod:`~seated_occupant.comfort.spinal_response`) is followed by the peak rule
of clause 5.3: the positive peaks A_z,i, the largest sample between two consecutive zero crossings (a
run of samples > 0), and the dose ``D_z = 1.07 (sum A_z,i^6)^(1/6)`` (Formula 3), projected to a daily
exposure by Formula 4 and turned into the Annex C stress and risk (:mod:`~seated_occupant.comfort.spinal_risk`).

* :class:`SpinalDoseStream` runs the recursive path in chunks of any length (the same bits for any
  chunking): the first ``start_window_s`` is held back to find the offset, then every chunk is
  conditioned, filtered and peak-tracked in one compiled call. A peak is final at the next zero
  crossing; :meth:`SpinalDoseStream.current` counts a run still open with its maximum so far
  (``SpinalDose.open_peak``; it can still grow). :meth:`SpinalDoseStream.restart` after a long gap starts
  the filters and the offset again, counts the open run as final, and carries the dose on: the sum of
  the sixth powers, the peak count, the largest peak and the measured time (as the ISO 2631-1 doses do).
* :func:`record_spinal_dose` gives the dose of a whole record by either path, labelled
  (:class:`SpinalMethod`): ``FFT`` is Formula 2 exactly, ``RECURSIVE`` the stream. At the end of a
  record a run still open counts as a final peak (as phonometry does): the response after the record
  is unknown, so neither path looks past its last sample.

Every peak enters D_z; the peak count takes those above 0.1 m/s^2 only (the clause 5.1 offset tolerance
at rest): below it are noise, the response's ring and the FFT path's ripple, which weigh nothing in the
dose but would swamp the count.

Sampling bias: the largest sample of a half-cycle under-reads its true peak (the same on both paths);
for a 20 ms half-sine shock D_z is 1.7 % low at 200 Hz and 0.1 % at 1 kHz (docs/exposure.md).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort import _spinal_kernel as kernel
from seated_occupant.comfort import streaming
from seated_occupant.comfort.assessment import REFERENCE_DURATION_S
from seated_occupant.comfort.spinal_response import (
    acceleration_record,
    check_sample_rate,
    design_spinal_filter,
    fft_spinal_response,
)
from seated_occupant.comfort.spinal_risk import (
    DOSE_FACTOR,
    SpinalOccupant,
    SpinalRisk,
    daily_dose,
    dose_from_sixth_power_sum,
    risk_of_checked_dose,
    spinal_risk,
)
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, start_window_samples
from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.limits import MAX_ACCELERATION_MPS2

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike, NDArray

__all__ = ["SpinalDose", "SpinalDoseStream", "SpinalMethod", "combine_segments", "dose_of_state", "record_spinal_dose",
           "response_peaks", "spinal_response"]


class SpinalMethod(Enum):
    """How the spinal response was computed."""

    FFT = "Formula 2 (FFT over the record)"
    RECURSIVE = "recursive (impulse invariance, streaming)"


@dataclass(frozen=True)
class SpinalDose:
    """The ISO 2631-5 dose of a vertical acceleration so far (m/s^2 unless stated)."""

    method: SpinalMethod
    sample_rate_hz: float
    measured_s: float  # t_m: the time the dose covers (every segment)
    segments: int  # stretches between long gaps
    peak_count: int  # positive peaks A_z,i above 0.1 m/s^2 (every peak enters the dose), an open last one included
    open_peak: bool  # the last peak is a run still open (live: it may still grow)
    largest_peak: float  # max A_z,i (0 without peaks)
    dose: float  # D_z, Formula 3
    daily_exposure_s: float  # t_d
    daily_dose: float  # D_zd, Formula 4
    risk: SpinalRisk  # Annex C for the occupant

    @property
    def compressive_stress_mpa(self) -> float:
        """S_d = m_z D_zd (MPa)."""
        return self.risk.compressive_stress_mpa


def combine_segments(doses: Sequence[SpinalDose], *, occupant: SpinalOccupant | None = None,
                     daily_exposure_s: float | None = None) -> SpinalDose:
    """The dose of a record made of the segments ``doses`` (one method, one rate): the sums of the sixth
    powers, the peak counts and the measured times add, the largest peak is the largest (what
    :meth:`SpinalDoseStream.restart` carries over a long gap); projected to ``daily_exposure_s`` and
    assessed for ``occupant`` (default: the first segment's)."""
    if not doses:
        raise InputSignalError("spinal dose: no segment to combine")
    first = doses[0]
    who = occupant if occupant is not None else first.risk.occupant
    exposure = daily_exposure_s if daily_exposure_s is not None else first.daily_exposure_s
    if len(doses) == 1 and who == first.risk.occupant and exposure == first.daily_exposure_s:
        return first
    sixth = math.fsum((d.dose / DOSE_FACTOR) ** 6 for d in doses)
    dose = dose_from_sixth_power_sum(sixth)
    measured = math.fsum(d.measured_s for d in doses)
    daily = daily_dose(dose, measured, exposure)
    return dataclasses.replace(
        first, measured_s=measured, segments=sum(d.segments for d in doses),
        peak_count=sum(d.peak_count for d in doses), open_peak=doses[-1].open_peak,
        largest_peak=max(d.largest_peak for d in doses), dose=dose, daily_exposure_s=exposure, daily_dose=daily,
        risk=spinal_risk(daily, who))


def dose_of_state(state: NDArray[np.float64], *, method: SpinalMethod, sample_rate_hz: float, segments: int,
          occupant: SpinalOccupant, daily_exposure_s: float) -> SpinalDose:
    """The dose of a peak-tracking state (``_spinal_kernel``'s layout; a copy is closed, the caller's is not
    changed)."""
    samples = int(state[kernel.SAMPLES])
    if samples == 0:
        raise InputSignalError("spinal dose: no samples measured yet; the dose needs at least one")
    state = state.copy()
    open_peak = bool(state[kernel.IN_RUN])
    kernel.close_run(state)
    dose = dose_from_sixth_power_sum(float(state[kernel.SUM6] + state[kernel.SUM6_C]))
    measured = samples / sample_rate_hz
    daily = dose * (daily_exposure_s / measured) ** (1 / 6)  # Formula 4 of the stream's own checked numbers
    return SpinalDose(method=method, sample_rate_hz=sample_rate_hz, measured_s=measured, segments=segments,
                      peak_count=int(state[kernel.PEAKS]), open_peak=open_peak,
                      largest_peak=float(state[kernel.LARGEST]), dose=dose, daily_exposure_s=daily_exposure_s,
                      daily_dose=daily, risk=risk_of_checked_dose(daily, occupant))


def _raise_bad_sample(what: str, x: NDArray[np.float64], i: int, offset: int) -> None:
    where = f"sample {i}" + (f" (sample {offset + i} of the stream)" if offset else "")
    value = _checks.describe(x[i]) + (" m/s^2" if np.isfinite(x[i]) else "")
    raise InputSignalError(f"{what}: {where} is {value}, expected finite samples of at most "
                           f"{MAX_ACCELERATION_MPS2:g} m/s^2 in magnitude (chunk rejected, state unchanged)")


class SpinalDoseStream:
    """Streaming ISO 2631-5 spinal dose of one vertical acceleration (see the module docstring).

    ``sample_rate_hz``: the uniform grid's rate, at least 160 Hz (ParameterError below it, naming it).
    ``occupant``: for S_d, R and P (default: the Annex C worked example's); ``daily_exposure_s``: the
    t_d the dose is projected to (default 8 h); ``start_window_s``: the span whose mean is taken as the
    offset (default 1 s; 0: the first sample), which should be at rest.
    """

    def __init__(self, sample_rate_hz: float, *, occupant: SpinalOccupant | None = None,
                 daily_exposure_s: float = REFERENCE_DURATION_S,
                 start_window_s: float = DEFAULT_START_WINDOW_S) -> None:
        self.sample_rate_hz = check_sample_rate(sample_rate_hz)
        self.design = design_spinal_filter(self.sample_rate_hz)
        self.occupant = occupant if occupant is not None else SpinalOccupant()
        if not isinstance(self.occupant, SpinalOccupant):
            raise ParameterError(f"occupant: {_checks.describe(occupant)}, expected a SpinalOccupant")
        self.daily_exposure_s = _checks.positive("daily exposure", daily_exposure_s, unit="s")
        self.start_window_samples = start_window_samples(start_window_s, self.sample_rate_hz)
        self._rows = self.design.coefficients.shape[0]
        self._state = kernel.new_state(self._rows)
        self._start: streaming.StartWindow | None = streaming.StartWindow(self.start_window_samples, 1)
        self._no_output = np.empty(0)
        self.segments = 1

    @property
    def pending_samples(self) -> int:
        """Samples of this segment held in the start window (0 once started)."""
        return self._start.count if self._start is not None else 0

    @property
    def started(self) -> bool:
        """Whether this segment's filters have started (the start window was filled or flushed)."""
        return self._start is None

    @property
    def n_samples(self) -> int:
        """Samples fed over every segment, those held in the start window included."""
        return int(self._state[kernel.SAMPLES]) + self.pending_samples

    def _run(self, x: NDArray[np.float64], out: NDArray[np.float64]) -> None:
        code = kernel.response_chunk(x, self.design.coefficients, self._state, out)
        if code >= 0:  # nothing changed: the stream still counts the samples before this chunk
            _raise_bad_sample("vertical acceleration chunk", x, int(code), self.n_samples)
        assert code == -1, code  # the arrays are sized here

    def _begin(self, out: NDArray[np.float64]) -> int:
        """Start from the mean of the start window and run its rows; returns their count."""
        assert self._start is not None
        start, self._start = self._start, None
        rows = np.ascontiguousarray(start.rows[:, 0])
        self._state[kernel.LEVEL] = start.level()[0]
        self._run(rows, out[:rows.size] if out.size else out)
        return rows.size

    def push(self, chunk: ArrayLike, *, response: bool = False) -> NDArray[np.float64] | None:
        """Feed ``chunk`` (n,) of vertical acceleration (m/s^2, gravity removed, on the uniform grid).

        With ``response=True`` returns A_z (m/s^2) of the samples this call releases: none while the
        start window fills, then the window's with the chunk that fills it, then the chunk's own.
        A chunk with a non-finite or out-of-range sample is rejected whole (InputSignalError naming it).
        """
        x = chunk if type(chunk) is np.ndarray and chunk.dtype == np.float64 and chunk.flags.c_contiguous else \
            np.ascontiguousarray(_checks.as_float_array("vertical acceleration chunk", chunk))
        if x.ndim != 1:
            raise InputSignalError(f"vertical acceleration chunk: shape {x.shape}, expected a 1-D array")
        if self._start is None:
            out = np.empty(x.size) if response else self._no_output
            self._run(x, out)
            return out if response else None
        bad = int(kernel.first_bad(x))
        if bad >= 0:
            _raise_bad_sample("vertical acceleration chunk", x, bad, self.n_samples)
        taken = self._start.take(x.reshape(-1, 1))
        if self._start.missing:
            return np.empty(0) if response else None
        out = np.empty(self._start.count + x.size - taken) if response else self._no_output
        k = self._begin(out)
        self._run(x[taken:], out[k:] if response else out)
        return out if response else None

    def flush(self, *, response: bool = False) -> NDArray[np.float64] | None:
        """End the start-up now (a record shorter than the start window): start from the mean of the
        samples held and release them (A_z with ``response=True``; empty if already started)."""
        if self._start is None or self._start.count == 0:
            return np.empty(0) if response else None
        out = np.empty(self._start.count) if response else self._no_output
        self._begin(out)
        return out if response else None

    def restart(self) -> None:
        """A long gap: the filters and the offset start again with the next sample; the open run counts as
        a final peak; the dose sums, peak count, largest peak and measured time carry on. Nothing happens
        before this segment's first sample."""
        if self._start is not None and self._start.count == 0:
            return
        self.flush()
        kernel.close_run(self._state)
        carried = [kernel.SUM6, kernel.SUM6_C, kernel.LARGEST, kernel.PEAKS, kernel.SAMPLES]
        keep = self._state[carried].copy()
        self._state[:] = 0.0
        self._state[carried] = keep
        self._start = streaming.StartWindow(self.start_window_samples, 1)
        self.segments += 1

    def current(self) -> SpinalDose:
        """The dose so far (InputSignalError before the first sample). During the start-up the held
        samples are measured as if flushed, without changing the stream."""
        state = self._state
        if self._start is not None and self._start.count:
            state = state.copy()
            rows = np.ascontiguousarray(self._start.rows[:, 0])
            state[kernel.LEVEL] = self._start.level()[0]
            kernel.response_chunk(rows, self.design.coefficients, state, self._no_output)
        return dose_of_state(state, method=SpinalMethod.RECURSIVE, sample_rate_hz=self.sample_rate_hz,
                     segments=self.segments, occupant=self.occupant, daily_exposure_s=self.daily_exposure_s)


def spinal_response(acceleration: ArrayLike, sample_rate_hz: float, *, method: SpinalMethod = SpinalMethod.FFT,
                    start_window_s: float = DEFAULT_START_WINDOW_S) -> NDArray[np.float64]:
    """A_z (n,) in m/s^2 of a whole vertical record (n,) in m/s^2 at ``sample_rate_hz``, by ``method``."""
    if method is SpinalMethod.FFT:
        return fft_spinal_response(acceleration, sample_rate_hz, start_window_s=start_window_s)
    x = acceleration_record(acceleration)
    stream = SpinalDoseStream(sample_rate_hz, start_window_s=start_window_s)
    head, tail = stream.push(x, response=True), stream.flush(response=True)
    assert head is not None and tail is not None
    return np.concatenate([head, tail])


def response_peaks(response: ArrayLike) -> NDArray[np.float64]:
    """The positive peaks (m/s^2), in order, of a spinal response record ``response`` (n,); a run still
    open at the end counts (see the module docstring)."""
    y = acceleration_record(response, "spinal response")
    state = kernel.new_state(0)
    out = np.empty(y.size // 2 + 1)
    closed = int(kernel.peaks_chunk(y, state, out))
    assert closed >= 0, closed
    if state[kernel.IN_RUN]:
        out[closed] = state[kernel.RUN_MAX]
        closed += 1
    return cast("NDArray[np.float64]", out[:closed].copy())


def record_spinal_dose(acceleration: ArrayLike, sample_rate_hz: float, *, method: SpinalMethod = SpinalMethod.FFT,
                       occupant: SpinalOccupant | None = None, daily_exposure_s: float = REFERENCE_DURATION_S,
                       start_window_s: float = DEFAULT_START_WINDOW_S) -> SpinalDose:
    """The dose of a whole vertical record (m/s^2, uniform ``sample_rate_hz`` >= 160 Hz) by ``method``;
    options as :class:`SpinalDoseStream`."""
    if method is SpinalMethod.RECURSIVE:
        stream = SpinalDoseStream(sample_rate_hz, occupant=occupant, daily_exposure_s=daily_exposure_s,
                                  start_window_s=start_window_s)
        stream.push(acceleration_record(acceleration))
        stream.flush()
        return stream.current()
    fs = check_sample_rate(sample_rate_hz)
    who = occupant if occupant is not None else SpinalOccupant()
    exposure = _checks.positive("daily exposure", daily_exposure_s, unit="s")
    y = fft_spinal_response(acceleration, fs, start_window_s=start_window_s)
    state = kernel.new_state(0)
    kernel.peaks_chunk(y, state, np.empty(0))
    return dose_of_state(state, method=method, sample_rate_hz=fs, segments=1, occupant=who,
                 daily_exposure_s=exposure)
