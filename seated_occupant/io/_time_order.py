"""Messages of several topics merged into one time order as MCAP message records: the fast paths of
:class:`~seated_occupant.io.bag_writer.BagWriter` (private).

A batch holds, per topic, log times and payloads (an ``(n, size)`` uint8 array of serialized CDR messages,
or a sequence of ``bytes``). The records of all topics go to the MCAP writer in stable time order (equal
stamps keep the batch's mapping order): topics stamped alike as interleaved rows built in place, fixed-size
topics that share strictly increasing stamps as rows with the other topics' records cut in between, and
anything else gathered by a stable sort. The rows-with-records-cut-in path hands its records over in the
gather's steps, so its chunks (and the file's bytes) are the gather's.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np

from seated_occupant.codec.mcap_records import MESSAGE_HEADER, RECORD_HEAD, Opcode, message_records

if TYPE_CHECKING:
    from seated_occupant.io.mcap_format import McapFileWriter

__all__ = ["Channel", "Item", "Payloads", "add_interleaved", "header_columns", "message_headers", "write_items"]

Payloads = np.ndarray | Sequence[bytes]
GATHER_BYTES = 4 << 20  # bytes merged per gather step (bounds the index array to 32 MB)


class Channel(Protocol):
    """A topic being written: its MCAP channel and the count of its messages so far (the next sequence)."""

    channel_id: int
    count: int


Item = tuple[Channel, np.ndarray, Payloads, np.ndarray]  # topic, log times, payloads, sequence numbers
Records = tuple[Channel, np.ndarray, np.ndarray, np.ndarray]  # topic, log times, record bytes, record lengths


def fixed_size(payloads: Payloads) -> bool:
    """Whether payloads are an ``(n, size)`` uint8 array (the fast path)."""
    return isinstance(payloads, np.ndarray) and payloads.ndim == 2 and payloads.dtype == np.uint8


def dense_group(items: list[Item]) -> list[int]:
    """The topics (indices) of fixed-size payloads stamped exactly like the largest one, if its stamps
    strictly increase (every topic when all are stamped alike); empty when there is none."""
    fixed = [j for j, item in enumerate(items) if fixed_size(item[2])]
    if not fixed:
        return []
    times0 = items[0][1]
    if len(fixed) == len(items) and all(it[1] is times0 or np.array_equal(it[1], times0) for it in items[1:]):
        return fixed  # the interleaved layout, whatever the stamps (equal ones included)
    reference = max(fixed, key=lambda j: items[j][1].shape[0])
    times = items[reference][1]
    if times.shape[0] > 1 and not bool(np.all(times[1:] > times[:-1])):
        return []
    return [j for j in fixed if items[j][1] is times or np.array_equal(items[j][1], times)]


def records(topic: Channel, times: np.ndarray, payloads: Payloads, seq: np.ndarray) -> Records:
    """A topic's MCAP message records, flat, with the length of each."""
    if fixed_size(payloads):
        assert isinstance(payloads, np.ndarray)
        rows = message_records(topic.channel_id, seq, times, payloads)
        return topic, times, rows.reshape(-1), np.full(times.shape[0], rows.shape[1], np.int64)
    recs = [message_records(topic.channel_id, seq[k : k + 1], times[k : k + 1],
                            np.frombuffer(bytes(p), np.uint8)[None, :]).reshape(-1) for k, p in enumerate(payloads)]
    return topic, times, np.concatenate(recs), np.array([r.shape[0] for r in recs], np.int64)


def write_items(mcap: McapFileWriter, items: list[Item]) -> None:
    """Hand the messages of one batch (each topic's in time order) to ``mcap`` merged into stable time order,
    by the fastest path that applies: interleaved rows, rows with sparse records cut in, or a gather."""
    if not items:
        return
    dense = dense_group(items)
    if len(dense) == len(items):
        write_interleaved(mcap, items)
        return
    if dense:
        write_dense_and_sparse(mcap, items, dense)
        return
    merge_gather(mcap, [records(t, times, payloads, seq) for t, times, payloads, seq in items])


