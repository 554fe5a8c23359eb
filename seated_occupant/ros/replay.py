"""Bag playback over DDS with the recorded timing: the engine behind ``ros2 run seated_occupant replay``.

Messages are published as the serialized bytes stored in the bag (rclpy publishes ``bytes`` raw), so
any type whose Python message package is installed can be replayed without decoding; topics whose
type is not installed, or not serialized as CDR, are skipped with a note. The bag is read by
:mod:`seated_occupant.io.bag_messages` (any rosbag2 folder, MCAP or sqlite3, or a bare .mcap / .db3 file),
in log-time order over the played window. Timing: message k is published at wall time
``t_wall0 + (t_k - t_0) / rate`` where t is the bag's log time; a message that is late (the machine was
busy) goes out at once, so lateness never accumulates. ``/clock`` (rosgraph_msgs/Clock) carries the bag
time at ``clock_hz`` (at most :data:`MAX_CLOCK_HZ`) for nodes running with use_sim_time; ticks that fell
behind the wall clock are skipped (one tick carries the latest due time), so /clock never delays a message.

What to play (:func:`plan_topics`): every option that names a topic must name one the bag holds (else
a :class:`BagError` naming the option's parameter and listing the topics), and one that is played;
a stored name that is not a valid ROS 2 name is skipped with a note unless it is remapped to one.
"""

from __future__ import annotations

import importlib
import math
import time
from array import array
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.codec.cdr import header_stamp_ns
from seated_occupant.errors import BagError, ParameterError
from seated_occupant.io.bag_messages import RawMessage, iter_messages_in_log_order
from seated_occupant.io.bag_qos import Durability, History, QosSpec, Reliability, combine_offered, qos_from_profile
from seated_occupant.names import plain_topic, plain_topic_problem

if TYPE_CHECKING:
    import threading
    from collections.abc import Callable, Iterator

    from seated_occupant.io.bag_reader import BagInfo, TopicInfo

__all__ = ["MAX_CLOCK_HZ", "PlannedTopic", "PlaybackStats", "Player", "ReplayOptions", "leads_with_header",
           "message_class", "plan_topics", "play_window", "to_qos_profile"]

MAX_CLOCK_HZ = 1000.0
"""Highest /clock rate, Hz: a clock message per ms of bag time is finer than any use_sim_time timer needs,
and each one costs a publish (tens of us) that faster rates would take from the bag's own messages."""


@dataclass(frozen=True)
class ReplayOptions:
    """What to play and how (keyword-only; times in s of bag time, rate as a factor of real time)."""

    rate: float = 1.0
    start_offset_s: float = 0.0
    duration_s: float | None = None
    loop: bool = False
    topics: tuple[str, ...] = ()
    exclude_topics: tuple[str, ...] = ()
    remaps: tuple[tuple[str, str], ...] = ()
    clock_hz: float = 0.0
    qos_overrides: tuple[tuple[str, QosSpec], ...] = ()
    salvage: bool = False


@dataclass
class PlaybackStats:
    """What playback did: counts, the last stamp published and the publish-time errors (s)."""

    published: int = 0
    loops: int = 0
    last_input_stamp_ns: int | None = None
    timing_errors_s: array[float] = field(default_factory=lambda: array("d"))
    interrupted: bool = False
    clock_published: int = 0
    clock_skipped: int = 0


def message_class(type_name: str) -> type | None:
    """The installed Python class of ``pkg/msg/Type`` (also ``pkg/Type``), or None when not installed."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        return None
    try:
        module = importlib.import_module(f"{parts[0]}.{parts[1]}")
        cls = getattr(module, parts[2])
    except (ImportError, AttributeError):
        return None
    return cls if isinstance(cls, type) else None


def _absolute(name: str) -> str:
    return name if name.startswith("/") else f"/{name}"


def leads_with_header(cls: type) -> bool:
    """Whether the message class's first field is a std_msgs/Header (so its stamp sits at a fixed place)."""
    fields: dict[str, str] = getattr(cls, "get_fields_and_field_types", dict)()
    return next(iter(fields.items()), None) == ("header", "std_msgs/Header")


