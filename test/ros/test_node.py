"""The occupant node over real DDS (rclpy in this process, messages through the middleware, no mocks).

A test node publishes sensor_msgs/Imu samples and subscribes to the outputs; both spin in one executor.
Waits have generous hang guards and no timing assertions (a loaded 2-core machine must pass).
"""

from __future__ import annotations

import math
import re
import time
from collections import defaultdict
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import AccelStamped, Vector3Stamped  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock as ClockMsg  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from seated_occupant.errors import ParameterError  # noqa: E402
from seated_occupant.io.occupant_file import load_model  # noqa: E402
from seated_occupant.live.parameters import PARAMETER_TABLE, LiveSettings, ParameterType  # noqa: E402
from seated_occupant.live.pipeline import LivePipeline  # noqa: E402
from seated_occupant.occupant.stepper import simulate_base_acceleration  # noqa: E402
from seated_occupant.ros.messages import stamp_ns, time_msg  # noqa: E402
from seated_occupant.ros.node import OccupantNode  # noqa: E402

if TYPE_CHECKING:
    from collections.abc import Callable

G = 9.80665
T0_NS = 1_700_000_000_000_000_000
HANG_GUARD_S = 120.0
RELIABLE_INPUT = [Parameter("qos_overrides./imu.subscription.reliability", value="reliable"),
                  Parameter("qos_overrides./imu.subscription.depth", value=2000)]
DEEP = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


