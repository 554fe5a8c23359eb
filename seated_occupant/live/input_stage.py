"""The live pipeline's input stage: the rules every floor sample passes before the model sees it. No ROS.

Every extra sensor (``seat_imu`` ...) passes the same rules through an input stage of its own, with its own
settings (:class:`~seated_occupant.live.parameters.SensorInput`: kind and mounting), counts and a ``label``
that names it in its events; a sample may carry a *rider* (its angular vector) that is held, dropped and
admitted with it.

One implementation for one sample (:meth:`InputStage.take`) and for the clean runs of a chunk
(:meth:`InputStage.columns`, :meth:`InputStage.continues`, :meth:`InputStage.to_floor`,
:meth:`InputStage.advance`), so chunked and one-at-a-time input give the same samples. The rules, in order:

1. **Values**: every axis finite and within :data:`~seated_occupant.limits.MAX_ACCELERATION_MPS2`, else
   dropped (``dropped_non_finite``, ``dropped_out_of_range``).
2. **Stamp**: a zero stamp (an unset header) takes the receive time (one WARN, then counted in
   ``zero_stamps``), and is dropped without one; a negative stamp is dropped (both ``dropped_no_stamp``).
3. **Timeline**: no single sample decides it. A sample *continues* the accepted stream when
   ``0 < stamp - last <= max_gap_s``; it is used at once (the normal case holds and delays nothing). Any
   other sample (behind, a duplicate, or more than ``max_gap_s`` ahead) is held as a *candidate*.
   Candidates that continue each other (the same rule) accumulate, and ``stream_restart_samples`` (K)
   of them restart the stream at the first of them, which are then used in order: the pipeline restarts
   the occupant, the running r.m.s. and the STH window there, as after a long gap, and the doses carry
   on. A sample that continues the accepted stream while candidates are held drops them as outliers
   (``dropped_backwards``, ``dropped_duplicate`` or ``dropped_ahead``, by where they lay; one WARN event
   per drop unless they were duplicates); a sample that continues neither takes their place as the first
   candidate. So a lone wrong stamp, ahead or behind (also a zero stamp whose receive time is on another
   clock than the stream), is dropped, while a sensor that paused, a jump of the clock, a looped or a
   repeated replay restart the stream after K samples, none of them lost. The first sample after the
   start or a reset starts the stream.
4. **Frame**: rotated from the sensor to the seat-floor frame (``R = Rz(yaw) Ry(pitch) Rx(roll)``) and, for
   specific force, gravity subtracted along the floor's vertical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from seated_occupant.errors import InputSignalError
from seated_occupant.limits import MAX_ACCELERATION_MPS2
from seated_occupant.live.drops import Dropped, DropReason
from seated_occupant.live.outputs import EventKind, EventLevel, PipelineEvent

if TYPE_CHECKING:
    from seated_occupant.live.parameters import LiveSettings, SensorInput

__all__ = ["Admitted", "InputCounts", "InputStage"]


@dataclass
class InputCounts:
    """Counts of the input stage (cumulative), and ``held``: the candidates held now."""

    received: int = 0
    dropped_non_finite: int = 0
    dropped_out_of_range: int = 0
    dropped_backwards: int = 0
    dropped_ahead: int = 0
    dropped_duplicate: int = 0
    dropped_no_stamp: int = 0  # zero stamp without a receive time, or a negative stamp
    dropped_undecodable: int = 0  # messages that could not be read (counted by the node's decoder)
    zero_stamps: int = 0  # zero stamps replaced by the receive time
    held: int = 0

    def drops(self) -> Dropped:
        """The samples dropped so far, by reason."""
        return Dropped(*(int(getattr(self, reason.count_name)) for reason in DropReason))


class Admitted(NamedTuple):
    """A sample to use: stamp (ns), seat-floor x, y, z (m/s^2, gravity removed for specific force), the
    interval since the previous used sample (ns; None at the first), and whether it restarts the stream
    (its interval is then the jump: more than max_gap_s ahead, or zero or less), and the rider it came with."""

    stamp_ns: int
    x: float
    y: float
    z: float
    interval_ns: int | None
    restart: bool
    rider: object = None


class InputStage:
    """The input rules of the module docstring, for one sensor; counts go to ``counts``.

    ``source``: the sensor's kind and mounting (None: the floor's ``input_kind`` and ``mounting_*``);
    ``label``: what its events and errors call it (empty: the floor, whose texts name no sensor)."""

    def __init__(self, settings: LiveSettings, gravity: float, counts: InputCounts, *,
                 source: SensorInput | None = None, label: str = "") -> None:
        self.counts = counts
        self.last_ns: int | None = None  # the accepted stream's last stamp
        self._max_gap_ns = int(round(settings.max_gap_s * 1e9))
        self._restart_samples = settings.stream_restart_samples
        self._gravity = gravity
        self._label = f"{label}: " if label else ""
        self._name = label or "floor"
        if source is None:
            kind, r = settings.input_kind, _rotation(settings.mounting_roll, settings.mounting_pitch,
                                                     settings.mounting_yaw)
        else:
            kind, r = source.input_kind, _rotation(source.roll, source.pitch, source.yaw)
        self._specific_force = kind == "specific_force"
        self._r = r
        self._rows = tuple(tuple(float(v) for v in row) for row in r)
        self._held: list[tuple[int, float, float, float, object]] = []  # candidates: stamp, sensor x, y, z, rider
        self._warned_zero = False

    @property
    def rotation(self) -> np.ndarray:
        """R (3, 3): sensor-frame vectors to the seat-floor frame (the angular vectors turn with it too)."""
        return self._r

    @property
    def rotation_rows(self) -> tuple[tuple[float, ...], ...]:
        """:attr:`rotation`'s rows as plain floats (the one-sample path)."""
        return self._rows

    # ---- one sample ---------------------------------------------------------------------------------------

    def take(self, stamp: int, ax: float, ay: float, az: float, receive_ns: int | None,
             events: list[PipelineEvent], rider: object = None) -> tuple[Admitted, ...]:
        """The samples to use now: this one (the normal case), none (dropped or held) or, when this one
        completes K candidates, all of them in order (the first restarts the stream)."""
        counts = self.counts
        counts.received += 1
        if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(az)):
            counts.dropped_non_finite += 1
            return ()
        if max(abs(ax), abs(ay), abs(az)) > MAX_ACCELERATION_MPS2:
            counts.dropped_out_of_range += 1
            return ()
        if stamp <= 0:
            if stamp < 0 or receive_ns is None or receive_ns <= 0:
                counts.dropped_no_stamp += 1
                return ()
            stamp = int(receive_ns)
            counts.zero_stamps += 1
            if not self._warned_zero:
                self._warned_zero = True
                events.append(PipelineEvent(EventLevel.WARN, f"{self._label}input stamp of zero (unset header): "
                                            "using the receive time instead; further ones are only counted", stamp,
                                            EventKind.ZERO_STAMP))
        last = self.last_ns
        if last is None:
            self.last_ns = stamp
            return (self._admit(stamp, ax, ay, az, None, False, rider),)
        interval = stamp - last
        if 0 < interval <= self._max_gap_ns:
            if self._held:
                self._drop_held(events)
            self.last_ns = stamp
            return (self._admit(stamp, ax, ay, az, interval, False, rider),)
        return self._hold(stamp, ax, ay, az, events, rider)

    def _admit(self, stamp: int, ax: float, ay: float, az: float, interval: int | None,
               restart: bool, rider: object) -> Admitted:
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = self._rows
        fz = r20 * ax + r21 * ay + r22 * az
        if self._specific_force:
            fz -= self._gravity
        return Admitted(stamp, r00 * ax + r01 * ay + r02 * az, r10 * ax + r11 * ay + r12 * az, fz, interval,
                        restart, rider)

    def _hold(self, stamp: int, ax: float, ay: float, az: float,
              events: list[PipelineEvent], rider: object) -> tuple[Admitted, ...]:
        held = self._held
        if held and not 0 < stamp - held[-1][0] <= self._max_gap_ns:
            self._drop_held(events)
        held.append((stamp, ax, ay, az, rider))
        if len(held) < self._restart_samples:
            self.counts.held = len(held)
            return ()
        assert self.last_ns is not None
        previous = self.last_ns
        out = []
        for k, (s, x, y, z, carried) in enumerate(held):
            out.append(self._admit(s, x, y, z, s - previous, k == 0, carried))
            previous = s
        self.last_ns = previous
        held.clear()
        self.counts.held = 0
        return tuple(out)

    def _drop_held(self, events: list[PipelineEvent] | None) -> None:
        """Drop the candidates as outliers, counted by where they lay against the accepted stream."""
        held, last, counts = self._held, self.last_ns, self.counts
        assert last is not None
        ahead = sum(1 for s, *_ in held if s > last)
        behind = sum(1 for s, *_ in held if s < last)
        counts.dropped_ahead += ahead
        counts.dropped_backwards += behind
        counts.dropped_duplicate += len(held) - ahead - behind
        if events is not None and (ahead or behind):
            offset = (held[0][0] - last) / 1e9
            events.append(PipelineEvent(
                EventLevel.WARN, f"{self._label}input stamp outlier: dropped {len(held)} sample(s) from stamp "
                f"{held[0][0]} ({offset:+.6g} s from the stream), which fewer than stream_restart_samples "
                f"({self._restart_samples}) samples continued", last, EventKind.STAMP_OUTLIER))
        held.clear()
        counts.held = 0

    def reset(self) -> None:
        """Forget the stream (the next sample starts one); held candidates are dropped, without an event."""
        if self._held:
            self._drop_held(None)
        self.last_ns = None

    # ---- columns ----------------------------------------------------------------------------------------

    def columns(self, stamps_ns: np.ndarray, accel: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A chunk's stamps as (n,) int64 and samples as (n, 3) float64 (InputSignalError when they do not
        pair up or the stamps are not integer ns), with :meth:`clean_runs` of them."""
        stamps = np.asarray(stamps_ns).reshape(-1)
        samples = np.asarray(accel, dtype=np.float64).reshape(-1, 3)
        if samples.shape[0] != stamps.shape[0]:
            raise InputSignalError(f"{self._name} samples: {stamps.shape[0]} stamps but {samples.shape[0]} samples")
        if not np.issubdtype(stamps.dtype, np.integer):
            raise InputSignalError(f"{self._name} samples: stamps must be integer nanoseconds, got dtype "
                                   f"{stamps.dtype}")
        stamps = stamps.astype(np.int64, copy=False)
        return (stamps, samples, *self.clean_runs(stamps, samples))

    def clean_runs(self, stamps: np.ndarray, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For stamps (n,) int64 and sensor samples (n, 3): whether each passes rules 1-2 without help (no
        zero or negative stamp), and the indices where a run of such samples, each continuing the one
        before, breaks (ascending; always holds 0)."""
        n = stamps.shape[0]
        good = np.isfinite(samples).all(axis=1) & (np.abs(samples).max(axis=1, initial=0.0) <= MAX_ACCELERATION_MPS2)
        good &= stamps > 0
        step = np.diff(stamps)
        follows = np.zeros(n, dtype=bool)  # sample k continues a clean run from sample k - 1
        follows[1:] = good[1:] & good[:-1] & (step > 0) & (step <= self._max_gap_ns)
        return good, np.flatnonzero(~follows)

    def continues(self, stamp: int) -> bool:
        """Whether a clean sample at ``stamp`` is used at once (no candidates held, and it continues)."""
        last = self.last_ns
        return not self._held and last is not None and 0 < stamp - last <= self._max_gap_ns

    def to_floor(self, accel: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sensor samples (m, 3) in the seat-floor frame, x, y, z (m,) each: the arithmetic of :meth:`take`."""
        r = self._r
        ax, ay, az = accel[:, 0], accel[:, 1], accel[:, 2]
        fz = r[2, 0] * ax + r[2, 1] * ay + r[2, 2] * az
        return (r[0, 0] * ax + r[0, 1] * ay + r[0, 2] * az, r[1, 0] * ax + r[1, 1] * ay + r[1, 2] * az,
                fz - self._gravity if self._specific_force else fz)

    def advance(self, count: int, last_stamp: int) -> None:
        """``count`` clean samples that each continued the stream were used, the last at ``last_stamp``."""
        self.counts.received += count
        self.last_ns = last_stamp


def _rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R (3, 3) taking sensor-frame vectors to the seat-floor frame: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])
