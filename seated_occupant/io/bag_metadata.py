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
from typing import TYPE_CHECKING, Any, cast

from seated_occupant.errors import BagError, ParameterError

if TYPE_CHECKING:
    from pathlib import Path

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

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """The profile as rosbag2's version-9 YAML mapping (same keys, same order)."""

        def duration(value: tuple[int, int]) -> dict[str, int]:
            return {"sec": int(value[0]), "nsec": int(value[1])}

        return {"history": self.history, "depth": self.depth, "reliability": self.reliability,
                "durability": self.durability, "deadline": duration(self.deadline),
                "lifespan": duration(self.lifespan), "liveliness": self.liveliness,
                "liveliness_lease_duration": duration(self.liveliness_lease_duration),
                "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions}

    @classmethod
    def from_dict(cls, node: Mapping[str, Any]) -> QosProfile:  # Any: JSON/YAML-ready values of mixed types
        """A profile from a version-9 mapping (policies as words); ParameterError naming a bad key."""
        def integer(key: str, value: object) -> int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f"QoS {key} {value!r}: expected an integer")
            return value

        def duration(key: str) -> tuple[int, int]:
            value = node.get(key) or {}
            if not isinstance(value, Mapping):
                raise ParameterError(f"QoS {key} {value!r}: expected a mapping with sec and nsec")
            return (integer(f"{key}.sec", value.get("sec", INFINITE_DURATION[0])),
                    integer(f"{key}.nsec", value.get("nsec", INFINITE_DURATION[1])))

        return cls(history=str(node.get("history", "keep_last")), depth=integer("depth", node.get("depth", 0)),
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


def _scalar(value: Any) -> str:  # Any: parsed YAML values of any type
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    text = str(value)
    if (text and _PLAIN.match(text) and text.lower() not in _RESERVED and not text.endswith(" ")
            and not re.fullmatch(r"[-+]?[0-9][0-9_.eE+-]*", text)):
        return text
    return json.dumps(text)  # a double-quoted YAML scalar (JSON strings are valid YAML)


def _emit(value: Any, indent: int, lines: list[str]) -> None:  # Any: parsed YAML values of any type
    pad = " " * indent
    if isinstance(value, Mapping):
        for key, item in value.items():
            if (isinstance(item, Mapping) and item) or (isinstance(item, list) and item):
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


def to_yaml(document: Mapping[str, Any] | list[Any]) -> str:  # Any: JSON/YAML-ready values of mixed types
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


# Any: JSON/YAML-ready values of mixed types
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


# --- reading metadata.yaml -------------------------------------------------------------------------------

MAX_METADATA_BYTES = 64 * 2**20
"""Largest metadata.yaml read (rosbag2's, even for thousands of files and topics, is far smaller)."""
_INT64_MAX = 2**63 - 1


@dataclass(frozen=True)
class MetadataTopic:
    """One entry of ``topics_with_message_count``: name, type, count, offered QoS (mappings), serialization."""

    name: str
    msgtype: str
    message_count: int
    offered_qos: tuple[Mapping[str, Any], ...]
    serialization_format: str


@dataclass(frozen=True)
class BagMetadata:
    """The fields of a rosbag2 ``metadata.yaml`` the readers use, checked (types, ranges, required keys)."""

    storage: str
    relative_files: tuple[str, ...]
    compression_format: str
    compression_mode: str
    topics: tuple[MetadataTopic, ...]
    start_ns: int
    duration_ns: int
    message_count: int
    custom_data: Mapping[str, str]


class _Fields:
    """Typed access to one mapping of the document, each error naming the file and the key's path."""

    def __init__(self, file: str, node: object, where: str) -> None:
        self.file, self.where = file, where
        if not isinstance(node, Mapping):
            self.fail("", f"expected a mapping, got {_kind(node)}")
        self.node: Mapping[str, Any] = node  # type: ignore[assignment]  # checked a Mapping above

    def fail(self, key: str, what: str) -> None:
        path = ".".join(p for p in (self.where, key) if p)
        raise BagError(f"{self.file}: {path or 'the document'}: {what}")

    def sub(self, key: str, *, required: bool = False) -> _Fields:
        if key not in self.node and not required:
            return _Fields(self.file, {}, f"{self.where}.{key}".strip("."))
        if key not in self.node:
            self.fail(key, "missing")
        return _Fields(self.file, self.node[key], f"{self.where}.{key}".strip("."))

    def text(self, key: str, *, required: bool = False, default: str = "") -> str:
        value = self.node.get(key)
        if value is None:
            if required:
                self.fail(key, "missing")
            return default
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            self.fail(key, f"expected text, got {_kind(value)}")
        return str(value)

    def count(self, key: str, *, default: int = 0) -> int:
        value = self.node.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= _INT64_MAX:
            self.fail(key, f"expected an integer from 0 to 2^63-1, got {_kind(value)}")
        return int(value)

    def items(self, key: str, *, required: bool = False) -> list[Any]:  # Any: JSON/YAML-ready values of mixed types
        value = self.node.get(key)
        if value is None:
            if required:
                self.fail(key, "missing")
            return []
        if not isinstance(value, list):
            self.fail(key, f"expected a list, got {_kind(value)}")
        return cast("list[Any]", value)


def _kind(value: object) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text[:40]}{'...' if len(text) > 40 else ''}"


