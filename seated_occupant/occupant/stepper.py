"""Offline and streaming simulation of the occupant driven by seat-floor motion.

Both paths run the same compiled kernel (:mod:`seated_occupant.occupant.integration`), so feeding a
record sample by sample, in chunks or whole gives the same numbers.

* :class:`OccupantStepper` is fed floor samples with their time stamps (irregular spacing allowed) and
  returns the occupant's response at each stamp. Input is either an IMU's vertical specific force (gravity
  along the configured vertical is subtracted, REP-145: an IMU at rest reads +g upwards) or an
  acceleration with gravity already removed. The acceleration is high-passed (third-order Butterworth,
  default 0.1 Hz) before it is integrated to base displacement, so a sensor bias cannot carry the
  occupant away; :meth:`OccupantStepper.reset` returns to the static equilibrium.
* :func:`simulate_base_acceleration` and :func:`simulate_base_displacement` integrate whole records.

Between samples the input is linear in time (first-order hold); the internal step is at most
``max_step_s`` (1 ms). The hold is a low-pass of its own: relative to the sampled values, a component at
frequency f reaches the model scaled by sinc^2(f / sample rate), 0.88 at 20 Hz from a 100 Hz IMU and
0.9987 from a 1 kHz one; estimate transmissibilities from the ``base_accel`` output with that in mind.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, cast

import numpy as np

from seated_occupant import _checks
from seated_occupant.errors import DivergenceError, InputSignalError, ParameterError
from seated_occupant.occupant import integration as kernel
from seated_occupant.occupant.integration import (
    COLUMN,
    DRIVER_ACCELERATION,
    DRIVER_DISPLACEMENT,
    N_OUTPUTS,
    N_STATE,
    OUTPUT_COLUMNS,
    butterworth3_coefficients,
)
from seated_occupant.occupant.linear import linearize
from seated_occupant.occupant.outputs import COORDINATE_NAMES

if TYPE_CHECKING:
    from seated_occupant.occupant.model import OccupantModel

__all__ = [
    "DisplacementStepper",
    "InputKind",
    "OccupantStepper",
    "Response",
    "StepperSettings",
    "simulate_base_acceleration",
    "simulate_base_displacement",
]

#: A translation (m) or rotation (rad) this far from equilibrium means the simulation has diverged.
DIVERGENCE_TRANSLATION_M = 0.5
DIVERGENCE_ROTATION_RAD = 1.0


class InputKind(str, Enum):
    """What a floor sample measures (vertical component, m/s^2)."""

    #: Specific force of an IMU (reads +g at rest); gravity is subtracted.
    SPECIFIC_FORCE = "specific_force"
    #: Kinematic acceleration (gravity already removed).
    ACCELERATION = "acceleration"


@dataclass(frozen=True, kw_only=True)
class StepperSettings:
    """Integration and input-conditioning settings (keyword-only).

    Attributes:
        input_kind: what the samples measure.
        highpass_hz: corner of the third-order Butterworth high-pass applied to the acceleration before
            it is integrated to base displacement; 0 disables it (plain double integration drifts with bias).
        max_step_s: longest internal step, s.
        max_gap_s: a sample interval longer than this is an input error (reset and restart instead).
    """

    input_kind: InputKind = InputKind.ACCELERATION
    highpass_hz: float = 0.1
    max_step_s: float = 1e-3
    max_gap_s: float = 1.0

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "input_kind", InputKind(self.input_kind))
        except ValueError:
            allowed = ", ".join(repr(k.value) for k in InputKind)
            msg = f"stepper setting 'input_kind': value {self.input_kind!r} is not allowed; expected one of {allowed}"
            raise ParameterError(msg) from None
        checks = (("highpass_hz", self.highpass_hz, 0.0, 0.45), ("max_step_s", self.max_step_s, 1e-5, 5e-3),
                  ("max_gap_s", self.max_gap_s, 1e-4, 3600.0))
        for name, value, low, high in checks:
            object.__setattr__(self, name, _checks.within(f"stepper setting {name!r}", value, low=low, high=high,
                                                          unit=name.rsplit("_", 1)[1]))


@dataclass(frozen=True)
class Response:
    """Occupant response at each input stamp.

    Attributes:
        stamps: (n,) s.
        table: (n, len(OUTPUT_COLUMNS)) SI values; see :data:`OUTPUT_COLUMNS` and :meth:`__getitem__`.
    """

    stamps: np.ndarray
    table: np.ndarray
    columns: tuple[str, ...] = field(default=OUTPUT_COLUMNS)

    def __getitem__(self, name: str) -> np.ndarray:
        """One output column by name, e.g. ``response["head_vertical_accel"]`` (m/s^2)."""
        try:
            return self.table[:, COLUMN[name]]
        except KeyError:
            msg = f"occupant response: no output {name!r}; outputs are {', '.join(OUTPUT_COLUMNS)}"
            raise KeyError(msg) from None

    @property
    def head_vertical_accel(self) -> np.ndarray:
        """Head centre-of-mass vertical acceleration (n,), m/s^2."""
        return self["head_vertical_accel"]

    @property
    def q(self) -> np.ndarray:
        """Generalised coordinates (n, 5), m and rad."""
        return self.table[:, [COLUMN[name] for name in COORDINATE_NAMES]]

    @property
    def seat_contact(self) -> np.ndarray:
        """Seat-pan contact flags (n, 2)."""
        return self.table[:, [COLUMN["seat_1_contact"], COLUMN["seat_2_contact"]]] > 0.5

    def __len__(self) -> int:
        return int(self.stamps.shape[0])


def _jacobian(model: OccupantModel, driver: int, hp: np.ndarray) -> np.ndarray:
    """Jacobian (13, 13) of the state equation at the static equilibrium."""
    lin = linearize(model)
    m_inv = np.linalg.inv(lin.mass)
    jac = np.zeros((N_STATE, N_STATE))
    jac[0:5, 5:10] = np.eye(5)
    jac[5:10, 0:5] = -m_inv @ lin.stiffness
    jac[5:10, 5:10] = -m_inv @ lin.damping
    if driver == DRIVER_ACCELERATION:
        jac[5:10, 11] = m_inv @ lin.base_stiffness
        jac[5:10, 12] = m_inv @ lin.base_damping
        jac[10, 11] = 1.0
        jac[11, 12] = 1.0
        jac[12, 10:13] = -hp
    # The kernel's block solve relies on this structure (see integration._solve_w).
    assert not jac[0:5, 0:5].any() and not jac[0:5, 10:].any() and not jac[10:, 0:10].any()
    return jac


def _as_float_array(name: str, values: object) -> np.ndarray:
    arr = _checks.as_float_array(name, values)
    if arr.ndim != 1:
        msg = f"{name}: shape {arr.shape}, expected a one-dimensional array of samples"
        raise InputSignalError(msg)
    _checks.finite_samples(name, arr)
    return arr


class _Integrator:
    """State and cached matrices shared by the streaming and offline paths."""

    def __init__(self, model: OccupantModel, driver: int, settings: StepperSettings) -> None:
        self.model = model
        self.driver = driver
        self.settings = settings
        self.hp = butterworth3_coefficients(settings.highpass_hz) if driver == DRIVER_ACCELERATION else np.zeros(3)
        self.jac = _jacobian(model, driver, self.hp)
        self.w_inv = np.empty((N_STATE, N_STATE))
        self.cache = np.array([-1.0, 0.0])
        self.y_ref = np.zeros(N_STATE)
        self.y_ref[0:5] = model.equilibrium.q
        self._one_stamp = np.empty(1)
        self._one_input = np.zeros((1, 2))
        self.reset()

    def reset(self) -> None:
        self.y = self.y_ref.copy()
        self.dy = np.zeros(N_STATE)  # derivative at (y, u_prev); set by the first sample
        self.t_prev: float | None = None
        self.u_prev = np.zeros(2)

    def first(self, stamp: float, u: np.ndarray) -> np.ndarray:
        self.t_prev = stamp
        self.u_prev[:] = u
        row = np.empty(N_OUTPUTS)
        self._check((kernel.outputs_at(self.y, self.driver, self.u_prev, self.model.packed, self.hp, row, self.dy), 0),
                    np.array([stamp]), 0)
        return row

    def run(self, stamps: np.ndarray, inputs: np.ndarray, what: str) -> np.ndarray:
        """Advance through samples (n,) / (n, 2); returns the (n, N_OUTPUTS) output table.

        On any error the chunk is not taken in: the state is what it was before the call.
        """
        saved = (self.y.copy(), self.dy.copy(), self.t_prev, self.u_prev.copy())
        try:
            return self._run(stamps, inputs, what)
        except Exception:
            self.y[:], self.dy[:], self.t_prev, self.u_prev[:] = saved
            raise

    def run_one(self, stamp: float, u0: float, what: str) -> np.ndarray:
        """Advance to one sample (input ``(u0, 0)``); returns its output row. Scalar checks only: the
        chunk path's array bookkeeping would cost more than the integration itself."""
        if self.t_prev is None:
            return self.first(stamp, np.array([u0, 0.0]))
        dt = stamp - self.t_prev
        if not 0.0 < dt <= self.settings.max_gap_s:
            self._interval_error(what, "", stamp, self.t_prev)
        row = np.empty((1, N_OUTPUTS))
        self._one_stamp[0] = stamp
        self._one_input[0, 0] = u0
        self._check(kernel.run_samples(
            self.y, self.dy, self.driver, self.t_prev, self.u_prev, self._one_stamp, self._one_input,
            self.settings.max_step_s, self.model.packed, self.hp, self.jac, self.w_inv, self.cache, self.y_ref,
            DIVERGENCE_TRANSLATION_M, DIVERGENCE_ROTATION_RAD, row), self._one_stamp, 0)
        self.t_prev = stamp
        return cast("np.ndarray", row[0])

    def _interval_error(self, what: str, index: str, stamp: float, before: float) -> None:
        """Raise the error for a sample interval that is not positive or is longer than ``max_gap_s``."""
        if not stamp > before:
            msg = f"{what} stamps: sample {index}at {stamp!r} s does not follow {before!r} s; stamps must increase"
        else:
            msg = (f"{what} stamps: gap of {stamp - before:.6g} s before sample {index}at {stamp!r} s exceeds "
                   f"max_gap_s {self.settings.max_gap_s:g} s; reset the stepper to restart")
        raise InputSignalError(msg)

    @staticmethod
    def _check(result: tuple[int, int], stamps: np.ndarray, start: int) -> None:
        status, done = result
        if status != kernel.STATUS_OK:
            i = start + int(done)
            reason = {kernel.STATUS_NONFINITE: "became non-finite",
                      kernel.STATUS_DIVERGED: "left the physical range (0.5 m / 1 rad from equilibrium)",
                      kernel.STATUS_SINGULAR: "reached a singular configuration"}[int(status)]
            msg = f"occupant simulation: state {reason} while integrating to sample {i} at t = {float(stamps[i])!r} s"
            raise DivergenceError(msg)

    def _run(self, stamps: np.ndarray, inputs: np.ndarray, what: str) -> np.ndarray:
        n = stamps.shape[0]
        out = np.empty((n, N_OUTPUTS))
        if n == 0:
            return out
        start = 0
        t_prev = self.t_prev
        if t_prev is None:
            out[0] = self.first(float(stamps[0]), inputs[0])
            start, t_prev = 1, float(stamps[0])
        previous = np.concatenate(([t_prev], stamps[start:-1])) if n > start else np.empty(0)
        intervals = stamps[start:] - previous
        bad = np.flatnonzero(~((intervals > 0.0) & (intervals <= self.settings.max_gap_s)))
        if bad.size:
            i = start + int(bad[0])
            self._interval_error(what, f"{i} ", float(stamps[i]), float(t_prev if i == start else stamps[i - 1]))
        self._check(kernel.run_samples(
            self.y, self.dy, self.driver, float(t_prev), self.u_prev, stamps[start:], inputs[start:],
            self.settings.max_step_s, self.model.packed, self.hp, self.jac, self.w_inv, self.cache, self.y_ref,
            DIVERGENCE_TRANSLATION_M, DIVERGENCE_ROTATION_RAD, out[start:]), stamps, start)
        self.t_prev = float(stamps[-1])
        return out


