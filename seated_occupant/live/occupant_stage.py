"""The occupant stage: the seated-human model stepped at every used floor sample, and its posture.

The stepper (:class:`~seated_occupant.occupant.stepper.OccupantStepper`) takes the floor's vertical
acceleration at the input stamps (first-order hold between them); its output row holds the occupant's
coordinates, velocities and the head and trunk kinematics (the columns of
:data:`~seated_occupant.occupant.integration.OUTPUT_COLUMNS`). An integration that diverges restarts from
equilibrium at that sample, counted and logged. Every ``publish_every_n_samples``-th used sample is
published; the posture stage reads the last row on its own schedule.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.errors import DivergenceError
from seated_occupant.live.interruptions import InterruptionKind
from seated_occupant.live.outputs import EventKind, EventLevel, PipelineEvent
from seated_occupant.live.posture import posture_points
from seated_occupant.live.snapshots import LinearSth, PostureSnapshot
from seated_occupant.occupant.integration import COLUMN
from seated_occupant.occupant.linear import frequency_response, linearize
from seated_occupant.occupant.stepper import InputKind, OccupantStepper, StepperSettings

if TYPE_CHECKING:
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.status import PipelineStatus
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["GRID_SOURCE_COLUMNS", "LinearSthStage", "OccupantStage", "PostureStage"]

#: The stepper's columns that the occupant gives the grid (head and trunk x, z; the STH's seat signal).
GRID_SOURCE_COLUMNS = tuple(COLUMN[name] for name in ("head_fore_aft_accel", "head_vertical_accel",
                                                      "trunk_fore_aft_accel", "trunk_vertical_accel", "base_accel"))
_BASE_DISPLACEMENT = COLUMN["base_displacement"]


class OccupantStage:
    """The stepper of one pipeline, its divergence restarts (counted in ``status``) and its publish turn."""

    def __init__(self, model: OccupantModel, settings: LiveSettings, status: PipelineStatus) -> None:
        self.model = model
        self._stepper = OccupantStepper(model, settings=StepperSettings(
            input_kind=InputKind.ACCELERATION, highpass_hz=settings.highpass_hz,
            max_gap_s=min(3600.0, 2 * settings.max_gap_s)))
        self._status = status
        self.last_row: list[float] | None = None  # the output row at the last used sample
        self._used = 0  # samples stepped since the start: every publish_every_n_samples-th is published

    def step(self, t_s: float, z: float, stamp_ns: int, events: list[PipelineEvent]) -> list[float]:
        """The output row at this sample (t s from the origin, floor z m/s^2); a divergence restarts the
        occupant from equilibrium here, counted."""
        try:
            row: list[float] = self._stepper.push(t_s, z).tolist()
        except DivergenceError as error:
            self._status.divergence_restarts += 1
            self._status.interruptions.add(InterruptionKind.DIVERGENCE_RESTART, stamp_ns, None)
            events.append(PipelineEvent(EventLevel.WARN, f"{error}; occupant restarted from equilibrium", stamp_ns,
                                        EventKind.DIVERGENCE))
            self._stepper.reset()
            row = self._stepper.push(t_s, z).tolist()
        self.last_row = row
        return row

    def step_many(self, t_s: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The output table (n, columns) of a run of samples; DivergenceError leaves the state untouched (the
        caller takes the run one sample at a time, so the restart falls at the right sample)."""
        return self._stepper.push_many(t_s, z).table

    def turn(self, every: int) -> bool:
        """Whether the sample just stepped is published (every ``every``-th since the start)."""
        used, self._used = self._used, self._used + 1
        return used % every == 0

    def turns(self, count: int, every: int) -> np.ndarray:
        """Indices among the next ``count`` samples that are published."""
        published = np.flatnonzero((self._used + np.arange(count)) % every == 0)
        self._used += count
        return published

    def reset(self) -> None:
        """Back to the static equilibrium; the next sample starts a new integration."""
        self._stepper.reset()


class LinearSthStage:
    """The linear model's STH on the live bins, taken once (with the first published occupant sample)."""

    def __init__(self, model: OccupantModel) -> None:
        self._model = model

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> LinearSth:
        """The curve (3, F) on the bins 0 .. ``sth_band_high_hz`` at a quarter of ``sth_resolution_hz``."""
        step = settings.sth_resolution_hz / 4.0
        f = np.arange(0.0, settings.sth_band_high_hz + step / 2, step)
        h = frequency_response(linearize(self._model), f)
        return LinearSth(stamp_ns, np.vstack([f, np.abs(h), np.angle(h)]))


class PostureStage:
    """The posture of the occupant's last row, as points (:func:`~seated_occupant.live.posture.posture_points`)."""

    def __init__(self, occupant: OccupantStage) -> None:
        self._occupant = occupant

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> PostureSnapshot | None:
        """The posture now, or None before the first sample."""
        row = self._occupant.last_row
        if row is None:
            return None
        return posture_points(stamp_ns, np.array(row[0:5]), row[_BASE_DISPLACEMENT], self._occupant.model.packed)