# Any: JSON/YAML-ready values of mixed types
def parse_offered_qos(value: object, *, where: str) -> tuple[Mapping[str, Any], ...]:
    """``offered_qos_profiles`` as a tuple of mappings: a YAML list (version 9) or one YAML string (up to 8)."""
    import yaml

    if isinstance(value, str):
        try:
            value = yaml.safe_load(value) if value.strip() else []
        except yaml.YAMLError as exc:
            raise BagError(f"{where}: offered_qos_profiles is not valid YAML ({getattr(exc, 'problem', None) or exc})"
                        ) from None
    if value is None:
        return ()
    if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        raise BagError(f"{where}: offered_qos_profiles: expected a list of mappings, got {_kind(value)}")
    return tuple(value)


def read_metadata(path: Path) -> BagMetadata:
    """The checked content of a rosbag2 ``metadata.yaml``; BagError (one line naming the file and key) else."""
    import yaml

    try:
        size = path.stat().st_size
        if size > MAX_METADATA_BYTES:
            raise BagError(f"{path}: {size} bytes, larger than any rosbag2 metadata file ({MAX_METADATA_BYTES} "
                        "bytes at most); not a metadata file")
        text = path.read_bytes().decode("utf-8")
        document = yaml.safe_load(text)
    except OSError as exc:
        raise BagError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise BagError(f"{path}: not a text file (byte {exc.object[exc.start]:#04x} at offset {exc.start} is not "
                    "UTF-8)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        raise BagError(f"{path}: {where}not valid YAML ({getattr(exc, 'problem', None) or exc})") from None
    file = str(path)
    root = _Fields(file, document, "")
    info = root.sub("rosbag2_bagfile_information", required=True)
    files = info.items("relative_file_paths", required=True)
    if not files or not all(isinstance(f, str) and f.strip() for f in files):
        info.fail("relative_file_paths", f"expected a list of file names, got {_kind(files)}")
    topics = []
    for k, entry in enumerate(info.items("topics_with_message_count")):
        item = _Fields(file, entry, f"{info.where}.topics_with_message_count[{k}]")
        meta = item.sub("topic_metadata", required=True)
        topics.append(MetadataTopic(meta.text("name", required=True), meta.text("type", required=True),
                                    item.count("message_count"),
                                    parse_offered_qos(meta.node.get("offered_qos_profiles"),
                                                      where=f"{file}: {meta.where}"),
                                    meta.text("serialization_format", default="cdr") or "cdr"))
    custom = info.node.get("custom_data") or {}
    if not isinstance(custom, Mapping) or not all(isinstance(v, (str, int, float)) for v in custom.values()):
        info.fail("custom_data", f"expected a mapping of text, got {_kind(custom)}")
    return BagMetadata(storage=info.text("storage_identifier", required=True), relative_files=tuple(files),
                       compression_format=info.text("compression_format"),
                       compression_mode=info.text("compression_mode"), topics=tuple(topics),
                       start_ns=info.sub("starting_time").count("nanoseconds_since_epoch"),
                       duration_ns=info.sub("duration").count("nanoseconds"),
                       message_count=info.count("message_count"),
                       custom_data={str(k): str(v) for k, v in custom.items()})