class OccupantStepper:
    """Streaming simulator fed seat-floor vertical samples with time stamps.

    Example::

        stepper = OccupantStepper(build_model(), settings=StepperSettings(input_kind="specific_force"))
        row = stepper.push(t, imu_z)             # one sample -> output row (see OUTPUT_COLUMNS)
        response = stepper.push_many(ts, zs)     # a chunk -> Response
    """

    def __init__(self, model: OccupantModel, *, settings: StepperSettings | None = None) -> None:
        self.settings = StepperSettings() if settings is None else settings
        self._integrator = _Integrator(model, DRIVER_ACCELERATION, self.settings)
        self._gravity = model.params.gravity if self.settings.input_kind is InputKind.SPECIFIC_FORCE else 0.0

    @property
    def model(self) -> OccupantModel:
        """The occupant being simulated."""
        return self._integrator.model

    @property
    def last_stamp(self) -> float | None:
        """Stamp of the last sample taken, s (None before the first or after a reset)."""
        return self._integrator.t_prev

    @property
    def state(self) -> np.ndarray:
        """Copy of the 13-element state (q, q', base-filter states)."""
        return cast("np.ndarray", self._integrator.y.copy())

    def reset(self) -> None:
        """Return to the static equilibrium; the next sample starts a new record."""
        self._integrator.reset()

    def push(self, stamp_s: float, vertical: float) -> np.ndarray:
        """Take one sample; return its output row (N_OUTPUTS,), see :data:`OUTPUT_COLUMNS`."""
        stamp_s = _checks.number("floor acceleration stamp", stamp_s, unit="s", error=InputSignalError)
        vertical = _checks.number(f"floor vertical acceleration at {stamp_s!r} s", vertical, unit="m/s^2",
                                  error=InputSignalError)
        return self._integrator.run_one(float(stamp_s), float(vertical) - self._gravity, "floor acceleration")

    def push_many(self, stamps_s: np.ndarray, vertical: np.ndarray) -> Response:
        """Take a chunk of samples (n,) and (n,); return the response at each stamp."""
        stamps = _as_float_array("floor acceleration stamps", stamps_s)
        values = _as_float_array("floor vertical acceleration", vertical)
        if stamps.shape != values.shape:
            msg = f"floor acceleration: {stamps.size} stamps but {values.size} samples"
            raise InputSignalError(msg)
        inputs = np.zeros((values.size, 2))
        inputs[:, 0] = values - self._gravity
        return Response(stamps=stamps, table=self._integrator.run(stamps, inputs, "floor acceleration"))


