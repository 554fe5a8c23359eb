"""One weighted channel's ISO 2631-1 metrics as a record (:class:`AxisMetrics`), and what a channel is.

The definitions are in :mod:`seated_occupant.comfort.metrics`, which imports these names from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.comfort.weighting import Weighting
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.comfort import streaming

__all__ = ["CREST_FACTOR_LIMIT", "MTVV_RATIO_LIMIT", "VDV_RATIO_LIMIT", "AxisMetrics", "ChannelSpec",
           "RunningRmsMethod", "finite_or_none"]

MTVV_RATIO_LIMIT = 1.5  # ISO 2631-1 6.3.3, Eq. 7
VDV_RATIO_LIMIT = 1.75  # ISO 2631-1 6.3.3, Eq. 8
CREST_FACTOR_LIMIT = 9.0  # ISO 2631-1 6.2.1: basic method normally sufficient up to 9
# A weighted r.m.s. below this fraction of the unweighted r.m.s. (gravity included) is filter round-off of a constant
# (gravity-only) record: its crest factor and ratios are reported as NaN instead of noise ratios.
_NEGLIGIBLE = 1e-9


class RunningRmsMethod(Enum):
    """Running r.m.s. of ISO 2631-1 6.3.1: linear integration (Eq. 2) or exponential (Eq. 3)."""

    LINEAR = "linear"
    EXPONENTIAL = "exponential"


class ChannelSpec(NamedTuple):
    """One stream channel: a name, the input column it reads and its weighting (None: unweighted)."""

    name: str
    input_column: int
    weighting: Weighting | None


@dataclass(frozen=True)
class AxisMetrics:
    """Metrics of one weighted channel. Accelerations in m/s^2, VDV m/s^1.75, MSDV m/s^1.5."""

    name: str
    weighting: Weighting | None
    sample_rate_hz: float
    n_samples: int
    tau_s: float
    running_method: RunningRmsMethod
    rms: float
    mtvv_linear: float
    mtvv_exponential: float
    vdv: float
    peak: float
    unweighted_mean: float
    unweighted_rms: float  # about zero
    unweighted_rms_about_mean: float
    unweighted_peak: float  # max |x|
    unweighted_peak_about_mean: float  # max |x - mean|

    @property
    def duration_s(self) -> float:
        """T = n_samples / sample rate (s)."""
        return self.n_samples / self.sample_rate_hz

    @property
    def mtvv(self) -> float:
        """Maximum transient vibration value of the chosen running r.m.s. (m/s^2)."""
        return self.mtvv_exponential if self.running_method is RunningRmsMethod.EXPONENTIAL else self.mtvv_linear

    @property
    def _defined(self) -> bool:
        return self.rms > _NEGLIGIBLE * self.unweighted_rms

    @property
    def crest_factor(self) -> float:
        """peak / rms (NaN for a signal with no weighted content)."""
        return self.peak / self.rms if self._defined else math.nan

    @property
    def mtvv_ratio(self) -> float:
        """MTVV / a_w (ISO Eq. 7; NaN for no weighted content)."""
        return self.mtvv / self.rms if self._defined else math.nan

    @property
    def vdv_ratio(self) -> float:
        """VDV / (a_w T^(1/4)) (ISO Eq. 8; NaN for no weighted content)."""
        return self.vdv / (self.rms * self.duration_s**0.25) if self._defined else math.nan

    @property
    def additional_methods_reasons(self) -> tuple[str, ...]:
        """Which ISO 2631-1 6.3 criteria call for MTVV/VDV besides the basic r.m.s. (empty: none)."""
        reasons = []
        if self.mtvv_ratio > MTVV_RATIO_LIMIT:
            reasons.append(f"MTVV/a_w = {self.mtvv_ratio:.3g} > {MTVV_RATIO_LIMIT}")
        if self.vdv_ratio > VDV_RATIO_LIMIT:
            reasons.append(f"VDV/(a_w T^1/4) = {self.vdv_ratio:.3g} > {VDV_RATIO_LIMIT}")
        if self.crest_factor > CREST_FACTOR_LIMIT:
            reasons.append(f"crest factor = {self.crest_factor:.3g} > {CREST_FACTOR_LIMIT:g}")
        return tuple(reasons)

    @property
    def additional_methods_apply(self) -> bool:
        """Whether any ISO 2631-1 6.3 criterion calls for the additional methods."""
        return bool(self.additional_methods_reasons)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """The metrics as ``{name: {"value": v, "unit": u}}`` (JSON-ready; a non-finite value is None)."""
        quantities = (
            ("rms", self.rms, "m/s^2"), ("mtvv", self.mtvv, "m/s^2"), ("vdv", self.vdv, "m/s^1.75"),
            ("peak", self.peak, "m/s^2"), ("crest_factor", self.crest_factor, "1"),
            ("mtvv_ratio", self.mtvv_ratio, "1"), ("vdv_ratio", self.vdv_ratio, "1"),
            ("unweighted_mean", self.unweighted_mean, "m/s^2"), ("unweighted_rms", self.unweighted_rms, "m/s^2"),
            ("unweighted_rms_about_mean", self.unweighted_rms_about_mean, "m/s^2"),
            ("unweighted_peak", self.unweighted_peak, "m/s^2"),
        )
        return {name: {"value": finite_or_none(value), "unit": unit} for name, value, unit in quantities}

    @property
    def msdv(self) -> float:
        """Motion sickness dose value (sum a_w^2 dt)^(1/2) (m/s^1.5); defined for Wf only."""
        if self.weighting is not Weighting.WF:
            label = self.weighting.label if self.weighting else "no weighting"
            raise ParameterError(f"{self.name}: MSDV is defined with Wf; this channel has {label}")
        return self.rms * math.sqrt(self.duration_s)

    @classmethod
    def over_segments(cls, parts: Sequence[AxisMetrics]) -> AxisMetrics:
        """The metrics of one channel over several measured segments (e.g. between restarts), as one record.

        r.m.s. values from the summed squares, VDV from the summed fourth powers, means weighted by samples,
        MTVV and peaks as maxima; ``unweighted_peak_about_mean`` is bounded from the segments' own means (the
        samples are gone), so it may exceed the exact value. One part is returned as it is.
        """
        if not parts:
            raise InputSignalError("metrics over segments: need at least one segment")
        first = parts[0]
        if len(parts) == 1:
            return first
        n = sum(p.n_samples for p in parts)
        mean = sum(p.unweighted_mean * p.n_samples for p in parts) / n
        mean_square = sum(p.unweighted_rms ** 2 * p.n_samples for p in parts) / n
        return cls(
            name=first.name, weighting=first.weighting, sample_rate_hz=first.sample_rate_hz, n_samples=n,
            tau_s=first.tau_s, running_method=first.running_method,
            rms=math.sqrt(sum(p.rms ** 2 * p.n_samples for p in parts) / n),
            mtvv_linear=max(p.mtvv_linear for p in parts), mtvv_exponential=max(p.mtvv_exponential for p in parts),
            vdv=sum(p.vdv ** 4 for p in parts) ** 0.25, peak=max(p.peak for p in parts), unweighted_mean=mean,
            unweighted_rms=math.sqrt(mean_square),
            unweighted_rms_about_mean=math.sqrt(max(mean_square - mean ** 2, 0.0)),
            unweighted_peak=max(p.unweighted_peak for p in parts),
            unweighted_peak_about_mean=max(p.unweighted_peak_about_mean + abs(p.unweighted_mean - mean) for p in parts),
        )

    @classmethod
    def from_totals(cls, totals: streaming.ChannelTotals, *, name: str, weighting: Weighting | None,
                    sample_rate_hz: float, tau_s: float, running_method: RunningRmsMethod) -> AxisMetrics:
        """Metrics from a channel's accumulated sums; raises InputSignalError on a too-short record."""
        n, fed, settle = totals.n_samples, totals.samples_fed, totals.settle_samples
        if n < totals.window_samples:
            need = f"the running r.m.s. and MTVV need at least tau = {tau_s:g} s ({totals.window_samples} samples)"
            if settle and fed <= settle:
                raise InputSignalError(
                    f"{name}: the settle time {settle / sample_rate_hz:g} s ({settle} samples) is not shorter than "
                    f"the record of {fed / sample_rate_hz:g} s ({fed} samples); nothing is left to measure")
            if settle:
                raise InputSignalError(
                    f"{name}: the settle time {settle / sample_rate_hz:g} s leaves {n / sample_rate_hz:g} s ({n} "
                    f"samples) of the {fed / sample_rate_hz:g} s record; {need}")
            raise InputSignalError(f"{name}: record of {n} samples ({n / sample_rate_hz:.4g} s) is too short; {need}")
        dt = 1.0 / sample_rate_hz
        mean_deviation = totals.raw_sum_deviation / n
        mean = totals.raw_reference + mean_deviation
        variance = max(totals.raw_sum_sq_deviation / n - mean_deviation * mean_deviation, 0.0)
        mean_square = max(variance + mean * mean, 0.0)
        return cls(
            name=name, weighting=weighting, sample_rate_hz=sample_rate_hz, n_samples=n, tau_s=tau_s,
            running_method=running_method, rms=math.sqrt(totals.sum_sq / n), mtvv_linear=totals.mtvv_linear,
            mtvv_exponential=totals.mtvv_exponential, vdv=(totals.sum_4th * dt) ** 0.25, peak=totals.peak,
            unweighted_mean=mean, unweighted_rms=math.sqrt(mean_square),
            unweighted_rms_about_mean=math.sqrt(variance),
            unweighted_peak=max(abs(totals.raw_min), abs(totals.raw_max)),
            unweighted_peak_about_mean=max(totals.raw_max - mean, mean - totals.raw_min),
        )


def finite_or_none(value: float) -> float | None:
    """``value`` as a float, or None where it is not finite (JSON has no NaN and no infinity)."""
    return float(value) if math.isfinite(value) else None
