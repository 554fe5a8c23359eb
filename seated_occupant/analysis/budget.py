"""How much work one analysis may ask for: each limit once, the size each request implies, one message.

``analyze`` checks every option against these before it loads anything (its ``--help`` states them), and
the analyses check their own arguments with the same numbers, so no option can take the machine: a
frequency grid of 20 million points, a posture grid of 10^8 linear analyses or a stepped sine of 10^9 s
is refused in one line naming what was asked, the size it implies and the limit. The limits leave ample
room above the paper's studies (in brackets, what each default asks) and keep one run within a few
minutes on a two-core machine (benchmarks/bench_analysis.py times the defaults). Imports no numpy.
"""

from __future__ import annotations

import math

from seated_occupant.errors import ParameterError

__all__ = ["FRF_MAX_FREQUENCY_HZ", "FRF_START_HZ", "FRF_STEP_HZ", "IDENTIFY_MAX_BAND_HZ",
           "IDENTIFY_MAX_CURVE_POINTS", "IDENTIFY_MIN_RESOLUTION_HZ", "IDENTIFY_RESOLUTION_HZ", "MAX_CURVE_POINTS",
           "MAX_LINEAR_ANALYSES", "POSTURE_MAX_STEP_DEG", "SWEEP_MAX_AMPLITUDES", "SWEEP_MAX_AMPLITUDE_M",
           "SWEEP_MAX_DWELL_S", "SWEEP_MAX_SIMULATED_S", "SWEEP_MAX_STEPS", "frf_points", "max_workers",
           "posture_analyses", "require", "stiffness_analyses", "sweep_steps", "veering_analyses"]

#: The frequency grid of ``analyze frf``: from 0.1 Hz in 0.05 Hz steps.
FRF_START_HZ, FRF_STEP_HZ = 0.1, 0.05
#: Highest frequency of ``analyze frf``, Hz (3999 points; default 20 Hz, 399). The model's modes lie below
#: 25 Hz and ISO 2631-1's weightings end at 80 Hz.
FRF_MAX_FREQUENCY_HZ = 200.0
#: Points of one computed response curve (the library's frequency responses; 40 MB of 5x5 complex systems).
MAX_CURVE_POINTS = 100_000
#: Linear analyses (free lengths, equilibrium, matrices: about 2.5 ms each here) per posture, stiffness or
#: veering study (defaults: about 80, 396 and 11 532).
MAX_LINEAR_ANALYSES = 30_000
#: Stepped sine: frequency steps per direction (default 50), dwell per step (50 s; a step's samples are held
#: in memory, 600 s at 1 kHz about 200 MB), amplitudes (4, one process each), simulated seconds in all
#: (20 008 s, every amplitude up and down: about 45 s on two cores).
SWEEP_MAX_STEPS = 1000
SWEEP_MAX_DWELL_S = 600.0
SWEEP_MAX_AMPLITUDES = 16
SWEEP_MAX_AMPLITUDE_M = 0.1
SWEEP_MAX_SIMULATED_S = 100_000.0
#: Identification: highest band edge, Hz (default 20; the model's STH is searched on a 0.01 Hz grid over
#: the band at every evaluation), target points in the band (the built-in ISO 5982 curve has 196), finest
#: resolution of the STH estimated from a bag, Hz (100 s segments), and its default.
IDENTIFY_MAX_BAND_HZ = 100.0
IDENTIFY_MAX_CURVE_POINTS = 20_000
IDENTIFY_MIN_RESOLUTION_HZ = 0.01
IDENTIFY_RESOLUTION_HZ = 0.25
#: Angle ranges of the posture study, deg (parametric.POSTURE_RANGES_DEG), and its fixed extra points.
_POSTURE_SPANS_DEG = (20.0, 50.0, 60.0)
#: Largest posture angle step, deg: the smallest range (the seat pan's); a larger step adds no angle to it.
POSTURE_MAX_STEP_DEG = min(_POSTURE_SPANS_DEG)
_POSTURE_EXTRA_POINTS = 3 * 2
#: Stiffness study: six stiffnesses, each at its factors plus 0.5, 1 and 2, plus two analyses each for the
#: sensitivities; veering: each grid point and a step of each of the two parameters.
_STIFFNESSES, _STIFFNESS_EXTRA_FACTORS = 6, 3


def require(what: str, size: float, limit: float, unit: str, *, hint: str = "",
            parameters: tuple[str, ...] = ()) -> None:
    """Raise :class:`ParameterError` ``"WHAT: SIZE UNIT; the limit is LIMIT UNIT (HINT)"`` when ``size`` exceeds
    ``limit`` (or is not a finite number). A whole ``size`` is shown in full (a count), any other with ``g``."""
    if math.isfinite(size) and size <= limit:
        return
    shown = f"{size:.0f}" if math.isfinite(size) and float(size).is_integer() and size < 1e15 else f"{size:.3g}"
    extra = f" ({hint})" if hint else ""
    raise ParameterError(f"{what}: {shown} {unit}; the limit is {limit:g} {unit}{extra}", parameters=parameters)


def frf_points(max_frequency_hz: float) -> float:
    """Points of the ``analyze frf`` grid up to ``max_frequency_hz`` (0 when below its first point)."""
    if not max_frequency_hz >= FRF_START_HZ:
        return 0.0
    return math.floor((max_frequency_hz - FRF_START_HZ) / FRF_STEP_HZ + 1e-9) + 1.0


def posture_analyses(step_deg: float) -> float:
    """Linear analyses of the posture study with angle step ``step_deg``."""
    return sum(math.floor(span / step_deg) + 1.0 for span in _POSTURE_SPANS_DEG) + _POSTURE_EXTRA_POINTS


def stiffness_analyses(points: float) -> float:
    """Linear analyses of the stiffness study with ``points`` factors per stiffness."""
    return _STIFFNESSES * (points + _STIFFNESS_EXTRA_FACTORS + 2)


def veering_analyses(points: float) -> float:
    """Linear analyses of the veering study with ``points`` grid points per axis (the baseline added)."""
    return 3 * (points + 1) ** 2


def sweep_steps(low_hz: float, high_hz: float, step_hz: float) -> float:
    """Frequency steps (one direction) from ``low_hz`` to ``high_hz`` in steps of ``step_hz``."""
    return math.floor((high_hz - low_hz) / step_hz + 1e-9) + 1.0


def max_workers() -> int:
    """Most worker processes an analysis starts: one per core (the work is CPU-bound)."""
    import os

    return max(1, os.cpu_count() or 1)
