"""One sensor's uniform grid on absolute stamp time, for the sensor merge. No ROS.

A sensor's admitted rows (seat-floor frame) at their stamps go onto the grid ``k * period_ns`` (k an integer,
stamps counted from the epoch of the input stamps) by the first-order hold the floor's grid uses: a grid
point in the interval ``(t_prev, t]`` is ``a + w * ((b - a) / span)`` with ``w`` and ``span`` in ns. The grid
is anchored on absolute time, so its points do not depend on when the sensor started or on how its samples
were chunked: one sample at a time and arrays run the same numpy arithmetic on the same pairs of rows, and
give the same bits.

The period is ``round(1e9 / metrics_rate_hz)`` ns or, when that is 0, the rounded median of the first
:data:`~seated_occupant.live.grid.RATE_ESTIMATE_INTERVALS` input intervals (rows wait until then); a whole
number of ns keeps every grid time exact. A restart (a long gap, or stamps back) ends the *segment*: the grid
starts again at the first grid point at or after the new stamp, and no difference is taken across it.

Angular velocity columns (rad/s) become angular acceleration (rad/s^2) here, on the grid, by the backward
difference ``(w[k] - w[k-1]) * rate``; the first row of a segment has none to take and gives 0. See
docs/architecture.md ("The sensor merge") for what this does to gyro noise.
"""

from __future__ import annotations

import numpy as np

from seated_occupant.live.grid import RATE_ESTIMATE_INTERVALS

__all__ = ["GridRows", "SensorGrid"]


class GridRows:
    """Grid rows of one block: the first grid index ``first_k`` (time ``first_k * period_ns``), the rows
    (m, columns), and whether a new segment starts at ``first_k`` (rows of the old one in the block dropped)."""

    __slots__ = ("first_k", "new_segment", "rows")

    def __init__(self, first_k: int, rows: np.ndarray, new_segment: bool) -> None:
        self.first_k, self.rows, self.new_segment = first_k, rows, new_segment


