"""Fixtures of the replay tests: small bags written with rosbags (independent of the package's writer),
the replay executable of this venv, and a relay node standing in for a node under test.

Bags are written by rosbags, not by the code under test, so a test checks replay against an independent
writer. Every DDS test runs in the domain the suite conftest chose (ROS_DOMAIN_ID, localhost discovery).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator, Sequence

rclpy = pytest.importorskip("rclpy")
pytest.importorskip("rosbags")

T0_NS = 1_700_000_000_000_000_000
BIN = Path(sys.executable).parent

RELAY = """
import sys
import rclpy
from rclpy.executors import ExternalShutdownException
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import Imu

limit = int(sys.argv[1]) if len(sys.argv) > 1 else -1
rclpy.init()
node = rclpy.create_node("relay")
pub = node.create_publisher(Vector3Stamped, "relay/out", 10)
seen = [0]

def on_imu(msg):
    seen[0] += 1
    if 0 <= limit < seen[0]:
        return
    out = Vector3Stamped()
    out.header = msg.header
    out.vector = msg.linear_acceleration
    pub.publish(out)

node.create_subscription(Imu, "imu", on_imu, 100)
print("relay up", flush=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    node.destroy_node()
    rclpy.try_shutdown()
"""


def write_imu_bag(path: Path, *, n: int = 500, rate_hz: float = 500.0, storage: str = "mcap",
                  extra_topics: bool = True, qos: str | None = None) -> list[int]:
    """An IMU bag (/imu, sensor_msgs/Imu, a 3 Hz sine on z plus gravity) and a /note String every 100
    samples, plus a topic of a type no installed package provides; returns the IMU stamps (ns)."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    from rosbags.typesys.stores.ros2_jazzy import (
        builtin_interfaces__msg__Time as Time,
    )
    from rosbags.typesys.stores.ros2_jazzy import (
        geometry_msgs__msg__Quaternion as Quaternion,
    )
    from rosbags.typesys.stores.ros2_jazzy import (
        geometry_msgs__msg__Vector3 as Vector3,
    )
    from rosbags.typesys.stores.ros2_jazzy import (
        sensor_msgs__msg__Imu as Imu,
    )
    from rosbags.typesys.stores.ros2_jazzy import (
        std_msgs__msg__Header as Header,
    )
    from rosbags.typesys.stores.ros2_jazzy import (
        std_msgs__msg__String as String,
    )

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("float64 value", "not_installed_pkg/msg/Thing"))
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    infinite = QosTime(0x7FFFFFFF, 0xFFFFFFFF)
    profiles = []
    if qos == "transient_local":
        profiles = [Qos(QosHistory.KEEP_LAST, 5, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, infinite,
                        infinite, QosLiveliness.AUTOMATIC, infinite, False)]
    stamps = [T0_NS + int(round(k * 1e9 / rate_hz)) for k in range(n)]
    cov = np.zeros(9)
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        imu = writer.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=store, offered_qos_profiles=profiles)
        note = writer.add_connection("/note", "std_msgs/msg/String", typestore=store) if extra_topics else None
        thing = writer.add_connection("/thing", "not_installed_pkg/msg/Thing", typestore=store) if extra_topics \
            else None
        for k, t in enumerate(stamps):
            z = 9.80665 + np.sin(2 * np.pi * 3.0 * k / rate_hz)
            msg = Imu(Header(Time(t // 10**9, t % 10**9), "imu_link"), Quaternion(0.0, 0.0, 0.0, 1.0), cov,
                      Vector3(0.0, 0.0, 0.0), cov, Vector3(0.1, 0.0, z), cov)
            writer.write(imu, t, store.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
            if note is not None and thing is not None and k % 100 == 0:
                writer.write(note, t, store.serialize_cdr(String(f"sample {k}"), "std_msgs/msg/String"))
                writer.write(thing, t, store.serialize_cdr(store.types["not_installed_pkg/msg/Thing"](float(k)),
                                                           "not_installed_pkg/msg/Thing"))
    return stamps


def read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Decoded messages of a bag by topic: (log time ns, message), with rosbags' reader."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path]) as reader:
        for connection, timestamp, data in reader.messages():
            out.setdefault(connection.topic, []).append((timestamp, reader.deserialize(data, connection.msgtype)))
    return out


def stamp_ns(msg: object) -> int:
    stamp = msg.header.stamp  # type: ignore[attr-defined]
    return int(stamp.sec) * 10**9 + int(stamp.nanosec)


@pytest.fixture(scope="module")
def ros() -> Iterator[Any]:
    """An rclpy context of the test module's own (its nodes and executors use it)."""
    context = rclpy.context.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def imu_bag(tmp_path: Path) -> tuple[Path, list[int]]:
    path = tmp_path / "imu_bag"
    return path, write_imu_bag(path)


@pytest.fixture
def replay_exe() -> Path:
    exe = BIN / "replay"
    if not exe.exists():
        pytest.skip(f"{exe} is not installed (pip install -e . puts it there)")
    return exe


def run(cmd: Sequence[str | Path], *, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "PYTHONUNBUFFERED": "1"})


@pytest.fixture
def relay(tmp_path: Path) -> Callable[..., subprocess.Popen[str]]:
    """Starts the relay node (imu -> relay/out, Vector3Stamped with the IMU's header); stopped after the test."""
    started: list[subprocess.Popen[str]] = []
    script = tmp_path / "relay.py"
    script.write_text(RELAY)

    def start(*args: str) -> subprocess.Popen[str]:
        proc = subprocess.Popen([sys.executable, str(script), *args], stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True)
        assert proc.stdout is not None
        lines = []  # the middleware may log to stdout before the node is up
        for line in proc.stdout:
            lines.append(line)
            if line.strip() == "relay up":
                break
        assert lines and lines[-1].strip() == "relay up", "".join(lines)
        started.append(proc)
        return proc

    yield start  # type: ignore[misc]
    for proc in started:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()  # never leave a relay behind on a shared machine
            proc.wait(timeout=20)
        if proc.stdout is not None:
            proc.stdout.close()


def replay_into_node(replay_exe: Path, bag: Path, node_args: Sequence[str], record: Sequence[str], recorded: Path,
                     *, rate: float = 1.0, inputs: Sequence[str] = ("/imu",)) -> None:
    """Starts ``occupant_node`` with reliable deep ``inputs`` (the floor's ``/imu``; the extra sensors' topics
    too where ``node_args`` configure them) and ``node_args`` (``-p NAME:=VALUE`` ...), replays the bag's
    ``inputs`` into it reliably at ``rate`` once each has its subscriber, recording the topics ``record`` into
    ``recorded``, then stops the node with SIGINT; asserts that all of it ran and the node exited 0."""
    deep = [a for t in inputs for a in ("-p", f"qos_overrides.{t}.subscription.reliability:=reliable",
                                        "-p", f"qos_overrides.{t}.subscription.depth:=20000")]
    node = subprocess.Popen([str(BIN / "occupant_node"), "--ros-args", *deep, *node_args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        qos = recorded.parent / f"{recorded.name}_qos.yaml"
        qos.write_text("".join(f"{t}:\n  reliability: reliable\n  depth: 1000\n" for t in inputs))
        played = run([replay_exe, bag, "--topics", *inputs, "--rate", str(rate), "--qos-profile-overrides-path", qos,
                      "--wait-for-subscribers", "--wait-timeout", "180", "--record", *record, "--record-output",
                      recorded], timeout=400)
        assert node.poll() is None, f"the node ended early: {node.communicate(timeout=10)[1]}"
        assert played.returncode == 0, played.stderr
    finally:
        node.send_signal(signal.SIGINT)
        _, node_err = node.communicate(timeout=60)
    assert node.returncode == 0, node_err


def spin_node_until(executor: Any, node: subprocess.Popen[Any], log: Path, done: Callable[[], bool], what: str, *,
                    guard_s: float = 180.0) -> None:
    """Spins the peer's ``executor`` until ``done()``; fails, with the node's ``log``, if the node process
    exits first or ``guard_s`` (a hang guard, no timing assertion) passes."""
    deadline = time.monotonic() + guard_s
    while not done():
        assert node.poll() is None, f"the node exited {node.returncode}:\n{log.read_text()}"
        assert time.monotonic() < deadline, f"hang guard: {what}:\n{log.read_text()}"
        executor.spin_once(timeout_sec=0.05)


def assert_live_equals_offline(recorded: Path, offline_bag: Path, expected: Sequence[str]) -> None:
    """The live recording holds exactly the ``expected`` topics (those offline processing gave messages on), and
    each equals the offline one (``process --compare``'s comparison): same counts and stamps, no number
    different."""
    from seated_occupant.offline.compare import compare_output_bags

    live_topics = {name.lstrip("/") for name in read_bag(recorded)}
    assert sorted(live_topics) == sorted(expected), f"live: {sorted(live_topics)}; offline: {sorted(expected)}"
    results = {r.topic.lstrip("/"): r for r in compare_output_bags(recorded, offline_bag)}
    assert sorted(results) == sorted(expected)
    for topic, r in results.items():
        assert r.live == r.offline and r.same_stamps, f"{topic}: {r.live} live, {r.offline} offline messages"
        assert r.relative_difference == 0.0, f"{topic}: differs by {r.relative_difference:.3g} x r.m.s."


@pytest.fixture
def kit() -> SimpleNamespace:
    """The helpers above, for test modules (importlib mode cannot import conftest by name)."""
    return SimpleNamespace(read_bag=read_bag, run=run, stamp_ns=stamp_ns, write_imu_bag=write_imu_bag,
                           replay_into_node=replay_into_node, spin_node_until=spin_node_until,
                           assert_live_equals_offline=assert_live_equals_offline)
