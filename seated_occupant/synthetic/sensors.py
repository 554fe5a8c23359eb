"""Synthetic seat-surface, backrest, feet and head sensors with known truth, made from a floor signal.

Each sensor reads the floor's vertical acceleration through a documented linear transfer, sampled at its
own rate with its own white noise, all on the floor's time base (one clock; a sensor may start later by
``SensorSpec.time_offset_s``). Accelerations are in the seated basicentric axes (x fore-aft, y lateral,
z vertical, REP-103), m/s^2, gravity not included (a bag writer adds gravity and mounting tilt):

=========== ============================================================================================
sensor      truth
=========== ============================================================================================
seat        z = :data:`CUSHION` applied to the floor (SDOF base excitation, 4 Hz, damping ratio 0.25);
            x = y = 0. Optional rotations (``seat_rotation_rms``): independent band-limited random angular
            accelerations rx, ry, rz, read as angular velocity (a gyro) with its own noise.
backrest    z = :data:`BACKREST_VERTICAL` applied to the floor (8 Hz, 0.1: frame and foam);
            x = :data:`BACKREST_FORE_AFT_GAIN` (0.3) x that (an inclined back couples vertical into
            fore-aft); y = 0.
feet        the floor itself (H = 1): ISO 2631-1 measures the feet on the surface they rest on, which in
            a car is the floor.
head        a head acceleration the caller gives on the floor's grid (the occupant model's prediction),
            resampled and with the head sensor's noise.
=========== ============================================================================================

Transfers: ``H(s) = (2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2)`` from floor acceleration to
sensor acceleration (:class:`SdofTransfer`). The cushion values are the usual conventional-seat ones: a
resonance near 4 Hz, effective above about 6 Hz (peak |H| 2.28 at 3.79 Hz); the damping ratio and the
backrest and feet transfers are design choices (no sourced values were found), stated here and in
docs/comfort.md.

How: each transfer multiplies the floor record's FFT (as :func:`~seated_occupant.synthetic.signals.band_random`
builds its spectrum), and resampling evaluates the same Fourier series at the sensor's instants (an ideal
band limit at the sensor's Nyquist frequency). For a periodic floor (``periodic=True``, the default: a
band-random floor or whole cycles of a sine) both are exact, and :func:`expected_seat_factor`,
sqrt(sum |X H W|^2 / sum |X W|^2) over the record's FFT bins X, is the exact SEAT of the seat signal made.
A road or a sweep is not periodic (``periodic=False``): the straight line through the record's ends is
taken out first and put back after (every transfer here passes a ramp unchanged: H(0) = 1, H'(0) = 0), so
the wrap has no jump; the first second then carries a little of the record's end, harmless for SEAT and
H1, and the expected SEAT is exact only to that.

Randomness comes only from the ``numpy.random.Generator`` passed in, one draw per sensor in a fixed order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2
from seated_occupant.synthetic.signals import FloorSignal

if TYPE_CHECKING:
    from collections.abc import Mapping

    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BACKREST_FORE_AFT_GAIN",
    "BACKREST_VERTICAL",
    "CUSHION",
    "DEFAULT_SENSORS",
    "SdofTransfer",
    "SensorRecord",
    "SensorSpec",
    "SyntheticSensor",
    "expected_seat_factor",
    "synthetic_sensors",
]


@dataclass(frozen=True)
class SdofTransfer:
    """Base-excited single-degree-of-freedom transfer, floor acceleration to sensor acceleration."""

    natural_frequency_hz: float
    damping_ratio: float

    def __post_init__(self) -> None:
        _checks.positive("transfer natural frequency", self.natural_frequency_hz, unit="Hz")
        _checks.within("transfer damping ratio", self.damping_ratio, low=0.0, high=10.0, low_inclusive=False)

    def response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """H(j 2 pi f) at ``f_hz`` (Hz, any shape), dimensionless; 1 at 0 Hz."""
        s = 2j * np.pi * np.asarray(f_hz, dtype=np.float64)
        wn = 2 * np.pi * self.natural_frequency_hz
        stiff = 2 * self.damping_ratio * wn * s + wn * wn
        return np.asarray(stiff / (s * s + stiff), dtype=np.complex128)


CUSHION = SdofTransfer(4.0, 0.25)
"""Seat cushion, floor z to seat-surface z: a conventional foam seat (resonance near 4 Hz)."""
BACKREST_VERTICAL = SdofTransfer(8.0, 0.1)
"""Backrest z from floor z: the seat frame and backrest foam (a design choice)."""
BACKREST_FORE_AFT_GAIN = 0.3
"""Backrest x = this x backrest z: the inclined back's vertical-to-fore-aft coupling (a design choice)."""


