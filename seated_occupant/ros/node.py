"""The occupant node: a thin rclpy adapter around :class:`~seated_occupant.live.pipeline.LivePipeline`.

It declares the parameters of :data:`~seated_occupant.live.parameters.PARAMETER_TABLE`, builds the
pipeline, warms the compiled kernels, creates one publisher per output topic, the ``~/reset`` service and
a 1 Hz wall-clock diagnostics timer, and only then subscribes to ``imu`` and the configured extra sensors'
inputs (:mod:`~seated_occupant.ros.inputs`; so a harness that waits for the subscriber loses no sample).
Callbacks convert messages and publish what the pipeline returns; the maths is all in the pipeline.

Parameters: an integer given for a double parameter is taken as that number, at start (``-p
sth_window_s:=30``) and at run time (a pre-set callback); run-time changes are validated in the on-set
callback (the whole :class:`~seated_occupant.live.parameters.LiveSettings`, combinations included) and
applied in the post-set one. An override the node does not declare (a typo, or a QoS override of a topic
the node does not have) is named in one warning at start; the node runs on. An input message that cannot
be decoded is dropped and counted (``dropped_undecodable``); the pipeline's warnings go through a
:class:`~seated_occupant.live.log_throttle.LogThrottle` (the first of a kind, then a count per 5 s).

Speed (2 kHz with every output on, on 2 shared cores): the input is taken raw and only its stamp and
linear acceleration are read, and the fixed-layout outputs go out as serialized bytes
(:mod:`~seated_occupant.ros.wire`); one callback takes whatever is queued and stays with the stream for
up to :data:`~seated_occupant.ros.inputs.HOLD_S`, a lone sample through ``LivePipeline.push`` (its joint
states published before the rest is worked on), a backlog of :data:`BURST_MIN` or more through
``push_columns`` (the same messages, in the same order, for less CPU). With ``processing_period_s`` > 0 a
timer takes what has queued instead (:mod:`~seated_occupant.ros.intake`): less CPU, up to that period more
latency. The publishers have no default event handlers (see below).
"""

from __future__ import annotations

import difflib
import time
from typing import TYPE_CHECKING, Any, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rcl_interfaces.msg import ParameterType as RosParameterType
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos_overriding_options import QoSOverridingOptions
from std_srvs.srv import Trigger

from seated_occupant.errors import ParameterError
from seated_occupant.io.occupant_file import load_model
from seated_occupant.live.diagnostics import DiagnosticsReporter
from seated_occupant.live.log_throttle import LogThrottle
from seated_occupant.live.outputs import ColumnarOutput, Emission, EventLevel, PipelineEvent, PipelineOutput
from seated_occupant.live.parameters import PARAMETER_TABLE, PARAMETERS, LiveSettings, ParameterSpec, ParameterType
from seated_occupant.live.pipeline import LivePipeline, warm_up
from seated_occupant.live.topics import DIAGNOSTICS, QosKind, TopicSpec
from seated_occupant.ros._rclpy_private import parameter_overrides
from seated_occupant.ros.inputs import BURST_MAX, BURST_MIN, HOLD_S, InputPaths
from seated_occupant.ros.messages import Converter, diagnostic_array, message_class, qos_profile
from seated_occupant.ros.sensor_diagnostics import SensorDiagnostics
from seated_occupant.ros.wire import WireEncoder

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from rclpy.publisher import Publisher

__all__ = ["BURST_MAX", "BURST_MIN", "HOLD_S", "INPUT_QOS", "OccupantNode", "parameter_descriptor"]

#: The input's QoS: sensor data with a queue of 100 (:data:`~seated_occupant.live.topics.QOS`).
INPUT_QOS = qos_profile(QosKind.SENSOR_DATA)

_E = TypeVar("_E")  # a publisher or a subscription

