"""Vectorised CDR (XCDR1, little endian) encoding and decoding of fixed-layout ROS 2 messages.

A message whose strings are known in advance (``header.frame_id``) and which has no unbounded sequence
has the same byte layout for every instance: only the numbers change. :func:`fixed_layout` walks the
message definition (from rosbags' Jazzy type store) once and returns the byte offset and dtype of every
numeric leaf field plus a template of the whole serialized message; :func:`encode` then fills an
``(n, size)`` uint8 array column by column with numpy, and :func:`decode` reads columns back. The result
is byte for byte what ``rosbags.typesys`` ``serialize_cdr`` produces (``test/io/test_cdr.py``), about a
hundred times faster for long records. :class:`MessagePacker` packs one message at a time from the same
layout with :mod:`struct` (a few microseconds, where numpy's per-call overhead would dominate): what the
live node publishes, so that its bytes and the offline processor's come from one layout.

Alignment follows the CDR rules ROS 2 uses: each primitive is aligned to its own size (at most 8)
relative to the start of the payload after the 4-byte encapsulation header ``00 01 00 00``. The offsets
of that header and of a leading std_msgs/Header (:data:`PAYLOAD_AT`, :data:`STAMP_AT`,
:data:`FRAME_ID_LENGTH_AT`, :data:`FRAME_ID_AT`) are written here once, for every reader of raw messages.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from rosbags.interfaces import Nodetype

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from numpy.typing import ArrayLike

#: The 4-byte encapsulation header of little-endian XCDR1 (kind CDR_LE ``00 01``, options ``00 00``).
ENCAPSULATION_CDR_LE = b"\x00\x01\x00\x00"
#: The kind bytes of that encapsulation (the options bytes that follow carry padding only).
CDR_LE_KIND = ENCAPSULATION_CDR_LE[:2]
#: Payload offsets count from here: alignment is relative to the first byte after the encapsulation.
PAYLOAD_AT = len(ENCAPSULATION_CDR_LE)
#: A message whose first field is a std_msgs/Header begins, after the encapsulation, with the stamp's
#: int32 sec and uint32 nanosec and the uint32 length of ``header.frame_id`` (its NUL counted).
HEADER_START = struct.Struct("<iII")
#: Byte offsets in such a message: ``header.stamp`` (sec, then nanosec), the frame_id's length, its first byte.
STAMP_AT = PAYLOAD_AT
FRAME_ID_LENGTH_AT = STAMP_AT + 8
FRAME_ID_AT = PAYLOAD_AT + HEADER_START.size
_TIME = struct.Struct("<iI")  # builtin_interfaces/Time: int32 sec, uint32 nanosec

_PRIMITIVES: dict[str, str] = {
    "bool": "u1", "byte": "u1", "char": "u1", "uint8": "u1", "int8": "i1", "octet": "u1",
    "uint16": "<u2", "int16": "<i2", "uint32": "<u4", "int32": "<i4", "uint64": "<u8", "int64": "<i8",
    "float32": "<f4", "float64": "<f8",
}


@dataclass(frozen=True)
class FieldSlot:
    """One numeric leaf of a message: its byte offset in the serialized message and its numpy dtype."""

    offset: int
    dtype: str


@dataclass(frozen=True)
class CdrLayout:
    """Byte layout of one fixed-size message type with given string values.

    ``slots`` maps dotted field paths (``header.stamp.sec``, ``linear_acceleration.z``,
    ``orientation_covariance.0``) to their :class:`FieldSlot`; ``template`` is the serialized message with
    every number zero and the strings filled in.
    """

    msgtype: str
    strings: tuple[tuple[str, str], ...]
    size: int
    template: bytes
    slots: Mapping[str, FieldSlot]

    def field(self, path: str) -> FieldSlot:
        """The slot of ``path``; the error lists the numeric fields of the type."""
        try:
            return self.slots[path]
        except KeyError:
            raise ParameterError(f"{self.msgtype}: no numeric field {path!r}; fields: "
                                 f"{', '.join(self.slots)}") from None


def typestore() -> Any:  # Any: rosbags/mcap objects and decoded messages are untyped
    """rosbags' type store of ROS 2 Jazzy (message definitions, type hashes, reference serializer)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


