"""The node's hot path on the wire: CDR bytes of the per-sample and metric messages, and the input's fields.

rclpy turns a Python message into a C struct field by field before DDS serialises it, and builds a
Python message field by field from each one received; at 2 kHz with every output on, that was most of
the node's time. Messages whose layout is fixed once the frame_id (and joint names) are known
(sensor_msgs/JointState of five joints, geometry_msgs/AccelStamped, geometry_msgs/Vector3Stamped) are
published as serialized bytes instead (``Publisher.publish(bytes)``): a template serialised by rclpy
itself, with the stamp and the numbers packed in at offsets found by serialising probe values. The input
(sensor_msgs/Imu or geometry_msgs/AccelStamped) is taken raw and only its stamp and linear acceleration
are read. Both follow the encoding rclpy's own serializer uses (XCDR1, little endian, primitives aligned
to their size after the 4-byte encapsulation header); ``test/ros/test_wire.py`` checks them byte for
byte against ``rclpy.serialization``. An input in another encoding (big endian, XCDR2) is deserialised by
rclpy instead, so any conforming publisher is read right.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any, NamedTuple

from geometry_msgs.msg import AccelStamped, Vector3Stamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from seated_occupant.live.outputs import AccelData, Emission, JointStateData, SampleBlock, Vector3Data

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
    stamp_offset: int
    runs: tuple[tuple[int, struct.Struct, int, int], ...]  # (offset, packer, first, end) over ``fields``
    fields: tuple[str, ...]  # the numeric leaves in packing order (dotted paths, as SampleBlock columns)

    def pack(self, stamp_ns: int, values: Sequence[float]) -> bytes:
        """The template with ``stamp_ns`` and ``values`` (in ``fields`` order) packed in."""
        buffer = bytearray(self.template)
        _STAMP.pack_into(buffer, self.stamp_offset, *divmod(stamp_ns, 1_000_000_000))
        for offset, packer, first, end in self.runs:
            packer.pack_into(buffer, offset, *values[first:end])
        return bytes(buffer)


def _probe_offset(msg: Any, template: bytes, set_leaf: Any) -> int:
    """Offset of the leaf that ``set_leaf(msg, value)`` sets: the first byte a probe value changes."""
    probe = struct.unpack("<d", b"\x11" * 8)[0]  # no zero byte: every byte of the leaf changes
    set_leaf(msg, probe)
    changed = serialize_message(msg)
    set_leaf(msg, 0.0)
    return next(i for i, (a, b) in enumerate(zip(template, changed, strict=True)) if a != b)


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


def _layout(msg: Any, leaves: Sequence[tuple[str, Any]]) -> _Layout:
    template = serialize_message(msg)
    if template[:2] != _CDR_LE:
        raise TypeError(f"{type(msg).__name__}: rclpy serialises with encapsulation {template[:4].hex()}, "
                        "not CDR little endian; the raw publish path does not apply")
    slots = [(_probe_offset(msg, template, setter), path) for path, setter in leaves]
    if [path for _, path in sorted(slots)] != [path for _, path in slots]:
        raise TypeError(f"{type(msg).__name__}: numeric fields are not serialised in declaration order")
    stamp_offset = _probe_offset(msg, template, lambda m, v: setattr(m.header.stamp, "sec", 0x11111111 if v else 0))
    runs: list[list[int]] = []  # [offset, first, end]; pad bytes are never written (the template keeps them)
    for index, (offset, _) in enumerate(slots):
        if runs and runs[-1][0] + 8 * (index - runs[-1][1]) == offset:
            runs[-1][2] = index + 1
        else:
            runs.append([offset, index, index + 1])
    return _Layout(template, stamp_offset, tuple((offset, struct.Struct(f"<{end - first}d"), first, end)
                                                 for offset, first, end in runs), tuple(path for _, path in slots))


_ACCEL_FIELDS = tuple(f"accel.{kind}.{axis}" for kind in ("linear", "angular") for axis in "xyz")
_VECTOR_FIELDS = ("vector.x", "vector.y", "vector.z")


class WireEncoder:
    """Serialized bytes of the fixed-layout emissions (JointState, AccelStamped, Vector3Stamped)."""

    def __init__(self) -> None:
        self._layouts: dict[tuple[Any, ...], _Layout] = {}

    def _joint_layout(self, frame_id: str, names: tuple[str, ...]) -> _Layout:
        key = ("joint", frame_id, names)
        layout = self._layouts.get(key)
        if layout is None:
            msg = JointState(name=list(names), position=[0.0] * len(names), velocity=[0.0] * len(names))
            msg.header.frame_id = frame_id
            leaves = [(f"{field}.{k}", _set_item(field, k)) for field in ("position", "velocity")
                      for k in range(len(names))]
            layout = self._layouts[key] = _layout(msg, leaves)
        return layout

    def _fixed_layout(self, kind: str, frame_id: str) -> _Layout:
        key = (kind, frame_id)
        layout = self._layouts.get(key)
        if layout is None:
            msg = AccelStamped() if kind == "accel" else Vector3Stamped()
            msg.header.frame_id = frame_id
            fields = _ACCEL_FIELDS if kind == "accel" else _VECTOR_FIELDS
            layout = self._layouts[key] = _layout(msg, [(path, _set_attr(path)) for path in fields])
        return layout

    def emission(self, emission: Emission) -> bytes | None:
        """The serialized message of ``emission``, or None for a payload without a fixed layout."""
        data = emission.payload
        if isinstance(data, JointStateData):
            layout = self._joint_layout(emission.frame_id, data.name)
            values: tuple[float, ...] = (*data.position.tolist(), *data.velocity.tolist())
        elif isinstance(data, AccelData):
            layout = self._fixed_layout("accel", emission.frame_id)
            values = (*data.linear, *data.angular)
        elif isinstance(data, Vector3Data):
            layout = self._fixed_layout("vector", emission.frame_id)
            values = data
        else:
            return None
        return layout.pack(emission.stamp_ns, values)

    def block(self, block: SampleBlock) -> list[bytes]:
        """The serialized messages of a per-sample block, one per row (the fields not given are zero)."""
        if block.joint_names:
            layout = self._joint_layout(block.frame_id, block.joint_names)
        else:
            layout = self._fixed_layout("accel", block.frame_id)
        n = block.stamps_ns.shape[0]
        zero = [0.0] * n
        columns = [block.columns[path].tolist() if path in block.columns else zero for path in layout.fields]
        pack = layout.pack
        return [pack(stamp, values) for stamp, *values in zip(block.stamps_ns.tolist(), *columns, strict=True)]