_ROS_TYPE = {ParameterType.BOOL: RosParameterType.PARAMETER_BOOL,
             ParameterType.INTEGER: RosParameterType.PARAMETER_INTEGER,
             ParameterType.DOUBLE: RosParameterType.PARAMETER_DOUBLE,
             ParameterType.STRING: RosParameterType.PARAMETER_STRING}


def parameter_descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """Descriptor of one table row: description with unit, range or choices, read-only unless run-time."""
    unit = f" [{spec.unit}]" if spec.unit else ""
    descriptor = ParameterDescriptor(name=spec.name, type=_ROS_TYPE[spec.type], description=spec.description + unit,
                                     read_only=not spec.runtime)
    if spec.choices:
        descriptor.additional_constraints = "one of: " + ", ".join(spec.choices)
    if spec.type is ParameterType.DOUBLE and spec.low is not None and spec.high is not None:
        descriptor.floating_point_range = [FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high),
                                                              step=0.0)]
    if spec.type is ParameterType.INTEGER and spec.low is not None and spec.high is not None:
        descriptor.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    return descriptor


def _as_declared(spec: ParameterSpec, value: Any) -> Any:  # Any: parameter values of mixed types
    """``value`` as the parameter's declared type where a user's typing differs harmlessly: an integer for a
    double (``-p sth_window_s:=30``, ``ros2 param set ... 30``)."""
    if spec.type is ParameterType.DOUBLE and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


