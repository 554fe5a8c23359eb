"""Raw, type-agnostic reading of any rosbag2 recording (MCAP or sqlite3 folder, bare .mcap or .db3 file).

The replay tool publishes messages as the serialized CDR bytes stored in the bag, so it never decodes
them and works on recordings made by other tools, with any topics and types. This module is ROS-free
(rosbags only): it lists the topics with their types, counts and offered QoS, and streams
``RawMessage`` records in log-time order between two times. Read errors (a truncated or corrupt file)
raise ``BagReadError`` naming the bag; with ``salvage=True`` the stream stops at the damage instead and
``BagSource.damage`` says where.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

from seated_occupant.errors import BagError, ParameterError
from seated_occupant.io.bag_qos import QosSpec, qos_from_rosbags

if TYPE_CHECKING:
    from types import TracebackType

__all__ = ["BagReadError", "BagSource", "RawMessage", "TopicInfo", "header_stamp_ns", "open_bag_source",
           "topic_listing"]


class BagReadError(BagError):
    """A bag cannot be opened or read (missing, not a bag, truncated, corrupt); the message names it."""


class TopicInfo(NamedTuple):
    """One topic of a bag: name, ROS type name (``pkg/msg/Type``), message count and offered QoS."""

    name: str
    type_name: str
    message_count: int
    serialization_format: str
    offered_qos: tuple[QosSpec, ...]
    has_header: bool


class RawMessage(NamedTuple):
    """One stored message: topic, log time in ns since the epoch and the serialized (CDR) bytes."""

    topic: str
    log_time_ns: int
    data: bytes


def header_stamp_ns(data: bytes | memoryview) -> int:
    """The ``header.stamp`` of a CDR message whose first field is a std_msgs/Header, ns since the epoch.

    CDR puts the 4-byte encapsulation header first (its second byte 1 for little endian), then the
    stamp's int32 sec and uint32 nanosec.
    """
    order: Literal["little", "big"] = "little" if data[1] == 1 else "big"
    sec = int.from_bytes(data[4:8], order, signed=True)
    return sec * 1_000_000_000 + int.from_bytes(data[8:12], order)


def topic_listing(topics: Iterable[TopicInfo]) -> str:
    """The topics as ``name (type, N messages)``, for error messages that list what a bag holds."""
    items = [f"{t.name} ({t.type_name}, {t.message_count} messages)" for t in sorted(topics, key=lambda t: t.name)]
    return ", ".join(items) if items else "no topics"


@dataclass
class BagSource:
    """An open bag; use as a context manager (``with open_bag_source(path) as bag:``)."""

    path: Path
    _reader: Any
    topics: dict[str, TopicInfo]
    start_ns: int
    end_ns: int
    damage: str | None = None
    _connections: dict[str, list[Any]] = field(default_factory=dict)

    @property
    def duration_ns(self) -> int:
        """Time from the first to the last message, ns (0 for an empty bag)."""
        return max(0, self.end_ns - self.start_ns)

    def require(self, names: Sequence[str]) -> None:
        """Raise ParameterError naming ``names`` that the bag lacks, listing the topics and types it has."""
        missing = [n for n in names if n not in self.topics]
        if missing:
            raise ParameterError(f"{self.path}: no topic {', '.join(map(repr, missing))} in the bag; it holds "
                                 f"{topic_listing(self.topics.values())}")

    def messages(self, topics: Sequence[str] | None = None, *, start_ns: int | None = None,
                 stop_ns: int | None = None, salvage: bool = False) -> Iterator[RawMessage]:
        """Messages of ``topics`` (default all) with start_ns <= log time < stop_ns, in log-time order.

        A read error raises BagReadError naming the bag, or with ``salvage`` ends the stream and records
        the error in ``damage`` (the messages before it were delivered).
        """
        names = list(self.topics) if topics is None else list(topics)
        self.require(names)
        connections = [c for n in names for c in self._connections[n]]
        stream = self._reader.messages(connections=connections, start=start_ns, stop=stop_ns)
        while True:
            try:
                connection, timestamp, data = next(stream)
            except StopIteration:
                return
            except Exception as error:  # rosbags raises several kinds on damaged storage
                text = f"{self.path}: the bag is damaged after the messages read so far: {error}"
                if not salvage:
                    raise BagReadError(text + " (use --salvage to process what can be read)") from error
                self.damage = text
                return
            yield RawMessage(connection.topic, int(timestamp), bytes(data))

    def close(self) -> None:
        """Close the underlying files."""
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    def __enter__(self) -> BagSource:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()


def _first_field_is_header(typestore: Any, type_name: str) -> bool:
    """Whether the type's first field is a std_msgs/Header (from the bag's own type definitions)."""
    try:
        fields = typestore.fielddefs[type_name][1]
        first_type = fields[0][1]
        return bool(fields[0][0] == "header" and first_type[1] == "std_msgs/msg/Header")
    except (KeyError, IndexError, TypeError):
        return False


def open_bag_source(path: str | Path) -> BagSource:
    """Open a rosbag2 folder (MCAP or sqlite3 storage) or a bare .mcap / .db3 file for raw reading.

    Raises BagReadError naming the path when it is missing, not a bag, or unreadable.
    """
    from rosbags.highlevel import AnyReader

    bag_path = Path(path)
    if not bag_path.exists():
        raise BagReadError(f"{bag_path}: no such bag (a rosbag2 folder with metadata.yaml, or a .mcap file)")
    if bag_path.is_file() and bag_path.suffix not in (".mcap", ".db3"):
        raise BagReadError(f"{bag_path}: not a bag: expected a rosbag2 folder, a .mcap or a .db3 file")
    if bag_path.is_dir() and not (bag_path / "metadata.yaml").is_file():
        raise BagReadError(f"{bag_path}: not a rosbag2 folder: it has no metadata.yaml")
    try:
        reader = AnyReader([bag_path])
        reader.open()
    except Exception as error:  # AnyReaderError, yaml/struct errors from a damaged file
        raise BagReadError(f"{bag_path}: cannot open the bag: {error}") from error
    connections: dict[str, list[Any]] = {}
    for connection in reader.connections:
        connections.setdefault(connection.topic, []).append(connection)
    topics = {}
    for name, group in connections.items():
        ext = group[0].ext
        profiles = tuple(qos_from_rosbags(q) for c in group for q in getattr(c.ext, "offered_qos_profiles", ()))
        topics[name] = TopicInfo(name, group[0].msgtype, sum(c.msgcount for c in group),
                                 getattr(ext, "serialization_format", "cdr"), profiles,
                                 _first_field_is_header(reader.typestore, group[0].msgtype))
    start, end = (reader.start_time, reader.end_time) if reader.message_count else (0, 0)
    return BagSource(bag_path, reader, topics, int(start), int(end), None, connections)
