"""Raw messages of rosbag2 bags and bare .mcap files, without ROS: serialized CDR bytes, streamed.

API::

    from seated_occupant.io.bag_messages import iter_messages, iter_messages_in_log_order, mcap_chunks

    for message in iter_messages("road_bag", topics=["/imu"]):   # RawMessage(topic, msgtype, log_time_ns, data)
        ...                              # file order (time order for rosbag2 bags)
    for message in iter_messages_in_log_order("road_bag", ["/imu"], start_ns=t0, stop_ns=t1):
        ...                              # log-time order over [t0, t1), chunks outside skipped (replay)
    for names, chunk in mcap_chunks(info.files[0], {"/imu"}):    # array access, one MCAP chunk at a time:
        chunk.channel, chunk.log_time, chunk.rows(selection, size)  # channel id -> (topic, type) in names
    for message in file_messages(file, info.storage, {"/imu"}, types):  # one file, streamed (any storage)
        ...

- ``path`` is anything :func:`.bag_reader.open_bag` opens; pass ``info=`` to reuse an opened bag. Topic
  names may be given with or without the leading ``/``.
- Errors (:class:`BagError`) name the file: a truncated or corrupt file says so, and with ``salvage=True``
  the messages before the damage are yielded and a line is appended to ``problems`` saying what was lost.
- An MCAP file without chunk indexes (:class:`UnindexedMcap` from :func:`mcap_chunks`), or without a
  readable summary under salvage, is streamed record by record.
"""

from __future__ import annotations

import sqlite3
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant.errors import BagError
from seated_occupant.io.bag_reader import BagInfo, open_bag
from seated_occupant.io.mcap_index import ChunkMessages, iter_chunks, read_summary, stream_messages

if TYPE_CHECKING:
    import os
    from collections.abc import Iterable, Iterator, Mapping
    from pathlib import Path


class RawMessage(NamedTuple):
    """One serialized message: topic, type, log time (ns) and CDR bytes."""

    topic: str
    msgtype: str
    log_time_ns: int
    data: bytes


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


class UnindexedMcap(BagError):
    """An MCAP file that is valid but has no chunk indexes: read it by streaming instead."""


def mcap_chunks(file: Path, wanted: set[str] | None, *, salvage: bool = False,
                problems: list[str] | None = None) -> Iterator[tuple[Mapping[int, tuple[str, str]], ChunkMessages]]:
    """Chunks of an indexed MCAP file with the messages of the ``wanted`` topics (all when None).

    Yields (channel id -> (topic, type), ChunkMessages). A damaged chunk raises BagError, or with
    ``salvage`` is skipped with a line in ``problems``. Raises BagError when the file has no summary.
    """
    summary = read_summary(file)
    names = {cid: (ch.topic, summary.schemas[ch.schema_id].name if ch.schema_id in summary.schemas else "")
             for cid, ch in summary.channels.items()}
    ids = None if wanted is None else {cid for cid, (topic, _) in names.items() if topic in wanted}
    with open(file, "rb") as stream:
        if not summary.chunk_indexes and (summary.statistics is None or summary.statistics.message_count):
            raise UnindexedMcap(f"{file}: MCAP file without chunk indexes")
        for chunk in iter_chunks(stream, summary, ids, file, problems=problems if salvage else None):
            yield names, chunk


def file_messages(file: Path, storage: str, wanted: set[str] | None, types: Mapping[str, str], *,
                  salvage: bool = False, problems: list[str] | None = None) -> Iterator[RawMessage]:
    """Serialized messages of ``wanted`` (all when None) from one file of a bag, streamed in stored order.

    ``storage`` is the bag's (``mcap`` or ``sqlite3``, ordered by timestamp); ``types`` (topic -> type)
    names the type of MCAP channels without a schema. MCAP damage raises BagError, or with ``salvage``
    ends the file with a line in ``problems``.
    """
    if storage == "sqlite3":
        return _sqlite_messages(file, wanted)
    return _mcap_messages(file, wanted, types, salvage=salvage, problems=problems)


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
        except UnindexedMcap:
            pass
        except BagError:
            if not salvage or count:
                raise
        with open(file, "rb") as stream:  # unindexed, or salvage without a readable summary: stream it
            for schema, channel, message in stream_messages(stream, wanted):
                msgtype = schema.name if schema is not None else types.get(channel.topic, "")
                yield RawMessage(channel.topic, msgtype, message.log_time, message.data)
                count += 1
                last_ns = message.log_time
    except BagError as exc:
        if not salvage:
            raise
        if problems is not None:
            problems.append(f"{exc}; the rest of the file was skipped")
    except Exception as exc:  # noqa: BLE001 - the mcap library raises several unrelated types for damage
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


# --- log-time order (replay) -----------------------------------------------------------------------------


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
        messages = file_messages(file, info.storage, wanted, types, salvage=salvage, problems=problems)
        yield from (m for m in messages if low <= m.log_time_ns < high)


def _merged_mcap(file: Path, wanted: set[str] | None, types: Mapping[str, str], low: int, high: int, *,
                 salvage: bool, problems: list[str] | None) -> Iterator[RawMessage] | None:
    """The window's messages of an indexed MCAP file in log-time order; None when it must be streamed."""
    import copy

    try:
        summary = read_summary(file)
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

    # Any: rosbags/mcap objects and decoded messages are untyped
    def read(stream: Any, group: list[Any]) -> list[ChunkMessages]:
        part = copy.copy(summary)  # the summary with only this group's chunks
        part.chunk_indexes = group
        try:
            return list(iter_chunks(stream, part, ids, file, problems=problems if salvage else None))
        except BagError:
            raise
        except Exception as exc:  # noqa: BLE001 - struct / index errors from damaged records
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
