"""The node's inputs: one raw subscription per configured sensor, and the two ways their messages reach the pipeline.

``imu`` (the seat floor, the model's input) is always subscribed; ``seat_imu``, ``backrest_imu``,
``feet_imu`` and ``head_imu`` only where ``{s}_input_type`` is set (relative, remappable, with the floor
input's QoS and overridable the same way, ``qos_overrides./seat_imu.subscription.*``). An input that is not
configured has no subscription and costs nothing. Every input is decoded by the codec's decoder (the extra
sensors with their angular vector: an Imu's angular velocity, an AccelStamped's angular acceleration) and
goes to ``LivePipeline.push`` / ``push_columns`` (the floor) or ``push_sensor`` / ``push_sensor_columns``.

- ``processing_period_s`` = 0: a message wakes its input's callback, which processes it and then stays
  with every input's stream for up to :data:`HOLD_S` on one wait set of all the inputs, taking what has
  queued in bursts (a backlog of :data:`BURST_MIN` or more through the array path).
- ``processing_period_s`` > 0: a timer takes every input's queue each period (:mod:`.intake`).

A message that cannot be decoded is dropped and counted on its sensor (``dropped_undecodable``); the node
carries on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np
from geometry_msgs.msg import AccelStamped
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import Imu

from seated_occupant.live.outputs import EventKind, EventLevel, PipelineEvent
from seated_occupant.live.sensors import Sensor
from seated_occupant.live.topics import QosKind
from seated_occupant.ros._rclpy_private import InputWait, QueueTake
from seated_occupant.ros.intake import Inbox, TimerTakes
from seated_occupant.ros.messages import qos_profile
from seated_occupant.ros.wire import InputDecoder

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.pipeline import LivePipeline

__all__ = ["BURST_MAX", "BURST_MIN", "HOLD_S", "InputChannel", "InputPaths"]

_MAX_DRAIN = 256  # messages taken in one callback before the executor runs the other callbacks
#: How long one callback keeps taking input as it arrives before the executor's next round (timers,
#: services, parameter changes): an rclpy executor round costs 100-300 us of CPU, more than a sample.
HOLD_S = 0.01
#: A backlog of at least this many queued samples goes through the array path (below it, one by one is
#: cheaper); at most BURST_MAX at once, so the first sample's joint states wait at most about 1 ms.
BURST_MIN = 16
BURST_MAX = 64

_TYPES = {"imu": Imu, "accel_stamped": AccelStamped}


@dataclass(eq=False)
class InputChannel:
    """One input: its sensor, relative topic, decoder, subscription and the ways to take its queue."""

    sensor: Sensor
    decode: InputDecoder
    subscription: Any = None  # Any: rclpy entities are untyped
    take: QueueTake | None = None
    inbox: Inbox | None = None
    last_input: float | None = None  # monotonic wall time of its last message

    @property
    def floor(self) -> bool:
        """Whether this is the seat floor's input (the model's)."""
        return self.sensor is Sensor.FLOOR


class InputPaths:
    """The input half of :class:`~seated_occupant.ros.node.OccupantNode` (a base class of it)."""

    _pipeline: LivePipeline
    # Any: the node's rclpy-side attributes (the class is a base of an rclpy Node)
    _reporter: Any
    _overridable: Any
    create_subscription: Any
    create_timer: Any
    context: Any
    get_clock: Any
    _publish: Any
    _publish_columns: Any
    _publish_emissions: Any
    _log: Any

    def _subscribe_inputs(self, settings: LiveSettings, overrides: dict[str, Any]) -> None:
        """One subscription per configured input, the floor's first (its callback or the period's timer)."""
        period = settings.processing_period_s
        group = TimerTakes() if period > 0.0 else None
        self._channels: list[InputChannel] = []
        for sensor in (Sensor.FLOOR, *settings.extra_sensors):
            kind = _TYPES[settings.sensor_input(sensor).input_type]
            channel = InputChannel(sensor, InputDecoder(kind, angular=sensor is not Sensor.FLOOR))
            channel.inbox = Inbox() if group is not None else None
            callback = channel.inbox.store if channel.inbox is not None else (
                self._on_input if channel.floor else partial(self._on_message, channel))
            # A fresh profile each time: rclpy writes the QoS overrides into the profile it is given.
            channel.subscription = self._overridable(
                sensor.input_topic, "subscription", overrides,
                lambda kind=kind, topic=sensor.input_topic, callback=callback: self.create_subscription(
                    kind, topic, callback, qos_profile(QosKind.SENSOR_DATA), raw=True, callback_group=group,
                    qos_overriding_options=QoSOverridingOptions.with_default_policies()))
            channel.take = QueueTake(channel.subscription)
            if channel.inbox is not None and group is not None:
                channel.inbox.bind(channel.subscription, group)
            self._channels.append(channel)
        self._floor = self._channels[0]
        self._input_wait = InputWait([c.subscription for c in self._channels], self.context)
        if group is not None:
            self._tick_timer = self.create_timer(period, self._on_tick, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def _last_input(self) -> float | None:
        """Monotonic wall time of the floor input's last message (None before one)."""
        return self._floor.last_input

    def _on_input(self, raw: bytes) -> None:
        """The floor's callback (``processing_period_s`` = 0): see :meth:`_on_message`."""
        self._on_message(self._floor, raw)

    def _on_message(self, channel: InputChannel, raw: bytes) -> None:
        """Take ``raw`` and whatever else is queued on any input, and what arrives within :data:`HOLD_S`
        (bounded, so timers and services still get their turn).

        At 1 kHz and more, one executor round per message costs more than the message itself: a steady
        stream is waited for on the inputs' own wait set, a backlog is taken in bursts, each processed and
        published before the next is taken.
        """
        self._take(channel, [raw])
        taken = 1
        until = time.monotonic() + HOLD_S
        while taken < _MAX_DRAIN:
            limit = min(BURST_MAX, _MAX_DRAIN - taken)
            got = sum(self._take(c, c.take(limit)) for c in self._channels if c.take is not None)
            if not got:  # wait a little for the next sample here rather than in an executor round
                remaining = until - time.monotonic()
                if remaining <= 0.0 or not self._input_wait.wait(remaining):
                    return
            taken += got

    def _on_tick(self) -> None:
        """``processing_period_s`` > 0: what has queued on every input since the last tick, at once."""
        for channel in self._channels:
            if channel.inbox is not None:
                self._take(channel, channel.inbox.drain())

    def _take(self, channel: InputChannel, raws: list[bytes]) -> int:
        """Decode and process one input's messages; their number."""
        if not raws:
            return 0
        decode = channel.decode
        channel.last_input = time.monotonic()
        if channel.floor:
            self._process(self._decoded(channel, [decode(raw) for raw in raws], raws))
        else:
            self._process_sensor(channel, self._decoded(channel, [decode.with_angular(raw) for raw in raws], raws))
        return len(raws)

    def _decoded(self, channel: InputChannel, batch: list[Any], raws: list[bytes]) -> list[Any]:
        """The decoded samples of a batch; each undecodable message is counted and logged (throttled)."""
        if None not in batch:
            return batch
        samples = []
        for sample, raw in zip(batch, raws, strict=True):
            if sample is not None:
                samples.append(sample)
                continue
            if channel.floor:
                self._pipeline.count_undecodable()
            else:  # the sensor's own counts (its input stage never saw the message)
                counts = self._pipeline.status.sensors[channel.sensor]
                counts.received += 1
                counts.dropped_undecodable += 1
            self._log((PipelineEvent(EventLevel.WARN, f"dropped a message on {channel.subscription.topic_name} "
                                     f"that is not a readable {channel.decode.msgtype} ({len(raw)} bytes): "
                                     f"{channel.decode.error}; the node carries on (dropped_undecodable in "
                                     "/diagnostics)", 0, EventKind.UNDECODABLE),))
        return samples

    def _process(self, samples: Sequence[tuple[int, float, float, float]]) -> None:
        """Floor samples (stamp ns, x, y, z) through the pipeline, their messages published in order."""
        start = time.perf_counter()
        if len(samples) < BURST_MIN or any(sample[0] == 0 for sample in samples):
            for stamp, x, y, z in samples:  # a zero stamp takes the receive time, which a burst does not have
                receive = self.get_clock().now().nanoseconds if stamp == 0 else None
                # The sample's own messages go out first (latency), then the scheduled ones and the events.
                self._publish(self._pipeline.push(stamp, x, y, z, receive_ns=receive,
                                                  on_sample=self._publish_emissions))
        else:
            self._publish_columns(self._pipeline.push_columns(
                np.fromiter((sample[0] for sample in samples), dtype=np.int64, count=len(samples)),
                np.array([sample[1:] for sample in samples], dtype=np.float64)))
        self._reporter.times.record_batch(time.perf_counter() - start, len(samples))

    def _process_sensor(self, channel: InputChannel, samples: Sequence[tuple[float, ...]]) -> None:
        """An extra sensor's samples (stamp ns, x, y, z, angular x, y, z) through the pipeline, published."""
        sensor, gyro = channel.sensor, channel.decode.msgtype == "sensor_msgs/msg/Imu"
        push, columns = self._pipeline.push_sensor, self._pipeline.push_sensor_columns
        if len(samples) < BURST_MIN or any(sample[0] == 0 for sample in samples):
            for stamp, x, y, z, wx, wy, wz in samples:
                receive = self.get_clock().now().nanoseconds if stamp == 0 else None
                turn = (wx, wy, wz)
                self._publish(push(sensor, int(stamp), x, y, z, receive_ns=receive,
                                   angular_velocity=turn if gyro else None, angular_accel=None if gyro else turn))
            return
        stamps = np.fromiter((sample[0] for sample in samples), dtype=np.int64, count=len(samples))
        values = np.array([sample[1:] for sample in samples], dtype=np.float64)
        self._publish_columns(columns(sensor, stamps, values[:, :3], angular_velocity=values[:, 3:] if gyro else None,
                                      angular_accel=None if gyro else values[:, 3:]))
