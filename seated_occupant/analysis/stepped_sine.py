"""Stepped-sine frequency responses of the nonlinear occupant (paper Section 4).

The seat floor moves as ``zb = A sin(phi(t))`` with the frequency held for ``dwell_s`` at each step and the
phase continuous across steps, up the frequency list and then down, the state carried from step to step
(so jumps between coexisting branches show). At each step the response amplitude is the fundamental
(least-squares sine/cosine fit at the excitation frequency) over the last ``measure_s`` of the dwell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.errors import ParameterError
from seated_occupant.occupant.stepper import DisplacementStepper

if TYPE_CHECKING:
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["SteppedSineResult", "sine_amplitude", "stepped_sine"]

#: Outputs measured at each step (response columns).
MEASURED = ("hip_vertical", "head_angle", "head_vertical")


@dataclass(frozen=True)
class SteppedSineResult:
    """Amplitudes per step: ``frequencies_hz`` (n,), ``direction`` (n,) +1 up / -1 down, and for each
    name in :data:`MEASURED` an array (n,) of fundamental amplitudes (m or rad), over ``amplitude_m``.
    ``contact_loss`` (n, 2) is the fraction of each step's measurement window during which seat-pan
    element 1 (rear) and 2 (front) are out of contact (0: the cushion always touches)."""

    amplitude_m: float
    frequencies_hz: np.ndarray
    direction: np.ndarray
    amplitudes: dict[str, np.ndarray]
    contact_loss: np.ndarray | None = None

    def peak_frequency(self, name: str = "hip_vertical", *, direction: int = 1) -> float:
        """Frequency (Hz) of the largest amplitude of ``name`` on the up (+1) or down (-1) sweep."""
        sel = self.direction == direction
        values = self.amplitudes[name][sel]
        return float(self.frequencies_hz[sel][int(np.argmax(values))])

    def refined_peak(self, name: str = "hip_vertical", *, direction: int = 1) -> tuple[float, float]:
        """(frequency Hz, amplitude) of the peak from a parabola through the largest step and its neighbours.

        On a uniform frequency grid the vertex of the parabola through three points is within a fraction
        of a step of the true peak of a smooth resonance; at the ends of the sweep the step itself is returned.
        """
        sel = self.direction == direction
        f = self.frequencies_hz[sel]
        values = self.amplitudes[name][sel]
        order = np.argsort(f)
        f, values = f[order], values[order]
        i = int(np.argmax(values))
        if i == 0 or i == f.size - 1:
            return float(f[i]), float(values[i])
        y0, y1, y2 = values[i - 1], values[i], values[i + 1]
        h0, h2 = f[i] - f[i - 1], f[i + 1] - f[i]
        # Vertex of the parabola through (f[i-1], y0), (f[i], y1), (f[i+1], y2) (any spacing).
        denominator = h0 * h2 * (h0 + h2)
        a = (h0 * (y2 - y1) + h2 * (y0 - y1)) / denominator
        b = (h0 * h0 * (y2 - y1) - h2 * h2 * (y0 - y1)) / denominator
        if a >= 0:
            return float(f[i]), float(y1)
        shift = -b / (2 * a)
        return float(f[i] + shift), float(y1 + b * shift / 2)


def sine_amplitude(stamps: np.ndarray, values: np.ndarray, frequency_hz: float) -> float:
    """Amplitude of the component of ``values`` (n,) at ``frequency_hz`` (least squares with an offset)."""
    w = 2 * math.pi * frequency_hz
    basis = np.column_stack([np.sin(w * stamps), np.cos(w * stamps), np.ones_like(stamps)])
    coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return float(math.hypot(coef[0], coef[1]))


def stepped_sine(model: OccupantModel, amplitude_m: float, frequencies_hz: np.ndarray, *, dwell_s: float = 6.0,
                 measure_s: float = 2.0, ramp_s: float = 2.0, sample_rate_hz: float = 1000.0,
                 both_directions: bool = True) -> SteppedSineResult:
    """Run one stepped sine at base displacement amplitude ``amplitude_m`` (m) over ``frequencies_hz`` (Hz).

    The record is integrated one step at a time (:class:`DisplacementStepper`), so memory does not grow
    with the dwell or the number of steps.
    """
    freqs = np.asarray(frequencies_hz, dtype=float)
    if freqs.size == 0 or np.any(freqs <= 0) or not 0 < measure_s <= dwell_s or amplitude_m <= 0:
        msg = (f"stepped sine: frequencies {freqs.tolist()!r} Hz, amplitude {amplitude_m!r} m, measure {measure_s!r} s "
               f"of dwell {dwell_s!r} s; need positive frequencies and amplitude and 0 < measure <= dwell")
        raise ParameterError(msg)
    sweep = np.concatenate([freqs, freqs[::-1]]) if both_directions else freqs
    direction = np.concatenate([np.ones(freqs.size), -np.ones(freqs.size)]) if both_directions else np.ones(freqs.size)
    dt = 1.0 / sample_rate_hz
    per_step = int(round(dwell_s * sample_rate_hz))
    n_ramp = int(round(ramp_s * sample_rate_hz))
    n_measure = int(round(measure_s * sample_rate_hz))
    stepper = DisplacementStepper(model)
    stepper.push_many(np.zeros(1), np.zeros(1), np.zeros(1))  # at rest at t = 0
    # Ramp-in at the first frequency, then one dwell per step; the phase is continuous.
    k = np.arange(n_ramp)
    omega = 2 * math.pi * sweep[0]
    phase = omega * dt * (k + 1)
    envelope = 0.5 * (1 - np.cos(math.pi * k / n_ramp))
    d_envelope = 0.5 * math.pi / ramp_s * np.sin(math.pi * k / n_ramp)
    if n_ramp:
        stepper.push_many(dt * (k + 1), amplitude_m * envelope * np.sin(phase),
                          amplitude_m * (envelope * omega * np.cos(phase) + d_envelope * np.sin(phase)))
    done, last_phase = n_ramp, float(phase[-1]) if n_ramp else 0.0
    amplitudes = {name: np.empty(sweep.size) for name in MEASURED}
    contact_loss = np.empty((sweep.size, 2))
    steps = np.arange(1, per_step + 1)
    for i, f in enumerate(sweep):
        omega = 2 * math.pi * f
        phase = last_phase + omega * dt * steps
        stamps = dt * (done + steps)
        response = stepper.push_many(stamps, amplitude_m * np.sin(phase), amplitude_m * omega * np.cos(phase))
        done, last_phase = done + per_step, float(phase[-1])
        window = slice(per_step - n_measure, per_step)
        t = response.stamps[window]
        for name in MEASURED:
            amplitudes[name][i] = sine_amplitude(t, response[name][window], f)
        contact_loss[i] = np.mean(~response.seat_contact[window], axis=0)
    return SteppedSineResult(amplitude_m=amplitude_m, frequencies_hz=sweep, direction=direction, amplitudes=amplitudes,
                             contact_loss=contact_loss)
