"""CDR bytes of the live pipeline's emissions, without ROS: what the offline processor writes to its bag.

The node converts an :class:`~seated_occupant.live.outputs.Emission` to an rclpy message and DDS
serializes it; offline, the same fields become the same CDR bytes here. The per-sample topics
(Vector3Stamped, AccelStamped, JointState with its five joints) have a fixed layout for a given
frame_id and joint names, so a chunk of them is encoded column by column with numpy
(:mod:`seated_occupant.codec.cdr`); the
rare variable-size ones (Float64MultiArray curves, MarkerArray) go through rosbags' serializer. The live
node packs its messages one at a time from the same layouts (:meth:`EmissionEncoder.pack_one`), so the
bytes it publishes are the bytes this module writes to a bag. It sits in the live
pipeline, whose output types it encodes, above the codec; the node's wire encoder and ``process`` use it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np

from seated_occupant.codec import cdr
from seated_occupant.live.outputs import (
    AccelData,
    ArrayData,
    Emission,
    JointStateData,
    MarkerArrayData,
    SampleBlock,
    Vector3Data,
)

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = ["EmissionEncoder"]

Batch = dict[str, tuple[np.ndarray, "np.ndarray | list[bytes]"]]


# Any: rosbags/mcap objects and decoded messages are untyped
def _probe_layout(store: Any, msgtype: str, message: Any, leaves: Sequence[tuple[str, Any, int]],
                  strings: tuple[tuple[str, str], ...]) -> cdr.CdrLayout:
    """Layout of a message with sequences of known lengths, found by serializing it with one leaf changed.

    ``leaves`` are (dotted path, owner array, index) of every float64 leaf; the probe value has no zero
    byte, so the first byte that changes is the leaf's offset. The stamp follows the 4-byte encapsulation
    as in any stamped message.
    """
    probe = float(np.frombuffer(b"\x11" * 8, dtype="<f8")[0])
    template = bytes(store.serialize_cdr(message, msgtype))
    base = np.frombuffer(template, dtype=np.uint8)
    slots: dict[str, cdr.FieldSlot] = {"header.stamp.sec": cdr.FieldSlot(cdr.STAMP_AT, "<i4"),
                                       "header.stamp.nanosec": cdr.FieldSlot(cdr.STAMP_AT + 4, "<u4")}
    for path, owner, index in leaves:
        owner[index] = probe
        changed = np.frombuffer(bytes(store.serialize_cdr(message, msgtype)), dtype=np.uint8)
        owner[index] = 0.0
        slots[path] = cdr.FieldSlot(int(np.flatnonzero(changed != base)[0]), "<f8")
    return cdr.CdrLayout(msgtype=msgtype, strings=strings, size=len(template), template=template, slots=slots)


def _float_values(payload: Any) -> list[float]:  # Any: rosbags/mcap objects and decoded messages are untyped
    """The float64 fields of a fixed-layout payload in message declaration order, which is the order of its
    layout's float64 slots (:func:`cdr.float_fields`)."""
    if isinstance(payload, JointStateData):
        return [*payload.position.tolist(), *payload.velocity.tolist()]
    if isinstance(payload, AccelData):
        return [*payload.linear, *payload.angular]
    if isinstance(payload, Vector3Data):
        return list(payload)
    if isinstance(payload, MarkerArrayData):
        points = np.concatenate([np.ravel(m.points) for m in payload.markers]).astype(np.float64, copy=False)
        return cast("list[float]", points.tolist())
    raise TypeError(f"no fixed layout for payload {type(payload).__name__}")


def _marker_signature(payload: MarkerArrayData) -> tuple[Any, ...]:  # Any: JSON/YAML-ready values of mixed types
    """What fixes a MarkerArray's byte layout apart from stamps and point coordinates."""
    return tuple((m.namespace, m.id, m.type, np.shape(m.points), tuple(m.scale), tuple(m.color))
                 for m in payload.markers)


