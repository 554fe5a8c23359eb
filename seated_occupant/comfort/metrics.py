"""ISO 2631-1 metrics of weighted acceleration, in a streaming and a batch form.

Definitions (ISO 2631-1:1997 clause 6, docs/model.md section 6), ``a_w`` the weighted acceleration (m/s^2),
``T`` the record duration (s), ``tau`` = 1 s:

* ``rms`` a_w = sqrt(mean(a_w^2)) (m/s^2);
* running r.m.s.: linear (Eq. 2, default) = r.m.s. over the last ``round(tau fs)`` samples, or
  exponential (Eq. 3) with time constant ``tau``; before the first full second the signal is taken as
  zero before the record, which can only lower those early values. MTVV = maximum of it (m/s^2);
* ``vdv`` = (sum a_w^4 dt)^(1/4) (m/s^1.75); ``msdv`` = (sum a_w^2 dt)^(1/2) with Wf (m/s^1.5);
* ``peak`` = max |a_w| (m/s^2); crest factor = peak / a_w;
* additional methods apply when MTVV/a_w > 1.5, VDV/(a_w T^(1/4)) > 1.75 (or crest factor > 9).

:class:`WeightedMetricsStream` is the streaming form (chunks of any length, constant memory apart from
the 1 s running r.m.s. window and the start window). The batch functions run the same buffer and
compiled kernel on the whole record, so the two agree to the last bit (test/comfort/test_metrics.py
also checks them against exact sums over 1 h).

Start-up: the weighting filters start in the steady state of the mean of the first ``start_window_s``
(default 1 s, the whole record if shorter), not of the first sample: one noisy first sample would act
as a step of its deviation from the record's level and show as a weighted start-up spike in MTVV, VDV
and the crest factor; a gravity offset cancels exactly either way. The cost is a start-up latency of
``start_window_s`` in the streaming outputs (see :class:`WeightedMetricsStream`).
Samples must be finite: a NaN or Inf raises InputSignalError naming its sample (a streaming chunk
containing one is rejected whole and leaves the state unchanged).
"""


from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort import streaming
from seated_occupant.comfort._metric_record import (
    CREST_FACTOR_LIMIT,
    MTVV_RATIO_LIMIT,
    VDV_RATIO_LIMIT,
    AxisMetrics,
    ChannelSpec,
    RunningRmsMethod,
    finite_or_none,
)
from seated_occupant.comfort._metric_stream import ChannelValues, WeightedMetricsStream
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, Weighting
from seated_occupant.errors import InputSignalError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CREST_FACTOR_LIMIT",
    "MTVV_RATIO_LIMIT",
    "VDV_RATIO_LIMIT",
    "AxisMetrics",
    "ChannelSpec",
    "ChannelValues",
    "RunningRmsMethod",
    "WeightedMetricsStream",
    "axis_metrics",
    "crest_factor",
    "finite_or_none",
    "motion_sickness_dose_value",
    "mtvv",
    "peak",
    "running_rms",
    "vibration_dose_value",
    "weighted_rms",
]


def _record(values: ArrayLike, what: str) -> NDArray[np.float64]:
    x = np.ascontiguousarray(_checks.as_float_array(what, values))
    if x.ndim != 1 or x.size == 0:
        raise InputSignalError(f"{what}: shape {x.shape}, expected a non-empty 1-D array")
    _checks.finite_samples(what, x)
    return x


def _run(values: ArrayLike, sample_rate_hz: float, what: str, *, weighting: Weighting | None = None,
         tau_s: float = 1.0, method: RunningRmsMethod = RunningRmsMethod.LINEAR, settle_s: float = 0.0,
         start_window_s: float = DEFAULT_START_WINDOW_S,
         outputs: bool = False) -> tuple[WeightedMetricsStream, NDArray[np.float64]]:
    x = _record(values, what)
    stream = WeightedMetricsStream(sample_rate_hz, [ChannelSpec(what, 0, weighting)], tau_s=tau_s,
                                   running_method=method, settle_s=settle_s, start_window_s=start_window_s)
    if not outputs:
        stream.update(x, outputs=False)
        stream.flush(outputs=False)
        return stream, np.empty(0)
    _, running = stream.update(x)  # type: ignore[misc]  # outputs=True: a pair, never None
    _, rest = stream.flush()  # type: ignore[misc]  # outputs=True: a pair, never None
    return stream, np.concatenate([running[:, 0], rest[:, 0]])