def message_headers(times: np.ndarray) -> np.ndarray:
    """MCAP message record headers for ``times`` (publish time = log time); length, channel and sequence to fill."""
    headers = np.empty(times.shape[0], MESSAGE_HEADER)
    headers["opcode"] = Opcode.MESSAGE
    headers["log_time"] = times
    headers["publish_time"] = times  # publish time = log time
    return headers


def header_columns(headers: np.ndarray, topic: Channel, width: int, n: int) -> None:
    """Fill the headers of ``n`` records of ``topic``, ``width`` bytes each, and count them."""
    headers["length"] = width - RECORD_HEAD.size
    headers["channel"] = topic.channel_id
    headers["sequence"] = (topic.count + np.arange(n)).astype("<u4")
    topic.count += n


def add_interleaved(mcap: McapFileWriter, buf: np.ndarray, widths: list[int], topics: Sequence[Channel],
                    times: np.ndarray) -> None:
    """Hand rows of records (one of each topic per stamp, ``widths`` bytes each) to ``mcap`` in that order."""
    n = times.shape[0]
    starts = np.concatenate(([0], np.cumsum(widths[:-1]))).astype(np.int64)
    offsets = (np.arange(n, dtype=np.int64)[:, None] * buf.shape[1] + starts[None, :]).reshape(-1)
    channel = np.tile(np.array([t.channel_id for t in topics], np.uint16), n)
    mcap.add_records(buf.reshape(-1), channel, np.repeat(times, len(topics)), offsets)


def write_interleaved(mcap: McapFileWriter, items: list[Item]) -> None:
    """Every topic stamped alike: time order is one record of each topic per stamp, built in place."""
    buf, widths = dense_rows(items)
    add_interleaved(mcap, buf, widths.tolist(), [it[0] for it in items], items[0][1])


def dense_rows(items: list[Item]) -> tuple[np.ndarray, np.ndarray]:
    """(n, row bytes) array of the records of topics that share their n stamps, one record of each
    topic per row in mapping order, and each topic's record width."""
    times = items[0][1]
    n = times.shape[0]
    widths = np.array([MESSAGE_HEADER.itemsize + p.shape[1] for _, _, p, _ in items],  # type: ignore[union-attr]  # dense: arrays
                      np.int64)
    buf = np.empty((n, int(widths.sum())), np.uint8)
    headers = message_headers(times)
    raw_headers = headers.view(np.uint8).reshape(n, MESSAGE_HEADER.itemsize)
    col = 0
    for (t, _, payloads, seq), width in zip(items, widths.tolist(), strict=True):
        assert isinstance(payloads, np.ndarray)
        headers["length"] = width - RECORD_HEAD.size
        headers["channel"] = t.channel_id
        headers["sequence"] = seq
        buf[:, col : col + MESSAGE_HEADER.itemsize] = raw_headers
        buf[:, col + MESSAGE_HEADER.itemsize : col + width] = payloads
        col += width
    return buf, widths


