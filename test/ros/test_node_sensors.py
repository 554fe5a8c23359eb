"""The occupant_node executable with extra sensors, driven as users drive it: ``seat_input_type:=imu`` and
``head_input_type:=accel_stamped`` subscribe ``seat_imu`` (sensor_msgs/Imu) and ``head_imu``
(geometry_msgs/AccelStamped), and no other sensor's input; /diagnostics gains a status per configured
sensor (named, its topic the hardware_id, its counts). A seat sensor that sends NaN and bytes that are no
message, then stops while the floor goes on, is counted (dropped, undecodable, silent with a WARN naming
it) and never stops the node, per message and with ``processing_period_s`` (the timer's path).
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import AccelStamped  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402

from seated_occupant.ros.messages import time_msg  # noqa: E402

BIN = Path(sys.executable).parent
HANG_GUARD_S = 180.0
DEEP = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)
T0_NS = 1_700_000_000_000_000_000
FLOOR_N, SEAT_N, HEAD_N = 2000, 1000, 400  # 4 s of floor at 500 Hz; the seat stops after 2 s; head 100 Hz
NAN_AT = range(100, 105)


def _statuses(msg: DiagnosticArray) -> dict[str, Any]:
    return {s.name.split(": ", 1)[1]: s for s in msg.status}


def _values(status: Any) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
@pytest.mark.parametrize("period_s", [0.0, 0.02])
def test_seat_and_head_sensors_are_subscribed_counted_and_reported(kit: Any, tmp_path: Path, period_s: float) -> None:
    log = tmp_path / "node.log"
    reliable = [a for t in ("imu", "seat_imu", "head_imu") for a in (
        "-p", f"qos_overrides./{t}.subscription.reliability:=reliable",
        "-p", f"qos_overrides./{t}.subscription.depth:=20000")]
    with log.open("w") as out:
        node = subprocess.Popen([BIN / "occupant_node", "--ros-args", "-p", "seat_input_type:=imu",
                                 "-p", "head_input_type:=accel_stamped", "-p", f"processing_period_s:={period_s}",
                                 *reliable], stdout=out, stderr=subprocess.STDOUT,
                                env={**os.environ, "PYTHONUNBUFFERED": "1"})
    context = rclpy.context.Context()
    rclpy.init(context=context)
    peer = rclpy.create_node("peer", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(peer)
    diagnostics: list[DiagnosticArray] = []
    peer.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    floor, seat = peer.create_publisher(Imu, "/imu", DEEP), peer.create_publisher(Imu, "/seat_imu", DEEP)
    head = peer.create_publisher(AccelStamped, "/head_imu", DEEP)

    def spin_until(done: Any, what: str) -> None:
        kit.spin_node_until(executor, node, log, done, what, guard_s=HANG_GUARD_S)

    def reported(sensor: str, key: str, total: int) -> dict[str, Any]:
        spin_until(lambda: bool(diagnostics) and sensor in _statuses(diagnostics[-1]) and int(_values(
            _statuses(diagnostics[-1])[sensor])[key]) >= total, f"{sensor} {key} {total} in /diagnostics")
        return _statuses(diagnostics[-1])

    try:
        spin_until(lambda: "ready: subscribed" in log.read_text(), "node ready")
        for publisher in (floor, seat, head):
            spin_until(lambda p=publisher: p.get_subscription_count() > 0, f"{publisher.topic_name} subscribed")
        assert peer.count_subscribers("/backrest_imu") == 0 and peer.count_subscribers("/feet_imu") == 0
        for k in range(FLOOR_N):  # in stamp order, as the sensors would send them
            stamp = time_msg(T0_NS + k * 2_000_000)
            msg = Imu()
            msg.header.stamp, msg.header.frame_id = stamp, "floor"
            msg.linear_acceleration.z = 9.80665 + math.sin(2 * math.pi * 4.0 * k / 500.0)
            floor.publish(msg)
            if k < SEAT_N:
                msg.header.frame_id = "seat"
                msg.linear_acceleration.z = math.nan if k in NAN_AT else 9.80665 + 0.8 * math.sin(
                    2 * math.pi * 4.0 * k / 500.0)
                msg.angular_velocity.y = 0.01
                seat.publish(msg)
            if k % 5 == 0:
                accel = AccelStamped()
                accel.header.stamp, accel.header.frame_id = stamp, "head"
                accel.accel.linear.z = 9.80665 + 0.5 * math.sin(2 * math.pi * 4.0 * k / 500.0)
                head.publish(accel)
            if k % 100 == 0:
                executor.spin_once(timeout_sec=0.0)
        seat.publish(b"\x00\x01\x00\x00 not an Imu")  # anyone on the domain may publish any bytes
        reported("sensor seat", "received", SEAT_N + 1)
        reported("sensor head", "received", HEAD_N)
        reported("occupant pipeline", "received", FLOOR_N)
        # Two reports in a row with nothing new (a period whose only message was undecodable is an ERROR).
        diagnostics.clear()
        spin_until(lambda: len(diagnostics) >= 2, "two more reports")
        statuses = _statuses(diagnostics[-1])
        seat_state, head_state = statuses["sensor seat"], statuses["sensor head"]
        values = _values(seat_state)
        assert seat_state.hardware_id == "/seat_imu" and head_state.hardware_id == "/head_imu"
        assert values["received"] == str(SEAT_N + 1) and values["dropped_undecodable"] == "1"
        assert values["dropped_non_finite"] == str(len(NAN_AT))
        assert values["silent"] == "true" and seat_state.level == b"\x01" and "sensor seat silent" in seat_state.message
        assert _values(head_state)["silent"] == "false" and _values(head_state)["dropped_non_finite"] == "0"
        assert "sensor seat silent" in statuses["occupant pipeline"].message  # the pipeline's own WARN names it
        assert _values(statuses["occupant pipeline"])["used"] == str(FLOOR_N)
    finally:
        executor.shutdown()
        peer.destroy_node()
        rclpy.try_shutdown(context=context)
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
        code = node.wait(timeout=60)
    text = log.read_text()
    assert code == 0 and "Traceback" not in text, text
    assert "/seat_imu (sensor_msgs/msg/Imu" in text and "/head_imu (geometry_msgs/msg/AccelStamped" in text
    assert "not a readable sensor_msgs/msg/Imu" in text


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_a_seat_sensor_beside_a_seat_surface_main_sensor_is_refused_in_one_line() -> None:
    done = subprocess.run([BIN / "occupant_node", "--ros-args", "-p", "sensor_location:=seat_surface",
                           "-p", "seat_input_type:=imu"], capture_output=True, text=True, timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and "Traceback" not in done.stdout + done.stderr, done
    assert "seat_input_type" in lines[0] and "sensor_location" in lines[0] and "seat_surface" in lines[0]
