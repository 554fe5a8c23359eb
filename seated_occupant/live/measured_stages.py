"""The measured-motion stages in one table: which sensors each needs, what it produces. No ROS.

The sensor merge (:mod:`seated_occupant.live.measured_block`) hands every processed block to each stage of
:data:`MEASURED_STAGES` whose sensors are all configured, in table order, and reads them on the metrics
schedule like the floor's stages (:data:`seated_occupant.live.stages.STAGES`). A new measured quantity is a
new stage and a row here (and its messages in the emission step).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.measured_comfort_stage import MeasuredComfortStage
from seated_occupant.live.measured_pair_stages import MeasuredTransferStage, SeatFactorStage
from seated_occupant.live.measured_snapshots import (
    MeasuredComfortSnapshot,
    MeasuredSeatSnapshot,
    MeasuredTransferSnapshot,
)
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.live.measured_block import MeasuredStage
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["MEASURED_STAGES", "MeasuredContext", "MeasuredStageSpec", "markdown_table"]


class MeasuredContext(NamedTuple):
    """What a measured stage's builder gets: the settings, the configured sensors (the floor among them),
    the occupant model where it runs (its linear STH is the model's curve), and whether the stages also give
    whole-record results (the offline processor)."""

    settings: LiveSettings
    sensors: frozenset[Sensor]
    model: OccupantModel | None
    keep_records: bool = False


class MeasuredStageSpec(NamedTuple):
    """One row of :data:`MEASURED_STAGES`: built when every sensor of ``needs`` is configured (``any_of``:
    at least one of those too)."""

    name: str
    needs: frozenset[Sensor]
    any_of: frozenset[Sensor]
    produces: tuple[type, ...]
    build: Callable[[MeasuredContext], MeasuredStage]

    def applies(self, sensors: frozenset[Sensor]) -> bool:
        """Whether the stage is built for these configured sensors."""
        return self.needs <= sensors and (not self.any_of or bool(self.any_of & sensors))


def _comfort(c: MeasuredContext) -> MeasuredComfortStage:
    return MeasuredComfortStage(c.settings, c.sensors)


def _seat_factor(c: MeasuredContext) -> SeatFactorStage:
    return SeatFactorStage(c.settings)


def _transfer(c: MeasuredContext) -> MeasuredTransferStage:
    return MeasuredTransferStage(c.settings, c.sensors, keep_records=c.keep_records)


def _model_check(c: MeasuredContext) -> MeasuredStage:
    from seated_occupant.live.model_check_stage import ModelCheckStage

    return ModelCheckStage(c.settings, c.model, keep_record=c.keep_records)


_F, _SEAT, _BACK, _FEET, _HEAD = Sensor.FLOOR, Sensor.SEAT, Sensor.BACKREST, Sensor.FEET, Sensor.HEAD
#: Every measured stage, in the order the merge runs them at one block.
MEASURED_STAGES: tuple[MeasuredStageSpec, ...] = (
    MeasuredStageSpec("measured_comfort", frozenset({_F}), frozenset({_SEAT, _BACK, _FEET, _HEAD}),
                      (MeasuredComfortSnapshot,), _comfort),
    MeasuredStageSpec("seat_factor", frozenset({_F, _SEAT}), frozenset(), (MeasuredSeatSnapshot,),
                      _seat_factor),
    MeasuredStageSpec("measured_transmissibility", frozenset({_F}), frozenset({_SEAT, _HEAD}),
                      (MeasuredTransferSnapshot,), _transfer),
    MeasuredStageSpec("model_check", frozenset({_HEAD}), frozenset(), (ModelCheckSnapshot,), _model_check),
)


def markdown_table() -> str:
    """The measured-stage table (docs/architecture.md)."""
    rows = ["| stage | needs (sensors) | and one of | produces |", "| --- | --- | --- | --- |"]
    for spec in MEASURED_STAGES:
        names = [", ".join(f"`{s.value}`" for s in sorted(group, key=list(Sensor).index)) or "-"
                 for group in (spec.needs, spec.any_of)]
        produces = ", ".join(f"`{kind.__name__}`" for kind in spec.produces)
        rows.append(f"| `{spec.name}` | {names[0]} | {names[1]} | {produces} |")
    return "\n".join(rows)