class SyntheticSensor(Enum):
    """The sensors besides the floor IMU; the value is the default topic name."""

    SEAT = "seat_imu"
    BACKREST = "backrest_imu"
    FEET = "feet_imu"
    HEAD = "head_imu"

    @property
    def location(self) -> MeasurementLocation:
        """Where the sensor is (the head sensor measures the occupant's head)."""
        return {SyntheticSensor.SEAT: MeasurementLocation.SEAT_SURFACE,
                SyntheticSensor.BACKREST: MeasurementLocation.BACKREST, SyntheticSensor.FEET: MeasurementLocation.FEET,
                SyntheticSensor.HEAD: MeasurementLocation.OCCUPANT_HEAD}[self]


@dataclass(frozen=True)
class SensorSpec:
    """One sensor: rate (Hz), white accelerometer noise density (m/s^2/sqrt(Hz), one-sided), gyro noise
    density (rad/s/sqrt(Hz)) and the delay of its first sample after the floor's first (s)."""

    rate_hz: float
    noise_density: float = 0.0
    gyro_noise_density: float = 0.0
    time_offset_s: float = 0.0

    def __post_init__(self) -> None:
        _checks.sample_rate(self.rate_hz, what="sensor rate")
        _checks.within("sensor noise density", self.noise_density, low=0.0, high=1.0, unit="m/s^2/sqrt(Hz)")
        _checks.within("sensor gyro noise density", self.gyro_noise_density, low=0.0, high=1.0,
                       unit="rad/s/sqrt(Hz)")
        _checks.within("sensor time offset", self.time_offset_s, low=0.0, high=1.0, unit="s")

    def noise_std(self, density: float) -> float:
        """Per-sample standard deviation of white noise of one-sided ``density`` at this rate."""
        return density * math.sqrt(self.rate_hz / 2.0)


_MEMS = 100e-6 * STANDARD_GRAVITY_MPS2  # 100 ug/sqrt(Hz): a common MEMS accelerometer
DEFAULT_SENSORS: Mapping[SyntheticSensor, SensorSpec] = {
    SyntheticSensor.SEAT: SensorSpec(1000.0, _MEMS, math.radians(0.005)),
    SyntheticSensor.BACKREST: SensorSpec(1000.0, _MEMS),
    SyntheticSensor.FEET: SensorSpec(1000.0, _MEMS),
    SyntheticSensor.HEAD: SensorSpec(200.0, 1.5 * _MEMS),
}
"""Five-sensor rig: seat, backrest and feet at 1 kHz, head at 200 Hz; gyro 0.005 deg/s/sqrt(Hz) on the seat."""


@dataclass(frozen=True, eq=False)
class SensorRecord:
    """One synthetic sensor's samples: stamps (s, floor time base), readings with noise and the truth.

    ``acceleration``, ``true_acceleration``: (n, 3) x, y, z in m/s^2; ``angular_velocity`` (n, 3) rad/s with
    gyro noise and ``true_angular_acceleration`` (n, 3) rad/s^2, or None where the sensor has no gyro;
    ``noise_std_mps2``: the accelerometer noise's per-sample standard deviation (m/s^2).
    """

    sensor: SyntheticSensor
    rate_hz: float
    times_s: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    true_acceleration: NDArray[np.float64]
    angular_velocity: NDArray[np.float64] | None = None
    true_angular_acceleration: NDArray[np.float64] | None = None
    noise_std_mps2: float = 0.0


