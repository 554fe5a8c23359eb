"""A vectorised MCAP file writer (MCAP format version 0, https://mcap.dev/spec).

Messages arrive in batches of numpy arrays (log times, channel ids and serialized payloads); their
records, chunks and message indexes are built with array operations rather than one Python call per
message, which is what makes an hour of 1 kHz IMU plus ground truth a matter of seconds. The file layout
is the one the MCAP libraries write: magic, header, schemas and channels in the data section, chunks
(zstd or uncompressed) each followed by its message indexes, metadata records, data end, then a summary
section with schemas, channels, statistics, metadata and chunk indexes, summary offsets, footer, magic.
Readers that only stream (no summary) and readers that seek (chunk indexes) both work.

The records' opcodes and layouts come from :mod:`seated_occupant.codec.mcap_records` (message records are
built there, :func:`~seated_occupant.codec.mcap_records.message_records`). This module knows nothing of
ROS; :mod:`seated_occupant.io.bag_writer` puts a rosbag2 bag around it.
"""

from __future__ import annotations

import struct
import threading
import zlib
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from seated_occupant.codec.mcap_records import DATA_END, FOOTER, MAGIC, RECORD_HEAD, Opcode, record, string, string_map

if TYPE_CHECKING:
    from collections.abc import Mapping

@dataclass
class _ChunkInfo:
    start_ns: int
    end_ns: int
    offset: int
    length: int
    index_offsets: dict[int, int]
    index_length: int
    compression: str
    compressed_size: int
    uncompressed_size: int


@dataclass
class _Pending:
    """Records built but not yet written in a chunk: their bytes and, per record, channel/time/offset."""

    data: np.ndarray = field(default_factory=lambda: np.empty(0, np.uint8))
    channel: np.ndarray = field(default_factory=lambda: np.empty(0, np.uint16))
    log_time: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    offset: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))


