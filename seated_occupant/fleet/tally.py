"""The counts of a fleet run, computed in one place from the consolidated table.

Every line that states counts (the progress line's last state, the closing or interruption line,
``fleet.json``, ``summary.txt``) takes them from here, so they always agree: each recording of the run is
already done (finished by an earlier run), processed now, or not started, and the table holds exactly the
first two, counted by status.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.fleet.schema import Status

if TYPE_CHECKING:
    from collections.abc import Collection, Iterable, Mapping

__all__ = ["Tally", "counts_text", "status_counts", "tally"]


# Any: JSON/YAML-ready values of mixed types
def _by_recording(rows: Iterable[Mapping[str, Any]]) -> dict[str, Mapping[str, Any]]:
    """One row per recording (its first), keyed by task key: a processed recording has a row per location."""
    first: dict[str, Mapping[str, Any]] = {}
    for row in rows:
        first.setdefault(str(row["task_key"]), row)
    return first


def status_counts(rows: Iterable[Mapping[str, Any]]) -> dict[str, int]:  # Any: JSON/YAML-ready values of mixed types
    """Recordings by status, every status named (in :class:`Status` order)."""
    recordings = _by_recording(rows).values()
    return {s.value: sum(1 for r in recordings if r["status"] == s.value) for s in Status}


def counts_text(counts: Mapping[str, int]) -> str:
    """``27 ok, 3 failed, 0 worker died``."""
    return ", ".join(f"{n} {status}" for status, n in counts.items())


class Tally(NamedTuple):
    """Where each recording of a run stands."""

    recordings: int  # named by this run
    already_done: int  # skipped: their rows come from an earlier run
    processed: int  # finished by this run (ok or not)
    counts: Mapping[str, int]  # recordings in the table by status (already done + processed)
    processed_counts: Mapping[str, int]  # those processed by this run, by status
    signal_s: float  # of signal in the recordings processed ok by this run

    @property
    def not_started(self) -> int:
        """Recordings neither done earlier nor finished now (an interrupted run)."""
        return self.recordings - self.already_done - self.processed

    @property
    def all_ok(self) -> bool:
        """Every recording of the run is in the table as ok."""
        return self.counts.get(Status.OK.value, 0) == self.recordings

    def describe(self, elapsed_s: float) -> str:
        """The run in one clause: ``30 recording(s): 5 already done, 25 processed now (...); table: ...``."""
        rate = self.signal_s / 3600 / elapsed_s if elapsed_s > 0 else 0.0
        left = f", {self.not_started} not started" if self.not_started else ""
        return (f"{self.recordings} recording(s): {self.already_done} already done, {self.processed} processed now "
                f"({self.signal_s / 3600:.3g} h of signal in {elapsed_s:.3g} s, {rate:.3g} h/s){left}; table: "
                f"{counts_text(self.counts)}")


# Any: JSON/YAML-ready values of mixed types
def tally(rows: Iterable[Mapping[str, Any]], *, recordings: int, todo_keys: Collection[str]) -> Tally:
    """The tally of a run from its consolidated table's rows and the task keys it set out to process."""
    by_key = _by_recording(rows)
    todo = set(todo_keys)
    now = [row for key, row in by_key.items() if key in todo]
    signal_s = sum(float(r["duration_s"] or 0.0) for r in now if r["status"] == Status.OK.value)
    return Tally(recordings=recordings, already_done=recordings - len(todo), processed=len(now),
                 counts=status_counts(by_key.values()), processed_counts=status_counts(now), signal_s=signal_s)
