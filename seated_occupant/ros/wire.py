"""The node's hot path on the wire: CDR bytes of the per-sample and metric messages, and the input's fields.

rclpy turns a Python message into a C struct field by field before DDS serialises it, and builds a
Python message field by field from each one received; at 2 kHz with every output on, that was most of
the node's time. Messages whose layout is fixed once the frame_id (and joint names) are known
(sensor_msgs/JointState of five joints, geometry_msgs/AccelStamped, geometry_msgs/Vector3Stamped) are
published as serialized bytes instead (``Publisher.publish(bytes)``), packed from the layouts of the
offline processor's encoder (:mod:`seated_occupant.io.emission_cdr`: a template of the message with zero
numbers and the offsets of the stamp and the numbers), so live and offline give the same bytes by
construction. The input (sensor_msgs/Imu or geometry_msgs/AccelStamped) is taken raw and only its stamp
and linear acceleration are read. Both follow the encoding rclpy's own serializer uses (XCDR1, little
endian, primitives aligned to their size after the 4-byte encapsulation header); ``test/ros/test_wire.py``
checks that rclpy and rosbags read back the messages rclpy would have sent. An input in another encoding
(big endian, XCDR2) is deserialised by rclpy instead, so any conforming publisher is read right. Anyone on
the DDS domain can publish any bytes: a little-endian message that is short or whose frame_id length runs
past its end or does not end on the string's NUL, and a message in another encoding that rclpy cannot
deserialise, is *undecodable* (None, with the reason in ``InputDecoder.error``); the node drops and counts
it and carries on.
"""

from __future__ import annotations

import re
import struct
from typing import TYPE_CHECKING, Any

from geometry_msgs.msg import AccelStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from seated_occupant.live.outputs import Emission, SampleBlock

__all__ = ["InputDecoder", "WireEncoder"]

_CDR_LE = b"\x00\x01"  # encapsulation kind CDR_LE (the options bytes that follow carry padding only)
_STAMP = struct.Struct("<iI")
_LENGTH = struct.Struct("<I")
_XYZ = struct.Struct("<3d")
#: Bytes of sensor_msgs/Imu between the 8-aligned start of orientation and linear_acceleration:
#: orientation (4 doubles), its covariance (9), angular_velocity (3), its covariance (9); and after it:
#: linear_acceleration_covariance (9). geometry_msgs/AccelStamped: accel.linear first, accel.angular (3) after.
_IMU_TO_LINEAR, _IMU_AFTER_LINEAR = 8 * (4 + 9 + 3 + 9), 8 * 9
_ACCEL_AFTER_LINEAR = 8 * 3
_SOURCE_LOCATION = re.compile(r",? at /\S+:\d+")  # rcutils' ", at /path/file.c:123" error suffixes


class InputDecoder:
    """Stamp (int ns) and linear acceleration (x, y, z) of a serialized Imu or AccelStamped message, or None
    for bytes that are not one (``error`` then says why)."""

    def __init__(self, msg_type: Any) -> None:  # Any: rclpy and ROS message objects are untyped
        if msg_type is Imu:
            self._skip, self._tail = _IMU_TO_LINEAR, _IMU_AFTER_LINEAR
        elif msg_type is AccelStamped:
            self._skip, self._tail = 0, _ACCEL_AFTER_LINEAR
        else:
            raise TypeError(f"input decoder: no layout for {msg_type!r} (sensor_msgs/Imu or "
                            "geometry_msgs/AccelStamped)")
        self._type = msg_type
        self.error = ""  # why the last undecodable message was

    def __call__(self, raw: bytes) -> tuple[int, float, float, float] | None:
        """The sample in ``raw`` (the bytes a raw subscription takes), or None if it holds none."""
        if raw[:2] != _CDR_LE:
            return self._slow(raw)
        if len(raw) < 16:
            self.error = f"{len(raw)} bytes hold no header"
            return None
        sec, nanosec = _STAMP.unpack_from(raw, 4)
        (length,) = _LENGTH.unpack_from(raw, 12)
        # Payload offsets count from after the 4-byte encapsulation; doubles sit on multiples of 8. The
        # frame_id's length counts its terminating NUL. (rclpy would read a length of 0, or one that does
        # not end on the NUL, and return the doubles from the wrong offset.)
        start = ((12 + length + 7) & ~7) + self._skip
        if 4 + start + 24 + self._tail > len(raw):
            self.error = (f"header.frame_id length {length} leaves less than the message's fixed fields in its "
                          f"{len(raw)} bytes")
            return None
        if length == 0 or raw[15 + length] != 0:
            self.error = f"header.frame_id length {length} does not end on the string's NUL"
            return None
        x, y, z = _XYZ.unpack_from(raw, 4 + start)
        return sec * 1_000_000_000 + nanosec, x, y, z

    def _slow(self, raw: bytes) -> tuple[int, float, float, float] | None:
        """Another encoding than little-endian XCDR1 (or none): rclpy's deserializer reads it or says why not."""
        try:
            msg = deserialize_message(raw, self._type)
        except Exception as error:  # noqa: BLE001 (rclpy raises RMWError, ValueError, MemoryError... for bad bytes)
            self.error = f"{type(error).__name__}: {_SOURCE_LOCATION.sub('', ' '.join(str(error).split()))}"
            return None
        a = msg.linear_acceleration if self._type is Imu else msg.accel.linear
        stamp = msg.header.stamp
        return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec), a.x, a.y, a.z


class WireEncoder:
    """Serialized bytes of the fixed-layout emissions (JointState, AccelStamped, Vector3Stamped, and the
    MarkerArray of the posture, whose structure stays fixed): the offline encoder's layouts and packer
    (:meth:`~seated_occupant.io.emission_cdr.EmissionEncoder.pack_one`), so that the node publishes the
    bytes ``process`` writes to its bag."""

    def __init__(self) -> None:
        from seated_occupant.io.emission_cdr import EmissionEncoder

        encoder = EmissionEncoder()
        # Bound methods, not wrappers: the node calls these per message.
        #: The serialized message of an emission, or None for a payload without a fixed layout.
        self.emission: Callable[[Emission], bytes | None] = encoder.pack_one
        #: The serialized messages of a per-sample block, one per row (the fields not given are zero).
        self.block: Callable[[SampleBlock], list[bytes]] = encoder.pack_block

    def prepare(self, emissions: Sequence[Emission]) -> None:
        """Build the layouts of these emissions' kinds now (a few ms each), not at their first publish."""
        for emission in emissions:
            self.emission(emission)