# Any: rosbags/mcap objects and decoded messages are untyped
def fixed_layout(msgtype: str, strings: Mapping[str, str] | None = None, *, store: Any = None) -> CdrLayout:
    """Layout of ``msgtype`` (e.g. ``sensor_msgs/msg/Imu``) with the string fields set to ``strings``.

    ``strings`` maps dotted paths of string fields to their value (``{"header.frame_id": "imu_link"}``);
    strings not given are empty. Raises ParameterError for an unknown type or one with a sequence
    (variable length), which has no fixed layout.
    """
    store = typestore() if store is None else store
    strings = dict(strings or {})
    if msgtype not in store.fielddefs:
        raise ParameterError(f"message type {msgtype!r} is not a ROS 2 Jazzy type known to rosbags")
    body = bytearray()
    slots: dict[str, FieldSlot] = {}
    used: set[str] = set()

    def align(size: int) -> None:
        body.extend(b"\x00" * (-len(body) % size))

    def walk(typename: str, prefix: str) -> None:
        _, fields = store.fielddefs[typename]
        for name, (node, detail) in fields:
            path = f"{prefix}{name}"
            if node == Nodetype.BASE:
                primitive = detail[0]
                if primitive == "string":
                    text = strings.get(path, "").encode()
                    used.add(path)
                    align(4)
                    body.extend(np.uint32(len(text) + 1).tobytes() + text + b"\x00")
                else:
                    add_primitive(primitive, path)
            elif node == Nodetype.NAME:  # a nested message
                walk(detail, f"{path}.")
            elif node == Nodetype.ARRAY:  # of fixed length
                (inner_node, inner), length = detail
                if inner_node != Nodetype.BASE or inner[0] == "string":
                    raise ParameterError(f"{msgtype}: field {path} is an array of {inner!r}; only arrays of "
                                         "numbers have a fixed layout here")
                for k in range(length):
                    add_primitive(inner[0], f"{path}.{k}")
            else:
                raise ParameterError(f"{msgtype}: field {path} is a sequence (variable length); "
                                     "the vectorised encoder handles fixed-layout messages only")

    def add_primitive(primitive: str, path: str) -> None:
        dtype = _PRIMITIVES[primitive]
        size = np.dtype(dtype).itemsize
        align(size)
        slots[path] = FieldSlot(offset=PAYLOAD_AT + len(body), dtype=dtype)
        body.extend(b"\x00" * size)

    walk(msgtype, "")
    unknown = set(strings) - used
    if unknown:
        raise ParameterError(f"{msgtype}: no string field {sorted(unknown)[0]!r}")
    template = ENCAPSULATION_CDR_LE + bytes(body)
    return CdrLayout(msgtype=msgtype, strings=tuple(sorted(strings.items())), size=len(template),
                     template=template, slots=slots)


def encode(layout: CdrLayout, n: int, values: Mapping[str, ArrayLike | float], *,
           out: np.ndarray | None = None) -> np.ndarray:
    """``(n, layout.size)`` uint8 array: ``n`` serialized messages with ``values`` by dotted field path.

    Each value is a scalar (the same in every message) or an array of ``n`` values; fields not given are
    zero. ``header.stamp`` may be given as one int64 array of nanoseconds (split into sec and nanosec).
    ``out`` (an ``(n, size)`` uint8 array or view, e.g. columns of a larger record buffer) is filled in place.
    """
    if out is None:
        out = np.empty((n, layout.size), dtype=np.uint8)
    elif out.shape != (n, layout.size) or out.dtype != np.uint8:
        raise ParameterError(f"{layout.msgtype}: out has shape {out.shape}, expected ({n}, {layout.size}) uint8")
    out[:] = np.frombuffer(layout.template, dtype=np.uint8)
    for path, value in values.items():
        if path.endswith("stamp") and f"{path}.sec" in layout.slots:
            stamps_ns = np.asarray(value, dtype=np.int64)
            sec, nanosec = np.divmod(stamps_ns, 1_000_000_000)
            _put(out, layout, f"{path}.sec", sec, n)
            _put(out, layout, f"{path}.nanosec", nanosec, n)
        else:
            _put(out, layout, path, value, n)
    return out


def _put(out: np.ndarray, layout: CdrLayout, path: str, value: ArrayLike | float, n: int) -> None:
    slot = layout.field(path)
    column = np.asarray(value)
    if column.ndim and column.shape != (n,):
        raise ParameterError(f"{layout.msgtype}.{path}: {column.shape[0]} values for {n} messages")
    if np.dtype(slot.dtype).kind in "iu" and column.dtype.kind == "f":
        raise ParameterError(f"{layout.msgtype}.{path}: integer field given floating-point values")
    cells = np.broadcast_to(np.asarray(column, dtype=slot.dtype), (n,))
    width = np.dtype(slot.dtype).itemsize
    out[:, slot.offset : slot.offset + width] = np.ascontiguousarray(cells).view(np.uint8).reshape(n, width)


