"""The occupant_node executable against every input a DDS domain can give it, driven as users drive it.

A ``make_bag --compression none`` bag whose first message has a corrupt frame_id length (0xF0000000), one
message stamped 1000 s ahead and one with a zero stamp is replayed into the node with ``replay --loop``;
then a peer on the domain publishes raw bytes of every malformed kind and a valid overload (+-9.9e5 m/s^2,
a divergence at every sample). The node must carry on through all of it: every message counted in
/diagnostics (undecodable, outliers, a restart per loop), outputs on every loop, warnings throttled with
their counts, and exit 0 on SIGINT without a traceback.
"""

from __future__ import annotations

import math
import os
import re
import signal
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from seated_occupant.ros.messages import time_msg  # noqa: E402
from seated_occupant.ros.wire import InputDecoder  # noqa: E402

BIN = Path(sys.executable).parent
HANG_GUARD_S = 180.0
N = 500  # messages in the bag: 1 s at 500 Hz
K = 10  # stream_restart_samples (default)
DEEP = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


def _patched_bag(tmp_path: Path) -> Path:
    bag = tmp_path / "sine"
    made = subprocess.run([BIN / "make_bag", bag, "--signal", "sine", "--frequency", "4", "--amplitude-mps2", "1",
                           "--rate", "500", "--duration", "1", "--compression", "none", "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert made.returncode == 0, made.stderr
    storage = next(bag.glob("*.mcap"))
    data = bytearray(storage.read_bytes())
    frame = b"\x09\x00\x00\x00imu_link\x00"  # header.frame_id, after the 8-byte stamp
    at = [m.start() for m in re.finditer(re.escape(frame), bytes(data))]
    assert len(at) == N
    struct.pack_into("<I", data, at[0], 0xF0000000)  # the corrupt string length
    sec, nanosec = struct.unpack_from("<iI", data, at[100] - 8)
    struct.pack_into("<iI", data, at[100] - 8, sec + 1000, nanosec)  # 1000 s in the future
    struct.pack_into("<iI", data, at[200] - 8, 0, 0)  # an unset header: the receive time is the wall clock
    storage.write_bytes(bytes(data))
    return bag


def _malformed() -> list[bytes]:
    imu = Imu()
    imu.header.frame_id = "imu_link"
    raw = bytes(serialize_message(imu))
    cut = bytearray(raw)
    struct.pack_into("<I", cut, 12, len(raw))
    return [raw[:3], raw[:16], raw[:100], raw[:-8], bytes(cut), b"\x00\x00" + raw[2:], b"\x7f\x7f" + raw[2:],
            bytes(range(256)) * 2]


def _stamp(raw: bytes) -> int:
    """The header stamp (ns) of a serialized message (little-endian CDR: after the 4-byte encapsulation)."""
    sec, nanosec = struct.unpack_from("<iI", raw, 4)
    return int(sec) * 10**9 + int(nanosec)


def _values(msg: DiagnosticArray) -> dict[str, str]:
    return {kv.key: kv.value for kv in msg.status[0].values}


def _settled(spin_until: Any, diagnostics: list[DiagnosticArray]) -> dict[str, str]:
    """The diagnostics values once two reports in a row (1 Hz) count the same messages."""
    def still() -> bool:
        received = [_values(m)["received"] for m in diagnostics[-2:]]
        return len(received) == 2 and len(set(received)) == 1 and received[0] != "0"

    diagnostics.clear()
    spin_until(still, "the node's counts holding still")
    return _values(diagnostics[-1])


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_the_node_survives_every_message_and_keeps_its_timeline(kit: Any, tmp_path: Path) -> None:
    bag = _patched_bag(tmp_path)
    log = tmp_path / "node.log"
    with log.open("w") as out:
        node = subprocess.Popen([BIN / "occupant_node", "--ros-args",
                                 "-p", "qos_overrides./imu.subscription.reliability:=reliable",
                                 "-p", "qos_overrides./imu.subscription.depth:=20000"],
                                stdout=out, stderr=subprocess.STDOUT, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    context = rclpy.context.Context()
    rclpy.init(context=context)
    peer = rclpy.create_node("peer", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(peer)
    diagnostics: list[DiagnosticArray] = []
    joints: list[int] = []
    peer.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    peer.create_subscription(JointState, "/occupant/joint_states", lambda raw: joints.append(_stamp(raw)), DEEP,
                             raw=True)
    imu = peer.create_publisher(Imu, "/imu", DEEP)

    def spin_until(done: Any, what: str) -> None:
        kit.spin_node_until(executor, node, log, done, what, guard_s=HANG_GUARD_S)

    def counted(total: int) -> dict[str, str]:
        spin_until(lambda: bool(diagnostics) and int(_values(diagnostics[-1])["received"]) >= total,
                   f"{total} messages counted")
        return _values(diagnostics[-1])

    replay = None
    try:
        spin_until(lambda: "ready: subscribed" in log.read_text(), "node ready")
        spin_until(lambda: imu.get_subscription_count() > 0 and peer.count_publishers("/occupant/joint_states"),
                   "node matched")
        qos = tmp_path / "qos.yaml"
        qos.write_text("/imu:\n  reliability: reliable\n  depth: 1000\n")
        replay = subprocess.Popen([BIN / "replay", bag, "--topics", "/imu", "--loop", "--rate", "4",
                                   "--wait-for-subscribers",
                                   "--qos-profile-overrides-path", qos], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True)
        spin_until(lambda: sum(1 for a, b in zip(joints, joints[1:], strict=False) if b < a) >= 2, "three loops")
        replay.send_signal(signal.SIGINT)
        played = replay.communicate(timeout=60)[0]
        assert replay.returncode == 0 and "published" in played, played
        # What reached the node is a prefix of what replay published (reliable, in order; the tail may be
        # lost when replay stops): count from the node's own total once it holds still.
        values = _settled(spin_until, diagnostics)
        published = int(values["received"])
        passes = -(-published // N)
        last = published - (passes - 1) * N  # messages of the last, perhaps partial, pass
        assert values["dropped_undecodable"] == str(passes)
        # An ahead sample is dropped when the next one continues the stream: one received last is still held.
        held_ahead = int(values["held"]) if last > K else 0  # after K samples of a pass no loop start is held
        assert int(values["dropped_ahead"]) + held_ahead == 2 * (passes - 1) + (last > 100) + (last > 200)
        confirmed = passes - 1 if last > K else passes - 2  # a loop restarts once K samples continue it
        assert values["backward_restarts"] == str(confirmed) and values["dropped_backwards"] == "0"
        assert int(values["used"]) + int(values["dropped_total"]) + int(values["held"]) == published
        spin_until(lambda: len(joints) == int(values["used"]), "a joint state for every sample used")
        loops = np.split(np.array(joints), np.flatnonzero(np.diff(joints) < 0) + 1)
        assert len(loops) == confirmed + 1 and all(len(part) >= N - 3 for part in loops[:-1])

        # Anyone on the domain: raw bytes of every malformed kind, readable messages that hold no usable
        # sample (NaN, a negative stamp, nanosec past a second), then a valid overload.
        decode = InputDecoder(Imu)
        malformed = _malformed()
        for data in malformed:
            imu.publish(data)
        start = int(loops[-1][-1]) + 10**9
        bad = {"non_finite": Imu(), "no_stamp": Imu(), "ahead": Imu()}  # readable, but no sample to use
        bad["non_finite"].header.stamp = time_msg(start - 10**8)
        bad["non_finite"].linear_acceleration.z = math.nan
        bad["no_stamp"].header.stamp.sec = -5
        bad["ahead"].header.stamp.sec, bad["ahead"].header.stamp.nanosec = start // 10**9, 2**32 - 1
        for msg in bad.values():
            imu.publish(msg)
        flood = 500
        for k in range(flood):
            msg = Imu()
            msg.header.stamp = time_msg(start + k * 2_000_000)
            msg.linear_acceleration.z = 9.9e5 * (-1.0) ** k
            imu.publish(msg)
        before, used = values, int(values["used"])
        values = counted(published + len(malformed) + len(bad) + flood)
        assert values["dropped_undecodable"] == str(passes + sum(decode(d) is None for d in malformed))
        for reason in bad:  # each dropped and counted by its reason (the one ahead once the flood restarts)
            assert int(values[f"dropped_{reason}"]) == int(before[f"dropped_{reason}"]) + 1, reason
        assert int(values["used"]) == used + flood and values["held"] == "0"  # the flood restarts after K, all used
        diverged = int(values["divergence_restarts"])
        assert diverged >= 100
    finally:
        if replay is not None and replay.poll() is None:
            replay.kill()
            replay.wait()
        executor.shutdown()
        peer.destroy_node()
        rclpy.try_shutdown(context=context)
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
        code = node.wait(timeout=60)
    text = log.read_text()
    assert code == 0 and "Traceback" not in text, text
    # One line per kind of warning, then counts: every divergence logged or counted, none repeated.
    divergence = [line for line in text.splitlines() if "equilibrium" in line or "more divergence" in line]
    repeats = [int(m[1]) for line in divergence if (m := re.search(r"(\d+) more divergence", line))]
    assert 2 <= len(divergence) <= 4 and 1 + sum(repeats) == diverged, divergence
    undecodable = [line for line in text.splitlines() if "not a readable sensor_msgs/msg/Imu" in line]
    assert 1 <= len(undecodable) <= 4 and "WARN" in undecodable[0]
    assert math.isfinite(float(values["processing_mean_us"]))
