"""The measured comfort stage: ISO 2631-1 metrics at every instrumented point, the point and overall vibration
total values (8.2) and the health method at the seat surface. No ROS.

Each extra sensor of a merged block (:class:`~seated_occupant.live.measured_block.MeasuredBlock`) is weighted
on its own grid, at its own rate, with its location's weightings from
:data:`~seated_occupant.comfort.locations.COMFORT_TABLE` (:func:`~seated_occupant.comfort.total_value.comfort_channels`;
the measured head with Wk on every axis by the occupant convention, no verdict) and Wf on every axis for the
MSDV. The seat surface's rotations (``SensorBlock.angular_accel``, rad/s^2) are weighted with We where the
sensor gives them (location ``seat_rotation``). Every ``metrics_period_s`` the stage gives a
:class:`~seated_occupant.live.measured_snapshots.MeasuredComfortSnapshot`: the metrics per location, the
point total values and the overall total value with its Annex C reactions (the seat floor stands in for the
seat surface only when no seat-surface sensor is configured: it is weighted here from the block's floor rows),
and the health method's exposure at the seat surface where one is measured (else the floor stage's
``comfort/floor/exposure`` stays the health value, labelled floor).

A sensor that restarts (``SensorBlock.restarted``) ends its segment: its running r.m.s. starts again, its doses
(r.m.s. over the covered time, VDV, MTVV, peak, MSDV) carry on, as the floor's. A sensor absent from a block
(silent) adds nothing: its values hold, and it counts no exposure time. Everything is exact under re-chunking
(the metric streams are), so one block or many give the same values.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort.axes import Axis, RotationAxis
from seated_occupant.comfort.locations import ComfortPoint
from seated_occupant.comfort.metrics import AxisMetrics, ChannelSpec, WeightedMetricsStream
from seated_occupant.comfort.total_value import comfort_channels, overall_total_value, point_total_value
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import SeatedOccupantError
from seated_occupant.live.comfort_stage import ComfortStage
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.measured_snapshots import MeasuredComfortSnapshot
from seated_occupant.live.snapshots import LocationMetrics

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.comfort.assessment import ComfortReaction
    from seated_occupant.comfort.total_value import PointTotal
    from seated_occupant.live.measured_block import MeasuredBlock, SensorBlock
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["SEAT_ROTATION", "MeasuredComfortStage"]

SEAT_ROTATION = "seat_rotation"
"""The location name of the seat surface's rotations (``comfort/seat_rotation/...``; rx, ry, rz on x, y, z)."""
_ROTATIONS = tuple(RotationAxis)
_Summary = tuple[int, float, float, float, float]  # n, rms, vdv, mtvv, peak


def _combined(parts: list[_Summary], current: _Summary | None) -> _Summary:
    """One channel over its finished segments and the current one: r.m.s. from the summed squares, VDV from the
    summed fourth powers, MTVV and peak as maxima."""
    if not parts:  # no restart yet: the current segment is everything
        return current if current is not None else (0, 0.0, 0.0, 0.0, 0.0)
    every = parts + ([current] if current is not None else [])
    n = sum(p[0] for p in every)
    sum_sq = sum(p[1] * p[1] * p[0] for p in every)
    return (n, math.sqrt(sum_sq / n) if n else 0.0, sum(p[2] ** 4 for p in every) ** 0.25,
            max((p[3] for p in every), default=0.0), max((p[4] for p in every), default=0.0))


