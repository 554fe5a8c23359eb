"""Field SEAT: seat effective amplitude transmissibility from floor and seat-surface acceleration (no ROS).

ISO 10326-1:2016 10.2.2, Formula (2), per axis::

    SEAT = a_w,S / a_w,P

the frequency-weighted r.m.s. acceleration at the seat surface over the same at the platform (here the
seat floor), dimensionless; below 1 the seat attenuates. Weightings are the seat surface's of ISO 2631-1
(:data:`~seated_occupant.comfort.locations.COMFORT_TABLE`): Wk on z, Wd on x and y. Beside it, for
shocks, the VDV ratio ``VDV_S / VDV_P`` (the same on Gaussian random input, larger when the seat
amplifies shocks; not part of ISO 10326-1).

**A field SEAT** (:data:`FIELD_SEAT_LABEL`): measured on the road, with this occupant, under this road's
spectrum. A laboratory SEAT drives the platform with the spectrum the application standard prescribes
(for example ISO 7096 for earth-moving machinery) and averages three runs whose values lie within 5 % of
their mean (10.2.1); the two are not comparable. SEAT = 1 does not mean a rigid seat: attenuation over
part of the band can cancel amplification over the rest.

**No division by almost nothing**: an axis whose floor a_w is below ``min_floor_rms_mps2`` (default
:data:`DEFAULT_MIN_FLOOR_RMS_MPS2` = 0.05 m/s^2) gives no SEAT (None, with the reason). Sensor noise biases
SEAT as ``sqrt((SEAT^2 a_P^2 + n_S^2) / (a_P^2 + n_P^2))`` for weighted noise levels n; a floor a_w at least
10 x the weighted noise keeps that bias under 0.5 %. A 100 ug/sqrt(Hz) MEMS accelerometer reads about
0.0045 m/s^2 Wk-weighted (noise density x sqrt(integral |Wk|^2 df) = 4.57 sqrt(Hz) to 500 Hz; Wd 1.86), so
0.05 m/s^2 is ten times that noise, and about three times the perception threshold (0.015 m/s^2 peak,
ISO 2631-1 C.3): below it there is no ride worth rating.

:class:`SeatFactorStream` is the streaming form a pipeline stage wraps: push blocks of floor and seat
acceleration on one uniform grid, ask :meth:`~SeatFactorStream.current` for a :class:`SeatFactorSnapshot`
(cumulative since the start or the last reset, and over the sliding window). The weighting and the
cumulative r.m.s. and VDV are :class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`'s; the window
is a ring of per-step sums of the weighted squares and fourth powers (each step summed once, when it
completes), so every value is independent of how the samples were cut into blocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant import _checks
from seated_occupant.comfort.axes import Axis
from seated_occupant.comfort.locations import MeasurementLocation, axis_factor
from seated_occupant.comfort.metrics import ChannelSpec, WeightedMetricsStream, finite_or_none
from seated_occupant.comfort.weighting import DEFAULT_START_WINDOW_S, Weighting
from seated_occupant.errors import InputSignalError, ParameterError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_MIN_FLOOR_RMS_MPS2",
    "DEFAULT_STEP_S",
    "DEFAULT_WINDOW_S",
    "FIELD_SEAT_LABEL",
    "SeatAxisFactor",
    "SeatFactorSnapshot",
    "SeatFactorStream",
    "record_seat_factor",
]

DEFAULT_MIN_FLOOR_RMS_MPS2 = 0.05
"""Floor a_w (m/s^2) below which an axis gives no SEAT: 10 x a MEMS sensor's weighted noise (module docstring)."""
DEFAULT_WINDOW_S = 60.0
DEFAULT_STEP_S = 1.0
FIELD_SEAT_LABEL = ("field SEAT (ISO 10326-1:2016 Formula 2 on the road: seat surface over seat floor a_w; not a "
                    "laboratory SEAT, which needs the application standard's input spectrum and three runs within 5 %)")


