"""What the measured-motion stages produce: typed snapshots, one type per stage (no topic, no message). No ROS.

The stages (:mod:`seated_occupant.live.measured_comfort_stage`, :mod:`seated_occupant.live.measured_pair_stages`)
take merged blocks (:mod:`seated_occupant.live.measured_block`); the emission step
(:mod:`seated_occupant.live.measured_emission`) turns these snapshots into messages and the offline processor
its report.json blocks (:mod:`seated_occupant.offline.measured_report`). Units: SI (m/s^2, rad/s^2 for the
seat rotations, m/s^1.75 VDV, Hz, rad); stamps integer ns of input stamp time.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from collections.abc import Mapping

    import numpy as np

    from seated_occupant.comfort.assessment import ComfortReaction
    from seated_occupant.comfort.seat_factor import SeatFactorSnapshot
    from seated_occupant.comfort.total_value import OverallComfort
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate, WindowedEstimate
    from seated_occupant.live.snapshot_values import Exposure, LocationMetrics, SthPeak

__all__ = ["MeasuredComfortSnapshot", "MeasuredSeatSnapshot", "MeasuredTransferSnapshot", "PathTransfer"]


class MeasuredComfortSnapshot(NamedTuple):
    """ISO 2631-1 at every instrumented point, every ``metrics_period_s``.

    ``metrics``: per location name (``seat``, ``seat_rotation`` (rx, ry, rz in rad/s^2 on x, y, z),
    ``backrest``, ``feet``, ``head_measured``; ``floor`` where it stands in for the seat surface in the
    overall value) the per-axis metrics over the covered time, with the location's weightings (the head: Wk
    by convention); ``overall``: the point and overall vibration total values with the Annex C reactions
    (None with no comfort point measured yet); ``exposure``: the health method at the seat surface (None
    without a seat-surface sensor: the floor stage's ``comfort/floor/exposure`` is then the health value);
    ``reactions_changed``: the overall reactions differ from the previous snapshot's; ``notes``: why a
    sensor gives nothing (a rate too low for its weightings).
    """

    stamp_ns: int
    metrics: Mapping[str, LocationMetrics]
    overall: OverallComfort | None
    exposure: Exposure | None
    reactions: tuple[ComfortReaction, ...]
    reactions_changed: bool
    notes: tuple[str, ...] = ()


class MeasuredSeatSnapshot(NamedTuple):
    """Field SEAT (ISO 10326-1 Formula 2) of the seat surface over the seat floor, every ``metrics_period_s``:
    per axis x, y, z, cumulative since the path's start (or its last restart) and over the sliding window
    (``sth_window_s``), with the VDV ratio beside it (:class:`~seated_occupant.comfort.seat_factor.SeatFactorSnapshot`);
    ``rate_hz``: the path's common grid."""

    stamp_ns: int
    seat: SeatFactorSnapshot
    rate_hz: float


class PathTransfer(NamedTuple):
    """One measured path's transmissibility (vertical axes): the sliding-window estimate and its published
    ``curve`` (4, k) rows frequency_hz, gain, phase_rad, coherence over the excited, coherent bins of the
    STH band (as the STH's peak rule counts them); ``peak`` (None without such a bin); ``whole_record`` the
    estimate over every segment so far (the offline processor, ``keep_records``; else None); ``rate_hz``
    the path's common grid."""

    window: WindowedEstimate | None
    curve: np.ndarray
    peak: SthPeak | None
    whole_record: TransmissibilityEstimate | None
    rate_hz: float


class MeasuredTransferSnapshot(NamedTuple):
    """The measured transmissibilities every ``sth_update_s``: each path with an estimate (``floor_to_seat``,
    ``floor_to_head``, ``seat_to_head``)."""

    stamp_ns: int
    paths: Mapping[MeasuredPath, PathTransfer]
