"""The instrumented points of the measured-motion contract (:mod:`seated_occupant.live.measured_block`, which
re-exports :class:`Sensor`), apart from it so that the settings can name them without an import cycle. No ROS.
"""

from __future__ import annotations

from enum import Enum

from seated_occupant.comfort.locations import MeasurementLocation

__all__ = ["Sensor"]


class Sensor(str, Enum):
    """An instrumented point: its value is the parameter prefix (``seat_imu_topic`` ...)."""

    FLOOR = "floor"
    SEAT = "seat"
    BACKREST = "backrest"
    FEET = "feet"
    HEAD = "head"

    @property
    def input_topic(self) -> str:
        """The default (relative, remappable) input topic: ``imu`` for the floor, ``<name>_imu`` else."""
        return "imu" if self is Sensor.FLOOR else f"{self.value}_imu"

    @property
    def location_name(self) -> str:
        """The topic prefix under ``comfort/``: ``head_measured`` for the head (``head`` is the model's)."""
        return "head_measured" if self is Sensor.HEAD else self.value

    @property
    def location(self) -> MeasurementLocation:
        """The ISO 2631-1 location whose weightings and factors apply."""
        return _LOCATIONS[self]


_LOCATIONS = {
    Sensor.FLOOR: MeasurementLocation.SEAT_FLOOR,
    Sensor.SEAT: MeasurementLocation.SEAT_SURFACE,
    Sensor.BACKREST: MeasurementLocation.BACKREST,
    Sensor.FEET: MeasurementLocation.FEET,
    Sensor.HEAD: MeasurementLocation.OCCUPANT_HEAD,
}
