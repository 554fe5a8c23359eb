"""The live pipeline's settings: one table drives the node's ROS parameters, their validation and the docs.

:data:`PARAMETER_TABLE` lists every setting of the occupant node once: its type, default, unit, range or
choices, whether it may change at run time, and what it means. From it come

* :class:`LiveSettings`, the frozen, validated settings of :class:`~seated_occupant.live.pipeline.LivePipeline`
  (:meth:`LiveSettings.from_mapping`, :meth:`LiveSettings.replace`);
* the node's ``declare_parameter`` calls and descriptors (``seated_occupant.ros.node``);
* ``config/occupant_node.yaml`` and the parameter table of docs/ros_interface.md (tests keep both equal to it).

No ROS import here: the offline bag processor uses the same settings.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant import _checks
from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.comfort.spinal_risk import SpinalOccupant
    from seated_occupant.comfort.transmissibility import TransmissibilitySettings
    from seated_occupant.live.sensors import Sensor

__all__ = [
    "PARAMETERS",
    "PARAMETER_TABLE",
    "LiveSettings",
    "ParameterSpec",
    "ParameterType",
    "SensorInput",
    "markdown_table",
    "yaml_defaults",
]


class ParameterType(str, Enum):
    """ROS parameter types used by the node."""

    BOOL = "bool"
    INTEGER = "integer"
    DOUBLE = "double"
    STRING = "string"


class ParameterSpec(NamedTuple):
    """One setting: name, type, default, unit, closed range or choices, run-time changeable, meaning."""

    name: str
    type: ParameterType
    default: Any
    unit: str
    low: float | None
    high: float | None
    choices: tuple[str, ...]
    runtime: bool
    description: str

    def check(self, value: object) -> Any:  # Any: parameter values of mixed types
        """``value`` converted to the setting's Python type, or ParameterError naming setting and value (in the
        message style of :mod:`seated_occupant._checks`)."""
        what = f"parameter {self.name!r}"
        if self.type is ParameterType.BOOL:
            if not isinstance(value, bool):
                raise _checks.refuse(what, value, "true or false", reason="is not a bool")
            return value
        if self.type is ParameterType.STRING:
            if not isinstance(value, str):
                raise _checks.refuse(what, value, "a string", reason="is not a string")
            if self.choices and value not in self.choices:
                raise _checks.refuse(what, value, f"one of {', '.join(self.choices)}", reason="is not allowed")
            return value
        integer = self.type is ParameterType.INTEGER
        expected = "an integer" if integer else "a finite number"
        if self.low is not None or self.high is not None:
            expected = f"{expected} in {self.range_text} {self.unit}".rstrip()
        number: float
        if isinstance(value, bool) or not isinstance(value, numbers.Integral if integer else numbers.Real):
            raise _checks.refuse(what, value, expected, reason=f"is not {'an integer' if integer else 'a number'}")
        number = int(value) if isinstance(value, numbers.Integral) and integer else float(value)
        if not math.isfinite(number) or (self.low is not None and number < self.low) or (
                self.high is not None and number > self.high):
            raise _checks.refuse(what, value, expected, unit=self.unit, reason="is out of range")
        return number

    @property
    def range_text(self) -> str:
        """The allowed values as text: ``[low, high]`` or the choices."""
        if self.choices:
            return ", ".join(c or '""' for c in self.choices)
        if self.low is None and self.high is None:
            return "any"
        return f"[{_num(self.low)}, {_num(self.high)}]"


def _num(value: float | None) -> str:
    return "-inf" if value is None else f"{value:g}"


# Any: parameter values of mixed types
def _p(name: str, kind: ParameterType, default: Any, unit: str, description: str, *, low: float | None = None,
       high: float | None = None, choices: tuple[str, ...] = (), runtime: bool = False) -> ParameterSpec:
    return ParameterSpec(name, kind, default, unit, low, high, choices, runtime, description)


_D, _I, _S = ParameterType.DOUBLE, ParameterType.INTEGER, ParameterType.STRING


def _sensor_rows(name: str, where: str) -> tuple[ParameterSpec, ...]:
    """The block of one extra sensor (seat, backrest, feet, head): its input type and kind, its mounting."""
    topic = f"{name}_imu"
    return (
        _p(f"{name}_input_type", _S, "", "", f"message type on `{topic}`, the sensor on {where}: imu "
           "(sensor_msgs/Imu: linear_acceleration, angular_velocity) or accel_stamped (geometry_msgs/AccelStamped: "
           "accel.linear, accel.angular); empty: not configured (not subscribed, costs nothing)",
           choices=("", "imu", "accel_stamped")),
        _p(f"{name}_input_kind", _S, "specific_force", "", f"what `{topic}` measures, as input_kind",
           choices=("specific_force", "acceleration")),
        _p(f"{name}_mounting_roll", _D, 0.0, "rad", f"roll of the `{topic}` sensor frame in the seat-floor frame",
           low=-math.pi, high=math.pi),
        _p(f"{name}_mounting_pitch", _D, 0.0, "rad", f"pitch of the `{topic}` sensor frame in the seat-floor frame",
           low=-math.pi / 2, high=math.pi / 2),
        _p(f"{name}_mounting_yaw", _D, 0.0, "rad", f"yaw of the `{topic}` sensor frame in the seat-floor frame",
           low=-math.pi, high=math.pi),
    )


#: Every setting of the occupant node and the live pipeline, in documentation order.
PARAMETER_TABLE: tuple[ParameterSpec, ...] = (
    _p("input_type", _S, "imu", "", "input message type on `imu`: sensor_msgs/Imu (its linear_acceleration) or "
       "geometry_msgs/AccelStamped (its accel.linear)", choices=("imu", "accel_stamped")),
    _p("input_kind", _S, "specific_force", "", "what the input measures: an IMU's specific force (REP-145: "
       "+9.81 on z when level at rest; gravity is subtracted along the rotated vertical) or kinematic "
       "acceleration", choices=("specific_force", "acceleration")),
    _p("sensor_location", _S, "seat_floor", "", "where the sensor sits: seat_floor (drives the occupant model; "
       "floor metrics) or seat_surface (seat metrics only, no model prediction)",
       choices=("seat_floor", "seat_surface")),
    _p("mounting_roll", _D, 0.0, "rad", "roll of the sensor frame in the seat-floor frame (x fore, y left, z up)",
       low=-math.pi, high=math.pi),
    _p("mounting_pitch", _D, 0.0, "rad", "pitch of the sensor frame in the seat-floor frame", low=-math.pi / 2,
       high=math.pi / 2),
    _p("mounting_yaw", _D, 0.0, "rad", "yaw of the sensor frame in the seat-floor frame", low=-math.pi, high=math.pi),
    _p("frame_id", _S, "seat_floor", "", "frame_id of every output message"),
    _p("occupant_file", _S, "", "", "occupant parameter YAML file, or a shipped occupant by name (bae_kang_2018, "
       "iso5982_mean); empty: bae_kang_2018, share/seated_occupant/config/occupant_bae_kang_2018.yaml"),
    _p("max_gap_s", _D, 0.1, "s", "a sample continues the input stream when its stamp is more than 0 and at most "
       "this after the last one (the gap is bridged by a first-order hold); a stream that restarts (see "
       "stream_restart_samples) restarts the occupant, the running r.m.s. and the STH window (doses carry on)",
       low=0.001, high=10.0),
    _p("stream_restart_samples", _I, 10, "samples", "a sample that does not continue the input stream (a stamp "
       "behind it, or more than max_gap_s ahead) is held; this many held samples that continue each other "
       "restart the stream at the first of them (a pause, a clock jump, a looped replay), fewer are dropped as "
       "outliers", low=2, high=1000),
    _p("highpass_hz", _D, 0.1, "Hz", "corner of the 3rd-order Butterworth high-pass before the model's double "
       "integration of the floor acceleration", low=0.01, high=0.45),
    _p("metrics_rate_hz", _D, 0.0, "Hz", "rate of the uniform grid the metrics and the STH run on; 0: the "
       "median rate of the first 64 input intervals", low=0.0, high=20000.0),
    _p("running_rms_method", _S, "linear", "", "ISO 2631-1 running r.m.s.: linear (Eq. 2) or exponential (Eq. 3), "
       "tau 1 s", choices=("linear", "exponential")),
    _p("sth_window_s", _D, 60.0, "s", "length of the sliding window of the live STH estimate", low=10.0,
       high=3600.0),
    _p("sth_resolution_hz", _D, 0.25, "Hz", "frequency resolution of the STH estimate (Welch segment = 1 / it)",
       low=0.05, high=2.0),
    _p("sth_band_low_hz", _D, 0.5, "Hz", "lower edge of the band searched for the STH peak", low=0.0, high=50.0),
    _p("sth_band_high_hz", _D, 20.0, "Hz", "upper edge of the band searched for the STH peak and published in the "
       "curves", low=1.0, high=100.0),
    _p("sth_coherence_threshold", _D, 0.8, "", "a bin counts for the STH peak when its coherence exceeds this",
       low=0.0, high=1.0),
    _p("processing_period_s", _D, 0.0, "s", "0: each input message is processed as it arrives (the lowest latency); "
       "> 0: a wall-clock timer takes what has queued on the inputs every this long and processes it as arrays, for "
       "less CPU at up to this much more latency (the input queue depth must hold rate x period messages)",
       low=0.0, high=0.5),
    _p("publish_every_n_samples", _I, 1, "samples", "publish joint states and head/trunk acceleration every Nth "
       "input sample", low=1, high=10000, runtime=True),
    _p("metrics_period_s", _D, 0.1, "s", "comfort metrics every this much input-stamp time", low=0.01, high=60.0,
       runtime=True),
    _p("sth_update_s", _D, 5.0, "s", "live STH estimate every this much input-stamp time", low=0.1, high=600.0,
       runtime=True),
    _p("marker_period_s", _D, 0.05, "s", "posture markers every this much input-stamp time", low=0.01, high=60.0,
       runtime=True),
    _p("daily_exposure_h", _D, 8.0, "h", "daily exposure time the A(8) and ISO 2631-5 D_zd projections assume",
       low=0.01, high=24.0, runtime=True),
    _p("spinal_sex", _S, "male", "", "ISO 2631-5 Annex C occupant for S_d, R and P: sex (its m_z, S_age and Weibull "
       "constants); the defaults of the four spinal_* settings are the standard's Annex C worked example "
       "(docs/exposure.md section 3)", choices=("male", "female"), runtime=True),
    _p("spinal_start_age_years", _I, 20, "years", "Annex C b: age at the start of exposure", low=0, high=150,
       runtime=True),
    _p("spinal_exposure_years", _I, 20, "years", "Annex C n: years of exposure (R sums the ages b ... b + n - 1; "
       "the last must keep the ultimate strength above the static stress)", low=1, high=150, runtime=True),
    _p("spinal_days_per_year", _I, 120, "days", "Annex C N: exposure days per year", low=1, high=366, runtime=True),
    _p("model_check_ratio", _D, 1.5, "", "with a head sensor: a diagnostics WARN while measured / predicted head a_w "
       "over the sliding window (sth_window_s) leaves [1 / this, this] on x or z", low=1.01, high=100.0, runtime=True),
    *(spec for name, where in (("seat", "the seat surface (seat pad; its gyro gives the seat rotations)"),
                               ("backrest", "the backrest"), ("feet", "the floor at the feet"),
                               ("head", "the head (bite bar, helmet): head_measured"))
      for spec in _sensor_rows(name, where)),
    _p("seat_min_floor_rms_mps2", _D, 0.05, "m/s^2", "field SEAT: an axis whose floor a_w is below this gives no SEAT "
       "(NaN on comfort/seat/seat_factor), not a ratio over sensor noise", low=0.0, high=10.0),
    _p("sensor_timeout_s", _D, 0.5, "s", "an extra sensor whose newest stamp is more than this behind the newest "
       "stamp of any input is silent (a diagnostics WARN; its outputs pause, the others go on); the merge waits "
       "at most this long (stamp time) for a late sensor", low=0.01, high=60.0),
)

PARAMETERS: Mapping[str, ParameterSpec] = {spec.name: spec for spec in PARAMETER_TABLE}


@dataclass(frozen=True, kw_only=True)
class LiveSettings:
    """Validated settings of the live pipeline (one field per :data:`PARAMETER_TABLE` row, same units)."""

    input_type: str = "imu"
    input_kind: str = "specific_force"
    sensor_location: str = "seat_floor"
    mounting_roll: float = 0.0
    mounting_pitch: float = 0.0
    mounting_yaw: float = 0.0
    frame_id: str = "seat_floor"
    occupant_file: str = ""
    max_gap_s: float = 0.1
    stream_restart_samples: int = 10
    highpass_hz: float = 0.1
    metrics_rate_hz: float = 0.0
    running_rms_method: str = "linear"
    sth_window_s: float = 60.0
    sth_resolution_hz: float = 0.25
    sth_band_low_hz: float = 0.5
    sth_band_high_hz: float = 20.0
    sth_coherence_threshold: float = 0.8
    processing_period_s: float = 0.0
    publish_every_n_samples: int = 1
    metrics_period_s: float = 0.1
    sth_update_s: float = 5.0
    marker_period_s: float = 0.05
    daily_exposure_h: float = 8.0
    spinal_sex: str = "male"
    spinal_start_age_years: int = 20
    spinal_exposure_years: int = 20
    spinal_days_per_year: int = 120
    model_check_ratio: float = 1.5
    seat_input_type: str = ""
    seat_input_kind: str = "specific_force"
    seat_mounting_roll: float = 0.0
    seat_mounting_pitch: float = 0.0
    seat_mounting_yaw: float = 0.0
    backrest_input_type: str = ""
    backrest_input_kind: str = "specific_force"
    backrest_mounting_roll: float = 0.0
    backrest_mounting_pitch: float = 0.0
    backrest_mounting_yaw: float = 0.0
    feet_input_type: str = ""
    feet_input_kind: str = "specific_force"
    feet_mounting_roll: float = 0.0
    feet_mounting_pitch: float = 0.0
    feet_mounting_yaw: float = 0.0
    head_input_type: str = ""
    head_input_kind: str = "specific_force"
    head_mounting_roll: float = 0.0
    head_mounting_pitch: float = 0.0
    head_mounting_yaw: float = 0.0
    seat_min_floor_rms_mps2: float = 0.05
    sensor_timeout_s: float = 0.5

    def __post_init__(self) -> None:
        for spec in PARAMETER_TABLE:
            object.__setattr__(self, spec.name, spec.check(getattr(self, spec.name)))
        if not self.frame_id.strip():
            raise ParameterError("parameter 'frame_id': value '' is empty; give the output frame, e.g. seat_floor")
        _check_combinations(self)

    @property
    def extra_sensors(self) -> tuple[Sensor, ...]:
        """The configured extra sensors (``{s}_input_type`` not empty), in the order seat, backrest, feet, head."""
        from seated_occupant.live.sensors import Sensor

        return tuple(s for s in Sensor if s is not Sensor.FLOOR and getattr(self, f"{s.value}_input_type"))

    def sensor_input(self, sensor: Sensor) -> SensorInput:
        """The input settings of one sensor: the floor's (``input_type`` ...) or an extra one's (``seat_...``)."""
        prefix = "" if sensor.value == "floor" else f"{sensor.value}_"
        mounting = "mounting" if not prefix else f"{prefix}mounting"
        return SensorInput(getattr(self, f"{prefix}input_type"), getattr(self, f"{prefix}input_kind"),
                           getattr(self, f"{mounting}_roll"), getattr(self, f"{mounting}_pitch"),
                           getattr(self, f"{mounting}_yaw"))

    @property
    def model_driven(self) -> bool:
        """Whether the sensor is on the seat floor, so the occupant model runs."""
        return self.sensor_location == "seat_floor"

    def spinal_occupant(self) -> SpinalOccupant:
        """The ISO 2631-5 Annex C occupant of the ``spinal_*`` settings."""
        from seated_occupant.comfort.spinal_risk import Sex, SpinalOccupant

        return SpinalOccupant(sex=Sex(self.spinal_sex), start_age_years=self.spinal_start_age_years,
                              exposure_years=self.spinal_exposure_years, days_per_year=self.spinal_days_per_year)

    def sth_settings(self) -> TransmissibilitySettings:
        """The STH estimator's settings from these parameters (resolution, peak band, coherence threshold);
        the live estimate and the offline whole-record one both use them."""
        from seated_occupant.comfort.transmissibility import TransmissibilitySettings

        return TransmissibilitySettings(resolution_hz=self.sth_resolution_hz,
                                        band_hz=(self.sth_band_low_hz, self.sth_band_high_hz),
                                        coherence_threshold=self.sth_coherence_threshold)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> LiveSettings:  # Any: JSON/YAML-ready values of mixed types
        """Settings from ``{name: value}`` (missing names take their defaults); unknown names are refused."""
        unknown = sorted(set(values) - set(PARAMETERS))
        if unknown:
            raise ParameterError(f"unknown parameter(s) {', '.join(map(repr, unknown))}; known: "
                                 f"{', '.join(PARAMETERS)}")
        return cls(**dict(values))

    def replace(self, **changes: Any) -> LiveSettings:  # Any: parameter values of mixed types
        """A copy with ``changes`` applied and validated."""
        unknown = sorted(set(changes) - set(PARAMETERS))
        if unknown:
            raise ParameterError(f"unknown parameter(s) {', '.join(map(repr, unknown))}")
        return dataclasses.replace(self, **changes)

    def runtime_change(self, **changes: Any) -> LiveSettings:  # Any: parameter values of mixed types
        """Like :meth:`replace`, but refuses a setting that cannot change while running (naming it)."""
        for name, value in changes.items():
            spec = PARAMETERS.get(name)
            if spec is not None and not spec.runtime and value != getattr(self, name):
                raise ParameterError(f"parameter {name!r} is read-only at run time (structural); restart the node "
                                     "with the new value")
        return self.replace(**changes)


class SensorInput(NamedTuple):
    """One sensor's input settings: message type ("" = not configured), kind, mounting roll, pitch, yaw (rad)."""

    input_type: str
    input_kind: str
    roll: float
    pitch: float
    yaw: float


