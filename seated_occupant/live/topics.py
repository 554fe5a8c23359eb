"""The output topics of the live pipeline, without ROS: name, message type, QoS, units, frame and rate.

The node creates one publisher per :class:`TopicSpec` of :func:`output_topics`; the offline bag processor
writes the same names and types. Names are relative (remaps and namespaces apply), except /diagnostics.
Every comfort topic is ``comfort/<location>/<metric>`` with ``location`` ``floor`` (sensor on the seat
floor) or ``seat`` (sensor on the seat surface), ``head`` and ``trunk`` (the model's prediction).
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "COMFORT_METRICS",
    "DIAGNOSTICS",
    "HEAD_ACCEL",
    "JOINT_STATES",
    "MARKERS",
    "QOS",
    "SPINAL_METRIC",
    "STH_CURVE",
    "STH_LINEAR",
    "STH_PEAK",
    "TRUNK_ACCEL",
    "QosKind",
    "QosPolicy",
    "TopicSpec",
    "comfort_topic",
    "markdown_table",
    "output_topics",
]


class QosKind(str, Enum):
    """The kind of a topic, which decides its QoS (:data:`QOS`)."""

    #: reliable, volatile, depth 1000 (1 s at 1 kHz, so a slow subscriber does not lose samples).
    RELIABLE = "reliable"
    #: reliable, transient-local, depth 1: published once; late subscribers still get it.
    LATCHED = "transient_local"
    #: reliable, volatile, depth 10 (rclpy's default).
    DEFAULT = "default"
    #: the input: sensor data (best effort, volatile) with a queue of 100 instead of rclpy's 5, since at
    #: 1 kHz 5 samples are 5 ms of slack, less than a Python process can be sure of on a busy machine.
    SENSOR_DATA = "sensor_data"


class QosPolicy(NamedTuple):
    """A keep-last QoS profile, in rosbag2's words for the policies."""

    reliability: str  # "reliable" or "best_effort"
    durability: str  # "volatile" or "transient_local"
    depth: int


#: The QoS of each kind of topic: what the node's publishers (and its input subscription) offer, and what the
#: offline processor's output bag records as their offered QoS.
QOS: Mapping[QosKind, QosPolicy] = {
    QosKind.RELIABLE: QosPolicy("reliable", "volatile", 1000),
    QosKind.LATCHED: QosPolicy("reliable", "transient_local", 1),
    QosKind.DEFAULT: QosPolicy("reliable", "volatile", 10),
    QosKind.SENSOR_DATA: QosPolicy("best_effort", "volatile", 100),
}


class TopicSpec(NamedTuple):
    """One output topic."""

    name: str  # relative unless it starts with '/'
    ros_type: str  # e.g. "geometry_msgs/msg/Vector3Stamped"
    qos: QosKind
    units: str
    frame: str  # "output frame_id" or "" (no header frame)
    rate: str
    content: str


_FRAME = "frame_id"
_SAMPLE_RATE = "every input sample / publish_every_n_samples"

JOINT_STATES = TopicSpec(
    "occupant/joint_states", "sensor_msgs/msg/JointState", QosKind.RELIABLE, "m, rad; m/s, rad/s", _FRAME,
    _SAMPLE_RATE, "position and velocity of hip_fore_aft, hip_vertical (m, hip joint in the inertial frame), "
    "lower_body_angle, trunk_angle, head_angle (rad from the horizontal); published first")
HEAD_ACCEL = TopicSpec(
    "occupant/head/accel", "geometry_msgs/msg/AccelStamped", QosKind.RELIABLE, "m/s^2, rad/s^2", _FRAME, _SAMPLE_RATE,
    "head centre-of-mass kinematic acceleration: linear.x fore-aft, linear.z vertical, angular.y pitch "
    "(REP-103, + nose down); linear.y, angular.x, angular.z 0 (planar model)")
TRUNK_ACCEL = TopicSpec(
    "occupant/trunk/accel", "geometry_msgs/msg/AccelStamped", QosKind.RELIABLE, "m/s^2, rad/s^2", _FRAME,
    _SAMPLE_RATE, "trunk centre-of-mass kinematic acceleration, as the head's")
STH_PEAK = TopicSpec(
    "occupant/sth/peak", "geometry_msgs/msg/Vector3Stamped", QosKind.RELIABLE, "Hz, 1, 1", _FRAME,
    "every sth_update_s of stamp time", "live STH: x peak frequency, y peak gain (largest |H1| over the "
    "coherent bins of the band), z mean coherence over the band; not published without a coherent bin")
STH_CURVE = TopicSpec(
    "occupant/sth/curve", "std_msgs/msg/Float64MultiArray", QosKind.RELIABLE, "Hz, 1, rad, 1", "",
    "every sth_update_s of stamp time", "live H1 estimate over the sliding window, bins 0..sth_band_high_hz: "
    "rows frequency_hz, gain, phase_rad, coherence (layout dim[0] labels them, dim[1] 'bin')")
STH_LINEAR = TopicSpec(
    "occupant/sth/linear", "std_msgs/msg/Float64MultiArray", QosKind.LATCHED, "Hz, 1, rad", "",
    "once (with the first sample), transient-local", "the linear model's STH of the same occupant on the "
    "live bins: rows frequency_hz, gain, phase_rad")
