"""A report's accounting: what became of the input samples, in totals. Light: no numpy.

The totals derive from the one accounting of drops (:class:`~seated_occupant.live.drops.Dropped`: every
count of the pipeline named ``dropped_<reason>``, and only those, is a dropped sample): its *invalid*
samples (non-finite, out of range) are the accounting's ``invalid_samples``, its *out of stream* ones (a
stamp that does not continue the stream, no stamp, a message that could not be decoded) its
``dropped_samples``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from seated_occupant.live.drops import Dropped

__all__ = ["Accounting"]

_RESTARTS = ("gap_restarts", "backward_restarts", "divergence_restarts")


@dataclass(frozen=True)
class Accounting:
    """A report's totals of what became of the input (the ``input`` block has every count)."""

    dropped_samples: int  # stamp or message unusable (Dropped.out_of_stream)
    invalid_samples: int  # value unusable (Dropped.invalid)
    gaps_bridged: int
    model_restarts: int  # after a long gap, back in time, or a divergence
    resets: int

    @classmethod
    def of(cls, counts: Mapping[str, int]) -> Accounting:
        """The totals of the pipeline's counts by name (``PipelineStatus.counts()``)."""
        dropped = Dropped.from_counts(counts)
        return cls(dropped_samples=dropped.out_of_stream, invalid_samples=dropped.invalid,
                   gaps_bridged=int(counts["gaps_bridged"]), model_restarts=sum(int(counts[k]) for k in _RESTARTS),
                   resets=int(counts["resets"]))

    def to_dict(self) -> dict[str, int]:
        """The report's ``accounting`` block."""
        return {"dropped_samples": self.dropped_samples, "invalid_samples": self.invalid_samples,
                "gaps_bridged": self.gaps_bridged, "model_restarts": self.model_restarts, "resets": self.resets}
