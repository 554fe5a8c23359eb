"""Seat-to-head transmissibility of a test subject from a rosbag2 recording (or a bare .mcap / .db3 file).

The bag holds two vertical accelerations: the seat floor (the rail or platform under the cushion, the
model's input) and the head. Messages may be ``sensor_msgs/msg/Imu`` (``linear_acceleration.z``),
``geometry_msgs/msg/AccelStamped`` / ``AccelWithCovarianceStamped`` (``accel.linear.z``) or
``geometry_msgs/msg/Vector3Stamped`` (``vector.z``); times come from the header stamps. Both signals are
put on one uniform grid at the floor signal's median rate and H1 = G_xy / G_xx is estimated by Welch
averaging (:mod:`seated_occupant.comfort.transmissibility`); only coherent bins are kept. A constant
(gravity in an IMU's specific force) is removed per segment, so IMU data needs no preparation.

A seat-pad accelerometer (on the cushion surface, under the buttocks) is refused: it measures the motion
above the cushion, whose compliance the model's seat springs k1, k2 represent, so an STH from it
would be fitted with the cushion counted twice. Such a topic or frame is recognised by its name.

The bag is read with the package's bag reader (:mod:`.bag_messages`), messages decoded with rosbags.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.errors import InputSignalError, RecordFormatError
from seated_occupant.io.targets import MIN_POINTS, TargetCurve

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["SEAT_PAD_PATTERN", "bag_transmissibility", "read_bag_acceleration"]

#: Topic or frame names of accelerometers on the cushion surface rather than the seat floor.
SEAT_PAD_PATTERN = re.compile(r"seat[_\-/]?pad|cushion|seat[_\-/]?surface|sit[_\-]?pad|buttock", re.IGNORECASE)
_FIELDS = {
    "sensor_msgs/msg/Imu": ("linear_acceleration",),
    "geometry_msgs/msg/AccelStamped": ("accel", "linear"),
    "geometry_msgs/msg/AccelWithCovarianceStamped": ("accel", "accel", "linear"),
    "geometry_msgs/msg/Vector3Stamped": ("vector",),
}


# Any: rosbags/mcap objects and decoded messages are untyped
def _vertical(message: Any, path: tuple[str, ...]) -> float:
    value = message
    for name in path:
        value = getattr(value, name)
    return float(value.z)


def read_bag_acceleration(bag: str | Path, topics: tuple[str, ...]) -> dict[str, tuple[np.ndarray, np.ndarray, str]]:
    """Vertical acceleration of each topic: (stamps s, values m/s^2, frame_id), from header stamps.

    Read with the package's bag reader (:mod:`.bag_messages`: any rosbag2 bag or bare .mcap / .db3), in
    log-time order; the result is keyed by the names as given.

    Raises:
        RecordFormatError: the bag cannot be opened or is damaged (the file is named), a topic is missing
            (the topics present are listed), or a topic has a message type without a vertical acceleration.
    """
    from seated_occupant.codec.cdr import typestore
    from seated_occupant.errors import BagError
    from seated_occupant.io.bag_messages import iter_messages_in_log_order
    from seated_occupant.io.bag_reader import open_bag

    where = f"bag {str(bag)!r}"
    try:
        info = open_bag(bag)
        chosen = dict(zip(topics, info.require(topics), strict=True))
    except BagError as exc:
        raise RecordFormatError(str(exc)) from None
    for topic, found in chosen.items():
        if found.msgtype not in _FIELDS:
            raise RecordFormatError(f"{where}: topic {topic!r} is {found.msgtype}; expected one of "
                                    f"{', '.join(sorted(_FIELDS))}")
    given = {found.name: topic for topic, found in chosen.items()}
    store = typestore()
    data: dict[str, tuple[list[float], list[float], str]] = {t: ([], [], "") for t in topics}
    try:
        for raw in iter_messages_in_log_order(info.path, list(given), info=info):
            try:
                message: Any = store.deserialize_cdr(raw.data, raw.msgtype)
            except Exception as exc:  # noqa: BLE001 - rosbags raises several types for malformed bytes
                raise RecordFormatError(f"{where}: topic {raw.topic!r}: message at log time {raw.log_time_ns} ns is "
                                        f"not a valid {raw.msgtype} ({type(exc).__name__}: {exc})") from None
            stamps, values, frame = data[given[raw.topic]]
            stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)
            values.append(_vertical(message, _FIELDS[raw.msgtype]))
            if not frame:
                data[given[raw.topic]] = (stamps, values, str(message.header.frame_id))
    except BagError as exc:
        raise RecordFormatError(str(exc)) from None
    return {t: (np.asarray(s, float), np.asarray(v, float), frame) for t, (s, v, frame) in data.items()}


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
