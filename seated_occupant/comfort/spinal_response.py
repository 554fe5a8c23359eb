"""ISO 2631-5:2018 vertical spinal response: Formula 1, the clause 5.1 conditioning, the exact offline path
(Formula 2 by FFT) and the recursive design of the streaming dose (docs/exposure.md section 1).

Formula 1 (``s = j 2 pi f``, w in rad/s, zeta a damping ratio; unity at 0 Hz)::

    H(s) = (1 + 2 z1 s/w1 + (s/w1)^2) / prod_k (1 + 2 zk s/wk + (s/wk)^2)
    zero (w1, z1) = (34, 0.35); poles (31, 0.21), (230, 0.88), (260, 0.80), (320, 0.40), (380, 0.75), (420, 0.65)

Conditioning (clause 5.1, as docs/exposure.md gives it): the offset is removed (the mean of the first
``start_window_s``, default 1 s, as the ISO 2631-1 streams start), then a 2nd-order Butterworth high
pass at 0.01 Hz and a 4th-order Butterworth low pass at 80 Hz band-limit the record. Both paths do the
same: the offset and the high pass in the time domain with the same compiled kernel (bilinear design,
within 0.008 % of the analog high pass over 0.5-40 Hz at 160 Hz, less above); the 80 Hz low pass
analytically with Formula 1, since a digital 80 Hz low pass is far off at rates near 160 Hz.

* Offline, Formula 2: ``A_z = F^-1[H B_80 F[a]]`` by FFT over the conditioned record, zero-padded by the
  time the slowest pole of ``H B_80`` takes to decay to 1e-15 (5.3 s), so the product is a linear,
  not a circular, convolution. The band-limited product is not causal: its ripple before a shock is
  about 3e-5 of the shock's response at 160 Hz, 1e-16 at 1 kHz (too small for the peak count).
* Recursive: impulse invariance of ``H B_80`` in parallel form, one complex one-pole section per
  conjugate pole pair (``z = exp(p T)``, residues of the partial fractions), scaled to unity at DC.
  Its aliasing error at f is about ``|H(fs - f)| / |H(f)|``, small because ``H B_80`` falls as f^-14.
  Largest complex deviation from the analog response over 0.5 Hz ... min(40 Hz, 0.4 fs): 0.0074 % at
  160 Hz, 1.4e-4 % at 200 Hz, 3e-6 % at 250 Hz, < 1e-6 % from 400 Hz to 1 MHz; with the high pass's
  bilinear error added, 0.013 % at 160 Hz, 0.0047 % at 200 Hz (docs/exposure.md section 1).

Both accept any rate from :data:`MIN_SAMPLE_RATE_HZ` (160 Hz, twice the standard's 80 Hz band top) up
to the package's sample-rate limit; below it the measurement cannot hold the band and is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, frequency_array, start_window_samples
from seated_occupant.errors import InputSignalError, ParameterError
from seated_occupant.limits import MAX_ACCELERATION_MPS2

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ACCURACY_BAND_HZ", "FORMULA_1_POLES", "FORMULA_1_ZERO", "HIGH_PASS_HZ", "LOW_PASS_HZ", "MIN_SAMPLE_RATE_HZ",
    "SpinalFilterDesign", "acceleration_record", "band_limit_response", "check_sample_rate", "condition_record",
    "conditioned_response", "design_spinal_filter", "fft_pad_s", "fft_spinal_response", "high_pass_response",
    "spinal_transfer",
]

FORMULA_1_ZERO = (34.0, 0.35)  # (w rad/s, zeta)
FORMULA_1_POLES = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65))
HIGH_PASS_HZ, HIGH_PASS_ORDER = 0.01, 2  # clause 5.1 band limits, Butterworth
LOW_PASS_HZ, LOW_PASS_ORDER = 80.0, 4
MIN_SAMPLE_RATE_HZ = 2 * LOW_PASS_HZ
ACCURACY_BAND_HZ = (0.5, 40.0)  # and at most 0.4 fs: where the recursive design is specified (within 2 %)
_ACCURACY_TOP_PER_RATE = 0.4
_FFT_TAIL = 1e-15  # the padded FFT lets the response decay to this fraction


def _butterworth(order: int, w: float) -> tuple[tuple[float, float], ...]:
    """A Butterworth denominator of even ``order`` at ``w`` rad/s as quadratic factors (w, zeta)."""
    return tuple((w, math.sin((2 * k - 1) * math.pi / (2 * order))) for k in range(1, order // 2 + 1))


LOW_PASS_FACTORS = _butterworth(LOW_PASS_ORDER, 2 * math.pi * LOW_PASS_HZ)
HIGH_PASS_FACTORS = _butterworth(HIGH_PASS_ORDER, 2 * math.pi * HIGH_PASS_HZ)


def _factor(omega: NDArray[np.float64], w: float, zeta: float) -> NDArray[np.complex128]:
    """``1 + 2 zeta s/w + (s/w)^2`` at ``s = j omega`` (real arithmetic: a record's FFT has millions of bins)."""
    ratio = omega / w
    out = np.empty(omega.shape, dtype=np.complex128)
    out.real = 1 - ratio * ratio
    out.imag = 2 * zeta * ratio
    return out


def _product(omega: NDArray[np.float64], factors: tuple[tuple[float, float], ...]) -> NDArray[np.complex128]:
    out = np.ones(omega.shape, dtype=np.complex128)
    for w, zeta in factors:
        out *= _factor(omega, w, zeta)
    return out


def _omega(f_hz: ArrayLike, what: str) -> NDArray[np.float64]:
    return 2 * np.pi * frequency_array(f_hz, what)


def spinal_transfer(f_hz: ArrayLike) -> NDArray[np.complex128]:
    """Formula 1, the seat-to-spine transfer H(j 2 pi f) at ``f_hz`` (Hz, any shape; dimensionless)."""
    omega = _omega(f_hz, "spinal transfer")
    return _factor(omega, *FORMULA_1_ZERO) / _product(omega, FORMULA_1_POLES)


def band_limit_response(f_hz: ArrayLike) -> NDArray[np.complex128]:
    """The 4th-order Butterworth 80 Hz low pass of clause 5.1 (analog) at ``f_hz`` (Hz)."""
    return 1 / _product(_omega(f_hz, "80 Hz band limit"), LOW_PASS_FACTORS)


def high_pass_response(f_hz: ArrayLike) -> NDArray[np.complex128]:
    """The 2nd-order Butterworth 0.01 Hz high pass of clause 5.1 (analog) at ``f_hz`` (Hz); 0 at 0 Hz."""
    omega = _omega(f_hz, "0.01 Hz band limit")
    (w, _), = HIGH_PASS_FACTORS
    return -((omega / w) ** 2) / _product(omega, HIGH_PASS_FACTORS)


def conditioned_response(f_hz: ArrayLike) -> NDArray[np.complex128]:
    """``H B_80``: Formula 1 with the 80 Hz band limit, what both paths apply after the high pass."""
    omega = _omega(f_hz, "spinal transfer")
    return _factor(omega, *FORMULA_1_ZERO) / _product(omega, FORMULA_1_POLES + LOW_PASS_FACTORS)


def _quadratic_root(w: float, zeta: float) -> complex:
    """The root with positive imaginary part of 1 + 2 zeta s/w + (s/w)^2 (zeta < 1), rad/s."""
    return complex(-zeta * w, w * math.sqrt(1 - zeta * zeta))


def _upper_zpk() -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128]]:
    """Zeros and poles of ``H B_80`` (all of them), and the upper-half-plane poles, rad/s."""
    zero = _quadratic_root(*FORMULA_1_ZERO)
    upper = [_quadratic_root(w, zeta) for w, zeta in FORMULA_1_POLES + LOW_PASS_FACTORS]
    poles = np.array(upper + [p.conjugate() for p in upper])
    return np.array([zero, zero.conjugate()]), poles, np.array(upper)


