"""Seat-to-head transmissibility of a test subject from a rosbag2 recording (or a bare .mcap / .db3 file).

The bag holds two vertical accelerations: the seat floor (the rail or platform under the cushion, the
model's input) and the head. Messages may be any type the package reads as acceleration
(:class:`~seated_occupant.io.accel_reader.AccelerationReader`: ``sensor_msgs/msg/Imu``,
``geometry_msgs/msg/AccelStamped`` / ``AccelWithCovarianceStamped``) or ``geometry_msgs/msg/Vector3Stamped``
(``vector.z``, which a rig logger may use for an acceleration, but which is no acceleration type of the
package: its other uses, a displacement or a velocity, are read as what they are); times come from the
header stamps. Both signals are put on one uniform grid at the floor signal's median rate and
H1 = G_xy / G_xx is estimated by Welch averaging (:mod:`seated_occupant.comfort.transmissibility`); only
coherent bins are kept. A constant (gravity in an IMU's specific force) is removed per segment, so IMU
data needs no preparation.

A seat-pad accelerometer (on the cushion surface, under the buttocks) is refused: it measures the motion
above the cushion, whose compliance the model's seat springs k1, k2 represent, so an STH from it
would be fitted with the cushion counted twice. Such a topic or frame is recognised by its name.

Samples are taken in log-time order (a stable sort of each topic's log times), as the bag was recorded.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.errors import BagError, InputSignalError, RecordFormatError
from seated_occupant.io.targets import MIN_POINTS, TargetCurve

if TYPE_CHECKING:
    from pathlib import Path

    from seated_occupant.io.bag_reader import BagInfo, TopicInfo

__all__ = ["SEAT_PAD_PATTERN", "bag_transmissibility", "read_bag_acceleration"]

#: Topic or frame names of accelerometers on the cushion surface rather than the seat floor.
SEAT_PAD_PATTERN = re.compile(r"seat[_\-/]?pad|cushion|seat[_\-/]?surface|sit[_\-]?pad|buttock", re.IGNORECASE)
VECTOR_TYPE = "geometry_msgs/msg/Vector3Stamped"
"""The one type read here beyond the acceleration types of :mod:`seated_occupant.io.accel_reader`."""

Vertical = tuple[np.ndarray, np.ndarray, str]
"""One topic's vertical acceleration: header stamps (s), values (m/s^2) and the frame_id."""


def _seconds(stamps_ns: np.ndarray) -> np.ndarray:
    """Header stamps in s as ``sec + 1e-9 * nanosec`` (the rounding of a stamp read field by field)."""
    sec, nanosec = np.divmod(stamps_ns.astype(np.int64), 1_000_000_000)
    return sec.astype(float) + 1e-9 * nanosec.astype(float)


def _accelerations(bag: str | Path, topic: TopicInfo) -> Vertical:
    """``topic`` read through :class:`AccelerationReader` (vectorised, one MCAP chunk at a time); the frame is
    the first message's (decoded once, from the recorded bytes the reader gives)."""
    from seated_occupant.codec.cdr import typestore
    from seated_occupant.io.accel_reader import AccelerationReader

    reader = AccelerationReader(bag, topic.name)
    chunks = list(reader)
    if not chunks:
        return np.empty(0), np.empty(0), ""
    stamps_ns = np.concatenate([c.stamps_ns for c in chunks])
    vertical = np.concatenate([c.values[:, 2] for c in chunks])
    order = np.argsort(np.concatenate([c.log_times_ns for c in chunks]), kind="stable")
    first = next(iter(AccelerationReader(bag, topic.name, chunk_size=1, payloads=True)))
    assert first.payloads is not None  # asked for
    payload = first.payloads[0]
    message: Any = typestore().deserialize_cdr(payload if isinstance(payload, bytes) else payload.tobytes(),
                                               topic.msgtype)  # Any: rosbags' decoded messages are untyped
    return _seconds(stamps_ns[order]), vertical[order], str(message.header.frame_id)


def _vectors(bag: str | Path, info: BagInfo, topic: TopicInfo) -> Vertical:
    """A Vector3Stamped ``topic``: messages decoded one by one with the reference deserializer."""
    from seated_occupant.codec.cdr import typestore
    from seated_occupant.io.bag_messages import iter_messages_in_log_order

    store = typestore()
    stamps: list[float] = []
    values: list[float] = []
    frame = ""
    for raw in iter_messages_in_log_order(info.path, [topic.name], info=info):
        try:
            message: Any = store.deserialize_cdr(raw.data, raw.msgtype)  # Any: decoded messages are untyped
        except Exception as exc:  # noqa: BLE001 - rosbags raises several types for malformed bytes
            raise RecordFormatError(f"bag {str(bag)!r}: topic {raw.topic!r}: message at log time "
                                    f"{raw.log_time_ns} ns is not a valid {raw.msgtype} ({type(exc).__name__}: "
                                    f"{exc})") from None
        stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)
        values.append(float(message.vector.z))
        frame = frame or str(message.header.frame_id)
    return np.asarray(stamps, float), np.asarray(values, float), frame


