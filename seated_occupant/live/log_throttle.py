"""A throttle for the node's log: repeated warnings of one kind become one line per period, with a count.

The pipeline reports every event (a divergence at each sample of a sustained overload, an outlier at
each bad stamp); the log shows the first of a kind at once, then counts the repeats for
:data:`THROTTLE_S` and logs one line saying how many there were and the last of them. A kind that keeps
repeating gives one line per period; the counts behind it are in /diagnostics. INFO events (the grid
rate, a reset, comfort band changes, which have their own hysteresis) are never held back. No ROS: the
caller passes the time (s, a monotonic clock) and logs what it gets back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant.live.outputs import EventKind, EventLevel, PipelineEvent

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["THROTTLE_S", "LogThrottle"]

#: At most one line per event kind in this many seconds (the first at once, then a count).
THROTTLE_S = 5.0


@dataclass
class _Window:
    opened_s: float  # when the line that opened the window was logged
    repeats: int = 0  # events of the kind held back since
    last: PipelineEvent | None = None


class LogThrottle:
    """Passes the first WARN or ERROR event of each kind, then one summary line per ``period_s``."""

    def __init__(self, period_s: float = THROTTLE_S) -> None:
        self.period_s = period_s
        self._windows: dict[EventKind, _Window] = {}

    def admit(self, events: Sequence[PipelineEvent], now_s: float) -> list[PipelineEvent]:
        """The lines to log now for ``events`` (and the summaries that fell due before them)."""
        out = self.due(now_s) if self._windows else []
        for event in events:
            if event.level < EventLevel.WARN:
                out.append(event)
                continue
            window = self._windows.get(event.kind)
            if window is None:
                self._windows[event.kind] = _Window(now_s)
                out.append(event)
            else:
                window.repeats += 1
                window.last = event
        return out

    def due(self, now_s: float, *, final: bool = False) -> list[PipelineEvent]:
        """Summary lines of the windows that ended by ``now_s`` (every window with repeats if ``final``).
        A window with repeats starts a new one (the kind is still repeating); one without closes."""
        out = []
        for kind, window in list(self._windows.items()):
            if not final and now_s - window.opened_s < self.period_s:
                continue
            if window.repeats and window.last is not None:
                last = window.last
                out.append(PipelineEvent(last.level, f"{window.repeats} more {kind.value} event(s) in the last "
                                         f"{now_s - window.opened_s:.0f} s (counted in the diagnostics); the last: "
                                         f"{last.text}", last.stamp_ns, kind))
                self._windows[kind] = _Window(now_s)
            else:
                del self._windows[kind]
        if final:
            self._windows.clear()
        return out
