"""The mean seat-to-head transmissibility of ISO 5982:2001, a built-in target and reference curve.

ISO 5982:2001 (second edition, corrected 2002; withdrawn in 2019, whose edition gives apparent mass only)
gave idealised values of the seated body's response to vertical vibration: seated adults of 49-93 kg,
upright, no backrest, feet supported, 0.5-20 Hz, 1-5 m/s^2 r.m.s. Its mean seat-to-head
transmissibility (modulus and phase) in closed form, with ``s = j f`` and f in Hz (not rad/s):

    H(s) = 275 (s^2 + 13.16 s + 149.65)(s^2 + 4.24 s + 38.0)(s^2 + 3.62 s + 9.83)
           / ((s^2 + 28.21 s + 324)(s^2 + 10.69 s + 121)(s^2 + 3.67 s + 30.25)(s^2 + 3.78 s + 12.96))

|H| = 1.000 at 0 Hz, 1.472 at 4 Hz, 1.465 at 5 Hz, peak 1.50 at 4.48 Hz. docs/model.md section 7 says
where the coefficients come from and what could be checked. :func:`band_errors` is how a model's STH is
compared with it, band by band (:data:`REPORT_BANDS_HZ`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.io.targets import TargetCurve

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["BUILTIN_TARGETS", "ISO5982_BAND_HZ", "ISO5982_CONDITIONS", "ISO5982_LABEL", "REPORT_BANDS_HZ",
           "band_errors", "builtin_target", "iso5982_sth", "reference_document"]

#: Gain, numerator (a, b) and denominator (c, d) pairs of the quadratic factors s^2 + a s + b (s = j f, Hz).
_GAIN = 275.0
_NUMERATOR = ((13.16, 149.65), (4.24, 38.0), (3.62, 9.83))
_DENOMINATOR = ((28.21, 324.0), (10.69, 121.0), (3.67, 30.25), (3.78, 12.96))
#: Frequencies over which the standard defines its values, Hz.
ISO5982_BAND_HZ = (0.5, 20.0)
#: The condition the values stand for.
ISO5982_CONDITIONS = ("seated adults of 49-93 kg, upright, no backrest, feet supported, vertical vibration of "
                      "1-5 m/s^2 r.m.s., 0.5-20 Hz")
#: Bands a fit to the curve is reported in, Hz: where the model follows it, and the two above.
REPORT_BANDS_HZ = ((0.5, 6.3), (6.3, 10.0), (10.0, 20.0))
#: How figures and summaries name the curve.
ISO5982_LABEL = "ISO 5982:2001 mean STH (upright, no backrest)"
#: Names ``analyze identify --target`` and ``--reference`` accept instead of a file.
BUILTIN_TARGETS = ("iso5982",)
#: Spacing of the built-in target's points, Hz.
_STEP_HZ = 0.1


def iso5982_sth(frequencies_hz: np.ndarray | Sequence[float]) -> np.ndarray:
    """The ISO 5982:2001 mean STH (n,) complex at ``frequencies_hz`` (n,) Hz (any frequency; the standard
    defines it over :data:`ISO5982_BAND_HZ`)."""
    s = 1j * np.asarray(frequencies_hz, dtype=float)
    value = np.full(s.shape, _GAIN, dtype=complex)
    for a, b in _NUMERATOR:
        value *= s * s + a * s + b
    for c, d in _DENOMINATOR:
        value /= s * s + c * s + d
    return value


def builtin_target(name: str) -> TargetCurve:
    """The built-in target ``name`` (:data:`BUILTIN_TARGETS`): modulus and phase every 0.1 Hz over 0.5-20 Hz.

    Raises:
        KeyError: ``name`` is not built in.
    """
    if name not in BUILTIN_TARGETS:
        raise KeyError(name)
    low, high = ISO5982_BAND_HZ
    f = np.round(np.arange(low, high + _STEP_HZ / 2, _STEP_HZ), 6)
    h = iso5982_sth(f)
    return TargetCurve(frequencies_hz=f, magnitude=np.abs(h), phase_rad=np.angle(h),
                       source="ISO 5982:2001 mean seat-to-head transmissibility (built in)")


# Any: JSON/YAML-ready values of mixed types
def band_errors(curve: TargetCurve, model_curve: np.ndarray,
                bands_hz: Sequence[tuple[float, float]] = REPORT_BANDS_HZ) -> dict[str, dict[str, Any]]:
    """How far ``model_curve`` (complex, on the curve's points) is from ``curve``, per band (both ends in).

    For each band ``"LOW-HIGH Hz"``: the largest, r.m.s. and mean relative magnitude error (model / target
    - 1, unit-free; negative: the model is lower), where the largest is, and, when the curve has a phase,
    the largest phase difference in deg. A band without curve points is left out.
    """
    f = curve.frequencies_hz
    model = np.asarray(model_curve)
    relative = np.abs(model) / np.where(curve.magnitude > 0, curve.magnitude, np.nan) - 1
    out: dict[str, dict[str, Any]] = {}
    for low, high in bands_hz:
        sel = (f >= low - 1e-9) & (f <= high + 1e-9) & np.isfinite(relative)
        if not np.any(sel):
            continue
        errors = relative[sel]
        worst = int(np.argmax(np.abs(errors)))
        entry: dict[str, Any] = {
            "band_hz": [low, high], "points": int(sel.sum()),
            "largest_relative_error": float(errors[worst]), "at_hz": float(f[sel][worst]),
            "rms_relative_error": float(np.sqrt(np.mean(errors ** 2))), "mean_relative_error": float(errors.mean()),
        }
        if curve.phase_rad is not None and np.iscomplexobj(model):
            difference = np.angle(model[sel] * np.exp(-1j * curve.phase_rad[sel]))
            entry["largest_phase_error_deg"] = float(np.degrees(difference[int(np.argmax(np.abs(difference)))]))
        out[f"{low:g}-{high:g} Hz"] = entry
    return out


# Any: JSON/YAML-ready values of mixed types
def reference_document(name: str, frequencies_hz: np.ndarray, curves: dict[str, np.ndarray]) -> dict[str, Any]:
    """JSON-ready reference curve ``name`` over the points of ``frequencies_hz`` inside the standard's band,
    and how far each of ``curves`` (label: complex STH on ``frequencies_hz``) is from it per report band."""
    target = builtin_target(name)
    f = np.asarray(frequencies_hz, dtype=float)
    inside = (f >= ISO5982_BAND_HZ[0] - 1e-9) & (f <= ISO5982_BAND_HZ[1] + 1e-9)
    h = iso5982_sth(f[inside])
    on_grid = TargetCurve(frequencies_hz=f[inside], magnitude=np.abs(h), phase_rad=np.angle(h), source=target.source)
    return {"name": name, "label": ISO5982_LABEL, "source": target.source, "conditions": ISO5982_CONDITIONS,
            "frequencies_hz": f[inside].tolist(), "gain": np.abs(h).tolist(),
            "phase_deg": np.degrees(np.angle(h)).tolist(),
            "errors_per_band": {label: band_errors(on_grid, np.asarray(c)[inside]) for label, c in curves.items()}}
