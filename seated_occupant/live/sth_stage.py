"""The live STH stage: the sliding-window seat-to-head transmissibility on the uniform grid.

The grid's ``base_accel`` (the model's input after its high-pass) is the seat signal, ``head_z`` the
head's vertical acceleration; the Welch estimator
(:class:`~seated_occupant.comfort.transmissibility.StreamingTransmissibility`, exact under re-chunking) is
read on the pipeline's stamp schedule (``sth_update_s``), not on its own. A segment end (a long gap, a
restart) starts the window again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort.transmissibility import StreamingTransmissibility
from seated_occupant.live.grid import COLUMN, UniformGrid
from seated_occupant.live.snapshots import SthPeak, SthSnapshot

if TYPE_CHECKING:
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["SthStage"]

_STH_ROWS = 4096  # grid rows held for the estimator (read every few seconds) before it takes them
_SEAT_HEAD = [COLUMN["base_accel"], COLUMN["head_z"]]


class SthStage:
    """The STH estimator over one grid (attached to it); :meth:`snapshot` is the estimate now."""

    def __init__(self, settings: LiveSettings, grid: UniformGrid) -> None:
        self._grid = grid
        self._sth = StreamingTransmissibility(grid.rate_hz, settings=settings.sth_settings(),
                                              window_s=settings.sth_window_s, update_interval_s=1e9)
        self._rows: list[np.ndarray] = []  # (k, 2) seat and head rows not yet given to the estimator
        self._held = 0
        grid.attach(self)

    def take_block(self, rows: np.ndarray) -> None:
        """Hold the seat and head columns of a grid block (the estimator takes them when read or plenty)."""
        self._rows.append(rows[:, _SEAT_HEAD])
        self._held += rows.shape[0]
        if self._held >= _STH_ROWS:
            self._feed()

    def _feed(self) -> None:
        """Give the held rows to the estimator (exact under re-chunking, so only its read needs them)."""
        if self._rows:
            rows = self._rows[0] if len(self._rows) == 1 else np.concatenate(self._rows)
            self._rows, self._held = [], 0
            self._sth.push(rows[:, 0], rows[:, 1])

    def end_segment(self) -> None:
        """The window starts again."""
        self._feed()
        self._sth.reset()

    def forget(self) -> None:
        """The window starts again (nothing of the STH carries over segments)."""
        self.end_segment()

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> SthSnapshot | None:
        """The estimate of the present window, or None (fewer than min_averages segments)."""
        self._grid.flush()
        self._feed()
        window = self._sth.current()
        if window is None:
            return None
        est = window.estimate
        f = est.frequencies_hz
        keep = (f <= settings.sth_band_high_hz + 1e-9) & np.isfinite(est.h1) & np.isfinite(est.coherence)
        curve = np.vstack([f[keep], np.abs(est.h1[keep]), np.angle(est.h1[keep]), est.coherence[keep]])
        band = (f >= settings.sth_band_low_hz) & (f <= settings.sth_band_high_hz) & np.isfinite(est.coherence)
        peak, summary = est.peak(), None
        if peak is not None and band.any():
            summary = SthPeak(peak.frequency_hz, peak.gain, float(est.coherence[band].mean()))
            if not all(np.isfinite(summary)):  # never a non-finite value
                summary = None
        return SthSnapshot(stamp_ns, window, curve, summary)
