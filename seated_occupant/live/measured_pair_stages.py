"""The measured-path stages: field SEAT (floor to seat surface) and the measured transmissibilities. No ROS.

Both read two sensors of each merged block brought onto one grid
(:class:`~seated_occupant.live.measured_pairs.PathGrid`: the lower rate, the faster sensor decimated through an
anti-alias FIR; a sensor absent or restarting restarts the path, so a silent sensor pauses only these outputs).

* :class:`SeatFactorStage` (``comfort/seat/seat_factor``):
  :class:`~seated_occupant.comfort.seat_factor.SeatFactorStream` over x, y, z, cumulative since the path's
  start or its last restart and over the sliding window of ``sth_window_s`` (1 s steps); an axis whose floor
  a_w is below ``seat_min_floor_rms_mps2`` gives no SEAT.
* :class:`MeasuredTransferStage` (``transmissibility/<path>/...``): H1 and coherence of the vertical axes of
  ``floor_to_seat``, ``floor_to_head`` and ``seat_to_head``
  (:class:`~seated_occupant.comfort.transfer_paths.MeasuredPath`, those whose sensors are configured) over the
  sliding window (``sth_window_s``) and, with ``keep_records``, over the whole record (the completed Welch
  segments of every stretch the path ran; an interrupted segment is dropped), with the STH's settings
  (resolution, band, coherence threshold); a snapshot every ``sth_update_s`` of stamp time, its curve over
  the excited, coherent bins only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.seat_factor import SeatFactorStream
from seated_occupant.comfort.transfer_paths import MeasuredPath
from seated_occupant.comfort.transmissibility import RecordTransmissibility, StreamingTransmissibility
from seated_occupant.errors import SeatedOccupantError
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.measured_pairs import PathGrid
from seated_occupant.live.measured_snapshots import MeasuredSeatSnapshot, MeasuredTransferSnapshot, PathTransfer
from seated_occupant.live.snapshots import SthPeak

if TYPE_CHECKING:
    from seated_occupant.live.measured_block import MeasuredBlock
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["PATH_SENSORS", "MeasuredTransferStage", "SeatFactorStage"]

#: The input and output sensor of each measured path.
PATH_SENSORS: dict[MeasuredPath, tuple[Sensor, Sensor]] = {
    MeasuredPath.FLOOR_TO_SEAT: (Sensor.FLOOR, Sensor.SEAT),
    MeasuredPath.FLOOR_TO_HEAD: (Sensor.FLOOR, Sensor.HEAD),
    MeasuredPath.SEAT_TO_HEAD: (Sensor.SEAT, Sensor.HEAD),
}
_Z = 2  # the vertical column of SensorBlock.accel


class SeatFactorStage:
    """Field SEAT of the seat surface over the seat floor (module docstring)."""

    def __init__(self, settings: LiveSettings) -> None:
        self._grid = PathGrid(Sensor.FLOOR, Sensor.SEAT)
        self._settings = settings
        self._stream: SeatFactorStream | None = None

    @property
    def refusal(self) -> str | None:
        """Why the path gives nothing (rates not in an integer ratio), or None."""
        return self._grid.refusal

    def push_block(self, block: MeasuredBlock) -> None:
        """Take the block's floor and seat rows (the path restarts where either is absent or restarts)."""
        rows = self._grid.push(block)
        if rows is None:
            return
        if self._stream is None:
            assert self._grid.rate_hz is not None
            s = self._settings
            self._stream = SeatFactorStream(self._grid.rate_hz, axes=tuple(Axis), window_s=s.sth_window_s,
                                            min_floor_rms_mps2=s.seat_min_floor_rms_mps2)
        elif rows.restarted:
            self._stream.reset()
        if rows.first.shape[0]:
            self._stream.push(rows.first, rows.second)

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> MeasuredSeatSnapshot | None:
        """The SEAT now, or None before the path's first tau (1 s)."""
        if self._stream is None:
            return None
        current = self._stream.current()
        if current.cumulative is None:
            return None
        return MeasuredSeatSnapshot(stamp_ns, current, self._stream.sample_rate_hz)


