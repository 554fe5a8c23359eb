"""Harness recording for replay: subscribe to chosen topics (a node's outputs) and write them to a bag.

Each topic is subscribed raw (the serialized bytes go to the bag unchanged) with QoS matched to what its
publishers offer, as ``ros2 bag record`` does: reliable only when every publisher is reliable, transient
local only when every publisher is, so the subscription matches them all. The depth is large, because
a 1 kHz topic must not drop samples while the writer flushes a chunk.

The bag is written with the package's BagWriter, which works under a temporary name beside the output
and renames it when closed, so the output path holds a complete bag or nothing. Log time is the receive
time (rosbag2 semantics); each message's header stamp, where the type starts with a std_msgs/Header,
tracks how far each topic got.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import TYPE_CHECKING, Any

from seated_occupant.codec.cdr import header_stamp_ns
from seated_occupant.errors import ParameterError
from seated_occupant.io.bag_metadata import QosProfile
from seated_occupant.io.bag_qos import Durability, History, QosSpec, Reliability
from seated_occupant.io.bag_writer import TopicSpec
from seated_occupant.ros._rclpy_private import QueueTake
from seated_occupant.ros.replay import leads_with_header, message_class, to_qos_profile

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence
    from pathlib import Path

__all__ = ["OutputRecorder"]

_RECORD_DEPTH = 10_000
_DRAIN_MAX = 256  # messages of one topic taken per callback, so the other topics get their turn
#: A topic without a header counts as complete after this long without a new message (s).
HEADERLESS_QUIET_S = 0.5


def _spec_of(profile: Any) -> QosSpec:  # Any: rclpy and ROS message objects are untyped
    """QosSpec of an rclpy QoSProfile (offered by a discovered publisher)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    return QosSpec(
        Reliability.BEST_EFFORT if profile.reliability == ReliabilityPolicy.BEST_EFFORT else Reliability.RELIABLE,
        Durability.TRANSIENT_LOCAL if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL else Durability.VOLATILE,
        History.KEEP_ALL if profile.history == HistoryPolicy.KEEP_ALL else History.KEEP_LAST,
        max(1, int(profile.depth)),
    )


def _profile(spec: QosSpec) -> QosProfile:
    """The bag's record of an offered profile."""
    return QosProfile(history=spec.history.value, depth=spec.depth, reliability=spec.reliability.value,
                      durability=spec.durability.value)