class SensorGrid:
    """The grid of one sensor; see the module docstring. ``derivative_from``: the columns from this index on
    are angular velocity, differentiated on the grid (None: no such columns)."""

    def __init__(self, columns: int, rate_hz: float = 0.0, *, derivative_from: int | None = None) -> None:
        self.columns = columns
        self.period_ns = int(round(1e9 / rate_hz)) if rate_hz > 0.0 else 0
        self._derivative_from = derivative_from
        self._estimate: list[int] = []  # stamps for the period estimate (the record's first ones)
        self._waiting: list[tuple[np.ndarray, np.ndarray, bool]] = []  # rows held until the period is known
        self.frontier_ns: int | None = None  # the last stamp pushed: the grid rows up to it are final
        self._ks: list[np.ndarray] = []  # grid indices of the rows not yet taken, in order
        self._rows: list[np.ndarray] = []
        self._segment_ks: list[int] = []  # grid indices where a segment started (not yet taken)
        self._one: list[tuple[int, list[float]]] = []  # rows of push_one, before they join the arrays
        self._new_segment()

    @property
    def rate_hz(self) -> float:
        """The grid rate (Hz); 0 while it is not known."""
        return 1e9 / self.period_ns if self.period_ns else 0.0

    def _new_segment(self) -> None:
        self._last: tuple[int, tuple[float, ...]] | None = None
        self._next_k = 0
        self._last_omega: tuple[float, ...] | None = None

    def push_one(self, stamp_ns: int, values: tuple[float, ...], *, restart: bool = False) -> None:
        """One row (len ``columns`` floats) at ``stamp_ns``: :meth:`push` of one row, in plain floats (the same
        IEEE operations in the same order, so the same bits) for the live one-sample path."""
        last = self._last
        if not self.period_ns or last is None or restart:
            self.push(np.array([stamp_ns], np.int64), np.array([values], np.float64), restart=restart)
            return
        self.frontier_ns = stamp_ns
        period, k = self.period_ns, self._next_k
        if k * period <= stamp_ns:
            t_prev, a = last
            span = float(stamp_ns - t_prev)
            start, rate = self._derivative_from, 1e9 / period
            while k * period <= stamp_ns:
                w = float(k * period - t_prev)
                row = [x + w * ((y - x) / span) for x, y in zip(a, values, strict=True)]
                if start is not None:
                    omega = tuple(row[start:])
                    before = self._last_omega if self._last_omega is not None else omega
                    row[start:] = [(now - then) * rate for now, then in zip(omega, before, strict=True)]
                    self._last_omega = omega
                self._one.append((k, row))
                k += 1
            self._next_k = k
        self._last = (stamp_ns, values)

    def push(self, stamps_ns: np.ndarray, values: np.ndarray, *, restart: bool = False) -> None:
        """Rows (n, columns) at stamps (n,) int64 ns, increasing; ``restart``: the first starts a new segment."""
        if stamps_ns.shape[0] == 0:
            return
        self.frontier_ns = int(stamps_ns[-1])
        if not self.period_ns:
            if restart:
                self._estimate = []
            self._estimate.extend(stamps_ns[: RATE_ESTIMATE_INTERVALS + 1 - len(self._estimate)].tolist())
            self._waiting.append((stamps_ns, values, restart))
            if len(self._estimate) <= RATE_ESTIMATE_INTERVALS:
                return
            self.period_ns = max(1, int(round(float(np.median(np.diff(np.array(self._estimate, np.int64)))))))
            waiting, self._waiting = self._waiting, []
            for stamps, rows, again in waiting:
                self._interpolate(stamps, rows, again)
            return
        self._interpolate(stamps_ns, values, restart)

    def _interpolate(self, stamps: np.ndarray, values: np.ndarray, restart: bool) -> None:
        period = self.period_ns
        self._join_one()
        if restart and self._last is not None:
            self._restart(int(stamps[0]))
        if self._last is None:
            t0 = int(stamps[0])
            k0 = -(-t0 // period)  # the first grid point at or after the segment's first stamp
            self._segment_ks.append(k0)
            self._next_k = k0
            if k0 * period == t0:
                self._add(np.array([k0], np.int64), values[:1].copy())
                self._next_k = k0 + 1
            self._last = (t0, tuple(values[0].tolist()))
            stamps, values = stamps[1:], values[1:]
            if stamps.shape[0] == 0:
                return
        t_prev, v_prev = self._last
        last_k = int(stamps[-1]) // period
        if last_k >= self._next_k:
            ks = np.arange(self._next_k, last_k + 1, dtype=np.int64)
            tk = ks * period
            times = np.concatenate((np.array([t_prev], np.int64), stamps))
            rows = np.vstack((np.asarray(v_prev, np.float64)[None, :], values))
            j = np.searchsorted(times, tk, side="left")  # the interval (t[j-1], t[j]] holding each grid point
            a, b = rows[j - 1], rows[j]
            span = (times[j] - times[j - 1]).astype(np.float64)[:, None]
            w = (tk - times[j - 1]).astype(np.float64)[:, None]
            self._add(ks, a + w * ((b - a) / span))
            self._next_k = last_k + 1
        self._last = (int(stamps[-1]), tuple(values[-1].tolist()))

    def _add(self, ks: np.ndarray, rows: np.ndarray) -> None:
        start = self._derivative_from
        if start is not None:
            omega = rows[:, start:].copy()
            before = np.asarray(self._last_omega)[None, :] if self._last_omega is not None else omega[:1]  # 1st: 0
            rows[:, start:] = np.diff(omega, axis=0, prepend=before) * (1e9 / self.period_ns)
            self._last_omega = tuple(omega[-1].tolist())
        self._ks.append(ks)
        self._rows.append(rows)

    def _restart(self, stamp_ns: int) -> None:
        """A new segment from ``stamp_ns``: rows at or after it not yet taken belong to the old stream (stamps
        went back) and are dropped."""
        self._new_segment()
        ks, rows = self._joined()
        if ks.size and int(ks[-1]) * self.period_ns >= stamp_ns:
            keep = ks * self.period_ns < stamp_ns
            self._ks, self._rows = [ks[keep]], [rows[keep]]
            self._segment_ks = [k for k in self._segment_ks if k * self.period_ns < stamp_ns]

    def _join_one(self) -> None:
        if self._one:
            self._ks.append(np.fromiter((k for k, _ in self._one), np.int64, len(self._one)))
            self._rows.append(np.array([row for _, row in self._one], np.float64))
            self._one = []

    def _joined(self) -> tuple[np.ndarray, np.ndarray]:
        self._join_one()
        if len(self._ks) != 1:
            self._ks = [np.concatenate(self._ks)] if self._ks else [np.empty(0, np.int64)]
            self._rows = [np.concatenate(self._rows)] if self._rows else [np.empty((0, self.columns))]
        return self._ks[0], self._rows[0]

    def first_ns(self) -> int | None:
        """The time of the first grid row not yet taken (None: none)."""
        ks, _ = self._joined()
        return int(ks[0]) * self.period_ns if ks.size else None

    def take(self, start_ns: int, end_ns: int) -> GridRows | None:
        """The rows in ``[start_ns, end_ns)`` (earlier ones are late: dropped), or None when there are none."""
        ks, rows = self._joined()
        if not ks.size:
            return None
        times = ks * self.period_ns
        begin = int(np.searchsorted(times, start_ns, side="left"))
        stop = int(np.searchsorted(times, end_ns, side="left"))
        block_ks, block_rows = ks[begin:stop], rows[begin:stop]
        self._ks, self._rows = [ks[stop:]], [rows[stop:]]
        starts = [k for k in self._segment_ks if k * self.period_ns < end_ns]
        self._segment_ks = self._segment_ks[len(starts):]
        if block_ks.size == 0:
            return None
        inside = [k for k in starts if k > int(block_ks[0])]
        new_segment = bool(inside) or int(block_ks[0]) in starts
        if inside:  # a segment starts inside the block: the old one's rows before it are dropped
            keep = block_ks >= inside[-1]
            block_ks, block_rows = block_ks[keep], block_rows[keep]
        return GridRows(int(block_ks[0]), block_rows, new_segment)

    def reset(self) -> None:
        """Forget every row and the segment (the reset service); the period stays once known."""
        self._new_segment()
        self._waiting, self._estimate = [], []
        self._ks, self._rows, self._segment_ks, self._one = [], [], [], []
        self.frontier_ns = None
