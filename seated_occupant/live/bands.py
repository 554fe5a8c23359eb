"""Comfort bands and health zones held with hysteresis, so that a value at an edge does not flap.

A band changes only once its value has left the band held so far by :data:`BAND_HYSTERESIS` (relative):
the ISO 2631-1 comfort reactions of a_v (Annex C), the EU 2002/44/EC zone of A(8) (action and limit
values) and the ISO 2631-1 Annex B caution zone of the k-weighted a_w at the daily exposure.
"""

from __future__ import annotations

import bisect
import math
from typing import TYPE_CHECKING, Generic, TypeVar

from seated_occupant.comfort.assessment import (
    CAUTION_ZONE_RMS_8H,
    EU_A8_ACTION,
    EU_A8_LIMIT,
    CautionZone,
    ComfortReaction,
    ExposureZone,
    caution_zone_rms_bounds,
    comfort_reactions,
)
from seated_occupant.live.snapshots import Bands, Exposure

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["BAND_HYSTERESIS", "BandTracker"]

#: A comfort band or health zone changes once its value is this far (relative) past the edge it crossed.
BAND_HYSTERESIS = 0.05
_REACTION_EDGES = sorted({edge for reaction in ComfortReaction for edge in reaction.band})
_B = TypeVar("_B")


class _Held(Generic[_B]):
    """``classify(value)``, except that the band held so far stays while the value is within
    :data:`BAND_HYSTERESIS` (relative) of it."""

    def __init__(self, classify: Callable[[float], _B]) -> None:
        self._classify = classify
        self.band: _B | None = None

    def __call__(self, value: float) -> _B:
        classify = self._classify
        band = classify(value)
        held = self.band
        if held is not None and band != held and held in (classify(value * (1.0 - BAND_HYSTERESIS)),
                                                          classify(value * (1.0 + BAND_HYSTERESIS))):
            return held
        self.band = band
        return band


def _between_edges(total: float) -> int:
    """Which interval between the ISO 2631-1 comfort band edges ``total`` lies in (-1: not a valid value)."""
    return bisect.bisect_right(_REACTION_EDGES, total) if math.isfinite(total) and total >= 0.0 else -1


class BandTracker:
    """The bands held over successive exposures of one record (:meth:`update`); :meth:`reset` forgets them."""

    def __init__(self) -> None:
        self._reactions: dict[int, tuple[ComfortReaction, ...]] = {}
        self._bounds: tuple[float, tuple[float, float]] | None = None  # daily exposure s, caution zone bounds
        self.reset()

    def reset(self) -> None:
        """Forget the bands held (the next update sets them afresh and counts as a change)."""
        self._comfort = _Held(_between_edges)
        self._exposure = _Held(lambda v: ExposureZone.of(v, EU_A8_ACTION, EU_A8_LIMIT))
        self._caution = _Held(self._caution_zone)
        self._last: Bands | None = None

    def _caution_zone(self, k_rms: float) -> CautionZone:
        assert self._bounds is not None
        return CautionZone.of(k_rms, self._bounds[1])

    def update(self, exposure: Exposure) -> tuple[Bands, bool]:
        """The bands held for ``exposure``, and whether they differ from the previous update's."""
        between = self._comfort(exposure.total_value)
        daily_s = exposure.daily_exposure_h * 3600.0
        if self._bounds is None or self._bounds[0] != daily_s:
            self._bounds = (daily_s, caution_zone_rms_bounds(daily_s) if daily_s > 0 else CAUTION_ZONE_RMS_8H)
        bands = Bands(self._reactions_of(between, exposure.total_value), self._exposure(exposure.a8_daily),
                      self._caution(exposure.k_rms))
        changed = bands != self._last
        self._last = bands
        return bands, changed

    def _reactions_of(self, between: int, total: float) -> tuple[ComfortReaction, ...]:
        """The ISO 2631-1 comfort reactions of the interval ``between`` band edges that ``total`` was put in."""
        if between < 0:
            return tuple(comfort_reactions(total))  # its error names the value
        if between not in self._reactions:
            low = _REACTION_EDGES[between - 1] if between else 0.0  # a value of the interval: its lower edge
            self._reactions[between] = tuple(comfort_reactions(low))
        return self._reactions[between]