def _check_combinations(s: LiveSettings) -> None:
    """Refuse settings that are each in range but together can never work, naming both."""
    if s.seat_input_type and not s.model_driven:
        raise ParameterError(f"parameters 'seat_input_type' and 'sensor_location': seat_input_type "
                             f"{s.seat_input_type!r} adds a seat-surface sensor, but sensor_location 'seat_surface' "
                             "already puts the main sensor there; put the main sensor on the seat floor or leave "
                             "seat_input_type empty")
    if not s.sth_band_low_hz < s.sth_band_high_hz:
        raise ParameterError(f"parameter 'sth_band_low_hz': value {s.sth_band_low_hz!r} is not below "
                             f"sth_band_high_hz {s.sth_band_high_hz!r}")
    if s.sth_coherence_threshold >= 1.0:
        raise ParameterError(f"parameter 'sth_coherence_threshold': value {s.sth_coherence_threshold!r} can never "
                             "be exceeded (coherence is at most 1), so no STH peak would ever be published")
    try:
        s.spinal_occupant()
    except ParameterError as error:  # the ages: the last must keep the ultimate strength above the static stress
        raise ParameterError(f"parameters 'spinal_start_age_years' and 'spinal_exposure_years': {error}") from None
    rate = s.metrics_rate_hz
    if rate > 0.0:
        from seated_occupant.comfort.weighting import Weighting

        lowest = max(w.definition.min_sample_rate_hz for w in (Weighting.WK, Weighting.WD, Weighting.WF))
        if rate < lowest:
            raise ParameterError(f"parameter 'metrics_rate_hz': value {rate!r} Hz is below {lowest:g} Hz, the lowest "
                                 "rate the Wk, Wd and Wf weightings are designed for (0: the input's own rate)")
    if not s.model_driven:
        return  # no STH without the occupant model
    sth = s.sth_settings()
    resolution, low, high = s.sth_resolution_hz, s.sth_band_low_hz, s.sth_band_high_hz
    if math.ceil(low / resolution - 1e-9) * resolution > high + 1e-9:
        raise ParameterError(f"parameter 'sth_band_low_hz': the band [{low:g}, {high:g}] Hz holds no STH bin (the "
                             f"bins are the multiples of sth_resolution_hz {resolution:g} Hz); widen the band or "
                             "refine the resolution")
    # The window must hold min_averages Welch segments of 1 / resolution s at the estimator's overlap.
    segments = 1.0 + (sth.min_averages - 1) * (1.0 - sth.overlap)
    needed_s = segments / resolution
    if rate > 0.0:
        if high > rate / 2.0:
            raise ParameterError(f"parameter 'sth_band_high_hz': value {high!r} Hz is above the Nyquist frequency "
                                 f"{rate / 2.0:g} Hz of metrics_rate_hz {rate!r} Hz")
        plan = sth.segment_plan(rate)
        enough = round(s.sth_window_s * rate) >= plan.min_record_samples
        needed_s = plan.min_record_samples / rate
    else:
        enough = s.sth_window_s >= needed_s * (1.0 - 1e-9)
    if not enough:
        raise ParameterError(
            f"parameter 'sth_window_s': value {s.sth_window_s!r} s is shorter than the {sth.min_averages} Welch "
            f"segments of 1 / sth_resolution_hz = {1.0 / resolution:g} s at {sth.overlap * 100:g} % overlap that an "
            f"STH estimate needs ({needed_s:.6g} s), so the live STH could never be published; give sth_window_s >= "
            f"{needed_s:.6g} or sth_resolution_hz >= {segments / s.sth_window_s:.6g}")

