"""ISO 8608 road profiles, discrete bumps and potholes, and the quarter car that turns a road into floor motion.

Road roughness (ISO 8608:2016): displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-w`` with ``n0 = 0.1``
cycle/m, waviness ``w`` (2 for the classes), classes A-H at the geometric mean of their band,
``Gd(n0) = 16e-6 * 4**k`` m^3 (A 16e-6 ... H 262144e-6; the class limits are x/÷ 2, so class A's upper
limit 32e-6, which some code uses for "A", is the A/B boundary). Synthesis is the sum of cosines with
random phases, ``h(x) = sum sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i)`` over ``n_i = i dn`` in the band,
evaluated for all x at once by an inverse FFT.

Quarter car: the IRI "Golden Car" of ASTM E1926 (per unit sprung mass: ks/ms = 63.3 1/s^2, cs/ms = 6.0
1/s, kt/ms = 653 1/s^2, mu/ms = 0.15; sprung mode about 1.2 Hz, wheel hop about 10 Hz), or any other
set. The sprung-mass vertical motion is the seat-floor motion. It is solved exactly for a road input
that is linear between samples (first-order-hold discretisation of the state space), so the result does
not depend on an integrator step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Sequence

N0_CYCLES_PER_M = 0.1
ISO_CLASSES = "ABCDEFGH"
CLASS_GD0_M3 = {c: 16e-6 * 4.0**k for k, c in enumerate(ISO_CLASSES)}
"""Geometric-mean Gd(n0) of each ISO 8608 class, m^3 (at n0 = 0.1 cycle/m)."""
MAX_GD0_M3 = 2.0 * CLASS_GD0_M3["H"]
"""Largest Gd(n0) a road is made with, m^3: the upper limit of class H, the roughest ISO 8608 defines."""
MAX_WAVINESS = 5.0
"""Largest PSD exponent w (ISO 8608 uses 2; measured roads lie within about 1.5-3.5)."""
MAX_SPATIAL_FREQUENCY = 1000.0
"""Highest spatial frequency of a road band, cycle/m (1 mm wavelength: below a tyre's contact patch)."""
MAX_BUMP_HEIGHT_M = 1.0
"""Largest bump height or pothole depth, m."""


def class_gd0(road_class: str) -> float:
    """Gd(n0) of an ISO 8608 class letter A-H, m^3 (the class's geometric mean)."""
    key = road_class.strip().upper()
    if key not in CLASS_GD0_M3:
        raise ParameterError(f"road class {road_class!r}: expected one of {', '.join(ISO_CLASSES)}")
    return CLASS_GD0_M3[key]


@dataclass(frozen=True)
class RoadSpec:
    """An ISO 8608 roughness: Gd(n0) in m^3, waviness, and the spatial band in cycle/m."""

    gd0_m3: float
    waviness: float = 2.0
    n_min: float = 0.01
    n_max: float = 10.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.gd0_m3) and self.gd0_m3 >= 0):  # a unit roughness (1 m^3) is scaled by drive()
            raise ParameterError(f"road Gd(n0) {self.gd0_m3!r} m^3: must be finite and >= 0", parameters=("gd0_m3",))
        if not (np.isfinite(self.waviness) and 0 < self.waviness <= MAX_WAVINESS):
            raise ParameterError(f"road waviness {self.waviness!r}: must be in (0, {MAX_WAVINESS:g}]",
                                 parameters=("waviness",))
        if not (0 < self.n_min < self.n_max <= MAX_SPATIAL_FREQUENCY):
            raise ParameterError(f"road band {self.n_min!r}-{self.n_max!r} cycle/m: need 0 < n_min < n_max <= "
                                 f"{MAX_SPATIAL_FREQUENCY:g}", parameters=("n_min", "n_max"))

    def psd(self, n: np.ndarray) -> np.ndarray:
        """One-sided displacement PSD Gd(n), m^3 (m^2 per cycle/m), zero outside the band."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.n_min) & (n <= self.n_max)
        out = np.zeros_like(n)
        out[inside] = self.gd0_m3 * (n[inside] / N0_CYCLES_PER_M) ** (-self.waviness)
        return out


def road_profile(n_points: int, spacing_m: float, spec: RoadSpec, rng: np.random.Generator) -> np.ndarray:
    """Road heights (m) at ``x = k * spacing_m``, k < n_points: sum of cosines with random phases.

    The band is cut at the grid's Nyquist frequency ``0.5 / spacing_m`` where that is lower than n_max.
    """
    if n_points < 2 or not spacing_m > 0:
        raise ParameterError(f"road grid {n_points} points at {spacing_m!r} m: need >= 2 points and spacing > 0")
    import scipy.fft

    size = scipy.fft.next_fast_len(n_points, real=True)  # a prime length would make the FFT 10x slower
    n = np.fft.rfftfreq(size, spacing_m)
    dn = n[1]
    amplitude = np.sqrt(2.0 * spec.psd(n) * dn)
    if size % 2 == 0:
        amplitude[-1] = 0.0  # the Nyquist bin has no phase freedom
    phases = rng.uniform(0.0, 2.0 * np.pi, n.shape[0])
    # irfft(X)[k] = (1/N) sum X_i e^{2 pi j i k / N}: X_i = (N/2) A_i e^{j phi_i} gives sum A_i cos(...).
    return cast("np.ndarray", scipy.fft.irfft(amplitude * np.exp(1j * phases) * (size / 2.0), size)[:n_points])


class Bump(NamedTuple):
    """A discrete obstacle: start position (m), height (m, negative for a pothole) and length (m)."""

    position_m: float
    height_m: float
    length_m: float


def add_bumps(x_m: np.ndarray, heights_m: np.ndarray, bumps: Sequence[Bump]) -> np.ndarray:
    """Heights with each bump added as a raised-cosine (1 - cos) / 2 profile over its length.

    On positions that never decrease (a drive) each bump touches only the samples in its reach, found by
    bisection, so many bumps on a long drive cost what they cover, not bumps x samples.
    """
    out = np.array(heights_m, dtype=float, copy=True)
    x = np.asarray(x_m, dtype=float)
    ordered = x.shape[0] < 2 or bool(np.all(x[1:] >= x[:-1]))
    for bump in bumps:
        if not (np.isfinite(bump.position_m) and np.isfinite(bump.length_m) and bump.length_m > 0
                and np.isfinite(bump.height_m) and abs(bump.height_m) <= MAX_BUMP_HEIGHT_M):
            raise ParameterError(f"bump at {bump.position_m} m: height {bump.height_m} m must be within "
                                 f"+-{MAX_BUMP_HEIGHT_M:g} m and length {bump.length_m} m finite and > 0")
        # u >= 0 exactly where x >= position; u <= 1 nowhere beyond position + 2 length: a window that
        # holds every sample the bump changes, and the same mask inside it.
        low, high = ((int(np.searchsorted(x, bump.position_m, "left")),
                      int(np.searchsorted(x, bump.position_m + 2.0 * bump.length_m, "right")))
                     if ordered else (0, x.shape[0]))
        u = (x[low:high] - bump.position_m) / bump.length_m
        inside = (u >= 0) & (u <= 1)
        out[low:high][inside] += bump.height_m * 0.5 * (1.0 - np.cos(2.0 * np.pi * u[inside]))
    return out


@dataclass(frozen=True)
class QuarterCar:
    """Linear quarter car: sprung and unsprung mass (kg), suspension stiffness/damping, tyre stiffness."""

    sprung_mass_kg: float
    unsprung_mass_kg: float
    suspension_stiffness_n_m: float
    suspension_damping_n_s_m: float
    tyre_stiffness_n_m: float
    name: str = "custom"

    def __post_init__(self) -> None:
        for key in ("sprung_mass_kg", "unsprung_mass_kg", "suspension_stiffness_n_m", "tyre_stiffness_n_m"):
            value = getattr(self, key)
            if not (np.isfinite(value) and value > 0):
                raise ParameterError(f"quarter car {key} {value!r}: must be finite and > 0")
        if not (np.isfinite(self.suspension_damping_n_s_m) and self.suspension_damping_n_s_m >= 0):
            raise ParameterError(f"quarter car suspension_damping_n_s_m {self.suspension_damping_n_s_m!r}: "
                                 "must be finite and >= 0")

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) for the state (zs, zs', zu, zu') driven by the road height zr (m, SI units)."""
        ms, mu = self.sprung_mass_kg, self.unsprung_mass_kg
        ks, cs, kt = self.suspension_stiffness_n_m, self.suspension_damping_n_s_m, self.tyre_stiffness_n_m
        a = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-ks / ms, -cs / ms, ks / ms, cs / ms],
                      [0.0, 0.0, 0.0, 1.0],
                      [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]])
        b = np.array([[0.0], [0.0], [0.0], [kt / mu]])
        return a, b


