"""Angular acceleration from a gyro's angular velocity on the uniform grid, for the rotational axes (We).

ISO 2631-1 weights seat rotations as angular acceleration (rad/s^2) with We. An IMU measures angular
velocity omega (rad/s), so it is differentiated on the resampled uniform grid (T = 1 / fs) by the
backward difference::

    alpha[n] = (omega[n] - omega[n-1]) / T        D(z) = (1 - 1/z) / T,  |D(f)| = 2 sin(pi f T) / T

It is causal (a stream needs no look-ahead), adds half a sample of delay (which r.m.s. and VDV do not
see) and is close enough in magnitude: for a flat angular-acceleration spectrum over 0.5-20 Hz the
We-weighted r.m.s. comes out low by 0.06 % at 200 Hz and 0.002 % at 1 kHz (the central difference,
(omega[n+1] - omega[n-1]) / 2T, is 0.23 % low at 200 Hz and needs a sample of look-ahead). No low-pass is
added: We's own 100 Hz band limit is the differentiator's band limit. Gyro bias cancels in the difference.
A gap must restart the difference (:meth:`AngularAccelerationStream.reset`): never difference across one.

**Noise.** Differencing raises white noise with frequency: per sample, white gyro noise of standard
deviation sigma becomes sqrt(2) sigma / T of raw alpha (1414 sigma at 1 kHz), which is why a raw alpha
trace looks awful. But We turns from acceleration to velocity weighting above 1 Hz (f3 = f4 = 1 Hz), so
|D We| stays bounded (about 6.3 s^-1 from 2 to 50 Hz, then down with the 100 Hz low-pass) and the weighted
noise is finite. For white gyro noise of one-sided density N (rad/s/sqrt(Hz))::

    sigma_alpha,w = N sqrt( integral_0^{fs/2} |D(f)|^2 |We(f)|^2 df ) = N G(fs)

with G = 65.1 at fs = 1 kHz and 52.3 at 200 Hz (:func:`weighted_noise_gain`, in sqrt(Hz)/s). Example: an IMU
gyro of 0.005 deg/s/sqrt(Hz) (8.7e-5 rad/s/sqrt(Hz)) at 1 kHz gives a_w,rx noise of about 0.0057 rad/s^2,
k a_w = 0.0036 m/s^2 for roll (k = 0.63 m/rad): small beside ride values of 0.1-1 m/s^2. Quantisation acts
as white noise of LSB / sqrt(12) per sample (0.061 deg/s LSB: 1.4e-5 rad/s/sqrt(Hz) at 1 kHz), negligible.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.weighting import Weighting, analog_response
from seated_occupant.errors import InputSignalError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "AngularAccelerationStream",
    "angular_acceleration",
    "differentiator_response",
    "weighted_noise_gain",
]

_NOISE_GRID_POINTS = 200_001


def _block(what: str, values: ArrayLike, offset: int = 0) -> NDArray[np.float64]:
    x = _checks.as_float_array(what, values)
    if x.ndim not in (1, 2):
        raise InputSignalError(f"{what}: shape {x.shape}, expected (n,) or (n, axes)")
    _checks.finite_samples(what, x, offset=offset)
    return x


def angular_acceleration(angular_velocity: ArrayLike, sample_rate_hz: float, *,
                         previous: ArrayLike | None = None) -> NDArray[np.float64]:
    """Backward-difference angular acceleration (rad/s^2) of ``angular_velocity`` (rad/s, (n,) or (n, axes),
    uniform ``sample_rate_hz``), same shape.

    ``previous``: the sample before the block (shape of one row); without it the first output is 0 (the
    rate taken as constant before the record). InputSignalError on a non-finite sample (index named).
    """
    fs = _checks.sample_rate(sample_rate_hz, what="angular acceleration sample rate")
    omega = _block("angular velocity", angular_velocity)
    if omega.shape[0] == 0:
        return cast("NDArray[np.float64]", omega.copy())
    before = omega[:1] if previous is None else _block("previous angular velocity", previous).reshape(omega[:1].shape)
    return np.diff(omega, axis=0, prepend=before) * fs


class AngularAccelerationStream:
    """The backward difference of :func:`angular_acceleration` over blocks of any length: the same values,
    bit for bit, as on the whole record. The first sample after construction or :meth:`reset` gives 0."""

    def __init__(self, sample_rate_hz: float) -> None:
        self.sample_rate_hz = _checks.sample_rate(sample_rate_hz, what="angular acceleration sample rate")
        self.reset()

    def reset(self) -> None:
        """Forget the last sample (after a gap: never difference across one)."""
        self._last: NDArray[np.float64] | None = None
        self._received = 0

    def push(self, angular_velocity: ArrayLike) -> NDArray[np.float64]:
        """Angular acceleration (rad/s^2) of a block of angular velocity (rad/s, (n,) or (n, axes)), same shape.
        A block failing a check raises InputSignalError and is not taken in."""
        omega = _block("angular velocity block", angular_velocity, offset=self._received)
        if self._last is not None and omega.shape[1:] != self._last.shape[1:]:
            raise InputSignalError(f"angular velocity block: shape {omega.shape}, expected (n, "
                                   f"{', '.join(map(str, self._last.shape[1:]))}) as before")
        if omega.shape[0] == 0:
            return cast("NDArray[np.float64]", omega.copy())
        alpha = angular_acceleration(omega, self.sample_rate_hz, previous=self._last)
        self._last = omega[-1:].copy()
        self._received += omega.shape[0]
        return alpha


def differentiator_response(f_hz: ArrayLike, sample_rate_hz: float) -> NDArray[np.complex128]:
    """Complex response (1 - exp(-j 2 pi f T)) / T of the backward difference at ``f_hz`` (1/s, any shape);
    its modulus is 2 sin(pi f T) / T (2 pi f at low frequency)."""
    fs = _checks.sample_rate(sample_rate_hz, what="differentiator sample rate")
    f = np.asarray(f_hz, dtype=np.float64)
    return np.asarray((1.0 - np.exp(-2j * np.pi * f / fs)) * fs, dtype=np.complex128)


def weighted_noise_gain(sample_rate_hz: float, weighting: Weighting = Weighting.WE) -> float:
    """G = sqrt(integral_0^{fs/2} |D(f)|^2 |W(f)|^2 df) (sqrt(Hz)/s): the We-weighted angular-acceleration noise
    (rad/s^2 r.m.s.) per unit one-sided white gyro noise density (rad/s/sqrt(Hz)); analog W, backward D."""
    fs = _checks.sample_rate(sample_rate_hz, what="differentiator sample rate")
    f = np.linspace(0.0, fs / 2, _NOISE_GRID_POINTS)
    integrand = np.abs(differentiator_response(f, fs)) ** 2 * np.abs(analog_response(weighting, f)) ** 2
    return math.sqrt(float(np.trapezoid(integrand, f)))
