"""QoS of replayed topics from a bag's offered profiles and from rosbag2-style override files (no ROS)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from seated_occupant.errors import ConfigFileError
from seated_occupant.io.bag_qos import (
    DEFAULT_QOS,
    Durability,
    History,
    QosSpec,
    Reliability,
    combine_offered,
    load_qos_overrides,
)

if TYPE_CHECKING:
    from pathlib import Path


def test_agreeing_publishers_keep_their_profile_and_differing_ones_get_the_weakest_promise() -> None:
    latched = QosSpec(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, History.KEEP_LAST, 1)
    assert combine_offered([latched, latched]) == (latched, None)
    assert combine_offered([]) == (DEFAULT_QOS, None)
    sensor = QosSpec(Reliability.BEST_EFFORT, Durability.VOLATILE, History.KEEP_LAST, 5)
    combined, note = combine_offered([latched, sensor])
    assert combined == QosSpec(Reliability.BEST_EFFORT, Durability.VOLATILE, History.KEEP_LAST, 5)
    assert note is not None and "different QoS" in note


def test_override_file_in_rosbag2_format(tmp_path: Path) -> None:
    path = tmp_path / "qos.yaml"
    path.write_text("/imu:\n  reliability: best_effort\n  depth: 100\n/tf_static:\n  durability: transient_local\n")
    overrides = load_qos_overrides(path)
    assert overrides["/imu"] == QosSpec(Reliability.BEST_EFFORT, Durability.VOLATILE, History.KEEP_LAST, 100)
    assert overrides["/tf_static"].durability is Durability.TRANSIENT_LOCAL


@pytest.mark.parametrize(("text", "needle"), [
    ("/imu:\n  reliability: sometimes\n", "'sometimes' is not a reliability"),
    ("/imu:\n  depth: 0\n", "/imu.depth: 0"),
    ("/imu:\n  deadline: 3\n", "unknown QoS policy deadline"),
    ("- a\n", "expected a mapping"),
])
def test_bad_override_files_are_named(tmp_path: Path, text: str, needle: str) -> None:
    path = tmp_path / "qos.yaml"
    path.write_text(text)
    with pytest.raises(ConfigFileError, match="qos.yaml") as info:
        load_qos_overrides(path)
    assert needle in str(info.value)


@pytest.mark.parametrize(("profile", "expected"), [
    ({"history": "keep_last", "depth": 5, "reliability": "best_effort", "durability": "volatile"},
     QosSpec(Reliability.BEST_EFFORT, Durability.VOLATILE, History.KEEP_LAST, 5)),  # version 9: words
    ({"history": 1, "depth": 1, "reliability": 1, "durability": 1},
     QosSpec(Reliability.RELIABLE, Durability.TRANSIENT_LOCAL, History.KEEP_LAST, 1)),  # up to 8: rmw numbers
    ({"history": 2, "depth": 0, "reliability": 2, "durability": 2},
     QosSpec(Reliability.BEST_EFFORT, Durability.VOLATILE, History.KEEP_ALL, 10)),
    ({"history": "system_default", "depth": 0, "reliability": "system_default", "durability": 0}, DEFAULT_QOS),
])
def test_offered_profiles_as_rosbag2_stores_them(profile: dict[str, object], expected: QosSpec) -> None:
    from seated_occupant.io.bag_qos import qos_from_profile

    assert qos_from_profile(profile) == expected