class _Spectrum:
    """A record on the floor grid as its FFT plus the line through its ends, evaluable at another rate."""

    def __init__(self, values: NDArray[np.float64], rate_hz: float, periodic: bool) -> None:
        n = values.shape[0]
        self.n, self.rate_hz = n, rate_hz
        self.start = 0.0 if periodic else float(values[0])
        self.slope = 0.0 if periodic else float(values[-1] - values[0]) / (n - 1) * rate_hz
        self.coefficients = np.fft.rfft(values - (self.start + self.slope * np.arange(n) / rate_hz))

    def at(self, spec: SensorSpec, transfer: NDArray[np.complex128] | None = None) -> NDArray[np.float64]:
        """The record (times ``transfer``) at the sensor's instants offset + k / rate within the record."""
        duration = self.n / self.rate_hz
        period_samples = duration * spec.rate_hz
        m = int(round(period_samples))
        if abs(period_samples - m) > 1e-6 * max(1.0, m):
            raise ParameterError(f"sensor rate {spec.rate_hz:g} Hz: the {duration:g} s record is not a whole number "
                                 "of its samples")
        f = np.fft.rfftfreq(self.n, 1.0 / self.rate_hz)
        spectrum = self.coefficients * (1.0 if transfer is None else transfer)
        spectrum = spectrum * np.exp(2j * np.pi * f * spec.time_offset_s)
        kept = m // 2 + 1
        out = np.zeros(kept, dtype=np.complex128)
        take = min(kept, spectrum.shape[0])
        out[:take] = spectrum[:take]
        if m % 2 == 0:
            out[-1] = 0.0  # the sensor's Nyquist bin: no real-only half component
        values = np.fft.irfft(out, m) * (m / self.n)
        count = int(math.floor((duration - spec.time_offset_s) * spec.rate_hz - 1e-9)) + 1
        t = spec.time_offset_s + np.arange(count) / spec.rate_hz
        # The ramp goes back unfiltered: it is the record's trend, which every transfer here passes (H(0) = 1).
        return np.asarray(values[:count] + self.start + self.slope * t, dtype=np.float64)


def _floor_vertical(floor: FloorSignal | ArrayLike) -> NDArray[np.float64]:
    values = floor.acceleration if isinstance(floor, FloorSignal) else floor
    a = _checks.as_float_array("floor acceleration", values)
    if a.ndim != 1 or a.shape[0] < 2:
        raise InputSignalError(f"floor acceleration: shape {a.shape}, expected a 1-D record of at least 2 samples")
    _checks.finite_samples("floor acceleration", a)
    return a


