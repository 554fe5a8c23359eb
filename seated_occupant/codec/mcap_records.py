"""MCAP records (format version 0, https://mcap.dev/spec): the opcodes and the byte layouts, written once.

The file writer (:mod:`seated_occupant.io.mcap_format`), the chunk and index reader
(:mod:`seated_occupant.io.mcap_index`) and their errors take every opcode, magic, record prefix and field
offset from here. The opcodes are the ``mcap`` library's own :class:`~mcap.opcode.Opcode` enum (an
``IntEnum``: it packs with :mod:`struct` and compares with numpy arrays as the number it is). Every record
is an opcode byte, a uint64 length of its content, and the content; strings are a uint32 byte length and
UTF-8 bytes, maps a uint32 byte length and their entries. This module knows nothing of files or ROS.
"""

from __future__ import annotations

import struct
from typing import TYPE_CHECKING

import numpy as np
from mcap.opcode import Opcode

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "CHUNK_HEAD",
    "DATA_END",
    "FOOTER",
    "MAGIC",
    "MESSAGE_CHANNEL_AT",
    "MESSAGE_CONTENT_MIN",
    "MESSAGE_HEADER",
    "MESSAGE_INDEX_HEAD",
    "MESSAGE_LENGTH_AT",
    "MESSAGE_LOG_TIME_AT",
    "MESSAGE_PAYLOAD_AT",
    "RECORD_HEAD",
    "Opcode",
    "message_records",
    "record",
    "string",
    "string_map",
]

MAGIC = b"\x89MCAP0\r\n"
RECORD_HEAD = struct.Struct("<BQ")  # every record: opcode, content length
"""Opcode and content length, the first 9 bytes of every record."""

# Message record: opcode u8, record length u64, channel u16, sequence u32, log_time u64, publish_time u64.
MESSAGE_HEADER = np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                           ("log_time", "<u8"), ("publish_time", "<u8")])
"""The fixed head of a message record; its payload follows."""


def _offset(name: str) -> int:
    fields = MESSAGE_HEADER.fields
    assert fields is not None  # a structured dtype
    return int(fields[name][1])


MESSAGE_LENGTH_AT = _offset("length")  # 1
MESSAGE_CHANNEL_AT = _offset("channel")  # 9
MESSAGE_LOG_TIME_AT = _offset("log_time")  # 15
MESSAGE_PAYLOAD_AT: int = MESSAGE_HEADER.itemsize  # 31
MESSAGE_CONTENT_MIN = MESSAGE_PAYLOAD_AT - RECORD_HEAD.size  # 22: a message's content without its payload
assert MESSAGE_PAYLOAD_AT == 31

MESSAGE_INDEX_HEAD = struct.Struct("<BQHI")
"""Message index record: opcode, length, channel, byte length of its (uint64 log time, uint64 offset) pairs."""
CHUNK_HEAD = struct.Struct("<BQQQQII")
"""Chunk record up to its compression name: opcode, length, message start and end time, uncompressed size,
CRC-32 (0: not computed), compression name length; the name and the uint64 records length follow."""
FOOTER = struct.Struct("<BQQQI")
"""Footer record: opcode, length, summary start, summary offset start, summary CRC; the magic follows."""
DATA_END = struct.Struct("<BQI")
"""Data end record: opcode, length, data section CRC (0: not computed)."""


def string(text: str) -> bytes:
    """An MCAP string: uint32 byte length, UTF-8 bytes."""
    data = text.encode()
    return struct.pack("<I", len(data)) + data


def string_map(entries: Mapping[str, str]) -> bytes:
    """An MCAP map of strings (sorted by key): uint32 byte length, then key and value of each entry."""
    body = b"".join(string(k) + string(v) for k, v in sorted(entries.items()))
    return struct.pack("<I", len(body)) + body


def record(opcode: Opcode, content: bytes) -> bytes:
    """One MCAP record: opcode, u64 content length, content."""
    return RECORD_HEAD.pack(opcode, len(content)) + content


def message_records(channel: int, sequence: np.ndarray, log_time: np.ndarray, payloads: np.ndarray) -> np.ndarray:
    """``(n, 31 + size)`` uint8 rows: MCAP message records of one channel with fixed-size ``payloads``.

    ``payloads`` is ``(n, size)`` uint8; publish time is the log time (int64 ns).
    """
    n, size = payloads.shape
    headers = np.empty(n, MESSAGE_HEADER)
    headers["opcode"] = Opcode.MESSAGE
    headers["length"] = size + MESSAGE_CONTENT_MIN
    headers["channel"] = channel
    headers["sequence"] = sequence
    headers["log_time"] = log_time
    headers["publish_time"] = log_time
    rows = np.empty((n, MESSAGE_PAYLOAD_AT + size), np.uint8)
    rows[:, :MESSAGE_PAYLOAD_AT] = headers.view(np.uint8).reshape(n, MESSAGE_PAYLOAD_AT)
    rows[:, MESSAGE_PAYLOAD_AT:] = payloads
    return rows