class Harness:
    """A test node that publishes Imu on ``topic`` and records every message of the watched topics."""

    def __init__(self, context: Any, node: OccupantNode, topic: str = "/imu") -> None:
        self.node = node
        self.peer = rclpy.create_node("test_peer", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(node)
        self.executor.add_node(self.peer)
        self.imu = self.peer.create_publisher(Imu, topic, DEEP)
        self.received: dict[str, list[Any]] = defaultdict(list)

    def watch(self, topic: str, kind: Any, qos: QoSProfile = DEEP) -> None:
        self.peer.create_subscription(kind, topic, lambda msg: self.received[topic].append(msg), qos)

    def spin_until(self, done: Callable[[], bool], what: str) -> None:
        deadline = time.monotonic() + HANG_GUARD_S
        while not done():
            assert time.monotonic() < deadline, f"hang guard: {what} not within {HANG_GUARD_S} s"
            self.executor.spin_once(timeout_sec=0.05)

    def connect(self) -> None:
        self.spin_until(lambda: self.imu.get_subscription_count() > 0, "node subscribed")
        for subscription in self.peer.subscriptions:
            self.spin_until(lambda s=subscription: s.get_publisher_count() > 0, f"{subscription.topic_name} matched")
        # The node publishes only to topics with subscribers: wait until its side has matched ours too.
        watched = {s.topic_name for s in self.peer.subscriptions}
        for publisher in self.node.publishers:
            if publisher.topic_name in watched and publisher.topic_name != "/diagnostics":
                self.spin_until(lambda p=publisher: p.get_subscription_count() > 0, f"{publisher.topic_name} seen")

    def send(self, stamps: np.ndarray, accel: np.ndarray, batch: int = 50) -> None:
        status = self.node.pipeline.status
        for start in range(0, stamps.size, batch):
            for k in range(start, min(start + batch, stamps.size)):
                msg = Imu()
                msg.header.stamp = time_msg(int(stamps[k]))
                msg.header.frame_id = "imu"
                msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (
                    float(v) for v in accel[k])
                self.imu.publish(msg)
            target = status.received + min(batch, stamps.size - start)
            self.spin_until(lambda t=target: status.received >= t, "samples taken")

    def settle(self, topic: str, count: int) -> None:
        self.spin_until(lambda: len(self.received[topic]) >= count, f"{count} messages on {topic}")

    def close(self) -> None:
        self.executor.shutdown()
        self.peer.destroy_node()
        self.node.destroy_node()


def road_like(n: int, rate: float, seed: int = 5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    spectrum = np.fft.rfft(rng.standard_normal(n))
    spectrum *= 1.0 / (1.0 + (np.fft.rfftfreq(n, 1 / rate) / 8.0) ** 4)
    signal = np.fft.irfft(spectrum, n=n)
    return 0.8 * signal / signal.std()


@pytest.mark.parametrize("signal", ["sine", "road"])
def test_head_acceleration_and_metrics_over_dds(ros: Any, signal: str) -> None:
    rate, n = 1000.0, 3000
    t = np.arange(n) / rate
    a = np.sin(2 * math.pi * 4.0 * t) if signal == "sine" else road_like(n, rate)
    accel = np.column_stack([np.zeros(n), np.zeros(n), G + a])
    stamps = T0_NS + np.arange(n, dtype=np.int64) * 1_000_000
    node = OccupantNode(context=ros, parameter_overrides=[*RELIABLE_INPUT, Parameter("metrics_period_s", value=0.25)])
    h = Harness(ros, node)
    comfort = ["/comfort/floor/rms", "/comfort/floor/vdv", "/comfort/head/mtvv", "/comfort/floor/exposure"]
    h.watch("/occupant/head/accel", AccelStamped)
    for topic in comfort:
        h.watch(topic, Vector3Stamped)
    try:
        h.connect()
        h.send(stamps, accel)
        h.settle("/occupant/head/accel", n)
        offline = LivePipeline(LiveSettings(metrics_period_s=0.25)).push_many(stamps, accel).emissions
        for topic in comfort:
            expected = [e for e in offline if "/" + e.topic.name == topic]
            h.settle(topic, len(expected))
            got = h.received[topic]
            assert len(expected) > 0 and len(got) == len(expected), topic
            for msg, e in zip(got, expected, strict=True):
                assert stamp_ns(msg.header.stamp) == e.stamp_ns and msg.header.frame_id == "seat_floor"
                assert (msg.vector.x, msg.vector.y, msg.vector.z) == tuple(e.payload), topic
    finally:
        h.close()
    head = np.array([m.accel.linear.z for m in h.received["/occupant/head/accel"]])
    assert [stamp_ns(m.header.stamp) for m in h.received["/occupant/head/accel"]] == stamps.tolist()
    reference = simulate_base_acceleration(load_model(), t, a).head_vertical_accel
    assert np.max(np.abs(head - reference)) < 1e-9 * np.sqrt(np.mean(reference ** 2))


def _diagnostic_values(msg: DiagnosticArray) -> dict[str, str]:
    return {kv.key: kv.value for kv in msg.status[0].values}


def test_bad_input_is_counted_in_diagnostics_and_outputs_resume(ros: Any) -> None:
    rate, n = 500.0, 1500
    stamps = T0_NS + (np.arange(n) * 2_000_000).astype(np.int64)
    stamps[1000:] += 1_000_000_000  # a 1 s gap: restart
    accel = np.column_stack([np.zeros(n), np.zeros(n), G + 0.5 * np.sin(np.arange(n) / rate * 2 * math.pi * 3)])
    accel[100] = [math.nan, 0.0, G]
    accel[101] = [0.0, math.inf, G]
    accel[102] = [0.0, 0.0, 5e6]
    stamps[200] = stamps[150]  # backwards
    stamps[301] = stamps[300]  # duplicate
    accel[600:605, 2] = 5e4  # a 5000 g shock throws the occupant out of range: restart from equilibrium
    node = OccupantNode(context=ros, parameter_overrides=RELIABLE_INPUT)
    h = Harness(ros, node)
    h.watch("/occupant/joint_states", JointState)
    h.watch("/diagnostics", DiagnosticArray, QoSProfile(depth=100))
    try:
        h.connect()
        h.send(stamps, accel)
        status = node.pipeline.status

        def counted() -> bool:
            if not h.received["/diagnostics"]:
                return False
            v = _diagnostic_values(h.received["/diagnostics"][-1])
            return int(v["received"]) == n
        h.spin_until(counted, "diagnostics with every sample counted")
        values = _diagnostic_values(h.received["/diagnostics"][-1])
        joints = h.received["/occupant/joint_states"]
        h.spin_until(lambda: bool(joints) and stamp_ns(joints[-1].header.stamp) == int(stamps[-1]), "last joint state")
    finally:
        h.close()
    assert values["dropped_non_finite"] == "2" and values["dropped_out_of_range"] == "1"
    assert values["dropped_duplicate"] == "1" and values["dropped_backwards"] == "1"
    assert values["gap_restarts"] == "1" and int(values["gaps_bridged"]) >= 1  # the hole of samples 100-102
    assert int(values["divergence_restarts"]) >= 1
    # The period that saw the drops and the gap reported them as WARN.
    warned = [m.status[0].message for m in h.received["/diagnostics"] if m.status[0].level == b"\x01"]
    assert any("dropped" in text for text in warned) and any("restart" in text for text in warned), warned
    assert int(values["used"]) == status.used and status.used + status.dropped == n
    # Outputs resume after every bad sample and after the gap.
    last = stamp_ns(h.received["/occupant/joint_states"][-1].header.stamp)
    assert last == int(stamps[-1])
    assert all(math.isfinite(v) for m in h.received["/occupant/joint_states"] for v in m.position)


def test_parameters_service_namespaces_and_sim_time(ros: Any) -> None:
    driver = OccupantNode(context=ros, namespace="driver",
                          cli_args=["--ros-args", "-r", "imu:=/vehicle/driver_seat/imu"])
    passenger = OccupantNode("passenger_occupant", context=ros, namespace="passenger",
                             parameter_overrides=[Parameter("use_sim_time", value=True)])
    h = Harness(ros, driver, topic="/vehicle/driver_seat/imu")
    h.executor.add_node(passenger)
    other = h.peer.create_publisher(Imu, "/passenger/imu", DEEP)
    clock = h.peer.create_publisher(ClockMsg, "/clock", QoSProfile(depth=10))
    h.watch("/driver/occupant/joint_states", JointState)
    h.watch("/passenger/occupant/joint_states", JointState)
    try:
        h.connect()
        # Descriptors from the table: structural parameters read-only, ranges declared.
        for spec in PARAMETER_TABLE:
            descriptor = driver.describe_parameter(spec.name)
            assert descriptor.read_only is (not spec.runtime) and spec.description in descriptor.description
            if spec.type is ParameterType.DOUBLE:
                assert descriptor.floating_point_range[0].to_value == pytest.approx(spec.high)
        # A bad run-time value and a read-only one are refused with reasons that name them.
        result = driver.set_parameters([Parameter("metrics_period_s", value=-1.0)])[0]
        assert not result.successful and "metrics_period_s" in result.reason
        result = driver.set_parameters([Parameter("max_gap_s", value=0.5)])[0]
        assert not result.successful and "max_gap_s" in result.reason
        assert driver.get_parameter("metrics_period_s").value == 0.1
        assert driver.set_parameters([Parameter("metrics_period_s", value=0.5)])[0].successful
        assert driver.pipeline.settings.metrics_period_s == 0.5
        # An integer where a double is declared is taken as that double (pre-set), checked (on-set), applied
        # (post-set); a refused change in the same call changes nothing.
        assert driver.set_parameters([Parameter("sth_update_s", value=2)])[0].successful
        assert driver.get_parameter("sth_update_s").value == 2.0 and driver.pipeline.settings.sth_update_s == 2.0
        result = driver.set_parameters_atomically([Parameter("daily_exposure_h", value=4),
                                                   Parameter("marker_period_s", value=0.0)])
        assert not result.successful and "marker_period_s" in result.reason
        assert driver.pipeline.settings.daily_exposure_h == driver.get_parameter("daily_exposure_h").value == 8.0
        h.send(T0_NS + np.arange(20, dtype=np.int64) * 1_000_000, np.tile([0.0, 0.0, G], (20, 1)))
        h.settle("/driver/occupant/joint_states", 20)
        # use_sim_time: a zero stamp takes the /clock time.
        sim = 500_000_000_123
        h.spin_until(lambda: clock.get_subscription_count() > 0, "/clock subscriber")
        clock.publish(ClockMsg(clock=time_msg(sim)))
        h.spin_until(lambda: passenger.get_clock().now().nanoseconds == sim, "sim time reached the node")
        h.spin_until(lambda: other.get_subscription_count() > 0, "passenger subscribed")
        joints = next(p for p in passenger.publishers if p.topic_name == "/passenger/occupant/joint_states")
        h.spin_until(lambda: joints.get_subscription_count() > 0, "passenger joint states matched")
        other.publish(Imu())  # stamp 0
        h.settle("/passenger/occupant/joint_states", 1)
        assert stamp_ns(h.received["/passenger/occupant/joint_states"][0].header.stamp) == sim
        assert passenger.pipeline.status.zero_stamps == 1
        assert len(h.received["/passenger/occupant/joint_states"]) == 1  # the driver's input stayed apart
        # The reset service over DDS.
        client = h.peer.create_client(Trigger, "/driver/occupant_node/reset")
        h.spin_until(lambda: client.service_is_ready(), "reset service")
        future = client.call_async(Trigger.Request())
        h.spin_until(future.done, "reset response")
        assert future.result().success and driver.pipeline.status.resets == 1
    finally:
        passenger.destroy_node()
        h.close()


def test_node_runs_on_rclpy_public_api_alone(ros: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    """With the private wait set and queue take unavailable (an rclpy whose internals moved), the executor
    delivers every message one callback at a time: the same head accelerations, none lost."""
    from seated_occupant.ros import _rclpy_private

    monkeypatch.setattr(_rclpy_private.InputWait, "wait", lambda self, timeout_s: False)
    monkeypatch.setattr(_rclpy_private.QueueTake, "__call__", lambda self, limit: [])
    rate, n = 1000.0, 600
    t = np.arange(n) / rate
    a = np.sin(2 * math.pi * 4.0 * t)
    stamps = T0_NS + np.arange(n, dtype=np.int64) * 1_000_000
    node = OccupantNode(context=ros, parameter_overrides=RELIABLE_INPUT)
    h = Harness(ros, node)
    h.watch("/occupant/head/accel", AccelStamped)
    try:
        h.connect()
        h.send(stamps, np.column_stack([np.zeros(n), np.zeros(n), G + a]))
        h.settle("/occupant/head/accel", n)
    finally:
        h.close()
    got = h.received["/occupant/head/accel"]
    assert [stamp_ns(m.header.stamp) for m in got] == stamps.tolist()
    reference = simulate_base_acceleration(load_model(), t, a).head_vertical_accel
    head = np.array([m.accel.linear.z for m in got])
    assert np.max(np.abs(head - reference)) < 1e-9 * np.sqrt(np.mean(reference ** 2))


def test_output_qos_is_overridable_like_the_input(ros: Any) -> None:
    """``qos_overrides./<topic>.publisher.*`` set an output's QoS (ros2/demos' qos_overrides talker); a bad one
    is a ParameterError naming it."""
    node = OccupantNode(context=ros, parameter_overrides=[
        Parameter("qos_overrides./occupant/joint_states.publisher.depth", value=7),
        Parameter("qos_overrides./occupant/joint_states.publisher.reliability", value="best_effort"),
        Parameter("qos_overrides./diagnostics.publisher.depth", value=3)])
    try:
        by_topic = {p.topic_name: p.qos_profile for p in node.publishers}
        assert by_topic["/occupant/joint_states"].depth == 7
        assert by_topic["/occupant/joint_states"].reliability is ReliabilityPolicy.BEST_EFFORT
        assert by_topic["/occupant/head/accel"].depth == 1000  # the others keep the table's profile
        assert by_topic["/occupant/head/accel"].reliability is ReliabilityPolicy.RELIABLE
        assert by_topic["/diagnostics"].depth == 3
    finally:
        node.destroy_node()
    bad = "qos_overrides./occupant/head/accel.publisher.reliability"
    with pytest.raises(ParameterError, match=re.escape(repr(bad))):
        OccupantNode(context=ros, parameter_overrides=[Parameter(bad, value="sometimes")])
