"""Seat-floor test signals: sines, the paper's stepped-sine sweep, chirps, band-limited random, roads, drives.

Every generator returns a :class:`FloorSignal` sampled at ``k / rate`` s (k = 0 .. n-1): the vertical
floor displacement (m), velocity (m/s) and acceleration (m/s^2, gravity not included) that belong
together exactly (analytic derivatives, or the quarter car's own states for roads), plus for roads the
distance travelled (m), the road height under the wheel (m) and the vehicle speed (m/s).
Randomness comes only from the ``numpy.random.Generator`` passed in, so a seed reproduces a signal.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from seated_occupant.errors import ParameterError
from seated_occupant.synthetic import roads

if TYPE_CHECKING:
    from collections.abc import Sequence

MAX_SAMPLES = 15_000_000
"""Most samples one signal may have (about 4 h at 1 kHz; the generators hold whole records, ~170 B/sample)."""
MAX_ROAD_POINTS = 30_000_000
"""Most points of the road profile a drive is generated on (the profile and its FFT take ~60 B/point)."""
MAX_SPEED_M_S = 100.0
"""Highest vehicle speed of a road or drive, m/s (360 km/h)."""


def _check_samples(n: float, what: str, parameters: tuple[str, ...] = ()) -> None:
    if n > MAX_SAMPLES:
        raise ParameterError(f"{what}: {n:.4g} samples, more than the {MAX_SAMPLES} a signal may hold",
                             parameters=parameters)


def stepped_sine_steps(start_hz: float, stop_hz: float, step_hz: float, *, down: bool = True) -> int:
    """How many constant-frequency steps :func:`stepped_sine` makes (counted without building them)."""
    up = max(0, int(np.ceil((stop_hz + step_hz / 2 - start_hz) / step_hz)))  # the length np.arange gives
    return 2 * up - 1 if down and up > 0 else up


def road_grid(segments: Sequence[Segment], rate_hz: float) -> tuple[float, float]:
    """Spacing (m) and number of points of the road profile :func:`drive` generates for ``segments``."""
    rough = [s.road for s in segments if s.road is not None]
    n_max = rough[0].n_max if rough else roads.RoadSpec(0.0).n_max
    speeds = [s.speed_m_s for s in segments]
    spacing = segments[0].speed_m_s / rate_hz if len(segments) == 1 else min(min(speeds) / rate_hz, 0.05 / n_max)
    length = float(np.cumsum([s.length_m for s in segments])[-1])  # summed as drive() sums it
    return spacing, float(np.ceil(length / spacing)) + 2


class FloorSignal(NamedTuple):
    """Floor motion on a uniform grid; ``distance``/``road``/``speed`` are None for non-road signals."""

    rate_hz: float
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    distance: np.ndarray | None = None
    road: np.ndarray | None = None
    speed: np.ndarray | None = None


def _samples(duration_s: float, rate_hz: float) -> np.ndarray:
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ParameterError(f"duration {duration_s!r} s: must be finite and > 0")
    if not (np.isfinite(rate_hz) and rate_hz > 0):
        raise ParameterError(f"rate {rate_hz!r} Hz: must be finite and > 0")
    _check_samples(int(round(duration_s * rate_hz)), f"{duration_s:g} s at {rate_hz:g} Hz")
    return np.arange(int(round(duration_s * rate_hz))) / rate_hz


def _from_phase(amplitude: float, phase: np.ndarray, omega: np.ndarray, domega: np.ndarray, *,
                displacement_amplitude: bool, rate_hz: float) -> FloorSignal:
    """z = A sin(phi) (displacement amplitude) or a = A sin(phi) (acceleration amplitude, z from integration)."""
    if displacement_amplitude:
        z = amplitude * np.sin(phase)
        v = amplitude * omega * np.cos(phase)
        a = amplitude * (domega * np.cos(phase) - omega**2 * np.sin(phase))
        return FloorSignal(rate_hz, z, v, a)
    # Acceleration amplitude: a = A sin(phi); for a constant frequency the motion is pure sine,
    # z = -a / omega^2, v = -A cos(phi) / omega (zero-mean, no drift).
    a = amplitude * np.sin(phase)
    return FloorSignal(rate_hz, -a / omega**2, -amplitude * np.cos(phase) / omega, a)


def sine(*, frequency_hz: float, duration_s: float, rate_hz: float, displacement_m: float | None = None,
         acceleration_mps2: float | None = None) -> FloorSignal:
    """A sine of the floor, amplitude as displacement (m) or acceleration (m/s^2), starting at phase 0."""
    if (displacement_m is None) == (acceleration_mps2 is None):
        raise ParameterError("sine: give exactly one amplitude, as displacement or as acceleration")
    if not (np.isfinite(frequency_hz) and 0 < frequency_hz < rate_hz / 2):
        raise ParameterError(f"sine frequency {frequency_hz!r} Hz: must be in (0, rate/2 = {rate_hz / 2:g})")
    t = _samples(duration_s, rate_hz)
    omega = np.full_like(t, 2 * np.pi * frequency_hz)
    amplitude = displacement_m if displacement_m is not None else acceleration_mps2
    return _from_phase(float(amplitude), omega * t, omega, np.zeros_like(t),  # type: ignore[arg-type]  # exactly one amplitude is given (checked)
                       displacement_amplitude=displacement_m is not None, rate_hz=rate_hz)


def stepped_sine(*, start_hz: float, stop_hz: float, step_hz: float, dwell_s: float, rate_hz: float,
                 displacement_m: float, down: bool = True) -> FloorSignal:
    """The paper's stepped sine: constant-displacement steps start..stop (then back down), ``dwell_s`` each.

    Phase is continuous across steps (displacement continuous; velocity changes with the frequency).
    """
    if not (0 < start_hz < stop_hz < rate_hz / 2 and step_hz > 0 and dwell_s > 0):
        raise ParameterError(f"stepped sine {start_hz}-{stop_hz} Hz step {step_hz} Hz dwell {dwell_s} s: need "
                             f"0 < start < stop < rate/2 and positive step and dwell")
    steps, per_step = stepped_sine_steps(start_hz, stop_hz, step_hz, down=down), round(dwell_s * rate_hz)
    # Counted before the frequencies exist: a tiny step would make the list itself exhaust the memory.
    _check_samples(float(per_step) * steps, f"stepped sine of {steps} steps of {dwell_s} s",
                   ("step_hz", "dwell_s"))
    up = np.arange(start_hz, stop_hz + step_hz / 2, step_hz)
    freqs = np.concatenate([up, up[-2::-1]]) if down else up
    f = np.repeat(freqs, per_step)
    omega = 2 * np.pi * f
    phase = np.concatenate(([0.0], np.cumsum(omega[:-1]) / rate_hz))
    return _from_phase(displacement_m, phase, omega, np.zeros_like(omega), displacement_amplitude=True,
                       rate_hz=rate_hz)


def sweep(*, start_hz: float, stop_hz: float, duration_s: float, rate_hz: float, displacement_m: float | None = None,
          acceleration_mps2: float | None = None, logarithmic: bool = False) -> FloorSignal:
    """Linear chirp or logarithmic sweep start -> stop over the duration.

    Amplitude as displacement (exact derivatives of z = A sin phi) or as acceleration (a = A sin phi, with
    z, v of the instantaneous frequency: exact for slow sweeps, as every sweep used for testing is).
    """
    if (displacement_m is None) == (acceleration_mps2 is None):
        raise ParameterError("sweep: give exactly one amplitude, as displacement or as acceleration")
    if not (0 < start_hz < rate_hz / 2 and 0 < stop_hz < rate_hz / 2 and start_hz != stop_hz):
        raise ParameterError(f"sweep {start_hz}-{stop_hz} Hz: both in (0, rate/2 = {rate_hz / 2:g}) and different")
    t = _samples(duration_s, rate_hz)
    big_t = duration_s
    if logarithmic:
        k = np.log(stop_hz / start_hz) / big_t
        f = start_hz * np.exp(k * t)
        phase = 2 * np.pi * start_hz * (np.exp(k * t) - 1) / k
        df = k * f
    else:
        c = (stop_hz - start_hz) / big_t
        f = start_hz + c * t
        phase = 2 * np.pi * (start_hz * t + 0.5 * c * t**2)
        df = np.full_like(t, c)
    amplitude = displacement_m if displacement_m is not None else acceleration_mps2
    return _from_phase(float(amplitude), phase, 2 * np.pi * f, 2 * np.pi * df,  # type: ignore[arg-type]  # exactly one amplitude is given (checked)
                       displacement_amplitude=displacement_m is not None, rate_hz=rate_hz)


def band_random(*, low_hz: float, high_hz: float, rms_mps2: float, duration_s: float, rate_hz: float,
                rng: np.random.Generator) -> FloorSignal:
    """Band-limited random acceleration: flat PSD in [low, high] Hz, random phases, exact r.m.s.

    Displacement and velocity are the exact (periodic) integrals of the same spectrum, zero mean.
    """
    if not (0 < low_hz < high_hz < rate_hz / 2 and rms_mps2 >= 0):
        raise ParameterError(f"random band {low_hz}-{high_hz} Hz, rms {rms_mps2} m/s^2: need 0 < low < high < "
                             f"rate/2 = {rate_hz / 2:g} and rms >= 0")
    t = _samples(duration_s, rate_hz)
    n = t.shape[0]
    f = np.fft.rfftfreq(n, 1.0 / rate_hz)
    band = (f >= low_hz) & (f <= high_hz)
    if not band.any():
        raise ParameterError(f"random band {low_hz}-{high_hz} Hz holds no frequency of a {duration_s} s record",
                             parameters=("low_hz", "high_hz", "duration_s"))
    spectrum = np.zeros(f.shape[0], complex)
    spectrum[band] = np.exp(1j * rng.uniform(0, 2 * np.pi, int(band.sum())))
    a = np.fft.irfft(spectrum, n)
    scale = rms_mps2 / np.sqrt(np.mean(a**2))
    jw = np.zeros(f.shape[0], complex)
    jw[band] = 1.0 / (2j * np.pi * f[band])
    v = np.fft.irfft(spectrum * jw, n) * scale
    z = np.fft.irfft(spectrum * jw**2, n) * scale
    return FloorSignal(rate_hz, z, v, a * scale)


class Segment(NamedTuple):
    """Part of a drive: length (m), roughness (None for a smooth road) and speed (m/s)."""

    length_m: float
    road: roads.RoadSpec | None
    speed_m_s: float


def drive(segments: Sequence[Segment], *, rate_hz: float, rng: np.random.Generator,
          bumps: Sequence[roads.Bump] = (), car: roads.QuarterCar = roads.GOLDEN_CAR,
          blend_m: float = 5.0) -> FloorSignal:
    """Floor motion of the quarter car driven over consecutive road segments at their speeds.

    One random-phase profile of unit roughness is generated for the whole drive and scaled by each
    segment's sqrt(Gd(n0)), blended linearly over ``blend_m`` at segment joins (so no step appears);
    all segments share the waviness and band of the first rough one. Speed changes are steps. The road is
    generated on a grid of at most 1/20 of the shortest wavelength (or the exact sample spacing for one
    constant speed) and read at the vehicle position by linear interpolation.
    """
    if not segments:
        raise ParameterError("drive: no segments")
    for s in segments:
        if not (np.isfinite(s.length_m) and s.length_m > 0 and np.isfinite(s.speed_m_s)
                and 0 < s.speed_m_s <= MAX_SPEED_M_S):
            raise ParameterError(f"drive segment {s.length_m!r} m at {s.speed_m_s!r} m/s: need length > 0 and "
                                 f"speed in (0, {MAX_SPEED_M_S:g}] m/s", parameters=("segments",))
    rough = [s.road for s in segments if s.road is not None]
    shape = rough[0] if rough else roads.RoadSpec(0.0)
    # Vehicle position at the sample times.
    durations = np.array([s.length_m / s.speed_m_s for s in segments])
    edges_t = np.concatenate(([0.0], np.cumsum(durations)))
    edges_x = np.concatenate(([0.0], np.cumsum([s.length_m for s in segments])))
    _check_samples(round(edges_t[-1] * rate_hz), f"drive of {edges_t[-1]:.6g} s", ("segments",))
    spacing, points = road_grid(segments, rate_hz)
    if points > MAX_ROAD_POINTS:
        raise ParameterError(f"drive of {edges_x[-1]:.6g} m: a road profile of {points:.4g} points {spacing:.3g} m "
                             f"apart, more than the {MAX_ROAD_POINTS} a drive may hold", parameters=("segments",))
    t = np.arange(max(2, int(round(edges_t[-1] * rate_hz)))) / rate_hz
    index = np.clip(np.searchsorted(edges_t, t, side="right") - 1, 0, len(segments) - 1)
    speeds = np.array([s.speed_m_s for s in segments])
    speed = speeds[index]
    x = edges_x[index] + (t - edges_t[index]) * speed
    single = len(segments) == 1
    n_grid = int(points)
    unit = roads.RoadSpec(1.0, shape.waviness, shape.n_min, shape.n_max)
    profile = roads.road_profile(n_grid, spacing, unit, rng)
    grid_x = np.arange(n_grid) * spacing
    gains = np.array([np.sqrt(s.road.gd0_m3) if s.road is not None else 0.0 for s in segments])
    if single:
        height = profile[: x.shape[0]] * gains[0]
    else:
        gain_x = np.interp(grid_x, np.repeat(edges_x[1:-1], 2) + np.tile([-blend_m / 2, blend_m / 2],
                                                                          len(segments) - 1),
                           np.repeat(gains, 2)[1:-1]) if len(segments) > 1 else np.full(n_grid, gains[0])
        height = np.interp(x, grid_x, profile * gain_x)
    height = roads.add_bumps(x, height, bumps)
    floor = roads.quarter_car_response(height, rate_hz, car)
    return FloorSignal(rate_hz, floor.displacement, floor.velocity, floor.acceleration, x, height, speed)