class OccupantNode(InputPaths, Node):
    """Seat-floor acceleration in; occupant motion, comfort metrics, STH, markers and diagnostics out."""

    # Any: rclpy Node keyword arguments of mixed types
    def __init__(self, node_name: str = "occupant_node", **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        overrides = parameter_overrides(self)
        given = {spec.name: _as_declared(spec, overrides[spec.name].value) for spec in PARAMETER_TABLE
                 if spec.name in overrides}
        settings = LiveSettings.from_mapping(given)  # ParameterError naming the first bad one
        for name, parameter in overrides.items():  # rcl takes a negative depth and fails later, unclearly
            if name.startswith("qos_overrides.") and name.endswith(".depth") and not (
                    type(parameter.value) is int and parameter.value >= 1):
                raise ParameterError(f"parameter {name!r}: value {parameter.value!r} is not a queue depth (an "
                                     "integer >= 1)")
        for spec in PARAMETER_TABLE:
            self.declare_parameter(spec.name, getattr(settings, spec.name), parameter_descriptor(spec),
                                   ignore_override=True)
        started = time.perf_counter()
        self._pipeline = LivePipeline(settings, model=load_model(settings.occupant_file or None)
                                      if settings.model_driven else None)
        model = self._pipeline.model
        if model is not None:
            self.get_logger().info(
                f"occupant '{model.params.name}' ({settings.occupant_file or 'shipped default'}); sensor on the "
                f"seat floor: occupant prediction, floor metrics and STH")
        else:
            self.get_logger().info("sensor on the seat surface: seat metrics only, no occupant prediction (the "
                                   "model's input is the seat floor)")
        compile_s = warm_up(settings, model=model)
        # No publisher event handlers: rclpy's default ones (a warning on an incompatible QoS or type) are
        # two waitables per publisher that every executor round walks, about 80 for the 40 outputs, which
        # cost more than a sample's processing at 1 kHz (/diagnostics' too). A mismatched subscriber still
        # warns on its side.
        quiet = PublisherEventCallbacks(use_default_callbacks=False)
        # Every output's history, depth and reliability can be overridden like the input's
        # (qos_overrides./<topic>.publisher.depth, ...), as ros2/demos' talkers allow.
        self._publishers_by_topic = {topic.name: self._publisher(topic, overrides, event_callbacks=quiet)
                                     for topic in self._pipeline.topics if topic is not DIAGNOSTICS}
        self._diagnostics_pub = self._publisher(DIAGNOSTICS, overrides, event_callbacks=quiet)
        self._convert = Converter()
        self._encode = WireEncoder()
        self._encode.prepare(self._pipeline.layout_samples())
        self._reset_srv = self.create_service(Trigger, "~/reset", self._on_reset)
        self.add_pre_set_parameters_callback(self._coerce_parameters)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._throttle = LogThrottle()
        self._reporter = DiagnosticsReporter(f"{self.get_name()}: occupant pipeline",
                                             self.resolve_topic_name("imu"))
        # Diagnostics run on the wall clock, also under use_sim_time.
        self._diagnostics_timer = self.create_timer(1.0, self._on_diagnostics,
                                                    clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._subscribe_inputs(settings, overrides)
        self._sensor_reporter = SensorDiagnostics(self.get_name(), {c.sensor: c.subscription.topic_name
                                                                    for c in self._channels if not c.floor})
        self._warn_undeclared(overrides)
        inputs = ", ".join(f"{c.subscription.topic_name} ({c.decode.msgtype}, "
                           f"{settings.sensor_input(c.sensor).input_kind})" for c in self._channels)
        self.get_logger().info(f"ready: subscribed to {inputs} after {time.perf_counter() - started:.1f} s "
                               f"(compiled kernels {compile_s:.1f} s)")

    def _overridable(self, topic: str, side: str, overrides: dict[str, Parameter], create: Callable[[], _E]) -> _E:
        """``create()`` of a publisher or subscription that takes QoS overrides; a bad override is a
        :class:`ParameterError` naming it (rclpy raises RuntimeError, ValueError or TypeError)."""
        try:
            return create()
        except (RuntimeError, ValueError, TypeError) as error:  # rclpy's QoS override checks, rcl's RCLError
            prefix = f"qos_overrides.{self.resolve_topic_name(topic)}.{side}."
            named = sorted(repr(name) for name in overrides if name.startswith(prefix)) or [f"of {topic}"]
            text = " ".join(str(error).split()).split(", at /")[0]
            raise ParameterError(f"parameter {', '.join(named)}: {text}") from None

    # Any: rclpy publisher keyword options of mixed types
    def _publisher(self, topic: TopicSpec, overrides: dict[str, Parameter], **options: Any) -> Publisher:
        """The publisher of one output topic, its QoS overridable (``qos_overrides./<topic>.publisher.*``)."""
        return self._overridable(topic.name, "publisher", overrides, lambda: self.create_publisher(
            message_class(topic.ros_type), topic.name, qos_profile(topic.qos),
            qos_overriding_options=QoSOverridingOptions.with_default_policies(), **options))

    def _warn_undeclared(self, overrides: dict[str, Parameter]) -> None:
        """One warning naming every override that no declared parameter took (a typo, or a QoS override for
        a topic this node does not have): the node runs on, since a ``/**`` params file may hold parameters
        of other nodes too. rclpy's own parameters (use_sim_time, qos_overrides of the input, ...) are
        declared by now, so only the strangers are left."""
        unknown = sorted(name for name in overrides if not self.has_parameter(name))
        if not unknown:
            return
        known = [name for name in self.list_parameters([], 0).names if not name.startswith("qos_overrides.")]
        described = []
        for name in unknown:
            close = difflib.get_close_matches(name, known, n=1)
            described.append(f"{name!r} (did you mean {close[0]!r}?)" if close else repr(name))
        self.get_logger().warning(
            f"ignoring parameter override(s) this node does not declare: {', '.join(described)}; its parameters "
            "are listed by `occupant_node --help` and `ros2 param list`")

    @property
    def pipeline(self) -> LivePipeline:
        """The pipeline the node runs."""
        return self._pipeline

    def _publish(self, out: PipelineOutput) -> None:
        self._publish_emissions(out.emissions)
        self._log(out.events)

    def _log(self, events: Sequence[PipelineEvent]) -> None:
        if events:
            self._write_log(self._throttle.admit(events, time.monotonic()))

    def _write_log(self, events: Sequence[PipelineEvent]) -> None:
        logger = self.get_logger()
        for event in events:
            if event.level >= EventLevel.ERROR:
                logger.error(event.text)
            elif event.level >= EventLevel.WARN:
                logger.warning(event.text)
            else:
                logger.info(event.text)

    def _publish_emissions(self, emissions: Sequence[Emission]) -> None:
        publishers, encode = self._publishers_by_topic, self._encode
        for emission in emissions:
            publisher = publishers[emission.topic.name]
            # Nobody listening: skip the conversion and the publish (0.6 us to ask, about 10 us saved); the
            # transient-local topic goes out regardless, for subscribers that come later.
            if publisher.get_subscription_count() or emission.topic.qos is QosKind.LATCHED:
                data = encode.emission(emission)
                publisher.publish(self._convert(emission) if data is None else data)

    def _publish_columns(self, out: ColumnarOutput) -> None:
        """A burst's messages in the order one-by-one pushes publish them: per sample, its joint states and
        head and trunk acceleration, then the scheduled messages that fell due at it."""
        publishers = self._publishers_by_topic
        rows: list[tuple[Any, list[bytes]]] = []
        for block in out.blocks:
            publisher = publishers[block.topic.name]
            if publisher.get_subscription_count():
                rows.append((publisher, self._encode.block(block)))
        n = out.blocks[0].stamps_ns.shape[0] if out.blocks else 0
        emissions, at = out.emissions, out.emission_rows
        rare = 0
        for row in range(n):
            first = rare
            while rare < len(emissions) and at[rare] <= row:
                rare += 1
            if rare > first:
                self._publish_emissions(emissions[first:rare])
            for publisher, messages in rows:
                publisher.publish(messages[row])
        self._publish_emissions(emissions[rare:])
        self._log(out.events)

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._publish(self._pipeline.reset())
        response.success = True
        response.message = "occupant at the static equilibrium; metrics, doses and STH restarted"
        return response

    @staticmethod
    def _coerce_parameters(parameters: list[Parameter]) -> list[Parameter]:
        """Pre-set: an integer for a double parameter becomes that double (``ros2 param set ... 30``)."""
        out = []
        for p in parameters:
            spec = PARAMETERS.get(p.name)
            value = p.value if spec is None else _as_declared(spec, p.value)
            out.append(p if value is p.value else Parameter(p.name, Parameter.Type.DOUBLE, value))
        return out

    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """On-set: the changed settings together, validated (ranges, read-only, combinations); none applied."""
        changes = {p.name: p.value for p in parameters if p.name in PARAMETERS}
        if changes:
            try:
                self._pipeline.settings.runtime_change(**changes)
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Post-set: apply the changes the on-set callback accepted."""
        changes = {p.name: p.value for p in parameters if p.name in PARAMETERS}
        if changes:
            self._pipeline.update_settings(**changes)
            self.get_logger().info("parameters changed: " + ", ".join(f"{k}={v!r}" for k, v in changes.items()))

    def _on_diagnostics(self) -> None:
        since = None if self._last_input is None else time.monotonic() - self._last_input
        data = self._reporter.report(self._pipeline.status, since)
        sensors = self._sensor_reporter.report(self._pipeline.status.sensors,
                                               {c.sensor: c.last_input for c in self._channels}, time.monotonic())
        self._diagnostics_pub.publish(diagnostic_array(data, self.get_clock().now().to_msg(), *sensors))
        self._write_log(self._throttle.due(time.monotonic()))

    def destroy_node(self) -> None:
        """Log the counts of warnings still held back by the throttle, then destroy the node."""
        throttle = getattr(self, "_throttle", None)  # None if the start failed before it
        if throttle is not None:
            self._write_log(throttle.due(time.monotonic(), final=True))
        super().destroy_node()  # type: ignore[no-untyped-call]  # unannotated in rclpy
