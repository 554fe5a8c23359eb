"""Streaming reader of rosbag2 bags (MCAP or sqlite3 storage) and bare .mcap files, without ROS.

API::

    from seated_occupant.io.bag_reader import open_bag, AccelerationReader

    info = open_bag("road_bag")          # BagInfo: storage, files, topics (name, type, count, QoS), times,
                                         # custom_data and MCAP metadata records
    reader = AccelerationReader("road_bag", "/imu", chunk_size=10_000, salvage=False)
    for chunk in reader:                 # AccelChunk(stamps_ns, log_times_ns, values, payloads)
        chunk.stamps_ns                  # (n,) int64 header stamps, ns
        chunk.values                     # (n, 3) float64 x, y, z acceleration, m/s^2, as recorded
        chunk.payloads                   # with payloads=True: the recorded CDR bytes, (n, size) uint8 when
                                         # all have one size, else a list of bytes (None otherwise)
    reader.problems                      # what salvage skipped (empty when the file was whole)

    for message in iter_messages("road_bag", topics=["/imu"]):   # RawMessage(topic, msgtype, log_time_ns, data)
        ...
    for names, chunk in mcap_chunks(info.files[0], {"/imu"}):    # array access, one MCAP chunk at a time:
        chunk.channel, chunk.log_time, chunk.rows(selection, size)  # channel id -> (topic, type) in names

    check_readable(info)                 # replay: refuse a damaged MCAP file before anything is published
    for message in iter_messages_in_log_order("road_bag", ["/imu"], start_ns=t0, stop_ns=t1):
        ...                              # log-time order over [t0, t1), chunks outside skipped (replay)
    info.require(["/imu", "/speed"])     # TopicInfo each; the error names every one missing, with
                                         # topic_listing(info.topics): "name (type, N messages), ..."

- Acceleration topics: ``sensor_msgs/msg/Imu`` (``linear_acceleration``), ``geometry_msgs/msg/AccelStamped``
  and ``geometry_msgs/msg/AccelWithCovarianceStamped`` (``accel.linear``). Messages are decoded with the
  vectorised CDR layout of :mod:`.cdr` (any frame_id), falling back to rosbags for anything else.
- Errors (:class:`BagError`) name the bag or file: a missing topic lists the topics and types present;
  an unsupported type lists the supported ones; a truncated or corrupt file says so, and with
  ``salvage=True`` the messages before the damage are yielded and ``problems`` says what was lost.
- Topic names may be given with or without the leading ``/``. Every bag tool (process, bag_info, fleet,
  replay, analyze identify) reads through this module.
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seated_occupant.errors import BagError
from seated_occupant.io import cdr
from seated_occupant.io.mcap_index import ChunkMessages, iter_chunks

ACCELERATION_FIELDS: Mapping[str, str] = {
    "sensor_msgs/msg/Imu": "linear_acceleration",
    "geometry_msgs/msg/AccelStamped": "accel.linear",
    "geometry_msgs/msg/AccelWithCovarianceStamped": "accel.accel.linear",
}
"""Message types read as 3-axis acceleration, and the Vector3 field holding it."""


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag: fully qualified name, ROS 2 type, message count, offered QoS (rosbag2's dicts),
    serialization format (``cdr`` for ROS 2; other tools' MCAP files may hold ``json``, ``protobuf``...)."""

    name: str
    msgtype: str
    message_count: int
    offered_qos: tuple[Mapping[str, Any], ...] = ()
    serialization_format: str = "cdr"


@dataclass(frozen=True)
class BagInfo:
    """What a bag holds, from metadata.yaml and the MCAP summary (or the sqlite3 tables)."""

    path: Path
    storage: str
    files: tuple[Path, ...]
    topics: tuple[TopicInfo, ...]
    start_ns: int
    end_ns: int
    message_count: int
    custom_data: Mapping[str, str]
    mcap_metadata: Mapping[str, Mapping[str, str]]

    def topic(self, name: str) -> TopicInfo:
        """The topic ``name`` (with or without the leading /); the error lists the topics and types present."""
        return self.require([name])[0]

    def require(self, names: Iterable[str]) -> tuple[TopicInfo, ...]:
        """The topics ``names``; BagError naming every one missing and listing the topics present.

        A name matches as given, else with the leading / added or removed (rosbag2 stores fully qualified
        names; other writers may store ``imu``).
        """
        by_name = {t.name: t for t in self.topics}
        names = list(names)
        found = {n: by_name.get(n) or by_name.get(n[1:] if n.startswith("/") else f"/{n}") for n in names}
        missing = [n for n, t in found.items() if t is None]
        if missing:
            raise BagError(f"{self.path}: no topic {', '.join(map(repr, missing))}; topics present: "
                           f"{topic_listing(self.topics)}")
        return tuple(t for n in names if (t := found[n]) is not None)


