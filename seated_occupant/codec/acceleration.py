"""The acceleration message types and their one input decoder: raw CDR to header stamps and 3-axis acceleration.

API::

    from seated_occupant.codec.acceleration import ACCELERATION_FIELDS, AccelerationDecoder

    decoder = AccelerationDecoder("sensor_msgs/msg/Imu")
    decoder(raw)                          # (stamp ns, x, y, z) of one message, or None (decoder.error says why)
    keys = decoder.group_keys(heads, sizes)              # many messages: one layout per key (-1: none)
    stamps, values = decoder.decode_rows(key, rows)      # (n,) int64 ns and (n, 3) float64 m/s^2
    both = AccelerationDecoder("sensor_msgs/msg/Imu", angular=True)  # also the angular vector (ANGULAR_FIELDS):
    both.with_angular(raw)                # (stamp ns, x, y, z, wx, wy, wz); decode_rows gives (n, 6) values

- :data:`ACCELERATION_FIELDS`, the one table of the message types read as acceleration and the Vector3
  field holding it: ``sensor_msgs/msg/Imu`` (``linear_acceleration``), ``geometry_msgs/msg/AccelStamped``
  (``accel.linear``), ``geometry_msgs/msg/AccelWithCovarianceStamped`` (``accel.accel.linear``).
- Little-endian XCDR1 (what rclpy and rosbag2 write) is read from the fixed layout of the type
  (:func:`.cdr.fixed_layout`), which depends on the frame_id's length only: one message at a time with
  :mod:`struct` (the live node, a few hundred ns), or many with numpy, grouped by (size, frame_id length)
  (the bag reader). Bytes in another encoding, or that do not hold the type, are the caller's to handle: the
  node hands them to rclpy's deserializer (:meth:`AccelerationDecoder.other_encoding`), the bag reader to
  rosbags'. This module knows nothing of files, bags or ROS.
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.codec import cdr
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["ACCELERATION_FIELDS", "ANGULAR_FIELDS", "MAX_FRAME_ID", "AccelerationDecoder", "AngularSample", "Sample"]

ACCELERATION_FIELDS: Mapping[str, str] = {
    "sensor_msgs/msg/Imu": "linear_acceleration",
    "geometry_msgs/msg/AccelStamped": "accel.linear",
    "geometry_msgs/msg/AccelWithCovarianceStamped": "accel.accel.linear",
}
"""Message types read as 3-axis acceleration, and the Vector3 field holding it."""

ANGULAR_FIELDS: Mapping[str, str] = {
    "sensor_msgs/msg/Imu": "angular_velocity",
    "geometry_msgs/msg/AccelStamped": "accel.angular",
    "geometry_msgs/msg/AccelWithCovarianceStamped": "accel.accel.angular",
}
"""The angular Vector3 of each type of :data:`ACCELERATION_FIELDS`: the IMU's angular velocity (rad/s), the
accel messages' angular acceleration (rad/s^2)."""

MAX_FRAME_ID = 65535
"""Longest frame_id given a fixed layout in :meth:`AccelerationDecoder.group_keys` (longer ones: one by one)."""

Sample = tuple[int, float, float, float]
"""One decoded message: header stamp (int ns), acceleration x, y, z (m/s^2, as recorded)."""
AngularSample = tuple[int, float, float, float, float, float, float]
"""One decoded message with ``angular=True``: stamp, acceleration x, y, z, then the angular vector x, y, z."""

_XYZ = struct.Struct("<3d")
# Module names for the one-message path (a few hundred ns: every lookup counts).
_LE, _HEADER, _STAMP_AT, _FRAME_ID_AT = cdr.CDR_LE_KIND, cdr.HEADER_START, cdr.STAMP_AT, cdr.FRAME_ID_AT
_FRAME_ID_PAYLOAD_AT = cdr.FRAME_ID_AT - cdr.PAYLOAD_AT  # 12: where the frame_id starts, counted in the payload


def _align8(offset: int) -> int:
    return (offset + 7) & ~7


