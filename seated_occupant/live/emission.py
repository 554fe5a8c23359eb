"""The emission step: the stages' snapshots as topic messages and events, the only place topics are chosen.

Each snapshot type has its messages here (:class:`Emitter`): the topic (from the table of
:mod:`seated_occupant.live.topics`), the stamp (the snapshot's) and frame_id, and the payload packed from the
snapshot's numbers: REP-103 signs (:func:`rep103_pitch`), Vector3 packing (never a non-finite vector),
array layouts and marker styles, and the text of the events and of the status (comfort band, health zone).
The occupant's per-sample messages come as one emission each (:meth:`Emitter.occupant_sample`, the node's
one-sample path) or as numpy columns (:meth:`Emitter.occupant_blocks`, bursts and offline), from the same
field table.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from seated_occupant.live import topics as T
from seated_occupant.live.measured_emission import MeasuredEmitter
from seated_occupant.live.model_check_emission import MODEL_CHECK_TOPICS, emit_model_check
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.live.outputs import (
    AccelData,
    ArrayData,
    ColumnarOutput,
    Emission,
    EventKind,
    EventLevel,
    JointStateData,
    PipelineEvent,
    SampleBlock,
    Vector3Data,
)
from seated_occupant.live.posture import markers, posture_points
from seated_occupant.live.sensors import Sensor
from seated_occupant.live.snapshots import (
    ComfortSnapshot,
    LinearSth,
    OccupantRows,
    OccupantSample,
    PostureSnapshot,
    Snapshot,
    SpinalSnapshot,
    SthSnapshot,
)
from seated_occupant.occupant.integration import COLUMN, OUTPUT_COLUMNS
from seated_occupant.occupant.outputs import COORDINATE_NAMES

if TYPE_CHECKING:
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["JOINT_NAMES", "ColumnSink", "Emitter", "rep103_pitch"]

#: sensor_msgs/JointState ``name``: the model's generalised coordinates (position and velocity of each).
JOINT_NAMES = COORDINATE_NAMES
_JOINTS = len(JOINT_NAMES)
#: Per occupant segment, the stepper's columns of its AccelStamped: linear x, linear z, pitch (model sign).
_SEGMENTS = {topic: tuple(COLUMN[f"{segment}_{name}"] for name in ("fore_aft_accel", "vertical_accel", "angular_accel"))
             for topic, segment in ((T.HEAD_ACCEL, "head"), (T.TRUNK_ACCEL, "trunk"))}
_Pitch = TypeVar("_Pitch", float, np.ndarray)


def rep103_pitch(model_pitch: _Pitch) -> _Pitch:
    """REP-103 pitch (about +y, nose down) of the model's pitch, whose angles grow nose up."""
    return -model_pitch


