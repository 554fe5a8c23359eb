"""Measured transmissibilities between sensors, and a measured curve against a model curve per band.

The Welch estimators of :mod:`seated_occupant.comfort.transmissibility` take any input/output pair on one
uniform grid (their arguments are named seat and head after the STH, their first use):

==================  ==================  =====================  ==========================================
path                input               output                 what it is
==================  ==================  =====================  ==========================================
``floor_to_seat``   seat floor          seat surface           the cushion (seat) transmissibility
``floor_to_head``   seat floor          head (measured)        the measured STH, beside the model's
``seat_to_head``    seat surface        head (measured)        the body's own seat-surface-to-head curve
==================  ==================  =====================  ==========================================

``StreamingTransmissibility(rate, settings=..., window_s=...)`` gives each over the sliding window and
``RecordTransmissibility(rate, settings=...)`` over the whole record: push the path's input and output
blocks (``push(input, output)``); H1, H2 and coherence, with the excited and coherent bins of
``TransmissibilityEstimate.coherent_mask``, as for the STH. One estimator per path and axis.

With the model's seat-floor-driven prediction in synthetic data, the truth is: ``floor_to_head`` = the
model's STH; ``floor_to_seat`` = the cushion transfer; ``seat_to_head`` = STH / cushion (the model's own
seat-pan springs stand between floor and head, so this is not the occupant's seat-to-head transfer).

:func:`band_errors` compares a measured curve with a model (or reference) curve on the same bins, per
band (0.5-2, 2-8 and 8-20 Hz by default), over the measured curve's excited and coherent bins only.
"""

from __future__ import annotations

import math
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.locations import MeasurementLocation
from seated_occupant.comfort.metrics import finite_or_none
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike

    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate

__all__ = ["COMPARISON_BANDS_HZ", "BandError", "MeasuredPath", "band_errors"]

COMPARISON_BANDS_HZ: tuple[tuple[float, float], ...] = ((0.5, 2.0), (2.0, 8.0), (8.0, 20.0))
"""Bands of the measured-against-model comparison, Hz (both ends in): below, around and above the main
whole-body resonance (4-6 Hz)."""


class MeasuredPath(Enum):
    """A measured transmissibility: from one sensor (input) to another (output)."""

    FLOOR_TO_SEAT = "floor_to_seat"
    FLOOR_TO_HEAD = "floor_to_head"
    SEAT_TO_HEAD = "seat_to_head"

    @property
    def input_location(self) -> MeasurementLocation:
        """Where the input sensor is."""
        return MeasurementLocation.SEAT_FLOOR if self.value.startswith("floor") else MeasurementLocation.SEAT_SURFACE

    @property
    def output_location(self) -> MeasurementLocation:
        """Where the output sensor is (the head: a measured head, not the model's prediction)."""
        return MeasurementLocation.SEAT_SURFACE if self is MeasuredPath.FLOOR_TO_SEAT else \
            MeasurementLocation.OCCUPANT_HEAD


class BandError(NamedTuple):
    """How far a measured |H| is from a model's over one band's excited, coherent bins.

    Relative errors are measured / model - 1 (negative: the measurement is lower); phase errors are
    arg(measured / model) in degrees. With no qualifying bin, ``bins`` is 0 and every value NaN.
    """

    band_hz: tuple[float, float]
    bins: int
    rms_relative_error: float
    mean_relative_error: float
    largest_relative_error: float
    at_hz: float
    largest_phase_error_deg: float

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready (NaN as None)."""
        return {"band_hz": list(self.band_hz), "bins": self.bins,
                "rms_relative_error": finite_or_none(self.rms_relative_error),
                "mean_relative_error": finite_or_none(self.mean_relative_error),
                "largest_relative_error": finite_or_none(self.largest_relative_error),
                "at_hz": finite_or_none(self.at_hz),
                "largest_phase_error_deg": finite_or_none(self.largest_phase_error_deg)}


def _checked_bands(bands_hz: Sequence[tuple[float, float]]) -> tuple[tuple[float, float], ...]:
    checked = []
    for band in bands_hz:
        low, high = (float(v) for v in band)
        if not (math.isfinite(low) and math.isfinite(high) and 0.0 <= low < high):
            raise ParameterError(f"comparison band: {band!r} Hz, expected 0 <= low < high")
        checked.append((low, high))
    if not checked:
        raise ParameterError("comparison bands: need at least one band")
    return tuple(checked)


def band_errors(measured: TransmissibilityEstimate, model: ArrayLike, *,
                bands_hz: Sequence[tuple[float, float]] = COMPARISON_BANDS_HZ,
                coherence_threshold: float | None = None) -> tuple[BandError, ...]:
    """Error per band of the measured H1 against ``model`` (complex or real, (F,) on the estimate's bins).

    Only the estimate's excited, coherent bins count (``coherent_mask`` over the settings' band, so the
    excitation floor is judged against the whole band, not each sub-band); a band with none gives a row
    with 0 bins. A real ``model`` (a modulus) gives NaN phase errors. InputSignalError when ``model`` does not
    have one value per bin or is zero or non-finite on a counted bin.
    """
    bands = _checked_bands(bands_hz)
    f = measured.frequencies_hz
    reference = np.asarray(model)
    if reference.shape != f.shape:
        raise InputSignalError(f"model curve: shape {reference.shape}, expected {f.shape} (one value per bin of the "
                               "measured estimate)")
    usable = measured.coherent_mask(coherence_threshold=coherence_threshold)
    bad = usable & ~(np.isfinite(reference) & (np.abs(reference) > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputSignalError(f"model curve: {_checks.describe(reference[i].item())} at {f[i]:g} Hz, expected a "
                               "finite, non-zero value on every coherent bin")
    has_phase = np.iscomplexobj(reference)
    rows = []
    for low, high in bands:
        sel = usable & (f >= low - 1e-9) & (f <= high + 1e-9)
        if not sel.any():
            rows.append(BandError((low, high), 0, *(math.nan,) * 5))
            continue
        ratio = measured.h1[sel] / reference[sel]
        relative = np.abs(ratio) - 1.0
        worst = int(np.argmax(np.abs(relative)))
        phase = np.degrees(np.angle(ratio)) if has_phase else np.full(ratio.shape, math.nan)
        rows.append(BandError((low, high), int(sel.sum()), float(np.sqrt(np.mean(relative ** 2))),
                              float(relative.mean()), float(relative[worst]), float(f[sel][worst]),
                              float(phase[int(np.argmax(np.abs(phase)))]) if has_phase else math.nan))
    return tuple(rows)