def check_sample_rate(sample_rate_hz: object, *, what: str = "spinal response sample rate") -> float:
    """``sample_rate_hz`` if at least :data:`MIN_SAMPLE_RATE_HZ` (ParameterError naming the rate otherwise)."""
    fs = _checks.sample_rate(sample_rate_hz, what=what)
    if fs < MIN_SAMPLE_RATE_HZ:
        raise ParameterError(
            f"{what}: {fs:g} Hz, expected at least {MIN_SAMPLE_RATE_HZ:g} Hz (ISO 2631-5 band-limits the record at "
            f"{LOW_PASS_HZ:g} Hz, which a lower rate cannot hold; no spinal dose at this rate)")
    return fs


@dataclass(frozen=True, eq=False)
class SpinalFilterDesign:
    """The recursive spinal response at one rate: the 0.01 Hz high pass, then ``H B_80`` in parallel form.

    ``coefficients`` (1 + S, 5): per complex one-pole section ``q.real, q.imag, c.real, c.imag, d`` (the
    section ``w <- q w + c u`` outputs ``d u + 2 Re w``); row 0 the high pass, rows 1 ... S the sections
    of ``H B_80``, whose outputs add up (d = 0). Read-only (designs are cached and shared).
    """

    sample_rate_hz: float
    coefficients: NDArray[np.float64]

    @property
    def accuracy_band_hz(self) -> tuple[float, float]:
        """Where the design is specified: 0.5 Hz to min(40 Hz, 0.4 fs)."""
        return ACCURACY_BAND_HZ[0], min(ACCURACY_BAND_HZ[1], _ACCURACY_TOP_PER_RATE * self.sample_rate_hz)

    def _sections(self, rows: slice, z_inv: NDArray[np.complex128]) -> NDArray[np.complex128]:
        k = self.coefficients[rows]
        q = (k[:, 0] + 1j * k[:, 1])[None, :]
        c = (k[:, 2] + 1j * k[:, 3])[None, :]
        zi = z_inv[:, None]
        return np.asarray(np.sum(c / (1 - q * zi) + np.conj(c) / (1 - np.conj(q) * zi), axis=1), dtype=np.complex128)

    def frequency_response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """Complex response of the whole recursive path (high pass and ``H B_80``) at ``f_hz`` (Hz)."""
        f = frequency_array(f_hz, "spinal filter frequency response")
        z_inv = np.exp(-2j * np.pi * f.ravel() / self.sample_rate_hz)
        high_pass = self.coefficients[0, 4] + self._sections(slice(0, 1), z_inv)
        return np.asarray(high_pass * self._sections(slice(1, None), z_inv), dtype=np.complex128).reshape(f.shape)

    def largest_deviation(self, points: int = 2000) -> float:
        """Largest ``|H_d / (H B_80 B_0.01) - 1|`` over :attr:`accuracy_band_hz` (log grid of ``points``)."""
        f = np.geomspace(*self.accuracy_band_hz, points)
        analog = conditioned_response(f) * high_pass_response(f)
        return float(np.max(np.abs(self.frequency_response(f) / analog - 1)))


