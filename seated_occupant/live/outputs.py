"""Plain data of every message the live pipeline emits (no ROS types; ``ros/messages.py`` converts).

Each :class:`Emission` carries its :class:`~seated_occupant.live.topics.TopicSpec`, the stamp in integer
nanoseconds (an input stamp), the frame_id and one payload below, whose fields map one to one onto the
fields of the ROS message named by ``topic.ros_type``. A converter to another message library (rosbags)
needs only these fields.
"""

from __future__ import annotations

from enum import Enum, IntEnum
from typing import TYPE_CHECKING, NamedTuple, TypeVar, Union

import numpy as np

if TYPE_CHECKING:
    from seated_occupant.live.snapshots import Snapshot
    from seated_occupant.live.topics import TopicSpec

_S = TypeVar("_S", bound="Snapshot")

__all__ = [
    "MARKER_LINE_LIST",
    "MARKER_SPHERE_LIST",
    "AccelData",
    "ArrayData",
    "ColumnarOutput",
    "Emission",
    "EventKind",
    "EventLevel",
    "JointStateData",
    "MarkerArrayData",
    "MarkerData",
    "PipelineEvent",
    "PipelineOutput",
    "SampleBlock",
    "Vector3Data",
]


class JointStateData(NamedTuple):
    """sensor_msgs/JointState: ``name`` (5,), ``position`` (5,) m / rad, ``velocity`` (5,) m/s / rad/s."""

    name: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray


class AccelData(NamedTuple):
    """geometry_msgs/AccelStamped ``accel``: linear (x, y, z) m/s^2 and angular (x, y, z) rad/s^2."""

    linear: tuple[float, float, float]
    angular: tuple[float, float, float]


class Vector3Data(NamedTuple):
    """geometry_msgs/Vector3Stamped ``vector``; units per topic."""

    x: float
    y: float
    z: float


class ArrayData(NamedTuple):
    """std_msgs/Float64MultiArray: ``data`` (rows, columns) row-major, ``row_labels`` name the rows.

    Layout: ``dim[0]`` label ``",".join(row_labels)``, size rows, stride rows * columns; ``dim[1]`` label
    ``column_label``, size columns, stride columns; data_offset 0.
    """

    row_labels: tuple[str, ...]
    column_label: str
    data: np.ndarray


MARKER_LINE_LIST = 5  # visualization_msgs/Marker type constants
MARKER_SPHERE_LIST = 7


class MarkerData(NamedTuple):
    """visualization_msgs/Marker (action ADD, identity pose, lifetime 0, not frame-locked)."""

    namespace: str
    id: int
    type: int  # MARKER_LINE_LIST or MARKER_SPHERE_LIST
    points: np.ndarray  # (k, 3) m
    scale: tuple[float, float, float]
    color: tuple[float, float, float, float]  # r, g, b, a in [0, 1]


class MarkerArrayData(NamedTuple):
    """visualization_msgs/MarkerArray; every marker carries the emission's stamp and frame_id."""

    markers: tuple[MarkerData, ...]


Payload = Union[JointStateData, AccelData, Vector3Data, ArrayData, MarkerArrayData]  # noqa: UP007 (py3.10 alias)


class Emission(NamedTuple):
    """One message to publish: topic, header stamp (ns since the epoch of the input stamps), frame_id, payload."""

    topic: TopicSpec
    stamp_ns: int
    frame_id: str
    payload: Payload


class EventLevel(IntEnum):
    """Severity of a pipeline event (log level)."""

    INFO = 20
    WARN = 30
    ERROR = 40


class EventKind(str, Enum):
    """What an event is about; a log throttle counts repeats per kind (``live.log_throttle``)."""

    GRID_RATE = "grid rate"
    NO_METRICS = "no metrics"
    ZERO_STAMP = "zero stamp"
    STAMP_OUTLIER = "stamp outlier"
    GAP_RESTART = "gap restart"
    BACKWARD_RESTART = "backward restart"
    DIVERGENCE = "divergence"
    BANDS = "comfort and health bands"
    RESET = "reset"
    UNDECODABLE = "undecodable input"
    SENSOR_SILENT = "sensor silent"
    SENSOR_BACK = "sensor back"