class _ChannelSet:
    """Weighted metric streams of some channels at one rate, with their doses carried over segment ends."""

    def __init__(self, rate_hz: float, channels: Sequence[ChannelSpec]) -> None:
        self.rate_hz, self.channels = rate_hz, tuple(channels)
        self._stream = WeightedMetricsStream(rate_hz, self.channels)  # raises for a rate too low
        self._parts: list[list[_Summary]] = [[] for _ in self.channels]
        self._records: list[dict[str, AxisMetrics]] = []  # each finished segment's metrics per channel

    def push(self, rows: np.ndarray) -> None:
        if rows.shape[0]:
            self._stream.update(np.ascontiguousarray(rows, dtype=np.float64), outputs=False)

    def end_segment(self) -> None:
        values = self._stream.channel_values()
        if values is not None:
            self._records.append(self._stream.metrics())
            for c, parts in enumerate(self._parts):
                parts.append((values.n_samples, values.rms[c], values.vdv[c], values.mtvv[c], values.peak[c]))
        self._stream = WeightedMetricsStream(self.rate_hz, self.channels)

    def records(self) -> dict[str, AxisMetrics]:
        """Per channel name the ISO 2631-1 metrics over the covered time (the finished segments and this one)."""
        parts = [*self._records]
        if self._stream.channel_values() is not None:
            parts.append(self._stream.metrics())
        return {c.name: AxisMetrics.over_segments([p[c.name] for p in parts]) for c in self.channels} if parts else {}

    def values(self) -> tuple[list[_Summary], list[float]] | None:
        """Per channel (n, rms, vdv, mtvv, peak) over the covered time and the latest running r.m.s.; None before
        the first tau of data."""
        values = self._stream.channel_values()
        if values is None and not any(self._parts):
            return None
        summaries = [_combined(parts, None if values is None else
                               (values.n_samples, values.rms[c], values.vdv[c], values.mtvv[c], values.peak[c]))
                     for c, parts in enumerate(self._parts)]
        running = list(values.running_rms) if values is not None else [0.0] * len(self.channels)
        return summaries, running


def _location_metrics(summaries: list[_Summary], running: list[float], rate_hz: float, msdv: bool) -> LocationMetrics:
    """The first three channels (x, y, z or rx, ry, rz) as LocationMetrics; with ``msdv`` the next three are Wf."""
    three = summaries[:3]
    rms = tuple(s[1] for s in three)
    crest = tuple(s[4] / s[1] if s[1] > 0.0 else 0.0 for s in three)  # no vibration on the axis: 0
    dose = tuple(s[1] * math.sqrt(s[0] / rate_hz) for s in summaries[3:6]) if msdv else (0.0, 0.0, 0.0)
    exposure = three[0][0] / rate_hz

    def axes(v: Sequence[float]) -> tuple[float, float, float]:
        return (v[0], v[1], v[2])
    return LocationMetrics(axes(rms), axes(running[:3]), axes([s[3] for s in three]), axes([s[2] for s in three]),
                           axes(crest), axes(dose), exposure_s=exposure)


class _SensorComfort:
    """One sensor's channels: x, y, z with its location's weightings and Wf (MSDV); the rotations with We."""

    def __init__(self, sensor: Sensor, block: SensorBlock) -> None:
        self.sensor = sensor
        location = sensor.location
        axes = tuple(Axis)
        if location.is_occupant:
            weighted = [ChannelSpec(a.value, i, Weighting.WK) for i, a in enumerate(axes)]
        else:
            weighted = comfort_channels(location, axes)
        wf = [ChannelSpec(f"{a.value}_wf", i, Weighting.WF) for i, a in enumerate(axes)]
        self.translation = _ChannelSet(block.rate_hz, weighted + wf)
        self.rotation: _ChannelSet | None = None
        if sensor is Sensor.SEAT and block.angular_accel is not None:
            self.rotation = _ChannelSet(block.rate_hz, comfort_channels(location, _ROTATIONS))

    def push(self, block: SensorBlock) -> None:
        if block.restarted:
            self.translation.end_segment()
            if self.rotation is not None:
                self.rotation.end_segment()
        self.translation.push(block.accel)
        if self.rotation is not None and block.angular_accel is not None:
            self.rotation.push(block.angular_accel)

    def metrics(self, *, records: bool) -> dict[str, LocationMetrics]:
        """The sensor's locations; with ``records`` each carries its per-axis metrics (``axes``, the MSDV's
        ``motion_sickness``) for the offline report's assessment."""
        out = {}
        values = self.translation.values()
        if values is not None:
            m = _location_metrics(*values, self.translation.rate_hz, msdv=True)
            if records:
                every = self.translation.records()
                m = m._replace(axes={a.value: every[a.value] for a in Axis}, motion_sickness=every["z_wf"])
            out[self.sensor.location_name] = m
        if self.rotation is not None and (rotation := self.rotation.values()) is not None:
            m = _location_metrics(*rotation, self.rotation.rate_hz, msdv=False)
            if records:
                m = m._replace(axes=self.rotation.records())
            out[SEAT_ROTATION] = m
        return out


