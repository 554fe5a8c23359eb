"""What the model-check stage gives: the model's predicted head against a measured head (no ROS, no numpy).

:class:`ModelCheckSnapshot` holds, every ``metrics_period_s`` while a head sensor and the model are there,
the head a_w measured and predicted per axis (x, y, z; y 0: the model is planar, as the ``head`` location's
metrics) over the sliding window (``sth_window_s``) and cumulative, their ratio measured / predicted, the
measured STH (floor z to measured head z) beside the model's linear STH on the same bins
(:class:`ModelSthComparison`, with the error per band of
:func:`~seated_occupant.comfort.transfer_paths.band_errors`), and the verdict of the window ratio against
``model_check_ratio``. The stage is :mod:`seated_occupant.live.model_check_stage`; the messages are in
:mod:`seated_occupant.live.model_check_emission`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    import numpy as np

    from seated_occupant.comfort.transfer_paths import BandError
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate

__all__ = ["HeadRmsComparison", "ModelCheckSnapshot", "ModelSthComparison"]

Xyz = tuple[float, float, float]


class HeadRmsComparison(NamedTuple):
    """Head a_w (m/s^2, Wk on x and z: the ``head`` location's convention; y 0) measured and predicted over
    one span of ``duration_s``, and measured / predicted per axis (NaN on an axis whose predicted a_w is
    below ``min_predicted_rms``: no ratio of almost nothing; y always 0)."""

    measured: Xyz
    predicted: Xyz
    ratio: Xyz
    duration_s: float

    def axis_ratio(self, axis: str) -> float:
        """The ratio of ``x`` or ``z`` (NaN where not given)."""
        return self.ratio["xyz".index(axis)]


class ModelSthComparison(NamedTuple):
    """The measured STH (H1, floor z to measured head z) against the model's linear STH on the estimate's
    bins: ``model`` (F,) complex; ``used`` (F,) bool, the excited, coherent bins the band errors count."""

    estimate: TransmissibilityEstimate
    model: np.ndarray
    used: np.ndarray
    band_errors: tuple[BandError, ...]


class ModelCheckSnapshot(NamedTuple):
    """The model check every ``metrics_period_s`` (module docstring).

    ``window`` is None before the window has a whole block of head and prediction; ``sth_window`` /
    ``sth_record`` are None below ``min_averages`` Welch segments (``sth_record``: whole-record runs only).
    ``in_range``: every axis with a window ratio lies in [1 / ``ratio_limit``, ``ratio_limit``] (None: no
    window ratio yet); ``changed``: it differs from the previous snapshot's (a WARN when it leaves, an INFO
    when it returns).
    """

    stamp_ns: int
    window: HeadRmsComparison | None
    cumulative: HeadRmsComparison
    sth_window: ModelSthComparison | None
    sth_record: ModelSthComparison | None
    ratio_limit: float
    in_range: bool | None
    changed: bool

    @property
    def out_of_range(self) -> bool:
        """Whether the window ratio is outside the range (a diagnostics WARN while it is)."""
        return self.in_range is False

    @property
    def status_text(self) -> str:
        """One line for the diagnostics' ``model_check`` value (a WARN reason when out of range)."""
        if self.window is None or self.in_range is None:
            return "waiting for a window of measured and predicted head"
        ratios = ", ".join(f"{axis} {self.window.axis_ratio(axis):.3g}" for axis in "xz"
                           if math.isfinite(self.window.axis_ratio(axis)))
        where = "within" if self.in_range else "outside"
        return (f"measured / predicted head a_w over the last {self.window.duration_s:.3g} s: {ratios}, {where} "
                f"[{1 / self.ratio_limit:.3g}, {self.ratio_limit:.3g}] (model_check_ratio)")