def read_bag_acceleration(bag: str | Path, topics: tuple[str, ...]) -> dict[str, Vertical]:
    """Vertical acceleration of each topic: (stamps s, values m/s^2, frame_id), from header stamps.

    Any rosbag2 bag or bare .mcap / .db3 file, in log-time order; the result is keyed by the names as given.

    Raises:
        RecordFormatError: the bag cannot be opened or is damaged (the file is named), a topic is missing
            (the topics present are listed), or a topic has a message type without a vertical acceleration.
    """
    from seated_occupant.io.accel_reader import ACCELERATION_FIELDS
    from seated_occupant.io.bag_reader import open_bag

    where = f"bag {str(bag)!r}"
    try:
        info = open_bag(bag)
        chosen = dict(zip(topics, info.require(topics), strict=True))
    except BagError as exc:
        raise RecordFormatError(str(exc)) from None
    readable = [*ACCELERATION_FIELDS, VECTOR_TYPE]
    for topic, found in chosen.items():
        if found.msgtype not in readable:
            raise RecordFormatError(f"{where}: topic {topic!r} is {found.msgtype}; expected one of "
                                    f"{', '.join(sorted(readable))}")
    try:
        return {topic: _vectors(bag, info, found) if found.msgtype == VECTOR_TYPE else _accelerations(bag, found)
                for topic, found in chosen.items()}
    except BagError as exc:
        raise RecordFormatError(str(exc)) from None


def bag_transmissibility(bag: str | Path, *, floor_topic: str, head_topic: str, resolution_hz: float = 0.25,
                         band_hz: tuple[float, float] = (0.5, 20.0), coherence: float = 0.8) -> TargetCurve:
    """H1 of head over seat-floor vertical acceleration, on its coherent bins in ``band_hz``, as a target curve.

    Raises:
        InputSignalError: a seat-pad measurement (with the reason), too few coherent bins, or signals the
            estimator cannot use (too short, gaps, non-increasing stamps; the message says which).
        RecordFormatError: see :func:`read_bag_acceleration`.
    """
    from seated_occupant.comfort.resample import resample_uniform
    from seated_occupant.comfort.transmissibility import TransmissibilitySettings, estimate_transmissibility

    signals = read_bag_acceleration(bag, (floor_topic, head_topic))
    floor_stamps, floor_values, floor_frame = signals[floor_topic]
    for name in (floor_topic, floor_frame):
        if SEAT_PAD_PATTERN.search(name):
            raise InputSignalError(
                f"bag {str(bag)!r}: floor signal {floor_topic!r} (frame {floor_frame!r}) looks like a seat-pad "
                "accelerometer; the model's input is the seat floor under the cushion, and a seat-pad signal already "
                "contains the cushion the seat springs k1, k2 stand for. Record the seat rail or platform instead")
    head_stamps, head_values, _ = signals[head_topic]
    for topic, stamps in ((floor_topic, floor_stamps), (head_topic, head_stamps)):
        if stamps.size < 2:
            raise InputSignalError(f"bag {str(bag)!r}: topic {topic!r} has {stamps.size} messages; need a record")
    floor = resample_uniform(floor_stamps, floor_values)
    start = max(float(floor_stamps[0]), float(head_stamps[0]))
    head = resample_uniform(head_stamps, head_values, rate_hz=floor.rate_hz, start_s=float(floor.stamps_s[0]))
    begin, end = max(start, float(head.stamps_s[0])), min(float(floor.stamps_s[-1]), float(head.stamps_s[-1]))
    x = floor.values[(floor.stamps_s >= begin) & (floor.stamps_s <= end)]
    y = head.values[(head.stamps_s >= begin) & (head.stamps_s <= end)]
    n = min(x.size, y.size)
    settings = TransmissibilitySettings(resolution_hz=resolution_hz, band_hz=band_hz, coherence_threshold=coherence)
    estimate = estimate_transmissibility(x[:n], y[:n], floor.rate_hz, settings=settings)
    mask = estimate.coherent_mask()
    if int(np.sum(mask)) < MIN_POINTS:
        raise InputSignalError(f"bag {str(bag)!r}: only {int(np.sum(mask))} bins in {band_hz!r} Hz have coherence "
                               f"above {coherence:g}; need {MIN_POINTS} (longer or broadband excitation)")
    h1 = estimate.h1[mask]
    return TargetCurve(frequencies_hz=estimate.frequencies_hz[mask], magnitude=np.abs(h1), phase_rad=np.angle(h1),
                       source=f"{bag} ({head_topic} / {floor_topic})")