class EmissionEncoder:
    """Turns emissions into ``{topic: (log times, payloads)}`` batches for BagWriter.write_batch.

    ``prefix`` is prepended to every relative topic name (``/`` or ``/<namespace>/``); absolute names
    (``/diagnostics``) stay as they are. Log time = header stamp, as the node's outputs are stamped.
    """

    def __init__(self, prefix: str = "/") -> None:
        self._store = cdr.typestore()
        self._prefix = prefix if prefix.endswith("/") else prefix + "/"
        self._layouts: dict[tuple[Any, ...], cdr.CdrLayout] = {}
        self._packers: dict[tuple[Any, ...], cdr.MessagePacker] = {}

    def topic_name(self, relative: str) -> str:
        """The fully qualified name of an output topic."""
        return relative if relative.startswith("/") else self._prefix + relative

    def _fixed(self, msgtype: str, frame_id: str) -> cdr.CdrLayout:
        key = (msgtype, frame_id)
        if key not in self._layouts:
            self._layouts[key] = cdr.fixed_layout(msgtype, {"header.frame_id": frame_id}, store=self._store)
        return self._layouts[key]

    def _joint_layout(self, frame_id: str, names: tuple[str, ...]) -> cdr.CdrLayout:
        key = ("sensor_msgs/msg/JointState", frame_id, names)
        if key not in self._layouts:
            types = self._store.types
            zeros = np.zeros(len(names))
            message = types["sensor_msgs/msg/JointState"](
                types["std_msgs/msg/Header"](types["builtin_interfaces/msg/Time"](0, 0), frame_id), list(names),
                zeros.copy(), zeros.copy(), np.zeros(0))
            leaves = [(f"{field}.{k}", getattr(message, field), k) for field in ("position", "velocity")
                      for k in range(len(names))]
            self._layouts[key] = _probe_layout(self._store, "sensor_msgs/msg/JointState", message, leaves,
                                               (("header.frame_id", frame_id),))
        return self._layouts[key]

    def layout(self, emission: Emission) -> cdr.CdrLayout | None:
        """The byte layout of ``emission``'s message, or None for a payload without a fixed one (the
        Float64MultiArray curves; markers whose points are not (k, 3))."""
        payload = emission.payload
        if isinstance(payload, (Vector3Data, AccelData)):
            return self._fixed(emission.topic.ros_type, emission.frame_id)
        if isinstance(payload, JointStateData):
            return self._joint_layout(emission.frame_id, payload.name)
        if isinstance(payload, MarkerArrayData) and all(np.ndim(m.points) == 2 and np.shape(m.points)[1] == 3
                                                        for m in payload.markers):
            return self._marker_layout(emission)
        return None

    def layout_of_block(self, block: SampleBlock) -> cdr.CdrLayout:
        """The byte layout of each message of a per-sample block."""
        if block.joint_names:
            return self._joint_layout(block.frame_id, block.joint_names)
        return self._fixed(block.topic.ros_type, block.frame_id)

    def pack_one(self, emission: Emission) -> bytes | None:
        """The CDR bytes of one emission, packed into its layout's template with :mod:`struct` (a few us:
        the live node's hot path), or None for a payload without a fixed layout (see :meth:`layout`).

        The same bytes as :meth:`encode` and :meth:`serialize` give for it.
        """
        data = emission.payload
        if isinstance(data, JointStateData):
            key: tuple[Any, ...] = ("joint", emission.frame_id, data.name)
        elif isinstance(data, (AccelData, Vector3Data)):
            key = (emission.topic.ros_type, emission.frame_id)
        elif isinstance(data, MarkerArrayData):
            key = ("markers", emission.frame_id, _marker_signature(data))
        else:
            return None
        packer = self._packers.get(key)
        if packer is None:
            layout = self.layout(emission)
            if layout is None:
                return None
            packer = self._packers[key] = cdr.packer(layout)
        return packer.pack(emission.stamp_ns, _float_values(data))

    def pack_block(self, block: SampleBlock) -> list[bytes]:
        """The CDR bytes of each message of a per-sample block, one at a time (:meth:`pack_one`'s packing;
        fields the block has no column for are zero)."""
        key = ("block", block.topic.ros_type, block.frame_id, block.joint_names)
        packer = self._packers.get(key)
        if packer is None:
            packer = self._packers[key] = cdr.packer(self.layout_of_block(block))
        n = block.stamps_ns.shape[0]
        zero = [0.0] * n
        columns = [block.columns[path].tolist() if path in block.columns else zero for path in packer.fields]
        pack = packer.pack
        return [pack(stamp, values) for stamp, *values in zip(block.stamps_ns.tolist(), *columns, strict=True)]

    def encode(self, emissions: Iterable[Emission]) -> Batch:
        """Group ``emissions`` by topic (keeping their order) and serialize each group."""
        groups: dict[str, list[Emission]] = {}
        for emission in emissions:
            groups.setdefault(emission.topic.name, []).append(emission)
        return {self.topic_name(name): self._encode_group(group) for name, group in groups.items()}

    def encode_blocks(self, blocks: Iterable[SampleBlock]) -> Batch:
        """Serialize per-sample blocks column by column: ``{topic: (stamps, (n, size) uint8)}``."""
        batch: Batch = {}
        for block in blocks:
            layout = self.layout_of_block(block)
            columns: dict[str, Any] = {"header.stamp": block.stamps_ns, **block.columns}
            batch[self.topic_name(block.topic.name)] = (
                block.stamps_ns, cdr.encode(layout, block.stamps_ns.shape[0], columns))
        return batch

    def _encode_group(self, group: list[Emission]) -> tuple[np.ndarray, np.ndarray | list[bytes]]:
        """One topic's emissions: column by column where they all share one fixed layout (same frame_id,
        joint names or marker structure), else one by one through rosbags."""
        stamps = np.fromiter((e.stamp_ns for e in group), dtype=np.int64, count=len(group))
        layout = self.layout(group[0])
        if layout is None or any(self.layout(e) is not layout for e in group[1:]):
            return stamps, [self.serialize(e) for e in group]
        fields = cdr.float_fields(layout)
        rows = np.array([_float_values(e.payload) for e in group], dtype=np.float64).reshape(len(group), len(fields))
        # Every header stamp of the message (a MarkerArray has one per marker) takes the emission's stamp.
        columns: dict[str, Any] = {path[: -len(".sec")]: stamps for path in layout.slots if path.endswith("stamp.sec")}
        columns.update({path: rows[:, k] for k, path in enumerate(fields)})
        return stamps, cdr.encode(layout, len(group), columns)

    def _marker_layout(self, emission: Emission) -> cdr.CdrLayout:
        """Layout of a MarkerArray of fixed structure (markers, point counts, scales, colours, frame_id): the
        header stamps and point coordinates found by serializing it with one value changed at a time."""
        payload = cast("MarkerArrayData", emission.payload)
        key = ("visualization_msgs/msg/MarkerArray", emission.frame_id, _marker_signature(payload))
        if key in self._layouts:
            return self._layouts[key]
        zeroed = tuple(m._replace(points=np.zeros(np.shape(m.points), dtype=np.float64)) for m in payload.markers)
        base = emission._replace(stamp_ns=0, payload=MarkerArrayData(zeroed))
        template = self.serialize(base)
        reference = np.frombuffer(template, dtype=np.uint8)

        def changed(probe: Emission) -> np.ndarray:
            return np.flatnonzero(np.frombuffer(self.serialize(probe), dtype=np.uint8) != reference)

        slots: dict[str, cdr.FieldSlot] = {}
        pattern = 0x11111111  # no zero byte: every byte of the field changes
        for part, stamp, dtype in (("sec", pattern * 1_000_000_000, "<i4"), ("nanosec", pattern, "<u4")):
            offsets = changed(base._replace(stamp_ns=stamp))
            starts = offsets[::4]
            if starts.size != len(zeroed):
                raise TypeError(f"{emission.topic.name}: cannot place the marker header stamps")
            for i, offset in enumerate(starts.tolist()):
                slots[f"m{i}.stamp.{part}"] = cdr.FieldSlot(int(offset), dtype)
        probe = float(np.frombuffer(b"\x11" * 8, dtype="<f8")[0])
        for i, marker in enumerate(zeroed):
            for k in range(marker.points.size):
                points = marker.points.copy()
                points.reshape(-1)[k] = probe
                markers = (*zeroed[:i], marker._replace(points=points), *zeroed[i + 1:])
                slots[f"m{i}.p{k}"] = cdr.FieldSlot(int(changed(base._replace(payload=MarkerArrayData(markers)))[0]),
                                                     "<f8")
        layout = cdr.CdrLayout(msgtype=emission.topic.ros_type, strings=(("header.frame_id", emission.frame_id),),
                               size=len(template), template=template, slots=slots)
        self._layouts[key] = layout
        return layout

    def serialize(self, emission: Emission) -> bytes:
        """One emission through rosbags' serializer (any payload)."""
        types = self._store.types
        header = types["std_msgs/msg/Header"](
            types["builtin_interfaces/msg/Time"](*divmod(emission.stamp_ns, 1_000_000_000)), emission.frame_id)
        p = emission.payload
        vector3 = types["geometry_msgs/msg/Vector3"]
        msgtype = emission.topic.ros_type
        message: Any
        if isinstance(p, Vector3Data):
            message = types[msgtype](header, vector3(p.x, p.y, p.z))
        elif isinstance(p, AccelData):
            message = types[msgtype](header, types["geometry_msgs/msg/Accel"](vector3(*p.linear), vector3(*p.angular)))
        elif isinstance(p, JointStateData):
            message = types[msgtype](header, list(p.name), np.asarray(p.position, np.float64),
                                     np.asarray(p.velocity, np.float64), np.zeros(0))
        elif isinstance(p, ArrayData):
            data = np.ascontiguousarray(p.data, dtype=np.float64)
            rows, columns = data.shape if data.ndim == 2 else (1, data.size)
            dim = types["std_msgs/msg/MultiArrayDimension"]
            layout = types["std_msgs/msg/MultiArrayLayout"](
                [dim(",".join(p.row_labels), rows, rows * columns), dim(p.column_label, columns, columns)], 0)
            message = types[msgtype](layout, data.reshape(-1))
        elif isinstance(p, MarkerArrayData):
            message = types[msgtype]([self._marker(header, m) for m in p.markers])
        else:
            raise TypeError(f"{emission.topic.name}: no CDR conversion for payload {type(p).__name__}")
        return bytes(self._store.serialize_cdr(message, msgtype))

    def _marker(self, header: Any, marker: Any) -> Any:  # Any: rosbags/mcap objects and decoded messages are untyped
        t = self._store.types
        point, vector3 = t["geometry_msgs/msg/Point"], t["geometry_msgs/msg/Vector3"]
        pose = t["geometry_msgs/msg/Pose"](point(0.0, 0.0, 0.0), t["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0))
        color = t["std_msgs/msg/ColorRGBA"](*map(float, marker.color))
        points = [point(*map(float, row)) for row in np.asarray(marker.points, dtype=np.float64).reshape(-1, 3)]
        return t["visualization_msgs/msg/Marker"](
            header=header, ns=marker.namespace, id=int(marker.id), type=int(marker.type), action=0, pose=pose,
            scale=vector3(*map(float, marker.scale)), color=color,
            lifetime=t["builtin_interfaces/msg/Duration"](0, 0), frame_locked=False, points=points, colors=[],
            texture_resource="", texture=t["sensor_msgs/msg/CompressedImage"](
                t["std_msgs/msg/Header"](t["builtin_interfaces/msg/Time"](0, 0), ""), "", np.zeros(0, np.uint8)),
            uv_coordinates=[], text="", mesh_resource="",
            mesh_file=t["visualization_msgs/msg/MeshFile"]("", np.zeros(0, np.uint8)),
            mesh_use_embedded_materials=False)
