"""The sensor merge: the extra sensors' inputs and the floor's, merged in stamp order into blocks. No ROS.

The rules are the contract's (:mod:`seated_occupant.live.measured_block`): every extra sensor passes the
floor's input rules through an input stage of its own (its kind, mounting and counts,
:class:`~seated_occupant.live.status.SensorStatus`), the floor feeds its admitted samples (and the model's
predicted head x and z where the model runs), and every sensor goes onto a grid of its own on absolute stamp
time (:mod:`.sensor_grid`). Blocks of :data:`~seated_occupant.live.measured_block.MERGE_BLOCK_NS` are cut on
stamp time; a block is processed once every sensor that is not silent has passed its end, then handed to the
measured stages (:data:`~seated_occupant.live.measured_stages.MEASURED_STAGES`, the ones whose sensors are
configured) in stamp order; their snapshots are taken when a processed block's end reaches the next
``metrics_period_s`` and emitted by the pipeline's emission step.

Silence is judged on stamp time: a sensor is silent when the newest used stamp of any sensor is more than
``sensor_timeout_s`` ahead of its own (a sensor that never sent counts from the first stamp of any): a WARN
event names it, ``PipelineStatus.sensors`` says so, and the blocks go on without it (its stages pause); its
return is an INFO event. A sensor whose stream restarts, or that comes back after blocks went on without
it, has ``restarted`` on its next block. When every sensor's stamps went back behind the blocks already
processed (a looped replay), the blocks start again there.

The main sensor (``imu``) is :attr:`Sensor.FLOOR` on the seat floor, and :attr:`Sensor.SEAT` with
``sensor_location:=seat_surface`` (then no seat_imu may be configured, and there is no predicted head).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.errors import ParameterError
from seated_occupant.live.grid import BRIDGED_GAP_FACTOR
from seated_occupant.live.input_stage import InputStage
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.measured_stages import MEASURED_STAGES, MeasuredContext
from seated_occupant.live.outputs import EventKind, EventLevel, PipelineEvent
from seated_occupant.live.sensor_grid import SensorGrid
from seated_occupant.live.status import SensorStatus

if TYPE_CHECKING:
    from seated_occupant.live.emission import Emitter
    from seated_occupant.live.input_stage import Admitted
    from seated_occupant.live.measured_block import MeasuredStage
    from seated_occupant.live.outputs import Emission
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.snapshots import Snapshot
    from seated_occupant.live.status import PipelineStatus
    from seated_occupant.occupant.model import OccupantModel

__all__ = ["SensorChain", "SensorMerge", "turned"]

_NO_VECTOR = (math.nan, math.nan, math.nan)  # a sample without the angular vector its sensor gives


def turned(r: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Vectors (m, 3) in the sensor frame turned by R (3, 3) into the seat-floor frame, element by element (one
    sample and a run give the same bits)."""
    x, y, z = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    return np.column_stack([r[i, 0] * x + r[i, 1] * y + r[i, 2] * z for i in range(3)])