def design_spinal_filter(sample_rate_hz: float) -> SpinalFilterDesign:
    """The recursive design at ``sample_rate_hz`` (Hz, at least 160); cached per rate."""
    return _design(check_sample_rate(sample_rate_hz))


@lru_cache(maxsize=32)
def _design(fs: float) -> SpinalFilterDesign:
    period = 1.0 / fs
    zeros, poles, upper = _upper_zpk()
    gain = np.prod(-poles).real / np.prod(-zeros).real  # unity at 0 Hz
    rows = []
    # The high pass by the bilinear transform, as d + sum c / (1 - q/z) from the analog poles directly (the
    # roots of its digital denominator are ill-conditioned: a near-double root at z = 1).
    hp = np.array([_quadratic_root(*HIGH_PASS_FACTORS[0])])
    hp = np.concatenate([hp, hp.conjugate()])
    half = hp * period / 2
    q_hp = (1 + half) / (1 - half)
    hp_gain = (1 / np.prod(1 - half)).real
    top = int(np.argmax(q_hp.imag))
    q, other = q_hp[top], q_hp[1 - top]
    one_minus_inverse = hp[top] * period / (1 + half[top])  # 1 - 1/q without cancellation
    c_hp = hp_gain * one_minus_inverse**2 / ((q - other) / q)
    rows.append((q.real, q.imag, c_hp.real, c_hp.imag, (hp_gain / (q * other)).real))
    # H B_80 by impulse invariance: T r_k / (1 - exp(p_k T) / z) per upper pole, scaled to unity at DC.
    sections = []
    for p in upper:
        others = poles[poles != p]
        residue = gain * np.prod(p - zeros) / np.prod(p - others)
        sections.append((np.exp(p * period), period * residue))
    dc = sum(2 * (c / (1 - q_k)).real for q_k, c in sections)
    rows += [(q_k.real, q_k.imag, (c / dc).real, (c / dc).imag, 0.0) for q_k, c in sections]
    coefficients = np.array(rows, dtype=np.float64)
    coefficients.setflags(write=False)
    return SpinalFilterDesign(sample_rate_hz=fs, coefficients=coefficients)


