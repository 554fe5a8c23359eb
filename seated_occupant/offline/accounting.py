"""A report's accounting: what became of the input samples, in totals. Light: no numpy.

The totals derive from the one accounting of drops (:class:`~seated_occupant.live.drops.Dropped`: every
count of the pipeline named ``dropped_<reason>``, and only those, is a dropped sample): its *invalid*
samples (non-finite, out of range) are the accounting's ``invalid_samples``, its *out of stream* ones (a
stamp that does not continue the stream, no stamp, a message that could not be decoded) its
``dropped_samples``.

Where the stream was interrupted is listed too (``interruptions``): each bridged gap and each restart, its
stamp, its time from the bag start (the time axis of the report's time histories) and its length, the first
:data:`~seated_occupant.live.interruptions.MAX_LISTED` of them, beside how many there were in all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from seated_occupant.offline._json import JsonValue, Reader

from seated_occupant.live.drops import Dropped
from seated_occupant.live.interruptions import MAX_LISTED, Interruption, InterruptionKind

__all__ = ["Accounting", "ListedInterruption"]

_RESTARTS = ("gap_restarts", "backward_restarts", "divergence_restarts")
_COUNTS = ("dropped_samples", "invalid_samples", "gaps_bridged", "model_restarts", "resets")


@dataclass(frozen=True)
class ListedInterruption:
    """One gap or restart of the input: ``kind`` (an :class:`InterruptionKind` value), the stamp of the sample
    after it (ns), its time from the bag start (s) and its length (s: the interval before that sample,
    negative for a jump back in time; None for a divergence)."""

    kind: str
    stamp_ns: int
    t_s: float
    length_s: float | None

    def to_dict(self) -> dict[str, JsonValue]:
        """The entry in ``accounting.interruptions.listed``."""
        return {"kind": self.kind, "stamp_ns": self.stamp_ns, "t_s": self.t_s, "length_s": self.length_s}


@dataclass(frozen=True)
class Accounting:
    """A report's totals of what became of the input (the ``input`` block has every count)."""

    dropped_samples: int  # stamp or message unusable (Dropped.out_of_stream)
    invalid_samples: int  # value unusable (Dropped.invalid)
    gaps_bridged: int
    model_restarts: int  # after a long gap, back in time, or a divergence
    resets: int
    interruptions: tuple[ListedInterruption, ...] = ()  # the first MAX_LISTED gaps and restarts, in order

    @property
    def interruptions_total(self) -> int:
        """Gaps bridged and restarts in all (listed or not)."""
        return self.gaps_bridged + self.model_restarts

    @classmethod
    def of(cls, counts: Mapping[str, int], interruptions: Iterable[Interruption] = (), start_ns: int = 0,
           ) -> Accounting:
        """The totals of the pipeline's counts by name (``PipelineStatus.counts()``) and its listed
        ``interruptions`` (``PipelineStatus.interruptions.listed``), timed from ``start_ns`` (the bag start)."""
        dropped = Dropped.from_counts(counts)
        listed = tuple(ListedInterruption(i.kind.value, i.stamp_ns, (i.stamp_ns - start_ns) * 1e-9, i.length_s)
                       for i in interruptions)
        return cls(dropped_samples=dropped.out_of_stream, invalid_samples=dropped.invalid,
                   gaps_bridged=int(counts["gaps_bridged"]), model_restarts=sum(int(counts[k]) for k in _RESTARTS),
                   resets=int(counts["resets"]), interruptions=listed[:MAX_LISTED])

    @classmethod
    def read(cls, block: Reader) -> Accounting:
        """The ``accounting`` block of a report.json (its ``interruptions`` empty where an older one has none)."""
        listed = []
        holder = block.child("interruptions")
        for entry in [] if holder is None else holder.objects("listed"):
            kind = entry.text("kind")
            if kind not in {k.value for k in InterruptionKind}:
                raise entry.missing("kind")
            listed.append(ListedInterruption(kind, entry.required_integer("stamp_ns"), entry.required_number("t_s"),
                                             entry.number("length_s")))
        return cls(**{name: block.required_integer(name) for name in _COUNTS}, interruptions=tuple(listed))

    def to_dict(self) -> dict[str, JsonValue]:
        """The report's ``accounting`` block."""
        return {"dropped_samples": self.dropped_samples, "invalid_samples": self.invalid_samples,
                "gaps_bridged": self.gaps_bridged, "model_restarts": self.model_restarts, "resets": self.resets,
                "interruptions": {"total": self.interruptions_total, "listed_max": MAX_LISTED,
                                  "listed": [i.to_dict() for i in self.interruptions]}}