def write_dense_and_sparse(mcap: McapFileWriter, items: list[Item], dense: list[int]) -> None:
    """Time order of a batch whose ``dense`` topics share strictly increasing stamps: their records are
    interleaved in place (one row of each per stamp, as :func:`write_interleaved`), and the records of
    the other (sparse) topics are cut in between, where the stable merge by stamp puts them: at a stamp
    of the rows after the dense topics that come before them in the batch's mapping order."""
    dense_items = [items[j] for j in dense]
    times = dense_items[0][1]
    n = times.shape[0]
    buf, widths = dense_rows(dense_items)
    row_width = int(widths.sum())
    dense_flat = buf.reshape(-1)
    # Sparse records in stable time order, each with the byte offset in the dense rows it goes before.
    sparse = [(j, records(*items[j])) for j in range(len(items)) if j not in dense]
    s_times = np.concatenate([part[1] for _, part in sparse])
    s_lengths = np.concatenate([part[3] for _, part in sparse])
    s_channel = np.concatenate([np.full(part[1].shape[0], part[0].channel_id, np.uint16) for _, part in sparse])
    # Bytes of the dense topics that precede a sparse topic within a row (mapping order).
    s_before = np.concatenate([np.full(part[1].shape[0], int(widths[np.array(dense) < j].sum()), np.int64)
                               for j, part in sparse])
    s_flat = np.concatenate([part[2] for _, part in sparse])
    s_starts = np.concatenate(([0], np.cumsum(s_lengths[:-1])))
    order = np.argsort(s_times, kind="stable")
    s_times, s_lengths, s_channel, s_before, s_starts = (s_times[order], s_lengths[order], s_channel[order],
                                                        s_before[order], s_starts[order])
    row = np.searchsorted(times, s_times, side="left")
    on_row = (row < n) & (times[np.minimum(row, n - 1)] == s_times)
    cut = row * row_width + np.where(on_row, s_before, 0)
    # Record tables in file order: dense records at (row, topic) positions, sparse ones cut in.
    k = len(dense_items)
    prefix = np.concatenate(([0], np.cumsum(widths[:-1])))
    d_pos = (np.arange(n, dtype=np.int64)[:, None] * row_width + prefix[None, :]).reshape(-1)
    total = n * k + s_times.shape[0]
    d_index = np.arange(n * k, dtype=np.int64) + np.searchsorted(cut, d_pos, side="right")
    s_index = np.arange(s_times.shape[0], dtype=np.int64) + np.searchsorted(d_pos, cut, side="left")
    lengths = np.empty(total, np.int64)
    channel = np.empty(total, np.uint16)
    log_time = np.empty(total, np.int64)
    lengths[d_index] = np.tile(widths, n)
    channel[d_index] = np.tile(np.array([t.channel_id for t, _, _, _ in dense_items], np.uint16), n)
    log_time[d_index] = np.repeat(times, k)
    lengths[s_index], channel[s_index], log_time[s_index] = s_lengths, s_channel, s_times
    offsets = np.concatenate(([0], np.cumsum(lengths[:-1])))
    # The bytes: slices of the dense rows with the sparse records (gathered, they are few) in between.
    s_ends = np.cumsum(s_lengths)
    s_sorted = s_flat[np.repeat(s_starts - (s_ends - s_lengths), s_lengths)
                      + np.arange(int(s_ends[-1]), dtype=np.int64)]
    cuts, first = np.unique(cut, return_index=True)
    bounds = [*first.tolist(), s_times.shape[0]]
    byte_bounds = np.concatenate(([0], s_ends))
    pieces, previous = [], 0
    for g, at in enumerate(cuts.tolist()):
        pieces.append(dense_flat[previous:at])
        pieces.append(s_sorted[int(byte_bounds[bounds[g]]) : int(byte_bounds[bounds[g + 1]])])
        previous = at
    pieces.append(dense_flat[previous:])
    data = np.concatenate(pieces)
    # Handed over in the same steps as the gather of merge_gather, so the chunks (and bytes) are the same.
    ends = offsets + lengths
    a = 0
    while a < total:
        b = max(a + 1, int(np.searchsorted(ends, offsets[a] + GATHER_BYTES)))
        low = int(offsets[a])
        mcap.add_records(data[low : int(ends[b - 1])], channel[a:b], log_time[a:b], offsets[a:b] - low)
        a = b


def merge_gather(mcap: McapFileWriter, parts: list[Records]) -> None:
    """Records of several topics merged into stable time order and handed over in gather steps."""
    times = np.concatenate([p[1] for p in parts])
    lengths = np.concatenate([p[3] for p in parts])
    channel = np.concatenate([np.full(p[1].shape[0], p[0].channel_id, np.uint16) for p in parts])
    flat = np.concatenate([p[2] for p in parts])
    starts = np.concatenate(([0], np.cumsum(lengths[:-1])))
    order = np.argsort(times, kind="stable")
    lengths, starts, channel, times = lengths[order], starts[order], channel[order], times[order]
    out_offsets = np.concatenate(([0], np.cumsum(lengths[:-1])))
    ends = np.cumsum(lengths)
    a = 0
    while a < order.shape[0]:
        b = max(a + 1, int(np.searchsorted(ends, out_offsets[a] + GATHER_BYTES)))
        seg_len = lengths[a:b]
        base = out_offsets[a:b] - out_offsets[a]
        index = np.repeat(starts[a:b] - base, seg_len) + np.arange(int(seg_len.sum()), dtype=np.int64)
        mcap.add_records(flat[index], channel[a:b], times[a:b], base)
        a = b
