"""Which topics of a bag are which sensor, and their samples in log-time order, for ``process`` and ``comfort BAG``.

The sensors' standard topics (:data:`DEFAULT_TOPICS`: ``/imu`` the floor, ``/seat_imu``, ``/backrest_imu``,
``/feet_imu``, ``/head_imu``; what ``make_bag --sensors`` writes) are recognised without options: a bag whose
floor is ``/imu`` gets every other standard topic it holds as that sensor. ``--sensor NAME=TOPIC``
(``cli._sensor_option``, repeatable) names any topic as a sensor (``floor=`` is ``--topic``). The settings then
configure each sensor read (``{s}_input_type`` from the topic's type).

:class:`LogOrder` reads every sensor's topic and hands out their samples in windows of log time, each topic's
part of a window in turn: within a window the order between sensors does not matter to the merge, which waits
up to ``sensor_timeout_s`` of stamp time for a late sensor, so the window is half of it.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.codec.acceleration import ACCELERATION_FIELDS
from seated_occupant.errors import BagError, ParameterError
from seated_occupant.io.accel_reader import AccelChunk, AccelerationReader, read_together
from seated_occupant.live.measured_block import Sensor

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping, Sequence
    from pathlib import Path

    from seated_occupant.io.bag_reader import BagInfo, TopicInfo
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["DEFAULT_TOPICS", "LogOrder", "choose_sensors", "sensor_mapping", "with_sensors"]

#: Every sensor's standard topic in a bag (the node's input topics, fully qualified).
DEFAULT_TOPICS: Mapping[Sensor, str] = {sensor: f"/{sensor.input_topic}" for sensor in Sensor}
_NAMES = ", ".join(s.value for s in Sensor)


def sensor_mapping(items: Sequence[tuple[str, str]], topic: str | None) -> tuple[str | None, dict[Sensor, str]]:
    """The floor topic (``--topic`` or ``--sensor floor=``) and the other sensors' topics of the options
    (``(name, topic)``); ParameterError naming the option for an unknown sensor, or a sensor or topic given twice."""
    chosen: dict[Sensor, str] = {}
    for text, name in items:
        try:
            sensor = Sensor(text)
        except ValueError:
            raise ParameterError(f"--sensor {text}={name}: unknown sensor {text!r}; known: {_NAMES}") from None
        if sensor in chosen:
            raise ParameterError(f"--sensor {sensor.value}={name}: sensor {sensor.value} given twice (also "
                                 f"{sensor.value}={chosen[sensor]}); give each sensor once")
        chosen[sensor] = name
    floor = chosen.pop(Sensor.FLOOR, None)
    if floor is not None and topic is not None and floor.lstrip("/") != topic.lstrip("/"):
        raise ParameterError(f"--sensor floor={floor}: --topic {topic} names another floor topic; give one of them")
    names = [n.lstrip("/") for n in [floor or topic, *chosen.values()] if n is not None]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"--sensor: topic /{twice[0]} given for two sensors; each sensor has a topic of its own")
    return floor or topic, chosen


def choose_sensors(info: BagInfo, floor_topic: str, explicit: Mapping[Sensor, str],
                   settings: LiveSettings) -> dict[Sensor, TopicInfo]:
    """The extra sensors to read: the ``explicit`` ones, and where the floor is ``/imu`` every other standard
    topic present (not the seat's with ``sensor_location:=seat_surface``: the main sensor is there); a sensor
    the settings configure needs a topic (BagError naming it)."""
    chosen: dict[Sensor, TopicInfo] = {}
    for sensor, name in explicit.items():
        topic = info.topic(name)
        if topic.msgtype not in ACCELERATION_FIELDS:
            raise BagError(f"{info.path}: --sensor {sensor.value}={name}: topic {topic.name} has type "
                           f"{topic.msgtype}, which is not read as acceleration (supported: "
                           f"{', '.join(ACCELERATION_FIELDS)})")
        chosen[sensor] = topic
    if floor_topic == DEFAULT_TOPICS[Sensor.FLOOR]:
        present = {t.name: t for t in info.topics if t.msgtype in ACCELERATION_FIELDS}
        used = {t.name for t in chosen.values()}
        for sensor, name in DEFAULT_TOPICS.items():
            if sensor is Sensor.FLOOR or sensor in chosen or name not in present or name in used:
                continue
            if sensor is Sensor.SEAT and not settings.model_driven:
                continue
            chosen[sensor] = present[name]
    for sensor in settings.extra_sensors:
        if sensor not in chosen:
            raise BagError(f"{info.path}: parameter {sensor.value}_input_type configures the {sensor.value} sensor, "
                           f"but the bag has no {DEFAULT_TOPICS[sensor]}; give --sensor {sensor.value}=TOPIC")
    return {sensor: chosen[sensor] for sensor in Sensor if sensor in chosen}


def with_sensors(settings: LiveSettings, chosen: Mapping[Sensor, TopicInfo]) -> LiveSettings:
    """The settings with each chosen sensor configured for its topic's type (``imu`` or ``accel_stamped``)."""
    changes = {f"{s.value}_input_type": "imu" if t.msgtype == "sensor_msgs/msg/Imu" else "accel_stamped"
               for s, t in chosen.items()}
    return settings.replace(**changes) if changes else settings


class LogOrder:
    """The floor's and the sensors' samples in windows of ``window_ns`` of log time: ``(sensor, chunk)``, each
    window's parts in sensor order (the floor first). Chunks carry payloads where ``payloads``, and the extra
    sensors' angular vectors."""

    def __init__(self, bag: Path, topics: Mapping[Sensor, str], *, window_ns: int, salvage: bool,
                 payloads: bool, chunk_size: int, info: BagInfo | None = None) -> None:
        self.readers = {sensor: AccelerationReader(bag, topic, chunk_size=chunk_size, salvage=salvage,
                                                   payloads=payloads, angular=sensor is not Sensor.FLOOR, info=info)
                        for sensor, topic in topics.items()}
        self.window_ns = window_ns

    @property
    def problems(self) -> list[str]:
        """What salvage skipped, every topic's."""
        return [line for reader in self.readers.values() for line in reader.problems]

    def __iter__(self) -> Iterator[tuple[Sensor, AccelChunk]]:
        queues: dict[Sensor, deque[AccelChunk]] = {sensor: deque() for sensor in self.readers}
        names = {reader.topic.name: sensor for sensor, reader in self.readers.items()}
        parts = read_together(list(self.readers.values()))  # each MCAP chunk decompressed once

        def pull(sensor: Sensor) -> AccelChunk | None:
            queue = queues[sensor]
            while not queue:
                part = next(parts, None)
                if part is None:
                    return None
                for name, chunk in part.items():
                    if chunk.stamps_ns.shape[0]:
                        queues[names[name]].append(chunk)
            return queue.popleft()

        held = {sensor: pull(sensor) for sensor in self.readers}
        while True:
            firsts = [int(c.log_times_ns.min()) for c in held.values() if c is not None]
            if not firsts:
                return
            end = min(firsts) // self.window_ns * self.window_ns + self.window_ns
            for sensor in self.readers:
                while (chunk := held[sensor]) is not None:
                    late = np.flatnonzero(chunk.log_times_ns >= end)
                    cut = int(late[0]) if late.size else chunk.stamps_ns.shape[0]
                    if cut:
                        yield sensor, _part(chunk, 0, cut)
                    if cut < chunk.stamps_ns.shape[0]:
                        held[sensor] = _part(chunk, cut, None)
                        break
                    held[sensor] = pull(sensor)


def _part(chunk: AccelChunk, start: int, stop: int | None) -> AccelChunk:
    payloads, angular = chunk.payloads, chunk.angular
    return AccelChunk(chunk.stamps_ns[start:stop], chunk.log_times_ns[start:stop], chunk.values[start:stop],
                      None if payloads is None else payloads[start:stop],
                      None if angular is None else angular[start:stop])
