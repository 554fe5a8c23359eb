"""The occupant node: a thin rclpy adapter around :class:`~seated_occupant.live.pipeline.LivePipeline`.

It declares the parameters of :data:`~seated_occupant.live.parameters.PARAMETER_TABLE`, builds the
pipeline, warms the compiled kernels, creates one publisher per output topic, the ``~/reset`` service and
a 1 Hz wall-clock diagnostics timer, and only then subscribes to ``imu`` (so a harness that waits for the
subscriber loses no sample). Callbacks convert messages and publish what the pipeline returns; the maths
is all in the pipeline.
"""

from __future__ import annotations

import time
from typing import Any

from geometry_msgs.msg import AccelStamped
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rcl_interfaces.msg import ParameterType as RosParameterType
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from seated_occupant.errors import ParameterError
from seated_occupant.live.diagnostics import DiagnosticsReporter
from seated_occupant.live.outputs import EventLevel, PipelineOutput
from seated_occupant.live.parameters import PARAMETER_TABLE, PARAMETERS, LiveSettings, ParameterSpec, ParameterType
from seated_occupant.live.pipeline import LivePipeline, warm_up
from seated_occupant.live.topics import DIAGNOSTICS
from seated_occupant.ros.messages import Converter, diagnostic_array, message_class, qos_profile, stamp_ns

__all__ = ["INPUT_QOS", "OccupantNode", "parameter_descriptor"]

#: Sensor-data QoS (best effort, volatile) with a queue of 100 instead of rclpy's 5: at 1 kHz, 5 samples are
#: 5 ms of slack, less than a Python process can be sure of on a busy machine.
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)

_MAX_DRAIN = 200  # messages taken in one callback before the executor runs the other callbacks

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


class OccupantNode(Node):
    """Seat-floor acceleration in; occupant motion, comfort metrics, STH, markers and diagnostics out."""

    def __init__(self, node_name: str = "occupant_node", **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        for spec in PARAMETER_TABLE:
            self.declare_parameter(spec.name, spec.default, parameter_descriptor(spec))
        settings = LiveSettings.from_mapping({s.name: self.get_parameter(s.name).value for s in PARAMETER_TABLE})
        started = time.perf_counter()
        self._pipeline = LivePipeline(settings)
        model = self._pipeline.model
        if model is not None:
            self.get_logger().info(
                f"occupant '{model.params.name}' ({settings.occupant_file or 'shipped default'}); sensor on the "
                f"seat floor: occupant prediction, floor metrics and STH")
        else:
            self.get_logger().info("sensor on the seat surface: seat metrics only, no occupant prediction (the "
                                   "model's input is the seat floor)")
        compile_s = warm_up(settings, model=model)
        self._publishers_by_topic = {
            topic.name: self.create_publisher(message_class(topic.ros_type), topic.name, qos_profile(topic.qos))
            for topic in self._pipeline.topics if topic is not DIAGNOSTICS}
        self._diagnostics_pub = self.create_publisher(message_class(DIAGNOSTICS.ros_type), DIAGNOSTICS.name,
                                                      qos_profile(DIAGNOSTICS.qos))
        self._convert = Converter()
        self._reset_srv = self.create_service(Trigger, "~/reset", self._on_reset)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._last_input: float | None = None
        self._reporter = DiagnosticsReporter(f"{self.get_name()}: occupant pipeline",
                                             self.resolve_topic_name("imu"))
        # Diagnostics run on the wall clock, also under use_sim_time.
        self._diagnostics_timer = self.create_timer(1.0, self._on_diagnostics,
                                                    clock=Clock(clock_type=ClockType.STEADY_TIME))
        imu = settings.input_type == "imu"
        self._drained = 0
        self._subscription = self.create_subscription(
            Imu if imu else AccelStamped, "imu", self._on_imu if imu else self._on_accel, INPUT_QOS,
            qos_overriding_options=QoSOverridingOptions.with_default_policies())
        kind = "sensor_msgs/msg/Imu" if imu else "geometry_msgs/msg/AccelStamped"
        self.get_logger().info(
            f"ready: subscribed to {self._subscription.topic_name} ({kind}, {settings.input_kind}) after "
            f"{time.perf_counter() - started:.1f} s (compiled kernels {compile_s:.1f} s)")

    @property
    def pipeline(self) -> LivePipeline:
        """The pipeline the node runs."""
        return self._pipeline

    def _push(self, stamp: int, x: float, y: float, z: float) -> None:
        start = time.perf_counter()
        self._last_input = time.monotonic()
        receive = self.get_clock().now().nanoseconds if stamp == 0 else None
        self._publish(self._pipeline.push(stamp, x, y, z, receive_ns=receive))
        self._reporter.times.record(time.perf_counter() - start)

    def _on_imu(self, msg: Imu) -> None:
        while msg is not None:
            a = msg.linear_acceleration
            self._push(stamp_ns(msg.header.stamp), a.x, a.y, a.z)
            msg = self._take_queued()

    def _on_accel(self, msg: AccelStamped) -> None:
        while msg is not None:
            a = msg.accel.linear
            self._push(stamp_ns(msg.header.stamp), a.x, a.y, a.z)
            msg = self._take_queued()

    def _take_queued(self) -> Any:
        """The next message already waiting in the subscription's queue, or None.

        At 1 kHz and more, one executor round per message costs more than the message itself; taking what
        is queued inside the callback (as the executor does, one sample at a time, each published before
        the next is taken) keeps up under load. Bounded, so timers and services still get their turn.
        """
        self._drained += 1
        if self._drained >= _MAX_DRAIN:
            self._drained = 0
            return None
        handle = self._subscription.handle
        with handle:
            taken = handle.take_message(self._subscription.msg_type, False)
        if taken is None:
            self._drained = 0
            return None
        return taken[0]

    def _publish(self, out: PipelineOutput) -> None:
        publishers, convert = self._publishers_by_topic, self._convert
        for emission in out.emissions:
            publishers[emission.topic.name].publish(convert(emission))
        logger = self.get_logger()
        for event in out.events:
            if event.level >= EventLevel.ERROR:
                logger.error(event.text)
            elif event.level >= EventLevel.WARN:
                logger.warning(event.text)
            else:
                logger.info(event.text)

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._publish(self._pipeline.reset())
        response.success = True
        response.message = "occupant at the static equilibrium; metrics, doses and STH restarted"
        return response

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters if p.name in PARAMETERS}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            self._pipeline.update_settings(**changes)
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.get_logger().info("parameters changed: " + ", ".join(f"{k}={v!r}" for k, v in changes.items()))
        return SetParametersResult(successful=True)

    def _on_diagnostics(self) -> None:
        since = None if self._last_input is None else time.monotonic() - self._last_input
        data = self._reporter.report(self._pipeline.status, since)
        self._diagnostics_pub.publish(diagnostic_array(data, self.get_clock().now().to_msg()))
