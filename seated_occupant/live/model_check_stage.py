"""The model-check stage: the model's predicted head against a measured head, on the merged blocks. No ROS.

Where a head sensor (``head_imu``) and the occupant model are both there, every merged block
(:class:`~seated_occupant.live.measured_block.MeasuredBlock`) brings the measured head on its own grid and
the model's predicted head on the floor's. The stage compares them two ways:

* **Head a_w**, x and z, Wk on both (the ``head`` location's convention: ISO 2631-1 has no weighting for the
  head of a seated person), each signal weighted at its own rate
  (:class:`~seated_occupant.comfort.metrics.WeightedMetricsStream`); the weighted squares are summed per
  block, so the window is the last ``round(sth_window_s / 0.1 s)`` blocks in which both were there, and the
  cumulative value every such block. A block without the measured head (the sensor silent) or without the
  prediction adds to neither: the two always cover the same time, and the stage gives no snapshot while
  the head is silent (its outputs pause). Ratio = measured / predicted per axis,
  none on an axis whose predicted a_w is below :data:`MIN_PREDICTED_RMS_MPS2` (no ratio of almost nothing).
* **STH**: H1 of the measured head z over the floor z (the measured STH;
  :class:`~seated_occupant.comfort.transmissibility.StreamingTransmissibility` over ``sth_window_s``, and
  :class:`~seated_occupant.comfort.transmissibility.RecordTransmissibility` over the whole record where the
  run keeps records), on the head's grid: the floor z is interpolated linearly at the head's grid times
  (at a 1 kHz floor the interpolation is within 0.2 % up to 20 Hz; floor content above the head's Nyquist
  frequency aliases into the input, which lowers the coherence rather than biasing the coherent bins much).
  It is compared with the model's linear STH on the same bins, per band (0.5-2, 2-8, 8-20 Hz), over the
  excited, coherent bins (:func:`~seated_occupant.comfort.transfer_paths.band_errors`).

A head IMU reads specific force: its pitch leaves g times the pitch angle in x (about 3 % of the x a_w for
the shipped occupant on a vertical floor, not corrected; docs/ros_interface.md).

The verdict: every axis's window ratio in [1 / ``model_check_ratio``, ``model_check_ratio``]; a change of it
is the snapshot's ``changed`` (the emission step makes it a WARN event when the ratio leaves the range, an
INFO when it returns). A sensor that restarts starts the window and the live STH again (the cumulative
values carry on).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.comfort.metrics import ChannelSpec, WeightedMetricsStream
from seated_occupant.comfort.seat_factor import DEFAULT_MIN_FLOOR_RMS_MPS2
from seated_occupant.comfort.transfer_paths import band_errors
from seated_occupant.comfort.transmissibility import RecordTransmissibility, StreamingTransmissibility
from seated_occupant.comfort.weighting import Weighting
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.model_check_snapshot import HeadRmsComparison, ModelCheckSnapshot, ModelSthComparison

if TYPE_CHECKING:
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["MIN_PREDICTED_RMS_MPS2", "ModelCheckStage"]

MIN_PREDICTED_RMS_MPS2 = DEFAULT_MIN_FLOOR_RMS_MPS2
"""Predicted head a_w (m/s^2) below which an axis gives no ratio: the SEAT's floor threshold, for the same
reason (ten times a MEMS sensor's weighted noise)."""
_AXES = (0, 2)  # x, z of the (m, 3) blocks
_CHANNELS = [ChannelSpec("x", 0, Weighting.WK), ChannelSpec("z", 2, Weighting.WK)]


class _HeadRms:
    """Weighted squares of x and z of one signal, summed per block: window ring and cumulative totals."""

    def __init__(self, window_blocks: int) -> None:
        self._ring = np.zeros((window_blocks, 3))  # per block: sum x^2, sum z^2, samples
        self.total = np.zeros(3)
        self._stream: WeightedMetricsStream | None = None
        self.rate_hz = 0.0
        self._slots = 0

    def weighted(self, block: SensorBlock) -> np.ndarray:
        """The weighted x, z rows this block releases (the stream starts again at a restart or a new rate)."""
        if self._stream is None or block.restarted or block.rate_hz != self.rate_hz:
            self._stream, self.rate_hz = WeightedMetricsStream(block.rate_hz, _CHANNELS), block.rate_hz
        released = self._stream.update(np.ascontiguousarray(block.accel, dtype=np.float64))
        assert released is not None  # outputs asked for
        return released[0]

    def add(self, weighted: np.ndarray) -> None:
        """One block's weighted rows into the window and the totals."""
        sums = np.array([*(weighted * weighted).sum(axis=0).tolist(), weighted.shape[0]], dtype=float)
        self._ring[self._slots % self._ring.shape[0]] = sums
        self._slots += 1
        self.total += sums

    def restart_window(self) -> None:
        self._ring[:] = 0.0
        self._slots = 0

    def window(self) -> np.ndarray:
        sums: np.ndarray = self._ring.sum(axis=0)
        return sums


def _rms(sums: np.ndarray) -> tuple[float, float, float]:
    n = sums[2]
    return (math.sqrt(sums[0] / n), 0.0, math.sqrt(sums[1] / n)) if n > 0 else (math.nan, 0.0, math.nan)


def _comparison(measured: np.ndarray, predicted: np.ndarray, rate_hz: float) -> HeadRmsComparison:
    m, p = _rms(measured), _rms(predicted)
    ratio = tuple(m[i] / p[i] if i != 1 and p[i] >= MIN_PREDICTED_RMS_MPS2 else (0.0 if i == 1 else math.nan)
                  for i in range(3))
    return HeadRmsComparison(m, p, (ratio[0], ratio[1], ratio[2]), float(measured[2]) / rate_hz if rate_hz else 0.0)


class _FloorAtHead:
    """Floor z interpolated linearly at the head's grid times (head samples past the newest floor sample wait
    for the next block)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._last: tuple[float, float] | None = None  # the newest floor sample (s, m/s^2)
        self._waiting_t = np.empty(0)
        self._waiting_z = np.empty(0)

    def pairs(self, origin_ns: int, floor: SensorBlock, head: SensorBlock) -> tuple[np.ndarray, np.ndarray]:
        """(floor z, head z) at the head times covered so far."""
        ft = (floor.first_ns - origin_ns) * 1e-9 + np.arange(floor.accel.shape[0]) / floor.rate_hz
        fz = floor.accel[:, 2]
        if self._last is not None:
            ft, fz = np.concatenate(([self._last[0]], ft)), np.concatenate(([self._last[1]], fz))
        ht = np.concatenate((self._waiting_t, (head.first_ns - origin_ns) * 1e-9
                             + np.arange(head.accel.shape[0]) / head.rate_hz))
        hz = np.concatenate((self._waiting_z, head.accel[:, 2]))
        if ft.size == 0:
            self._waiting_t, self._waiting_z = ht, hz
            return np.empty(0), np.empty(0)
        self._last = (float(ft[-1]), float(fz[-1]))
        tolerance = 1e-9  # a head stamp on the floor's grid, to round-off
        later = ht > ft[-1] + tolerance
        covered = ~later & (ht >= ft[0] - tolerance)  # a head sample before the first floor sample is dropped
        self._waiting_t, self._waiting_z = ht[later], hz[later]
        return np.interp(ht[covered], ft, fz), hz[covered]


class ModelCheckStage:
    """The model check of one run (module docstring); ``keep_record``: also the whole-record STH."""

    def __init__(self, settings: LiveSettings, model: OccupantModel | None, *, keep_record: bool = False) -> None:
        self._model = model
        self._sth_settings = settings.sth_settings()
        self._window_s = settings.sth_window_s
        blocks = max(1, round(settings.sth_window_s * 1e9 / MERGE_BLOCK_NS))
        self._measured, self._predicted = _HeadRms(blocks), _HeadRms(blocks)
        self._aligner = _FloorAtHead()
        self._sth: StreamingTransmissibility | None = None
        self._record: RecordTransmissibility | None = None
        self._keep_record = keep_record
        self._sth_rate = 0.0
        self._origin_ns: int | None = None
        self._curves: dict[int, np.ndarray] = {}  # the linear model's STH per bin count
        # The last comparisons, live window and whole record, with the estimator state they came from: the
        # estimates change only when a Welch segment completes (every sth step), the snapshots come every
        # metrics period, so a snapshot between reuses them (the same values, not recomputed).
        # Cleared whenever an estimator starts again.
        self._compared: dict[str, tuple[int, ModelSthComparison | None]] = {}
        self._in_range: bool | None = None
        self._present = False  # the last block had the measured head and the prediction (else the outputs pause)

    def push_block(self, block: MeasuredBlock) -> None:
        """Take one merged block: nothing happens without the measured head and the prediction."""
        head, predicted = block.sensors.get(Sensor.HEAD), block.predicted_head
        self._present = head is not None and predicted is not None and self._model is not None
        if head is None or predicted is None:
            return
        if self._origin_ns is None:
            self._origin_ns = block.start_ns
        if head.restarted or predicted.restarted:
            self._measured.restart_window()
            self._predicted.restart_window()
        measured_rows, predicted_rows = self._measured.weighted(head), self._predicted.weighted(predicted)
        self._measured.add(measured_rows)
        self._predicted.add(predicted_rows)
        floor = block.sensors.get(Sensor.FLOOR)
        if floor is None or floor.restarted or head.restarted:
            self._aligner.reset()
            if self._sth is not None:
                self._sth.reset()
                self._compared.pop("live", None)
            if floor is None:
                return
        self._push_sth(floor, head)

    def _push_sth(self, floor: SensorBlock, head: SensorBlock) -> None:
        if self._sth is None or head.rate_hz != self._sth_rate:
            self._sth_rate = head.rate_hz
            self._sth = StreamingTransmissibility(head.rate_hz, settings=self._sth_settings, window_s=self._window_s,
                                                  update_interval_s=1e9)
            self._record = RecordTransmissibility(head.rate_hz, settings=self._sth_settings) \
                if self._keep_record else None
            self._aligner.reset()
            self._compared.clear()
        assert self._origin_ns is not None
        floor_z, head_z = self._aligner.pairs(self._origin_ns, floor, head)
        if floor_z.size:  # the merge's rows are finite (the input stages checked them): not again
            self._sth.push_finite(floor_z, head_z)
            if self._record is not None:
                self._record.push_finite(floor_z, head_z)

    def _compare(self, estimate: TransmissibilityEstimate | None) -> ModelSthComparison | None:
        if estimate is None or self._model is None:
            return None
        f = estimate.frequencies_hz
        model = self._curves.get(f.size)
        if model is None:
            from seated_occupant.occupant.linear import frequency_response, linearize

            model = self._curves[f.size] = frequency_response(linearize(self._model), f)
        return ModelSthComparison(estimate, model, estimate.coherent_mask(), band_errors(estimate, model))

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> ModelCheckSnapshot | None:
        """The check now (None before a block of measured head and prediction has been weighted, and while the
        head sensor is silent: its outputs pause)."""
        if not self._present or self._measured.total[2] == 0 or self._predicted.total[2] == 0:
            return None
        rate = self._measured.rate_hz
        cumulative = _comparison(self._measured.total, self._predicted.total, rate)
        window_m, window_p = self._measured.window(), self._predicted.window()
        window = _comparison(window_m, window_p, rate) if window_m[2] and window_p[2] else None
        limit = settings.model_check_ratio
        ratios = [r for r in (window.ratio[0], window.ratio[2]) if math.isfinite(r)] if window is not None else []
        in_range = all(1.0 / limit <= r <= limit for r in ratios) if ratios else None
        changed = in_range is not None and in_range != (True if self._in_range is None else self._in_range)
        if in_range is not None:
            self._in_range = in_range
        return ModelCheckSnapshot(stamp_ns, window, cumulative, self._live_comparison(), self._record_comparison(),
                                  limit, in_range, changed)

    def _live_comparison(self) -> ModelSthComparison | None:
        sth = self._sth
        if sth is None:
            return None
        key = sth.samples_received - sth.buffered_samples  # grows by a step with every completed segment
        cached = self._compared.get("live")
        if cached is None or cached[0] != key:
            live = sth.current()
            cached = self._compared["live"] = (key, self._compare(None if live is None else live.estimate))
        return cached[1]

    def _record_comparison(self) -> ModelSthComparison | None:
        record = self._record
        if record is None:
            return None
        key = record.n_averages
        cached = self._compared.get("record")
        if cached is None or cached[0] != key:
            cached = self._compared["record"] = (key, self._compare(record.estimate()))
        return cached[1]