def fft_pad_s() -> float:
    """Time for the slowest pole of ``H B_80`` to decay to :data:`_FFT_TAIL` (s)."""
    _, poles, _ = _upper_zpk()
    return math.log(1 / _FFT_TAIL) / float(np.min(-poles.real))


def acceleration_record(acceleration: ArrayLike, what: str = "vertical acceleration") -> NDArray[np.float64]:
    """A 1-D, non-empty record of finite samples within the physical limit (m/s^2)."""
    x = np.ascontiguousarray(_checks.as_float_array(what, acceleration))
    if x.ndim != 1 or x.size == 0:
        raise InputSignalError(f"{what}: shape {x.shape}, expected a non-empty 1-D array")
    _checks.finite_samples(what, x)
    big = np.flatnonzero(np.abs(x) > MAX_ACCELERATION_MPS2)
    if big.size:
        i = int(big[0])
        raise InputSignalError(f"{what}: sample {i} is {_checks.describe(x[i])} m/s^2, expected at most "
                               f"{MAX_ACCELERATION_MPS2:g} m/s^2 in magnitude")
    return x


def condition_record(x: NDArray[np.float64], design: SpinalFilterDesign, start_window_s: float) -> NDArray[np.float64]:
    """The offset (start-window mean) and the 0.01 Hz high pass of a checked record (m/s^2)."""
    from seated_occupant.comfort import _spinal_kernel as kernel
    from seated_occupant.comfort.streaming import start_level

    window = start_window_samples(start_window_s, design.sample_rate_hz)
    state = kernel.new_state(design.coefficients.shape[0])
    state[kernel.LEVEL] = start_level(x[:window].reshape(-1, 1))[0]
    out = np.empty_like(x)
    code = kernel.condition_chunk(x, design.coefficients, state, out)
    assert code == -1, code  # the record was checked
    return out


def fft_spinal_response(acceleration: ArrayLike, sample_rate_hz: float, *,
                        start_window_s: float = DEFAULT_START_WINDOW_S) -> NDArray[np.float64]:
    """Formula 2 over a whole record: A_z (n,) in m/s^2 of a vertical seat acceleration (n,) in m/s^2
    (gravity removed or not: the offset is removed) on a uniform grid at ``sample_rate_hz`` (>= 160 Hz).

    Memory: a few arrays of the padded length (the record plus 5.3 s) in float64 and complex128.
    """
    from scipy import fft

    fs = check_sample_rate(sample_rate_hz)
    x = acceleration_record(acceleration)
    design = design_spinal_filter(fs)
    conditioned = condition_record(x, design, start_window_s)
    n = x.size
    length = fft.next_fast_len(n + math.ceil(fft_pad_s() * fs), real=True)
    spectrum = fft.rfft(conditioned, length) * conditioned_response(fft.rfftfreq(length, 1 / fs))
    return np.ascontiguousarray(fft.irfft(spectrum, length)[:n])
