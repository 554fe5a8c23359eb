"""Opening rosbag2 bags (MCAP or sqlite3 storage) and bare .mcap files, without ROS: what a bag holds.

API::

    from seated_occupant.io.bag_reader import open_bag, check_readable, check_intact, topic_listing

    info = open_bag("road_bag")          # BagInfo: path, storage, files, topics (name, type, count, QoS),
                                         # start/end times, custom_data and MCAP metadata records
    info.require(["/imu", "/speed"])     # TopicInfo each; the error names every one missing, with
                                         # topic_listing(info.topics): "name (type, N messages), ..."
    check_readable(info)                 # replay: refuse a damaged MCAP file before anything is published
    check_intact(info, deep=False)       # bag_info: summary CRC, chunk headers, message indexes (deep: chunks)

- The messages themselves: :mod:`.bag_messages` (raw CDR messages in file or log-time order, MCAP chunks
  as arrays) and :mod:`.accel_reader` (acceleration topics decoded into numpy chunks).
- Errors (:class:`BagError`) name the bag or file. A rosbag2 folder is described from its metadata.yaml
  and the MCAP summaries (or the sqlite3 tables); an MCAP file without a readable summary is an error,
  or with ``salvage=True`` is scanned from the start for what can be read.
- Topic names may be given with or without the leading ``/``. Every bag tool (process, bag_info, fleet,
  replay, analyze identify) opens bags through this module.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.errors import BagError
from seated_occupant.io.bag_metadata import BagMetadata, parse_offered_qos, read_metadata
from seated_occupant.io.mcap_index import read_summary, seeking_reader, stream_messages

if TYPE_CHECKING:
    import os
    from collections.abc import Iterable, Mapping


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
    source: str = ""  # where topics, counts and times come from: "the MCAP summary", "metadata.yaml", ...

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


# --- opening ---------------------------------------------------------------------------------------------


# Any: rosbags/mcap objects and decoded messages are untyped
def _qos_list(value: Any) -> tuple[Mapping[str, Any], ...]:
    """An MCAP channel's ``offered_qos_profiles`` metadata (a YAML string); () when it is not readable."""
    try:
        return parse_offered_qos(value, where="")
    except BagError:  # QoS is descriptive here: a bad string leaves the topic's profiles unknown
        return ()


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
            return _sqlite_info(path, [path], None)
        if path.suffix != ".mcap" and not _starts_like_mcap(path):
            # A damaged .mcap is reported as damaged; any other file is simply not a bag.
            raise BagError(f"{path}: not a bag (neither a rosbag2 folder nor an MCAP or .db3 file)")
        return _mcap_info(path, [path], None, salvage=salvage)
    if not (path / "metadata.yaml").is_file():
        files = sorted(path.glob("*.mcap"))
        if len(files) == 1:
            return _mcap_info(path, files, None, salvage=salvage)
        raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml and not exactly one .mcap file)")
    meta = read_metadata(path / "metadata.yaml")
    files = [path / f for f in meta.relative_files]
    if meta.compression_format:
        raise BagError(f"{path}: file-compressed bag ({meta.compression_format} {meta.compression_mode}) is not "
                       "supported; decompress it with rosbag2 first")
    missing = [f for f in files if not f.is_file()]
    if missing:
        raise BagError(f"{path}: metadata.yaml lists {missing[0].name}, which is missing")
    if meta.storage == "mcap":
        return _mcap_info(path, files, meta, salvage=salvage)
    if meta.storage == "sqlite3":
        return _sqlite_info(path, files, meta)
    raise BagError(f"{path}: storage {meta.storage!r} is not supported (mcap, sqlite3)")


def _meta_topics(meta: BagMetadata | None) -> dict[str, TopicInfo]:
    if meta is None:
        return {}
    return {t.name: TopicInfo(t.name, t.msgtype, t.message_count, t.offered_qos, t.serialization_format)
            for t in meta.topics}


def _mcap_scan(file: Path) -> tuple[dict[str, TopicInfo], int, int, int]:
    """Topics, first and last log time and count of the readable part of a damaged MCAP file."""
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    encodings: dict[str, str] = {}
    start, end, total = None, None, 0
    with open(file, "rb") as stream:
        try:
            for schema, channel, message in stream_messages(stream):
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                types[channel.topic] = schema.name if schema is not None else ""
                encodings[channel.topic] = channel.message_encoding
                start = message.log_time if start is None else min(start, message.log_time)
                end = message.log_time if end is None else max(end, message.log_time)
                total += 1
        except Exception:  # noqa: BLE001 - the damage itself is reported when messages are read
            pass
    topics = {name: TopicInfo(name, types[name], n, (), encodings[name]) for name, n in counts.items()}
    return topics, int(start or 0), int(end or 0), total


def _mcap_info(path: Path, files: list[Path], meta: BagMetadata | None, *, salvage: bool) -> BagInfo:
    from_meta = _meta_topics(meta)
    topics: dict[str, TopicInfo] = {}
    start, end, count = None, None, 0
    metadata: dict[str, dict[str, str]] = {}
    sources = set()
    for file in files:
        try:
            summary = read_summary(file)
        except BagError:
            if from_meta:
                continue  # metadata.yaml still describes the bag; reading reports the damage
            if not salvage:
                raise
            sources.add("a scan of the readable part")
            scanned, first, last, n = _mcap_scan(file)
            topics.update(scanned)
            if n:
                start = first if start is None else min(start, first)
                end = last if end is None else max(end, last)
                count += n
            continue
        sources.add("the MCAP summary")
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
    if not topics and meta is not None:
        topics, count = from_meta, meta.message_count
        sources = {"metadata.yaml"}
    if start is None and meta is not None:
        start, end = meta.start_ns, meta.start_ns + meta.duration_ns
    return BagInfo(path, "mcap", tuple(files), tuple(topics.values()), int(start or 0), int(end or 0), count,
                   dict(meta.custom_data) if meta else {}, metadata, " and ".join(sorted(sources)))


def _mcap_metadata(file: Path) -> dict[str, dict[str, str]]:
    try:
        with open(file, "rb") as stream:
            return {m.name: dict(m.metadata) for m in seeking_reader(stream).iter_metadata()}
    except Exception:  # noqa: BLE001 - metadata is optional; damage is reported when messages are read
        return {}


def _sqlite_info(path: Path, files: list[Path], meta: BagMetadata | None) -> BagInfo:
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
                   dict(meta.custom_data) if meta else {}, {}, "the sqlite3 tables")


# --- listing and checks ----------------------------------------------------------------------------------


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
            read_summary(file)


def check_intact(info: BagInfo, *, deep: bool = False) -> None:
    """Raise BagError ("truncated or corrupt", naming the file) for the first damaged file of the bag.

    MCAP: :func:`.mcap_index.check_file`: the summary and its CRC, every chunk header and message index
    against the chunk indexes and the statistics (cheap: no decompression); with ``deep`` also every
    chunk's content (CRC where computed, index entries against the records) and the data-section CRC.
    sqlite3: with ``deep``, SQLite's own ``quick_check``.
    """
    from seated_occupant.io.mcap_index import check_file

    for file in info.files:
        if info.storage == "mcap":
            check_file(file, deep=deep)
        elif deep:
            try:
                with sqlite3.connect(f"file:{file}?mode=ro", uri=True) as db:
                    verdict = db.execute("PRAGMA quick_check").fetchone()[0]
            except sqlite3.DatabaseError as exc:
                verdict = str(exc)
            if verdict != "ok":
                raise BagError(f"{file}: corrupt sqlite3 file ({verdict})")