class RawMessage(NamedTuple):
    """One serialized message: topic, type, log time (ns) and CDR bytes."""

    topic: str
    msgtype: str
    log_time_ns: int
    data: bytes


Payloads = np.ndarray | list[bytes]
"""Serialized messages: an (n, size) uint8 array when all have one size, else a list of bytes."""


class AccelChunk(NamedTuple):
    """Consecutive acceleration samples: header stamps and log times (int64 ns), values (n, 3) m/s^2, and
    the recorded CDR bytes of each (:data:`Payloads`) when the reader was asked for them (else None)."""

    stamps_ns: np.ndarray
    log_times_ns: np.ndarray
    values: np.ndarray
    payloads: Payloads | None = None


# --- opening ---------------------------------------------------------------------------------------------


def _load_metadata(folder: Path) -> dict[str, Any]:
    import yaml

    path = folder / "metadata.yaml"
    try:
        document = yaml.safe_load(path.read_text())
        info = document["rosbag2_bagfile_information"]
        if not isinstance(info, dict):
            raise TypeError("not a mapping")
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise BagError(f"{path}: not a readable rosbag2 metadata file ({type(exc).__name__}: {exc})") from None
    return info


def _qos_list(value: Any) -> tuple[Mapping[str, Any], ...]:
    import yaml

    if isinstance(value, str):  # up to version 8: one YAML string
        value = yaml.safe_load(value) if value.strip() else []
    return tuple(v for v in (value or []) if isinstance(v, Mapping))


_MCAP_MAGIC = b"\x89MCAP0\r\n"


def _starts_like_mcap(path: Path) -> bool:
    try:
        with path.open("rb") as stream:
            return stream.read(len(_MCAP_MAGIC)) == _MCAP_MAGIC
    except OSError:
        return False


