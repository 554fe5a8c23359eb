"""ISO 2631-1 / BS 6841 frequency weightings: analog definitions and their digital realisation.

One table (:class:`Weighting`, one :class:`WeightingDefinition` row each) drives the analog response
(:func:`analog_response`), the digital design (:func:`design_weighting`), the documentation and the tests.

Analog definition (ISO 2631-1:1997 Annex A, ISO 8041), ``s = j 2 pi f``, ``w_i = 2 pi f_i``::

    W(s) = K Hh Hl Ht Hs
    Hh = 1 / (1 + sqrt2 w1/s + (w1/s)^2)                    high-pass (band limit)
    Hl = 1 / (1 + sqrt2 s/w2 + (s/w2)^2)                    low-pass (band limit)
    Ht = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)           acceleration-velocity transition
    Hs = (w5/w6)^2 (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2)   upward step

An infinite frequency means that term (or that factor of Ht) is absent.

Digital design (why not a plain bilinear transform: it squeezes the whole analog axis below the Nyquist
frequency, which at 50 Hz puts Wk 20-70 % off near the top of its band):

* poles: matched z, ``z = exp(p T)``, for every analog pole pair whose damped frequency is below
  0.3 x sample rate (the impulse response keeps the analog modes exactly). A pair above that (only the
  100 Hz band-limiting low-pass, below about 240 Hz sample rate) is replaced by two poles at ``z = 0``,
  which frees two more numerator coefficients for the fit below;
* zeros: the analog double zero at ``s = 0`` becomes an exact double zero at ``z = 1`` (no DC leaks);
  the other zeros come from a weighted linear least-squares fit of the analog response on a log grid
  from a quarter of the band bottom to 0.49 x sample rate (weight 1 in the band, 0.03 outside, error
  relative to ``max(|W|, 1 % of the peak)``). The fit is phase-relaxed: it is repeated with the analog
  magnitude and the phase of the previous fit, so it converges to a magnitude fit (ISO tolerances are on
  magnitude; the phase stays within 8 degrees of the analog one at 50-100 Hz, 2.5 at 200 Hz, 0.7 at
  300 Hz, 0.1 from 1 kHz).
  The numerator is parametrised in the scaled bilinear variable ``(1 - 1/z)/(1 + 1/z)``, so the fit is
  well conditioned at any sample rate;
* gain: least-squares on the relative magnitude in the band.

Result (checked by test/comfort/test_weighting.py): magnitude within 0.7 % of the analog definition from
the bottom of the band to ``min(0.3 fs, top of band)`` for every weighting and every rate from 50 Hz
(Wf from 5 Hz) up: 0.64 % at 50 Hz, 0.35 % at 200 Hz, 0.08 % at 500 Hz, 0.01 % at 1 kHz (the
criterion is 2 %). Bands: 0.5-80 Hz, Wf 0.1-0.5 Hz.

Units: a weighting is a dimensionless factor, so it keeps the unit of what it weights. The m/s^2 in the
docstrings below is rad/s^2 for a rotation weighted with We (ISO 2631-1 8.2: angular acceleration, whose
k in m/rad then gives m/s^2; see :mod:`seated_occupant.comfort.locations`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant import _checks
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_START_WINDOW_S",
    "DigitalWeighting",
    "Weighting",
    "WeightingDefinition",
    "WeightingFilter",
    "analog_response",
    "apply_weighting",
    "design_weighting",
    "frequency_array",
    "parse_weighting",
    "start_window_samples",
]

_INF = math.inf
_SQRT2 = math.sqrt(2.0)

# Design constants (see the module docstring).
_MATCHED_POLE_LIMIT = 0.3  # keep a matched pole pair when its damped frequency is below this x fs
_FIT_HIGH = 0.49  # fit grid top, x fs
_FIT_LOW = 0.25  # fit grid bottom, x band bottom
_FIT_POINTS = 600
_OUT_OF_BAND_WEIGHT = 0.03
_RELATIVE_FLOOR = 0.01  # errors are relative to max(|W|, this x peak |W|)
_PHASE_ITERATIONS = 20


class WeightingDefinition(NamedTuple):
    """One row of the ISO 8041 / ISO 2631-1 weighting table (frequencies in Hz, ``inf`` = absent)."""

    f1: float  # high-pass corner
    f2: float  # low-pass corner
    f3: float  # Ht numerator corner
    f4: float  # Ht denominator corner
    q4: float
    f5: float  # Hs numerator corner
    q5: float
    f6: float  # Hs denominator corner
    q6: float
    gain: float  # K
    band_low_hz: float  # nominal frequency range of the weighting
    band_high_hz: float
    min_sample_rate_hz: float  # lowest rate the digital design supports
    use: str


class Weighting(Enum):
    """The frequency weightings, each with its analog definition (docs/model.md section 5)."""

    WK = WeightingDefinition(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0, 0.5, 80.0, 50.0,
                             "vertical (z) seat, health and comfort")
    WD = WeightingDefinition(0.4, 100.0, 2.0, 2.0, 0.63, _INF, math.nan, _INF, math.nan, 1.0, 0.5, 80.0, 50.0,
                             "horizontal (x, y) seat, health and comfort")
    WF = WeightingDefinition(0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0, 0.1, 0.5, 5.0,
                             "vertical, motion sickness (MSDV)")
    WC = WeightingDefinition(0.4, 100.0, 8.0, 8.0, 0.63, _INF, math.nan, _INF, math.nan, 1.0, 0.5, 80.0, 50.0,
                             "backrest fore-aft (x), comfort")
    WE = WeightingDefinition(0.4, 100.0, 1.0, 1.0, 0.63, _INF, math.nan, _INF, math.nan, 1.0, 0.5, 80.0, 50.0,
                             "rotational, comfort")
    WB = WeightingDefinition(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024, 0.5, 80.0, 50.0,
                             "vertical, BS 6841 / ISO 2631-4 (rail)")

    @property
    def definition(self) -> WeightingDefinition:
        """Corner frequencies and gains of the weighting (ISO 2631-1 Table 3, BS 6841)."""
        return self.value

    @property
    def label(self) -> str:
        """Conventional name, e.g. ``"Wk"``."""
        return "W" + self.name[1].lower()

    def __reduce_ex__(self, protocol: object) -> tuple[Any, ...]:  # Any: JSON/YAML-ready values of mixed types
        # Pickle by name: the values hold NaN (never equal to itself), so the default lookup by value fails.
        return getattr, (type(self), self.name)


def parse_weighting(name: str | Weighting) -> Weighting:
    """Weighting from its conventional name (``"Wk"``, ``"wk"``, ``"k"``) or the enum itself."""
    if isinstance(name, Weighting):
        return name
    key = str(name).strip().lower()
    key = key[1:] if key.startswith("w") and len(key) == 2 else key
    for weighting in Weighting:
        if weighting.label[1].lower() == key:
            return weighting
    known = ", ".join(w.label for w in Weighting)
    raise ParameterError(f"weighting: {name!r} is not a known weighting; choose one of {known}")


def frequency_array(f_hz: ArrayLike, what: str) -> NDArray[np.float64]:
    """``f_hz`` (Hz, any shape) as a float64 array; ParameterError naming ``what`` at a non-finite one."""
    f = np.asarray(f_hz, dtype=np.float64)
    bad = f[~np.isfinite(f)]
    if bad.size:
        raise ParameterError(f"{what}: frequency {_checks.describe(bad.flat[0])} Hz, expected finite frequencies")
    return f


def analog_response(weighting: Weighting, f_hz: ArrayLike) -> NDArray[np.complex128]:
    """Complex analog response W(j 2 pi f) of ``weighting`` at frequencies ``f_hz`` (Hz, any shape).

    Returns an array of the same shape (dimensionless; 0 at f = 0).
    """
    d = weighting.definition
    f = frequency_array(f_hz, f"analog_response({weighting.label})")
    s = 2j * np.pi * f
    response = np.full(f.shape, d.gain, dtype=np.complex128)
    w1 = 2 * np.pi * d.f1
    # Hh written as s^2 / (s^2 + ...) so that f = 0 gives 0 instead of a division by zero.
    response *= s * s / (s * s + _SQRT2 * w1 * s + w1 * w1)
    if math.isfinite(d.f2):
        w2 = 2 * np.pi * d.f2
        response /= 1 + _SQRT2 * s / w2 + (s / w2) ** 2
    if math.isfinite(d.f4):
        w4 = 2 * np.pi * d.f4
        numerator = 1 + s / (2 * np.pi * d.f3) if math.isfinite(d.f3) else 1.0
        response *= numerator / (1 + s / (d.q4 * w4) + (s / w4) ** 2)
    if math.isfinite(d.f5):
        w5, w6 = 2 * np.pi * d.f5, 2 * np.pi * d.f6
        response *= (w5 / w6) ** 2 * (1 + s / (d.q5 * w5) + (s / w5) ** 2) / (1 + s / (d.q6 * w6) + (s / w6) ** 2)
    return response


def _analog_pole_pairs(d: WeightingDefinition) -> list[NDArray[np.complex128]]:
    """Poles (rad/s) of each second-order denominator, the high-pass pair first."""
    pairs = [(d.f1, 1 / _SQRT2)]
    if math.isfinite(d.f2):
        pairs.append((d.f2, 1 / _SQRT2))
    if math.isfinite(d.f4):
        pairs.append((d.f4, d.q4))
    if math.isfinite(d.f6):
        pairs.append((d.f6, d.q6))
    return [np.roots([1.0, 2 * np.pi * f / q, (2 * np.pi * f) ** 2]).astype(np.complex128) for f, q in pairs]


@dataclass(frozen=True, eq=False)
class DigitalWeighting:
    """A weighting realised as a cascade of second-order sections at one sample rate.

    ``sos``: (n_sections, 6) ``[b0, b1, b2, 1, a1, a2]`` (scipy convention), the high-pass section first.
    ``zi_unit``: (n_sections, 2) transposed-direct-form-II state of the steady state under a unit
    constant input (zero output: every weighting blocks DC); a filter started at level ``L`` uses
    ``zi_unit * L``, so a constant input at ``L`` (a gravity offset) gives no start-up transient. The
    filters here start at the mean of the first ``start_window_s`` (:class:`WeightingFilter`).
    Arrays are read-only (designs are cached and shared).
    """

    weighting: Weighting
    sample_rate_hz: float
    sos: NDArray[np.float64]
    zi_unit: NDArray[np.float64]

    @property
    def criterion_band_hz(self) -> tuple[float, float]:
        """Frequency range over which the design is specified: band bottom to min(0.3 fs, band top)."""
        d = self.weighting.definition
        return d.band_low_hz, min(d.band_high_hz, 0.3 * self.sample_rate_hz)

    def frequency_response(self, f_hz: ArrayLike) -> NDArray[np.complex128]:
        """Complex response of the digital filter at ``f_hz`` (Hz, any shape)."""
        from scipy.signal import sosfreqz

        f = frequency_array(f_hz, f"{self.weighting.label} frequency_response")
        _, h = sosfreqz(self.sos, worN=f.ravel(), fs=self.sample_rate_hz)
        return np.asarray(h, dtype=np.complex128).reshape(f.shape)


def _check_rate(weighting: Weighting, sample_rate_hz: float) -> float:
    return _checks.sample_rate(sample_rate_hz, what=f"{weighting.label} sample rate",
                               minimum_hz=weighting.definition.min_sample_rate_hz)


def design_weighting(weighting: Weighting, sample_rate_hz: float) -> DigitalWeighting:
    """Digital realisation of ``weighting`` at ``sample_rate_hz`` (Hz); cached per (weighting, rate)."""
    return _design(weighting, _check_rate(weighting, sample_rate_hz))


@lru_cache(maxsize=64)
def _design(weighting: Weighting, fs: float) -> DigitalWeighting:
    from scipy.linalg import solve_triangular
    from scipy.signal import sosfilt_zi, sosfreqz, zpk2sos

    d = weighting.definition
    period = 1.0 / fs
    band_low, band_top = d.band_low_hz, min(d.band_high_hz, 0.3 * fs)

    pole_pairs: list[NDArray[np.complex128]] = []
    for i, analog_pair in enumerate(_analog_pole_pairs(d)):
        # Damped frequency of a complex pair; a real pair is judged by its natural frequency.
        damped_hz = float(np.max(np.abs(analog_pair.imag))) / (2 * np.pi)
        characteristic_hz = damped_hz if damped_hz > 0 else float(np.max(np.abs(analog_pair))) / (2 * np.pi)
        keep = i == 0 or characteristic_hz < _MATCHED_POLE_LIMIT * fs
        pole_pairs.append(np.exp(analog_pair * period) if keep else np.zeros(2, dtype=np.complex128))
    poles = np.concatenate(pole_pairs)
    n_free = poles.size - 2  # numerator order left after the double zero at z = 1

    f = np.geomspace(_FIT_LOW * band_low, _FIT_HIGH * fs, _FIT_POINTS)
    z_inv = np.exp(-2j * np.pi * f * period)
    target = analog_response(weighting, f)
    in_band = (f >= band_low) & (f <= band_top)
    weight = np.where(in_band, 1.0, _OUT_OF_BAND_WEIGHT) / np.maximum(
        np.abs(target), _RELATIVE_FLOOR * np.max(np.abs(target[in_band]))
    )
    # Fixed part of the response: double zero at z = 1 over the matched poles.
    fixed = (1 - z_inv) ** 2 / np.prod(1 - poles[None, :] * z_inv[:, None], axis=1)
    # Numerator basis u^k ((1 + 1/z)/2)^n_free, u the bilinear variable scaled to the band centre.
    scale = 2 * math.tan(math.pi * math.sqrt(band_low * band_top) * period)
    u = (2 / scale) * (1 - z_inv) / (1 + z_inv)
    basis = np.stack([u**k * ((1 + z_inv) / 2) ** n_free * fixed for k in range(n_free + 1)], axis=1)
    rows = basis * weight[:, None]
    real_rows = np.vstack([rows.real, rows.imag])
    column_norm = np.linalg.norm(real_rows, axis=0)
    # One QR factorisation serves every phase iteration; the small products avoid BLAS calls, whose
    # thread start-up dominates at this size on a loaded machine.
    q, r = np.linalg.qr(real_rows / column_norm)
    goal = target
    for _ in range(_PHASE_ITERATIONS + 1):
        rhs = goal * weight
        projected = (q * np.concatenate([rhs.real, rhs.imag])[:, None]).sum(axis=0)
        coefficients = solve_triangular(r, projected) / column_norm
        goal = np.abs(target) * np.exp(1j * np.angle((basis * coefficients).sum(axis=1)))

    u_roots = np.roots(coefficients[::-1])
    zeros = (1 + scale * u_roots / 2) / (1 - scale * u_roots / 2)
    zeros = np.concatenate([zeros, -np.ones(n_free - zeros.size)])  # lost degree = zeros at z = -1
    high_pass = np.concatenate([[1.0, -2.0, 1.0], np.real(np.poly(pole_pairs[0]))])
    others = zpk2sos(zeros, poles[2:], 1.0, pairing="nearest") if n_free else np.empty((0, 6))
    sos = np.vstack([high_pass[None, :], others])

    _, unscaled = sosfreqz(sos, worN=f[in_band], fs=fs)
    ratio = np.abs(unscaled) / np.abs(target[in_band])
    sign = 1.0 if np.real(np.sum(np.conj(unscaled) * target[in_band])) >= 0 else -1.0
    sos[0, :3] *= sign * np.sum(ratio) / np.sum(ratio * ratio)

    zi_unit = np.asarray(sosfilt_zi(sos), dtype=np.float64)
    sos.setflags(write=False)
    zi_unit.setflags(write=False)
    return DigitalWeighting(weighting=weighting, sample_rate_hz=fs, sos=sos, zi_unit=zi_unit)


DEFAULT_START_WINDOW_S = 1.0


def start_window_samples(start_window_s: float, sample_rate_hz: float) -> int:
    """Samples in the start window: ``round(start_window_s fs)``, at least 1 (0 s: the first sample)."""
    window = _checks.within("start_window_s", start_window_s, low=0.0, unit="s")
    return max(1, int(round(window * sample_rate_hz)))


class WeightingFilter:
    """Streaming (stateful) weighting filter: feed samples in chunks of any length.

    Start-up: the filter starts in the steady state of a constant input at the mean of the first
    ``start_window_s`` of input (default 1 s; 0: the first sample alone). A record's first sample is one
    noisy value; starting from it (or from rest on an offset signal) would make the difference between it
    and the record's level a step, which the weighting turns into a start-up spike in MTVV, VDV and the
    crest factor. The mean over a second removes a gravity offset exactly and leaves a step of about the
    noise r.m.s. / sqrt(samples in the window).

    Latency: to know that mean, the first window is held back. :meth:`process` returns nothing until the
    window is full, then the whole window at once, then each chunk's own output (so outputs lag the input
    by ``start_window_s`` during start-up only). :meth:`flush` ends the start-up early (at the end of a
    record shorter than the window): it starts from the mean of what was fed and returns its output.

    Output is identical, sample for sample, to :func:`apply_weighting` on the concatenated input (same
    buffer, same compiled kernel). A chunk with a NaN or Inf is rejected whole (state unchanged).
    """

    def __init__(self, weighting: Weighting, sample_rate_hz: float, *,
                 start_window_s: float = DEFAULT_START_WINDOW_S) -> None:
        from seated_occupant.comfort import streaming

        self._kernel = streaming.sos_filter_chunk
        self.design = design_weighting(weighting, sample_rate_hz)
        self.start_window_samples = start_window_samples(start_window_s, self.design.sample_rate_hz)
        self._start: streaming.StartWindow | None = streaming.StartWindow(self.start_window_samples, 1)
        self._state = np.zeros((self.design.sos.shape[0], 2))

    @property
    def pending_samples(self) -> int:
        """Samples fed but not yet returned (0 once started)."""
        return self._start.count if self._start is not None else 0

    def _begin(self) -> NDArray[np.float64]:
        """Start from the mean of the buffered samples; returns their output."""
        assert self._start is not None
        buffered = self._start.rows[:, 0]
        self._state[:] = np.asarray(self.design.zi_unit) * self._start.level()[0]
        self._start = None
        out = np.empty(buffered.size)
        self._kernel(buffered, self.design.sos, self._state, out)
        return out

    def process(self, chunk: ArrayLike) -> NDArray[np.float64]:
        """Weighted acceleration (m/s^2) for the samples this call releases (see the class docstring):
        empty while the start window fills, then ``pending_samples + len(chunk)`` values, then ``len(chunk)``."""
        x = np.ascontiguousarray(chunk, dtype=np.float64)
        label = self.design.weighting.label
        if x.ndim != 1:
            raise InputSignalError(f"{label} filter input chunk: shape {x.shape}, expected a 1-D array")
        _checks.finite_samples(f"{label} filter input chunk", x, suffix="chunk rejected, state unchanged")
        if self._start is not None:
            taken = self._start.take(x.reshape(-1, 1))
            if self._start.missing:
                return np.empty(0)
            head, x = self._begin(), x[taken:]
        else:
            head = None
        out = np.empty_like(x)
        self._kernel(x, self.design.sos, self._state, out)
        return out if head is None else np.concatenate([head, out])

    def flush(self) -> NDArray[np.float64]:
        """End the start-up now: start from the mean of the samples fed so far and return their output
        (empty if the filter has already started or nothing was fed)."""
        if self._start is None or self._start.count == 0:
            return np.empty(0)
        return self._begin()


def apply_weighting(acceleration: ArrayLike, weighting: Weighting, sample_rate_hz: float, *,
                    start_window_s: float = DEFAULT_START_WINDOW_S) -> NDArray[np.float64]:
    """Batch weighting of a 1-D acceleration record (m/s^2, uniform ``sample_rate_hz``).

    The filter starts in the steady state of the mean of the first ``start_window_s`` (the whole record
    if shorter; see :class:`WeightingFilter`), so a constant offset (gravity) gives no start-up transient
    and, the weightings blocking DC, does not reach the output at all.
    Raises InputSignalError on an empty record or a non-finite sample.
    """
    x = _checks.as_float_array("acceleration", acceleration)
    if x.ndim != 1 or x.size == 0:
        raise InputSignalError(f"acceleration: shape {x.shape}, expected a non-empty 1-D array")
    stream = WeightingFilter(weighting, sample_rate_hz, start_window_s=start_window_s)
    return np.concatenate([stream.process(x), stream.flush()])
