"""Acceleration topics of rosbag2 bags and bare .mcap files read into numpy chunks, without ROS.

API::

    from seated_occupant.io.accel_reader import AccelerationReader, ACCELERATION_FIELDS

    reader = AccelerationReader("road_bag", "/imu", chunk_size=10_000, salvage=False)
    reader.info, reader.topic            # the opened bag (BagInfo) and the topic read (TopicInfo)
    for chunk in reader:                 # AccelChunk(stamps_ns, log_times_ns, values, payloads)
        chunk.stamps_ns                  # (n,) int64 header stamps, ns
        chunk.values                     # (n, 3) float64 x, y, z acceleration, m/s^2, as recorded
        chunk.payloads                   # with payloads=True: the recorded CDR bytes, (n, size) uint8 when
                                         # all have one size, else a list of bytes (None otherwise)
        chunk.angular                    # with angular=True: (n, 3) the angular vector (ANGULAR_FIELDS: an
                                         # Imu's angular_velocity rad/s, accel.angular rad/s^2), else None
    reader.problems                      # what salvage skipped (empty when the file was whole)

- Acceleration topics (:data:`ACCELERATION_FIELDS`): ``sensor_msgs/msg/Imu`` (``linear_acceleration``),
  ``geometry_msgs/msg/AccelStamped`` and ``geometry_msgs/msg/AccelWithCovarianceStamped``
  (``accel.linear``). Messages are decoded by the codec's input decoder (the node's too,
  :class:`seated_occupant.codec.acceleration.AccelerationDecoder`: the vectorised CDR layout, any frame_id),
  one indexed MCAP chunk at a time (:func:`.bag_messages.mcap_chunks`), falling back to rosbags for
  anything else.
- Errors (:class:`BagError`) name the bag or file: a missing topic lists the topics and types present;
  an unsupported type lists the supported ones; a truncated or corrupt file says so, and with
  ``salvage=True`` the messages before the damage are yielded and ``problems`` says what was lost.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant.codec import cdr
from seated_occupant.codec.acceleration import ACCELERATION_FIELDS, ANGULAR_FIELDS, MAX_FRAME_ID, AccelerationDecoder
from seated_occupant.errors import BagError
from seated_occupant.io.bag_messages import RawMessage, UnindexedMcap, file_messages, mcap_chunks
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.io.mcap_index import ChunkMessages

if TYPE_CHECKING:
    import os
    from collections.abc import Iterator, Sequence

    from seated_occupant.io.bag_reader import BagInfo

__all__ = ["ACCELERATION_FIELDS", "AccelChunk", "AccelerationReader", "Payloads", "read_together"]

Payloads = np.ndarray | list[bytes]
"""Serialized messages: an (n, size) uint8 array when all have one size, else a list of bytes."""


class AccelChunk(NamedTuple):
    """Consecutive acceleration samples: header stamps and log times (int64 ns), values (n, 3) m/s^2, and
    the recorded CDR bytes of each (:data:`Payloads`) and the angular vectors (n, 3) when the reader was asked
    for them (else None)."""

    stamps_ns: np.ndarray
    log_times_ns: np.ndarray
    values: np.ndarray
    payloads: Payloads | None = None
    angular: np.ndarray | None = None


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
    turns = [p.angular for p in parts if p.angular is not None]
    angular = np.concatenate(turns) if len(turns) == len(parts) else None
    return AccelChunk(np.concatenate([p.stamps_ns for p in parts]), np.concatenate([p.log_times_ns for p in parts]),
                      np.concatenate([p.values for p in parts]), _join_payloads([p.payloads for p in parts]), angular)


def _slice(chunk: AccelChunk, start: int, stop: int | None) -> AccelChunk:
    payloads = chunk.payloads
    return AccelChunk(chunk.stamps_ns[start:stop], chunk.log_times_ns[start:stop], chunk.values[start:stop],
                      None if payloads is None else payloads[start:stop],
                      None if chunk.angular is None else chunk.angular[start:stop])


def _without(chunk: AccelChunk, bad: list[int]) -> AccelChunk:
    """``chunk`` without the rows ``bad`` (messages salvage skipped)."""
    if not bad:
        return chunk
    keep = np.ones(chunk.stamps_ns.shape[0], bool)
    keep[bad] = False
    payloads = chunk.payloads
    if isinstance(payloads, list):
        payloads = [p for p, k in zip(payloads, keep.tolist(), strict=True) if k]
    elif payloads is not None:
        payloads = payloads[keep]
    return AccelChunk(chunk.stamps_ns[keep], chunk.log_times_ns[keep], chunk.values[keep], payloads,
                      None if chunk.angular is None else chunk.angular[keep])


def _batch_payloads(batch: list[RawMessage]) -> Payloads:
    if len({len(m.data) for m in batch}) == 1:
        return np.frombuffer(b"".join(m.data for m in batch), np.uint8).reshape(len(batch), -1)
    return [m.data for m in batch]


class AccelerationReader:
    """Iterates :class:`AccelChunk` of up to ``chunk_size`` samples from an acceleration topic of a bag.

    ``payloads``: also give each sample's recorded CDR bytes (``AccelChunk.payloads``), taken from the same
    decompressed chunk as the values (an offline processor copies the input topic to its output bag).
    ``angular``: also the angular vector of each (``AccelChunk.angular``). ``info``: the bag, already opened
    (:func:`~.bag_reader.open_bag` of ``path``), so that several readers of one bag read its description once.
    """

    def __init__(self, path: str | os.PathLike[str], topic: str, *, chunk_size: int = 10_000,
                 salvage: bool = False, payloads: bool = False, angular: bool = False,
                 info: BagInfo | None = None) -> None:
        self.info = open_bag(path, salvage=salvage) if info is None else info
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
        self._decoder = AccelerationDecoder(self.topic.msgtype, angular=angular)
        self.width = 6 if angular else 3
        self._store = self._decoder.store
        self._undecodable, self._undecodable_line = 0, 0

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
                            yield self.decode_chunk(chunk)
                    continue
                except UnindexedMcap:
                    pass  # valid but without chunk indexes: streamed below
                except BagError:
                    if not self.salvage:
                        raise  # (with salvage, a file without a readable summary is streamed below)
            messages = file_messages(file, self.info.storage, wanted, types, salvage=self.salvage,
                                     problems=self.problems)
            batch: list[RawMessage] = []
            for message in messages:
                batch.append(message)
                if len(batch) >= 10_000:
                    yield self.decode_messages(batch)
                    batch = []
            if batch:
                yield self.decode_messages(batch)

    def decode_chunk(self, chunk: ChunkMessages) -> AccelChunk:
        """The samples of the messages of ``chunk`` (all of this reader's topic)."""
        n = chunk.channel.shape[0]
        stamps, values = np.empty(n, np.int64), np.empty((n, self.width))
        bad: list[int] = []  # undecodable messages skipped under salvage
        records = chunk.records
        # One fixed layout per (size, frame_id length) of little-endian CDR with a plain header.
        head = np.zeros((n, cdr.FRAME_ID_AT), np.uint8)
        ok = chunk.size >= cdr.FRAME_ID_AT
        head[ok] = records[chunk.start[ok][:, None] + np.arange(cdr.FRAME_ID_AT)]
        keys = self._decoder.group_keys(head, chunk.size)
        for key in np.unique(keys).tolist():
            rows = np.flatnonzero(keys == key)
            decoded = self._decoder.decode_rows(key, chunk.rows(rows, key // (MAX_FRAME_ID + 1))) if key >= 0 else None
            if decoded is None:
                for k in rows.tolist():
                    self._one(RawMessage(self.topic.name, self.topic.msgtype, int(chunk.log_time[k]), chunk.payload(k)),
                              k, stamps, values, bad)
                continue
            stamps[rows], values[rows] = decoded
        payloads: Payloads | None = None
        if self.payloads:
            sizes = chunk.size
            if bool(np.all(sizes == sizes[0])):
                payloads = np.array(chunk.rows(np.arange(n), int(sizes[0])))  # a copy: frees the chunk's buffer
            else:
                payloads = [chunk.payload(k) for k in range(n)]
        return _without(self._chunk(stamps, chunk.log_time.astype(np.int64), values, payloads), bad)

    def _chunk(self, stamps: np.ndarray, log_times: np.ndarray, values: np.ndarray,
               payloads: Payloads | None) -> AccelChunk:
        if self.width == 3:
            return AccelChunk(stamps, log_times, values, payloads)
        return AccelChunk(stamps, log_times, values[:, :3], payloads, values[:, 3:])

    def _one(self, message: RawMessage, k: int, stamps: np.ndarray, values: np.ndarray, bad: list[int]) -> None:
        """Decode message ``k`` with the reference deserializer; under salvage an invalid one is skipped."""
        try:
            stamps[k], values[k] = self._slow(message)
        except BagError as error:
            if not self.salvage:
                raise
            bad.append(k)
            self._undecodable += 1
            line = (f"{error} and {self._undecodable - 1} more such message(s); skipped" if self._undecodable > 1
                    else f"{error}; skipped")
            if self._undecodable == 1:
                self.problems.append(line)
                self._undecodable_line = len(self.problems) - 1
            else:
                self.problems[self._undecodable_line] = line

    def _slow(self, message: RawMessage) -> tuple[int, tuple[float, ...]]:
        msg = self._deserialize(message)
        values: tuple[float, ...] = ()
        for field in (self._decoder.vector, ANGULAR_FIELDS[self.topic.msgtype])[: self.width // 3]:
            vec = msg
            for part in field.split("."):
                vec = getattr(vec, part)
            values += (vec.x, vec.y, vec.z)
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec, values

    def decode_messages(self, batch: list[RawMessage]) -> AccelChunk:
        """The samples of ``batch`` (messages of this reader's topic)."""
        n = len(batch)
        stamps, values = np.empty(n, np.int64), np.empty((n, self.width))
        bad: list[int] = []
        log_times = np.fromiter((m.log_time_ns for m in batch), np.int64, n)
        groups: dict[int, list[int]] = {}
        for k, m in enumerate(batch):
            # One fixed layout per (size, frame_id length) of little-endian CDR with a plain header; a
            # message without one (key -1) is decoded by itself (the error names it).
            key = self._decoder.group_key(m.data)
            groups.setdefault(key if key >= 0 else -1 - k, []).append(k)
        for key, rows in groups.items():
            decoded = None
            if key >= 0:
                size = key // (MAX_FRAME_ID + 1)
                raw = np.frombuffer(b"".join(batch[k].data for k in rows), np.uint8).reshape(len(rows), size)
                decoded = self._decoder.decode_rows(key, raw)
            if decoded is None:
                for k in rows:
                    self._one(batch[k], k, stamps, values, bad)
                continue
            stamps[rows], values[rows] = decoded
        return _without(self._chunk(stamps, log_times, values, _batch_payloads(batch) if self.payloads else None), bad)

    def _deserialize(self, message: RawMessage) -> Any:  # Any: rosbags/mcap objects and decoded messages are untyped
        try:
            return self._store.deserialize_cdr(message.data, self.topic.msgtype)
        except Exception as exc:  # noqa: BLE001 - rosbags raises several types for malformed bytes
            raise BagError(f"{self.info.path}: topic {self.topic.name}: message at log time {message.log_time_ns} ns "
                           f"is not a valid {self.topic.msgtype} ({type(exc).__name__}: {exc})") from None


def read_together(readers: Sequence[AccelerationReader]) -> Iterator[dict[str, AccelChunk]]:
    """Several topics of one bag (a reader each, of the same bag) in one pass: per MCAP chunk, each topic's
    samples in it (by topic name), so a chunk that holds them all is decompressed once, not once per topic.
    A file that is not indexed MCAP is read topic by topic (each topic's whole file, in turn)."""
    info = readers[0].info
    problems = readers[0].problems
    wanted = {reader.topic.name for reader in readers}
    types = {t.name: t.msgtype for t in info.topics}
    for file in info.files:
        if info.storage == "mcap":
            try:
                for names, chunk in mcap_chunks(file, wanted, salvage=readers[0].salvage, problems=problems):
                    out = {}
                    for reader in readers:
                        ids = [cid for cid, (topic, _) in names.items() if topic == reader.topic.name]
                        mask = np.isin(chunk.channel, ids)
                        if mask.any():
                            out[reader.topic.name] = reader.decode_chunk(ChunkMessages(
                                chunk.records, chunk.channel[mask], chunk.log_time[mask], chunk.start[mask],
                                chunk.size[mask]))
                    yield out
                continue
            except UnindexedMcap:
                pass  # valid but without chunk indexes: streamed below, topic by topic
            except BagError:
                if not readers[0].salvage:
                    raise  # (with salvage, a file without a readable summary is streamed below)
        for reader in readers:
            batch: list[RawMessage] = []
            for message in file_messages(file, info.storage, {reader.topic.name}, types, salvage=reader.salvage,
                                         problems=reader.problems):
                batch.append(message)
                if len(batch) >= 10_000:
                    yield {reader.topic.name: reader.decode_messages(batch)}
                    batch = []
            if batch:
                yield {reader.topic.name: reader.decode_messages(batch)}
