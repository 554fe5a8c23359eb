"""The streaming form of the ISO 2631-1 metrics: several weighted channels fed chunk by chunk.

The definitions and the start-up rule are in :mod:`seated_occupant.comfort.metrics`, which imports these
names from here; the batch functions there run this stream on a whole record, so the two agree to the bit.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort import streaming
from seated_occupant.comfort._metric_record import AxisMetrics, ChannelSpec, RunningRmsMethod
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, design_weighting, start_window_samples
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike, NDArray

__all__ = ["ChannelValues", "WeightedMetricsStream"]


class ChannelValues(NamedTuple):
    """What a live pipeline emits of each channel of a :class:`WeightedMetricsStream` (m/s^2, VDV m/s^1.75)."""

    n_samples: int
    rms: tuple[float, ...]
    mtvv: tuple[float, ...]
    vdv: tuple[float, ...]
    peak: tuple[float, ...]
    running_rms: tuple[float, ...]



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
        return cast("int", k)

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
            return cast("int", chunk.shape[0])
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