def _rotation(n: int, rate_hz: float, rms: tuple[float, float, float], band_hz: tuple[float, float],
              rng: np.random.Generator) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Independent flat-spectrum angular accelerations (n, 3) rad/s^2 and their angular velocities (rad/s)."""
    f = np.fft.rfftfreq(n, 1.0 / rate_hz)
    band = (f >= band_hz[0]) & (f <= band_hz[1]) & (f > 0)
    if not band.any():
        raise ParameterError(f"seat rotation band {band_hz!r} Hz holds no frequency of the record")
    alpha, omega = np.zeros((n, 3)), np.zeros((n, 3))
    for axis, level in enumerate(rms):
        spectrum = np.zeros(f.shape[0], dtype=np.complex128)
        spectrum[band] = np.exp(1j * rng.uniform(0, 2 * np.pi, int(band.sum())))
        a = np.fft.irfft(spectrum, n)
        scale = level / math.sqrt(float(np.mean(a * a)))
        integral = np.zeros_like(spectrum)
        integral[band] = spectrum[band] / (2j * np.pi * f[band])
        alpha[:, axis] = a * scale
        omega[:, axis] = np.fft.irfft(integral, n) * scale
    return alpha, omega


def synthetic_sensors(floor: FloorSignal, *, rng: np.random.Generator,
                      sensors: Mapping[SyntheticSensor, SensorSpec] = DEFAULT_SENSORS,
                      head_acceleration: ArrayLike | None = None,
                      seat_rotation_rms: tuple[float, float, float] | None = None,
                      rotation_band_hz: tuple[float, float] = (0.5, 20.0), cushion: SdofTransfer = CUSHION,
                      periodic: bool = True) -> dict[SyntheticSensor, SensorRecord]:
    """The ``sensors``' records for ``floor`` (see the module docstring), in :class:`SyntheticSensor` order.

    ``head_acceleration``: (n,) vertical or (n, 3) head acceleration on the floor's grid (m/s^2), needed
    when the head is asked for. ``seat_rotation_rms``: rx, ry, rz r.m.s. angular acceleration (rad/s^2) of
    the seat's independent rotations over ``rotation_band_hz`` (None: the seat does not rotate; a seat with
    a gyro then reads its noise alone). ``periodic``: whether ``floor`` (and the head) is one period of a
    periodic signal (module docstring; False for roads and sweeps).
    """
    vertical = _floor_vertical(floor)
    rate, n = float(floor.rate_hz), vertical.shape[0]
    f = np.fft.rfftfreq(n, 1.0 / rate)
    floor_z = _Spectrum(vertical, rate, periodic)
    head = None
    if SyntheticSensor.HEAD in sensors:
        if head_acceleration is None:
            raise ParameterError("head sensor: needs head_acceleration (the occupant's predicted head motion)")
        given = _checks.as_float_array("head acceleration", head_acceleration)
        if given.shape not in ((n,), (n, 3)):
            raise InputSignalError(f"head acceleration: shape {given.shape}, expected ({n},) or ({n}, 3) on the floor "
                                   "grid")
        _checks.finite_samples("head acceleration", given)
        head = given.reshape(-1, 1) * np.array([[0.0, 0.0, 1.0]]) if given.ndim == 1 else given
    rotation = None
    if seat_rotation_rms is not None:
        levels = tuple(_checks.within(f"seat rotation r.m.s. {a}", v, low=0.0, unit="rad/s^2")
                       for a, v in zip(("rx", "ry", "rz"), seat_rotation_rms, strict=True))
        rotation = _rotation(n, rate, (levels[0], levels[1], levels[2]), rotation_band_hz, rng)
    records = {}
    for sensor in SyntheticSensor:
        spec = sensors.get(sensor)
        if spec is None:
            continue
        truth: list[NDArray[np.float64]]
        if sensor is SyntheticSensor.SEAT:
            z = floor_z.at(spec, cushion.response(f))
            truth = [np.zeros_like(z), np.zeros_like(z), z]
        elif sensor is SyntheticSensor.BACKREST:
            z = floor_z.at(spec, BACKREST_VERTICAL.response(f))
            truth = [BACKREST_FORE_AFT_GAIN * z, np.zeros_like(z), z]
        elif sensor is SyntheticSensor.FEET:
            z = floor_z.at(spec)
            truth = [np.zeros_like(z), np.zeros_like(z), z]
        else:
            assert head is not None
            truth = [_Spectrum(head[:, i], rate, periodic).at(spec) for i in range(3)]
        true_acceleration = np.column_stack(truth)
        reading = true_acceleration + rng.normal(0.0, spec.noise_std(spec.noise_density), true_acceleration.shape)
        omega = alpha = None
        if sensor is SyntheticSensor.SEAT and (rotation is not None or spec.gyro_noise_density > 0):
            shape = true_acceleration.shape
            if rotation is not None:
                alpha = np.column_stack([_Spectrum(rotation[0][:, i], rate, True).at(spec) for i in range(3)])
                omega = np.column_stack([_Spectrum(rotation[1][:, i], rate, True).at(spec) for i in range(3)])
            else:
                alpha, omega = np.zeros(shape), np.zeros(shape)
            omega = omega + rng.normal(0.0, spec.noise_std(spec.gyro_noise_density), shape)
        times = spec.time_offset_s + np.arange(true_acceleration.shape[0]) / spec.rate_hz
        records[sensor] = SensorRecord(sensor, spec.rate_hz, times, reading, true_acceleration, omega, alpha,
                                       spec.noise_std(spec.noise_density))
    return records


def expected_seat_factor(floor: FloorSignal | ArrayLike, rate_hz: float, transfer: SdofTransfer = CUSHION,
                         weighting: Weighting = Weighting.WK) -> float:
    """The exact SEAT of ``transfer`` for this realised floor record (m/s^2 at ``rate_hz``):
    sqrt(sum_k |X_k H_k W_k|^2 / sum_k |X_k W_k|^2) over the record's FFT bins, W the analog weighting."""
    vertical = _floor_vertical(floor)
    fs = _checks.sample_rate(rate_hz, what="floor rate")
    f = np.fft.rfftfreq(vertical.shape[0], 1.0 / fs)
    weighted = np.abs(np.fft.rfft(vertical) * analog_response(weighting, f)) ** 2
    total = float(np.sum(weighted))
    if total == 0.0:
        raise InputSignalError("floor acceleration: no weighted content; SEAT is undefined")
    return math.sqrt(float(np.sum(weighted * np.abs(transfer.response(f)) ** 2)) / total)