class _Path:
    """One path's grid and estimators (built at its first pairs, at the path's rate)."""

    def __init__(self, path: MeasuredPath) -> None:
        self.path = path
        self.grid = PathGrid(*PATH_SENSORS[path])
        self.window: StreamingTransmissibility | None = None
        self.record: RecordTransmissibility | None = None
        self.refusal: str | None = None

    def push(self, block: MeasuredBlock, settings: LiveSettings, keep_records: bool) -> None:
        rows = self.grid.push(block)
        if rows is None or self.refusal is not None:
            return
        if self.window is None:
            assert self.grid.rate_hz is not None
            try:
                self.window = StreamingTransmissibility(self.grid.rate_hz, settings=settings.sth_settings(),
                                                        window_s=settings.sth_window_s, update_interval_s=1e9)
            except SeatedOccupantError as error:  # the path's rate too low for the STH band or resolution
                self.refusal = f"{self.path.value}: no transmissibility ({error})"
                return
            if keep_records:
                self.record = RecordTransmissibility(self.grid.rate_hz, settings=settings.sth_settings())
        elif rows.restarted:
            self.window.reset()
            if self.record is not None:
                self.record.restart()
        if rows.first.shape[0]:  # the merge's rows are finite (the input stages checked them): not again
            self.window.push_finite(rows.first[:, _Z], rows.second[:, _Z])
            if self.record is not None:
                self.record.push_finite(rows.first[:, _Z], rows.second[:, _Z])

    def transfer(self, settings: LiveSettings) -> PathTransfer | None:
        if self.window is None or self.grid.rate_hz is None:
            return None
        window = self.window.current()
        whole = self.record.estimate() if self.record is not None else None
        if window is None and whole is None:
            return None
        curve, peak = np.empty((4, 0)), None
        if window is not None:
            est = window.estimate
            keep = est.coherent_mask()
            curve = np.vstack([est.frequencies_hz[keep], np.abs(est.h1[keep]), np.angle(est.h1[keep]),
                               est.coherence[keep]])
            found = est.peak()
            if found is not None and keep.any():
                summary = SthPeak(found.frequency_hz, found.gain, float(est.coherence[keep].mean()))
                peak = summary if all(np.isfinite(summary)) else None
        return PathTransfer(window, curve, peak, whole, self.grid.rate_hz)


class MeasuredTransferStage:
    """The measured transmissibilities of the configured paths (module docstring)."""

    def __init__(self, settings: LiveSettings, sensors: frozenset[Sensor], *, keep_records: bool = False) -> None:
        self._paths = [_Path(p) for p, pair in PATH_SENSORS.items() if set(pair) <= sensors]
        self._settings = settings
        self._keep = keep_records
        self._next_ns: int | None = None

    @property
    def refusals(self) -> tuple[str, ...]:
        """Why a path gives nothing (rates not in an integer ratio, a rate too low for the STH band)."""
        return tuple(r for p in self._paths for r in (p.grid.refusal, p.refusal) if r is not None)

    def push_block(self, block: MeasuredBlock) -> None:
        """Take the block's rows of every path."""
        for path in self._paths:
            path.push(block, self._settings, self._keep)

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> MeasuredTransferSnapshot | None:
        """The estimates every ``sth_update_s`` of stamp time (None between, and before any path has one)."""
        period = round(settings.sth_update_s * 1e9)
        if self._next_ns is None:
            self._next_ns = stamp_ns + period
            return None
        if stamp_ns < self._next_ns:
            return None
        self._next_ns += period * ((stamp_ns - self._next_ns) // period + 1)
        paths = {p.path: t for p in self._paths if (t := p.transfer(settings)) is not None}
        return MeasuredTransferSnapshot(stamp_ns, paths) if paths else None

