"""The node's only calls below rclpy's public API, each with a fallback to the public behaviour.

Why they exist (measured, ``docs/architecture.md`` "The live node on the wire"): at 1 kHz and more one
rclpy executor round per input message costs 100-300 us of CPU here, more than the message itself, so
the input callback stays with a steady stream on a wait set of its own and takes a backlog straight from
the subscription's queue. rclpy has no public call for either, and none for the parameter overrides rcl
parsed for a node (rclcpp has ``get_parameter_overrides()``).

Each helper detects at construction whether the private call works in the installed rclpy; where it
does not, it degrades to what the public API gives (no wait, nothing taken, no overrides seen), so the
executor delivers every message one callback at a time, as for any rclpy node: slower, never wrong.
``test/ros/test_rclpy_private.py`` runs the node with every fallback forced.
"""

from __future__ import annotations

from contextlib import ExitStack
from typing import Any

__all__ = ["InputWait", "QueueTake", "parameter_overrides"]


class InputWait:
    """Waits up to a timeout for a message on one subscription or any of several, without an executor round.

    Uses rclpy's own wait-set binding (the one its executors use). Fallback: :meth:`wait` reports
    "nothing arrived" at once and the executor takes over.
    """

    def __init__(self, subscriptions: Any, context: Any) -> None:  # Any: rclpy and ROS message objects are untyped
        self._subscriptions = list(subscriptions) if isinstance(subscriptions, (list, tuple)) else [subscriptions]
        self._context = context
        self._wait_set: Any = None
        try:
            from rclpy.impl.implementation_singleton import rclpy_implementation

            with context.handle:
                self._wait_set = rclpy_implementation.WaitSet(len(self._subscriptions), 0, 0, 0, 0, 0, context.handle)
        except (ImportError, AttributeError, TypeError, RuntimeError):
            self._wait_set = None

    @property
    def available(self) -> bool:
        """Whether the private wait set works here (False: the public fallback is in use)."""
        return self._wait_set is not None

    def wait(self, timeout_s: float) -> bool:
        """Whether a message is ready within ``timeout_s`` (False at once when the context is shutting down)."""
        wait_set = self._wait_set
        if wait_set is None or not self._context.ok():
            return False
        try:
            with ExitStack() as handles:
                for subscription in self._subscriptions:
                    handles.enter_context(subscription.handle)
                handles.enter_context(self._context.handle)
                wait_set.clear_entities()
                for subscription in self._subscriptions:
                    wait_set.add_subscription(subscription.handle)
                wait_set.wait(int(timeout_s * 1e9))
                return bool(wait_set.get_ready_entities("subscription"))
        except Exception:  # noqa: BLE001 (a destroyed handle or shut-down context: the executor decides)
            return False


class QueueTake:
    """Takes the serialized messages already waiting in a raw subscription's queue.

    Uses ``subscription.handle.take_message`` (what rclpy's executor calls). Fallback: nothing is taken
    and the executor delivers each message to the callback.
    """

    def __init__(self, subscription: Any) -> None:  # Any: rclpy and ROS message objects are untyped
        self._subscription = subscription
        handle = getattr(subscription, "handle", None)
        self._available = callable(getattr(handle, "take_message", None)) and subscription.raw

    @property
    def available(self) -> bool:
        """Whether the private take works here (False: the public fallback is in use)."""
        return self._available

    def __call__(self, limit: int) -> list[bytes]:
        """Up to ``limit`` serialized messages, oldest first ([] when none wait or the fallback is in use)."""
        if not self._available:
            return []
        handle, kind = self._subscription.handle, self._subscription.msg_type
        out: list[bytes] = []
        try:
            with handle:
                while len(out) < limit:
                    taken = handle.take_message(kind, True)
                    if taken is None:
                        break
                    out.append(taken[0])
        except (AttributeError, TypeError):  # an rclpy whose binding differs: public path from now on
            self._available = False
        return out


def parameter_overrides(node: Any) -> dict[str, Any]:  # Any: rclpy and ROS message objects are untyped
    """The parameter overrides rcl gave ``node`` (``-p``, ``--params-file``, ``parameter_overrides``), by name.

    rclpy keeps them in ``Node._parameter_overrides``. Fallback: {} (the node then sees only the values
    its declared parameters took, and cannot name an undeclared override or check it before declaring).
    """
    found = getattr(node, "_parameter_overrides", None)
    return dict(found) if isinstance(found, dict) else {}
