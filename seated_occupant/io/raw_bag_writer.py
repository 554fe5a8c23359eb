"""Writes already-serialized messages of any standard type into a rosbag2 MCAP bag (ROS-free).

Used by replay's harness mode, which records a node's outputs as received bytes. Built on rosbags'
rosbag2 writer (metadata.yaml version 9, offered QoS per topic, type definitions from rosbags' Jazzy
type store). Every write passes an explicit log time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seated_occupant.errors import ParameterError
from seated_occupant.io.bag_qos import Durability, History, QosSpec, Reliability

__all__ = ["RawBagWriter"]


def _rosbags_qos(spec: QosSpec) -> Any:
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

    infinite = QosTime(0x7FFFFFFF, 0xFFFFFFFF)  # rosbag2 writes "infinity" this way
    return Qos(
        QosHistory.KEEP_ALL if spec.history is History.KEEP_ALL else QosHistory.KEEP_LAST, spec.depth,
        QosReliability.BEST_EFFORT if spec.reliability is Reliability.BEST_EFFORT else QosReliability.RELIABLE,
        QosDurability.TRANSIENT_LOCAL if spec.durability is Durability.TRANSIENT_LOCAL else QosDurability.VOLATILE,
        infinite, infinite, QosLiveliness.AUTOMATIC, infinite, False)


class RawBagWriter:
    """A rosbag2 folder with MCAP storage (zstd chunks), written from serialized CDR messages."""

    def __init__(self, path: Path, *, metadata: Mapping[str, str], compress: bool = True) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
        from rosbags.typesys import Stores, get_typestore

        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in metadata.items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        self._connections: dict[str, Any] = {}

    def add_topic(self, topic: str, type_name: str, offered: Sequence[QosSpec]) -> None:
        """Register a topic with its type and the QoS its publishers offered."""
        if type_name not in self._typestore.fielddefs:
            raise ParameterError(f"{topic}: type {type_name} has no definition in rosbags' Jazzy type store; "
                                 "only standard types can be recorded")
        self._connections[topic] = self._writer.add_connection(
            topic, type_name, typestore=self._typestore, offered_qos_profiles=[_rosbags_qos(q) for q in offered])

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialized message with its log time, ns since the epoch."""
        self._writer.write(self._connections[topic], log_time_ns, data)

    def close(self) -> None:
        """Write the summary and metadata.yaml; the bag is complete afterwards."""
        self._writer.close()

    def abort(self) -> None:
        """Stop writing without finishing (the caller removes the folder)."""
        self._writer.abort()
