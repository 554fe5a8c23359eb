"""Conversions between the live pipeline's plain data and rclpy messages, and the publishers' QoS.

One function per payload type (``seated_occupant.live.outputs``); :func:`to_message` dispatches. Field for
field, these are what a rosbags converter writes too.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, Point, Vector3Stamped
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Float64MultiArray, Header, MultiArrayDimension
from visualization_msgs.msg import Marker, MarkerArray

from seated_occupant.live.outputs import (
    AccelData,
    ArrayData,
    Emission,
    JointStateData,
    MarkerArrayData,
    Vector3Data,
)
from seated_occupant.live.topics import QOS, QosKind

if TYPE_CHECKING:
    from seated_occupant.live.diagnostics import DiagnosticData

__all__ = ["Converter", "diagnostic_array", "message_class", "qos_profile", "stamp_ns", "time_msg", "to_message"]


def time_msg(ns: int) -> Time:
    """builtin_interfaces/Time of integer nanoseconds."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_ns(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def message_class(ros_type: str) -> Any:  # Any: rclpy and ROS message objects are untyped
    """The rclpy message class of ``"pkg/msg/Name"``."""
    package, _, name = ros_type.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


_RELIABILITY = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {"volatile": DurabilityPolicy.VOLATILE, "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}


def qos_profile(kind: QosKind) -> QoSProfile:
    """The keep-last QoS of a topic kind (:data:`~seated_occupant.live.topics.QOS`)."""
    policy = QOS[kind]
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=policy.depth,
                      reliability=_RELIABILITY[policy.reliability], durability=_DURABILITY[policy.durability])


def _header(emission: Emission) -> Header:
    return Header(stamp=time_msg(emission.stamp_ns), frame_id=emission.frame_id)


def _joint_state(emission: Emission, data: JointStateData) -> JointState:
    return JointState(header=_header(emission), name=list(data.name), position=data.position.tolist(),
                      velocity=data.velocity.tolist())


def _accel(emission: Emission, data: AccelData) -> AccelStamped:
    msg = AccelStamped(header=_header(emission))
    msg.accel.linear.x, msg.accel.linear.y, msg.accel.linear.z = data.linear
    msg.accel.angular.x, msg.accel.angular.y, msg.accel.angular.z = data.angular
    return msg


def _vector(emission: Emission, data: Vector3Data) -> Vector3Stamped:
    msg = Vector3Stamped(header=_header(emission))
    msg.vector.x, msg.vector.y, msg.vector.z = data.x, data.y, data.z
    return msg


def _array(data: ArrayData) -> Float64MultiArray:
    rows, columns = data.data.shape
    msg = Float64MultiArray(data=data.data.ravel().tolist())
    msg.layout.dim = [MultiArrayDimension(label=",".join(data.row_labels), size=rows, stride=rows * columns),
                      MultiArrayDimension(label=data.column_label, size=columns, stride=columns)]
    msg.layout.data_offset = 0
    return msg


def _markers(emission: Emission, data: MarkerArrayData) -> MarkerArray:
    out = MarkerArray()
    for m in data.markers:
        marker = Marker(header=_header(emission), ns=m.namespace, id=m.id, type=m.type, action=Marker.ADD)
        marker.pose.orientation.w = 1.0
        marker.scale.x, marker.scale.y, marker.scale.z = m.scale
        marker.color = ColorRGBA(r=m.color[0], g=m.color[1], b=m.color[2], a=m.color[3])
        marker.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in m.points]
        out.markers.append(marker)
    return out


class Converter:
    """:func:`to_message` with one reused message per per-sample topic (joint states, accelerations).

    ``publish`` serialises at once, so refilling the same message object for the next sample is safe and
    saves about half of the conversion cost (message construction checks every field in rclpy).
    """

    def __init__(self) -> None:
        self._joint: dict[str, JointState] = {}
        self._accel: dict[str, AccelStamped] = {}

    def __call__(self, emission: Emission) -> Any:  # Any: rclpy and ROS message objects are untyped
        """The message of ``emission`` (a reused object for the per-sample topics)."""
        data = emission.payload
        name = emission.topic.name
        if isinstance(data, JointStateData):
            msg = self._joint.get(name)
            if msg is None:
                msg = self._joint[name] = JointState(name=list(data.name))
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(emission.stamp_ns, 1_000_000_000)
            msg.header.frame_id = emission.frame_id
            msg.position = data.position.tolist()
            msg.velocity = data.velocity.tolist()
            return msg
        if isinstance(data, AccelData):
            accel = self._accel.get(name)
            if accel is None:
                accel = self._accel[name] = AccelStamped()
            accel.header.stamp.sec, accel.header.stamp.nanosec = divmod(emission.stamp_ns, 1_000_000_000)
            accel.header.frame_id = emission.frame_id
            linear, angular = accel.accel.linear, accel.accel.angular
            linear.x, linear.y, linear.z = data.linear
            angular.x, angular.y, angular.z = data.angular
            return accel
        return to_message(emission)


def to_message(emission: Emission) -> Any:  # Any: rclpy and ROS message objects are untyped
    """The rclpy message of an emission (its type is ``emission.topic.ros_type``)."""
    data = emission.payload
    if isinstance(data, JointStateData):
        return _joint_state(emission, data)
    if isinstance(data, AccelData):
        return _accel(emission, data)
    if isinstance(data, Vector3Data):
        return _vector(emission, data)
    if isinstance(data, ArrayData):
        return _array(data)
    if isinstance(data, MarkerArrayData):
        return _markers(emission, data)
    raise TypeError(f"emission on {emission.topic.name}: no conversion for {type(data).__name__}")


def diagnostic_array(data: DiagnosticData, stamp: Time, *more: DiagnosticData) -> DiagnosticArray:
    """diagnostic_msgs/DiagnosticArray with one status, and ``more`` after it (the extra sensors')."""
    statuses = [DiagnosticStatus(level=bytes([d.level]), name=d.name, message=d.message, hardware_id=d.hardware_id,
                                 values=[KeyValue(key=k, value=v) for k, v in d.values]) for d in (data, *more)]
    return DiagnosticArray(header=Header(stamp=stamp), status=statuses)