class PipelineEvent(NamedTuple):
    """Something to log: a gap reset, a divergence, a comfort band or health zone change, ..."""

    level: EventLevel
    text: str
    stamp_ns: int
    kind: EventKind


class PipelineOutput(NamedTuple):
    """What one ``push`` produced: messages in publish order, events to log, and the stages' snapshots that
    the messages were made of (:mod:`seated_occupant.live.snapshots`), in the order they were taken."""

    emissions: tuple[Emission, ...]
    events: tuple[PipelineEvent, ...]
    snapshots: tuple[Snapshot, ...] = ()

    def of(self, kind: type[_S]) -> list[_S]:
        """The snapshots of one kind (e.g. ``ComfortSnapshot``), in order."""
        return [s for s in self.snapshots if isinstance(s, kind)]


class SampleBlock(NamedTuple):
    """The messages of one per-sample topic over a chunk, as columns: what n emissions of it hold.

    ``columns`` maps the dotted field paths of the message (``accel.linear.z``, ``position.3``) to (n,)
    float64 arrays; the fields not given are zero. ``joint_names`` is JointState's ``name`` (else empty).
    """

    topic: TopicSpec
    frame_id: str
    stamps_ns: np.ndarray  # (n,) int64
    columns: dict[str, np.ndarray]
    joint_names: tuple[str, ...] = ()

    def emissions(self) -> list[Emission]:
        """The block as one :class:`Emission` per message (what ``push`` gives sample by sample)."""
        stamps = self.stamps_ns.tolist()
        c = self.columns
        if self.joint_names:
            k = len(self.joint_names)
            position = np.column_stack([c[f"position.{i}"] for i in range(k)])
            velocity = np.column_stack([c[f"velocity.{i}"] for i in range(k)])
            return [Emission(self.topic, s, self.frame_id, JointStateData(self.joint_names, p, v))
                    for s, p, v in zip(stamps, position, velocity, strict=True)]
        zero = np.zeros(len(stamps))
        lx, ly, lz, ax, ay, az = (c.get(f"accel.{p}", zero).tolist() for p in (
            "linear.x", "linear.y", "linear.z", "angular.x", "angular.y", "angular.z"))
        return [Emission(self.topic, s, self.frame_id, AccelData((a, b, d), (e, f, g)))
                for s, a, b, d, e, f, g in zip(stamps, lx, ly, lz, ax, ay, az, strict=True)]


class ColumnarOutput(NamedTuple):
    """What ``push_columns`` produced: the per-sample topics as :class:`SampleBlock` s (all stamped alike, one
    row per published sample), the rarer messages as emissions, events, and the stages' snapshots (the
    occupant's published rows first, as one ``OccupantRows``, then the scheduled ones in order).

    ``emission_rows[i]`` is how many block rows precede ``emissions[i]`` in publish order: the node's order
    is, per sample, the block rows (in block order), then the sample's other messages.
    """

    blocks: tuple[SampleBlock, ...]
    emissions: tuple[Emission, ...]
    emission_rows: tuple[int, ...]
    events: tuple[PipelineEvent, ...]
    snapshots: tuple[Snapshot, ...] = ()

    def of(self, kind: type[_S]) -> list[_S]:
        """The snapshots of one kind (e.g. ``ComfortSnapshot``), in order."""
        return [s for s in self.snapshots if isinstance(s, kind)]

    def expand(self) -> PipelineOutput:
        """The same messages as one emission each, in publish order."""
        per_topic = [b.emissions() for b in self.blocks]
        ordered: list[Emission] = []
        rare = 0
        for row, messages in enumerate(zip(*per_topic, strict=True)):
            while rare < len(self.emissions) and self.emission_rows[rare] <= row:
                ordered.append(self.emissions[rare])
                rare += 1
            ordered.extend(messages)
        ordered.extend(self.emissions[rare:])
        return PipelineOutput(tuple(ordered), self.events, self.snapshots)
