"""The node's hot path on the wire: CDR bytes of the per-sample and metric messages, and the input's fields.

rclpy turns a Python message into a C struct field by field before DDS serialises it, and builds a
Python message field by field from each one received; at 2 kHz with every output on, that was most of
the node's time. Messages whose layout is fixed once the frame_id (and joint names) are known
(sensor_msgs/JointState of five joints, geometry_msgs/AccelStamped, geometry_msgs/Vector3Stamped) are
published as serialized bytes instead (``Publisher.publish(bytes)``): a template of the message with
zero numbers (serialised by rosbags, which writes the exact length), with the stamp and the numbers
packed in at offsets found by serialising probe values through rclpy itself. The input
(sensor_msgs/Imu or geometry_msgs/AccelStamped) is taken raw and only its stamp and linear acceleration
are read. Both follow the encoding rclpy's own serializer uses (XCDR1, little endian, primitives aligned
to their size after the 4-byte encapsulation header); ``test/ros/test_wire.py`` checks that rclpy and
rosbags read back the messages rclpy would have sent. An input in another encoding (big endian, XCDR2)
is deserialised by rclpy instead, so any conforming publisher is read right.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import AccelStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from seated_occupant.live.outputs import AccelData, Emission, JointStateData, MarkerArrayData, SampleBlock, Vector3Data
from seated_occupant.live.topics import TopicSpec
from seated_occupant.ros.messages import to_message

__all__ = ["InputDecoder", "InputWait", "WireEncoder"]

_CDR_LE = b"\x00\x01"  # encapsulation kind CDR_LE (the options bytes that follow carry padding only)
_STAMP = struct.Struct("<iI")
_LENGTH = struct.Struct("<I")
_XYZ = struct.Struct("<3d")
#: Bytes of sensor_msgs/Imu between the 8-aligned start of orientation and linear_acceleration:
#: orientation (4 doubles), its covariance (9), angular_velocity (3), its covariance (9).
_IMU_TO_LINEAR = 8 * (4 + 9 + 3 + 9)


class InputDecoder:
    """Stamp (int ns) and linear acceleration (x, y, z) of a serialized Imu or AccelStamped message."""

    def __init__(self, msg_type: Any) -> None:
        if msg_type is Imu:
            self._skip = _IMU_TO_LINEAR
        elif msg_type is AccelStamped:
            self._skip = 0
        else:
            raise TypeError(f"input decoder: no layout for {msg_type!r} (sensor_msgs/Imu or "
                            "geometry_msgs/AccelStamped)")
        self._type = msg_type

    def __call__(self, raw: bytes) -> tuple[int, float, float, float]:
        """The sample in ``raw`` (the bytes a raw subscription takes)."""
        if raw[:2] != _CDR_LE or len(raw) < 16:
            return self._slow(raw)
        sec, nanosec = _STAMP.unpack_from(raw, 4)
        (length,) = _LENGTH.unpack_from(raw, 12)
        # Payload offsets count from after the 4-byte encapsulation; doubles sit on multiples of 8.
        start = ((12 + length + 7) & ~7) + self._skip
        if 4 + start + 24 > len(raw):
            return self._slow(raw)
        x, y, z = _XYZ.unpack_from(raw, 4 + start)
        return sec * 1_000_000_000 + nanosec, x, y, z

    def _slow(self, raw: bytes) -> tuple[int, float, float, float]:
        msg = deserialize_message(raw, self._type)
        a = msg.linear_acceleration if self._type is Imu else msg.accel.linear
        stamp = msg.header.stamp
        return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec), a.x, a.y, a.z


class InputWait:
    """Waits up to a timeout for a message on one subscription, without an executor round.

    The node's input callback uses it to stay with a steady stream for a few milliseconds: rclpy's
    executor rebuilds its wait set from every entity of the node each round (100-300 us of CPU here),
    this one holds the subscription alone. It uses rclpy's own wait set binding (the one its executors
    use); where that is not available it reports "nothing arrived", and the executor takes over as before.
    """

    def __init__(self, subscription: Any, context: Any) -> None:
        self._subscription, self._context = subscription, context
        self._wait_set: Any = None
        try:
            from rclpy.impl.implementation_singleton import rclpy_implementation

            with context.handle:
                self._wait_set = rclpy_implementation.WaitSet(1, 0, 0, 0, 0, 0, context.handle)
        except (ImportError, AttributeError, TypeError, RuntimeError):
            self._wait_set = None

    def wait(self, timeout_s: float) -> bool:
        """Whether a message is ready within ``timeout_s`` (False at once when the context is shutting down)."""
        wait_set = self._wait_set
        if wait_set is None or not self._context.ok():
            return False
        try:
            with self._subscription.handle, self._context.handle:
                wait_set.clear_entities()
                wait_set.add_subscription(self._subscription.handle)
                wait_set.wait(int(timeout_s * 1e9))
                return bool(wait_set.get_ready_entities("subscription"))
        except Exception:  # noqa: BLE001 (a destroyed handle or shut-down context: the executor decides)
            return False


class _Layout(NamedTuple):
    """A serialized template, where its stamp is, and the runs of contiguous float64 leaves."""

    template: bytes
    stamp_offsets: tuple[int, ...]  # every header stamp (a MarkerArray has one per marker)
    runs: tuple[tuple[int, struct.Struct, int, int], ...]  # (offset, packer, first, end) over ``fields``
    fields: tuple[str, ...]  # the numeric leaves in packing order (dotted paths, as SampleBlock columns)

    def pack(self, stamp_ns: int, values: Sequence[float]) -> bytes:
        """The template with ``stamp_ns`` and ``values`` (in ``fields`` order) packed in."""
        buffer = bytearray(self.template)
        stamp = divmod(stamp_ns, 1_000_000_000)
        for offset in self.stamp_offsets:
            _STAMP.pack_into(buffer, offset, *stamp)
        for offset, packer, first, end in self.runs:
            packer.pack_into(buffer, offset, *values[first:end])
        return bytes(buffer)


_PROBES = (b"\x11", b"\x22")  # byte patterns of two probe values (no zero byte)


def _probe_offset(msg: Any, set_leaf: Any, size: int = 8) -> int:
    """Offset of the leaf that ``set_leaf(msg, value)`` sets (``value`` a float64 of ``size`` equal bytes,
    or truthy for an integer): the aligned position that holds each of two probe values when set. One
    probe is not enough: rclpy leaves alignment padding uninitialised, so padding may still hold the
    previous serialisation's bytes."""
    images = []
    for byte in _PROBES:
        set_leaf(msg, struct.unpack("<d", byte * 8)[0] if size == 8 else int.from_bytes(byte * size, "little"))
        images.append(serialize_message(msg))
    set_leaf(msg, 0.0 if size == 8 else 0)
    first, second = images
    a, b = _PROBES[0] * size, _PROBES[1] * size
    for offset in range(4, len(first) - size + 1, size):  # aligned to the size, after the encapsulation
        if first[offset:offset + size] == a and second[offset:offset + size] == b:
            return offset
    raise TypeError(f"{type(msg).__name__}: cannot place a numeric field in the serialized message")


