"""The node's calls below rclpy's public API: each works in the installed rclpy, and each falls back to
the public behaviour where it does not (``test_node.py`` runs the node on the fallbacks over DDS)."""

from __future__ import annotations

from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from seated_occupant.ros._rclpy_private import InputWait, QueueTake, parameter_overrides  # noqa: E402


@pytest.fixture(scope="module")
def ros() -> Iterator[Any]:
    context = rclpy.context.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_the_private_calls_work_in_this_rclpy(ros: Any) -> None:
    """If this fails after an rclpy update, the node runs on the public fallback (slower at high rates):
    see docs/architecture.md, "The live node on the wire"."""
    node = rclpy.create_node("private_calls", context=ros,
                             parameter_overrides=[Parameter("sth_window_s", value=30.0)])
    try:
        subscription = node.create_subscription(Imu, "imu", lambda raw: None, 10, raw=True)
        wait, take = InputWait(subscription, ros), QueueTake(subscription)
        assert wait.available and take.available
        assert take(5) == []  # nothing queued
        assert wait.wait(0.01) is False
        publisher = node.create_publisher(Imu, "imu", 10)
        publisher.publish(Imu())
        assert wait.wait(5.0)
        assert len(take(5)) == 1 and take(5) == []
        assert parameter_overrides(node)["sth_window_s"].value == 30.0
    finally:
        node.destroy_node()


class _ChangedBinding:
    """A subscription handle whose take_message takes other arguments (a future rclpy)."""

    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None

    def take_message(self, kind: object) -> None:
        raise TypeError("take_message() takes 2 positional arguments but 3 were given")


def test_each_falls_back_to_what_the_public_api_gives() -> None:
    no_handle = SimpleNamespace(raw=True, msg_type=Imu)
    take = QueueTake(no_handle)
    assert not take.available and take(64) == []
    assert not QueueTake(SimpleNamespace(raw=False, msg_type=Imu, handle=_ChangedBinding())).available

    changed = QueueTake(SimpleNamespace(raw=True, msg_type=Imu, handle=_ChangedBinding()))
    assert changed.available and changed(64) == [] and not changed.available  # public path from now on
    assert parameter_overrides(SimpleNamespace()) == {}
    assert parameter_overrides(SimpleNamespace(_parameter_overrides=None)) == {}
    context = SimpleNamespace(handle=None, ok=lambda: True)  # no rcl context: no wait set
    wait = InputWait(SimpleNamespace(handle=None), context)
    assert not wait.available and wait.wait(1.0) is False