@dataclass(frozen=True)
class MessagePacker:
    """Packs one message of a :class:`CdrLayout` at a time: the template with the stamps and the float64
    fields written in by :mod:`struct`, runs of adjacent fields in one call (built by :func:`packer`)."""

    template: bytes
    stamp_offsets: tuple[int, ...]  # every header stamp (a MarkerArray has one per marker)
    runs: tuple[tuple[int, struct.Struct, int, int], ...]  # (offset, packer, first, end) over ``fields``
    fields: tuple[str, ...]  # the float64 leaves in packing order (dotted paths, as in ``CdrLayout.slots``)

    def pack(self, stamp_ns: int, values: Sequence[float]) -> bytes:
        """The message with every stamp ``stamp_ns`` and ``values`` (in ``fields`` order); padding stays zero."""
        buffer = bytearray(self.template)
        stamp = divmod(stamp_ns, 1_000_000_000)
        for offset in self.stamp_offsets:
            _TIME.pack_into(buffer, offset, *stamp)
        for offset, run, first, end in self.runs:
            run.pack_into(buffer, offset, *values[first:end])
        return bytes(buffer)


def float_fields(layout: CdrLayout) -> tuple[str, ...]:
    """The float64 fields of ``layout`` in the order of the serialized message (declaration order)."""
    return tuple(sorted((p for p, s in layout.slots.items() if s.dtype == "<f8"), key=lambda p: layout.slots[p].offset))


def packer(layout: CdrLayout, fields: Sequence[str] | None = None) -> MessagePacker:
    """A :class:`MessagePacker` of ``layout`` for the float64 ``fields`` (default: every float64 slot, in
    the order of the serialized message, i.e. declaration order). Every ``...stamp.sec`` / ``...stamp.nanosec``
    pair of slots (a message's ``header.stamp``, a MarkerArray's ``m<i>.stamp``) takes the message's stamp.
    """
    if fields is None:
        fields = float_fields(layout)
    offsets = []
    for path in fields:
        slot = layout.field(path)
        if slot.dtype != "<f8":
            raise ParameterError(f"{layout.msgtype}.{path}: a {slot.dtype} field; the packer writes float64 only")
        offsets.append(slot.offset)
    runs: list[list[int]] = []  # [offset, first, end]; pad bytes are never written (the template keeps them)
    for index, offset in enumerate(offsets):
        if runs and runs[-1][0] + 8 * (index - runs[-1][1]) == offset:
            runs[-1][2] = index + 1
        else:
            runs.append([offset, index, index + 1])
    stamps = tuple(slot.offset for path, slot in layout.slots.items() if path.endswith("stamp.sec")
                   and layout.slots.get(f"{path[:-4]}.nanosec") == FieldSlot(slot.offset + 4, "<u4"))
    return MessagePacker(layout.template, stamps,
                         tuple((offset, struct.Struct(f"<{end - first}d"), first, end) for offset, first, end in runs),
                         tuple(fields))


def decode(layout: CdrLayout, messages: np.ndarray, paths: list[str]) -> dict[str, np.ndarray]:
    """Columns ``paths`` of ``(n, layout.size)`` serialized messages (as encoded by :func:`encode`)."""
    result = {}
    for path in paths:
        slot = layout.field(path)
        width = np.dtype(slot.dtype).itemsize
        raw = np.ascontiguousarray(messages[:, slot.offset : slot.offset + width])
        result[path] = raw.view(slot.dtype).reshape(-1)
    return result


def stamps_ns(layout: CdrLayout, messages: np.ndarray, path: str = "header.stamp") -> np.ndarray:
    """int64 nanoseconds of the ``builtin_interfaces/Time`` field ``path`` of each message."""
    cols = decode(layout, messages, [f"{path}.sec", f"{path}.nanosec"])
    return cols[f"{path}.sec"].astype(np.int64) * 1_000_000_000 + cols[f"{path}.nanosec"].astype(np.int64)


def header_stamp_ns(data: bytes | memoryview) -> int:
    """The ``header.stamp`` of one CDR message whose first field is a std_msgs/Header, ns since the epoch.

    The 4-byte encapsulation header comes first (its second byte 1 for little endian), then the stamp's
    int32 sec and uint32 nanosec (:data:`STAMP_AT`).
    """
    order: Literal["little", "big"] = "little" if data[1] == 1 else "big"
    sec = int.from_bytes(data[STAMP_AT : STAMP_AT + 4], order, signed=True)
    return sec * 1_000_000_000 + int.from_bytes(data[STAMP_AT + 4 : FRAME_ID_LENGTH_AT], order)
