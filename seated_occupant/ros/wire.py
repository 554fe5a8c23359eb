"""The node's hot path on the wire: CDR bytes of the per-sample and metric messages, and the input's fields.

rclpy turns a Python message into a C struct field by field before DDS serialises it, and builds a
Python message field by field from each one received; at 2 kHz with every output on, that was most of
the node's time. Messages whose layout is fixed once the frame_id (and joint names) are known
(sensor_msgs/JointState of five joints, geometry_msgs/AccelStamped, geometry_msgs/Vector3Stamped) are
published as serialized bytes instead (``Publisher.publish(bytes)``), packed from the layouts of the
offline processor's encoder (:mod:`seated_occupant.live.emission_cdr`: a template of the message with zero
numbers and the offsets of the stamp and the numbers), so live and offline give the same bytes by
construction. The input (sensor_msgs/Imu or geometry_msgs/AccelStamped) is taken raw and only its stamp
and linear acceleration are read, by the codec's decoder that also reads bags
(:mod:`seated_occupant.codec.acceleration`). Both follow the encoding rclpy's own serializer uses (XCDR1, little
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
from typing import TYPE_CHECKING, Any

from geometry_msgs.msg import AccelStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu

from seated_occupant.codec import cdr
from seated_occupant.codec.acceleration import AccelerationDecoder, AngularSample, Sample

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from seated_occupant.live.outputs import Emission, SampleBlock

__all__ = ["InputDecoder", "WireEncoder"]

_SOURCE_LOCATION = re.compile(r",? at /\S+:\d+")  # rcutils' ", at /path/file.c:123" error suffixes
_INPUT_TYPES = {Imu: "sensor_msgs/msg/Imu", AccelStamped: "geometry_msgs/msg/AccelStamped"}


class InputDecoder(AccelerationDecoder):
    """Stamp (int ns) and linear acceleration (x, y, z) of a serialized Imu or AccelStamped message, or None
    for bytes that are not one (``error`` then says why): the codec's decoder
    (:class:`~seated_occupant.codec.acceleration.AccelerationDecoder`, the one the bag reader uses), with
    rclpy's deserializer for other encodings."""

    def __init__(self, msg_type: Any, *, angular: bool = False) -> None:  # Any: rclpy message classes are untyped
        msgtype = _INPUT_TYPES.get(msg_type)
        if msgtype is None:
            raise TypeError(f"input decoder: no layout for {msg_type!r} (sensor_msgs/Imu or "
                            "geometry_msgs/AccelStamped)")
        super().__init__(msgtype, angular=angular)
        self._type = msg_type
        self._message: Any = None  # the last message rclpy deserialised (another encoding)

    def with_angular(self, raw: bytes) -> AngularSample | None:
        """:meth:`__call__` and the angular vector (an Imu's angular velocity, an AccelStamped's angular
        acceleration); another encoding through rclpy's deserializer too."""
        if raw[:2] == cdr.CDR_LE_KIND:
            return super().with_angular(raw)
        sample = self.other_encoding(raw)
        if sample is None:
            return None
        w = self._message.angular_velocity if self._type is Imu else self._message.accel.angular
        return (*sample, w.x, w.y, w.z)

    def other_encoding(self, raw: bytes) -> Sample | None:
        """Another encoding than little-endian XCDR1 (or none): rclpy's deserializer reads it or says why not."""
        try:
            msg = deserialize_message(raw, self._type)
        except Exception as error:  # noqa: BLE001 (rclpy raises RMWError, ValueError, MemoryError... for bad bytes)
            self.error = f"{type(error).__name__}: {_SOURCE_LOCATION.sub('', ' '.join(str(error).split()))}"
            return None
        self._message = msg
        a = msg.linear_acceleration if self._type is Imu else msg.accel.linear
        stamp = msg.header.stamp
        return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec), a.x, a.y, a.z

    _slow = other_encoding  # its name before the codec layer (rclpy's reading of any message, for comparisons)


class WireEncoder:
    """Serialized bytes of the fixed-layout emissions (JointState, AccelStamped, Vector3Stamped, and the
    MarkerArray of the posture, whose structure stays fixed): the offline encoder's layouts and packer
    (:meth:`~seated_occupant.live.emission_cdr.EmissionEncoder.pack_one`), so that the node publishes the
    bytes ``process`` writes to its bag."""

    def __init__(self) -> None:
        from seated_occupant.live.emission_cdr import EmissionEncoder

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
