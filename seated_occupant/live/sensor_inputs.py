"""The live pipeline's extra sensor inputs (seat, backrest, feet, head): its part of the API. No ROS.

API (on :class:`~seated_occupant.live.pipeline.LivePipeline`)::

    pipeline.sensors                 # the configured extra sensors (Sensor.SEAT, ...), from {s}_input_type
    out = pipeline.push_sensor(Sensor.SEAT, stamp_ns, ax, ay, az, angular_velocity=(wx, wy, wz))  # an Imu
    out = pipeline.push_sensor(Sensor.HEAD, stamp_ns, ax, ay, az, angular_accel=(x, y, z))  # AccelStamped
    cols = pipeline.push_sensor_columns(Sensor.SEAT, stamps_ns, accel, angular_velocity=w)  # (n,), (n, 3)
    pipeline.status.sensors[Sensor.SEAT]     # SensorStatus: its input counts, grid rate, silent flag

Samples are sensor-frame (m/s^2; angular vectors rad/s or rad/s^2), stamped on the one time base of every
input; ``receive_ns`` stands in for a zero stamp, as for the floor. Each call returns what the merge
produced meanwhile (the measured stages' messages, events such as a sensor falling silent, the snapshots);
the merge's rules are :mod:`.sensor_merge`'s. The floor is :meth:`LivePipeline.push` (``push_sensor`` of
``Sensor.FLOOR`` is the same call, without angular vectors).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.outputs import ColumnarOutput, PipelineOutput

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.live.outputs import Emission, PipelineEvent
    from seated_occupant.live.sensor_merge import SensorChain, SensorMerge
    from seated_occupant.live.snapshots import Snapshot

__all__ = ["SensorInputs"]

_Vector = tuple[float, float, float] | np.ndarray


class SensorInputs:
    """The extra sensors' part of the pipeline (a base of LivePipeline: its ``_merge``, None without any)."""

    _merge: SensorMerge | None
    push: Callable[..., PipelineOutput]
    push_columns: Callable[..., ColumnarOutput]

    @property
    def sensors(self) -> tuple[Sensor, ...]:
        """The configured extra sensors, in the order seat, backrest, feet, head."""
        return () if self._merge is None else self._merge.sensors

    def push_sensor(self, sensor: Sensor, stamp_ns: int, ax: float, ay: float, az: float, *,
                    angular_velocity: _Vector | None = None, angular_accel: _Vector | None = None,
                    receive_ns: int | None = None) -> PipelineOutput:
        """One sample of an extra sensor (ParameterError for one not configured); see the module docstring."""
        if sensor is Sensor.FLOOR:
            return self.push(stamp_ns, ax, ay, az, receive_ns=receive_ns)
        merge = self._need(sensor)
        emissions: list[Emission] = []
        events: list[PipelineEvent] = []
        produced: list[Snapshot] = []
        angular = angular_velocity if angular_velocity is not None else angular_accel
        vector = None if angular is None else tuple(float(v) for v in np.asarray(angular).reshape(3))
        chain = _chain(merge, sensor, angular_velocity, angular_accel)
        merge.take_one(chain, int(stamp_ns), (float(ax), float(ay), float(az)), vector,  # type: ignore[arg-type]
                       receive_ns, emissions, events, produced)
        return PipelineOutput(tuple(emissions), tuple(events), tuple(produced))

    def push_sensor_columns(self, sensor: Sensor, stamps_ns: np.ndarray, accel: np.ndarray, *,
                            angular_velocity: np.ndarray | None = None, angular_accel: np.ndarray | None = None,
                            receive_ns: int | np.ndarray | None = None) -> ColumnarOutput:
        """A chunk of an extra sensor: stamps (n,) int ns, samples (n, 3), angular (n, 3); the same as n calls
        of :meth:`push_sensor`, in one output (no per-sample blocks: the measured outputs are not per sample)."""
        if sensor is Sensor.FLOOR:
            return self.push_columns(stamps_ns, accel, receive_ns=receive_ns)
        merge = self._need(sensor)
        emissions: list[Emission] = []
        events: list[PipelineEvent] = []
        produced: list[Snapshot] = []
        stamps = np.asarray(stamps_ns).reshape(-1)
        received = None if receive_ns is None else np.broadcast_to(np.asarray(receive_ns), stamps.shape)
        angular = angular_velocity if angular_velocity is not None else angular_accel
        chain = _chain(merge, sensor, angular_velocity, angular_accel)
        merge.take_columns(chain, stamps, accel, angular, received, emissions, events, produced)
        return ColumnarOutput((), tuple(emissions), (0,) * len(emissions), tuple(events), tuple(produced))

    def _need(self, sensor: Sensor) -> SensorMerge:
        if self._merge is None:
            from seated_occupant.errors import ParameterError

            name = Sensor(sensor).value
            raise ParameterError(f"sensor {name!r}: not configured (set {name}_input_type to imu or accel_stamped)")
        return self._merge


def _chain(merge: SensorMerge, sensor: Sensor, velocity: object, acceleration: object) -> SensorChain:
    """The sensor's chain; its first sample decides whether it gives an angular vector, and of which kind."""
    chain = merge.chain(sensor)
    if chain.angular is None:
        chain.angular = velocity is not None or acceleration is not None
        chain.gyro = velocity is not None
    return chain
