"""What became of the input samples: the dropped samples by reason, and the report's accounting totals.

One rule for every place that counts or names dropped samples (a report's ``accounting``, the summary
table's column, the comfort command's text on a bag, the error for a topic with nothing usable, the fleet's
error text): each count of the pipeline named ``dropped_<reason>`` (:data:`~seated_occupant.live.pipeline.
STATUS_COUNTS`) is a dropped sample, and only those are. Non-finite and out-of-range values are the
*invalid* samples of the accounting; the others (a stamp that does not continue the stream, no stamp, a
message that could not be decoded) are its *dropped* samples. Light: no numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["Accounting", "DroppedSamples"]

_PREFIX = "dropped_"
_INVALID = ("non_finite", "out_of_range")  # the sample's value is unusable, whatever its stamp
_RESTARTS = ("gap_restarts", "backward_restarts", "divergence_restarts")


@dataclass(frozen=True)
class DroppedSamples:
    """Samples dropped, by reason (the count's name without ``dropped_``: ``non_finite``, ``out_of_range``,
    ``backwards``, ``ahead``, ``duplicate``, ``no_stamp``, ``undecodable``), in the pipeline's order."""

    by_reason: Mapping[str, int]

    @classmethod
    def of(cls, counts: Mapping[str, int]) -> DroppedSamples:
        """The dropped samples among the pipeline's counts by name (``PipelineStatus.counts()``)."""
        return cls({name.removeprefix(_PREFIX): int(n) for name, n in counts.items() if name.startswith(_PREFIX)})

    @property
    def total(self) -> int:
        """Samples dropped for any reason."""
        return sum(self.by_reason.values())

    @property
    def invalid(self) -> int:
        """Samples whose value was unusable: non-finite or beyond the acceleration limit."""
        return sum(self.by_reason.get(reason, 0) for reason in _INVALID)

    @property
    def out_of_stream(self) -> int:
        """Samples dropped for their stamp or their message (not continuing the stream, none, undecodable)."""
        return self.total - self.invalid

    def nonzero(self) -> dict[str, int]:
        """The reasons that dropped a sample, with their counts."""
        return {reason: n for reason, n in self.by_reason.items() if n}

    def describe(self) -> str:
        """The reasons that dropped a sample in words, e.g. ``1000 out of range, 2 duplicate`` ("" for none)."""
        return ", ".join(f"{n} {reason.replace('_', ' ')}" for reason, n in self.nonzero().items())


@dataclass(frozen=True)
class Accounting:
    """A report's totals of what became of the input (the ``input`` block has every count)."""

    dropped_samples: int  # stamp or message unusable (DroppedSamples.out_of_stream)
    invalid_samples: int  # value unusable (DroppedSamples.invalid)
    gaps_bridged: int
    model_restarts: int  # after a long gap, back in time, or a divergence
    resets: int

    @classmethod
    def of(cls, counts: Mapping[str, int]) -> Accounting:
        """The totals of the pipeline's counts by name (``PipelineStatus.counts()``)."""
        dropped = DroppedSamples.of(counts)
        return cls(dropped_samples=dropped.out_of_stream, invalid_samples=dropped.invalid,
                   gaps_bridged=int(counts["gaps_bridged"]), model_restarts=sum(int(counts[k]) for k in _RESTARTS),
                   resets=int(counts["resets"]))

    def to_dict(self) -> dict[str, int]:
        """The report's ``accounting`` block."""
        return {"dropped_samples": self.dropped_samples, "invalid_samples": self.invalid_samples,
                "gaps_bridged": self.gaps_bridged, "model_restarts": self.model_restarts, "resets": self.resets}
