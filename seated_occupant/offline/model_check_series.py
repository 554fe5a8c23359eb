"""The model-check snapshots of a run, as ``process`` keeps them for its report and plot (light: no numpy).

The live pipeline gives a :class:`~seated_occupant.live.model_check_snapshot.ModelCheckSnapshot` every
``metrics_period_s`` where a head sensor is fed; :class:`ModelCheckSeries` keeps one a second without its STH
curves and the last one whole, so an hour's recording keeps a few thousand small snapshots.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable

    from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot

__all__ = ["ModelCheckSeries"]


class ModelCheckSeries:
    """The model-check snapshots of a run as the report and the plot keep them: one every ``every_s`` of stamp
    time without its STH curves (a long recording stays small: a snapshot's curves are a few hundred bins each),
    and the last one whole."""

    def __init__(self, every_s: float = 1.0) -> None:
        self._every_ns = round(every_s * 1e9)
        self._kept: list[ModelCheckSnapshot] = []
        self._last: ModelCheckSnapshot | None = None
        self._next_ns: int | None = None

    def add(self, snapshots: Iterable[ModelCheckSnapshot]) -> None:
        """Snapshots in stamp order (a push's ``out.of(ModelCheckSnapshot)``)."""
        for snapshot in snapshots:
            self._last = snapshot
            if self._next_ns is None or snapshot.stamp_ns >= self._next_ns:
                self._kept.append(snapshot._replace(sth_window=None, sth_record=None))
                self._next_ns = snapshot.stamp_ns + self._every_ns

    def snapshots(self) -> tuple[ModelCheckSnapshot, ...]:
        """The kept ones, the last one whole at the end (empty without a head sensor)."""
        if self._last is None:
            return ()
        kept = self._kept[:-1] if self._kept[-1].stamp_ns == self._last.stamp_ns else self._kept
        return (*kept, self._last)
