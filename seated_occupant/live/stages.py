"""The live pipeline's stages in one table: what each needs, what it produces and on which schedule.

The chain (:class:`~seated_occupant.live.pipeline.LivePipeline`): floor samples pass the input stage
(:mod:`.input_stage`), the occupant stage steps the model at every used sample, the sensor's and the
occupant's columns go onto the uniform grid (:mod:`.grid`), and the scheduled stages of :data:`STAGES`
give snapshots (:mod:`.snapshots`) that the emission step (:mod:`.emission`) turns into messages. A stage
runs where its requirements are met (the occupant model: the sensor is on the seat floor; the grid: its
rate is known); the scheduled ones run, in table order, at the first sample whose stamp reaches their
schedule, and are stamped with it. A new sensor or a new dose is a new stage and a row here (and its
messages in the emission step).

:func:`markdown_table` is the table in docs/architecture.md.
"""

from __future__ import annotations

from enum import Enum
from typing import TYPE_CHECKING, NamedTuple, Protocol, TypeVar

from seated_occupant.live.comfort_stage import ComfortStage
from seated_occupant.live.occupant_stage import LinearSthStage, OccupantStage, PostureStage
from seated_occupant.live.snapshots import (
    ComfortSnapshot,
    LinearSth,
    OccupantRows,
    OccupantSample,
    PostureSnapshot,
    Snapshot,
    SpinalSnapshot,
    SthSnapshot,
)
from seated_occupant.live.spinal_stage import SpinalStage
from seated_occupant.live.sth_stage import SthStage

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.live.grid import UniformGrid
    from seated_occupant.live.parameters import LiveSettings

__all__ = ["PERIODIC", "STAGES", "Requires", "Schedule", "ScheduledStage", "Scheduler", "StageContext", "StageSet",
           "StageSpec", "markdown_table"]


class Schedule(str, Enum):
    """When a stage gives a snapshot; the periodic ones by the setting that holds their period (s)."""

    SAMPLE = "publish_every_n_samples"
    ONCE = "once"
    METRICS = "metrics_period_s"
    STH = "sth_update_s"
    MARKERS = "marker_period_s"

    def period_ns(self, settings: LiveSettings) -> int:
        """The period in ns of a periodic schedule."""
        return int(round(getattr(settings, self.value) * 1e9))


#: The schedules that run on input-stamp time, in the order they are served at one sample.
PERIODIC = (Schedule.METRICS, Schedule.STH, Schedule.MARKERS)


class Requires(str, Enum):
    """What a stage needs before it is built."""

    MODEL = "the occupant model (sensor on the seat floor)"
    GRID = "the grid rate"


class StageContext(NamedTuple):
    """What the stage builders get: the settings, the sensor's location label, the stages built so far, and
    whether the stages also give whole-record results (the offline processor)."""

    settings: LiveSettings
    sensor: str
    occupant: OccupantStage | None
    grid: UniformGrid | None
    keep_records: bool = False


class ScheduledStage(Protocol):
    """A stage read on its schedule: its snapshot at ``stamp_ns``, or None while it has none."""

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> Snapshot | None:
        """The stage's snapshot now."""


class StageSpec(NamedTuple):
    """One row of :data:`STAGES`; ``build`` is None for the occupant, the chain's per-sample stage."""

    name: str
    needs: str
    produces: tuple[type, ...]
    schedule: Schedule
    requires: tuple[Requires, ...]
    build: Callable[[StageContext], ScheduledStage] | None


def _linear(c: StageContext) -> LinearSthStage:
    assert c.occupant is not None
    return LinearSthStage(c.occupant.model)


def _comfort(c: StageContext) -> ComfortStage:
    assert c.grid is not None
    return ComfortStage(c.settings, c.grid.rate_hz, c.sensor, grid=c.grid)


def _spinal(c: StageContext) -> SpinalStage:
    assert c.grid is not None
    return SpinalStage(c.settings, c.grid, c.sensor, keep_record=c.keep_records)


def _sth(c: StageContext) -> SthStage:
    assert c.grid is not None
    return SthStage(c.settings, c.grid)


def _posture(c: StageContext) -> PostureStage:
    assert c.occupant is not None
    return PostureStage(c.occupant)


_M, _G = Requires.MODEL, Requires.GRID
#: Every stage, in the order the pipeline runs them at one sample.
STAGES: tuple[StageSpec, ...] = (
    StageSpec("occupant", "floor z (input stage)", (OccupantSample, OccupantRows), Schedule.SAMPLE, (_M,), None),
    StageSpec("linear_sth", "occupant model", (LinearSth,), Schedule.ONCE, (_M,), _linear),
    StageSpec("comfort", "grid: floor_x, floor_y, floor_z, head_x, head_z, trunk_x, trunk_z", (ComfortSnapshot,),
              Schedule.METRICS, (_G,), _comfort),
    StageSpec("spinal_dose", "grid: floor_z (the sensor's vertical axis; at least 160 Hz, else none and a WARN)",
              (SpinalSnapshot,), Schedule.METRICS, (_G,), _spinal),
    StageSpec("sth", "grid: base_accel, head_z", (SthSnapshot,), Schedule.STH, (_M, _G), _sth),
    StageSpec("posture", "occupant (last row)", (PostureSnapshot,), Schedule.MARKERS, (_M,), _posture),
)


