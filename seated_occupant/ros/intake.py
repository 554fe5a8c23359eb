"""How the node's input messages reach it when ``processing_period_s`` > 0: taken from the queues by a timer.

With ``processing_period_s`` = 0 (the default) every input message wakes the node's input callback, which
processes it at once (the lowest latency; ``ros/node.py``). At 1 kHz that is a thousand wake-ups a second
and a thousand one-sample passes through the pipeline, most of the node's CPU. With a period > 0 the input
subscriptions sit in a :class:`TimerTakes` callback group: the executor leaves an entity of a group that
cannot execute out of its wait set, so messages only queue (in the subscription's own history, up to its
depth) and wake nothing; a timer every period takes what has queued (:class:`Inbox`) and the node pushes
it through the pipeline's array path in one go. The price is latency: a message waits up to one period
(half of one on average) before it is processed, and its outputs go out after those of the messages
queued before it. The messages themselves are the same (``test/ros/test_node_period.py``).

The take is the one call of the burst path below rclpy's public API
(:class:`~seated_occupant.ros._rclpy_private.QueueTake`). Where it does not work the group lets the
executor deliver each message as usual and the callback only stores it for the next tick
(:meth:`Inbox.store`): the same messages at the same latency, without the CPU saving.
"""

from __future__ import annotations

from typing import Any

from rclpy.callback_groups import CallbackGroup

from seated_occupant.ros._rclpy_private import QueueTake

__all__ = ["TICK_MAX", "Inbox", "TimerTakes"]

#: The most messages one tick takes from one input (more wait for the next tick): bounds the time one
#: tick holds the executor, far above what a period of a 1 kHz input queues.
TICK_MAX = 4096


class TimerTakes(CallbackGroup):
    """The callback group of subscriptions whose queues a timer takes: while ``taken`` (set once the take
    is known to work), the executor neither waits on them nor runs their callbacks."""

    def __init__(self) -> None:
        super().__init__()
        self.taken = False

    def can_execute(self, entity: Any) -> bool:  # Any: rclpy entities are untyped
        """Whether the executor may wait on and run ``entity``: only on the fallback."""
        return not self.taken

    def beginning_execution(self, entity: Any) -> bool:  # Any: rclpy entities are untyped
        """As :meth:`can_execute` (callbacks run concurrently only on a multi-threaded executor)."""
        return not self.taken

    def ending_execution(self, entity: Any) -> None:  # Any: rclpy entities are untyped
        """Nothing to release."""


class Inbox:
    """One input subscription's messages between two ticks: what its queue holds, after what the executor
    delivered to :meth:`store` (the fallback)."""

    def __init__(self) -> None:
        self._stored: list[bytes] = []
        self._take: QueueTake | None = None
        self._group: TimerTakes | None = None

    def bind(self, subscription: Any, group: TimerTakes) -> None:  # Any: rclpy entities are untyped
        """Take from ``subscription`` (created in ``group`` with :meth:`store` as its callback) from now on."""
        self._take, self._group = QueueTake(subscription), group
        group.taken = self._take.available

    @property
    def taken(self) -> bool:
        """Whether the queue is taken (False: the fallback, the executor delivers each message)."""
        return self._take is not None and self._take.available

    def store(self, raw: bytes) -> None:
        """The subscription's callback: keep a message the executor delivered until the next tick."""
        self._stored.append(raw)

    def drain(self, limit: int = TICK_MAX) -> list[bytes]:
        """Up to ``limit`` messages, oldest first: those stored, then those queued."""
        out, self._stored = self._stored[:limit], self._stored[limit:]
        if self._take is not None and self._group is not None and len(out) < limit:
            out += self._take(limit - len(out))
            self._group.taken = self._take.available  # a binding that failed: the executor delivers again
        return out