def to_qos_profile(spec: QosSpec) -> Any:  # Any: rclpy and ROS message objects are untyped
    """The rclpy QoSProfile of a QosSpec."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if spec.history is History.KEEP_ALL else HistoryPolicy.KEEP_LAST,
        depth=spec.depth,
        reliability=(ReliabilityPolicy.BEST_EFFORT if spec.reliability is Reliability.BEST_EFFORT
                     else ReliabilityPolicy.RELIABLE),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.durability is Durability.TRANSIENT_LOCAL
                    else DurabilityPolicy.VOLATILE),
    )


def play_window(bag: BagInfo, options: ReplayOptions) -> tuple[int, int]:
    """The bag-time window played, [start, stop) in ns; ParameterError when it starts after the bag's end or
    the /clock rate is beyond :data:`MAX_CLOCK_HZ`."""
    if not 0 <= options.clock_hz <= MAX_CLOCK_HZ:
        raise ParameterError(f"/clock rate {options.clock_hz:g} Hz: expected at most {MAX_CLOCK_HZ:g} Hz",
                             parameters=("clock_hz",))
    start = bag.start_ns + int(round(options.start_offset_s * 1e9))
    if start > bag.end_ns:
        length = (bag.end_ns - bag.start_ns) * 1e-9
        raise ParameterError(f"{bag.path}: a start offset of {options.start_offset_s:g} s is past the end of the bag "
                             f"({length:.6g} s long)", parameters=("start_offset_s",))
    stop = bag.end_ns + 1
    if options.duration_s is not None:
        stop = min(stop, start + int(round(options.duration_s * 1e9)))
    return start, stop


class PlannedTopic(NamedTuple):
    """A bag topic to publish: its info, message class, published name and QoS."""

    info: TopicInfo
    cls: type
    target: str
    qos: QosSpec


def _require(bag: BagInfo, name: str, parameter: str) -> TopicInfo:
    try:
        return bag.require([name])[0]
    except BagError as error:
        raise BagError(str(error), parameters=(parameter,)) from None


def plan_topics(bag: BagInfo, options: ReplayOptions, note: Callable[[str], None]) -> list[PlannedTopic]:
    """The topics to publish, and what each option asks of them (see the module docstring); ``note`` gets
    what is skipped and why."""
    selected = bag.require(options.topics) if options.topics else tuple(sorted(bag.topics, key=lambda t: t.name))
    chosen = {t.name for t in selected}
    excluded = set()
    for name in options.exclude_topics:
        info = _require(bag, name, "exclude_topics")
        if info.name not in chosen:
            raise ParameterError(f"{bag.path}: topic {info.name} is excluded but not among the topics chosen to play "
                                 f"({', '.join(sorted(chosen))})", parameters=("exclude_topics", "topics"))
        excluded.add(info.name)
    played = [t for t in selected if t.name not in excluded]
    remaps: dict[str, str] = {}
    for source, target in options.remaps:
        info = _require(bag, source, "remaps")
        if info.name in remaps:
            raise ParameterError(f"{bag.path}: topic {info.name} is remapped twice ({remaps[info.name]}, {target})",
                                 parameters=("remaps",))
        if info not in played:
            raise ParameterError(f"{bag.path}: topic {info.name} is remapped but not played", parameters=("remaps",))
        plain_topic(f"{bag.path}: remap target of {info.name}", target)
        remaps[info.name] = target  # as typed: a relative name stays relative to the replay node's namespace
    targets = {_absolute(t): s for s, t in remaps.items()}
    overrides: dict[str, QosSpec] = {}
    for name, spec in options.qos_overrides:
        topic = targets.get(_absolute(name)) or _require(bag, name, "qos_overrides").name
        if not any(t.name == topic for t in played):
            raise ParameterError(f"{bag.path}: topic {topic} has a QoS override but is not played",
                                 parameters=("qos_overrides",))
        overrides[topic] = spec
    plan = []
    for info in played:
        name = info.name
        cls = message_class(info.msgtype)
        problem = plain_topic_problem(name)
        if problem is not None and name not in remaps:
            note(f"skipping {name!r}: not a valid ROS 2 topic name ({problem.reason}); remap it to play it")
        elif cls is None:
            note(f"skipping {name}: its type {info.msgtype or '(none given)'} is not installed here")
        elif info.serialization_format != "cdr":
            note(f"skipping {name}: serialization {info.serialization_format!r} is not CDR")
        else:
            spec, qos_note = combine_offered([qos_from_profile(q) for q in info.offered_qos])
            if qos_note:
                note(f"{name}: {qos_note}")
            plan.append(PlannedTopic(info, cls, remaps.get(name, name), overrides.get(name, spec)))
    return plan


class Player:
    """Publishes a bag's selected topics on ``node`` with their recorded timing.

    ``notes`` collects what was skipped and why (types not installed, differing QoS, remaps). ``stop``
    (a threading.Event) ends playback between two messages; SIGINT/SIGTERM handlers set it.
    """

    # Any: rclpy and ROS message objects are untyped
    def __init__(self, node: Any, bag: BagInfo, options: ReplayOptions, *, stop: threading.Event,
                 note: Callable[[str], None], plan: list[PlannedTopic] | None = None) -> None:
        self._node, self._bag, self._options, self._stop, self._note = node, bag, options, stop, note
        play_window(bag, options)  # refused before anything is created
        self._publishers: dict[str, Any] = {}
        self._has_header: dict[str, bool] = {}
        self.output_topics: dict[str, str] = {}
        for topic in plan_topics(bag, options, note) if plan is None else plan:
            name = topic.info.name
            self._publishers[name] = node.create_publisher(topic.cls, topic.target, to_qos_profile(topic.qos))
            self._has_header[name] = leads_with_header(topic.cls)
            self.output_topics[name] = topic.target
        self._clock = None
        if options.clock_hz > 0:
            from rclpy.qos import QoSProfile
            from rosgraph_msgs.msg import Clock

            self._clock = node.create_publisher(Clock, "/clock", QoSProfile(depth=1))
            self._clock_msg = Clock()

    @property
    def topics(self) -> tuple[str, ...]:
        """The bag topics that will be published (selected, not excluded, type installed)."""
        return tuple(self._publishers)

    def subscription_counts(self) -> dict[str, int]:
        """Subscribers matched to each published topic, by its published name."""
        return {self.output_topics[n]: p.get_subscription_count() for n, p in self._publishers.items()}

    def window_ns(self) -> tuple[int, int]:
        """The bag-time window played, [start, stop) in ns."""
        return play_window(self._bag, self._options)

    def _stream(self, problems: list[str]) -> Iterator[RawMessage]:
        start, stop = self.window_ns()
        return iter_messages_in_log_order(self._bag.path, self.topics, start_ns=start, stop_ns=stop,
                                          salvage=self._options.salvage, problems=problems, info=self._bag)

    def _wait_until(self, deadline: float) -> bool:
        """Sleep until perf_counter() reaches ``deadline``; False when stopped first."""
        remaining = deadline - time.perf_counter()
        if remaining > 0:
            return not self._stop.wait(remaining)
        return not self._stop.is_set()

    def _publish_clock(self, bag_ns: int) -> None:
        assert self._clock is not None
        self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(bag_ns, 1_000_000_000)
        self._clock.publish(self._clock_msg)

    def play(self, stats: PlaybackStats, *, progress: Callable[[float], None] | None = None) -> PlaybackStats:
        """Play once (or until stopped, with ``loop``); fills and returns ``stats``."""
        rate = self._options.rate
        start_ns, stop_ns = self.window_ns()
        clock_step = int(round(1e9 / self._options.clock_hz)) if self._clock is not None else 0
        while True:
            wall0 = time.perf_counter()
            next_clock = start_ns
            last_progress = 0.0
            problems: list[str] = []
            for message in self._stream(problems):
                bag_t = message.log_time_ns
                target = wall0 + (bag_t - start_ns) * 1e-9 / rate
                while clock_step and next_clock <= bag_t:
                    if not self._wait_until(wall0 + (next_clock - start_ns) * 1e-9 / rate):
                        break
                    now = time.perf_counter()
                    if now >= target and next_clock < bag_t:
                        break  # the message is due: it goes first, the clock catches up after it
                    # Ticks already behind the wall clock are skipped: the latest due one goes out alone.
                    due = min(bag_t, start_ns + int((now - wall0) * rate * 1e9))
                    if due >= next_clock + clock_step:
                        stats.clock_skipped += (due - next_clock) // clock_step
                        next_clock += (due - next_clock) // clock_step * clock_step
                    self._publish_clock(next_clock)
                    stats.clock_published += 1
                    next_clock += clock_step
                if not self._wait_until(target):
                    stats.interrupted = True
                    return stats
                self._publishers[message.topic].publish(message.data)
                stats.timing_errors_s.append(time.perf_counter() - target)
                stats.published += 1
                stamp = header_stamp_ns(message.data) if self._has_header[message.topic] else bag_t
                if stats.last_input_stamp_ns is None or stamp > stats.last_input_stamp_ns:
                    stats.last_input_stamp_ns = stamp
                if progress is not None and (now := time.perf_counter()) - last_progress > 0.25:
                    last_progress = now
                    progress((bag_t - start_ns) * 1e-9)
            for problem in problems:
                self._note(f"{problem}; played what could be read")
            stats.loops += 1
            if not self._options.loop or self._stop.is_set() or stats.published == 0:
                stats.interrupted = self._stop.is_set()
                return stats
            if not math.isfinite(rate):
                return stats