class SensorChain:
    """One sensor in the merge: its input stage (None for the main sensor, already admitted by the pipeline),
    its grid and its counts. Grid columns: x, y, z (m/s^2), then the angular vector (rad/s^2 after the
    grid's differentiation of an IMU's rad/s), or the predicted head x and z for the floor."""

    def __init__(self, sensor: Sensor, settings: LiveSettings, gravity: float, status: SensorStatus, *,
                 main: bool = False, model: bool = False) -> None:
        self.sensor, self.status, self.main = sensor, status, main
        source = settings.sensor_input(Sensor.FLOOR if main else sensor)
        self.input = None if main else InputStage(settings, gravity, status, source=source,
                                                  label=f"{sensor.value} ({sensor.input_topic})")
        self.gyro = source.input_type == "imu"  # an IMU gives angular velocity, AccelStamped angular acceleration
        self.has_head = main and model
        self.angular: bool | None = False if main else None  # whether it gives an angular vector (first sample)
        self.grid: SensorGrid | None = None
        self.rate_hz = settings.metrics_rate_hz
        self.newest_ns: int | None = None  # the newest used stamp
        self.fed_from_ns = 0  # the first stamp of the last rows fed
        self.last_k: int | None = None  # the last grid index handed to the stages
        if main:
            self._make_grid()

    def _make_grid(self) -> SensorGrid:
        extra = 2 if self.has_head else 3 if self.angular else 0
        self.grid = SensorGrid(3 + extra, self.rate_hz,
                               derivative_from=3 if self.angular and self.gyro else None)
        return self.grid

    def admit(self, admitted: tuple[Admitted, ...]) -> None:
        """Samples its input stage admitted, one by one onto the grid (the angular vector turned too)."""
        assert self.input is not None
        if not admitted:
            return
        self.fed_from_ns = admitted[0].stamp_ns
        r = self.input.rotation_rows
        for a in admitted:
            values: tuple[float, ...] = (a.x, a.y, a.z)
            if self.angular:
                v = a.rider if isinstance(a.rider, tuple) else _NO_VECTOR
                values += tuple(r0 * v[0] + r1 * v[1] + r2 * v[2] for r0, r1, r2 in r)
            self.feed_one(a.stamp_ns, values, a.restart)

    def feed_one(self, stamp: int, values: tuple[float, ...], restart: bool) -> None:
        """One used row onto the grid (plain floats; the same bits as :meth:`feed`); counts it."""
        grid = self.grid if self.grid is not None else self._make_grid()
        newest, st = self.newest_ns, self.status
        if newest is not None:
            if restart:
                self._count_restart(stamp)
            elif grid.period_ns and stamp - newest > BRIDGED_GAP_FACTOR * grid.period_ns:
                st.gaps_bridged += 1
        grid.push_one(stamp, values, restart=restart)
        self.newest_ns = st.last_stamp_ns = stamp
        st.used += 1
        st.grid_rate_hz = grid.rate_hz

    def _count_restart(self, stamp: int) -> None:
        if self.main or self.newest_ns is None:
            return  # the main sensor's restarts are the pipeline's counts
        if stamp > self.newest_ns:
            self.status.gap_restarts += 1
        else:
            self.status.backward_restarts += 1

    def feed(self, stamps: np.ndarray, rows: np.ndarray) -> None:
        """A run of used rows (each continuing the stream) onto the grid; counts them."""
        if stamps.shape[0] == 0:
            return
        grid = self.grid if self.grid is not None else self._make_grid()
        st = self.status
        self.fed_from_ns = int(stamps[0])
        if self.newest_ns is not None and grid.period_ns:
            steps = np.diff(stamps, prepend=self.newest_ns)
            st.gaps_bridged += int(np.count_nonzero(steps > BRIDGED_GAP_FACTOR * grid.period_ns))
        grid.push(stamps, rows)
        self.newest_ns = st.last_stamp_ns = int(stamps[-1])
        st.used += stamps.shape[0]
        st.grid_rate_hz = grid.rate_hz

    def passed(self, end_ns: int) -> bool:
        """Whether its grid rows before ``end_ns`` are all made (its rate known and a stamp at or after it)."""
        grid = self.grid
        return grid is not None and bool(grid.period_ns) and grid.frontier_ns is not None and grid.frontier_ns >= end_ns

    def block(self, start_ns: int, end_ns: int) -> tuple[SensorBlock | None, SensorBlock | None]:
        """Its block of ``[start_ns, end_ns)`` (None: no rows), and the predicted head's for the floor."""
        if self.grid is None:
            return None, None
        taken = self.grid.take(start_ns, end_ns)
        if taken is None:
            return None, None
        period, rows = self.grid.period_ns, taken.rows
        restarted = self.last_k is not None and (taken.new_segment or taken.first_k != self.last_k + 1)
        self.last_k = taken.first_k + rows.shape[0] - 1
        first, rate = taken.first_k * period, 1e9 / period
        angular = rows[:, 3:6] if self.angular else None
        own = SensorBlock(rate, first, rows[:, :3], angular, restarted)
        if not self.has_head:
            return own, None
        head = np.zeros((rows.shape[0], 3))
        head[:, 0], head[:, 2] = rows[:, 3], rows[:, 4]
        return own, SensorBlock(rate, first, head, None, restarted)

    def reset(self) -> None:
        """Forget the stream (the reset service); the counts and the grid rate stay."""
        if self.input is not None:
            self.input.reset()
        if self.grid is not None:
            self.grid.reset()
        self.newest_ns = self.last_k = None
        self.status.silent = False


