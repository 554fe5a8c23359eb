"""ISO 2631-1 metrics of weighted acceleration, in a streaming and a batch form.

Definitions (ISO 2631-1:1997 clause 6, docs/model.md section 6), ``a_w`` the weighted acceleration (m/s^2),
``T`` the record duration (s), ``tau`` = 1 s:

* ``rms`` a_w = sqrt(mean(a_w^2)) (m/s^2);
* running r.m.s.: linear (Eq. 2, default) = r.m.s. over the last ``round(tau fs)`` samples, or
  exponential (Eq. 3) with time constant ``tau``; before the first full second the signal is taken as
  zero before the record, which can only lower those early values. MTVV = maximum of it (m/s^2);
* ``vdv`` = (sum a_w^4 dt)^(1/4) (m/s^1.75); ``msdv`` = (sum a_w^2 dt)^(1/2) with Wf (m/s^1.5);
* ``peak`` = max |a_w| (m/s^2); crest factor = peak / a_w;
* additional methods apply when MTVV/a_w > 1.5, VDV/(a_w T^(1/4)) > 1.75 (or crest factor > 9).

:class:`WeightedMetricsStream` is the streaming form (chunks of any length, constant memory apart from
the 1 s running r.m.s. window and the start window). The batch functions run the same buffer and
compiled kernel on the whole record, so the two agree to the last bit (test/comfort/test_metrics.py
also checks them against exact sums over 1 h).

Start-up: the weighting filters start in the steady state of the mean of the first ``start_window_s``
(default 1 s, the whole record if shorter), not of the first sample: one noisy first sample would act
as a step of its deviation from the record's level and show as a weighted start-up spike in MTVV, VDV
and the crest factor; a gravity offset cancels exactly either way. The cost is a start-up latency of
``start_window_s`` in the streaming outputs (see :class:`WeightedMetricsStream`).
Samples must be finite: a NaN or Inf raises InputSignalError naming its sample (a streaming chunk
containing one is rejected whole and leaves the state unchanged).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from seated_occupant import _checks
from seated_occupant.comfort import streaming
from seated_occupant.comfort.weighting import (
    DEFAULT_START_WINDOW_S,
    Weighting,
    design_weighting,
    start_window_samples,
)
from seated_occupant.errors import InputSignalError, ParameterError

__all__ = [
    "RunningRmsMethod",
    "ChannelSpec",
    "AxisMetrics",
    "WeightedMetricsStream",
    "axis_metrics",
    "weighted_rms",
    "running_rms",
    "mtvv",
    "vibration_dose_value",
    "motion_sickness_dose_value",
    "crest_factor",
    "peak",
    "MTVV_RATIO_LIMIT",
    "VDV_RATIO_LIMIT",
    "CREST_FACTOR_LIMIT",
    "finite_or_none",
]

MTVV_RATIO_LIMIT = 1.5  # ISO 2631-1 6.3.3, Eq. 7
VDV_RATIO_LIMIT = 1.75  # ISO 2631-1 6.3.3, Eq. 8
CREST_FACTOR_LIMIT = 9.0  # ISO 2631-1 6.2.1: basic method normally sufficient up to 9
# A weighted r.m.s. below this fraction of the unweighted r.m.s. (gravity included) is filter round-off of a constant
# (gravity-only) record: its crest factor and ratios are reported as NaN instead of noise ratios.
_NEGLIGIBLE = 1e-9


class RunningRmsMethod(Enum):
    """Running r.m.s. of ISO 2631-1 6.3.1: linear integration (Eq. 2) or exponential (Eq. 3)."""

    LINEAR = "linear"
    EXPONENTIAL = "exponential"


class ChannelSpec(NamedTuple):
    """One stream channel: a name, the input column it reads and its weighting (None: unweighted)."""

    name: str
    input_column: int
    weighting: Weighting | None


@dataclass(frozen=True)
class AxisMetrics:
    """Metrics of one weighted channel. Accelerations in m/s^2, VDV m/s^1.75, MSDV m/s^1.5."""

    name: str
    weighting: Weighting | None
    sample_rate_hz: float
    n_samples: int
    tau_s: float
    running_method: RunningRmsMethod
    rms: float
    mtvv_linear: float
    mtvv_exponential: float
    vdv: float
    peak: float
    unweighted_mean: float
    unweighted_rms: float  # about zero
    unweighted_rms_about_mean: float
    unweighted_peak: float  # max |x|
    unweighted_peak_about_mean: float  # max |x - mean|

    @property
    def duration_s(self) -> float:
        """T = n_samples / sample rate (s)."""
        return self.n_samples / self.sample_rate_hz

    @property
    def mtvv(self) -> float:
        """Maximum transient vibration value of the chosen running r.m.s. (m/s^2)."""
        return self.mtvv_exponential if self.running_method is RunningRmsMethod.EXPONENTIAL else self.mtvv_linear

    @property
    def _defined(self) -> bool:
        return self.rms > _NEGLIGIBLE * self.unweighted_rms

    @property
    def crest_factor(self) -> float:
        """peak / rms (NaN for a signal with no weighted content)."""
        return self.peak / self.rms if self._defined else math.nan

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w (ISO Eq. 7; NaN for no weighted content)."""
        return self.mtvv / self.rms if self._defined else math.nan

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w T^(1/4)) (ISO Eq. 8; NaN for no weighted content)."""
        return self.vdv / (self.rms * self.duration_s**0.25) if self._defined else math.nan

    @property
    def additional_methods_reasons(self) -> tuple[str, ...]:
        """Which ISO 2631-1 6.3 criteria call for MTVV/VDV besides the basic r.m.s. (empty: none)."""
        reasons = []
        if self.mtvv_ratio > MTVV_RATIO_LIMIT:
            reasons.append(f"MTVV/a_w = {self.mtvv_ratio:.3g} > {MTVV_RATIO_LIMIT}")
        if self.vdv_ratio > VDV_RATIO_LIMIT:
            reasons.append(f"VDV/(a_w T^1/4) = {self.vdv_ratio:.3g} > {VDV_RATIO_LIMIT}")
        if self.crest_factor > CREST_FACTOR_LIMIT:
            reasons.append(f"crest factor = {self.crest_factor:.3g} > {CREST_FACTOR_LIMIT:g}")
        return tuple(reasons)

    @property
    def additional_methods_apply(self) -> bool:
        """Whether any ISO 2631-1 6.3 criterion calls for the additional methods."""
        return bool(self.additional_methods_reasons)

    def as_dict(self) -> dict[str, Any]:
        """The metrics as ``{name: {"value": v, "unit": u}}`` (JSON-ready; a non-finite value is None)."""
        quantities = (
            ("rms", self.rms, "m/s^2"), ("mtvv", self.mtvv, "m/s^2"), ("vdv", self.vdv, "m/s^1.75"),
            ("peak", self.peak, "m/s^2"), ("crest_factor", self.crest_factor, "1"),
            ("mtvv_ratio", self.mtvv_ratio, "1"), ("vdv_ratio", self.vdv_ratio, "1"),
            ("unweighted_mean", self.unweighted_mean, "m/s^2"), ("unweighted_rms", self.unweighted_rms, "m/s^2"),
            ("unweighted_rms_about_mean", self.unweighted_rms_about_mean, "m/s^2"),
            ("unweighted_peak", self.unweighted_peak, "m/s^2"),
        )
        return {name: {"value": finite_or_none(value), "unit": unit} for name, value, unit in quantities}

    @property
    def msdv(self) -> float:
        """Motion sickness dose value (sum a_w^2 dt)^(1/2) (m/s^1.5); defined for Wf only."""
        if self.weighting is not Weighting.WF:
            label = self.weighting.label if self.weighting else "no weighting"
            raise ParameterError(f"{self.name}: MSDV is defined with Wf; this channel has {label}")
        return self.rms * math.sqrt(self.duration_s)

    @classmethod
    def over_segments(cls, parts: Sequence[AxisMetrics]) -> AxisMetrics:
        """The metrics of one channel over several measured segments (e.g. between restarts), as one record.

        r.m.s. values from the summed squares, VDV from the summed fourth powers, means weighted by samples,
        MTVV and peaks as maxima; ``unweighted_peak_about_mean`` is bounded from the segments' own means (the
        samples are gone), so it may exceed the exact value. One part is returned as it is.
        """
        if not parts:
            raise InputSignalError("metrics over segments: need at least one segment")
        first = parts[0]
        if len(parts) == 1:
            return first
        n = sum(p.n_samples for p in parts)
        mean = sum(p.unweighted_mean * p.n_samples for p in parts) / n
        mean_square = sum(p.unweighted_rms ** 2 * p.n_samples for p in parts) / n
        return cls(
            name=first.name, weighting=first.weighting, sample_rate_hz=first.sample_rate_hz, n_samples=n,
            tau_s=first.tau_s, running_method=first.running_method,
            rms=math.sqrt(sum(p.rms ** 2 * p.n_samples for p in parts) / n),
            mtvv_linear=max(p.mtvv_linear for p in parts), mtvv_exponential=max(p.mtvv_exponential for p in parts),
            vdv=sum(p.vdv ** 4 for p in parts) ** 0.25, peak=max(p.peak for p in parts), unweighted_mean=mean,
            unweighted_rms=math.sqrt(mean_square),
            unweighted_rms_about_mean=math.sqrt(max(mean_square - mean ** 2, 0.0)),
            unweighted_peak=max(p.unweighted_peak for p in parts),
            unweighted_peak_about_mean=max(p.unweighted_peak_about_mean + abs(p.unweighted_mean - mean) for p in parts),
        )

    @classmethod
    def from_totals(cls, totals: streaming.ChannelTotals, *, name: str, weighting: Weighting | None,
                    sample_rate_hz: float, tau_s: float, running_method: RunningRmsMethod) -> AxisMetrics:
        """Metrics from a channel's accumulated sums; raises InputSignalError on a too-short record."""
        n, fed, settle = totals.n_samples, totals.samples_fed, totals.settle_samples
        if n < totals.window_samples:
            need = f"the running r.m.s. and MTVV need at least tau = {tau_s:g} s ({totals.window_samples} samples)"
            if settle and fed <= settle:
                raise InputSignalError(
                    f"{name}: the settle time {settle / sample_rate_hz:g} s ({settle} samples) is not shorter than "
                    f"the record of {fed / sample_rate_hz:g} s ({fed} samples); nothing is left to measure")
            if settle:
                raise InputSignalError(
                    f"{name}: the settle time {settle / sample_rate_hz:g} s leaves {n / sample_rate_hz:g} s ({n} "
                    f"samples) of the {fed / sample_rate_hz:g} s record; {need}")
            raise InputSignalError(f"{name}: record of {n} samples ({n / sample_rate_hz:.4g} s) is too short; {need}")
        dt = 1.0 / sample_rate_hz
        mean_deviation = totals.raw_sum_deviation / n
        mean = totals.raw_reference + mean_deviation
        variance = max(totals.raw_sum_sq_deviation / n - mean_deviation * mean_deviation, 0.0)
        mean_square = max(variance + mean * mean, 0.0)
        return cls(
            name=name, weighting=weighting, sample_rate_hz=sample_rate_hz, n_samples=n, tau_s=tau_s,
            running_method=running_method, rms=math.sqrt(totals.sum_sq / n), mtvv_linear=totals.mtvv_linear,
            mtvv_exponential=totals.mtvv_exponential, vdv=(totals.sum_4th * dt) ** 0.25, peak=totals.peak,
            unweighted_mean=mean, unweighted_rms=math.sqrt(mean_square),
            unweighted_rms_about_mean=math.sqrt(variance),
            unweighted_peak=max(abs(totals.raw_min), abs(totals.raw_max)),
            unweighted_peak_about_mean=max(totals.raw_max - mean, mean - totals.raw_min),
        )


