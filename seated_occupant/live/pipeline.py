"""The live pipeline: stamped 3-axis floor samples in, the stages' snapshots and every output message out. No ROS.

The occupant node (``seated_occupant.ros.node``) and the offline bag processor run this one class, so live
and offline give the same messages by construction. It is a short chain:

    input stage  ->  occupant stage  ->  uniform grid  ->  scheduled stages  ->  emission
    (input_stage)    (occupant_stage)    (grid)            (stages.STAGES)       (emission)

API::

    pipeline = LivePipeline(LiveSettings.from_mapping({...}))      # or LivePipeline() for the defaults
    pipeline = LivePipeline(settings, model=model)  # an occupant file: io.occupant_file.load_model(FILE)
    out = pipeline.push(stamp_ns, ax, ay, az, receive_ns=now_ns)   # one sample (sensor frame, m/s^2)
    out = pipeline.push(..., on_sample=publish)                    # live: the sample's own messages first
    out = pipeline.push_many(stamps_ns, accel, receive_ns=now_ns)  # (n,) int ns and (n, 3): same result
    cols = pipeline.push_columns(stamps_ns, accel)  # the same, per-sample topics as numpy column blocks:
    cols.blocks                      # SampleBlock per topic (stamps_ns, columns by field path); cols.expand()
    for emission in out.emissions:   # publish in this order (joint states first)
        emission.topic.name, emission.topic.ros_type, emission.stamp_ns, emission.frame_id, emission.payload
    for event in out.events:         # log these (gap restarts, divergence, comfort band changes, ...)
        event.level, event.text
    out.snapshots, out.of(ComfortSnapshot)   # what the stages produced (live.snapshots), in order
    pipeline.latest(SthSnapshot)     # the last snapshot of a kind taken so far (None before the first)
    pipeline.metrics()               # {location: LocationMetrics} so far (e.g. an end-of-bag summary)
    pipeline.spinal_dose()           # SpinalResult: the ISO 2631-5 dose so far (Formula 2 too with keep_records)
    pipeline.status                  # PipelineStatus: counts, rates, comfort/health text (for diagnostics)
    pipeline.reset()                 # occupant to equilibrium, metrics and doses to zero
    pipeline.update_settings(metrics_period_s=0.5)   # run-time changeable settings only
    pipeline.topics                  # the TopicSpec of every topic it may emit
    pipeline.layout_samples()        # a zero emission of each fixed-layout kind (the node's wire layouts)

The rules are the stages': the input rules (values, zero stamps, the timeline, rotation and gravity) in
:mod:`.input_stage`; a gap up to ``max_gap_s`` is bridged by the first-order hold of the model and of the
grid, and a stream that restarts (a longer gap, or back in time) restarts the occupant, the running r.m.s.
and the STH window there while the doses carry on; a diverging integration restarts the occupant
(:mod:`.occupant_stage`); bands change with hysteresis (:mod:`.bands`). Schedules run on input-stamp time
(:class:`~.stages.Scheduler`). ``push_many`` / ``push_columns`` take runs of clean samples between two
scheduled outputs as arrays and every other sample as ``push`` does, with the same arithmetic in the same
order, so chunked and one-at-a-time input give identical emissions (``test/live/test_pipeline.py``). Cost:
about 25 us per sample one at a time with every output on; about 3 us in chunks of 5000 (1 kHz).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from seated_occupant.errors import DivergenceError, ParameterError, SeatedOccupantError
from seated_occupant.limits import STANDARD_GRAVITY_MPS2
from seated_occupant.live.bands import BAND_HYSTERESIS
from seated_occupant.live.comfort_stage import ComfortStage, LocationMetrics
from seated_occupant.live.emission import JOINT_NAMES, ColumnSink, Emitter
from seated_occupant.live.grid import BRIDGED_GAP_FACTOR, RATE_ESTIMATE_INTERVALS, PendingRows, UniformGrid
from seated_occupant.live.input_stage import Admitted, InputStage
from seated_occupant.live.interruptions import InterruptionKind
from seated_occupant.live.occupant_stage import GRID_SOURCE_COLUMNS, OccupantStage
from seated_occupant.live.outputs import (
    ColumnarOutput,
    Emission,
    EventKind,
    EventLevel,
    PipelineEvent,
    PipelineOutput,
)
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.sensor_inputs import SensorInputs
from seated_occupant.live.sensor_merge import SensorMerge
from seated_occupant.live.snapshots import ComfortSnapshot, OccupantSample, Snapshot, SpinalSnapshot
from seated_occupant.live.spinal_stage import SpinalResult, SpinalStage, spinal_status_text
from seated_occupant.live.stages import ScheduledStage, Scheduler, StageContext, StageSet
from seated_occupant.live.status import LOW_RATE_WARN_HZ, STATUS_COUNTS, PipelineStatus
from seated_occupant.occupant.model import OccupantModel, build_model

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["BAND_HYSTERESIS", "JOINT_NAMES", "LOW_RATE_WARN_HZ", "RATE_ESTIMATE_INTERVALS", "STATUS_COUNTS",
           "LivePipeline", "PipelineStatus", "warm_up"]

_HX, _HZ, _TX, _TZ, _BASE = GRID_SOURCE_COLUMNS
_S = TypeVar("_S", bound=Snapshot)


class LivePipeline(SensorInputs):
    """Stamped floor samples in, snapshots and emissions out; see the module docstring for the API and rules
    (the extra sensors': :mod:`.sensor_inputs`)."""

    def __init__(self, settings: LiveSettings | None = None, *, model: OccupantModel | None = None,
                 keep_records: bool = False) -> None:
        self.settings = s = LiveSettings() if settings is None else settings
        self._keep_records = keep_records  # offline: the stages also give their whole-record results
        self._emitter = Emitter(s)  # the only place topics are chosen
        self.model: OccupantModel | None = None
        if s.model_driven:
            if model is None and s.occupant_file:  # the pipeline reads no files (io.occupant_file does)
                raise ParameterError(f"occupant_file {s.occupant_file!r}: the live pipeline reads no files; pass "
                                     "model=seated_occupant.io.occupant_file.load_model(occupant_file)")
            self.model = model if model is not None else build_model()  # the shipped default's values
        self.topics = self._emitter.topics
        self.status = PipelineStatus(model="running" if s.model_driven else
                                     "not run: the sensor is on the seat surface (seat metrics only)")
        self._occupant = None if self.model is None else OccupantStage(self.model, s, self.status)
        gravity = self.model.params.gravity if self.model is not None else STANDARD_GRAVITY_MPS2
        self._input = InputStage(s, gravity, self.status)
        self._schedules = Scheduler()
        self._origin_ns: int | None = None
        self._bridged_ns: float | None = None  # an interval longer than this is a bridged gap (rate known)
        self._grid: UniformGrid | None = None
        self._pending = PendingRows()  # rows held until the grid rate is known
        self._no_metrics = ""
        self._stages = StageSet()
        self._comfort: ComfortStage | None = None
        self._latest: dict[type, Snapshot] = {}
        self._merge = SensorMerge(s, gravity, self.status, self._emitter, self.model, self._latest,
                                  keep_records=keep_records) if s.extra_sensors else None
        self._build()
        if s.metrics_rate_hz:
            self._grid_rate(s.metrics_rate_hz)
            self._grid = UniformGrid(s.metrics_rate_hz)
            self._build()
            self.status.metrics = f"running on a {s.metrics_rate_hz:.6g} Hz grid (metrics_rate_hz)"

    def _build(self) -> None:
        """Build the table's stages whose requirements are met now (StageSet.build: all or none)."""
        self._stages.build(StageContext(self.settings, self._emitter.sensor, self._occupant, self._grid,
                                        self._keep_records))
        self._comfort = self._stages.find(ComfortStage)
        spinal = self._stages.find(SpinalStage)
        if spinal is not None and spinal.refusal is not None:
            self.status.spinal_dose_refused = spinal.refusal

    # ---- public API -------------------------------------------------------------------------------------

    def push(self, stamp_ns: int, ax: float, ay: float, az: float, *, receive_ns: int | None = None,
             on_sample: Callable[[list[Emission]], None] | None = None) -> PipelineOutput:
        """One sample: stamp (int ns), sensor-frame x, y, z (m/s^2), receive time (int ns) for a zero stamp.

        ``on_sample``, if given, gets the sample's own messages (joint states, head and trunk acceleration)
        as soon as the model has stepped, before the scheduled stages run, so a live node publishes them
        first; the returned output then holds only the rest. Same messages, same order.
        """
        emissions: list[Emission] = []
        events: list[PipelineEvent] = []
        produced: list[Snapshot] = []
        # Usually this sample; none when it is dropped or held; the held ones in order at a restart.
        for sample in self._input.take(int(stamp_ns), float(ax), float(ay), float(az), receive_ns, events):
            self._use(sample, emissions, events, produced, on_sample, None)
        return PipelineOutput(tuple(emissions), tuple(events), tuple(produced))

    def push_many(self, stamps_ns: np.ndarray, accel: np.ndarray, *,
                  receive_ns: int | np.ndarray | None = None) -> PipelineOutput:
        """A chunk: stamps (n,) int ns, sensor-frame samples (n, 3) m/s^2, receive times (scalar or (n,)) for
        zero stamps. The same as n calls of :meth:`push`, in one output (:meth:`push_columns`, expanded)."""
        return self.push_columns(stamps_ns, accel, receive_ns=receive_ns).expand()

    def push_columns(self, stamps_ns: np.ndarray, accel: np.ndarray, *,
                     receive_ns: int | np.ndarray | None = None) -> ColumnarOutput:
        """:meth:`push_many` with the per-sample topics (joint states, head and trunk acceleration) as numpy
        columns, one :class:`~seated_occupant.live.outputs.SampleBlock` per topic, instead of an object per
        message (the offline processor encodes them straight to CDR).

        Runs of clean samples (finite, in range, stamped, increasing, no long gap) between two scheduled
        outputs go through the stepper and the grid as arrays; any other sample takes the one-sample path.
        Both do the same arithmetic in the same order, so the messages are identical.
        """
        stamps, samples, good, breaks = self._input.columns(stamps_ns, accel)
        n = stamps.shape[0]
        received = None if receive_ns is None else np.broadcast_to(np.asarray(receive_ns), stamps.shape)
        sink = ColumnSink(self._emitter)
        events: list[PipelineEvent] = []
        i = 0
        while i < n:
            if not (good[i] and self._fast_ready() and self._input.continues(int(stamps[i]))):
                self._take_one(int(stamps[i]), samples[i], None if received is None else int(received[i]), sink, events)
                i += 1
                continue
            end = int(breaks[np.searchsorted(breaks, i, side="right")]) if breaks[-1] > i else n
            self._take_span(stamps[i:end], samples[i:end], sink, events)
            i = end
        return sink.output(events)

    def latest(self, kind: type[_S]) -> _S | None:
        """The last snapshot of ``kind`` a scheduled stage gave (e.g. ``SthSnapshot``), or None before one."""
        found = self._latest.get(kind)
        return found if isinstance(found, kind) else None

    def layout_samples(self) -> list[Emission]:
        """One emission of every fixed-layout kind this pipeline emits, numbers zero, from its own emission
        step (the node builds its wire layouts from them before the first sample)."""
        return self._emitter.layout_samples(self.model)

    def metrics(self) -> dict[str, LocationMetrics] | None:
        """Metrics of every location (``floor``/``seat``, ``head``, ``trunk``) over the covered time so far,
        or None before the first second of measurable data (e.g. the end-of-record summary offline)."""
        return self._comfort.metrics() if self._comfort is not None else None

    def spinal_dose(self) -> SpinalResult | None:
        """The ISO 2631-5 dose of the record so far at the sensor location (the stream's; with ``keep_records``
        also Formula 2's over the record), or None before the grid rate is known."""
        stage = self._stages.find(SpinalStage)
        return None if stage is None else stage.result(self.settings)

    def reset(self) -> PipelineOutput:
        """Occupant back to equilibrium, metrics, doses and STH to zero; the next sample starts a new record."""
        stamp = self._input.last_ns or 0
        if self._occupant is not None:
            self._occupant.reset()
        if self._grid is not None:
            self._grid.zero()
        self._pending = PendingRows()
        self._origin_ns = None
        self._input.reset()
        if self._merge is not None:
            self._merge.reset()
        self._schedules.stop()
        self.status.resets += 1
        text = "reset: occupant at the static equilibrium, metrics, doses and STH restarted"
        return PipelineOutput((), (PipelineEvent(EventLevel.INFO, text, stamp, EventKind.RESET),))

    def count_undecodable(self) -> None:
        """One input message arrived that could not be decoded (the node's decoder): received and dropped."""
        self.status.received += 1
        self.status.dropped_undecodable += 1

    def update_settings(self, **changes: object) -> None:
        """Apply run-time changes (ParameterError naming the setting for a bad or read-only one)."""
        new = self.settings.runtime_change(**changes)
        self._schedules.change(self.settings, new, self._input.last_ns)  # re-scheduled from the last sample
        self.settings = new
        if self._merge is not None:
            self._merge.settings = new

    # ---- the chain, one sample --------------------------------------------------------------------------

    def _use(self, sample: Admitted, emissions: list[Emission], events: list[PipelineEvent], produced: list[Snapshot],
             on_sample: Callable[[list[Emission]], None] | None, sink: ColumnSink | None) -> None:
        """One sample the input stage admitted through the chain; its own messages go to ``sink`` as block
        rows when given."""
        stamp, fx, fy, fz, interval, restart, _ = sample
        st = self.status
        if restart:
            assert interval is not None
            self._restart_record(stamp, interval, events)
        elif interval is not None and self._bridged_ns is not None and interval > self._bridged_ns:
            st.gaps_bridged += 1
            st.interruptions.add(InterruptionKind.GAP_BRIDGED, stamp, interval)
        if self._origin_ns is None:
            self._origin_ns = stamp
            self._schedules.start(stamp, self.settings)
        t = (stamp - self._origin_ns) * 1e-9
        occupant = self._occupant
        if occupant is not None:
            row = occupant.step(t, fz, stamp, events)
            if occupant.turn(self.settings.publish_every_n_samples):
                if sink is not None:
                    sink.add_rows(np.array([stamp], dtype=np.int64), np.array([row]))
                else:
                    own = OccupantSample(stamp, row)
                    produced.append(own)
                    self._emitter.occupant_sample(own, emissions)
                if self._stages.once:
                    once, self._stages.once = self._stages.once, []
                    self._run(once, stamp, emissions, events, produced)
                if on_sample is not None:
                    on_sample(emissions)
                    emissions.clear()
            values = (fx, fy, fz, row[_HX], row[_HZ], row[_TX], row[_TZ], row[_BASE])
        else:
            values = (fx, fy, fz, 0.0, 0.0, 0.0, 0.0, 0.0)
        st.last_stamp_ns = stamp
        st.used += 1
        st.recent_stamps_ns.append(stamp)
        if self._merge is not None:
            self._merge.main_row(stamp, values, restart, emissions, events, produced)
        self._to_grid(stamp, t, values, events)
        due = self._schedules.due(stamp, self.settings)
        if due:
            self._run(self._stages.due(due), stamp, emissions, events, produced)

    def _run(self, stages: list[ScheduledStage], stamp_ns: int, emissions: list[Emission],
             events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """Take the stages' snapshots at this sample and emit them."""
        for stage in stages:
            snapshot = stage.snapshot(stamp_ns, self.settings)
            if snapshot is None:
                continue
            self._latest[type(snapshot)] = snapshot
            produced.append(snapshot)
            self._emitter.emit(snapshot, emissions, events)
            if isinstance(snapshot, ComfortSnapshot):
                self.status.comfort, self.status.health = self._emitter.band_texts(snapshot)
            elif isinstance(snapshot, SpinalSnapshot):
                self.status.spinal_reading = functools.partial(spinal_status_text, snapshot.dose, snapshot.location)

    def _to_grid(self, stamp: int, t: float, values: tuple[float, ...], events: list[PipelineEvent]) -> None:
        """The row onto the grid, or held until the grid rate is known (which starts the grid stages)."""
        if self._grid is not None:
            self._grid.push_one(t, values)
            return
        if self._no_metrics:
            return
        rate = self._pending.add(stamp, t, values)
        if rate is None:
            return
        self._grid_rate(rate)
        self.status.metrics = f"running on a {rate:.6g} Hz grid"
        self._grid = UniformGrid(rate)
        try:
            self._build()
        except SeatedOccupantError as error:  # e.g. a rate too low for the weightings or the STH band
            self._grid, self._pending = None, PendingRows()
            self._no_metrics = f"no comfort metrics or STH at an input rate of {rate:.6g} Hz: {error}"
            self.status.metrics = self._no_metrics
            events.append(PipelineEvent(EventLevel.ERROR, self._no_metrics, stamp, EventKind.NO_METRICS))
            return
        level = EventLevel.WARN if rate < LOW_RATE_WARN_HZ else EventLevel.INFO
        note = f" (below {LOW_RATE_WARN_HZ:g} Hz: weightings hold to 0.3 x the rate)" if rate < LOW_RATE_WARN_HZ else ""
        events.append(PipelineEvent(level, f"metrics grid rate {rate:.6g} Hz from the median of the first "
                                    f"{RATE_ESTIMATE_INTERVALS} input intervals{note}", stamp, EventKind.GRID_RATE))
        self._pending.replay(self._grid)

    def _grid_rate(self, rate_hz: float) -> None:
        """The grid rate is known (Hz): an interval of more than BRIDGED_GAP_FACTOR grid periods (but within
        max_gap_s) counts as a bridged gap from now on."""
        self.status.grid_rate_hz = rate_hz
        self._bridged_ns = BRIDGED_GAP_FACTOR * 1e9 / rate_hz

    def _restart_record(self, stamp_ns: int, jump_ns: int, events: list[PipelineEvent]) -> None:
        """The stream restarts at this sample (the input stage saw it confirmed): occupant, running r.m.s.
        and STH window start again here, with their own time origin; doses carry on. After a jump back the
        schedules start again from here too (after a gap they run on: the next outputs fall due at once)."""
        st, s = self.status, self.settings
        restarted = "occupant, running r.m.s. and STH window restarted; doses carry on"
        if jump_ns > 0:
            st.gap_restarts += 1
            st.interruptions.add(InterruptionKind.GAP_RESTART, stamp_ns, jump_ns)
            events.append(PipelineEvent(EventLevel.WARN, f"input gap of {jump_ns / 1e9:.6g} s (> max_gap_s "
                                        f"{s.max_gap_s:g} s) before stamp {stamp_ns}: {restarted}", stamp_ns,
                                        EventKind.GAP_RESTART))
            if self._origin_ns is not None:
                self._origin_ns = stamp_ns
        else:
            st.backward_restarts += 1
            st.interruptions.add(InterruptionKind.BACKWARD_RESTART, stamp_ns, jump_ns)
            events.append(PipelineEvent(EventLevel.WARN, f"input stamps went back by {-jump_ns / 1e9:.6g} s to stamp "
                                        f"{stamp_ns} ({s.stream_restart_samples} samples continue each other from "
                                        f"there: a replay looped or started again, or the clock stepped back): "
                                        f"{restarted}", stamp_ns, EventKind.BACKWARD_RESTART))
            self._origin_ns = None  # the schedules start again from this sample
        if self._occupant is not None:
            self._occupant.reset()
        if self._grid is not None:
            self._grid.restart()
        else:
            self._pending.new_record()

    # ---- the chain, columns -----------------------------------------------------------------------------

    def _fast_ready(self) -> bool:
        """Whether the array path applies: the grid rate is known (or has failed), the first sample is in and
        the once-only stages have run."""
        grid_known = self._grid is not None or bool(self._no_metrics)
        return self._origin_ns is not None and grid_known and not self._stages.once

    def _take_one(self, stamp: int, row: np.ndarray, receive_ns: int | None, sink: ColumnSink,
                  events: list[PipelineEvent]) -> None:
        ax, ay, az = row.tolist()
        for sample in self._input.take(stamp, ax, ay, az, receive_ns, events):
            emissions: list[Emission] = []  # each sample's scheduled messages follow its own rows
            self._use(sample, emissions, events, sink.snapshots, None, sink)
            sink.add_emissions(emissions)

    def _take_span(self, stamps: np.ndarray, accel: np.ndarray, sink: ColumnSink, events: list[PipelineEvent]) -> None:
        """Clean samples (see :meth:`push_columns`) in arrays: the stepper over all of them in one call, the
        grid up to each sample a scheduled stage falls due at, then that stage."""
        m = stamps.shape[0]
        last = self._input.last_ns
        assert self._origin_ns is not None and last is not None
        values = np.zeros((m, 8))
        values[:, 0], values[:, 1], values[:, 2] = self._input.to_floor(accel)
        t = (stamps - self._origin_ns) * 1e-9
        occupant, table = self._occupant, None
        if occupant is not None:
            try:
                table = occupant.step_many(t, values[:, 2])
            except DivergenceError:  # state untouched: the one-sample path restarts at the right sample
                for k in range(m):
                    self._take_one(int(stamps[k]), accel[k], None, sink, events)
                return
            values[:, 3:] = table[:, list(GRID_SOURCE_COLUMNS)]
        st, grid = self.status, self._grid
        if self._bridged_ns is not None:
            steps = np.diff(stamps, prepend=last)
            bridged = np.flatnonzero(steps > self._bridged_ns)
            st.gaps_bridged += int(bridged.size)
            for k in bridged[:0 if st.interruptions.full else None].tolist():
                st.interruptions.add(InterruptionKind.GAP_BRIDGED, int(stamps[k]), int(steps[k]))
        if grid is not None:  # interpolated once; each piece counts up to its last sample
            grid.push_many(t, values, hold=True)
        start = 0
        while start < m:
            end, due = m, self._schedules.next_due_ns
            if due is not None:  # stop at the first sample a scheduled stage falls due at (its output follows it)
                end = min(m, start + int(np.searchsorted(stamps[start:], due, side="left")) + 1)
            count = end - start
            if occupant is not None and table is not None:
                publish = start + occupant.turns(count, self.settings.publish_every_n_samples)
                if publish.size:
                    sink.add_rows(stamps[publish], table[publish])
                occupant.last_row = table[end - 1].tolist()
            st.used += count
            st.last_stamp_ns = int(stamps[end - 1])
            self._input.advance(count, st.last_stamp_ns)
            if grid is not None:
                grid.release(float(t[end - 1]))
            emissions: list[Emission] = []
            if self._merge is not None:
                self._merge.main_rows(stamps[start:end], values[start:end, :5], emissions, events, sink.snapshots)
            due_now = self._schedules.due(st.last_stamp_ns, self.settings)
            if due_now:
                self._run(self._stages.due(due_now), st.last_stamp_ns, emissions, events, sink.snapshots)
            sink.add_emissions(emissions)
            start = end
        st.recent_stamps_ns.extend(stamps[-(st.recent_stamps_ns.maxlen or m):].tolist())


def warm_up(settings: LiveSettings | None = None, *, model: OccupantModel | None = None) -> float:
    """Run every compiled kernel once on synthetic input (numba compiles, or loads its cache); returns s taken.

    The node calls this before it subscribes, so that no sample waits for the compiler.
    """
    import time

    start = time.perf_counter()
    base = LiveSettings() if settings is None else settings
    pipeline = LivePipeline(base.replace(metrics_period_s=0.5, sth_update_s=0.5), model=model)
    rate = 1000.0
    t = np.arange(int(3 * rate)) / rate
    accel = np.zeros((t.size, 3))
    gravity = STANDARD_GRAVITY_MPS2 if base.input_kind == "specific_force" else 0.0
    accel[:, 2] = gravity + np.sin(2 * math.pi * 4 * t)
    stamps = (1_000_000_000 + np.round(t * 1e9)).astype(np.int64)
    pipeline.push_many(stamps[:-10], accel[:-10])
    for k in range(t.size - 10, t.size):
        pipeline.push(int(stamps[k]), *accel[k])
    return time.perf_counter() - start
