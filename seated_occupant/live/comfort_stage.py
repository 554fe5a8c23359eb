"""The uniform-grid half of the live pipeline: resampling, ISO 2631-1 metric streams, doses and the STH.

Input rows (at the input stamps, s relative to the pipeline's origin) have the columns of :data:`COLUMNS`.
They are put on a uniform grid by linear interpolation (the first-order hold the occupant model uses
between samples; the same rule as ``comfort.resample``, done here one sample at a time in plain floats
because the array version costs about 100 us per single-sample call), weighted and accumulated
(:class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`, one compiled call per chunk for every
channel) and fed to the sliding-window STH estimator. Everything here is exact under re-chunking.

A long gap ends a *segment* (:meth:`ComfortStage.restart`): the running r.m.s. and the STH window start
again, while the doses carry on over the covered time: r.m.s. from the summed squares, VDV from the summed
fourth powers, MSDV from the summed squares, MTVV and peak as maxima, exposure time as the sum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from seated_occupant.comfort.assessment import HEALTH_K, REFERENCE_DURATION_S, Axis
from seated_occupant.comfort.metrics import AxisMetrics, ChannelSpec, RunningRmsMethod, WeightedMetricsStream
from seated_occupant.comfort.transmissibility import (
    StreamingTransmissibility,
    WindowedEstimate,
)
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import InputSignalError
from seated_occupant.live.parameters import LiveSettings

__all__ = ["COLUMNS", "ComfortStage", "LocationMetrics"]

#: Columns of the rows fed to the stage (m/s^2): floor x, y, z (gravity removed), head and trunk x, z, and
#: the model's input after its high-pass (the STH's seat signal).
COLUMNS = ("floor_x", "floor_y", "floor_z", "head_x", "head_z", "trunk_x", "trunk_z", "base_accel")
_COL = {name: i for i, name in enumerate(COLUMNS)}
_WD, _WK, _WF = Weighting.WD, Weighting.WK, Weighting.WF
_HEALTH_K_XYZ = (HEALTH_K[Axis.X], HEALTH_K[Axis.Y], HEALTH_K[Axis.Z])
_FLUSH_ROWS = 256  # grid rows buffered before the compiled streams take them
_STH_ROWS = 4096  # grid rows held for the STH estimator (read every few seconds) before it takes them


class LocationMetrics(NamedTuple):
    """Per-axis (x, y, z) metrics of one location; ``y`` is 0 for the planar occupant locations."""

    rms: tuple[float, float, float]
    running_rms: tuple[float, float, float]
    mtvv: tuple[float, float, float]
    vdv: tuple[float, float, float]
    crest_factor: tuple[float, float, float]
    msdv: tuple[float, float, float]
    exposure_s: float
    #: The ISO 2631-1 metrics of each axis over the covered time (x, y, z or x, z; the location's weightings),
    #: for :func:`seated_occupant.comfort.assessment.assess_metrics`; empty where not measured.
    axes: Mapping[str, AxisMetrics] = {}  # never mutated; a plain dict pickles (worker processes)
    #: The vertical axis with Wf (MSDV) at the sensor location; None at head and trunk.
    motion_sickness: AxisMetrics | None = None


class _Dose:
    """Doses of one channel over the finished segments."""

    __slots__ = ("n", "sum_sq", "vdv4", "mtvv", "peak", "parts")

    def __init__(self) -> None:
        self.n, self.sum_sq, self.vdv4, self.mtvv, self.peak = 0, 0.0, 0.0, 0.0, 0.0
        self.parts: list[AxisMetrics] = []

    def add(self, m: AxisMetrics) -> None:
        self.parts.append(m)
        self.n += m.n_samples
        self.sum_sq += m.rms * m.rms * m.n_samples
        self.vdv4 += m.vdv ** 4
        self.mtvv = max(self.mtvv, m.mtvv)
        self.peak = max(self.peak, m.peak)

    def whole(self, m: AxisMetrics | None) -> AxisMetrics | None:
        """The channel's metrics over the finished segments and ``m`` (the current one, if measured)."""
        parts = self.parts + ([m] if m is not None else [])
        return AxisMetrics.over_segments(parts) if parts else None

    def combined(self, m: tuple[int, float, float, float, float] | None) -> tuple[int, float, float, float, float]:
        """(n, rms, vdv, mtvv, peak) over the finished segments and ``m``, the current one's (n, rms, vdv,
        mtvv, peak) if measured."""
        n, sum_sq, vdv4, mtvv, peak = self.n, self.sum_sq, self.vdv4, self.mtvv, self.peak
        if m is not None:
            m_n, m_rms, m_vdv, m_mtvv, m_peak = m
            n += m_n
            sum_sq += m_rms * m_rms * m_n
            vdv4 += m_vdv ** 4
            mtvv, peak = max(mtvv, m_mtvv), max(peak, m_peak)
        return n, math.sqrt(sum_sq / n) if n else 0.0, vdv4 ** 0.25, mtvv, peak