class McapFileWriter:
    """Writes one MCAP file to an open binary stream; call :meth:`finish` once at the end.

    ``compression`` is ``"zstd"`` or ``""`` (none); ``chunk_size`` the uncompressed bytes per chunk.
    ``chunk_crc`` computes the CRC-32 of each chunk's records; off by default, as in rosbag2's MCAP plugin
    (``noChunkCRC``): zlib's CRC costs as much as zstd level 1 here, and a crc of 0 means "not computed".
    """

    def __init__(self, stream: BinaryIO, *, profile: str, library: str, compression: str = "zstd",
                 compression_level: int = 1, chunk_size: int = 768 * 1024, chunk_crc: bool = False) -> None:
        if compression not in ("zstd", ""):
            raise ValueError(f"MCAP chunk compression {compression!r}: use 'zstd' or '' (none)")
        self._out = stream
        self._compression = compression
        self._chunk_size = int(chunk_size)
        self._level = compression_level
        self._chunk_crc = chunk_crc
        self._local = threading.local()  # a ZstdCompressor is not thread-safe: one per worker thread
        self._pos = 0
        self._schemas: dict[int, bytes] = {}
        self._channels: dict[int, bytes] = {}
        self._chunks: list[_ChunkInfo] = []
        self._metadata: list[tuple[int, int, str]] = []
        self._counts: dict[int, int] = {}
        self._pending = _Pending()
        self._pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="mcap-chunk")
        self._inflight: deque[tuple[Future[tuple[int, bytes | memoryview]], np.ndarray, np.ndarray, np.ndarray,
                                    int]] = deque()
        self._max_inflight = 4
        self._start_ns: int | None = None
        self._end_ns: int | None = None
        self._write(MAGIC + record(Opcode.HEADER, string(profile) + string(library)))

    def close(self) -> None:
        """Stop the compression threads without finishing the file (after an error)."""
        self._pool.shutdown(cancel_futures=True)

    def _write(self, data: bytes | memoryview) -> None:
        self._out.write(data)
        self._pos += len(data)

    def add_schema(self, schema_id: int, name: str, encoding: str, data: bytes) -> None:
        """Schema record (written at once, repeated in the summary)."""
        rec = record(Opcode.SCHEMA, struct.pack("<H", schema_id) + string(name) + string(encoding)
                     + struct.pack("<I", len(data)) + data)
        self._schemas[schema_id] = rec
        self._write(rec)

    def add_channel(self, channel_id: int, schema_id: int, topic: str, message_encoding: str,
                    metadata: Mapping[str, str]) -> None:
        """Channel record (written at once, repeated in the summary)."""
        rec = record(Opcode.CHANNEL, struct.pack("<HH", channel_id, schema_id) + string(topic)
                     + string(message_encoding) + string_map(metadata))
        self._channels[channel_id] = rec
        self._counts.setdefault(channel_id, 0)
        self._write(rec)

    def add_records(self, data: np.ndarray, channel: np.ndarray, log_time: np.ndarray, offset: np.ndarray) -> None:
        """Append message records already in their file order (built by :func:`message_records`).

        ``data`` is the flat uint8 bytes of the records, ``offset`` the start of each record in it, and
        ``channel`` / ``log_time`` (int64 ns) the record's channel and log time, one entry per record.
        The writer may keep views of ``data`` until the chunks are written: do not modify it afterwards.
        """
        n = int(log_time.shape[0])
        if n == 0:
            return
        channel = np.asarray(channel, np.uint16)
        log_time = np.asarray(log_time, np.int64)
        offset = np.asarray(offset, np.int64)
        ids, counts = np.unique(np.asarray(channel), return_counts=True)
        for ch, count in zip(ids.tolist(), counts.tolist(), strict=True):
            self._counts[ch] = self._counts.get(ch, 0) + count
        first, last = int(np.min(log_time)), int(np.max(log_time))
        self._start_ns = first if self._start_ns is None else min(self._start_ns, first)
        self._end_ns = last if self._end_ns is None else max(self._end_ns, last)
        held = self._pending
        if held.offset.shape[0]:
            # Complete the held partial chunk with the head of the new records (a copy of under one chunk);
            # the rest is chunked straight from ``data`` without copying it.
            k = int(np.searchsorted(offset, self._chunk_size - int(held.data.shape[0])))
            head_end = int(offset[k]) if k < n else int(data.shape[0])
            base = int(held.data.shape[0])
            self._pending = _Pending(data=np.concatenate([held.data, data[:head_end]]),
                                     channel=np.concatenate([held.channel, channel[:k]]),
                                     log_time=np.concatenate([held.log_time, log_time[:k]]),
                                     offset=np.concatenate([held.offset, base + offset[:k]]))
            if k >= n:
                self._flush(final=False)
                return
            self._flush(final=True)
            data, channel, log_time, offset = data[head_end:], channel[k:], log_time[k:], offset[k:] - head_end
        self._pending = _Pending(data=data, channel=channel, log_time=log_time, offset=offset)
        self._flush(final=False)

    def _flush(self, *, final: bool) -> None:
        pending = self._pending
        total = int(pending.data.shape[0])
        if total == 0:
            return
        # Chunk boundaries at record starts, each chunk at least chunk_size bytes (the last may be less).
        targets = np.arange(self._chunk_size, total, self._chunk_size, dtype=np.int64)
        cuts = np.unique(np.searchsorted(pending.offset, targets))
        cuts = cuts[(cuts > 0) & (cuts < pending.offset.shape[0])]
        bounds = [0, *cuts.tolist()]
        if final:
            bounds.append(int(pending.offset.shape[0]))
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            self._write_chunk(pending, a, b)
        keep_from = bounds[-1]
        if keep_from >= pending.offset.shape[0]:
            self._pending = _Pending()
        elif keep_from > 0:
            byte0 = int(pending.offset[keep_from])
            self._pending = _Pending(data=pending.data[byte0:].copy(), channel=pending.channel[keep_from:],
                                     log_time=pending.log_time[keep_from:], offset=pending.offset[keep_from:] - byte0)

    def _write_chunk(self, pending: _Pending, a: int, b: int) -> None:
        byte0 = int(pending.offset[a])
        byte1 = int(pending.offset[b]) if b < pending.offset.shape[0] else int(pending.data.shape[0])
        records = pending.data[byte0:byte1]
        job = self._pool.submit(self._pack, records)  # CRC and zstd release the GIL: two cores at work
        self._inflight.append((job, pending.log_time[a:b], pending.channel[a:b], pending.offset[a:b] - byte0,
                               byte1 - byte0))
        self._drain(self._max_inflight)

    def _pack(self, records: np.ndarray) -> tuple[int, bytes | memoryview]:
        view = records.data
        crc = zlib.crc32(view) if self._chunk_crc else 0
        if self._compression != "zstd":
            return crc, view
        compressor = getattr(self._local, "zstd", None)
        if compressor is None:
            import zstandard

            compressor = self._local.zstd = zstandard.ZstdCompressor(level=self._level)
        return crc, compressor.compress(view)

    def _drain(self, keep: int) -> None:
        while len(self._inflight) > keep:
            job, times, channels, offsets, size = self._inflight.popleft()
            crc, payload = job.result()
            self._emit_chunk(times, channels, offsets, size, crc, payload)

    def _emit_chunk(self, times: np.ndarray, channels: np.ndarray, offsets: np.ndarray, size: int, crc: int,
                    payload: bytes | memoryview) -> None:
        start_ns, end_ns = int(times.min()), int(times.max())
        head = struct.pack("<QQQI", start_ns, end_ns, size, crc) + string(self._compression)
        content_len = len(head) + 8 + len(payload)
        chunk_offset = self._pos
        self._write(RECORD_HEAD.pack(Opcode.CHUNK, content_len) + head + struct.pack("<Q", len(payload)))
        self._write(payload)
        chunk_length = self._pos - chunk_offset
        index_offsets, index_start = {}, self._pos
        order = np.argsort(channels, kind="stable")  # one sort, then one contiguous run per channel
        pairs = np.empty((order.shape[0], 2), "<u8")
        pairs[:, 0] = times[order]
        pairs[:, 1] = offsets[order]
        ids, starts = np.unique(channels[order], return_index=True)
        bounds = [*starts.tolist(), order.shape[0]]
        for k, ch in enumerate(ids.tolist()):
            run = pairs[bounds[k] : bounds[k + 1]]
            index_offsets[ch] = self._pos
            self._write(record(Opcode.MESSAGE_INDEX, struct.pack("<HI", ch, run.nbytes) + run.tobytes()))
        self._chunks.append(_ChunkInfo(start_ns, end_ns, chunk_offset, chunk_length, index_offsets,
                                       self._pos - index_start, self._compression, len(payload), size))

    def add_metadata(self, name: str, entries: Mapping[str, str]) -> None:
        """Metadata record (name and a string map), indexed in the summary."""
        self._flush(final=True)
        self._drain(0)
        rec = record(Opcode.METADATA, string(name) + string_map(entries))
        self._metadata.append((self._pos, len(rec), name))
        self._write(rec)

    @property
    def message_counts(self) -> dict[int, int]:
        """Messages written (or pending) per channel id."""
        return dict(self._counts)

    @property
    def time_range_ns(self) -> tuple[int, int] | None:
        """(first, last) log time over every message, or None before the first message."""
        return None if self._start_ns is None else (self._start_ns, int(self._end_ns or 0))

    def finish(self) -> None:
        """Write the remaining chunk, data end, summary, summary offsets, footer and magic."""
        self._flush(final=True)
        self._drain(0)
        self._pool.shutdown()
        # 0: the data section CRC is not computed
        self._write(DATA_END.pack(Opcode.DATA_END, DATA_END.size - RECORD_HEAD.size, 0))
        summary_start = self._pos
        summary = bytearray()
        groups: list[tuple[Opcode, int, int]] = []

        def group(opcode: Opcode, recs: list[bytes]) -> None:
            if recs:
                groups.append((opcode, summary_start + len(summary), sum(len(r) for r in recs)))
                for r in recs:
                    summary.extend(r)

        group(Opcode.SCHEMA, [self._schemas[k] for k in sorted(self._schemas)])
        group(Opcode.CHANNEL, [self._channels[k] for k in sorted(self._channels)])
        counts = b"".join(struct.pack("<HQ", ch, n) for ch, n in sorted(self._counts.items()))
        start, end = self.time_range_ns or (0, 0)
        stats = struct.pack("<QHIIIIQQ", sum(self._counts.values()), len(self._schemas), len(self._channels), 0,
                            len(self._metadata), len(self._chunks), start, end)
        group(Opcode.STATISTICS, [record(Opcode.STATISTICS, stats + struct.pack("<I", len(counts)) + counts)])
        group(Opcode.METADATA_INDEX, [record(Opcode.METADATA_INDEX, struct.pack("<QQ", off, length) + string(name))
                                  for off, length, name in self._metadata])
        chunk_indexes = []
        for c in self._chunks:
            offsets = b"".join(struct.pack("<HQ", ch, off) for ch, off in sorted(c.index_offsets.items()))
            chunk_indexes.append(record(Opcode.CHUNK_INDEX,
                                        struct.pack("<QQQQ", c.start_ns, c.end_ns, c.offset, c.length)
                                        + struct.pack("<I", len(offsets)) + offsets
                                        + struct.pack("<Q", c.index_length) + string(c.compression)
                                        + struct.pack("<QQ", c.compressed_size, c.uncompressed_size)))
        group(Opcode.CHUNK_INDEX, chunk_indexes)
        offsets_start = summary_start + len(summary)
        for opcode, gstart, glen in groups:
            summary.extend(record(Opcode.SUMMARY_OFFSET, struct.pack("<BQQ", opcode, gstart, glen)))
        footer_head = FOOTER.pack(Opcode.FOOTER, FOOTER.size - RECORD_HEAD.size, summary_start, offsets_start, 0)[:-4]
        crc = zlib.crc32(footer_head, zlib.crc32(bytes(summary)))
        self._write(bytes(summary) + footer_head + struct.pack("<I", crc) + MAGIC)
