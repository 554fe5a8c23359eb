"""What ``process`` keeps of the measured stages' snapshots over a recording, for its plots and report.

The live pipeline gives the measured snapshots every ``metrics_period_s`` (``sth_update_s`` for the
transmissibilities) where extra sensors are fed, from the floor's pushes and the other sensors' alike.
:class:`MeasuredSeries` keeps the model check (:class:`~.model_check_series.ModelCheckSeries`), the field
SEAT once a second of stamp time (and the last one), and the last transmissibility snapshot, whose
whole-record estimates are the record's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seated_occupant.live.measured_snapshots import MeasuredSeatSnapshot, MeasuredTransferSnapshot
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.offline.model_check_series import ModelCheckSeries

if TYPE_CHECKING:
    from seated_occupant.comfort.seat_factor import SeatFactorSnapshot
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.live.outputs import ColumnarOutput

__all__ = ["MeasuredSeries"]


class MeasuredSeries:
    """The measured snapshots of a run as the report and the plots keep them (see the module docstring)."""

    def __init__(self, every_s: float = 1.0) -> None:
        self.checks = ModelCheckSeries(every_s)
        self._every_ns = round(every_s * 1e9)
        self._seat: list[MeasuredSeatSnapshot] = []
        self._last_seat: MeasuredSeatSnapshot | None = None
        self._transfer: MeasuredTransferSnapshot | None = None

    def add(self, out: ColumnarOutput) -> None:
        """The snapshots of one push (the floor's or another sensor's), in stamp order."""
        self.checks.add(out.of(ModelCheckSnapshot))
        for seat in out.of(MeasuredSeatSnapshot):
            self._last_seat = seat
            if not self._seat or seat.stamp_ns >= self._seat[-1].stamp_ns + self._every_ns:
                self._seat.append(seat)
        for transfer in out.of(MeasuredTransferSnapshot):
            self._transfer = transfer

    def seat_factor(self, start_ns: int) -> tuple[tuple[float, SeatFactorSnapshot], ...]:
        """(time from ``start_ns`` in s, SEAT) once a second and the last one; empty without a seat sensor."""
        kept = list(self._seat)
        if self._last_seat is not None and (not kept or kept[-1] is not self._last_seat):
            kept.append(self._last_seat)
        return tuple(((s.stamp_ns - start_ns) * 1e-9, s.seat) for s in kept)

    def transmissibilities(self) -> dict[MeasuredPath, TransmissibilityEstimate]:
        """Each measured path's whole-record estimate at the last snapshot (empty without the sensors)."""
        if self._transfer is None:
            return {}
        return {path: t.whole_record for path, t in self._transfer.paths.items() if t.whole_record is not None}
