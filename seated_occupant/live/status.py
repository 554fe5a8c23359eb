"""The pipeline's counts and state for diagnostics and reports (plain numbers and text, no ROS)."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.live.grid import RATE_ESTIMATE_INTERVALS
from seated_occupant.live.input_stage import InputCounts
from seated_occupant.live.interruptions import InterruptionLog

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.live.sensors import Sensor

__all__ = ["LOW_RATE_WARN_HZ", "SENSOR_COUNTS", "STATUS_COUNTS", "PipelineStatus", "SensorStatus"]

LOW_RATE_WARN_HZ = 270.0  # the weightings hold to 0.3 x the rate (Wk, Wd reach 80 Hz)


@dataclass
class PipelineStatus(InputCounts):
    """Counts and state for diagnostics (plain numbers and text); the input stage's counts first."""

    used: int = 0
    gaps_bridged: int = 0
    gap_restarts: int = 0  # the stream restarted later than max_gap_s after its last sample
    backward_restarts: int = 0  # the stream restarted at or before its last sample (a loop, a clock step back)
    divergence_restarts: int = 0
    resets: int = 0
    grid_rate_hz: float = 0.0
    last_stamp_ns: int | None = None
    comfort: str = ""
    health: str = ""
    model: str = "running"
    metrics: str = f"waiting for the first {RATE_ESTIMATE_INTERVALS + 1} samples (the grid rate comes from them)"
    spinal_dose_refused: str = ""  # why the grid rate gives no ISO 2631-5 dose (a diagnostics WARN), else empty
    spinal_reading: Callable[[], str] | None = None  # the latest dose as text, formatted when read
    recent_stamps_ns: deque[int] = field(default_factory=lambda: deque(maxlen=257))
    interruptions: InterruptionLog = field(default_factory=InterruptionLog)  # where the gaps and restarts were
    sensors: dict[Sensor, SensorStatus] = field(default_factory=dict)  # the configured extra sensors' own

    @property
    def spinal_dose(self) -> str:
        """The ISO 2631-5 dose so far as text (diagnostics' ``spinal_dose``), or why there is none."""
        if self.spinal_dose_refused:
            return self.spinal_dose_refused
        return "not yet measured" if self.spinal_reading is None else self.spinal_reading()

    @property
    def dropped(self) -> int:
        """Samples dropped for any reason (:meth:`drops` has them by reason)."""
        return self.drops().total

    def counts(self) -> dict[str, int]:
        """Every count by name (:data:`STATUS_COUNTS`, in that order)."""
        return {name: int(getattr(self, name)) for name in STATUS_COUNTS}

    @property
    def input_rate_hz(self) -> float:
        """Median rate of the last 256 used stamps (0 before two)."""
        if len(self.recent_stamps_ns) < 2:
            return 0.0
        return 1e9 / float(np.median(np.diff(np.fromiter(self.recent_stamps_ns, dtype=np.int64))))


#: The cumulative counts of :class:`PipelineStatus`, in the order diagnostics and reports list them.
STATUS_COUNTS = ("received", "used", "dropped_non_finite", "dropped_out_of_range", "dropped_backwards",
                 "dropped_ahead", "dropped_duplicate", "dropped_no_stamp", "dropped_undecodable", "zero_stamps",
                 "gaps_bridged", "gap_restarts", "backward_restarts", "divergence_restarts", "resets")


@dataclass
class SensorStatus(InputCounts):
    """One extra sensor's counts (its own input stage's, as the floor's) and state: its grid rate (0 before it
    is known), whether it is silent now (``sensor_timeout_s`` of stamp time behind the newest input), how often
    it went silent, and its last used stamp."""

    used: int = 0
    gaps_bridged: int = 0
    gap_restarts: int = 0
    backward_restarts: int = 0
    silences: int = 0
    grid_rate_hz: float = 0.0
    silent: bool = False
    last_stamp_ns: int | None = None

    def counts(self) -> dict[str, int]:
        """Every count by name (:data:`SENSOR_COUNTS`, in that order)."""
        return {name: int(getattr(self, name)) for name in SENSOR_COUNTS}


#: The cumulative counts of :class:`SensorStatus`, in the order diagnostics and reports list them.
SENSOR_COUNTS = ("received", "used", "dropped_non_finite", "dropped_out_of_range", "dropped_backwards",
                 "dropped_ahead", "dropped_duplicate", "dropped_no_stamp", "dropped_undecodable", "zero_stamps",
                 "gaps_bridged", "gap_restarts", "backward_restarts", "silences")
