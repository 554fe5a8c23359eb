"""Where the input stream was interrupted: each bridged gap and each restart, with its stamp and length. No ROS.

The pipeline counts gaps and restarts (``gaps_bridged``, ``gap_restarts``, ``backward_restarts``,
``divergence_restarts`` of :class:`~seated_occupant.live.status.PipelineStatus`); this log keeps the first
:data:`MAX_LISTED` of them in order, so a report can say *when* they happened (and draw them on its time
axis) while a bad recording with a gap every second stays small. The counts stay the totals.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import NamedTuple

__all__ = ["MAX_LISTED", "Interruption", "InterruptionKind", "InterruptionLog"]

#: Interruptions listed per run; the counts hold how many there were in all.
MAX_LISTED = 1000


class InterruptionKind(Enum):
    """What happened at an interruption (its value names it in report.json)."""

    GAP_BRIDGED = "gap_bridged"  # a gap within max_gap_s: bridged, the model ran on
    GAP_RESTART = "gap_restart"  # a gap beyond max_gap_s: the stream restarted after it
    BACKWARD_RESTART = "backward_restart"  # the stamps went back (a loop, a clock step): restarted there
    DIVERGENCE_RESTART = "divergence_restart"  # the integration diverged: the occupant restarted there


class Interruption(NamedTuple):
    """One interruption: its kind, the stamp of the sample after it (ns) and its length in s (the interval
    before that sample: the gap, or the jump, negative when back in time; None for a divergence)."""

    kind: InterruptionKind
    stamp_ns: int
    length_s: float | None


@dataclass
class InterruptionLog:
    """The first :data:`MAX_LISTED` interruptions of a run, in the order they happened."""

    listed: list[Interruption] = field(default_factory=list)

    def add(self, kind: InterruptionKind, stamp_ns: int, length_ns: int | None) -> None:
        """One interruption at the sample stamped ``stamp_ns``, ``length_ns`` after (or before) the last."""
        if len(self.listed) < MAX_LISTED:
            self.listed.append(Interruption(kind, int(stamp_ns), None if length_ns is None else length_ns * 1e-9))

    @property
    def full(self) -> bool:
        """Whether no more are listed."""
        return len(self.listed) >= MAX_LISTED
