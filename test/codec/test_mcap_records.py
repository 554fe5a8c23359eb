"""The MCAP record layouts against the mcap library's own record writer and reader (an independent
implementation of the same specification): opcodes, record prefixes and message records byte for byte."""

from __future__ import annotations

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode as LibraryOpcode
from mcap.records import Message, Metadata
from mcap.stream_reader import MAGIC_SIZE

from seated_occupant.codec import mcap_records as R


def test_the_opcodes_are_the_mcap_librarys_enum() -> None:
    assert R.Opcode is LibraryOpcode
    assert (R.Opcode.MESSAGE, R.Opcode.CHUNK, R.Opcode.DATA_END) == (0x05, 0x06, 0x0F)
    assert len(R.MAGIC) == MAGIC_SIZE and R.MAGIC.startswith(b"\x89MCAP")


def test_message_records_are_the_librarys_bytes() -> None:
    payloads = np.arange(3 * 7, dtype=np.uint8).reshape(3, 7)
    times = np.array([5, 6, 1_700_000_000_123_456_789], np.int64)
    rows = R.message_records(4, np.arange(3), times, payloads)
    for k in range(3):
        builder = RecordBuilder()
        Message(channel_id=4, log_time=int(times[k]), data=payloads[k].tobytes(), publish_time=int(times[k]),
                sequence=k).write(builder)
        assert rows[k].tobytes() == builder.end()
    record = rows[2].tobytes()
    assert record[0] == R.Opcode.MESSAGE
    assert int.from_bytes(record[R.MESSAGE_LENGTH_AT : R.MESSAGE_LENGTH_AT + 8], "little") == 7 + R.MESSAGE_CONTENT_MIN
    assert int.from_bytes(record[R.MESSAGE_CHANNEL_AT : R.MESSAGE_CHANNEL_AT + 2], "little") == 4
    assert int.from_bytes(record[R.MESSAGE_LOG_TIME_AT : R.MESSAGE_LOG_TIME_AT + 8], "little") == times[2]
    assert record[R.MESSAGE_PAYLOAD_AT :] == payloads[2].tobytes()


def test_a_record_with_a_string_map_is_the_librarys_bytes() -> None:
    builder = RecordBuilder()
    Metadata(name="rosbag2", metadata={"a": "été", "b": "2"}).write(builder)
    assert R.record(R.Opcode.METADATA, R.string("rosbag2") + R.string_map({"b": "2", "a": "été"})) == builder.end()


def test_the_fixed_heads_have_the_sizes_of_the_specification() -> None:
    # https://mcap.dev/spec: opcode (1) + length (8); message index head + channel (2) + array length (4);
    # chunk head to the compression name's length; footer; data end.
    assert (R.RECORD_HEAD.size, R.MESSAGE_INDEX_HEAD.size, R.CHUNK_HEAD.size, R.FOOTER.size, R.DATA_END.size) == \
        (9, 15, 41, 29, 13)
    assert (R.MESSAGE_PAYLOAD_AT, R.MESSAGE_CONTENT_MIN) == (31, 22)
