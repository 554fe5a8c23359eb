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
bytes, so that fixed-layout messages decode with a few array operations (:mod:`seated_occupant.codec.cdr`).
A chunk without message indexes is walked record by record. Files without a summary (or damaged ones)
are streamed with :func:`stream_messages` (the salvage path of :mod:`seated_occupant.io.bag_messages`).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, BinaryIO, cast

import numpy as np

from seated_occupant.codec.mcap_records import (
    CHUNK_HEAD,
    DATA_END,
    FOOTER,
    MAGIC,
    MESSAGE_CHANNEL_AT,
    MESSAGE_CONTENT_MIN,
    MESSAGE_INDEX_HEAD,
    MESSAGE_LENGTH_AT,
    MESSAGE_LOG_TIME_AT,
    MESSAGE_PAYLOAD_AT,
    RECORD_HEAD,
    Opcode,
)
from seated_occupant.errors import BagError

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path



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
        return cast("np.ndarray", self.records[index])


def seeking_reader(stream: BinaryIO) -> Any:  # Any: rosbags/mcap objects and decoded messages are untyped
    """The mcap library's reader of an open file, no record allowed to claim more bytes than the file holds."""
    from mcap.reader import SeekingReader

    size = stream.seek(0, 2)
    stream.seek(0)
    return SeekingReader(stream, record_size_limit=size)


def read_summary(file: Path) -> Any:  # Any: rosbags/mcap objects and decoded messages are untyped
    """The summary section of the MCAP ``file`` (mcap.records Summary); BagError when it cannot be read.

    The footer's summary CRC is checked when the writer computed it (cheap: the summary is small), and
    every chunk and message index it lists must lie inside the file.
    """
    try:
        with open(file, "rb") as stream:
            summary = seeking_reader(stream).get_summary()
            if summary is not None:
                _check_summary_crc(stream, file)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - the mcap library raises several unrelated types for damage
        raise BagError(f"{file}: truncated or corrupt MCAP file ({type(exc).__name__}: {exc}); "
                       "salvage (--salvage) reads the messages before the damage") from None
    if summary is None:
        raise BagError(f"{file}: MCAP file has no summary section (truncated or written without one); "
                       "salvage (--salvage) streams it from the start")
    size = file.stat().st_size
    for ci in summary.chunk_indexes:
        ends = [ci.chunk_start_offset + ci.chunk_length,
                *(o + MESSAGE_INDEX_HEAD.size for o in ci.message_index_offsets.values())]
        if ci.message_index_offsets:
            ends.append(min(ci.message_index_offsets.values()) + ci.message_index_length)
        if max(ends) > size:
            raise BagError(f"{file}: truncated or corrupt MCAP file (the chunk index of the chunk at byte "
                           f"{ci.chunk_start_offset} points past the end of the file, {size} bytes); "
                           "salvage (--salvage) reads the messages before the damage")
    return summary


def _check_summary_crc(stream: BinaryIO, file: Path) -> None:
    """The footer's CRC-32 of the summary section (and the footer up to the CRC), when it is not 0."""
    import zlib

    end = stream.seek(0, 2)
    stream.seek(end - FOOTER.size - len(MAGIC))
    footer = stream.read(FOOTER.size)
    _, _, summary_start, _, crc = FOOTER.unpack(footer)
    if crc == 0 or summary_start == 0:
        return
    stream.seek(summary_start)
    computed = zlib.crc32(footer[:-4], zlib.crc32(stream.read(end - FOOTER.size - len(MAGIC) - summary_start)))
    if computed != crc:
        raise BagError(f"{file}: corrupt MCAP summary (CRC {computed:#010x}, the footer says {crc:#010x}); "
                       "salvage (--salvage) streams the file from the start")


