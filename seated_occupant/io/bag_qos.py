"""QoS of recorded topics, ROS-free: what a bag says its publishers offered, and user overrides.

rosbag2 stores per topic the list of QoS profiles its publishers offered (``offered_qos_profiles``). A
replayed topic is published with that profile when all publishers agreed; when they differed it falls
back to the weakest common promise (best effort if any was best effort, volatile if any was volatile),
as ``ros2 bag play`` does, and says so. ``--qos-profile-overrides-path`` takes rosbag2's YAML format:
``{topic: {reliability: reliable, durability: transient_local, history: keep_last, depth: 10}}``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from enum import Enum
from pathlib import Path
from typing import Any, NamedTuple

from seated_occupant.errors import ConfigFileError
from seated_occupant.io._text import read_text_file

__all__ = [
    "DEFAULT_QOS",
    "Durability",
    "History",
    "QosSpec",
    "Reliability",
    "combine_offered",
    "load_qos_overrides",
    "qos_from_profile",
]


class Reliability(Enum):
    """Whether lost samples are resent."""

    RELIABLE = "reliable"
    BEST_EFFORT = "best_effort"


class Durability(Enum):
    """Whether late subscribers get the last messages."""

    VOLATILE = "volatile"
    TRANSIENT_LOCAL = "transient_local"


class History(Enum):
    """How many messages the middleware keeps per topic."""

    KEEP_LAST = "keep_last"
    KEEP_ALL = "keep_all"


class QosSpec(NamedTuple):
    """The QoS policies replay and record act on (deadline, lifespan and liveliness stay default)."""

    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    history: History = History.KEEP_LAST
    depth: int = 10

    def describe(self) -> str:
        """Short text such as ``reliable/volatile/keep_last(10)``."""
        depth = f"({self.depth})" if self.history is History.KEEP_LAST else ""
        return f"{self.reliability.value}/{self.durability.value}/{self.history.value}{depth}"


DEFAULT_QOS = QosSpec()
"""rclcpp's default (reliable, volatile, keep last 10): used where a bag records no profile."""


# rmw's enum values, which rosbag2 wrote as numbers in offered_qos_profiles up to metadata version 8.
_RMW_HISTORY = {1: "keep_last", 2: "keep_all"}
_RMW_RELIABILITY = {1: "reliable", 2: "best_effort"}
_RMW_DURABILITY = {1: "transient_local", 2: "volatile"}


def _policy(value: Any, numbers: Mapping[int, str]) -> str:  # Any: parsed YAML/JSON values of mixed types
    if isinstance(value, int) and not isinstance(value, bool):
        return numbers.get(value, "")
    return str(value).strip().lower()


def qos_from_profile(profile: Mapping[str, Any]) -> QosSpec:  # Any: JSON/YAML-ready values of mixed types
    """A QosSpec from one of rosbag2's ``offered_qos_profiles`` entries (policies as words, version 9, or as
    rmw numbers, up to version 8); system-default and unknown policies become the defaults."""
    reliability = (Reliability.BEST_EFFORT if _policy(profile.get("reliability"), _RMW_RELIABILITY) == "best_effort"
                   else Reliability.RELIABLE)
    durability = (Durability.TRANSIENT_LOCAL
                  if _policy(profile.get("durability"), _RMW_DURABILITY) == "transient_local" else Durability.VOLATILE)
    history = History.KEEP_ALL if _policy(profile.get("history"), _RMW_HISTORY) == "keep_all" else History.KEEP_LAST
    try:
        depth = int(profile.get("depth") or 0)
    except (TypeError, ValueError):
        depth = 0
    return QosSpec(reliability, durability, history, depth if depth > 0 else DEFAULT_QOS.depth)


def combine_offered(profiles: Sequence[QosSpec]) -> tuple[QosSpec, str | None]:
    """The profile to publish a topic with, and a note when its publishers offered different profiles."""
    if not profiles:
        return DEFAULT_QOS, None
    if all(p == profiles[0] for p in profiles):
        return profiles[0], None
    reliability = (Reliability.BEST_EFFORT if any(p.reliability is Reliability.BEST_EFFORT for p in profiles)
                   else Reliability.RELIABLE)
    durability = (Durability.VOLATILE if any(p.durability is Durability.VOLATILE for p in profiles)
                  else Durability.TRANSIENT_LOCAL)
    combined = QosSpec(reliability, durability, History.KEEP_LAST, max(p.depth for p in profiles))
    offered = ", ".join(sorted({p.describe() for p in profiles}))
    return combined, f"publishers offered different QoS ({offered}); using {combined.describe()}"


def _enum_value(kind: type[Enum], value: object, where: str) -> Any:  # Any: parsed YAML/JSON values of mixed types
    text = str(value).strip().lower()
    for member in kind:
        if member.value == text:
            return member
    allowed = ", ".join(m.value for m in kind)
    raise ConfigFileError(f"{where}: {value!r} is not a {kind.__name__.lower()} ({allowed})")


def _parse_override(entry: object, where: str) -> QosSpec:
    if not isinstance(entry, Mapping):
        raise ConfigFileError(f"{where}: expected a mapping of QoS policies, got {entry!r}")
    known = {"reliability", "durability", "history", "depth"}
    unknown = sorted(set(map(str, entry)) - known)
    if unknown:
        raise ConfigFileError(f"{where}: unknown QoS policy {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    spec = DEFAULT_QOS
    if "reliability" in entry:
        spec = spec._replace(reliability=_enum_value(Reliability, entry["reliability"], f"{where}.reliability"))
    if "durability" in entry:
        spec = spec._replace(durability=_enum_value(Durability, entry["durability"], f"{where}.durability"))
    if "history" in entry:
        spec = spec._replace(history=_enum_value(History, entry["history"], f"{where}.history"))
    if "depth" in entry:
        depth = entry["depth"]
        if isinstance(depth, bool) or not isinstance(depth, int) or depth < 1:
            raise ConfigFileError(f"{where}.depth: {depth!r} is not a positive integer")
        spec = spec._replace(depth=depth)
    return spec


def _kind(node: Any) -> str:  # Any: parsed YAML/JSON values of mixed types
    import yaml

    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    return f"the value {node.value!r:.60}"


def load_qos_overrides(path: str | Path) -> dict[str, QosSpec]:
    """Per-topic QoS from a rosbag2-style overrides YAML file; every error is one line naming the file, the
    line and what is wrong (aliases are refused: the file is small and written out)."""
    import yaml

    file = Path(path)
    where = f"QoS overrides file {str(file)!r}"
    text = read_text_file(file, where=where, error=ConfigFileError)
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise ConfigFileError(f"{where} line {event.start_mark.line + 1}: an alias (*{event.anchor}), "
                                      "expected the policies written out")
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        at = f" line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ConfigFileError(f"{where}{at}: not valid YAML ({problem})") from None
    if not isinstance(root, yaml.MappingNode) or not isinstance(data, Mapping):
        kind = "an empty file" if root is None else f"line {root.start_mark.line + 1}: {_kind(root)}"
        raise ConfigFileError(f"{where}: {kind}, expected a mapping of topic names to QoS policies")
    lines = [key.start_mark.line + 1 for key, _ in root.value]
    if len(lines) != len(data):
        seen: set[str] = set()
        for key, _ in root.value:
            if key.value in seen:
                raise ConfigFileError(f"{where} line {key.start_mark.line + 1}: topic {key.value} is given twice")
            seen.add(key.value)
    return {str(topic): _parse_override(entry, f"{where} line {line}: {topic}")
            for line, (topic, entry) in zip(lines, data.items(), strict=True)}