MARKERS = TopicSpec(
    "occupant/markers", "visualization_msgs/msg/MarkerArray", QosKind.RELIABLE, "m", _FRAME,
    "every marker_period_s of stamp time", "segments (hip-knee, hip-neck, neck-head top), joints and the "
    "seat-pan and backrest springs of the current posture, in the seat-floor frame")
DIAGNOSTICS = TopicSpec(
    "/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", QosKind.DEFAULT, "", "", "1 Hz wall clock",
    "input rate, received / used / dropped and why, gaps, resets, integration status, processing time "
    "per sample, comfort band and health zones, the ISO 2631-5 dose (spinal_dose); OK / WARN / ERROR with reasons")

#: (metric, units, content) of every ``comfort/<location>/<metric>`` Vector3Stamped (x, y, z per axis).
COMFORT_METRICS: tuple[tuple[str, str, str], ...] = (
    ("rms", "m/s^2", "weighted r.m.s. a_w over the covered time"),
    ("running_rms", "m/s^2", "latest running r.m.s. (tau 1 s, running_rms_method)"),
    ("mtvv", "m/s^2", "maximum transient vibration value so far"),
    ("vdv", "m/s^1.75", "vibration dose value so far"),
    ("crest_factor", "1", "peak / a_w"),
    ("msdv", "m/s^1.5", "motion sickness dose value (Wf; ISO 2631-1 uses z)"),
)
#: Extra comfort topics of the occupant locations and of the sensor location.
RATIO_METRIC = ("floor_ratio", "1", "a_w of the axis over the floor's vertical a_w (both Wk): the body's "
                "vertical-to-x/z vibration transmission")
EXPOSURE_METRIC = ("exposure", "m/s^2", "x total value a_v, y A(8) so far (exposure = covered time), "
                   "z A(8) projected to daily_exposure_h")
#: The ISO 2631-5 dose of the sensor location's vertical axis (the spinal-dose stage, live.spinal_stage).
SPINAL_METRIC = ("spinal_dose", "m/s^2, m/s^2, MPa", "ISO 2631-5 spinal dose of the vertical axis (recursive "
                 "Formula 1, peaks as the signal streams): x D_z so far, y D_zd projected to daily_exposure_h, "
                 "z S_d (Annex C, the spinal_* occupant); at the seat surface as the standard defines it, or "
                 "labelled floor (outside its definition); not published below a 160 Hz grid rate")


def comfort_topic(location: str, metric: str, units: str, content: str) -> TopicSpec:
    """The Vector3Stamped topic ``comfort/<location>/<metric>``."""
    if location in ("head", "trunk"):
        weights = "x fore-aft Wk, y 0 (planar model), z vertical Wk (occupant convention)"
    else:
        weights = "x Wd, y Wd, z Wk"
    if metric == "msdv":
        weights = "Wf on every axis"
    if metric in ("exposure", "floor_ratio", "spinal_dose"):
        weights = ""
    text = f"{content}" + (f"; {weights}" if weights else "")
    return TopicSpec(f"comfort/{location}/{metric}", "geometry_msgs/msg/Vector3Stamped", QosKind.RELIABLE, units,
                     _FRAME, "every metrics_period_s of stamp time", text)


def sensor_location_name(sensor_location: str) -> str:
    """The comfort location label of the sensor: ``floor`` (seat_floor) or ``seat`` (seat_surface)."""
    return "floor" if sensor_location == "seat_floor" else "seat"


def output_topics(sensor_location: str = "seat_floor") -> tuple[TopicSpec, ...]:
    """Every topic a pipeline with this ``sensor_location`` publishes, in order of first emission."""
    sensor = sensor_location_name(sensor_location)
    topics: list[TopicSpec] = []
    model = sensor_location == "seat_floor"
    if model:
        topics += [JOINT_STATES, HEAD_ACCEL, TRUNK_ACCEL, STH_LINEAR]
    topics += [comfort_topic(sensor, *m) for m in COMFORT_METRICS]
    topics.append(comfort_topic(sensor, *EXPOSURE_METRIC))
    topics.append(comfort_topic(sensor, *SPINAL_METRIC))
    if model:
        for location in ("head", "trunk"):
            topics += [comfort_topic(location, *m) for m in COMFORT_METRICS]
            topics.append(comfort_topic(location, *RATIO_METRIC))
        topics += [STH_PEAK, STH_CURVE, MARKERS]
    topics.append(DIAGNOSTICS)
    return tuple(topics)


def markdown_table(specs: tuple[TopicSpec, ...] | None = None) -> str:
    """docs/ros_interface.md's topic table of ``specs`` (default: both sensor locations' topics)."""
    rows = ["| topic | type | units | frame | rate | content |", "| --- | --- | --- | --- | --- | --- |"]
    seen: set[str] = set()
    for topic in specs if specs is not None else output_topics("seat_floor") + output_topics("seat_surface"):
        if topic.name in seen:
            continue
        seen.add(topic.name)
        frame = "`frame_id` parameter" if topic.frame else "none"
        rows.append(f"| `{topic.name}` | {topic.ros_type} | {topic.units} | {frame} | {topic.rate}"
                    f"{', transient-local' if topic.qos is QosKind.LATCHED and 'transient' not in topic.rate else ''}"
                    f" | {topic.content} |")
    return "\n".join(rows)