class Emitter:
    """Snapshots to emissions for one pipeline (its sensor location and frame_id)."""

    def __init__(self, settings: LiveSettings) -> None:
        self.frame_id = settings.frame_id
        self.sensor = T.sensor_location_name(settings.sensor_location)
        #: every topic this pipeline may emit, in order of first emission
        self._measured = MeasuredEmitter(settings)  # the measured-motion stages' messages (extra sensors)
        self.topics = T.output_topics(settings.sensor_location) + self._measured.topics
        # ---- measured motion: the model check's topics (live.model_check_emission) ----
        if settings.model_driven and Sensor.HEAD in settings.extra_sensors:
            self.topics += MODEL_CHECK_TOPICS
        self._metric_topics = {location: tuple(T.comfort_topic(location, *m) for m in T.COMFORT_METRICS)
                               for location in (self.sensor, "head", "trunk")}
        self._exposure_topic = T.comfort_topic(self.sensor, *T.EXPOSURE_METRIC)
        self._spinal_topic = T.comfort_topic(self.sensor, *T.SPINAL_METRIC)
        self._ratio_topics = {location: T.comfort_topic(location, *T.RATIO_METRIC) for location in ("head", "trunk")}
        self._head, self._trunk = _SEGMENTS[T.HEAD_ACCEL], _SEGMENTS[T.TRUNK_ACCEL]

    # ---- the occupant, per sample -----------------------------------------------------------------------

    def occupant_sample(self, sample: OccupantSample, emissions: list[Emission]) -> None:
        """Append the sample's joint states, head and trunk acceleration (in that order)."""
        stamp, row, frame = sample.stamp_ns, sample.row, self.frame_id
        emissions.append(Emission(T.JOINT_STATES, stamp, frame, JointStateData(
            JOINT_NAMES, np.array(row[0:_JOINTS]), np.array(row[_JOINTS:2 * _JOINTS]))))
        for topic, (x, z, pitch) in ((T.HEAD_ACCEL, self._head), (T.TRUNK_ACCEL, self._trunk)):
            emissions.append(Emission(topic, stamp, frame, AccelData((row[x], 0.0, row[z]),
                                                                     (0.0, rep103_pitch(row[pitch]), 0.0))))

    def occupant_blocks(self, rows: OccupantRows) -> tuple[SampleBlock, ...]:
        """The same messages of a chunk's published rows as columns, one block per topic."""
        table, stamps, frame = rows.table, rows.stamps_ns, self.frame_id
        joints = {f"position.{k}": table[:, k] for k in range(_JOINTS)}
        joints.update({f"velocity.{k}": table[:, _JOINTS + k] for k in range(_JOINTS)})
        blocks = [SampleBlock(T.JOINT_STATES, frame, stamps, joints, JOINT_NAMES)]
        for topic, (x, z, pitch) in ((T.HEAD_ACCEL, self._head), (T.TRUNK_ACCEL, self._trunk)):
            columns = {"accel.linear.x": table[:, x], "accel.linear.z": table[:, z],
                       "accel.angular.y": rep103_pitch(table[:, pitch])}
            blocks.append(SampleBlock(topic, frame, stamps, columns))
        return tuple(blocks)

    def layout_samples(self, model: OccupantModel | None) -> list[Emission]:
        """One emission of every fixed-layout kind this pipeline emits (numbers zero): the node builds its
        wire layouts from them before the first sample."""
        zero = (0.0, 0.0, 0.0)
        samples = [Emission(self._exposure_topic, 0, self.frame_id, Vector3Data(*zero))]
        if model is not None:
            self.occupant_sample(OccupantSample(0, [0.0] * len(OUTPUT_COLUMNS)), samples)
            q = np.zeros(_JOINTS)
            samples.append(Emission(T.MARKERS, 0, self.frame_id, markers(posture_points(0, q, 0.0, model.packed))))
        return samples

    # ---- the scheduled snapshots ------------------------------------------------------------------------

    def emit(self, snapshot: Snapshot, emissions: list[Emission], events: list[PipelineEvent]) -> None:
        """Append a scheduled snapshot's messages to ``emissions`` and its events to ``events``."""
        frame = self.frame_id
        if isinstance(snapshot, ComfortSnapshot):
            self._comfort(snapshot, emissions)
            if snapshot.bands_changed:
                comfort, health = self.band_texts(snapshot)
                events.append(PipelineEvent(EventLevel.INFO, f"comfort {comfort}; health {health}",
                                            snapshot.stamp_ns, EventKind.BANDS))
        elif isinstance(snapshot, SpinalSnapshot):
            d = snapshot.dose
            _vector(emissions, self._spinal_topic, snapshot.stamp_ns, frame,
                    (d.dose, d.daily_dose, d.compressive_stress_mpa))
        elif isinstance(snapshot, SthSnapshot):
            if snapshot.peak is not None:
                _vector(emissions, T.STH_PEAK, snapshot.stamp_ns, frame, snapshot.peak)
            emissions.append(Emission(T.STH_CURVE, snapshot.stamp_ns, frame, ArrayData(
                ("frequency_hz", "gain", "phase_rad", "coherence"), "bin", snapshot.curve)))
        elif isinstance(snapshot, LinearSth):
            emissions.append(Emission(T.STH_LINEAR, snapshot.stamp_ns, frame, ArrayData(
                ("frequency_hz", "gain", "phase_rad"), "bin", snapshot.curve)))
        elif isinstance(snapshot, PostureSnapshot):
            emissions.append(Emission(T.MARKERS, snapshot.stamp_ns, frame, markers(snapshot)))
        # ---- measured motion: the model check (live.model_check_emission) ----
        elif isinstance(snapshot, ModelCheckSnapshot):
            emit_model_check(snapshot, frame, emissions, events)
        elif self._measured.emit(snapshot, emissions, events):
            pass  # the measured-motion stages (live.measured_emission)
        else:
            raise TypeError(f"emission: {type(snapshot).__name__} is not a scheduled snapshot")

    def _comfort(self, snapshot: ComfortSnapshot, emissions: list[Emission]) -> None:
        stamp, frame = snapshot.stamp_ns, self.frame_id
        for location, m in snapshot.metrics.items():
            vectors = (m.rms, m.running_rms, m.mtvv, m.vdv, m.crest_factor, m.msdv)
            for topic, vector in zip(self._metric_topics[location], vectors, strict=True):
                _vector(emissions, topic, stamp, frame, vector)
        e = snapshot.exposure
        _vector(emissions, self._exposure_topic, stamp, frame, (e.total_value, e.a8_so_far, e.a8_daily))
        for location, ratio in snapshot.floor_ratios.items():
            _vector(emissions, self._ratio_topics[location], stamp, frame, ratio)

    @staticmethod
    def band_texts(snapshot: ComfortSnapshot) -> tuple[str, str]:
        """The comfort band and the health zones as text (diagnostics' ``comfort`` and ``health``)."""
        e, bands = snapshot.exposure, snapshot.bands
        where = "floor values" if snapshot.sensor == "floor" else "seat values"
        comfort = f"a_v {e.total_value:.3g} m/s^2 ({where}): " + " / ".join(r.label for r in bands.reactions)
        health = (f"A(8) {e.a8_daily:.3g} m/s^2 at {e.daily_exposure_h:g} h ({where}): {bands.exposure_zone.value}; "
                  f"ISO 2631-1 Annex B {bands.caution_zone.value}")
        return comfort, health