def _set_attr(path: str) -> Any:
    *owners, leaf = path.split(".")

    def set_leaf(msg: Any, value: float) -> None:
        for name in owners:
            msg = getattr(msg, name)
        setattr(msg, leaf, value)
    return set_leaf


def _set_item(field: str, index: int) -> Any:
    def set_leaf(msg: Any, value: float) -> None:
        values = list(getattr(msg, field))
        values[index] = value
        setattr(msg, field, values)
    return set_leaf


def _set_stamp(header: Any) -> Any:
    def set_leaf(msg: Any, value: float) -> None:
        header(msg).stamp.sec = int(value)
    return set_leaf


def _layout(msg: Any, exact: bytes, leaves: Sequence[tuple[str, Any]],
            headers: Sequence[Any] = (lambda m: m.header,)) -> _Layout:
    """Offsets probed through rclpy's serializer on ``msg``; the template is ``exact``, the same message
    (numbers zero) serialised by rosbags: rclpy's buffer can end in alignment bytes past the message (4 for
    JointState, whose last field is an empty float64 sequence), which a strict reader such as rosbags
    refuses, and leaves padding uninitialised, while rosbags writes the exact length with zero padding."""
    template = serialize_message(msg)
    if template[:2] != _CDR_LE:
        raise TypeError(f"{type(msg).__name__}: rclpy serialises with encapsulation {template[:4].hex()}, "
                        "not CDR little endian; the raw publish path does not apply")
    slots = [(_probe_offset(msg, setter), path) for path, setter in leaves]
    if [path for _, path in sorted(slots)] != [path for _, path in slots]:
        raise TypeError(f"{type(msg).__name__}: numeric fields are not serialised in declaration order")
    stamp_offsets = tuple(_probe_offset(msg, _set_stamp(header), 4) for header in headers)
    if len(exact) > len(template) or any(offset + 8 > len(exact) for offset, _ in slots) or exact[:4] != template[:4]:
        raise TypeError(f"{type(msg).__name__}: rosbags and rclpy disagree on the serialized layout")
    runs: list[list[int]] = []  # [offset, first, end]; pad bytes are never written (the template keeps them)
    for index, (offset, _) in enumerate(slots):
        if runs and runs[-1][0] + 8 * (index - runs[-1][1]) == offset:
            runs[-1][2] = index + 1
        else:
            runs.append([offset, index, index + 1])
    return _Layout(exact, stamp_offsets, tuple((offset, struct.Struct(f"<{end - first}d"), first, end)
                                                 for offset, first, end in runs), tuple(path for _, path in slots))


def _set_point(marker: int, point: int, axis: str) -> Any:
    def set_leaf(msg: Any, value: float) -> None:
        setattr(msg.markers[marker].points[point], axis, value)
    return set_leaf


def _marker_header(marker: int) -> Any:
    return lambda msg: msg.markers[marker].header


_ACCEL_FIELDS = tuple(f"accel.{kind}.{axis}" for kind in ("linear", "angular") for axis in "xyz")
_VECTOR_FIELDS = ("vector.x", "vector.y", "vector.z")