def open_bag(path: str | os.PathLike[str], *, salvage: bool = False) -> BagInfo:
    """Describe a rosbag2 bag folder (MCAP or sqlite3) or a bare .mcap file.

    With ``salvage``, an MCAP file without a readable summary is scanned from the start instead.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag (a rosbag2 folder, or a .mcap or .db3 file)")
    if path.is_file():
        if path.suffix == ".db3":
            return _sqlite_info(path, [path], {})
        if path.suffix != ".mcap" and not _starts_like_mcap(path):
            # A damaged .mcap is reported as damaged; any other file is simply not a bag.
            raise BagError(f"{path}: not a bag (neither a rosbag2 folder nor an MCAP or .db3 file)")
        return _mcap_info(path, [path], {}, salvage=salvage)
    if not (path / "metadata.yaml").is_file():
        files = sorted(path.glob("*.mcap"))
        if len(files) == 1:
            return _mcap_info(path, files, {}, salvage=salvage)
        raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml and not exactly one .mcap file)")
    meta = _load_metadata(path)
    storage = str(meta.get("storage_identifier", ""))
    files = [path / str(f) for f in meta.get("relative_file_paths") or []]
    if meta.get("compression_format"):
        raise BagError(f"{path}: file-compressed bag ({meta.get('compression_format')} "
                       f"{meta.get('compression_mode')}) is not supported; decompress it with rosbag2 first")
    missing = [f for f in files if not f.is_file()]
    if missing:
        raise BagError(f"{path}: metadata.yaml lists {missing[0].name}, which is missing")
    if storage == "mcap":
        return _mcap_info(path, files, meta, salvage=salvage)
    if storage == "sqlite3":
        return _sqlite_info(path, files, meta)
    raise BagError(f"{path}: storage {storage!r} is not supported (mcap, sqlite3)")


def _meta_topics(meta: Mapping[str, Any]) -> dict[str, TopicInfo]:
    topics = {}
    for entry in meta.get("topics_with_message_count") or []:
        tm = entry.get("topic_metadata", {})
        topics[str(tm.get("name"))] = TopicInfo(str(tm.get("name")), str(tm.get("type")),
                                                int(entry.get("message_count", 0)),
                                                _qos_list(tm.get("offered_qos_profiles")),
                                                str(tm.get("serialization_format") or "cdr"))
    return topics


def _mcap_summary(file: Path) -> Any:
    from mcap.reader import make_reader

    try:
        with open(file, "rb") as stream:
            summary = make_reader(stream).get_summary()
    except Exception as exc:  # the mcap library raises several unrelated types for damage
        raise BagError(f"{file}: truncated or corrupt MCAP file ({type(exc).__name__}: {exc}); "
                       "salvage (--salvage) reads the messages before the damage") from None
    if summary is None:
        raise BagError(f"{file}: MCAP file has no summary section (truncated or written without one); "
                       "salvage (--salvage) streams it from the start")
    return summary


def _mcap_stream(stream: Any, topics: set[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """(schema, channel, message) in file order, record by record (the part before any damage first)."""
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas: dict[int, Any] = {}
    channels: dict[int, Any] = {}
    for rec in StreamReader(stream, skip_magic=False).records:
        if isinstance(rec, Message):
            channel = channels.get(rec.channel_id)
            if channel is not None and (topics is None or channel.topic in topics):
                yield schemas.get(channel.schema_id), channel, rec
        elif isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            channels[rec.id] = rec


def _mcap_scan(file: Path) -> tuple[dict[str, TopicInfo], int, int, int]:
    """Topics, first and last log time and count of the readable part of a damaged MCAP file."""
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    encodings: dict[str, str] = {}
    start, end, total = None, None, 0
    with open(file, "rb") as stream:
        try:
            for schema, channel, message in _mcap_stream(stream):
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                types[channel.topic] = schema.name if schema is not None else ""
                encodings[channel.topic] = channel.message_encoding
                start = message.log_time if start is None else min(start, message.log_time)
                end = message.log_time if end is None else max(end, message.log_time)
                total += 1
        except Exception:  # the damage itself is reported when messages are read
            pass
    topics = {name: TopicInfo(name, types[name], n, (), encodings[name]) for name, n in counts.items()}
    return topics, int(start or 0), int(end or 0), total


def _mcap_info(path: Path, files: list[Path], meta: Mapping[str, Any], *, salvage: bool) -> BagInfo:
    from_meta = _meta_topics(meta)
    topics: dict[str, TopicInfo] = {}
    start, end, count = None, None, 0
    metadata: dict[str, dict[str, str]] = {}
    for file in files:
        try:
            summary = _mcap_summary(file)
        except BagError:
            if from_meta:
                continue  # metadata.yaml still describes the bag; reading reports the damage
            if not salvage:
                raise
            scanned, first, last, n = _mcap_scan(file)
            topics.update(scanned)
            if n:
                start = first if start is None else min(start, first)
                end = last if end is None else max(end, last)
                count += n
            continue
        stats = summary.statistics
        for cid, ch in summary.channels.items():
            schema = summary.schemas.get(ch.schema_id)
            n = stats.channel_message_counts.get(cid, 0) if stats else 0
            old = topics.get(ch.topic)
            qos = from_meta[ch.topic].offered_qos if ch.topic in from_meta else _qos_list(
                ch.metadata.get("offered_qos_profiles", ""))
            topics[ch.topic] = TopicInfo(ch.topic, schema.name if schema else "", n + (old.message_count if old else 0),
                                         qos, ch.message_encoding)
        if stats and stats.message_count:
            start = stats.message_start_time if start is None else min(start, stats.message_start_time)
            end = stats.message_end_time if end is None else max(end, stats.message_end_time)
            count += stats.message_count
        metadata.update(_mcap_metadata(file))
    if not topics:
        topics = from_meta
        count = int(meta.get("message_count", 0))
    if start is None and meta:
        start = int(meta.get("starting_time", {}).get("nanoseconds_since_epoch", 0))
        end = start + int(meta.get("duration", {}).get("nanoseconds", 0))
    return BagInfo(path, "mcap", tuple(files), tuple(topics.values()), int(start or 0), int(end or 0), count,
                   dict(meta.get("custom_data") or {}), metadata)


def _mcap_metadata(file: Path) -> dict[str, dict[str, str]]:
    from mcap.reader import make_reader

    try:
        with open(file, "rb") as stream:
            return {m.name: dict(m.metadata) for m in make_reader(stream).iter_metadata()}
    except Exception:  # metadata is optional; damage is reported when messages are read
        return {}


def _sqlite_info(path: Path, files: list[Path], meta: Mapping[str, Any]) -> BagInfo:
    from_meta = _meta_topics(meta)
    topics: dict[str, TopicInfo] = {}
    start, end, count = None, None, 0
    for file in files:
        try:
            with sqlite3.connect(f"file:{file}?mode=ro", uri=True) as db:
                rows = db.execute("SELECT t.name, t.type, t.serialization_format, COUNT(m.id), MIN(m.timestamp), "
                                  "MAX(m.timestamp) "
                                  "FROM topics t LEFT JOIN messages m ON m.topic_id = t.id GROUP BY t.id").fetchall()
        except sqlite3.DatabaseError as exc:
            raise BagError(f"{file}: not a readable rosbag2 sqlite3 file ({exc})") from None
        for name, msgtype, encoding, n, first, last in rows:
            old = topics.get(name)
            qos = from_meta[name].offered_qos if name in from_meta else ()
            topics[name] = TopicInfo(name, msgtype, int(n) + (old.message_count if old else 0), qos, encoding or "cdr")
            count += int(n)
            if first is not None:
                start = first if start is None else min(start, first)
                end = last if end is None else max(end, last)
    return BagInfo(path, "sqlite3", tuple(files), tuple(topics.values()), int(start or 0), int(end or 0), count,
                   dict(meta.get("custom_data") or {}), {})


# --- messages --------------------------------------------------------------------------------------------


def iter_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *, salvage: bool = False,
                  problems: list[str] | None = None, info: BagInfo | None = None) -> Iterator[RawMessage]:
    """Serialized messages of ``topics`` (all when None) in file order (time order for rosbag2 bags).

    With ``salvage``, damage ends the iteration instead of raising and a line is appended to ``problems``.
    """
    info = open_bag(path, salvage=salvage) if info is None else info
    wanted = None if topics is None else {info.topic(t).name for t in topics}
    types = {t.name: t.msgtype for t in info.topics}
    for file in info.files:
        if info.storage == "sqlite3":
            yield from _sqlite_messages(file, wanted)
            continue
        try:
            yield from _mcap_messages(file, wanted, types, salvage=salvage, problems=problems)
        except BagError:
            if not salvage:
                raise
            return


class _Unindexed(BagError):
    """An MCAP file that is valid but has no chunk indexes: read it by streaming instead."""


def mcap_chunks(file: Path, wanted: set[str] | None, *, salvage: bool = False,
                problems: list[str] | None = None) -> Iterator[tuple[Mapping[int, tuple[str, str]], ChunkMessages]]:
    """Chunks of an indexed MCAP file with the messages of the ``wanted`` topics (all when None).

    Yields (channel id -> (topic, type), ChunkMessages). A damaged chunk raises BagError, or with
    ``salvage`` is skipped with a line in ``problems``. Raises BagError when the file has no summary.
    """
    summary = _mcap_summary(file)
    names = {cid: (ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
             for cid, ch in summary.channels.items()}
    ids = None if wanted is None else {cid for cid, (topic, _) in names.items() if topic in wanted}
    with open(file, "rb") as stream:
        if not summary.chunk_indexes and (summary.statistics is None or summary.statistics.message_count):
            raise _Unindexed(f"{file}: MCAP file without chunk indexes")
        for chunk in iter_chunks(stream, summary, ids, file, problems=problems if salvage else None):
            yield names, chunk


def _mcap_messages(file: Path, wanted: set[str] | None, types: Mapping[str, str], *, salvage: bool,
                   problems: list[str] | None) -> Iterator[RawMessage]:
    count, last_ns = 0, None
    try:
        try:
            for names, chunk in mcap_chunks(file, wanted, salvage=salvage, problems=problems):
                for k in range(chunk.channel.shape[0]):
                    topic, msgtype = names[int(chunk.channel[k])]
                    last_ns = int(chunk.log_time[k])
                    yield RawMessage(topic, msgtype or types.get(topic, ""), last_ns, chunk.payload(k))
                    count += 1
            return
        except _Unindexed:
            pass
        except BagError:
            if not salvage or count:
                raise
        with open(file, "rb") as stream:  # unindexed, or salvage without a readable summary: stream it
            for schema, channel, message in _mcap_stream(stream, wanted):
                msgtype = schema.name if schema is not None else types.get(channel.topic, "")
                yield RawMessage(channel.topic, msgtype, message.log_time, message.data)
                count += 1
                last_ns = message.log_time
    except BagError as exc:
        if not salvage:
            raise
        if problems is not None:
            problems.append(f"{exc}; the rest of the file was skipped")
    except Exception as exc:  # the mcap library raises several unrelated types for damage
        where = f"after {count} messages" + (f" (log time {last_ns} ns)" if last_ns is not None else "")
        text = f"{file}: truncated or corrupt MCAP data {where} ({type(exc).__name__}: {exc})"
        if not salvage:
            raise BagError(text + "; salvage (--salvage) processes what can be read") from None
        if problems is not None:
            problems.append(text + "; the rest of the file was skipped")


def _sqlite_messages(file: Path, wanted: set[str] | None) -> Iterator[RawMessage]:
    try:
        db = sqlite3.connect(f"file:{file}?mode=ro", uri=True)
        try:
            ids = {row[0]: (row[1], row[2]) for row in db.execute("SELECT id, name, type FROM topics")}
            cursor = db.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
            while rows := cursor.fetchmany(10_000):
                for topic_id, stamp, data in rows:
                    name, msgtype = ids.get(topic_id, ("", ""))
                    if wanted is None or name in wanted:
                        yield RawMessage(name, msgtype, int(stamp), bytes(data))
        finally:
            db.close()
    except sqlite3.DatabaseError as exc:
        raise BagError(f"{file}: not a readable rosbag2 sqlite3 file ({exc})") from None


# --- acceleration ----------------------------------------------------------------------------------------


def _join_payloads(parts: list[Payloads | None]) -> Payloads | None:
    present = [p for p in parts if p is not None]
    if len(present) < len(parts):
        return None
    present = [p for p in present if len(p)] or present[:1]  # an empty rest does not force the list form
    arrays = [p for p in present if isinstance(p, np.ndarray)]
    if len(arrays) == len(present) and len({a.shape[1] for a in arrays}) == 1:
        return np.concatenate(arrays)
    joined: list[bytes] = []
    for p in present:
        joined.extend([row.tobytes() for row in p] if isinstance(p, np.ndarray) else p)
    return joined


def _join(parts: list[AccelChunk]) -> AccelChunk:
    if len(parts) == 1:
        return parts[0]
    return AccelChunk(np.concatenate([p.stamps_ns for p in parts]), np.concatenate([p.log_times_ns for p in parts]),
                      np.concatenate([p.values for p in parts]), _join_payloads([p.payloads for p in parts]))


def _slice(chunk: AccelChunk, start: int, stop: int | None) -> AccelChunk:
    payloads = chunk.payloads
    return AccelChunk(chunk.stamps_ns[start:stop], chunk.log_times_ns[start:stop], chunk.values[start:stop],
                      None if payloads is None else payloads[start:stop])


def _batch_payloads(batch: list[RawMessage]) -> Payloads:
    if len({len(m.data) for m in batch}) == 1:
        return np.frombuffer(b"".join(m.data for m in batch), np.uint8).reshape(len(batch), -1)
    return [m.data for m in batch]


class AccelerationReader:
    """Iterates :class:`AccelChunk` of up to ``chunk_size`` samples from an acceleration topic of a bag.

    ``payloads``: also give each sample's recorded CDR bytes (``AccelChunk.payloads``), taken from the same
    decompressed chunk as the values (an offline processor copies the input topic to its output bag).
    """

    def __init__(self, path: str | os.PathLike[str], topic: str, *, chunk_size: int = 10_000,
                 salvage: bool = False, payloads: bool = False) -> None:
        self.info = open_bag(path, salvage=salvage)
        self.topic = self.info.topic(topic)
        if self.topic.msgtype not in ACCELERATION_FIELDS:
            raise BagError(f"{self.info.path}: topic {self.topic.name} has type {self.topic.msgtype}, which is not "
                           f"read as acceleration (supported: {', '.join(ACCELERATION_FIELDS)})")
        if chunk_size < 1:
            raise BagError(f"chunk_size {chunk_size}: must be at least 1")
        self.chunk_size = int(chunk_size)
        self.salvage = salvage
        self.payloads = payloads
        self.problems: list[str] = []
        self._store = cdr.typestore()
        self._layouts: dict[int, cdr.CdrLayout | None] = {}

    def __iter__(self) -> Iterator[AccelChunk]:
        parts: list[AccelChunk] = []
        held = 0
        for part in self._decoded_parts():
            parts.append(part)
            held += part.stamps_ns.shape[0]
            while held >= self.chunk_size:
                joined = _join(parts)
                yield _slice(joined, 0, self.chunk_size)
                rest = _slice(joined, self.chunk_size, None)
                parts, held = [rest], rest.stamps_ns.shape[0]
        if held:
            yield _join(parts)

    def _decoded_parts(self) -> Iterator[AccelChunk]:
        """Decoded samples in file order, one piece per MCAP chunk (or per 10000 messages otherwise)."""
        wanted = {self.topic.name}
        types = {t.name: t.msgtype for t in self.info.topics}
        for file in self.info.files:
            if self.info.storage == "mcap":
                try:
                    for _, chunk in mcap_chunks(file, wanted, salvage=self.salvage, problems=self.problems):
                        if chunk.channel.shape[0]:
                            yield self._decode_chunk(chunk)
                    continue
                except _Unindexed:
                    pass  # valid but without chunk indexes: streamed below
                except BagError:
                    if not self.salvage:
                        raise  # (with salvage, a file without a readable summary is streamed below)
                messages = _mcap_messages(file, wanted, types, salvage=self.salvage, problems=self.problems)
            else:
                messages = _sqlite_messages(file, wanted)
            batch: list[RawMessage] = []
            for message in messages:
                batch.append(message)
                if len(batch) >= 10_000:
                    yield self._decode(batch)
                    batch = []
            if batch:
                yield self._decode(batch)

    def _decode_chunk(self, chunk: ChunkMessages) -> AccelChunk:
        n = chunk.channel.shape[0]
        stamps, values = np.empty(n, np.int64), np.empty((n, 3))
        vector = ACCELERATION_FIELDS[self.topic.msgtype]
        records = chunk.records
        # Little-endian CDR with a plain header: one layout per (size, frame_id length).
        head = np.zeros((n, 16), np.uint8)
        ok = chunk.size >= 16
        head[ok] = records[chunk.start[ok][:, None] + np.arange(16)]
        little = ok & (head[:, 0] == 0) & (head[:, 1] == 1)
        frame = np.ascontiguousarray(head[:, 12:16]).view("<u4")[:, 0].astype(np.int64) - 1
        keys = np.where(little, chunk.size * 65536 + np.clip(frame, 0, 65535), -1)
        for key in np.unique(keys).tolist():
            rows = np.flatnonzero(keys == key)
            size, frame_length = divmod(int(key), 65536) if key >= 0 else (-1, -1)
            layout = self._layout(frame_length) if key >= 0 else None
            if layout is None or layout.size != size:
                for k in rows.tolist():
                    stamps[k], values[k] = self._slow(RawMessage(self.topic.name, self.topic.msgtype,
                                                                 int(chunk.log_time[k]), chunk.payload(k)))
                continue
            raw = chunk.rows(rows, size)
            cols = cdr.decode(layout, raw, [f"{vector}.x", f"{vector}.y", f"{vector}.z"])
            stamps[rows] = cdr.stamps_ns(layout, raw)
            values[rows] = np.column_stack([cols[f"{vector}.{a}"] for a in "xyz"])
        payloads: Payloads | None = None
        if self.payloads:
            sizes = chunk.size
            if bool(np.all(sizes == sizes[0])):
                payloads = np.array(chunk.rows(np.arange(n), int(sizes[0])))  # a copy: frees the chunk's buffer
            else:
                payloads = [chunk.payload(k) for k in range(n)]
        return AccelChunk(stamps, chunk.log_time.astype(np.int64), values, payloads)

    def _slow(self, message: RawMessage) -> tuple[int, tuple[float, float, float]]:
        msg = self._deserialize(message)
        vec = msg
        for part in ACCELERATION_FIELDS[self.topic.msgtype].split("."):
            vec = getattr(vec, part)
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, (vec.x, vec.y, vec.z)

    def _layout(self, frame_length: int) -> cdr.CdrLayout:
        if frame_length not in self._layouts:
            self._layouts[frame_length] = cdr.fixed_layout(self.topic.msgtype, {"header.frame_id": "x" * frame_length},
                                                           store=self._store)
        layout = self._layouts[frame_length]
        assert layout is not None
        return layout

    def _decode(self, batch: list[RawMessage]) -> AccelChunk:
        n = len(batch)
        stamps, values = np.empty(n, np.int64), np.empty((n, 3))
        log_times = np.fromiter((m.log_time_ns for m in batch), np.int64, n)
        vector = ACCELERATION_FIELDS[self.topic.msgtype]
        groups: dict[tuple[int, int], list[int]] = {}
        for k, m in enumerate(batch):
            data = m.data
            # Little-endian CDR with a plain header: group by (size, frame_id length) for one layout each.
            if len(data) >= 16 and data[0] == 0 and data[1] == 1:
                groups.setdefault((len(data), int.from_bytes(data[12:16], "little") - 1), []).append(k)
            else:
                groups.setdefault((-1, k), []).append(k)
        for (size, frame_length), rows in groups.items():
            layout = self._layout(frame_length) if size >= 0 and frame_length >= 0 else None
            if layout is None or layout.size != size:
                for k in rows:
                    msg = self._deserialize(batch[k])
                    vec = msg
                    for part in vector.split("."):
                        vec = getattr(vec, part)
                    stamps[k] = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                    values[k] = (vec.x, vec.y, vec.z)
                continue
            raw = np.frombuffer(b"".join(batch[k].data for k in rows), np.uint8).reshape(len(rows), size)
            cols = cdr.decode(layout, raw, [f"{vector}.x", f"{vector}.y", f"{vector}.z"])
            stamps[rows] = cdr.stamps_ns(layout, raw)
            values[rows] = np.column_stack([cols[f"{vector}.{a}"] for a in "xyz"])
        return AccelChunk(stamps, log_times, values, _batch_payloads(batch) if self.payloads else None)

    def _deserialize(self, message: RawMessage) -> Any:
        try:
            return self._store.deserialize_cdr(message.data, self.topic.msgtype)
        except Exception as exc:  # rosbags raises several types for malformed bytes
            raise BagError(f"{self.info.path}: topic {self.topic.name}: message at log time {message.log_time_ns} ns "
                           f"is not a valid {self.topic.msgtype} ({type(exc).__name__}: {exc})") from None


# --- listing, checks and log-time order (replay) ---------------------------------------------------------


def topic_listing(topics: Iterable[TopicInfo]) -> str:
    """The topics as ``name (type, N messages)`` sorted by name, for messages that list what a bag holds."""
    items = [f"{t.name} ({t.msgtype}, {t.message_count} messages)" for t in sorted(topics, key=lambda t: t.name)]
    return ", ".join(items) if items else "no topics"


def check_readable(info: BagInfo) -> None:
    """Raise BagError naming the first MCAP file of the bag whose summary cannot be read (truncated or corrupt).

    :func:`open_bag` describes a rosbag2 folder from its metadata.yaml even when a file is damaged (the
    damage is reported when messages are read); a tool that should refuse before it starts calls this.
    """
    if info.storage == "mcap":
        for file in info.files:
            _mcap_summary(file)


def iter_messages_in_log_order(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
                               start_ns: int | None = None, stop_ns: int | None = None, salvage: bool = False,
                               problems: list[str] | None = None, info: BagInfo | None = None
                               ) -> Iterator[RawMessage]:
    """Serialized messages of ``topics`` (all when None) with start_ns <= log time < stop_ns, in log-time order.

    Files are read one after the other (rosbag2 splits a recording into files in time order). In an
    indexed MCAP file the chunks overlapping the window are read and merged by log time (chunks whose
    times overlap are read together, so a file written out of order still comes out in order; equal
    times keep file order); sqlite3 files are read ordered by timestamp. An MCAP file without chunk
    indexes, or a damaged one with ``salvage``, is streamed in file order. Damage raises BagError naming
    the file, or with ``salvage`` skips what is lost and appends a line to ``problems``.
    """
    info = open_bag(path, salvage=salvage) if info is None else info
    wanted = None if topics is None else {t.name for t in info.require(topics)}
    low = -(2**63) if start_ns is None else start_ns
    high = 2**63 - 1 if stop_ns is None else stop_ns
    types = {t.name: t.msgtype for t in info.topics}
    for file in info.files:
        if info.storage == "mcap":
            merged = _merged_mcap(file, wanted, types, low, high, salvage=salvage, problems=problems)
            if merged is not None:
                yield from merged
                continue
            messages = _mcap_messages(file, wanted, types, salvage=salvage, problems=problems)
        else:
            messages = _sqlite_messages(file, wanted)
        yield from (m for m in messages if low <= m.log_time_ns < high)


def _merged_mcap(file: Path, wanted: set[str] | None, types: Mapping[str, str], low: int, high: int, *,
                 salvage: bool, problems: list[str] | None) -> Iterator[RawMessage] | None:
    """The window's messages of an indexed MCAP file in log-time order; None when it must be streamed."""
    import copy

    try:
        summary = _mcap_summary(file)
    except BagError:
        if not salvage:
            raise
        return None
    if not summary.chunk_indexes:
        return None if summary.statistics is None or summary.statistics.message_count else iter(())
    names = {cid: (ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
             for cid, ch in summary.channels.items()}
    ids = None if wanted is None else {cid for cid, (topic, _) in names.items() if topic in wanted}
    indexes = sorted((ci for ci in summary.chunk_indexes if ci.message_start_time < high and ci.message_end_time >= low
                      and (ids is None or not ci.message_index_offsets or ids & ci.message_index_offsets.keys())),
                     key=lambda ci: (ci.message_start_time, ci.chunk_start_offset))
    groups: list[list[Any]] = []
    group_end = 0
    for ci in indexes:  # chunks whose time ranges overlap are merged together
        if groups and ci.message_start_time <= group_end:
            groups[-1].append(ci)
            group_end = max(group_end, ci.message_end_time)
        else:
            groups.append([ci])
            group_end = ci.message_end_time

    def read(stream: Any, group: list[Any]) -> list[ChunkMessages]:
        part = copy.copy(summary)  # the summary with only this group's chunks
        part.chunk_indexes = group
        try:
            return list(iter_chunks(stream, part, ids, file, problems=problems if salvage else None))
        except BagError:
            raise
        except Exception as exc:  # struct / index errors from damaged records
            text = f"{file}: corrupt MCAP chunk data ({type(exc).__name__}: {exc})"
            if not salvage:
                raise BagError(text + "; salvage (--salvage) processes what can be read") from None
            if problems is not None:
                problems.append(text + "; skipped the chunk's messages")
            return []

    def merged() -> Iterator[RawMessage]:
        with open(file, "rb") as stream:
            for group in groups:
                chunks = read(stream, group)
                if not chunks:
                    continue
                times = np.concatenate([c.log_time for c in chunks])
                which = np.concatenate([np.full(c.log_time.shape[0], j) for j, c in enumerate(chunks)])
                row = np.concatenate([np.arange(c.log_time.shape[0]) for c in chunks])
                order = np.argsort(times, kind="stable")
                order = order[(times[order] >= low) & (times[order] < high)]
                for j, k in zip(which[order].tolist(), row[order].tolist(), strict=True):
                    chunk = chunks[j]
                    topic, msgtype = names[int(chunk.channel[k])]
                    yield RawMessage(topic, msgtype or types.get(topic, ""), int(chunk.log_time[k]), chunk.payload(k))

    return merged()