# Any: JSON/YAML-ready values of mixed types
def stream_messages(stream: BinaryIO, topics: set[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """(schema, channel, message) of ``topics`` (all when None) in file order, record by record.

    Needs no summary or index, so the part of a damaged file before the damage comes out first; the
    damage itself raises whatever the mcap library raises for it. Chunk and data-section CRCs are
    checked where the writer computed them (the file is read whole anyway), and no record may claim
    more bytes than the file holds.
    """
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas: dict[int, Any] = {}
    channels: dict[int, Any] = {}
    size = stream.seek(0, 2)
    stream.seek(0)
    for rec in StreamReader(stream, skip_magic=False, validate_crcs=True, record_size_limit=size).records:
        if isinstance(rec, Message):
            channel = channels.get(rec.channel_id)
            if channel is not None and (topics is None or channel.topic in topics):
                yield schemas.get(channel.schema_id), channel, rec
        elif isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            channels[rec.id] = rec


# The most bytes one compressed byte can stand for: zstd's RLE block (3-byte header, 1 byte) holds 128 KiB;
# LZ4 spends a length byte per 255 bytes of a match. A chunk claiming more cannot be what the file holds.
_MAX_RATIO = {"": 1, "zstd": 32768, "lz4": 256}


class _SizeError(ValueError):
    """A chunk whose sizes disagree (claimed, declared by its compression frame, or decompressed)."""


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if size > _MAX_RATIO[compression] * len(data) + 1024:
        raise _SizeError(f"it claims {size} bytes uncompressed from {len(data)} {compression or 'uncompressed'} "
                         "bytes, more than they can hold")
    if compression == "":
        out = data
    elif compression == "zstd":
        import zstandard

        declared = zstandard.frame_content_size(data)
        if declared not in (-1, size):
            raise _SizeError(f"its zstd frame holds {declared} bytes, the chunk says {size}")
        out = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    else:
        import lz4.frame  # type: ignore[import-untyped]  # lz4 ships no type information

        out = bytes(lz4.frame.decompress(data))
    if len(out) != size:
        raise _SizeError(f"{len(out)} bytes uncompressed, the chunk says {size}")
    return out


def _corrupt(file: Path, what: str, *, chunk: int | None = None) -> BagError:
    """The error of a damaged file: "truncated or corrupt", naming the file (and the chunk's byte offset)."""
    where = "" if chunk is None else f"corrupt chunk at byte {chunk} of the "
    return BagError(f"{file}: {where}truncated or corrupt MCAP file ({what}); salvage (--salvage) reads around "
                    "the damage")


def _read(stream: BinaryIO, offset: int, length: int, file: Path, chunk: int) -> bytes:
    stream.seek(offset)
    data = stream.read(length)  # offset and length lie inside the file (read_summary checked them)
    if len(data) != length:
        raise _corrupt(file, f"the record at byte {offset} runs past the end of the file", chunk=chunk)
    return data


def _u64(records: np.ndarray, at: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(records[at[:, None] + np.arange(8)]).view("<u8")[:, 0]


# Any: rosbags/mcap objects and decoded messages are untyped
def iter_chunks(stream: BinaryIO, summary: Any, channel_ids: set[int] | None, file: Path, *,
                problems: list[str] | None = None) -> Iterator[ChunkMessages]:
    """Messages of ``channel_ids`` (all when None) chunk by chunk, in file order, from an indexed MCAP.

    Each chunk is checked before its messages are used: its record against its chunk index, its size
    and CRC (where the writer computed one) after decompression, and each message index entry against
    the message record it points at (opcode, length, channel, log time). A damaged chunk raises
    BagError ("truncated or corrupt", naming the file), or, when ``problems`` is a list, is skipped and
    described there.
    """
    for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        try:
            try:
                chunk = _chunk(stream, ci, channel_ids, file)
            except BagError:
                raise
            except (struct.error, ValueError, IndexError, OverflowError, MemoryError) as exc:
                raise _corrupt(file, f"{type(exc).__name__}: {exc}", chunk=ci.chunk_start_offset) from None
        except BagError as exc:
            if problems is None:
                raise
            problems.append(f"{exc}; skipped the chunk's messages ({ci.message_start_time}-{ci.message_end_time} ns)")
            continue
        if chunk is not None:
            yield chunk


# Any: rosbags/mcap objects and decoded messages are untyped
def _chunk_records_at(raw: bytes, ci: Any, file: Path) -> tuple[int, int]:
    """(start, CRC) of the records in the chunk record that ``raw`` begins (its header at least; the record
    is ``ci.chunk_length`` bytes), after checking the header against the chunk index ``ci``."""
    where = ci.chunk_start_offset
    if len(raw) < CHUNK_HEAD.size + 8 or raw[0] != Opcode.CHUNK:
        raise _corrupt(file, "no chunk record there: the chunk index is corrupt", chunk=where)
    _, length, start_ns, end_ns, size, crc, name_len = CHUNK_HEAD.unpack_from(raw)
    pos = CHUNK_HEAD.size + name_len + 8
    if length != ci.chunk_length - RECORD_HEAD.size or pos > len(raw):
        raise _corrupt(file, "its length does not match its chunk index", chunk=where)
    compression = raw[CHUNK_HEAD.size : pos - 8].decode(errors="replace")
    records_len = struct.unpack_from("<Q", raw, pos - 8)[0]
    if (records_len != ci.chunk_length - pos or size != ci.uncompressed_size or compression != ci.compression
            or records_len != ci.compressed_size or (start_ns, end_ns) != (ci.message_start_time, ci.message_end_time)):
        raise _corrupt(file, "its header does not match its chunk index", chunk=where)
    return pos, crc


# Any: rosbags/mcap objects and decoded messages are untyped
def _chunk(stream: BinaryIO, ci: Any, channel_ids: set[int] | None, file: Path) -> ChunkMessages | None:
    import zlib

    wanted = [ch for ch in ci.message_index_offsets if channel_ids is None or ch in channel_ids]
    if ci.message_index_offsets and not wanted:
        return None
    if ci.compression not in _MAX_RATIO:
        raise BagError(f"{file}: MCAP chunk compression {ci.compression!r} is not supported (zstd, lz4, none)")
    where = ci.chunk_start_offset
    raw = _read(stream, where, ci.chunk_length, file, where)
    pos, crc = _chunk_records_at(raw, ci, file)
    try:
        data = _decompress(ci.compression, raw[pos:], ci.uncompressed_size)
    except Exception as exc:  # noqa: BLE001 - zstandard / lz4 errors on damaged data, or sizes that do not agree
        raise _corrupt(file, str(exc) if isinstance(exc, _SizeError) else f"{type(exc).__name__}: {exc}",
                       chunk=where) from None
    if crc and zlib.crc32(data) != crc:
        raise _corrupt(file, f"CRC {zlib.crc32(data):#010x}, the chunk says {crc:#010x}", chunk=where)
    records = np.frombuffer(data, np.uint8)
    if ci.message_index_offsets:
        return _indexed(stream, ci, wanted, records, file)
    return _walk(records, channel_ids, file, where)


def message_index(block: bytes, at: int, channel: int, file: Path, chunk: int) -> np.ndarray:
    """The (n, 2) uint64 (log time, offset) pairs of the message index record of ``channel`` at ``at`` in
    ``block`` (the indexes of the chunk at byte ``chunk``); BagError when it is not one (wrong opcode,
    channel or length)."""
    head = MESSAGE_INDEX_HEAD.size
    if at < 0 or at + head > len(block) or block[at] != Opcode.MESSAGE_INDEX:
        raise _corrupt(file, f"no message index record for channel {channel}", chunk=chunk)
    _, length, found, nbytes = MESSAGE_INDEX_HEAD.unpack_from(block, at)
    if found != channel or nbytes % 16 or length != head - RECORD_HEAD.size + nbytes or at + head + nbytes > len(block):
        raise _corrupt(file, f"the message index record of channel {channel} is damaged", chunk=chunk)
    return np.frombuffer(block, "<u8", nbytes // 8, at + head).reshape(-1, 2)


# Any: rosbags/mcap objects and decoded messages are untyped
def _indexed(stream: BinaryIO, ci: Any, wanted: list[int], records: np.ndarray, file: Path) -> ChunkMessages:
    first = min(ci.message_index_offsets.values())
    block = _read(stream, first, ci.message_index_length, file, ci.chunk_start_offset)
    pairs = [message_index(block, ci.message_index_offsets[ch] - first, ch, file, ci.chunk_start_offset)
             for ch in wanted]
    channel = np.concatenate([np.full(p.shape[0], ch, np.uint16) for ch, p in zip(wanted, pairs, strict=True)])
    # (wanted is never empty here: _chunk returns None first)
    both = np.concatenate(pairs)
    order = np.argsort(both[:, 1], kind="stable")
    log_time, offset, channel = both[order, 0], both[order, 1], channel[order]
    size = records.shape[0]
    # Every entry must point at a whole message record of its channel, with its log time.
    if offset.size and (size < MESSAGE_PAYLOAD_AT or int(offset[-1]) > size - MESSAGE_PAYLOAD_AT):
        raise _corrupt(file, "its message index points past its records", chunk=ci.chunk_start_offset)
    at = offset.astype(np.int64)
    length = _u64(records, at + MESSAGE_LENGTH_AT)
    channel_at = at[:, None] + np.arange(MESSAGE_CHANNEL_AT, MESSAGE_CHANNEL_AT + 2)
    heads = np.ascontiguousarray(records[channel_at]).view("<u2").reshape(-1)
    if np.any((records[at] != Opcode.MESSAGE) | (length < MESSAGE_CONTENT_MIN)
              | (length > size - RECORD_HEAD.size - offset) | (heads != channel)
              | (_u64(records, at + MESSAGE_LOG_TIME_AT) != log_time)):
        raise _corrupt(file, "its message index does not match its records", chunk=ci.chunk_start_offset)
    return ChunkMessages(records, channel, log_time.astype(np.int64), at + MESSAGE_PAYLOAD_AT,
                         (length - MESSAGE_CONTENT_MIN).astype(np.int64))


def _walk(records: np.ndarray, channel_ids: set[int] | None, file: Path, chunk: int) -> ChunkMessages:
    data = records.tobytes()
    channels, times, starts, sizes = [], [], [], []
    pos = 0
    prefix = RECORD_HEAD.size
    while pos + prefix <= len(data):
        opcode, length = RECORD_HEAD.unpack_from(data, pos)
        if pos + prefix + length > len(data) or (opcode == Opcode.MESSAGE and length < MESSAGE_CONTENT_MIN):
            raise _corrupt(file, "a record inside it runs past its end", chunk=chunk)
        if opcode == Opcode.MESSAGE:
            ch, _, log_time = struct.unpack_from("<HIQ", data, pos + MESSAGE_CHANNEL_AT)
            if channel_ids is None or ch in channel_ids:
                channels.append(ch)
                times.append(log_time)
                starts.append(pos + MESSAGE_PAYLOAD_AT)
                sizes.append(length - MESSAGE_CONTENT_MIN)
        pos += prefix + length
    return ChunkMessages(records, np.array(channels, np.uint16), np.array(times, np.int64), np.array(starts, np.int64),
                         np.array(sizes, np.int64))


def check_file(file: Path, *, deep: bool = False) -> None:
    """BagError ("truncated or corrupt", naming ``file``) when the indexed MCAP ``file`` is damaged.

    Always (no decompression; about the summary plus 16 bytes per message read): the summary and its
    CRC, every chunk record's header against its chunk index, every message index record (opcode,
    channel, length) and entry (an offset inside the chunk's records, a log time inside the chunk's time
    range), and the statistics' message counts against the indexes. ``deep`` also decompresses every
    chunk (chunk CRCs where computed, each index entry against its message record) and checks the
    data-section CRC where the writer computed it (the whole file is read once more).
    """
    import zlib

    summary = read_summary(file)
    counts: dict[int, int] | None = {}  # None: a chunk has no message index, so the counts cannot be checked
    with open(file, "rb") as stream:
        for ci in summary.chunk_indexes:
            at = ci.chunk_start_offset
            head = min(ci.chunk_length, CHUNK_HEAD.size + 8 + len(ci.compression.encode()))
            _chunk_records_at(_read(stream, at, head, file, at), ci, file)
            if not ci.message_index_offsets:
                counts = None
                continue
            first = min(ci.message_index_offsets.values())
            block = _read(stream, first, ci.message_index_length, file, at)
            for ch, offset in ci.message_index_offsets.items():
                pairs = message_index(block, offset - first, ch, file, at)
                if pairs.size and (int(pairs[:, 1].max()) > ci.uncompressed_size - MESSAGE_PAYLOAD_AT
                                   or int(pairs[:, 0].min()) < ci.message_start_time
                                   or int(pairs[:, 0].max()) > ci.message_end_time):
                    raise _corrupt(file, f"the message index of channel {ch} points outside the chunk", chunk=at)
                if counts is not None:
                    counts[ch] = counts.get(ch, 0) + pairs.shape[0]
        stats = summary.statistics
        if stats is not None and counts is not None and summary.chunk_indexes and any(
                counts.get(ch, 0) != n for ch, n in stats.channel_message_counts.items()):
            raise _corrupt(file, "the message counts of the statistics do not match the message indexes")
        if not deep:
            return
        for _ in iter_chunks(stream, summary, None, file):
            pass
        if not summary.chunk_indexes:  # unindexed: the stream reader checks record lengths and CRCs
            try:
                for _ in stream_messages(stream):
                    pass
            except Exception as exc:  # noqa: BLE001 - the mcap library raises several unrelated types for damage
                raise _corrupt(file, f"{type(exc).__name__}: {exc}") from None
        end = stream.seek(0, 2)
        stream.seek(end - FOOTER.size - len(MAGIC))
        summary_start = FOOTER.unpack(stream.read(FOOTER.size))[2] or end - FOOTER.size - len(MAGIC)
        stream.seek(summary_start - DATA_END.size)
        data_end = stream.read(DATA_END.size)
        if data_end[0] != Opcode.DATA_END:
            raise _corrupt(file, "no data end record before the summary")
        expected = DATA_END.unpack_from(data_end)[2]
        if expected:
            stream.seek(0)
            computed, left = 0, summary_start - DATA_END.size
            while left > 0:
                block = stream.read(min(left, 1 << 22))
                computed, left = zlib.crc32(block, computed), left - len(block)
            if computed != expected:
                raise _corrupt(file, f"data section CRC {computed:#010x}, the data end record says {expected:#010x}")