class WireEncoder:
    """Serialized bytes of the fixed-layout emissions (JointState, AccelStamped, Vector3Stamped, and the
    MarkerArray of the posture, whose structure stays fixed)."""

    def __init__(self) -> None:
        from seated_occupant.io.emission_cdr import EmissionEncoder

        self._layouts: dict[tuple[Any, ...], _Layout] = {}
        self._exact = EmissionEncoder().serialize  # rosbags: exact length, zero padding

    def _joint_layout(self, topic: TopicSpec, frame_id: str, names: tuple[str, ...]) -> _Layout:
        key = ("joint", frame_id, names)
        layout = self._layouts.get(key)
        if layout is None:
            zeros = np.zeros(len(names))
            msg = JointState(name=list(names), position=zeros.tolist(), velocity=zeros.tolist())
            msg.header.frame_id = frame_id
            leaves = [(f"{field}.{k}", _set_item(field, k)) for field in ("position", "velocity")
                      for k in range(len(names))]
            exact = self._exact(Emission(topic, 0, frame_id, JointStateData(names, zeros, zeros)))
            layout = self._layouts[key] = _layout(msg, exact, leaves)
        return layout

    def _fixed_layout(self, topic: TopicSpec, kind: str, frame_id: str) -> _Layout:
        key = (kind, frame_id)
        layout = self._layouts.get(key)
        if layout is None:
            msg = AccelStamped() if kind == "accel" else Vector3Stamped()
            msg.header.frame_id = frame_id
            fields = _ACCEL_FIELDS if kind == "accel" else _VECTOR_FIELDS
            zero = (0.0, 0.0, 0.0)
            payload = AccelData(zero, zero) if kind == "accel" else Vector3Data(*zero)
            exact = self._exact(Emission(topic, 0, frame_id, payload))
            layout = self._layouts[key] = _layout(msg, exact, [(path, _set_attr(path)) for path in fields])
        return layout

    def _marker_layout(self, emission: Emission, data: MarkerArrayData) -> _Layout:
        """A MarkerArray of a fixed structure (markers, point counts, scales, colours, frame_id): the
        posture markers of one occupant keep theirs, only the stamps and the point coordinates change."""
        key = ("markers", emission.frame_id, tuple(
            (m.namespace, m.id, m.type, m.points.shape, tuple(m.scale), tuple(m.color)) for m in data.markers))
        layout = self._layouts.get(key)
        if layout is None:
            zeroed = MarkerArrayData(tuple(m._replace(points=np.zeros(m.points.shape)) for m in data.markers))
            zero_emission = emission._replace(stamp_ns=0, payload=zeroed)
            msg = to_message(zero_emission)
            leaves = [(f"m{i}.p{k}.{axis}", _set_point(i, k, axis)) for i, m in enumerate(data.markers)
                      for k in range(m.points.shape[0]) for axis in "xyz"]
            headers = [_marker_header(i) for i in range(len(data.markers))]
            layout = self._layouts[key] = _layout(msg, self._exact(zero_emission), leaves, headers)
        return layout

    def prepare(self, emissions: Sequence[Emission]) -> None:
        """Build the layouts of these emissions' kinds now (a few ms each), not at their first publish."""
        for emission in emissions:
            self.emission(emission)

    def emission(self, emission: Emission) -> bytes | None:
        """The serialized message of ``emission``, or None for a payload without a fixed layout."""
        data = emission.payload
        if isinstance(data, MarkerArrayData):
            if not all(m.points.ndim == 2 and m.points.shape[1] == 3 for m in data.markers):
                return None
            layout = self._marker_layout(emission, data)
            return layout.pack(emission.stamp_ns, np.concatenate(
                [m.points.reshape(-1) for m in data.markers]).astype(np.float64, copy=False).tolist())
        if isinstance(data, JointStateData):
            layout = self._joint_layout(emission.topic, emission.frame_id, data.name)
            values: tuple[float, ...] = (*data.position.tolist(), *data.velocity.tolist())
        elif isinstance(data, AccelData):
            layout = self._fixed_layout(emission.topic, "accel", emission.frame_id)
            values = (*data.linear, *data.angular)
        elif isinstance(data, Vector3Data):
            layout = self._fixed_layout(emission.topic, "vector", emission.frame_id)
            values = data
        else:
            return None
        return layout.pack(emission.stamp_ns, values)

    def block(self, block: SampleBlock) -> list[bytes]:
        """The serialized messages of a per-sample block, one per row (the fields not given are zero)."""
        if block.joint_names:
            layout = self._joint_layout(block.topic, block.frame_id, block.joint_names)
        else:
            layout = self._fixed_layout(block.topic, "accel", block.frame_id)
        n = block.stamps_ns.shape[0]
        zero = [0.0] * n
        columns = [block.columns[path].tolist() if path in block.columns else zero for path in layout.fields]
        pack = layout.pack
        return [pack(stamp, values) for stamp, *values in zip(block.stamps_ns.tolist(), *columns, strict=True)]