class ChannelValues(NamedTuple):
    """What a live pipeline emits of each channel of a :class:`WeightedMetricsStream` (m/s^2, VDV m/s^1.75)."""

    n_samples: int
    rms: tuple[float, ...]
    mtvv: tuple[float, ...]
    vdv: tuple[float, ...]
    peak: tuple[float, ...]
    running_rms: tuple[float, ...]


def finite_or_none(value: float) -> float | None:
    """``value`` as a float, or None where it is not finite (JSON has no NaN and no infinity)."""
    return float(value) if math.isfinite(value) else None


class WeightedMetricsStream:
    """Streaming weighting and ISO 2631-1 metrics of several channels, fed chunk by chunk.

    ``channels``: what to compute, e.g. ``[ChannelSpec("x", 0, WD), ChannelSpec("y", 1, WD),
    ChannelSpec("z", 2, WK), ChannelSpec("z_motion", 2, WF)]`` for a (n, 3) x/y/z input. All channels
    run in one compiled call per chunk.

    ``start_window_s`` (default 1 s): the filters start in the steady state of the mean of each input
    over the first ``start_window_s`` (0: the first sample alone), so neither a gravity offset nor the
    first sample's noise acts as a start-up step. Start-up latency: those samples are held back until
    the window is full; :meth:`update` returns no rows until then, then the whole window with the chunk
    that fills it, then each chunk's own rows. :meth:`flush` ends the start-up early (a record shorter
    than the window: the mean of what was fed). :meth:`metrics` can be called at any time: during the
    start-up it measures as if flushed, without changing the stream. Metrics after any sequence of
    chunks equal the batch metrics of their concatenation, to the last bit.

    ``settle_s``: the first ``round(settle_s fs)`` samples are weighted but left out of every metric
    (default 0, the whole record as ISO defines it): for a record that starts with a transient of its
    own (e.g. the vehicle starting) rather than the filters'.
    """

    def __init__(self, sample_rate_hz: float, channels: Sequence[ChannelSpec], *, tau_s: float = 1.0,
                 running_method: RunningRmsMethod = RunningRmsMethod.LINEAR, settle_s: float = 0.0,
                 start_window_s: float = DEFAULT_START_WINDOW_S) -> None:
        fs = _checks.sample_rate(sample_rate_hz)
        if not channels:
            raise ParameterError("channels: need at least one channel")
        tau_s = _checks.positive("tau_s", tau_s, unit="s")
        settle_s = _checks.within("settle_s", settle_s, low=0.0, unit="s")
        names = [c.name for c in channels]
        if len(set(names)) != len(names):
            raise ParameterError(f"channels: names must be unique, got {names}")
        if any(c.input_column < 0 for c in channels):
            raise ParameterError(f"channels: input columns must be >= 0, got {[c.input_column for c in channels]}")
        self.sample_rate_hz = fs
        self.channels = tuple(channels)
        self.tau_s = float(tau_s)
        self.running_method = running_method
        self.settle_samples = int(round(settle_s * fs))
        self.start_window_samples = start_window_samples(start_window_s, fs)
        self.n_inputs = 1 + max(c.input_column for c in channels)
        self._columns = sorted({c.input_column for c in channels})
        sections = []
        for c in channels:
            design = design_weighting(c.weighting, fs) if c.weighting is not None else None
            sections.append((design.sos, design.zi_unit) if design is not None else None)
        self._state = streaming.new_metrics_state(
            sections, [c.input_column for c in channels], sample_rate_hz=fs, tau_s=self.tau_s,
            exponential=running_method is RunningRmsMethod.EXPONENTIAL, settle_samples=self.settle_samples,
        )
        self._start: streaming.StartWindow | None = streaming.StartWindow(self.start_window_samples, self.n_inputs)
        self._n_channels = len(self.channels)
        self._no_output = np.empty((0, self._n_channels))

    @property
    def n_samples(self) -> int:
        """Samples fed so far (including the settling ones and those held in the start window)."""
        return int(self._state.counters[streaming.COUNT]) + self.pending_samples

    @property
    def pending_samples(self) -> int:
        """Samples fed but not yet released (held in the start window; 0 once started)."""
        return self._start.count if self._start is not None else 0

    @property
    def started(self) -> bool:
        """Whether the filters have started (the start window was filled or flushed)."""
        return self._start is None

    def released_rows(self, n_rows: int) -> int:
        """Rows of output a chunk of ``n_rows`` would release now (0, n_rows or pending + n_rows)."""
        if self._start is None:
            return n_rows
        return self._start.count + n_rows if n_rows >= self._start.missing else 0

    def _reject_non_finite(self, chunk: NDArray[np.float64]) -> None:
        if np.isfinite(chunk).all():
            return
        bad = np.flatnonzero(~np.all(np.isfinite(chunk[:, self._columns]), axis=1))  # used columns only
        if bad.size:
            self._raise_bad_row(chunk, int(bad[0]))

    @staticmethod
    def _raise_bad_row(chunk: NDArray[np.float64], row: int) -> None:
        values = ", ".join(_checks.describe(v) for v in chunk[row].tolist())
        raise InputSignalError(
            f"acceleration chunk: row {row} is [{values}], expected finite samples (chunk rejected, state unchanged)")

    def _check_arrays(self, chunk: NDArray[np.float64], weighted: NDArray[np.float64],
                      running: NDArray[np.float64], rows: int) -> None:
        """Shapes the compiled kernel needs (it does no bounds checks), with a message naming the array."""
        if chunk.ndim != 2 or chunk.shape[1] != self.n_inputs:
            raise InputSignalError(f"acceleration chunk: shape {chunk.shape}; expected (n, {self.n_inputs})")
        channels = len(self.channels)
        for array, what in ((weighted, "weighted output"), (running, "running output")):
            if array.ndim != 2 or array.shape[1] != channels or (array.shape[0] and array.shape[0] < rows):
                raise ParameterError(
                    f"{what}: shape {array.shape}; need ({rows} or more, {channels}) or (0, {channels}) to skip it")
        if (weighted.shape[0] == 0) != (running.shape[0] == 0):
            raise ParameterError("outputs: pass both weighted and running with rows, or both with 0 rows")

    def _begin(self, weighted: NDArray[np.float64], running: NDArray[np.float64]) -> int:
        """Start the filters at the mean of the start window and run the buffered rows; returns their count."""
        assert self._start is not None
        start, self._start = self._start, None
        streaming.start_metrics_state(self._state, start.level())
        rows = start.rows
        k = rows.shape[0]
        streaming.run_chunk(self._state, rows, weighted[:k] if weighted.shape[0] else weighted,
                            running[:k] if running.shape[0] else running)
        return k

    def update_into(self, chunk: NDArray[np.float64], weighted: NDArray[np.float64],
                    running: NDArray[np.float64]) -> int:
        """Like :meth:`update` with caller-owned C-contiguous float64 2-D arrays: ``chunk`` (n, n_inputs);
        ``weighted`` and ``running`` (m, n_channels) with m at least :meth:`released_rows` (n) (n once
        started; ``n + start_window_samples`` always suffices), or (0, n_channels) to skip the outputs.
        Returns the number of rows released (written to the first rows of the outputs)."""
        if self._start is None:  # the hot path: the kernel checks the shapes itself
            bad = streaming.run_chunk(self._state, chunk, weighted, running)
            if bad != -1:
                self._raise_for(bad, chunk, weighted, running, chunk.shape[0])
            return chunk.shape[0]
        rows = self.released_rows(chunk.shape[0])
        self._check_arrays(chunk, weighted, running, rows)
        self._reject_non_finite(chunk)
        taken = self._start.take(chunk)
        if self._start.missing:
            return 0
        k = self._begin(weighted, running)
        streaming.run_chunk(self._state, chunk[taken:], weighted[k:rows] if weighted.shape[0] else weighted,
                            running[k:rows] if running.shape[0] else running)
        return rows

    def _raise_for(self, code: int, chunk: NDArray[np.float64], weighted: NDArray[np.float64],
                   running: NDArray[np.float64], rows: int) -> None:
        if code >= 0:
            self._raise_bad_row(chunk, code)
        self._check_arrays(chunk, weighted, running, rows)
        raise ParameterError(f"outputs: shapes {weighted.shape} and {running.shape} do not fit a chunk of {rows} rows")

    def _as_chunk(self, chunk: ArrayLike) -> NDArray[np.float64]:
        x = chunk if type(chunk) is np.ndarray and chunk.dtype == np.float64 and chunk.flags.c_contiguous else \
            np.ascontiguousarray(chunk, dtype=np.float64)
        if x.ndim == 1 and self.n_inputs == 1:
            x = x.reshape(-1, 1)
        if x.ndim != 2 or x.shape[1] < self.n_inputs:
            raise InputSignalError(
                f"acceleration chunk: shape {x.shape}; expected (n, {self.n_inputs}) for channels "
                f"{[c.name for c in self.channels]}"
            )
        return x

    def update(self, chunk: ArrayLike, *, outputs: bool = True
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """Feed ``chunk`` (n, n_inputs) or (n,) for one input, m/s^2.

        Returns ``(weighted, running)``, both (m, n_channels): weighted acceleration and running r.m.s.
        of the m rows this call releases (m = n once started; 0 while the start window fills, see the
        class docstring). With ``outputs=False`` nothing is returned (and nothing allocated), the
        metrics still accumulate.
        """
        x = chunk if type(chunk) is np.ndarray and chunk.dtype == np.float64 and chunk.flags.c_contiguous and \
            chunk.ndim == 2 else self._as_chunk(chunk)
        if not outputs:
            self.update_into(x, self._no_output, self._no_output)
            return None
        # One allocation for both outputs (two C-contiguous halves).
        rows = x.shape[0] if self._start is None else self.released_rows(x.shape[0])
        out = np.empty((2, rows, self._n_channels))
        self.update_into(x, out[0], out[1])
        return out[0], out[1]

    def flush(self, *, outputs: bool = True) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """End the start-up now: start the filters from the mean of the samples held so far and release
        them (rows as :meth:`update`; none if already started or nothing was fed). Feeding may go on."""
        rows = self.pending_samples
        if not outputs:
            if rows:
                self._begin(self._no_output, self._no_output)
            return None
        out = np.empty((2, rows, len(self.channels)))
        if rows:
            self._begin(out[0], out[1])
        return out[0], out[1]

    def _measured_state(self) -> streaming.MetricsState:
        """The state to measure: the stream's own once started; during the start-up, a flushed copy."""
        if self._start is None or self._start.count == 0:
            return self._state
        state = streaming.copy_state(self._state)
        streaming.start_metrics_state(state, self._start.level())
        streaming.run_chunk(state, self._start.rows, self._no_output, self._no_output)
        return state

    @property
    def latest_running_rms(self) -> dict[str, float]:
        """Running r.m.s. (chosen method) after the last sample fed, per channel (m/s^2)."""
        return {
            spec.name: t.running
            for spec, t in zip(self.channels, streaming.totals(self._measured_state()), strict=True)
        }

    def channel_values(self) -> ChannelValues | None:
        """The r.m.s., MTVV (chosen method), VDV, peak and latest running r.m.s. of every channel (in channel
        order), the same floats as :meth:`metrics` and :attr:`latest_running_rms` give, without building
        the per-channel records (a live pipeline reads them every few hundred samples); None before tau_s."""
        state = self._measured_state()
        n = int(state.counters[streaming.ACCUMULATED])
        if n < state.window.shape[1]:
            return None
        s = streaming
        columns = [s.SUM_SQ, s.SUM_SQ + 1, s.SUM_4TH, s.SUM_4TH + 1, s.PEAK,
                   s.MAX_MS_EXPONENTIAL if self.running_method is RunningRmsMethod.EXPONENTIAL else s.MAX_MS_LINEAR,
                   s.RUNNING_MS]
        dt = 1.0 / self.sample_rate_hz
        rms, mtvv, vdv, peak, running = [], [], [], [], []
        # Python floats, term for term as in streaming.totals and AxisMetrics.from_totals (the same bits).
        for sq, sq_c, q4, q4_c, pk, max_ms, running_ms in state.accumulators[:, columns].tolist():
            rms.append(math.sqrt((sq + sq_c) / n))
            vdv.append(((q4 + q4_c) * dt) ** 0.25)
            peak.append(pk)
            mtvv.append(math.sqrt(max(max_ms, 0.0)))
            running.append(math.sqrt(max(running_ms, 0.0)))
        return ChannelValues(n, tuple(rms), tuple(mtvv), tuple(vdv), tuple(peak), tuple(running))

    def metrics(self) -> dict[str, AxisMetrics]:
        """Metrics of every channel so far, keyed by channel name (InputSignalError before tau_s of data)."""
        return {
            spec.name: AxisMetrics.from_totals(
                totals, name=spec.name, weighting=spec.weighting, sample_rate_hz=self.sample_rate_hz,
                tau_s=self.tau_s, running_method=self.running_method,
            )
            for spec, totals in zip(self.channels, streaming.totals(self._measured_state()), strict=True)
        }


def _record(values: ArrayLike, what: str) -> NDArray[np.float64]:
    x = np.ascontiguousarray(_checks.as_float_array(what, values))
    if x.ndim != 1 or x.size == 0:
        raise InputSignalError(f"{what}: shape {x.shape}, expected a non-empty 1-D array")
    _checks.finite_samples(what, x)
    return x


def _run(values: ArrayLike, sample_rate_hz: float, what: str, *, weighting: Weighting | None = None,
         tau_s: float = 1.0, method: RunningRmsMethod = RunningRmsMethod.LINEAR, settle_s: float = 0.0,
         start_window_s: float = DEFAULT_START_WINDOW_S,
         outputs: bool = False) -> tuple[WeightedMetricsStream, NDArray[np.float64]]:
    x = _record(values, what)
    stream = WeightedMetricsStream(sample_rate_hz, [ChannelSpec(what, 0, weighting)], tau_s=tau_s,
                                   running_method=method, settle_s=settle_s, start_window_s=start_window_s)
    if not outputs:
        stream.update(x, outputs=False)
        stream.flush(outputs=False)
        return stream, np.empty(0)
    _, running = stream.update(x)  # type: ignore[misc]
    _, rest = stream.flush()  # type: ignore[misc]
    return stream, np.concatenate([running[:, 0], rest[:, 0]])


def axis_metrics(acceleration: ArrayLike, sample_rate_hz: float, *, weighting: Weighting | None, name: str = "z",
                 tau_s: float = 1.0, running_method: RunningRmsMethod = RunningRmsMethod.LINEAR,
                 settle_s: float = 0.0, start_window_s: float = DEFAULT_START_WINDOW_S) -> AxisMetrics:
    """Batch: weight a 1-D record (m/s^2) with ``weighting`` (None: as given) and compute all its metrics;
    options as :class:`WeightedMetricsStream`."""
    stream, _ = _run(acceleration, sample_rate_hz, name, weighting=weighting, tau_s=tau_s, method=running_method,
                     settle_s=settle_s, start_window_s=start_window_s)
    return stream.metrics()[name]


def _totals(weighted: ArrayLike, sample_rate_hz: float, what: str) -> streaming.ChannelTotals:
    stream, _ = _run(weighted, sample_rate_hz, what)
    return streaming.totals(stream._state)[0]


def weighted_rms(weighted: ArrayLike) -> float:
    """r.m.s. of an already weighted 1-D record (m/s^2)."""
    totals = _totals(weighted, 1.0, "weighted acceleration")
    return math.sqrt(totals.sum_sq / totals.n_samples)


def running_rms(weighted: ArrayLike, sample_rate_hz: float, *, tau_s: float = 1.0,
                method: RunningRmsMethod = RunningRmsMethod.LINEAR) -> NDArray[np.float64]:
    """Running r.m.s. (n,) of an already weighted record (m/s^2), linear (Eq. 2) or exponential (Eq. 3)."""
    return _run(weighted, sample_rate_hz, "weighted acceleration", tau_s=tau_s, method=method, outputs=True)[1]


def mtvv(weighted: ArrayLike, sample_rate_hz: float, *, tau_s: float = 1.0,
         method: RunningRmsMethod = RunningRmsMethod.LINEAR) -> float:
    """Maximum transient vibration value (m/s^2); the record must be at least ``tau_s`` long."""
    stream, _ = _run(weighted, sample_rate_hz, "weighted acceleration", tau_s=tau_s, method=method)
    return stream.metrics()["weighted acceleration"].mtvv


def vibration_dose_value(weighted: ArrayLike, sample_rate_hz: float) -> float:
    """VDV = (sum a_w^4 dt)^(1/4) of an already weighted record (m/s^1.75)."""
    return (
        _totals(weighted, sample_rate_hz, "weighted acceleration").sum_4th / _checks.sample_rate(sample_rate_hz)
    ) ** 0.25


def motion_sickness_dose_value(wf_weighted: ArrayLike, sample_rate_hz: float) -> float:
    """MSDV = (sum a_w^2 dt)^(1/2) of a Wf-weighted vertical record (m/s^1.5)."""
    return math.sqrt(
        _totals(wf_weighted, sample_rate_hz, "Wf-weighted acceleration").sum_sq / _checks.sample_rate(sample_rate_hz)
    )


def peak(weighted: ArrayLike) -> float:
    """max |a_w| (m/s^2)."""
    return _totals(weighted, 1.0, "weighted acceleration").peak


def crest_factor(weighted: ArrayLike) -> float:
    """peak / r.m.s. (dimensionless); InputSignalError for an all-zero record."""
    totals = _totals(weighted, 1.0, "weighted acceleration")
    if totals.sum_sq == 0.0:
        raise InputSignalError("weighted acceleration: all samples are zero; the crest factor is undefined")
    return totals.peak / math.sqrt(totals.sum_sq / totals.n_samples)
