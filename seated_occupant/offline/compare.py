"""Compare a live node's recorded outputs with the offline ``process`` outputs of the same input bag.

For each topic present in both bags: the stamps must be the same, and the largest difference of any
number in the messages is reported relative to the r.m.s. of that topic's finite numbers (a NaN, a published
"no reading", must be a NaN in the same place). Live and offline
run the same pipeline, so the differences should be at rounding level (``process --compare``, and
``scripts/demo.sh`` prints them).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant.io.bag_messages import iter_messages
from seated_occupant.io.bag_reader import open_bag

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

__all__ = ["TopicComparison", "compare_output_bags"]


class TopicComparison(NamedTuple):
    """One topic: message counts live and offline, whether the stamps agree, max |difference| / r.m.s."""

    topic: str
    live: int
    offline: int
    same_stamps: bool
    relative_difference: float


def _numbers(message: Any) -> np.ndarray:  # Any: decoded rosbags messages are untyped
    if hasattr(message, "markers"):
        return np.array([[p.x, p.y, p.z] for m in message.markers for p in m.points], dtype=np.float64).ravel()
    if hasattr(message, "position"):
        return np.concatenate([np.asarray(message.position), np.asarray(message.velocity)])
    if hasattr(message, "accel"):
        a = message.accel
        return np.array([a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z])
    if hasattr(message, "vector"):
        return np.array([message.vector.x, message.vector.y, message.vector.z])
    return np.asarray(getattr(message, "data", ()), dtype=np.float64)


def _stamp(message: Any, index: int) -> int:  # Any: decoded rosbags messages are untyped
    header = getattr(message, "header", None)
    if header is None and getattr(message, "markers", None):
        header = message.markers[0].header
    return index if header is None else int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _decoded(bag: Path, topic: str) -> Iterator[tuple[int, np.ndarray]]:
    from seated_occupant.codec import cdr

    store = cdr.typestore()
    for k, message in enumerate(iter_messages(bag, [topic])):
        decoded = store.deserialize_cdr(message.data, message.msgtype)
        yield _stamp(decoded, k), _numbers(decoded)


def _largest_difference(live: np.ndarray, offline: np.ndarray) -> float:
    """max |live - offline| over one message's numbers; a NaN (a published "no reading", e.g. SEAT on a quiet
    axis) equals a NaN in the same place and nothing else (inf)."""
    both_nan = np.isnan(live) & np.isnan(offline)
    if np.any(np.isnan(live) != np.isnan(offline)):
        return float("inf")
    return float(np.max(np.abs(live[~both_nan] - offline[~both_nan]), initial=0.0))


def compare_output_bags(live: Path, offline: Path) -> list[TopicComparison]:
    """Every topic of ``live`` that ``offline`` also holds, compared (see the module docstring)."""
    offline_topics = {t.name for t in open_bag(offline).topics}
    results = []
    for info in open_bag(live).topics:
        if info.name not in offline_topics:
            continue
        a = dict(_decoded(live, info.name))
        b = dict(_decoded(offline, info.name))
        common = sorted(set(a) & set(b))
        worst = 0.0
        if common:
            values = np.concatenate([b[s] for s in common])
            values = values[np.isfinite(values)]
            rms = float(np.sqrt(np.mean(values ** 2))) if values.size else 0.0
            diffs = [_largest_difference(a[s], b[s]) for s in common if a[s].shape == b[s].shape and a[s].size]
            shape_ok = all(a[s].shape == b[s].shape for s in common)
            worst = (max(diffs, default=0.0) / rms if rms > 0 else float(max(diffs, default=0.0))) if shape_ok \
                else float("inf")
        results.append(TopicComparison(info.name, len(a), len(b), sorted(a) == sorted(b), float(worst)))
    return results
