"""What the live pipeline's stages produce: typed snapshots, one type per stage (no topic, no message).

The emission step (:mod:`seated_occupant.live.emission`) turns them into topic messages; the offline
processor builds its report from them. Every push returns the snapshots it produced
(``PipelineOutput.snapshots``, ``ColumnarOutput.snapshots``, in the order they were taken; select one kind
with ``out.of(ComfortSnapshot)``), and ``LivePipeline.latest`` holds the last one of each kind.

Units: SI throughout (m/s^2, m/s^1.75 for VDV, m/s^1.5 for MSDV, s, Hz, rad); stamps are integer ns of the
input stamps, the stamp of the sample a snapshot was taken at.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple, Union

from seated_occupant.live.measured_snapshots import (
    MeasuredComfortSnapshot,
    MeasuredSeatSnapshot,
    MeasuredTransferSnapshot,
)
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.live.snapshot_values import Exposure, LocationMetrics, SthPeak

if TYPE_CHECKING:
    from collections.abc import Mapping

    import numpy as np

    from seated_occupant.comfort.assessment import CautionZone, ComfortReaction, ExposureZone
    from seated_occupant.comfort.spinal_dose import SpinalDose
    from seated_occupant.comfort.transmissibility import WindowedEstimate

__all__ = ["Bands", "ComfortSnapshot", "Exposure", "LinearSth", "LocationMetrics", "OccupantRows", "OccupantSample",
           "PostureSnapshot", "Snapshot", "SpinalSnapshot", "SthPeak", "SthSnapshot"]


class OccupantSample(NamedTuple):
    """The occupant at one published input sample: ``row`` is the stepper's output row (the columns of
    :data:`~seated_occupant.occupant.integration.OUTPUT_COLUMNS`, SI), as Python floats."""

    stamp_ns: int
    row: list[float]


class OccupantRows(NamedTuple):
    """The occupant at the published samples of a chunk: ``stamps_ns`` (n,) int64, ``table`` (n, columns)."""

    stamps_ns: np.ndarray
    table: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """(n,) values of one output column, e.g. ``head_vertical_accel`` (m/s^2)."""
        from seated_occupant.occupant.integration import COLUMN  # the kernels' module: loaded by the stepper

        return self.table[:, COLUMN[name]]


class LinearSth(NamedTuple):
    """The linear model's seat-to-head transmissibility on the live bins: ``curve`` (3, F) rows
    frequency_hz, gain, phase_rad. Taken once, with the first published occupant sample."""

    stamp_ns: int
    curve: np.ndarray


class Bands(NamedTuple):
    """The comfort band and health zones held (with hysteresis): the ISO 2631-1 comfort reactions of a_v,
    the EU 2002/44/EC zone of A(8) and the ISO 2631-1 Annex B caution zone of the k-weighted a_w."""

    reactions: tuple[ComfortReaction, ...]
    exposure_zone: ExposureZone
    caution_zone: CautionZone


class ComfortSnapshot(NamedTuple):
    """The comfort metrics stage every ``metrics_period_s``: ``metrics`` per location (the sensor's
    ``floor`` or ``seat`` first, then ``head`` and ``trunk``; ``axes`` empty: the emitted numbers),
    ``floor_ratios`` (head, trunk: x and z a_w over the floor's vertical a_w, y 0), the exposure at the
    sensor and the bands held; ``bands_changed``: they differ from the previous snapshot's."""

    stamp_ns: int
    sensor: str
    metrics: Mapping[str, LocationMetrics]
    floor_ratios: Mapping[str, tuple[float, float, float]]
    exposure: Exposure
    bands: Bands
    bands_changed: bool


class SpinalSnapshot(NamedTuple):
    """The spinal-dose stage every ``metrics_period_s``: the ISO 2631-5 dose of the sensor location's
    vertical axis so far (``location`` ``seat`` or ``floor``; the recursive path, D_zd and the Annex C risk
    projected with the settings of the moment)."""

    stamp_ns: int
    location: str
    dose: SpinalDose


class SthSnapshot(NamedTuple):
    """The live STH every ``sth_update_s``: the sliding-window estimate, the published ``curve`` (4, k) rows
    frequency_hz, gain, phase_rad, coherence over the finite bins up to ``sth_band_high_hz``, and the
    ``peak`` (None without a coherent bin, or where a value would not be finite)."""

    stamp_ns: int
    window: WindowedEstimate
    curve: np.ndarray
    peak: SthPeak | None


class PostureSnapshot(NamedTuple):
    """The posture every ``marker_period_s`` as 3-D points (m) in the seat-floor frame: ``body`` (6, 3) pairs
    hip-knee, hip-neck, neck-head top; ``joints`` (3, 3) hip, neck, head top; ``springs`` (8, 3) pairs of the
    seat-pan and backrest springs' ends (:mod:`seated_occupant.live.posture`)."""

    stamp_ns: int
    body: np.ndarray
    joints: np.ndarray
    springs: np.ndarray


Snapshot = Union[OccupantSample, OccupantRows, LinearSth, ComfortSnapshot, SpinalSnapshot, SthSnapshot,  # noqa: UP007
                 PostureSnapshot,
                 MeasuredComfortSnapshot, MeasuredSeatSnapshot, MeasuredTransferSnapshot,
                 ModelCheckSnapshot]  # the measured stages