class OutputRecorder:
    """Records ``topics`` (absolute or relative to the recorder node's namespace) into an MCAP bag."""

    # Any: rclpy and ROS message objects are untyped
    def __init__(self, node: Any, topics: Sequence[str], output: Path, *, metadata: dict[str, str],
                 force: bool = False, note: Callable[[str], None] | None = None) -> None:
        self._node, self.output = node, output
        self._topics = [node.resolve_topic_name(t) for t in topics]
        self._lock = threading.Lock()
        self.counts: dict[str, int] = dict.fromkeys(self._topics, 0)
        self.latest_stamp_ns: dict[str, int | None] = dict.fromkeys(self._topics, None)
        self._recent: dict[str, deque[int]] = {t: deque(maxlen=17) for t in self._topics}
        self._last_received: dict[str, float] = {}  # monotonic s of each topic's latest message
        self._subscriptions: dict[str, Any] = {}
        self._take_queued: dict[str, QueueTake] = {}
        self._has_header: dict[str, bool] = {}
        self._metadata = metadata
        self._writer: Any = None
        self._force = force
        self._note = note

    def missing_publishers(self) -> list[str]:
        """Recorded topics that no publisher offers yet (discovery may still be under way)."""
        return [t for t in self._topics if not self._node.get_publishers_info_by_topic(t)]

    def subscribe(self) -> list[str]:
        """Subscribe every recorded topic with matched QoS and open the bag; returns notes on what was chosen."""
        from seated_occupant.io.bag_writer import BagWriter

        notes = []
        self._writer = BagWriter(self.output, force=self._force, custom_data=self._metadata, note=self._note)
        for topic in self._topics:
            infos = self._node.get_publishers_info_by_topic(topic)
            types = sorted({i.topic_type for i in infos})
            if len(types) != 1:
                raise ParameterError(f"record topic {topic}: publishers offer types {types or 'none'}; "
                                     "expected exactly one")
            cls = message_class(types[0])
            if cls is None:
                raise ParameterError(f"record topic {topic}: its type {types[0]} is not installed here")
            offered = [_spec_of(i.qos_profile) for i in infos]
            reliable = all(o.reliability is Reliability.RELIABLE for o in offered)
            transient = all(o.durability is Durability.TRANSIENT_LOCAL for o in offered)
            spec = QosSpec(Reliability.RELIABLE if reliable else Reliability.BEST_EFFORT,
                           Durability.TRANSIENT_LOCAL if transient else Durability.VOLATILE,
                           History.KEEP_LAST, _RECORD_DEPTH)
            self._has_header[topic] = leads_with_header(cls)
            self._writer.add_topic(TopicSpec(topic, types[0], offered_qos=tuple(_profile(o) for o in offered)))
            self._subscriptions[topic] = self._node.create_subscription(
                cls, topic, lambda data, name=topic: self._on_messages(name, data), to_qos_profile(spec), raw=True)
            self._take_queued[topic] = QueueTake(self._subscriptions[topic])
            notes.append(f"recording {topic} ({types[0]}) with {spec.reliability.value}/{spec.durability.value}")
        return notes

    def unmatched(self) -> list[str]:
        """Subscribed topics whose subscription has not matched a publisher yet."""
        return [t for t, s in self._subscriptions.items() if s.get_publisher_count() == 0]

    def _on_messages(self, topic: str, data: bytes) -> None:
        """``data`` and what else is queued on ``topic`` (bounded): one executor round per message of a 1 kHz
        topic costs more than writing it, and a recorder that falls behind loses what the publisher's
        history no longer holds."""
        self._on_message(topic, data)
        for more in self._take_queued[topic](_DRAIN_MAX):
            self._on_message(topic, more)

    def _on_message(self, topic: str, data: bytes) -> None:
        stamp = header_stamp_ns(data) if self._has_header[topic] else None
        with self._lock:
            if self._writer is None:
                return
            self._writer.write(topic, time.time_ns(), data)
            self.counts[topic] += 1
            self._last_received[topic] = time.monotonic()
            if stamp is not None:
                previous = self.latest_stamp_ns[topic]
                self.latest_stamp_ns[topic] = stamp if previous is None else max(previous, stamp)
                self._recent[topic].append(stamp)

    def interval_ns(self, topic: str) -> int | None:
        """Median stamp interval of the topic's last messages (None before three)."""
        recent = sorted(self._recent[topic])
        if len(recent) < 3:
            return None
        return int(sorted(b - a for a, b in zip(recent, recent[1:], strict=False))[(len(recent) - 1) // 2])

    def short_of(self, last_input_stamp_ns: int | None) -> list[str]:
        """Topics not complete yet: without a message stamped at or after the last input stamp.

        A topic published on a schedule of stamp time (every 0.1 s, say) cannot reach the last input stamp
        when that falls between two due times; it counts as complete once its next message would be
        stamped after the last input stamp (latest stamp + its median interval > last input stamp).
        A topic without a header has no stamp to compare: it counts as complete once it has had a message
        and then none for :data:`HEADERLESS_QUIET_S` (a burst still arriving on a loaded machine is waited
        for, not cut off after its first message).
        """
        with self._lock:
            short = []
            for topic in self._topics:
                latest = self.latest_stamp_ns[topic]
                if self.counts[topic] == 0:
                    short.append(topic)
                elif not self._has_header.get(topic):
                    if time.monotonic() - self._last_received.get(topic, 0.0) < HEADERLESS_QUIET_S:
                        short.append(topic)
                elif last_input_stamp_ns is None:
                    continue
                elif latest is None or latest < last_input_stamp_ns:
                    interval = self.interval_ns(topic)
                    if interval is None or latest is None or latest + interval <= last_input_stamp_ns:
                        short.append(topic)
            return short

    def close(self) -> int:
        """Finish the bag and move it to the output path; returns the number of messages written."""
        for subscription in self._subscriptions.values():
            self._node.destroy_subscription(subscription)
        self._subscriptions.clear()
        with self._lock:
            writer, self._writer = self._writer, None
        if writer is None:
            return 0
        writer.close()
        return sum(self.counts.values())

    def abort(self) -> None:
        """Drop the unfinished bag (an error before anything worth keeping)."""
        with self._lock:
            writer, self._writer = self._writer, None
        if writer is not None:
            writer.abort()