GOLDEN_CAR = QuarterCar(sprung_mass_kg=1.0, unsprung_mass_kg=0.15, suspension_stiffness_n_m=63.3,
                        suspension_damping_n_s_m=6.0, tyre_stiffness_n_m=653.0, name="iri_golden_car")
"""ASTM E1926 IRI reference quarter car, per unit sprung mass (the ratios are all that matters)."""


class FloorMotion(NamedTuple):
    """Sprung-mass (seat-floor) vertical displacement (m), velocity (m/s), acceleration (m/s^2)."""

    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def quarter_car_response(road_m: np.ndarray, sample_rate_hz: float, car: QuarterCar = GOLDEN_CAR) -> FloorMotion:
    """Floor motion of ``car`` over road heights sampled at ``sample_rate_hz`` (linear between samples).

    Starts at rest on the first road height (static equilibrium relative to gravity); exact
    first-order-hold discretisation, evaluated with ``scipy.signal.sosfilt`` per output.
    """
    import scipy.signal

    a, b = car.state_space()
    c = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], a[1]])
    d = np.array([[0.0], [0.0], b[1]])
    ad, bd, cd, dd, _ = scipy.signal.cont2discrete((a, b, c, d), 1.0 / sample_rate_hz, method="foh")
    road = np.asarray(road_m, dtype=float)
    offset = road[0]
    outputs = []
    for row in range(3):
        # Second-order sections: a polynomial of poles clustered near z = 1 (1 Hz at 2 kHz) loses digits.
        z, p, k = scipy.signal.ss2zpk(ad, bd, cd[row : row + 1], dd[row : row + 1])
        outputs.append(scipy.signal.sosfilt(scipy.signal.zpk2sos(z, p, k), road - offset))
    return FloorMotion(outputs[0] + offset, outputs[1], outputs[2])
