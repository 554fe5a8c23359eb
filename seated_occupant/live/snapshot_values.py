"""Small value types the stages' snapshots carry (:mod:`seated_occupant.live.snapshots` and
:mod:`seated_occupant.live.measured_snapshots` both use them; import them from either). No ROS."""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.comfort.metrics import AxisMetrics

__all__ = ["Exposure", "LocationMetrics", "SthPeak"]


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


class Exposure(NamedTuple):
    """The health method at the sensor location: a_v (root sum of squares of the axes' a_w), the largest
    k-weighted a_w (k 1.4, 1.4, 1), A(8) over the covered time and projected to ``daily_exposure_h``."""

    total_value: float
    k_rms: float
    a8_so_far: float
    a8_daily: float
    daily_exposure_h: float


class SthPeak(NamedTuple):
    """The live STH peak: frequency (Hz) and gain of the largest |H1| over the coherent, excited bins of the
    band, and the mean coherence over the band (what ``occupant/sth/peak`` carries)."""

    frequency_hz: float
    gain: float
    mean_coherence: float
