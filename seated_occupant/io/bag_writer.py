"""rosbag2 bag writer (MCAP storage, metadata.yaml version 9) without ROS: the package's one bag writer.

API (every timestamp is explicit, int64 nanoseconds; the log time of a message is the time you pass,
normally its header stamp, and the publish time is the same)::

    from seated_occupant.io.bag_writer import BagWriter, TopicSpec
    from seated_occupant.io.bag_metadata import SENSOR_DATA_QOS

    with BagWriter("out/road_bag", force=False, compression="zstd",
                   custom_data={"signal": "iso8608"}) as bag:
        bag.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)))
        bag.write("/imu", stamp_ns, cdr_bytes)                       # one message (e.g. from a subscription)
        bag.write_batch({"/imu": (stamps_ns, payloads)})              # many: (n,) int64 and (n, size) uint8
        bag.write_columns("/imu", stamps_ns, {"linear_acceleration.z": az},    # numpy arrays -> CDR
                          strings={"header.frame_id": "imu_link"})
        bag.write_aligned(stamps_ns, {"/imu": ({"linear_acceleration.z": az}, {"header.frame_id": "imu_link"}),
                                      "/truth": ({"vector.z": z}, None)})  # several topics, same stamps: fastest
    # leaving the block normally: out/road_bag/ holds metadata.yaml and road_bag_0.mcap

- ``TopicSpec(name, msgtype, offered_qos=..., msgdef=None, type_hash=None)``: the MCAP schema text
  (``ros2msg``) and the REP-2011 type hash default to rosbags' ROS 2 Jazzy definitions; pass them for
  types rosbags does not know. Topic names are stored fully qualified (a leading ``/`` is added).
- ``write_batch`` takes, per topic, log times and either an ``(n, size)`` uint8 array of serialized CDR
  messages (the fast path) or a sequence of ``bytes``; messages of all topics in the batch are merged into
  time order (stable: equal stamps keep the order of the mapping). Messages of one batch should not be
  older than those already written; the writer never reorders across batches.
- ``custom_data`` goes to metadata.yaml's ``custom_data`` and, with ``mcap_metadata`` (name -> string
  map), to MCAP metadata records; the ``rosbag2`` record holds the serialized metadata as rosbag2 writes it.
- Atomic: everything is written into a hidden staging folder beside the target (:mod:`.staging`, named
  after this process; stale ones of a killed run are removed first, reported through ``note``) and
  renamed at :meth:`BagWriter.close`; an exception (KeyboardInterrupt included) inside the ``with`` block
  removes the staging folder, so an interrupted run leaves a complete bag or none. An existing target is
  refused (:class:`OutputExistsError`) unless ``force``, and even then only a bag is replaced
  (:mod:`.bag_output` says what counts as one). A folder that cannot be created is an
  :class:`OutputFolderError`.
- Topic names must be valid ROS 2 names (:func:`seated_occupant.names.plain_topic`).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant import __version__
from seated_occupant.codec import cdr
from seated_occupant.codec.mcap_records import MESSAGE_HEADER
from seated_occupant.errors import BagError, OutputFolderError, ParameterError
from seated_occupant.io._time_order import Item, Payloads, add_interleaved, header_columns, message_headers, write_items
from seated_occupant.io.bag_metadata import (
    RELIABLE_QOS,
    QosProfile,
    TopicRecord,
    bag_information,
    qos_profiles_yaml,
    to_yaml,
)
from seated_occupant.io.bag_output import check_output
from seated_occupant.io.mcap_format import McapFileWriter
from seated_occupant.io.staging import remove_stale, staging_folder, swap_in
from seated_occupant.names import plain_topic

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

    from numpy.typing import ArrayLike

__all__ = ["BagWriter", "TopicSpec", "check_output"]


@dataclass(frozen=True)
class TopicSpec:
    """A topic to write: name, ROS 2 type (``pkg/msg/Type``), offered QoS, schema text and type hash."""

    name: str
    msgtype: str
    offered_qos: tuple[QosProfile, ...] = (RELIABLE_QOS,)
    msgdef: str | None = None
    type_hash: str | None = None

    @property
    def qualified_name(self) -> str:
        """The name as rosbag2 records it (fully qualified)."""
        return self.name if self.name.startswith("/") else f"/{self.name}"


@dataclass
class _Topic:
    spec: TopicSpec
    channel_id: int
    type_hash: str
    count: int = 0
    layouts: dict[tuple[tuple[str, str], ...], cdr.CdrLayout] = field(default_factory=dict)


class BagWriter:
    """Writes one rosbag2 bag (MCAP storage) atomically; see the module docstring for the API."""

    def __init__(self, path: str | os.PathLike[str], *, force: bool = False, compression: str = "zstd",
                 compression_level: int = 1, chunk_size: int = 768 * 1024,
                 custom_data: Mapping[str, str] | None = None,
                 mcap_metadata: Mapping[str, Mapping[str, str]] | None = None,
                 note: Callable[[str], None] | None = None) -> None:
        self.path = Path(path)
        if compression not in ("zstd", "none", ""):
            raise ParameterError(f"bag compression {compression!r}: use zstd or none")
        if not self.path.name or self.path.name in (".", ".."):
            raise ParameterError(f"bag path {str(path)!r}: needs a folder name")
        check_output(self.path, force=force)
        self._force = force
        self._custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._mcap_metadata = {k: dict(v) for k, v in (mcap_metadata or {}).items()}
        self._compression = "zstd" if compression == "zstd" else ""
        self._store = cdr.typestore()
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._single: list[tuple[int, str, bytes]] = []
        self._single_bytes = 0
        self._chunk_size = chunk_size
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            remove_stale(self.path.parent, self.path.name, ("replaced",))
            self._tmp = staging_folder(self.path.parent, self.path.name, note=note)
        except OSError as error:
            raise OutputFolderError(f"bag output {str(self.path)!r}: cannot create it "
                                    f"({error.strerror or error})") from None
        self.file_name = f"{self.path.name}_0.mcap"
        try:
            self._stream = open(self._tmp / self.file_name, "wb", buffering=1 << 20)  # noqa: SIM115 - closed by close()
            self._mcap = McapFileWriter(self._stream, profile="ros2", library=f"seated_occupant {__version__}",
                                        compression=self._compression, compression_level=compression_level,
                                        chunk_size=chunk_size)
        except BaseException:
            shutil.rmtree(self._tmp, ignore_errors=True)
            raise
        self._closed = False

    # --- topics ---------------------------------------------------------------------------------------

    def add_topic(self, spec: TopicSpec) -> None:
        """Register a topic (schema and channel records); a name may be added once."""
        name = plain_topic(f"{self.path}: topic", spec.name)
        if name in self._topics:
            raise ParameterError(f"{self.path}: topic {name} added twice")
        msgdef, type_hash = spec.msgdef, spec.type_hash
        if msgdef is None or type_hash is None:
            if spec.msgtype not in self._store.fielddefs:
                raise BagError(f"{self.path}: topic {name}: type {spec.msgtype!r} is not known to rosbags' Jazzy "
                               "store; pass msgdef and type_hash in the TopicSpec")
            msgdef = msgdef if msgdef is not None else self._store.generate_msgdef(spec.msgtype, ros_version=2)[0]
            type_hash = type_hash if type_hash is not None else self._store.hash_rihs01(spec.msgtype)
        if spec.msgtype not in self._schemas:
            schema_id = len(self._schemas) + 1
            self._mcap.add_schema(schema_id, spec.msgtype, "ros2msg", msgdef.encode())
            self._schemas[spec.msgtype] = schema_id
        channel_id = len(self._topics) + 1
        self._mcap.add_channel(channel_id, self._schemas[spec.msgtype], name, "cdr",
                               {"offered_qos_profiles": qos_profiles_yaml(spec.offered_qos),
                                "topic_type_hash": type_hash})
        self._topics[name] = _Topic(spec, channel_id, type_hash)

    def _topic(self, name: str) -> _Topic:
        key = name if name.startswith("/") else f"/{name}"
        try:
            return self._topics[key]
        except KeyError:
            raise ParameterError(f"{self.path}: topic {key} was not added (topics: "
                                 f"{', '.join(self._topics) or 'none'})") from None

    # --- messages -------------------------------------------------------------------------------------

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """One serialized CDR message; buffered, written in time order with the next chunk."""
        t = self._topic(topic)
        self._single.append((int(log_time_ns), t.spec.qualified_name, bytes(data)))
        self._single_bytes += len(data) + MESSAGE_HEADER.itemsize
        if self._single_bytes >= self._chunk_size:
            self._flush_single()

    def _flush_single(self) -> None:
        if not self._single:
            return
        items = sorted(self._single, key=lambda item: item[0])  # stable: equal stamps keep arrival order
        self._single, self._single_bytes = [], 0
        by_topic: dict[str, tuple[list[int], list[bytes]]] = {}
        order: list[str] = []
        for stamp, name, data in items:
            if name not in by_topic:
                by_topic[name] = ([], [])
                order.append(name)
            by_topic[name][0].append(stamp)
            by_topic[name][1].append(data)
        self._write_merged({name: (np.asarray(by_topic[name][0], np.int64), by_topic[name][1]) for name in order})

    def write_batch(self, batch: Mapping[str, tuple[ArrayLike, Payloads]]) -> None:
        """Messages of several topics (log times, payloads per topic), merged into time order."""
        self._flush_single()
        self._write_merged({name: (np.asarray(times, np.int64), payloads) for name, (times, payloads) in batch.items()})

    def write_columns(self, topic: str, log_times_ns: ArrayLike, values: Mapping[str, ArrayLike | float], *,
                      strings: Mapping[str, str] | None = None, stamp_field: str | None = "header.stamp") -> None:
        """Messages of a fixed-layout type from numpy columns by field path (see :mod:`.cdr`).

        The header stamp is the log time unless ``values`` gives it or ``stamp_field`` is None.
        """
        self.write_batch({topic: (log_times_ns, self.encode_columns(topic, log_times_ns, values, strings=strings,
                                                                    stamp_field=stamp_field))})

    def write_aligned(self, log_times_ns: ArrayLike,
                      topics: Mapping[str, tuple[Mapping[str, ArrayLike | float], Mapping[str, str] | None]], *,
                      stamp_field: str | None = "header.stamp") -> None:
        """Messages of several fixed-layout topics sharing every stamp, from columns (the fastest path).

        ``topics`` maps a topic to (values by field path, strings); each message's header stamp is its log
        time unless given. The CDR is encoded straight into the MCAP records, in time order, one message
        of each topic (in mapping order) per stamp.
        """
        self._flush_single()
        times = np.asarray(log_times_ns, np.int64)
        n = times.shape[0]
        if n == 0:
            return
        if n > 1 and not bool(np.all(times[1:] >= times[:-1])):
            raise ParameterError(f"{self.path}: log times of one batch must not decrease")
        entries = []
        for name, (values, strings) in topics.items():
            t = self._topic(name)
            key = tuple(sorted((strings or {}).items()))
            if key not in t.layouts:
                t.layouts[key] = cdr.fixed_layout(t.spec.msgtype, dict(key), store=self._store)
            columns: dict[str, Any] = dict(values)
            if stamp_field is not None and stamp_field not in columns:
                columns[stamp_field] = times
            entries.append((t, t.layouts[key], columns))
        widths = [MESSAGE_HEADER.itemsize + layout.size for _, layout, _ in entries]
        buf = np.empty((n, sum(widths)), np.uint8)
        headers = message_headers(times)
        raw_headers = headers.view(np.uint8).reshape(n, MESSAGE_HEADER.itemsize)
        col = 0
        for (t, layout, columns), width in zip(entries, widths, strict=True):
            header_columns(headers, t, width, n)
            buf[:, col : col + MESSAGE_HEADER.itemsize] = raw_headers
            cdr.encode(layout, n, columns, out=buf[:, col + MESSAGE_HEADER.itemsize : col + width])
            col += width
        add_interleaved(self._mcap, buf, widths, [t for t, _, _ in entries], times)


    def encode_columns(self, topic: str, log_times_ns: ArrayLike, values: Mapping[str, ArrayLike | float], *,
                       strings: Mapping[str, str] | None = None, stamp_field: str | None = "header.stamp"
                       ) -> np.ndarray:
        """``(n, size)`` CDR payloads of ``topic``'s type from columns (for :meth:`write_batch`)."""
        t = self._topic(topic)
        key = tuple(sorted((strings or {}).items()))
        if key not in t.layouts:
            t.layouts[key] = cdr.fixed_layout(t.spec.msgtype, dict(key), store=self._store)
        times = np.asarray(log_times_ns, np.int64)
        columns: dict[str, Any] = dict(values)
        if stamp_field is not None and stamp_field not in columns:
            columns[stamp_field] = times
        return cdr.encode(t.layouts[key], times.shape[0], columns)

    def _write_merged(self, batch: Mapping[str, tuple[np.ndarray, Payloads]]) -> None:
        items: list[Item] = []
        for name, (times, payloads) in batch.items():
            t = self._topic(name)
            n = times.shape[0]
            if n == 0:
                continue
            if len(payloads) != n:
                raise ParameterError(f"{self.path}: topic {t.spec.qualified_name}: {len(payloads)} payloads for "
                                     f"{n} stamps")
            sequence = (t.count + np.arange(n)).astype("<u4")
            if n > 1 and not bool(np.all(times[1:] >= times[:-1])):
                # Stamps that went back (a clock reset the pipeline restarts on) stamp the outputs too: the
                # file holds each topic's records in log-time order, each keeping its publish sequence.
                order = np.argsort(times, kind="stable")
                times, sequence = times[order], sequence[order]
                payloads = payloads[order] if isinstance(payloads, np.ndarray) else [payloads[i] for i in order]
            items.append((t, times, payloads, sequence))
            t.count += n
        write_items(self._mcap, items)


    # --- finishing ------------------------------------------------------------------------------------

    def close(self) -> Path:
        """Finish the MCAP file and metadata.yaml and move the bag into place; returns its path."""
        if self._closed:
            return self.path
        try:
            return self._finish()
        except BaseException:
            self.abort()
            raise

    def _finish(self) -> Path:
        self._flush_single()
        topics = [TopicRecord(name, t.spec.msgtype, t.spec.offered_qos, t.type_hash, t.count)
                  for name, t in self._topics.items()]
        start, end = self._mcap.time_range_ns or (0, 0)
        info = bag_information(storage="mcap", relative_file=self.file_name, start_ns=start, duration_ns=end - start,
                               topics=topics, custom_data=self._custom_data)
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": to_yaml(info) + "\n"})
        for name, entries in self._mcap_metadata.items():
            self._mcap.add_metadata(name, entries)
        self._mcap.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        (self._tmp / "metadata.yaml").write_text(to_yaml({"rosbag2_bagfile_information": info}) + "\n")
        check_output(self.path, force=self._force)  # re-check: something may have appeared meanwhile
        swap_in(self._tmp, self.path)
        self._closed = True
        return self.path

    def abort(self) -> None:
        """Discard everything written; the target is left as it was."""
        if self._closed:
            return
        self._closed = True
        try:
            self._mcap.close()
            self._stream.close()
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