@dataclass(frozen=True)
class SeatAxisFactor:
    """SEAT of one axis over one span: both weighted r.m.s. (m/s^2) and VDV (m/s^1.75) and the ratios."""

    axis: Axis
    weighting: Weighting
    floor_rms: float
    seat_rms: float
    floor_vdv: float
    seat_vdv: float
    duration_s: float
    min_floor_rms: float

    @property
    def available(self) -> bool:
        """Whether the floor a_w reaches ``min_floor_rms`` (else no ratio is given)."""
        return self.floor_rms >= self.min_floor_rms and self.floor_rms > 0.0

    @property
    def seat(self) -> float | None:
        """SEAT = a_w,S / a_w,P, or None below the floor threshold."""
        return self.seat_rms / self.floor_rms if self.available else None

    @property
    def vdv_ratio(self) -> float | None:
        """VDV_S / VDV_P, or None below the floor threshold."""
        return self.seat_vdv / self.floor_vdv if self.available and self.floor_vdv > 0.0 else None

    @property
    def reason(self) -> str | None:
        """Why there is no SEAT (None when there is one)."""
        if self.available:
            return None
        return (f"floor a_w on {self.axis.value} is {self.floor_rms:.3g} m/s^2, below min_floor_rms "
                f"{self.min_floor_rms:g} m/s^2: no SEAT")

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: the ratios (None where not given), both a_w and VDV with units, the reason."""
        out: dict[str, Any] = {
            "weighting": self.weighting.label, "seat_factor": self.seat, "vdv_ratio": self.vdv_ratio,
            "floor_rms": {"value": finite_or_none(self.floor_rms), "unit": "m/s^2"},
            "seat_rms": {"value": finite_or_none(self.seat_rms), "unit": "m/s^2"},
            "floor_vdv": {"value": finite_or_none(self.floor_vdv), "unit": "m/s^1.75"},
            "seat_vdv": {"value": finite_or_none(self.seat_vdv), "unit": "m/s^1.75"},
            "duration_s": self.duration_s}
        if self.reason is not None:
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class SeatFactorSnapshot:
    """SEAT per axis, cumulative and over the sliding window, at one moment of a stream.

    ``cumulative``: since the start (or the last reset), None before ``tau`` (1 s) has been measured;
    ``window``: over stream times [``window_start_s``, ``window_stop_s``), None before the first step.
    """

    cumulative: tuple[SeatAxisFactor, ...] | None
    window: tuple[SeatAxisFactor, ...] | None
    window_start_s: float
    window_stop_s: float
    samples_received: int
    label: str = FIELD_SEAT_LABEL

    def seat(self, axis: Axis = Axis.Z, *, windowed: bool = False) -> float | None:
        """The cumulative (or windowed) SEAT of ``axis``, None where not given."""
        values = self.window if windowed else self.cumulative
        return next((v.seat for v in values or () if v.axis is axis), None)

    def as_dict(self) -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
        """JSON-ready: label, cumulative and window per axis (:meth:`SeatAxisFactor.as_dict`), window span."""
        # Any: JSON/YAML-ready values of mixed types
        def axes(values: tuple[SeatAxisFactor, ...] | None) -> dict[str, Any] | None:
            return None if values is None else {v.axis.value: v.as_dict() for v in values}
        return {"label": self.label, "cumulative": axes(self.cumulative), "window": axes(self.window),
                "window_s": [self.window_start_s, self.window_stop_s], "samples": self.samples_received}


class SeatFactorStream:
    """Streaming field SEAT of the ``axes`` of a floor and a seat-surface sensor on one uniform grid.

    Args:
        sample_rate_hz: the common grid rate in Hz.
        axes: the axes measured by both sensors, in the column order of the pushed blocks (default z).
        window_s: sliding window length in s; it moves by ``step_s`` and is ``round(window_s / step_s)``
            whole steps long (while fewer have completed it holds all of them).
        step_s: how far the window moves at a time, s (``round(step_s fs)`` samples, at least one).
        min_floor_rms_mps2: floor a_w below which an axis gives no SEAT (module docstring).
        start_time_s: stream time of sample 0, for the window span.
        start_window_s: as :class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`.

    Memory: the metrics stream's (1 s running window per channel) and ``window/step`` x 4 x axes sums.
    """

    def __init__(self, sample_rate_hz: float, *, axes: Sequence[Axis] = (Axis.Z,), window_s: float = DEFAULT_WINDOW_S,
                 step_s: float = DEFAULT_STEP_S, min_floor_rms_mps2: float = DEFAULT_MIN_FLOOR_RMS_MPS2,
                 start_time_s: float = 0.0, start_window_s: float = DEFAULT_START_WINDOW_S) -> None:
        self.axes = tuple(axes)
        if not self.axes or len(set(self.axes)) != len(self.axes) or not all(isinstance(a, Axis) for a in self.axes):
            raise ParameterError(f"SEAT axes: {_checks.describe(axes)}, expected distinct translational axes (x, y, z)")
        self.sample_rate_hz = _checks.sample_rate(sample_rate_hz, what="SEAT sample rate")
        step = _checks.positive("SEAT step_s", step_s, unit="s")
        window = _checks.positive("SEAT window_s", window_s, unit="s")
        if window < step:
            raise ParameterError(f"SEAT window_s: {window:g} s is shorter than step_s {step:g} s")
        self.min_floor_rms = _checks.within("SEAT min_floor_rms", min_floor_rms_mps2, low=0.0, unit="m/s^2")
        self.step_samples = max(1, round(step * self.sample_rate_hz))
        self.window_steps = max(1, round(window / step))
        self._start_window_s = start_window_s
        self.weightings = tuple(axis_factor(MeasurementLocation.SEAT_SURFACE, a).weighting for a in self.axes)
        k = len(self.axes)
        self._channels = [ChannelSpec(f"{where} {a.value}", i + offset, w)
                          for where, offset in (("floor", 0), ("seat", k))
                          for i, (a, w) in enumerate(zip(self.axes, self.weightings, strict=True))]
        self.reset(start_time_s=start_time_s)

    def reset(self, *, start_time_s: float = 0.0) -> None:
        """Start again (after a gap): nothing measured, sample 0 at ``start_time_s``."""
        self._start_time_s = _checks.number("SEAT start_time_s", start_time_s, unit="s")
        self._metrics = WeightedMetricsStream(self.sample_rate_hz, self._channels,
                                              start_window_s=self._start_window_s)
        width = 2 * len(self.axes)
        self._pending = np.empty((self.step_samples, width))
        self._fill = 0
        self._squares = np.zeros((self.window_steps, width))
        self._fourths = np.zeros((self.window_steps, width))
        self._steps_done = 0
        self._received = 0

    @property
    def samples_received(self) -> int:
        """Samples pushed since the start or the last reset."""
        return self._received

    def _block(self, what: str, values: ArrayLike) -> NDArray[np.float64]:
        x = _checks.as_float_array(f"SEAT {what} block", values)
        if x.ndim == 1 and len(self.axes) == 1:
            x = x.reshape(-1, 1)
        if x.ndim != 2 or x.shape[1] != len(self.axes):
            raise InputSignalError(f"SEAT {what} block: shape {x.shape}, expected (n, {len(self.axes)}) for axes "
                                   f"{', '.join(a.value for a in self.axes)}")
        _checks.finite_samples(f"SEAT {what} block", x, offset=self._received, suffix="block rejected")
        return x

    def push(self, floor: ArrayLike, seat: ArrayLike) -> None:
        """Add a block of floor and seat-surface acceleration, (n, axes) each (or (n,) for one axis), m/s^2,
        on the grid. A block failing a check raises InputSignalError naming it and is not taken in."""
        floor_block, seat_block = self._block("floor", floor), self._block("seat", seat)
        if floor_block.shape != seat_block.shape:
            raise InputSignalError(f"SEAT blocks: floor {floor_block.shape} and seat {seat_block.shape} samples, "
                                   "expected one grid (equal shapes)")
        released = self._metrics.update(np.hstack((floor_block, seat_block)))
        self._received += floor_block.shape[0]
        assert released is not None
        self._add_weighted(released[0])

    def _add_weighted(self, weighted: NDArray[np.float64]) -> None:
        """Cut released weighted rows into steps; each completed step is summed once, in one way."""
        row = 0
        while row < weighted.shape[0]:
            take = min(self.step_samples - self._fill, weighted.shape[0] - row)
            self._pending[self._fill:self._fill + take] = weighted[row:row + take]
            self._fill += take
            row += take
            if self._fill == self.step_samples:
                slot = self._steps_done % self.window_steps
                squares = self._pending * self._pending
                self._squares[slot] = squares.sum(axis=0)
                self._fourths[slot] = (squares * squares).sum(axis=0)
                self._steps_done += 1
                self._fill = 0

    def _factors(self, rms: Sequence[float], vdv: Sequence[float], duration_s: float) -> tuple[SeatAxisFactor, ...]:
        k = len(self.axes)
        return tuple(SeatAxisFactor(axis, weighting, rms[i], rms[k + i], vdv[i], vdv[k + i], duration_s,
                                    self.min_floor_rms)
                     for i, (axis, weighting) in enumerate(zip(self.axes, self.weightings, strict=True)))

    def current(self) -> SeatFactorSnapshot:
        """The SEAT of every axis now: cumulative and over the window (see :class:`SeatFactorSnapshot`)."""
        values = self._metrics.channel_values()
        fs = self.sample_rate_hz
        cumulative = None if values is None else self._factors(values.rms, values.vdv, values.n_samples / fs)
        count = min(self._steps_done, self.window_steps)
        stop = self._steps_done * self.step_samples
        start = stop - count * self.step_samples
        window = None
        if count:
            n = count * self.step_samples
            squares, fourths = self._squares[:count].sum(axis=0), self._fourths[:count].sum(axis=0)
            window = self._factors([math.sqrt(s / n) for s in squares.tolist()],
                                   [(q / fs) ** 0.25 for q in fourths.tolist()], n / fs)
        return SeatFactorSnapshot(cumulative, window, self._start_time_s + start / fs, self._start_time_s + stop / fs,
                                  self._received)


def record_seat_factor(floor: ArrayLike, seat: ArrayLike, sample_rate_hz: float, *, axes: Sequence[Axis] = (Axis.Z,),
                       min_floor_rms_mps2: float = DEFAULT_MIN_FLOOR_RMS_MPS2,
                       window_s: float = DEFAULT_WINDOW_S) -> SeatFactorSnapshot:
    """Field SEAT of a whole record (floor and seat (n, axes) or (n,), m/s^2, uniform ``sample_rate_hz``):
    the cumulative values over the record, the window over its last ``window_s``. InputSignalError for a
    record shorter than 1 s (the metrics' tau)."""
    stream = SeatFactorStream(sample_rate_hz, axes=axes, window_s=window_s, min_floor_rms_mps2=min_floor_rms_mps2)
    stream.push(floor, seat)
    snapshot = stream.current()
    if snapshot.cumulative is None:
        n = stream.samples_received
        raise InputSignalError(f"SEAT record: {n} samples ({n / stream.sample_rate_hz:.4g} s) is too short; the "
                               "weighted r.m.s. needs at least tau = 1 s")
    return snapshot
