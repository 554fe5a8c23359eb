"""Speed of the occupant node over DDS, beside a bare rclpy echo node in the same run (issue 7, section 6).

    python benchmarks/bench_node.py                 # everything, about 6 minutes
    python benchmarks/bench_node.py --quick         # shorter runs (a smoke test of the script)

Processes (each its own, DDS isolated on ROS_DOMAIN_ID 91 unless set): a paced publisher of
sensor_msgs/Imu on /imu (stamp = wall time at publish, reliable, depth 1000); the node under test (the real
OccupantNode with a timing hook around its input callback, or a bare echo node that subscribes, copies the
stamp into a JointState and publishes it on occupant/joint_states); a probe that receives
occupant/joint_states and records receive time - stamp. All input QoS reliable keep-last 1000.

Measured:
0. In-process CPU time per sample of the pipeline and the message conversions (no DDS).
1. 1 kHz for ``--drop-seconds`` (60 s): messages lost, per-message processing p50 / p99 of the node's
   callback (conversion, pipeline, every publish), CPU share of one core of the node process.
2. Latency publish -> occupant/joint_states receive, 1 kHz, node and echo three times each, interleaved;
   medians of the p50 and p99 compared.
3. Highest rate held without loss (best of three per rate), node and echo.
4. 2 kHz with every output at its fastest (metrics and markers every 10 ms, STH every 0.1 s), with a sink
   process subscribed (raw) to every other output so that the node publishes them all.
5. The same node spun by rclpy.experimental.EventsExecutor: latency, loss, and whether SIGINT stops it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RELIABLE_DEPTH = 1000


def _qos():  # type: ignore[no-untyped-def]
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE)


def _spin_until_shutdown(node) -> None:  # type: ignore[no-untyped-def]
    import rclpy
    from rclpy.executors import ExternalShutdownException

    try:
        if os.environ.get("BENCH_EXECUTOR") == "events":
            from rclpy.experimental import EventsExecutor

            executor = EventsExecutor()
            executor.add_node(node)
            executor.spin()
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def run_publisher(rate: float, seconds: float) -> None:
    import rclpy
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    pub = node.create_publisher(Imu, "/imu", _qos())
    while pub.get_subscription_count() < 2:  # the node or echo, and the probe's readiness is checked by main
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(1.0)
    n = int(rate * seconds)
    msg = Imu()
    msg.linear_acceleration.z = 9.80665
    period = 1.0 / rate
    start = time.perf_counter()
    for k in range(n):
        target = start + k * period
        while True:
            now = time.perf_counter()
            if now >= target:
                break
            if target - now > 0.0005:
                time.sleep(target - now - 0.0003)
        stamp = time.time_ns()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        msg.linear_acceleration.z = 9.80665 + 0.5 * ((k % 100) / 50.0 - 1.0)
        pub.publish(msg)
    print(json.dumps({"sent": n, "seconds": time.perf_counter() - start}), flush=True)
    time.sleep(1.0)
    node.destroy_node()
    rclpy.try_shutdown()


def run_probe(expected: int, out: str) -> None:
    import rclpy
    from sensor_msgs.msg import Imu, JointState

    rclpy.init()
    node = rclpy.create_node("bench_probe")
    latencies: list[int] = []

    def on_joint(msg: JointState) -> None:
        latencies.append(time.time_ns() - (msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec))

    sub = node.create_subscription(JointState, "/occupant/joint_states", on_joint, _qos())
    node.create_subscription(Imu, "/imu", lambda msg: None, _qos())  # counts as the publisher's 2nd subscriber
    while sub.get_publisher_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    last_change, count = time.monotonic(), 0
    while len(latencies) < expected and time.monotonic() - last_change < 5.0:
        rclpy.spin_once(node, timeout_sec=0.05)
        if len(latencies) != count:
            count, last_change = len(latencies), time.monotonic()
    Path(out).write_text(json.dumps({"received": len(latencies), "latency_ns": latencies}))
    node.destroy_node()
    rclpy.try_shutdown()


def run_sink() -> None:
    """Subscribes (raw, nothing deserialised) to every output but the joint states, so that the node
    really publishes all of them (it skips topics without subscribers)."""
    import rclpy

    from seated_occupant.live.topics import DIAGNOSTICS, JOINT_STATES, output_topics
    from seated_occupant.ros.messages import message_class, qos_profile

    rclpy.init()
    node = rclpy.create_node("bench_sink")
    for topic in output_topics():
        if topic not in (JOINT_STATES, DIAGNOSTICS):
            node.create_subscription(message_class(topic.ros_type), "/" + topic.name, lambda msg: None,
                                     qos_profile(topic.qos), raw=True)
    print("ready", flush=True)
    _spin_until_shutdown(node)


def run_echo() -> None:
    import rclpy
    from sensor_msgs.msg import Imu, JointState

    rclpy.init()
    node = rclpy.create_node("bench_echo")
    pub = node.create_publisher(JointState, "occupant/joint_states", _qos())

    def on_imu(msg: Imu) -> None:
        out = JointState()
        out.header = msg.header
        out.position = [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z]
        pub.publish(out)

    node.create_subscription(Imu, "imu", on_imu, _qos())
    print("ready", flush=True)
    _spin_until_shutdown(node)


def run_node(out: str, extra: list[str]) -> None:
    import rclpy
    from rclpy.parameter import Parameter

    from seated_occupant.ros.node import OccupantNode

    class TimedNode(OccupantNode):
        times: list[float] = []
        cpu_start: float | None = None

        def _push(self, stamp: int, x: float, y: float, z: float) -> None:
            if self.cpu_start is None:
                TimedNode.cpu_start, TimedNode.wall_start = time.process_time(), time.perf_counter()
            start = time.perf_counter()
            super()._push(stamp, x, y, z)
            self.times.append(time.perf_counter() - start)
            TimedNode.cpu_end, TimedNode.wall_end = time.process_time(), time.perf_counter()

    rclpy.init()
    overrides = [Parameter("qos_overrides./imu.subscription.reliability", value="reliable"),
                 Parameter("qos_overrides./imu.subscription.depth", value=RELIABLE_DEPTH)]
    for item in extra:
        name, value = item.split("=", 1)
        overrides.append(Parameter(name, value=float(value)))
    node = TimedNode(parameter_overrides=overrides)
    print("ready", flush=True)
    try:
        _spin_until_shutdown(node)
    finally:
        times = sorted(TimedNode.times)
        stats: dict[str, float] = {"messages": len(times)}
        if times:
            stats.update(p50_us=1e6 * times[len(times) // 2], p99_us=1e6 * times[int(0.99 * (len(times) - 1))],
                         max_us=1e6 * times[-1],
                         cpu_share=(TimedNode.cpu_end - TimedNode.cpu_start) / max(
                             TimedNode.wall_end - TimedNode.wall_start, 1e-9))
        Path(out).write_text(json.dumps(stats))


def in_process_cost(n: int = 20000) -> dict[str, float]:
    """CPU time per input sample of the node's work without DDS: pipeline, conversions, and both with every
    output at its fastest. process_time, so other load on the machine counts less than in wall time."""
    import numpy as np

    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.pipeline import LivePipeline, warm_up
    from seated_occupant.ros.messages import Converter

    warm_up()
    stamps = (10**18 + np.arange(n) * 1_000_000).tolist()
    z = (9.80665 + 0.5 * np.sin(np.arange(n) * 2 * np.pi * 4 / 1000.0)).tolist()
    out: dict[str, float] = {}
    for label, settings in (("default", LiveSettings()), ("fastest", LiveSettings(
            metrics_period_s=0.01, marker_period_s=0.01, sth_update_s=0.1))):
        pipeline, convert = LivePipeline(settings), Converter()
        start = time.process_time()
        emissions = [pipeline.push(s, 0.0, 0.0, v).emissions for s, v in zip(stamps, z, strict=True)]
        middle = time.process_time()
        for batch in emissions:
            for e in batch:
                convert(e)
        end = time.process_time()
        out[f"pipeline_us_{label}"] = 1e6 * (middle - start) / n
        out[f"convert_us_{label}"] = 1e6 * (end - middle) / n
        out[f"messages_per_sample_{label}"] = sum(len(b) for b in emissions) / n
    print(json.dumps(out), flush=True)
    return out


def _start(args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, __file__, *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)


def _wait_ready(proc: subprocess.Popen[str]) -> None:
    assert proc.stdout is not None
    for line in proc.stdout:
        if line.strip() == "ready":
            return
    raise RuntimeError(f"process {proc.args} ended before it was ready (exit {proc.wait()})")


def trial(kind: str, rate: float, seconds: float, node_params: list[str] | None = None,
          executor: str = "single", sink: bool = False) -> dict[str, float]:
    """One run: the target (node or echo), a probe, a paced publisher. Returns losses and latencies."""
    import signal

    with tempfile.TemporaryDirectory() as tmp:
        node_out, probe_out = os.path.join(tmp, "node.json"), os.path.join(tmp, "probe.json")
        os.environ["BENCH_EXECUTOR"] = executor
        target = _start(["node", node_out, *(node_params or [])] if kind == "node" else ["echo"])
        os.environ.pop("BENCH_EXECUTOR")
        _wait_ready(target)
        sink_proc = _start(["sink"]) if sink else None
        if sink_proc is not None:
            _wait_ready(sink_proc)
            time.sleep(2.0)  # discovery of about 40 subscriptions
        n = int(rate * seconds)
        probe = _start(["probe", str(n), probe_out])
        publisher = _start(["publisher", str(rate), str(seconds)])
        publisher.wait(timeout=seconds * 5 + 120)
        probe.wait(timeout=seconds * 5 + 120)
        if sink_proc is not None:
            os.killpg(sink_proc.pid, signal.SIGINT)
            sink_proc.wait(timeout=60)
        os.killpg(target.pid, signal.SIGINT)
        try:
            target.wait(timeout=30)
            stopped = True
        except subprocess.TimeoutExpired:
            stopped = False
            os.killpg(target.pid, signal.SIGKILL)
            target.wait()
        probe_data = json.loads(Path(probe_out).read_text())
        node_data = json.loads(Path(node_out).read_text()) if kind == "node" and stopped else {}
    lat = sorted(probe_data["latency_ns"])
    result = {"kind": kind, "executor": executor, "rate_hz": rate, "sent": n, "received": probe_data["received"],
              "lost": n - probe_data["received"], "stopped_on_sigint": stopped}
    if lat:
        result.update(latency_p50_ms=lat[len(lat) // 2] / 1e6, latency_p99_ms=lat[int(0.99 * (len(lat) - 1))] / 1e6)
    result.update(node_data)
    print(json.dumps(result), flush=True)
    return result


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] in ("publisher", "probe", "echo", "node", "sink"):
        mode, rest = sys.argv[1], sys.argv[2:]
        if mode == "publisher":
            run_publisher(float(rest[0]), float(rest[1]))
        elif mode == "probe":
            run_probe(int(rest[0]), rest[1])
        elif mode == "echo":
            run_echo()
        elif mode == "sink":
            run_sink()
        else:
            run_node(rest[0], rest[1:])
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs")
    parser.add_argument("--cost-only", action="store_true", help="only the in-process cost per sample")
    parser.add_argument("--latency-only", action="store_true", help="only steps 0 and 2 (latency beside the echo)")
    parser.add_argument("--all-outputs-only", action="store_true",
                        help="only step 4 (2 kHz with every output at its fastest), three runs")
    args = parser.parse_args()
    if args.all_outputs_only:
        os.environ.setdefault("ROS_DOMAIN_ID", "91")
        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        print("4. 2 kHz with every output at its fastest, three runs", flush=True)
        for _ in range(3):
            trial("node", 2000.0, 10.0, ["metrics_period_s=0.01", "marker_period_s=0.01", "sth_update_s=0.1"],
                  sink=True)
        return 0
    print("0. in-process CPU cost per sample (no DDS)", flush=True)
    cost = in_process_cost()
    if args.cost_only:
        return 0
    os.environ.setdefault("ROS_DOMAIN_ID", "91")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    drop_s, latency_s, rate_s = (5.0, 3.0, 2.0) if args.quick else (60.0, 10.0, 4.0)
    report: dict[str, object] = {"in_process": cost}
    if not args.latency_only:
        print("1. 1 kHz, reliable, node", flush=True)
        report["drop_1khz"] = trial("node", 1000.0, drop_s)
    print("2. latency at 1 kHz, echo and node interleaved, three each", flush=True)
    runs: dict[str, list[dict[str, float]]] = {"echo": [], "node": []}
    for _ in range(3):
        for kind in ("echo", "node"):
            runs[kind].append(trial(kind, 1000.0, latency_s))
    summary = {kind: {q: statistics.median(r[q] for r in rs) for q in ("latency_p50_ms", "latency_p99_ms")}
               for kind, rs in runs.items()}
    summary["ratio_p50"] = summary["node"]["latency_p50_ms"] / summary["echo"]["latency_p50_ms"]  # type: ignore[assignment]
    summary["ratio_p99"] = summary["node"]["latency_p99_ms"] / summary["echo"]["latency_p99_ms"]  # type: ignore[assignment]
    report["latency"] = summary
    if args.latency_only:
        print(json.dumps(report, indent=2))
        return 0
    print("3. highest rate without loss (best of three)", flush=True)
    highest: dict[str, float] = {}
    for kind in ("echo", "node"):
        highest[kind] = 0.0
        for rate in (1000.0, 2000.0, 3000.0, 4000.0, 6000.0, 8000.0):
            if not any(trial(kind, rate, rate_s)["lost"] == 0 for _ in range(3)):
                break
            highest[kind] = rate
    report["highest_rate_hz"] = highest
    print("4. 2 kHz with every output at its fastest", flush=True)
    report["all_outputs_2khz"] = trial("node", 2000.0, latency_s, ["metrics_period_s=0.01", "marker_period_s=0.01",
                                                                  "sth_update_s=0.1"], sink=True)
    print("5. the node under rclpy.experimental.EventsExecutor, 1 kHz, three runs", flush=True)
    events = [trial("node", 1000.0, latency_s, executor="events") for _ in range(3)]
    report["events_executor"] = {
        "latency_p50_ms": statistics.median(r.get("latency_p50_ms", float("nan")) for r in events),
        "latency_p99_ms": statistics.median(r.get("latency_p99_ms", float("nan")) for r in events),
        "lost": [r["lost"] for r in events], "stopped_on_sigint": [r["stopped_on_sigint"] for r in events]}
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