class AccelerationDecoder:
    """Stamps and linear acceleration of serialized messages of one type of :data:`ACCELERATION_FIELDS`.

    ``store`` is a rosbags type store (:func:`.cdr.typestore` when None). Calling the decoder reads one
    message; :meth:`group_keys` and :meth:`decode_rows` read many. ``angular``: also the angular vector of
    :data:`ANGULAR_FIELDS` (:meth:`with_angular` for one message; three more columns of :meth:`decode_rows`
    after the acceleration, as recorded).
    """

    def __init__(self, msgtype: str, *, store: Any = None,  # Any: rosbags' type store is untyped
                 angular: bool = False) -> None:
        if msgtype not in ACCELERATION_FIELDS:
            raise ParameterError(f"message type {msgtype}: not read as acceleration (supported: "
                                 f"{', '.join(ACCELERATION_FIELDS)})")
        self.msgtype = msgtype
        self.vector = ACCELERATION_FIELDS[msgtype]
        self.store = cdr.typestore() if store is None else store
        self._layouts: dict[int, cdr.CdrLayout] = {}
        self.angular = angular
        self._axes = [f"{self.vector}.{axis}" for axis in "xyz"]
        turn = [f"{ANGULAR_FIELDS[msgtype]}.{axis}" for axis in "xyz"] if angular else []
        # One message at a time: the fields after the header start on the next multiple of 8 past the
        # frame_id (a float64 comes first in each of these types), the vector a fixed number of bytes
        # further, and the message ends a fixed number of bytes after the vector's start. Both numbers come
        # from the type's layout, checked at two frame_id lengths that end on different multiples of 8.
        short, longer = self.layout(0), self.layout(8)
        x = short.field(self._axes[0]).offset
        if (longer.field(self._axes[0]).offset != x + 8 or longer.size != short.size + 8
                or [short.field(a).offset for a in self._axes] != [x, x + 8, x + 16]):
            raise ParameterError(f"{msgtype}: its fields after the header do not start on a float64")
        self._turn_from_x = 0  # bytes from the acceleration's x to the angular vector's x (fixed by the type)
        if turn:
            w = short.field(turn[0]).offset
            if (longer.field(turn[0]).offset != w + 8
                    or [short.field(a).offset for a in turn] != [w, w + 8, w + 16]):
                raise ParameterError(f"{msgtype}: its angular vector does not follow the header's padding")
            self._turn_from_x = w - x
        self._axes += turn
        skip = x - cdr.PAYLOAD_AT - _align8(_FRAME_ID_PAYLOAD_AT + 1)
        self._vector_at = cdr.PAYLOAD_AT + skip  # + the payload offset where the header ends, rounded up to 8
        self._fixed_after = short.size - x  # the vector and the fixed fields after it
        self.error = ""  # why the last undecodable message was

    def layout(self, frame_length: int) -> cdr.CdrLayout:
        """The fixed layout of the type with a frame_id of ``frame_length`` bytes (without its NUL)."""
        layout = self._layouts.get(frame_length)
        if layout is None:
            layout = self._layouts[frame_length] = cdr.fixed_layout(
                self.msgtype, {"header.frame_id": "x" * frame_length}, store=self.store)
        return layout

    def __call__(self, raw: bytes) -> Sample | None:
        """The sample in ``raw`` (one serialized message), or None if it holds none (``error`` says why).

        Bytes in another encoding than little-endian XCDR1 go to :meth:`other_encoding`.
        """
        if raw[:2] != _LE:
            return self.other_encoding(raw)
        if len(raw) < _FRAME_ID_AT:
            self.error = f"{len(raw)} bytes hold no header"
            return None
        sec, nanosec, length = _HEADER.unpack_from(raw, _STAMP_AT)
        # Payload offsets count from after the encapsulation; doubles sit on multiples of 8. The frame_id's
        # length counts its terminating NUL. (rclpy would read a length of 0, or one that does not end on
        # the NUL, and return the doubles from the wrong offset.)
        start = ((_FRAME_ID_PAYLOAD_AT + length + 7) & ~7) + self._vector_at
        if start + self._fixed_after > len(raw):
            self.error = (f"header.frame_id length {length} leaves less than the message's fixed fields in its "
                          f"{len(raw)} bytes")
            return None
        if length == 0 or raw[_FRAME_ID_AT - 1 + length] != 0:
            self.error = f"header.frame_id length {length} does not end on the string's NUL"
            return None
        x, y, z = _XYZ.unpack_from(raw, start)
        return sec * 1_000_000_000 + nanosec, x, y, z

    def with_angular(self, raw: bytes) -> AngularSample | None:
        """The sample in ``raw`` and its angular vector (a decoder made with ``angular``), or None as
        :meth:`__call__` (bytes in another encoding: :meth:`other_encoding`, whose sample has no angular
        vector, so None and ``error`` says so)."""
        if not self.angular:
            raise ParameterError(f"{self.msgtype}: decoder made without angular=True")
        sample = self(raw)
        if sample is None:
            return None
        if raw[:2] != _LE:
            self.error = "the angular vector is read from little-endian CDR only"
            return None
        length = _HEADER.unpack_from(raw, _STAMP_AT)[2]
        start = ((_FRAME_ID_PAYLOAD_AT + length + 7) & ~7) + self._vector_at + self._turn_from_x
        return (*sample, *_XYZ.unpack_from(raw, start))

    def other_encoding(self, raw: bytes) -> Sample | None:
        """A message in another encoding than little-endian XCDR1 (or none): undecodable here; a subclass
        with a general deserializer reads it (the node's, through rclpy)."""
        self.error = f"encapsulation {bytes(raw[:2]).hex(' ')} is not little-endian CDR"
        return None

    def group_keys(self, heads: np.ndarray, sizes: np.ndarray) -> np.ndarray:
        """int64 key of each message's fixed layout, -1 for a message without one (another encoding, a
        frame_id length it cannot hold or one beyond :data:`MAX_FRAME_ID`): decode each such one by one.

        ``heads`` is ``(n, FRAME_ID_AT)`` uint8, the first bytes of each message (zeros where it is
        shorter), ``sizes`` the (n,) message sizes.
        """
        ok = sizes >= cdr.FRAME_ID_AT
        little = ok & (heads[:, 0] == cdr.CDR_LE_KIND[0]) & (heads[:, 1] == cdr.CDR_LE_KIND[1])
        lengths = np.ascontiguousarray(heads[:, cdr.FRAME_ID_LENGTH_AT : cdr.FRAME_ID_AT])
        frame = lengths.view("<u4")[:, 0].astype(np.int64) - 1
        fits = little & (frame >= 0) & (frame <= np.minimum(sizes - cdr.FRAME_ID_AT - 1, MAX_FRAME_ID))
        return np.where(fits, sizes * (MAX_FRAME_ID + 1) + frame, -1)

    def group_key(self, data: bytes) -> int:
        """:meth:`group_keys` of one message."""
        if len(data) < cdr.FRAME_ID_AT or data[:2] != cdr.CDR_LE_KIND:
            return -1
        frame = int.from_bytes(data[cdr.FRAME_ID_LENGTH_AT : cdr.FRAME_ID_AT], "little") - 1
        if not 0 <= frame <= min(len(data) - cdr.FRAME_ID_AT - 1, MAX_FRAME_ID):
            return -1
        return len(data) * (MAX_FRAME_ID + 1) + frame

    def decode_rows(self, key: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(stamps int64 ns, values (n, 3) float64, (n, 6) with ``angular``) of ``(n, size)`` uint8 messages of
        one ``key`` (not -1), or None when the type's layout for that frame_id is not ``size`` bytes (decode them
        one by one)."""
        size, frame_length = divmod(key, MAX_FRAME_ID + 1)
        layout = self.layout(frame_length)
        if layout.size != size:
            return None
        columns = cdr.decode(layout, rows, self._axes)
        return cdr.stamps_ns(layout, rows), np.column_stack([columns[a] for a in self._axes])