class SensorMerge:
    """The chains of the main and the extra sensors, the blocks, the measured stages; see the module docstring.

    The pipeline hands it the main sensor's admitted rows (:meth:`main_rows`) and the extra sensors' samples
    (:meth:`take_one`, :meth:`take_columns`); each call appends the snapshots' messages, the events and the
    snapshots it produced to the caller's lists."""

    def __init__(self, settings: LiveSettings, gravity: float, status: PipelineStatus, emitter: Emitter,
                 model: OccupantModel | None, latest: dict[type, Snapshot], *, keep_records: bool = False) -> None:
        self.settings = settings
        self.sensors = settings.extra_sensors
        self.main = Sensor.FLOOR if settings.model_driven else Sensor.SEAT
        self._emitter, self._model, self._latest, self._keep = emitter, model, latest, keep_records
        self.chains: dict[Sensor, SensorChain] = {
            self.main: SensorChain(self.main, settings, gravity, SensorStatus(), main=True, model=model is not None)}
        for sensor in self.sensors:
            status.sensors[sensor] = SensorStatus()
            self.chains[sensor] = SensorChain(sensor, settings, gravity, status.sensors[sensor])
        self.configured = frozenset(self.chains)
        self.stages: list[MeasuredStage] = []
        self._build()
        self._start_ns: int | None = None  # the next block's start (None: from the first grid rows)
        self._first_ns: int | None = None  # the first used stamp of any sensor (a sensor that never sent: its)
        self._next_snapshot_ns: int | None = None

    def _build(self) -> None:
        context = MeasuredContext(self.settings, self.configured, self._model, self._keep)
        self.stages = [spec.build(context) for spec in MEASURED_STAGES if spec.applies(self.configured)]

    def chain(self, sensor: Sensor) -> SensorChain:
        """The chain of a configured extra sensor (ParameterError naming it otherwise)."""
        chain = self.chains.get(sensor)
        if chain is None or chain.main:
            raise ParameterError(f"sensor {Sensor(sensor).value!r}: not configured (set "
                                 f"{Sensor(sensor).value}_input_type to imu or accel_stamped)")
        return chain

    # ---- input ------------------------------------------------------------------------------------------

    def main_rows(self, stamps: np.ndarray, rows: np.ndarray, emissions: list[Emission],
                  events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """A run of the main sensor's used samples, each continuing its stream: stamps (n,) int64, rows (n, 5)
        x, y, z, head x, head z (floor frame, m/s^2)."""
        chain = self.chains[self.main]
        chain.feed(stamps, rows if chain.has_head else rows[:, :3])
        self._advance(emissions, events, produced)

    def main_row(self, stamp: int, values: tuple[float, ...], restart: bool, emissions: list[Emission],
                 events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """One used sample of the main sensor: x, y, z, head x, head z (floor frame, m/s^2, more values are
        ignored); ``restart``: it restarts its stream."""
        chain = self.chains[self.main]
        chain.fed_from_ns = stamp
        chain.feed_one(stamp, values[:5] if chain.has_head else values[:3], restart)
        self._advance(emissions, events, produced)

    def take_one(self, chain: SensorChain, stamp: int, accel: tuple[float, float, float],
                 angular: tuple[float, float, float] | None, receive_ns: int | None, emissions: list[Emission],
                 events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """One sample of an extra sensor through its input stage into the merge."""
        if chain.angular is None:
            chain.angular = angular is not None
        ax, ay, az = accel
        if angular is not None and not all(math.isfinite(v) for v in angular):
            ax = float("nan")  # a non-finite angular vector drops the sample as a non-finite one
        assert chain.input is not None
        admitted = chain.input.take(int(stamp), float(ax), float(ay), float(az), receive_ns, events, angular)
        if admitted:
            chain.admit(admitted)
            self._advance(emissions, events, produced)

    def take_columns(self, chain: SensorChain, stamps_ns: np.ndarray, accel: np.ndarray,
                     angular: np.ndarray | None, receive_ns: np.ndarray | None, emissions: list[Emission],
                     events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """Samples of an extra sensor: runs of clean samples as arrays, any other one by one (same rules)."""
        assert chain.input is not None
        stamps, samples, good, breaks = chain.input.columns(stamps_ns, accel)
        n = stamps.shape[0]
        if chain.angular is None and n:
            chain.angular = angular is not None
        turn = None if angular is None else np.asarray(angular, np.float64).reshape(n, 3)
        if turn is not None:
            finite = np.isfinite(turn).all(axis=1)
            if not finite.all():
                samples = samples.copy()
                samples[~finite, 0] = np.nan
                good, breaks = chain.input.clean_runs(stamps, samples)
        i = 0
        while i < n:
            if not (good[i] and chain.input.continues(int(stamps[i]))):
                rider = None if turn is None else tuple(turn[i].tolist())
                self.take_one(chain, int(stamps[i]), tuple(samples[i].tolist()), rider,
                              None if receive_ns is None else int(receive_ns[i]), emissions, events, produced)
                i += 1
                continue
            end = int(breaks[np.searchsorted(breaks, i, side="right")]) if breaks[-1] > i else n
            span = samples[i:end]
            x, y, z = chain.input.to_floor(span)
            width = 6 if chain.angular else 3
            rows = np.empty((end - i, width))
            rows[:, 0], rows[:, 1], rows[:, 2] = x, y, z
            if width == 6:
                rows[:, 3:] = np.nan if turn is None else turned(chain.input.rotation, turn[i:end])
            chain.input.advance(end - i, int(stamps[end - 1]))
            chain.feed(stamps[i:end], rows)
            self._advance(emissions, events, produced)
            i = end

    # ---- blocks -----------------------------------------------------------------------------------------

    def _advance(self, emissions: list[Emission], events: list[PipelineEvent], produced: list[Snapshot]) -> None:
        """Judge silence on stamp time, then process every block that is ready."""
        chains = self.chains.values()
        newest = max((c.newest_ns for c in chains if c.newest_ns is not None), default=None)
        if newest is None:
            return
        if self._first_ns is None:
            self._first_ns = newest
        timeout = int(round(self.settings.sensor_timeout_s * 1e9))
        for c in chains:
            own = c.newest_ns if c.newest_ns is not None else self._first_ns
            silent = newest - own > timeout
            if silent != c.status.silent:
                c.status.silent = silent
                self._silence_event(c, silent, own, timeout, events)
        start = self._start_ns
        if start is not None and newest < start:  # every sensor went back: the blocks start again there
            start = self._start_ns = None
        while True:
            if start is None:  # the first block: once every sensor that is not silent has grid rows
                if any(not c.status.silent and (c.grid is None or not c.grid.period_ns) for c in chains):
                    return
                firsts = [f for c in chains if c.grid is not None and (f := c.grid.first_ns()) is not None]
                if not firsts:
                    return
                start = min(firsts) // MERGE_BLOCK_NS * MERGE_BLOCK_NS
            end = start + MERGE_BLOCK_NS
            if any(not c.status.silent and not c.passed(end) for c in chains):
                break
            self._process(start, end, emissions, events, produced)
            start = end
        self._start_ns = start

    def _silence_event(self, chain: SensorChain, silent: bool, own: int, timeout: int,
                       events: list[PipelineEvent]) -> None:
        """The event of a sensor falling silent (stamped when it did: its newest stamp plus the timeout, so the
        text and stamp do not depend on how the others' samples were chunked) or sending again."""
        name = f"sensor {chain.sensor.value} ({chain.sensor.input_topic})"
        if silent:
            chain.status.silences += 1
            since = "no sample yet" if chain.newest_ns is None else f"no sample after stamp {own}"
            events.append(PipelineEvent(
                EventLevel.WARN, f"{name} silent: {since} for more than sensor_timeout_s "
                f"({self.settings.sensor_timeout_s:g} s) of the other inputs' stamp time; its outputs pause, the "
                "others go on", own + timeout, EventKind.SENSOR_SILENT))
        else:
            back = chain.fed_from_ns
            events.append(PipelineEvent(EventLevel.INFO, f"{name} sends again from stamp {back}; its outputs go on",
                                        back, EventKind.SENSOR_BACK))

    def _process(self, start: int, end: int, emissions: list[Emission], events: list[PipelineEvent],
                 produced: list[Snapshot]) -> None:
        blocks: dict[Sensor, SensorBlock] = {}
        head = None
        for sensor, chain in self.chains.items():
            own, predicted = chain.block(start, end)
            if own is not None:
                blocks[sensor] = own
            if predicted is not None:
                head = predicted
        if not blocks:
            return
        block = MeasuredBlock(start, end, blocks, head)
        for stage in self.stages:
            stage.push_block(block)
        period = int(round(self.settings.metrics_period_s * 1e9))
        due = self._next_snapshot_ns
        if due is None:
            due = self._next_snapshot_ns = start + period
        if end < due:
            return
        self._next_snapshot_ns = due + period * ((end - due) // period + 1)
        for stage in self.stages:
            snapshot = stage.snapshot(end, self.settings)
            if snapshot is not None:
                self._latest[type(snapshot)] = snapshot
                produced.append(snapshot)
                self._emitter.emit(snapshot, emissions, events)

    def reset(self) -> None:
        """Every sensor's stream and the stages start again (the reset service); counts stay."""
        for chain in self.chains.values():
            chain.reset()
        self._start_ns = self._first_ns = self._next_snapshot_ns = None
        self._build()