assert [f.name for f in dataclasses.fields(LiveSettings)] == [s.name for s in PARAMETER_TABLE]
# The field defaults, not LiveSettings(): validating the combinations imports the STH estimator (scipy),
# which `occupant_node --help` and a refused start argument need not load.
assert all(f.default == s.default for f, s in zip(dataclasses.fields(LiveSettings), PARAMETER_TABLE, strict=True))


def markdown_table() -> str:
    """docs/ros_interface.md's parameter table (name, type, default, unit, range, run-time changeable, meaning)."""
    rows = ["| parameter | type | default | unit | allowed | run-time | meaning |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in PARAMETER_TABLE:
        default = f'"{s.default}"' if s.type is ParameterType.STRING else f"{s.default}"
        rows.append(f"| `{s.name}` | {s.type.value} | {default} | {s.unit} | {s.range_text} | "
                    f"{'yes' if s.runtime else 'no'} | {s.description} |")
    return "\n".join(rows)


def yaml_defaults(node_name: str = "occupant_node") -> dict[str, Any]:  # Any: JSON/YAML-ready values of mixed types
    """``--params-file`` content with every parameter at its default: ``{node: {ros__parameters: {...}}}``."""
    return {node_name: {"ros__parameters": {s.name: s.default for s in PARAMETER_TABLE}}}
