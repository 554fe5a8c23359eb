"""The comfort metrics stage: ISO 2631-1 metric streams per location on the uniform grid, doses, exposure.

Grid rows (:data:`~seated_occupant.live.grid.COLUMNS`) are weighted and accumulated
(:class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`, one compiled call per block for every
channel: x, y, z and Wf at the sensor location ``floor`` or ``seat``, x, z and Wf at the occupant's head
and trunk). Everything here is exact under re-chunking.

A segment end (a long gap, a restart) starts the running r.m.s. again, while the doses carry on over the
covered time: r.m.s. from the summed squares, VDV from the summed fourth powers, MSDV from the summed
squares, MTVV and peak as maxima, exposure time as the sum. Every ``metrics_period_s`` the stage gives a
:class:`~seated_occupant.live.snapshots.ComfortSnapshot`: the metrics, the health method's exposure at
the sensor location and the comfort band and health zones held (:mod:`seated_occupant.live.bands`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort.assessment import HEALTH_K, REFERENCE_DURATION_S, Axis
from seated_occupant.comfort.metrics import AxisMetrics, ChannelSpec, RunningRmsMethod, WeightedMetricsStream
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import InputSignalError
from seated_occupant.live.bands import BandTracker
from seated_occupant.live.grid import COLUMN as _COL
from seated_occupant.live.grid import COLUMNS, UniformGrid
from seated_occupant.live.snapshots import ComfortSnapshot, Exposure, LocationMetrics

if TYPE_CHECKING:
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["COLUMNS", "ComfortStage", "LocationMetrics"]

_WD, _WK, _WF = Weighting.WD, Weighting.WK, Weighting.WF
_HEALTH_K_XYZ = (HEALTH_K[Axis.X], HEALTH_K[Axis.Y], HEALTH_K[Axis.Z])


class _Dose:
    """Doses of one channel over the finished segments."""

    __slots__ = ("mtvv", "n", "parts", "peak", "sum_sq", "vdv4")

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
    """Metric streams, doses and exposure at one grid rate (Hz); see the module docstring.

    ``grid``: the uniform grid it reads (the pipeline's, which the other grid stages read too); None: one of
    its own, which :meth:`push_one` / :meth:`push_many` fill with rows at their stamps (a record of rows).
    """

    def __init__(self, settings: LiveSettings, rate_hz: float, sensor: str, *, grid: UniformGrid | None = None) -> None:
        self.grid = UniformGrid(rate_hz) if grid is None else grid
        self.rate_hz = self.grid.rate_hz
        self.sensor = sensor
        self.locations = (sensor, "head", "trunk") if settings.model_driven else (sensor,)
        self._specs = _channels(sensor, settings.model_driven)
        self._method = RunningRmsMethod(settings.running_rms_method)
        self._doses = {spec.name: _Dose() for spec in self._specs}
        self._index = {spec.name: c for c, spec in enumerate(self._specs)}
        self._bands = BandTracker()
        self._stream = self._new_stream()
        self.grid.attach(self)

    def _new_stream(self) -> WeightedMetricsStream:
        return WeightedMetricsStream(self.rate_hz, self._specs, running_method=self._method)

    # ---- rows at stamps onto the grid (the grid's own methods) --------------------------------------------

    def push_one(self, t_s: float, values: tuple[float, ...]) -> None:
        """One input row at ``t_s`` onto the grid (:meth:`UniformGrid.push_one`)."""
        self.grid.push_one(t_s, values)

    def push_many(self, t_s: np.ndarray, values: np.ndarray, *, hold: bool = False) -> None:
        """Input rows at their stamps onto the grid (:meth:`UniformGrid.push_many`)."""
        self.grid.push_many(t_s, values, hold=hold)

    def restart(self) -> None:
        """End the segment (:meth:`UniformGrid.restart`): the doses are kept, the rest starts afresh."""
        self.grid.restart()

    def zero(self) -> None:
        """Forget everything, doses included (:meth:`UniformGrid.zero`)."""
        self.grid.zero()

    # ---- the grid stage ---------------------------------------------------------------------------------

    def take_block(self, rows: np.ndarray) -> None:
        """Weight and accumulate a block of grid rows."""
        # Only the columns the channels read: the stream's start window is exactly that wide.
        self._stream.update(np.ascontiguousarray(rows[:, :self._stream.n_inputs]), outputs=False)

    def end_segment(self) -> None:
        """Keep the segment's doses; the running r.m.s. starts again."""
        current = self._measured()
        if current is not None:
            for name, m in current.items():
                self._doses[name].add(m)
        self._stream = self._new_stream()

    def forget(self) -> None:
        """Doses, metrics and the bands held back to nothing."""
        self._doses = {spec.name: _Dose() for spec in self._specs}
        self._stream = self._new_stream()
        self._bands.reset()

    def _measured(self) -> dict[str, AxisMetrics] | None:
        try:
            return self._stream.metrics()
        except InputSignalError:  # less than tau of data in this segment
            return None

    def metrics(self) -> dict[str, LocationMetrics] | None:
        """Metrics of every location over the covered time, or None before the first tau of data."""
        self.grid.flush()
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
        self.grid.flush()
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

    @staticmethod
    def exposure(sensor: LocationMetrics, daily_exposure_h: float) -> Exposure:
        """The health method's exposure of the sensor location's metrics."""
        total = math.sqrt(sum(v * v for v in sensor.rms))
        k_rms = max(k * rms for k, rms in zip(_HEALTH_K_XYZ, sensor.rms, strict=True))
        a8_so_far = k_rms * math.sqrt(sensor.exposure_s / REFERENCE_DURATION_S)
        a8_daily = k_rms * math.sqrt(daily_exposure_h * 3600.0 / REFERENCE_DURATION_S)
        return Exposure(total, k_rms, a8_so_far, a8_daily, daily_exposure_h)

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> ComfortSnapshot | None:
        """The metrics now (None before the first tau of data), the exposure, the floor ratios and the bands."""
        metrics = self.current()
        if metrics is None:
            return None
        sensor = metrics[self.sensor]
        exposure = self.exposure(sensor, settings.daily_exposure_h)
        floor_z = sensor.rms[2]
        ratios: dict[str, tuple[float, float, float]] = {}
        for location in ("head", "trunk"):
            if location in metrics and floor_z > 0.0:
                m = metrics[location]
                ratios[location] = (m.rms[0] / floor_z, 0.0, m.rms[2] / floor_z)
        bands, changed = self._bands.update(exposure)
        return ComfortSnapshot(stamp_ns, self.sensor, metrics, ratios, exposure, bands, changed)
