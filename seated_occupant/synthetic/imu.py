"""How an IMU reads the floor: gravity, white noise, bias and mounting tilt (REP-145 specific force).

Pure numpy: :class:`ImuModel` turns a floor's vertical acceleration into the (n, 3) reading of a tilted,
noisy accelerometer; :mod:`.bag` writes that reading into a bag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from seated_occupant.errors import ParameterError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2

__all__ = ["STANDARD_GRAVITY", "ImuModel"]

STANDARD_GRAVITY = STANDARD_GRAVITY_MPS2  # m/s^2, added to the vertical of a specific-force bag


@dataclass(frozen=True)
class ImuModel:
    """How the IMU reads the floor: gravity on/off, white noise std and bias per axis (m/s^2), tilt (rad).

    Tilt: the sensor frame is the vehicle frame rotated by ``roll`` about x, then ``pitch`` about the new
    y; the reading is R^T (a + g z) for floor acceleration a and gravity g along +z (REP-145).
    """

    gravity: bool = True
    noise_std_mps2: float = 0.0
    bias_mps2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    frame_id: str = "imu_link"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.noise_std_mps2) and 0 <= self.noise_std_mps2 <= 100):
            raise ParameterError(f"IMU noise std {self.noise_std_mps2!r} m/s^2: must be in [0, 100]")
        if len(self.bias_mps2) != 3 or not all(math.isfinite(b) and abs(b) <= 100 for b in self.bias_mps2):
            raise ParameterError(f"IMU bias {self.bias_mps2!r} m/s^2: need three finite values within +-100")
        for name in ("roll_rad", "pitch_rad"):
            if not (math.isfinite(getattr(self, name)) and abs(getattr(self, name)) <= math.pi / 2):
                raise ParameterError(f"IMU tilt {name} {getattr(self, name)!r} rad: must be within +-90 deg")

    def rotation(self) -> np.ndarray:
        """R: sensor axes expressed in the vehicle frame (columns)."""
        cr, sr, cp, sp = math.cos(self.roll_rad), math.sin(self.roll_rad), math.cos(self.pitch_rad), math.sin(
            self.pitch_rad)
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        return cast("np.ndarray", rx @ ry)

    def read(self, vertical_accel: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(n, 3) specific force in the sensor frame, m/s^2."""
        n = vertical_accel.shape[0]
        vertical = vertical_accel + (STANDARD_GRAVITY if self.gravity else 0.0)
        # R^T f for f = (0, 0, vertical): the sensor axes' z components (a (n,3)@(3,3) matmul is 10x slower).
        reading = vertical[:, None] * self.rotation()[2][None, :]
        reading += np.asarray(self.bias_mps2)
        if self.noise_std_mps2 > 0:
            reading += rng.normal(0.0, self.noise_std_mps2, (n, 3))
        return cast("np.ndarray", reading)