def _summary(m: AxisMetrics | None) -> tuple[int, float, float, float, float] | None:
    return None if m is None else (m.n_samples, m.rms, m.vdv, m.mtvv, m.peak)


def _channels(sensor: str, model: bool) -> list[ChannelSpec]:
    channels = [ChannelSpec(f"{sensor}_x", _COL["floor_x"], _WD), ChannelSpec(f"{sensor}_y", _COL["floor_y"], _WD),
                ChannelSpec(f"{sensor}_z", _COL["floor_z"], _WK)]
    channels += [ChannelSpec(f"{sensor}_{a}_wf", _COL[f"floor_{a}"], _WF) for a in "xyz"]
    if model:
        for body in ("head", "trunk"):
            channels += [ChannelSpec(f"{body}_{a}", _COL[f"{body}_{a}"], _WK) for a in "xz"]
            channels += [ChannelSpec(f"{body}_{a}_wf", _COL[f"{body}_{a}"], _WF) for a in "xz"]
    return channels


class ComfortStage:
    """Resampler, metric streams, doses and STH at one grid rate (Hz); see the module docstring."""

    def __init__(self, settings: LiveSettings, rate_hz: float, sensor: str) -> None:
        self.rate_hz = float(rate_hz)
        self.sensor = sensor
        self.locations = (sensor, "head", "trunk") if settings.model_driven else (sensor,)
        self._settings = settings
        self._specs = _channels(sensor, settings.model_driven)
        self._method = RunningRmsMethod(settings.running_rms_method)
        self._doses = {spec.name: _Dose() for spec in self._specs}
        self._index = {spec.name: c for c, spec in enumerate(self._specs)}
        self._buffer: list[tuple[float, ...]] = []
        self._blocks: list[np.ndarray] = []  # grid rows of push_many (and the row buffer before them), in order
        self._block_rows = 0
        self._ahead: list[tuple[np.ndarray, np.ndarray]] = []  # held grid times and rows (push_many, hold)
        self._last: tuple[float, tuple[float, ...]] | None = None
        self._origin, self._next_k = 0.0, 0
        self._sth: StreamingTransmissibility | None = None
        self._sth_rows: list[np.ndarray] = []  # (k, 2) seat and head rows not yet given to the STH
        self._sth_held = 0
        if settings.model_driven:
            sth_settings = settings.sth_settings()
            # The estimate is taken on the pipeline's own stamp schedule (current()), not the estimator's.
            self._sth = StreamingTransmissibility(self.rate_hz, settings=sth_settings, window_s=settings.sth_window_s,
                                                  update_interval_s=1e9)
        self.grid_samples = 0
        self._new_segment()

    def _new_stream(self) -> WeightedMetricsStream:
        return WeightedMetricsStream(self.rate_hz, self._specs, running_method=self._method)

    def push_one(self, t_s: float, values: tuple[float, ...]) -> None:
        """Take one input row (len(COLUMNS) values, m/s^2) at ``t_s`` (s, increasing within a segment).

        The row is put on the grid ``origin + k / rate`` (origin: the segment's first stamp) by linear
        interpolation inside the interval (t_prev, t_s]; the grid rows wait in a buffer, which the metric
        streams and the STH take in one chunk when read or full (both are exact under re-chunking, so the
        buffering changes no bit).
        """
        last = self._last
        if last is None:
            self._origin, self._next_k = t_s, 1
            self._buffer.append(values)
        else:
            t0, v0 = last
            rate, origin, span = self.rate_hz, self._origin, t_s - t0
            while True:
                tk = origin + self._next_k / rate
                if tk > t_s:
                    break
                w = tk - t0
                self._buffer.append(tuple(a + w * ((b - a) / span) for a, b in zip(v0, values, strict=True)))
                self._next_k += 1
        self._last = (t_s, values)
        if len(self._buffer) + self._block_rows >= _FLUSH_ROWS:
            self.flush()

    def push_many(self, t_s: np.ndarray, values: np.ndarray, *, hold: bool = False) -> None:
        """Rows (n, len(COLUMNS)) at stamps ``t_s`` (n,) s, increasing: the same grid rows, bit for bit, as n
        calls of :meth:`push_one` (the same interpolation formula, element by element in numpy).

        ``hold``: the grid rows wait until :meth:`release` lets them count (a caller that reads the metrics at
        several samples of a long run interpolates it once); nothing else may be pushed meanwhile."""
        n = t_s.shape[0]
        if n == 0:
            return
        if self._last is None:
            self.push_one(float(t_s[0]), tuple(values[0].tolist()))
            t_s, values = t_s[1:], values[1:]
            if t_s.shape[0] == 0:
                return
        self._take_buffer()
        t0, v0 = self._last  # type: ignore[misc]
        times = np.concatenate(([t0], t_s))
        rows = np.vstack([np.asarray(v0, dtype=np.float64)[None, :], values])
        rate, origin = self.rate_hz, self._origin
        # Grid points origin + k / rate up to the last stamp (the scalar loop's test, tk <= t_s, per point).
        last_k = self._next_k + max(0, int((t_s[-1] - origin) * rate) - self._next_k + 2)
        ks = np.arange(self._next_k, last_k + 1)
        tk = origin + ks / rate
        tk = tk[tk <= t_s[-1]]
        if tk.size:
            j = np.searchsorted(times, tk, side="left")  # first stamp at or after each grid point
            a, b = rows[j - 1], rows[j]
            span = (times[j] - times[j - 1])[:, None]
            w = (tk - times[j - 1])[:, None]
            if hold:
                self._ahead.append((tk, a + w * ((b - a) / span)))
            else:
                self._blocks.append(a + w * ((b - a) / span))
                self._block_rows += tk.size
            self._next_k += tk.size
        self._last = (float(t_s[-1]), tuple(values[-1].tolist()))
        if self._block_rows + len(self._buffer) >= _FLUSH_ROWS:
            self.flush()

    def release(self, t_s: float) -> None:
        """Let the held grid rows (:meth:`push_many` with ``hold``) up to ``t_s`` (s, inclusive) count."""
        while self._ahead:
            tk, rows = self._ahead[0]
            k = int(np.searchsorted(tk, t_s, side="right"))
            if k == 0:
                break
            if k < tk.shape[0]:
                self._ahead[0] = (tk[k:], rows[k:])
            else:
                self._ahead.pop(0)
            self._blocks.append(rows[:k])
            self._block_rows += k
        if self._block_rows + len(self._buffer) >= _FLUSH_ROWS:
            self.flush()

    def _take_buffer(self) -> None:
        if self._buffer:
            self._blocks.append(np.array(self._buffer, dtype=np.float64))
            self._block_rows += len(self._buffer)
            self._buffer.clear()

    def flush(self) -> None:
        """Feed the buffered grid rows to the metric streams and the STH."""
        self._take_buffer()
        if not self._blocks:
            return
        values = self._blocks[0] if len(self._blocks) == 1 else np.concatenate(self._blocks)
        self._blocks, self._block_rows = [], 0
        self.grid_samples += values.shape[0]
        # Only the columns the channels read: the stream's start window is exactly that wide.
        self._stream.update(np.ascontiguousarray(values[:, :self._stream.n_inputs]), outputs=False)
        if self._sth is not None:
            self._sth_rows.append(values[:, [_COL["base_accel"], _COL["head_z"]]])
            self._sth_held += values.shape[0]
            if self._sth_held >= _STH_ROWS:
                self._feed_sth()

    def _feed_sth(self) -> None:
        """Give the held rows to the STH estimator (exact under re-chunking, so only its read needs them)."""
        if self._sth is not None and self._sth_rows:
            rows = self._sth_rows[0] if len(self._sth_rows) == 1 else np.concatenate(self._sth_rows)
            self._sth_rows, self._sth_held = [], 0
            self._sth.push(rows[:, 0], rows[:, 1])

    def restart(self) -> None:
        """End the segment (long gap or reset of the occupant): keep its doses, start the rest afresh."""
        self.flush()
        current = self._measured()
        if current is not None:
            for name, m in current.items():
                self._doses[name].add(m)
        self._new_segment()

    def _new_segment(self) -> None:
        self._stream = self._new_stream()
        self._last = None
        self._origin, self._next_k = 0.0, 0
        self._buffer.clear()
        self._blocks, self._block_rows = [], 0
        self._ahead = []
        if self._sth is not None:
            self._feed_sth()
            self._sth.reset()

    def zero(self) -> None:
        """Forget everything, doses included (the reset service)."""
        self._doses = {spec.name: _Dose() for spec in self._specs}
        self._new_segment()

    def _measured(self) -> dict[str, AxisMetrics] | None:
        self.flush()
        try:
            return self._stream.metrics()
        except InputSignalError:  # less than tau of data in this segment
            return None

    def metrics(self) -> dict[str, LocationMetrics] | None:
        """Metrics of every location over the covered time, or None before the first tau of data."""
        current = self._measured()
        if current is None and not any(d.n for d in self._doses.values()):
            return None
        running = self._stream.latest_running_rms if current is not None else {}
        out = {}
        for location in self.locations:
            axes = "xyz" if location == self.sensor else "xz"
            values: dict[str, list[float]] = {k: [0.0, 0.0, 0.0] for k in
                                              ("rms", "running_rms", "mtvv", "vdv", "crest_factor", "msdv")}
            exposure = 0.0
            whole: dict[str, AxisMetrics] = {}
            for a in axes:
                i = "xyz".index(a)
                name = f"{location}_{a}"
                measured = self._doses[name].whole(None if current is None else current[name])
                if measured is not None:
                    whole[a] = measured
                n, rms, vdv, mtvv, peak = self._doses[name].combined(_summary(None if current is None else
                                                                              current[name]))
                n_wf, rms_wf, *_ = self._doses[name + "_wf"].combined(
                    _summary(None if current is None else current[name + "_wf"]))
                exposure = n / self.rate_hz
                values["rms"][i], values["vdv"][i], values["mtvv"][i] = rms, vdv, mtvv
                values["running_rms"][i] = running.get(name, 0.0)
                values["crest_factor"][i] = peak / rms if rms > 0.0 else 0.0  # no vibration on the axis
                values["msdv"][i] = rms_wf * math.sqrt(n_wf / self.rate_hz)
            sickness = None
            if location == self.sensor:
                wf = f"{location}_z_wf"
                sickness = self._doses[wf].whole(None if current is None else current[wf])
            out[location] = LocationMetrics(**{k: (v[0], v[1], v[2]) for k, v in values.items()},
                                            exposure_s=exposure, axes=whole,
                                            motion_sickness=sickness)
        return out

    def current(self) -> dict[str, LocationMetrics] | None:
        """:meth:`metrics` without the per-axis records (``axes`` empty, ``motion_sickness`` None): the numbers
        the pipeline emits, the same floats, read every metrics period without building objects per channel."""
        self.flush()
        values = self._stream.channel_values()
        if values is None and not any(d.n for d in self._doses.values()):
            return None
        out = {}
        for location in self.locations:
            axes = "xyz" if location == self.sensor else "xz"
            rows: list[list[float]] = [[0.0, 0.0, 0.0] for _ in range(6)]  # rms, running, mtvv, vdv, crest, msdv
            exposure = 0.0
            for a in axes:
                i = "xyz".index(a)
                name = f"{location}_{a}"
                c, c_wf = self._index[name], self._index[name + "_wf"]
                n, rms, vdv, mtvv, peak = self._doses[name].combined(None if values is None else (
                    values.n_samples, values.rms[c], values.vdv[c], values.mtvv[c], values.peak[c]))
                n_wf, rms_wf, *_ = self._doses[name + "_wf"].combined(None if values is None else (
                    values.n_samples, values.rms[c_wf], values.vdv[c_wf], values.mtvv[c_wf], values.peak[c_wf]))
                exposure = n / self.rate_hz
                rows[0][i], rows[3][i], rows[2][i] = rms, vdv, mtvv
                rows[1][i] = values.running_rms[c] if values is not None else 0.0
                rows[4][i] = peak / rms if rms > 0.0 else 0.0  # no vibration on the axis
                rows[5][i] = rms_wf * math.sqrt(n_wf / self.rate_hz)
            rms_v, running_v, mtvv_v, vdv_v, crest_v, msdv_v = ((r[0], r[1], r[2]) for r in rows)
            out[location] = LocationMetrics(rms_v, running_v, mtvv_v, vdv_v, crest_v, msdv_v, exposure_s=exposure)
        return out

    def exposure(self, sensor: LocationMetrics, daily_exposure_h: float) -> tuple[float, float, float]:
        """(a_v, A(8) over the covered time, A(8) projected to ``daily_exposure_h``) of the sensor metrics."""
        total = math.sqrt(sum(v * v for v in sensor.rms))
        k_rms = max(k * rms for k, rms in zip(_HEALTH_K_XYZ, sensor.rms, strict=True))
        a8_so_far = k_rms * math.sqrt(sensor.exposure_s / REFERENCE_DURATION_S)
        a8_daily = k_rms * math.sqrt(daily_exposure_h * 3600.0 / REFERENCE_DURATION_S)
        return total, a8_so_far, a8_daily

    def sth(self) -> WindowedEstimate | None:
        """The STH estimate of the present window, or None (no model, or fewer than min_averages segments)."""
        self.flush()
        self._feed_sth()
        return None if self._sth is None else self._sth.current()