def _vector(emissions: list[Emission], topic: T.TopicSpec, stamp: int, frame: str,
            values: tuple[float, float, float]) -> None:
    x, y, z = values
    if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):  # never publish a non-finite value
        emissions.append(Emission(topic, stamp, frame, Vector3Data(x, y, z)))


class ColumnSink:
    """Collects a chunk's output: the occupant's published rows, and the other emissions in publish order."""

    def __init__(self, emitter: Emitter) -> None:
        self._emitter = emitter
        self.stamps: list[np.ndarray] = []
        self.tables: list[np.ndarray] = []
        self.rows = 0
        self.emissions: list[Emission] = []
        self.emission_rows: list[int] = []
        self.snapshots: list[Snapshot] = []

    def add_rows(self, stamps: np.ndarray, table: np.ndarray) -> None:
        """Published occupant rows: stamps (k,) int64, output table (k, columns)."""
        self.stamps.append(stamps)
        self.tables.append(table)
        self.rows += stamps.shape[0]

    def add_emissions(self, emissions: list[Emission]) -> None:
        """Messages that follow the rows added so far."""
        self.emissions.extend(emissions)
        self.emission_rows.extend([self.rows] * len(emissions))

    def output(self, events: list[PipelineEvent]) -> ColumnarOutput:
        """The chunk's :class:`ColumnarOutput`; its occupant rows are the first snapshot."""
        blocks: tuple[SampleBlock, ...] = ()
        snapshots = tuple(self.snapshots)
        if self.rows:
            rows = OccupantRows(np.concatenate(self.stamps), np.concatenate(self.tables))
            blocks = self._emitter.occupant_blocks(rows)
            snapshots = (rows, *snapshots)
        return ColumnarOutput(blocks, tuple(self.emissions), tuple(self.emission_rows), tuple(events), snapshots)