def axis_metrics(acceleration: ArrayLike, sample_rate_hz: float, *, weighting: Weighting | None, name: str = "z",
                 tau_s: float = 1.0, running_method: RunningRmsMethod = RunningRmsMethod.LINEAR,
                 settle_s: float = 0.0, start_window_s: float = DEFAULT_START_WINDOW_S) -> AxisMetrics:
    """Batch: weight a 1-D record (m/s^2) with ``weighting`` (None: as given) and compute all its metrics;
    options as :class:`WeightedMetricsStream`."""
    stream, _ = _run(acceleration, sample_rate_hz, name, weighting=weighting, tau_s=tau_s, method=running_method,
                     settle_s=settle_s, start_window_s=start_window_s)
    return stream.metrics()[name]


def _totals(weighted: ArrayLike, sample_rate_hz: float, what: str) -> streaming.ChannelTotals:
    stream, _ = _run(weighted, sample_rate_hz, what)
    return streaming.totals(stream._state)[0]  # noqa: SLF001 - this module's own stream


def weighted_rms(weighted: ArrayLike) -> float:
    """r.m.s. of an already weighted 1-D record (m/s^2)."""
    totals = _totals(weighted, 1.0, "weighted acceleration")
    return math.sqrt(totals.sum_sq / totals.n_samples)


def running_rms(weighted: ArrayLike, sample_rate_hz: float, *, tau_s: float = 1.0,
                method: RunningRmsMethod = RunningRmsMethod.LINEAR) -> NDArray[np.float64]:
    """Running r.m.s. (n,) of an already weighted record (m/s^2), linear (Eq. 2) or exponential (Eq. 3)."""
    return _run(weighted, sample_rate_hz, "weighted acceleration", tau_s=tau_s, method=method, outputs=True)[1]


def mtvv(weighted: ArrayLike, sample_rate_hz: float, *, tau_s: float = 1.0,
         method: RunningRmsMethod = RunningRmsMethod.LINEAR) -> float:
    """Maximum transient vibration value (m/s^2); the record must be at least ``tau_s`` long."""
    stream, _ = _run(weighted, sample_rate_hz, "weighted acceleration", tau_s=tau_s, method=method)
    return stream.metrics()["weighted acceleration"].mtvv


def vibration_dose_value(weighted: ArrayLike, sample_rate_hz: float) -> float:
    """VDV = (sum a_w^4 dt)^(1/4) of an already weighted record (m/s^1.75)."""
    return cast("float", (
        _totals(weighted, sample_rate_hz, "weighted acceleration").sum_4th / _checks.sample_rate(sample_rate_hz)
    ) ** 0.25)


def motion_sickness_dose_value(wf_weighted: ArrayLike, sample_rate_hz: float) -> float:
    """MSDV = (sum a_w^2 dt)^(1/2) of a Wf-weighted vertical record (m/s^1.5)."""
    return math.sqrt(
        _totals(wf_weighted, sample_rate_hz, "Wf-weighted acceleration").sum_sq / _checks.sample_rate(sample_rate_hz)
    )


def peak(weighted: ArrayLike) -> float:
    """max |a_w| (m/s^2)."""
    return _totals(weighted, 1.0, "weighted acceleration").peak


def crest_factor(weighted: ArrayLike) -> float:
    """peak / r.m.s. (dimensionless); InputSignalError for an all-zero record."""
    totals = _totals(weighted, 1.0, "weighted acceleration")
    if totals.sum_sq == 0.0:
        raise InputSignalError("weighted acceleration: all samples are zero; the crest factor is undefined")
    return totals.peak / math.sqrt(totals.sum_sq / totals.n_samples)