_T = TypeVar("_T")


class StageSet:
    """The stages of :data:`STAGES` built so far, in table order: the scheduled ones and the once-only ones
    not yet run."""

    def __init__(self) -> None:
        self._built: set[str] = set()
        self.scheduled: list[tuple[StageSpec, ScheduledStage]] = []
        self.once: list[ScheduledStage] = []

    def build(self, context: StageContext) -> None:
        """Build every stage whose requirements ``context`` meets and that is not built yet; all of them or
        none (a builder that raises, e.g. at a grid rate too low for a stage, leaves the set as it was)."""
        have = {Requires.MODEL} if context.occupant is not None else set()
        if context.grid is not None:
            have.add(Requires.GRID)
        new = [(spec, spec.build(context)) for spec in STAGES
               if spec.build is not None and spec.name not in self._built and set(spec.requires) <= have]
        self._built.update(spec.name for spec, _ in new)
        self.once += [stage for spec, stage in new if spec.schedule is Schedule.ONCE]
        order = {spec.name: i for i, spec in enumerate(STAGES)}
        scheduled = self.scheduled + [(spec, stage) for spec, stage in new if spec.schedule is not Schedule.ONCE]
        self.scheduled = sorted(scheduled, key=lambda item: order[item[0].name])

    def due(self, schedules: tuple[Schedule, ...]) -> list[ScheduledStage]:
        """The scheduled stages of these schedules, in table order."""
        return [stage for spec, stage in self.scheduled if spec.schedule in schedules]

    def find(self, kind: type[_T]) -> _T | None:
        """The built scheduled stage of this class, if any."""
        return next((stage for _, stage in self.scheduled if isinstance(stage, kind)), None)


class Scheduler:
    """When each periodic schedule falls due, on input-stamp time (integer ns)."""

    def __init__(self) -> None:
        self._next: dict[Schedule, int | None] = dict.fromkeys(PERIODIC)
        self._first: int | None = None  # the earliest due stamp (None: not started)

    @property
    def started(self) -> bool:
        """Whether the schedules run (they start at a record's first sample)."""
        return self._first is not None

    def start(self, stamp_ns: int, settings: LiveSettings) -> None:
        """Every schedule falls due one period after ``stamp_ns``."""
        for schedule in PERIODIC:
            self._next[schedule] = stamp_ns + schedule.period_ns(settings)
        self._first = min(v for v in self._next.values() if v is not None)

    def stop(self) -> None:
        """No schedule runs until the next :meth:`start`."""
        self._next = dict.fromkeys(PERIODIC)
        self._first = None

    @property
    def next_due_ns(self) -> int | None:
        """The earliest stamp a schedule falls due at (None: not started)."""
        return self._first

    def due(self, stamp_ns: int, settings: LiveSettings) -> tuple[Schedule, ...]:
        """The schedules due at ``stamp_ns``, each moved to its next period after it."""
        first = self._first
        if first is None or stamp_ns < first:
            return ()
        due = []
        for schedule, at in self._next.items():
            if at is not None and stamp_ns >= at:
                period = schedule.period_ns(settings)
                self._next[schedule] = at + period * ((stamp_ns - at) // period + 1)
                due.append(schedule)
        self._first = min(v for v in self._next.values() if v is not None)
        return tuple(due)

    def change(self, old: LiveSettings, new: LiveSettings, last_ns: int | None) -> None:
        """Periods changed at run time: a changed schedule falls due one new period after ``last_ns``."""
        if last_ns is None or self._first is None:
            return
        for schedule in PERIODIC:
            if self._next[schedule] is not None and getattr(old, schedule.value) != getattr(new, schedule.value):
                self._next[schedule] = last_ns + schedule.period_ns(new)
        self._first = min(v for v in self._next.values() if v is not None)


def markdown_table() -> str:
    """The stage table (docs/architecture.md)."""
    rows = ["| stage | needs | produces | schedule | runs with |", "| --- | --- | --- | --- | --- |"]
    for spec in STAGES:
        produces = ", ".join(f"`{kind.__name__}`" for kind in spec.produces)
        rows.append(f"| `{spec.name}` | {spec.needs} | {produces} | `{spec.schedule.value}` | "
                    f"{'; '.join(r.value for r in spec.requires)} |")
    return "\n".join(rows)
