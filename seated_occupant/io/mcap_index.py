"""Reading MCAP files: the summary, chunk by chunk through the message indexes, or streamed record by record.

API::

    summary = read_summary(file)         # the mcap library's Summary; BagError when truncated, corrupt or absent
    with open(file, "rb") as stream:
        for chunk in iter_chunks(stream, summary, channel_ids, file):   # ChunkMessages, one per chunk
            chunk.channel, chunk.log_time, chunk.payload(k), chunk.rows(selection, size)
        for schema, channel, message in stream_messages(stream, topics):  # no summary needed (salvage)
            ...

The mcap library's reader yields one Python object per message, and in file order
(``log_time_order=False``) it decompresses every chunk before yielding the first message. Here each chunk
is read and decompressed once, the wanted channels' records are found from the chunk's message index
records, and their log times, payload offsets and sizes come back as numpy arrays over the decompressed
bytes, so that fixed-layout messages decode with a few array operations (:mod:`seated_occupant.io.cdr`).
A chunk without message indexes is walked record by record. Files without a summary (or damaged ones)
are streamed with :func:`stream_messages` (the salvage path of :mod:`seated_occupant.io.bag_messages`).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from seated_occupant.errors import BagError

OP_MESSAGE, OP_MESSAGE_INDEX = 0x05, 0x07


@dataclass(frozen=True)
class ChunkMessages:
    """The wanted messages of one chunk, in file order: channel, log time (ns), payload start and size."""

    records: np.ndarray  # decompressed chunk records, uint8
    channel: np.ndarray
    log_time: np.ndarray
    start: np.ndarray
    size: np.ndarray

    def payload(self, k: int) -> bytes:
        """The serialized message k."""
        a = int(self.start[k])
        return self.records[a : a + int(self.size[k])].tobytes()

    def rows(self, selection: np.ndarray, size: int) -> np.ndarray:
        """``(len(selection), size)`` uint8 payloads of the selected messages (all of that size)."""
        starts = self.start[selection]
        steps = np.diff(starts)
        if starts.size > 1 and steps[0] >= size and np.all(steps == steps[0]) \
                and starts[-1] + size <= self.records.shape[0]:
            # Evenly spaced records (topics written alike): a strided view, no copy.
            return np.lib.stride_tricks.as_strided(self.records[int(starts[0]) :], shape=(starts.size, size),
                                                   strides=(int(steps[0]), 1), writeable=False)
        index = starts[:, None] + np.arange(size, dtype=np.int64)[None, :]
        return self.records[index]


def read_summary(file: Path) -> Any:
    """The summary section of the MCAP ``file`` (mcap.records Summary); BagError when it cannot be read."""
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


def stream_messages(stream: BinaryIO, topics: set[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """(schema, channel, message) of ``topics`` (all when None) in file order, record by record.

    Needs no summary or index, so the part of a damaged file before the damage comes out first; the
    damage itself raises whatever the mcap library raises for it.
    """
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


def _decompress(compression: str, data: bytes, size: int, file: Path) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]

        return bytes(lz4.frame.decompress(data))
    raise BagError(f"{file}: MCAP chunk compression {compression!r} is not supported (zstd, lz4, none)")


def _read(stream: BinaryIO, offset: int, length: int, file: Path) -> bytes:
    stream.seek(offset)
    data = stream.read(length)
    if len(data) != length:
        raise BagError(f"{file}: truncated MCAP file (a chunk at byte {offset} runs past the end)")
    return data


def _u64(records: np.ndarray, at: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(records[at[:, None] + np.arange(8)]).view("<u8")[:, 0].astype(np.int64)


def iter_chunks(stream: BinaryIO, summary: Any, channel_ids: set[int] | None, file: Path, *,
                problems: list[str] | None = None) -> Iterator[ChunkMessages]:
    """Messages of ``channel_ids`` (all when None) chunk by chunk, in file order, from an indexed MCAP.

    A damaged chunk raises BagError, or, when ``problems`` is a list, is skipped and described there.
    """
    for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        try:
            chunk = _chunk(stream, ci, channel_ids, file)
        except BagError as exc:
            if problems is None:
                raise
            problems.append(f"{exc}; skipped the chunk's messages ({ci.message_start_time}-{ci.message_end_time} ns)")
            continue
        if chunk is not None:
            yield chunk


def _chunk(stream: BinaryIO, ci: Any, channel_ids: set[int] | None, file: Path) -> ChunkMessages | None:
    wanted = [ch for ch in ci.message_index_offsets if channel_ids is None or ch in channel_ids]
    if ci.message_index_offsets and not wanted:
        return None
    raw = _read(stream, ci.chunk_start_offset, ci.chunk_length, file)
    if raw[0] != 0x06:
        raise BagError(f"{file}: no chunk record at byte {ci.chunk_start_offset} (corrupt chunk index)")
    pos = 9 + 8 + 8
    uncompressed_size = struct.unpack_from("<Q", raw, pos)[0]
    pos += 8 + 4
    name_len = struct.unpack_from("<I", raw, pos)[0]
    compression = raw[pos + 4 : pos + 4 + name_len].decode()
    pos += 4 + name_len
    records_len = struct.unpack_from("<Q", raw, pos)[0]
    pos += 8
    try:
        data = _decompress(compression, raw[pos : pos + records_len], uncompressed_size, file)
    except BagError:
        raise
    except Exception as exc:  # zstandard / lz4 errors on damaged data
        raise BagError(f"{file}: corrupt chunk at byte {ci.chunk_start_offset} ({type(exc).__name__}: {exc})") \
            from None
    records = np.frombuffer(data, np.uint8)
    if ci.message_index_offsets:
        return _indexed(stream, ci, wanted, records, file)
    return _walk(records, channel_ids, file)


def _indexed(stream: BinaryIO, ci: Any, wanted: list[int], records: np.ndarray, file: Path) -> ChunkMessages:
    first = min(ci.message_index_offsets.values())
    block = _read(stream, first, ci.message_index_length, file)
    channels, times, offsets = [], [], []
    for ch in wanted:
        at = ci.message_index_offsets[ch] - first
        if block[at] != OP_MESSAGE_INDEX:
            raise BagError(f"{file}: no message index record at byte {ci.message_index_offsets[ch]}")
        count = struct.unpack_from("<I", block, at + 9 + 2)[0] // 16
        pairs = np.frombuffer(block, "<u8", count * 2, at + 9 + 2 + 4).reshape(count, 2)
        channels.append(np.full(count, ch, np.uint16))
        times.append(pairs[:, 0].astype(np.int64))
        offsets.append(pairs[:, 1].astype(np.int64))
    offset = np.concatenate(offsets) if offsets else np.empty(0, np.int64)
    order = np.argsort(offset, kind="stable")
    offset = offset[order]
    if offset.size and (offset[-1] + 31 > records.shape[0] or np.any(records[offset] != OP_MESSAGE)):
        raise BagError(f"{file}: message index of the chunk at byte {ci.chunk_start_offset} does not match its records")
    length = _u64(records, offset + 1) if offset.size else np.empty(0, np.int64)
    return ChunkMessages(records, np.concatenate(channels)[order] if channels else np.empty(0, np.uint16),
                         np.concatenate(times)[order] if times else np.empty(0, np.int64), offset + 31, length - 22)


def _walk(records: np.ndarray, channel_ids: set[int] | None, file: Path) -> ChunkMessages:
    data = records.tobytes()
    channels, times, starts, sizes = [], [], [], []
    pos = 0
    while pos + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if pos + 9 + length > len(data):
            raise BagError(f"{file}: a record inside a chunk runs past the chunk's end")
        if opcode == OP_MESSAGE:
            ch, _, log_time = struct.unpack_from("<HIQ", data, pos + 9)
            if channel_ids is None or ch in channel_ids:
                channels.append(ch)
                times.append(log_time)
                starts.append(pos + 31)
                sizes.append(length - 22)
        pos += 9 + length
    return ChunkMessages(records, np.array(channels, np.uint16), np.array(times, np.int64), np.array(starts, np.int64),
                         np.array(sizes, np.int64))
