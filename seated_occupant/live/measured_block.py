"""The measured-motion contract: the extra sensors, and the merged blocks their stages consume. No ROS.

Beside the seat-floor IMU (``imu``, the model's input) a test engineer may fit up to four more sensors; each
is optional and costs nothing when not configured:

============  ===============  =========================  ==================================================
sensor        input topic      location (topic prefix)    what it measures
============  ===============  =========================  ==================================================
``floor``     ``imu``          ``floor``                  the seat floor (the seat's input, the model's input)
``seat``      ``seat_imu``     ``seat``                   the seat surface (SAE pad); rotations from the gyro
``backrest``  ``backrest_imu`` ``backrest``               the backrest
``feet``      ``feet_imu``     ``feet``                   the floor at the feet
``head``      ``head_imu``     ``head_measured``          the head (bite bar, helmet); ``head`` stays the model
============  ===============  =========================  ==================================================

**The merge** (:mod:`seated_occupant.live.sensor_merge`): every sensor passes the input rules of its own
input stage (values, stamps, timeline, rotation and gravity; counted per sensor) and goes onto its own
uniform grid, at its own rate. All stamps are one time base (no clock-offset estimation). Time is cut into
blocks of :data:`MERGE_BLOCK_NS` on stamp time, aligned to multiples of the block length, so the cut does not
depend on when a sensor started or on arrival order. A block is processed once every sensor that is not
silent has passed its end; a sensor is *silent* when the newest stamp of any sensor is more than
``sensor_timeout_s`` ahead of its own newest stamp. Live and offline therefore give the same blocks whatever
the arrival order, as long as no sensor arrives more than ``sensor_timeout_s`` behind the others. A silent
sensor is absent from the blocks (its stages pause, diagnostics WARN naming it) until it sends again.

**The stages** (:data:`seated_occupant.live.stages.STAGES`, schedule ``MEASURED``) get each processed block
through :meth:`MeasuredStage.push_block` and are read on the metrics schedule like the floor's stages.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from seated_occupant.live.sensors import Sensor

if TYPE_CHECKING:
    from collections.abc import Mapping

    import numpy as np

    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.snapshots import Snapshot

__all__ = ["MERGE_BLOCK_NS", "MeasuredBlock", "MeasuredStage", "Sensor", "SensorBlock"]

#: The merge's block length on stamp time (ns): 0.1 s, the default metrics period, so the measured outputs
#: lag the newest sample by at most one block (plus ``sensor_timeout_s`` while a sensor is late).
MERGE_BLOCK_NS = 100_000_000


@dataclass(frozen=True)
class SensorBlock:
    """One sensor's rows in one merged block, on its own uniform grid.

    ``accel`` (m, 3) m/s^2, x, y, z in the seat-floor frame (rotated, gravity removed) at the grid times
    ``first_ns + k * 1e9 / rate_hz``; ``angular_accel`` (m, 3) rad/s^2 about x, y, z, or None where the sensor
    gives no rotation. ``restarted``: this sensor's stream restarted (a long gap, stamps back) at
    ``first_ns``: a stage drops its running state of this sensor and starts again (doses carry on).
    """

    rate_hz: float
    first_ns: int
    accel: np.ndarray
    angular_accel: np.ndarray | None = None
    restarted: bool = False


@dataclass(frozen=True)
class MeasuredBlock:
    """The merged block ``[start_ns, end_ns)`` of stamp time: every sensor that was not silent, and the
    model's predicted head on the floor's grid (``predicted_head.accel`` columns x, y = 0, z), where the
    model runs."""

    start_ns: int
    end_ns: int
    sensors: Mapping[Sensor, SensorBlock]
    predicted_head: SensorBlock | None = None


class MeasuredStage(Protocol):
    """A measured-motion stage: fed every processed block in stamp order, read on its schedule."""

    def push_block(self, block: MeasuredBlock) -> None:
        """Take one merged block."""

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> Snapshot | None:
        """The stage's snapshot now (None while it has none)."""
