"""The samples the live pipeline dropped, by reason: the one accounting of drops. Light: no numpy.

The input stage counts each drop in ``dropped_<reason>`` (:class:`~seated_occupant.live.input_stage.
InputCounts`, so in every ``PipelineStatus.counts()`` and in report.json's ``input``); :class:`Dropped` reads
those counts back in :class:`DropReason` order, and diagnostics, the pipeline status, the offline report's
accounting, the summary table, ``comfort BAG`` and the fleet's error texts all count and name drops through
it. Non-finite and out-of-range values are the *invalid* samples; the others (a stamp that does not continue
the stream, no stamp, a message that could not be decoded) are *out of stream*.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import Enum
from typing import NamedTuple

__all__ = ["DropReason", "Dropped"]


class DropReason(str, Enum):
    """Why the input stage dropped a sample; ``InputCounts.dropped_<value>`` counts it."""

    NON_FINITE = "non_finite"
    OUT_OF_RANGE = "out_of_range"
    BACKWARDS = "backwards"
    AHEAD = "ahead"
    DUPLICATE = "duplicate"
    NO_STAMP = "no_stamp"  # zero stamp without a receive time, or a negative stamp
    UNDECODABLE = "undecodable"  # messages that could not be read (counted by the node's decoder)

    @property
    def count_name(self) -> str:
        """The count that holds this reason, e.g. ``dropped_non_finite``."""
        return f"dropped_{self.value}"

    @property
    def words(self) -> str:
        """The reason in words, e.g. ``non finite``."""
        return self.value.replace("_", " ")


_INVALID = (DropReason.NON_FINITE, DropReason.OUT_OF_RANGE)  # the value is unusable, whatever its stamp


class Dropped(NamedTuple):
    """Samples the input rules dropped, by reason (:class:`DropReason`, in its order)."""

    non_finite: int = 0
    out_of_range: int = 0
    backwards: int = 0
    ahead: int = 0
    duplicate: int = 0
    no_stamp: int = 0
    undecodable: int = 0

    @classmethod
    def from_counts(cls, counts: Mapping[str, int]) -> Dropped:
        """The drops in a ``{count name: n}`` mapping (``PipelineStatus.counts()``, report.json's ``input``);
        a count that is absent is 0."""
        return cls(*(int(counts.get(reason.count_name, 0)) for reason in DropReason))

    @property
    def total(self) -> int:
        """Samples dropped for any reason."""
        return sum(self)

    @property
    def invalid(self) -> int:
        """Dropped for their value: non-finite or beyond the acceleration limit."""
        return sum(self.by_reason()[reason] for reason in _INVALID)

    @property
    def out_of_stream(self) -> int:
        """Dropped for their stamp or their message (not continuing the stream, none, undecodable)."""
        return self.total - self.invalid

    def by_reason(self) -> dict[DropReason, int]:
        """``{reason: n}`` of every reason, in :class:`DropReason` order."""
        return dict(zip(DropReason, self, strict=True))

    def nonzero(self) -> dict[DropReason, int]:
        """The reasons that dropped a sample, with their counts (in :class:`DropReason` order)."""
        return {reason: n for reason, n in self.by_reason().items() if n}

    def describe(self) -> str:
        """The non-zero counts in words, e.g. ``2 non finite, 1 backwards`` (empty when none)."""
        return ", ".join(f"{n} {reason.words}" for reason, n in self.nonzero().items())
