"""rosbag2 metadata: offered QoS profiles and ``metadata.yaml`` in the version-9 format of Jazzy.

The field names, order and encodings follow rosbag2_storage (``yaml.hpp``, ``qos.cpp`` and the MCAP
storage plugin): from version 9 the offered QoS profiles are a YAML list with policies as words
(``keep_last``, ``reliable``, ``volatile``, ``automatic``) and durations as ``{sec, nsec}``, where
sec 9223372036 / nsec 854775807 is rmw's "infinite". The text emitted here has the layout yaml-cpp gives
(two-space indents, block lists, ``~`` for an empty custom_data, ``""`` for empty strings), so a bag
written here diffs cleanly against one recorded by ``ros2 bag record``.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from seated_occupant.errors import ParameterError

METADATA_VERSION = 9
ROS_DISTRO = "jazzy"
INFINITE_DURATION = (9223372036, 854775807)
"""rmw's RMW_DURATION_INFINITE as (sec, nsec), the value rosbag2 writes for an unset duration."""

_HISTORY = ("keep_last", "keep_all", "system_default")
_RELIABILITY = ("reliable", "best_effort", "system_default", "best_available")
_DURABILITY = ("volatile", "transient_local", "system_default", "best_available")
_LIVELINESS = ("automatic", "manual_by_topic", "system_default", "best_available")


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile as rosbag2 stores it (durations as (sec, nsec); the default is infinite)."""

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: tuple[int, int] = INFINITE_DURATION
    lifespan: tuple[int, int] = INFINITE_DURATION
    liveliness: str = "automatic"
    liveliness_lease_duration: tuple[int, int] = INFINITE_DURATION
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (("history", _HISTORY), ("reliability", _RELIABILITY), ("durability", _DURABILITY),
                              ("liveliness", _LIVELINESS)):
            value = getattr(self, name)
            if value not in allowed:
                raise ParameterError(f"QoS {name} {value!r}: expected one of {', '.join(allowed)}")
        if isinstance(self.depth, bool) or not isinstance(self.depth, int) or self.depth < 0:
            raise ParameterError(f"QoS depth {self.depth!r}: expected an integer >= 0")

    def as_dict(self) -> dict[str, Any]:
        """The profile as rosbag2's version-9 YAML mapping (same keys, same order)."""

        def duration(value: tuple[int, int]) -> dict[str, int]:
            return {"sec": int(value[0]), "nsec": int(value[1])}

        return {"history": self.history, "depth": self.depth, "reliability": self.reliability,
                "durability": self.durability, "deadline": duration(self.deadline),
                "lifespan": duration(self.lifespan), "liveliness": self.liveliness,
                "liveliness_lease_duration": duration(self.liveliness_lease_duration),
                "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions}

    @classmethod
    def from_dict(cls, node: Mapping[str, Any]) -> QosProfile:
        """A profile from a version-9 mapping (policies as words)."""
        def duration(key: str) -> tuple[int, int]:
            value = node.get(key) or {}
            return int(value.get("sec", INFINITE_DURATION[0])), int(value.get("nsec", INFINITE_DURATION[1]))

        return cls(history=str(node.get("history", "keep_last")), depth=int(node.get("depth", 0)),
                   reliability=str(node.get("reliability", "reliable")),
                   durability=str(node.get("durability", "volatile")), deadline=duration("deadline"),
                   lifespan=duration("lifespan"), liveliness=str(node.get("liveliness", "automatic")),
                   liveliness_lease_duration=duration("liveliness_lease_duration"),
                   avoid_ros_namespace_conventions=bool(node.get("avoid_ros_namespace_conventions", False)))


RELIABLE_QOS = QosProfile()
"""rclcpp's default publisher profile: keep_last 10, reliable, volatile."""
SENSOR_DATA_QOS = QosProfile(depth=5, reliability="best_effort")
"""rmw_qos_profile_sensor_data: keep_last 5, best_effort, volatile (what IMU drivers offer)."""


# --- YAML in yaml-cpp's block layout ---------------------------------------------------------------------

_PLAIN = re.compile(r"^[A-Za-z0-9_./][A-Za-z0-9_./ -]*$")
_RESERVED = {"true", "false", "yes", "no", "on", "off", "null", "~", "y", "n"}


def _scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    text = str(value)
    if (text and _PLAIN.match(text) and text.lower() not in _RESERVED and not text.endswith(" ")
            and not re.fullmatch(r"[-+]?[0-9][0-9_.eE+-]*", text)):
        return text
    return json.dumps(text)  # a double-quoted YAML scalar (JSON strings are valid YAML)


def _emit(value: Any, indent: int, lines: list[str]) -> None:
    pad = " " * indent
    if isinstance(value, Mapping):
        for key, item in value.items():
            if isinstance(item, Mapping) and item:
                lines.append(f"{pad}{key}:")
                _emit(item, indent + 2, lines)
            elif isinstance(item, list) and item:
                lines.append(f"{pad}{key}:")
                _emit(item, indent + 2, lines)
            elif item is None or (isinstance(item, Mapping) and not item):
                lines.append(f"{pad}{key}: ~")
            elif isinstance(item, list):
                lines.append(f"{pad}{key}: []")
            else:
                lines.append(f"{pad}{key}: {_scalar(item)}")
    else:
        for item in value:
            sub: list[str] = []
            if isinstance(item, (Mapping, list)):
                _emit(item, indent + 2, sub)
                sub[0] = f"{pad}- {sub[0][indent + 2:]}"
                lines.extend(sub)
            else:
                lines.append(f"{pad}- {_scalar(item)}")


def to_yaml(document: Mapping[str, Any] | list[Any]) -> str:
    """Block YAML of ``document`` (mappings, lists, str, int, bool, None) in yaml-cpp's layout."""
    lines: list[str] = []
    _emit(document, 0, lines)
    return "\n".join(lines)


def qos_profiles_yaml(profiles: Sequence[QosProfile]) -> str:
    """The MCAP channel metadata value ``offered_qos_profiles``: the profile list as a YAML document."""
    return to_yaml([p.as_dict() for p in profiles]) if profiles else "[]"


@dataclass(frozen=True)
class TopicRecord:
    """One topic of a written bag, as metadata.yaml lists it."""

    name: str
    msgtype: str
    offered_qos: tuple[QosProfile, ...]
    type_hash: str
    message_count: int


def bag_information(*, storage: str, relative_file: str, start_ns: int, duration_ns: int,
                    topics: Sequence[TopicRecord], custom_data: Mapping[str, str],
                    compression_format: str = "", compression_mode: str = "") -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a one-file bag (version 9, Jazzy)."""
    total = sum(t.message_count for t in topics)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": storage,
        "duration": {"nanoseconds": int(duration_ns)},
        "starting_time": {"nanoseconds_since_epoch": int(start_ns)},
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                "offered_qos_profiles": [q.as_dict() for q in t.offered_qos],
                                "type_description_hash": t.type_hash},
             "message_count": t.message_count}
            for t in topics],
        "compression_format": compression_format,
        "compression_mode": compression_mode,
        "relative_file_paths": [relative_file],
        "files": [{"path": relative_file, "starting_time": {"nanoseconds_since_epoch": int(start_ns)},
                   "duration": {"nanoseconds": int(duration_ns)}, "message_count": total}],
        "custom_data": dict(custom_data) or None,
        "ros_distro": ROS_DISTRO,
    }