_POINTS = {"seat": ComfortPoint.SEAT, SEAT_ROTATION: ComfortPoint.SEAT_ROTATION, "backrest": ComfortPoint.BACKREST,
           "feet": ComfortPoint.FEET, "floor": ComfortPoint.FLOOR}


def _point(location: str, m: LocationMetrics) -> PointTotal:
    point = _POINTS[location]
    axes = _ROTATIONS if point.rotational else tuple(Axis)
    return point_total_value(point, dict(zip(axes, m.rms, strict=True)))


class MeasuredComfortStage:
    """ISO 2631-1 at every instrumented point (module docstring); ``sensors``: the configured extra sensors."""

    def __init__(self, settings: LiveSettings, sensors: frozenset[Sensor]) -> None:
        self._extra = tuple(s for s in Sensor if s in sensors and s is not Sensor.FLOOR)
        self._has_points = any(s is not Sensor.HEAD for s in self._extra)
        # The floor stands in for the seat surface only without a seat-surface sensor configured.
        self._floor_point = self._has_points and Sensor.SEAT not in sensors
        self._streams: dict[Sensor, _SensorComfort] = {}
        self._notes: dict[Sensor, str] = {}
        self._reactions: tuple[ComfortReaction, ...] | None = None

    def push_block(self, block: MeasuredBlock) -> None:
        """Weight and accumulate each sensor's rows of the block (a sensor absent adds nothing)."""
        wanted = (*self._extra, Sensor.FLOOR) if self._floor_point else self._extra
        for sensor in wanted:
            rows = block.sensors.get(sensor)
            if rows is None or sensor in self._notes:
                continue
            stream = self._streams.get(sensor)
            if stream is None:
                try:
                    stream = self._streams[sensor] = _SensorComfort(sensor, rows)
                except SeatedOccupantError as error:  # a rate too low for the location's weightings
                    self._notes[sensor] = f"{sensor.location_name}: no comfort values ({error})"
                    continue
            stream.push(rows)

    def records(self) -> dict[str, LocationMetrics]:
        """Every location's metrics now with its per-axis ISO 2631-1 records (``axes``; ``motion_sickness`` the
        vertical Wf channel): what the offline report assesses at the end of a record (built on request, not
        with every snapshot)."""
        out: dict[str, LocationMetrics] = {}
        for stream in self._streams.values():
            out.update(stream.metrics(records=True))
        return out

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> MeasuredComfortSnapshot | None:
        """The metrics, total values and seat-surface exposure now; None before any sensor's first tau."""
        metrics: dict[str, LocationMetrics] = {}
        for stream in self._streams.values():
            metrics.update(stream.metrics(records=False))
        if not metrics:
            return None
        points = [_point(location, m) for location, m in metrics.items() if location in _POINTS]
        overall = overall_total_value(points) if points and self._has_points else None
        reactions = overall.reactions if overall is not None else ()
        changed = self._reactions is not None and reactions != self._reactions
        self._reactions = reactions
        seat = metrics.get(Sensor.SEAT.location_name)
        exposure = None if seat is None else ComfortStage.exposure(seat, settings.daily_exposure_h)
        return MeasuredComfortSnapshot(stamp_ns, metrics, overall, exposure, reactions, changed,
                                       tuple(self._notes.values()))