def simulate_base_acceleration(model: OccupantModel, stamps_s: np.ndarray, vertical: np.ndarray, *,
                               settings: StepperSettings | None = None) -> Response:
    """Integrate a whole floor-acceleration record (n,) from the static equilibrium; same as streaming."""
    if np.size(stamps_s) == 0:
        msg = "floor acceleration: the record is empty"
        raise InputSignalError(msg)
    return OccupantStepper(model, settings=settings).push_many(stamps_s, vertical)


def simulate_base_displacement(model: OccupantModel, stamps_s: np.ndarray, displacement_m: np.ndarray,
                               velocity_m_s: np.ndarray, *, max_step_s: float = 1e-3) -> Response:
    """Integrate a floor displacement (n,) m and velocity (n,) m/s record from the static equilibrium.

    Both are taken as linear in time between samples; give them consistent (e.g. sampled from one
    analytic motion). The record should start at rest at zb = 0 for a smooth start.
    """
    settings = StepperSettings(max_step_s=max_step_s)
    stamps = _as_float_array("floor displacement stamps", stamps_s)
    zb = _as_float_array("floor displacement", displacement_m)
    zbd = _as_float_array("floor velocity", velocity_m_s)
    if not (stamps.shape == zb.shape == zbd.shape) or stamps.size == 0:
        msg = f"floor displacement: {stamps.size} stamps, {zb.size} displacements, {zbd.size} velocities"
        raise InputSignalError(msg)
    integrator = _Integrator(model, DRIVER_DISPLACEMENT, settings)
    inputs = np.column_stack([zb, zbd])
    return Response(stamps=stamps, table=integrator.run(stamps, inputs, "floor displacement"))


class DisplacementStepper:
    """Streaming counterpart of :func:`simulate_base_displacement`: the state carries from chunk to chunk.

    Long records (a stepped sine of hours of simulated time) can be integrated piece by piece without
    holding the whole output table in memory; the result equals one call on the whole record.
    """

    def __init__(self, model: OccupantModel, *, max_step_s: float = 1e-3) -> None:
        self._integrator = _Integrator(model, DRIVER_DISPLACEMENT, StepperSettings(max_step_s=max_step_s))

    def push_many(self, stamps_s: np.ndarray, displacement_m: np.ndarray, velocity_m_s: np.ndarray) -> Response:
        """Advance through floor displacement (n,) m and velocity (n,) m/s samples; their response."""
        stamps = _as_float_array("floor displacement stamps", stamps_s)
        zb = _as_float_array("floor displacement", displacement_m)
        zbd = _as_float_array("floor velocity", velocity_m_s)
        if not (stamps.shape == zb.shape == zbd.shape):
            msg = f"floor displacement: {stamps.size} stamps, {zb.size} displacements, {zbd.size} velocities"
            raise InputSignalError(msg)
        table = self._integrator.run(stamps, np.column_stack([zb, zbd]), "floor displacement")
        return Response(stamps=stamps, table=table)
