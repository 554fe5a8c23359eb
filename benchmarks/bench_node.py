"""Speed of the occupant node over DDS, beside a bare rclpy echo node in the same run (issue 7, section 6).

    python benchmarks/bench_node.py                    # everything, about 9 minutes
    python benchmarks/bench_node.py --quick            # shorter runs (a smoke test of the script)
    python benchmarks/bench_node.py --all-outputs-only # only section 4, three runs
    python benchmarks/bench_node.py --period-only      # only section 6 (processing_period_s), about 4 minutes

Processes (DDS isolated on ROS_DOMAIN_ID 91 unless set, localhost discovery), three per trial so that the
measuring side takes little of the 2 cores:
- a paced publisher of sensor_msgs/Imu on /imu, reliable depth 1000, as an IMU driver: it sleeps until each
  sample is due (no busy wait) and stamps it with the wall time at publish;
- the target: the real OccupantNode (rclpy.spin, as `ros2 run` does) with hooks that count its input
  callbacks and every publish per topic, or a bare echo node (subscribe, copy the stamp into a JointState,
  publish on occupant/joint_states);
- one receiver that subscribes raw (nothing deserialised) to occupant/joint_states and, for the
  all-outputs trials, to every other output with its QoS, so the node really publishes all of them; it
  drains each subscription with a take loop, counts per topic and takes the latency receive time - stamp
  of every joint state (stamp read from the CDR bytes).

Every trial reports three counts: (a) input the node received and used (its pipeline's counters), (b) the
messages it published per topic, (c) what the receiver got per topic. "held" means nothing lost anywhere:
used == sent, joint states published == used, and received == published on every topic.

Sections:
0. In-process CPU time per sample of the pipeline (one by one, and in bursts of 64 as the node takes a
   queue) and of the node's message encoding (serialized bytes; beside it rclpy message objects), no DDS.
1. 1 kHz for ``--drop-seconds`` (60 s): losses, per-message processing p50 / p99, CPU share of the node.
2. Latency publish -> occupant/joint_states receive, 1 kHz, node and echo three times each, interleaved.
3. Highest rate held (best of three per rate), node (default periods) and echo.
4. 2 kHz with every output at its fastest (joint states every sample, metrics and markers every 10 ms, STH
   every 0.1 s) and every output subscribed: three runs.
5. The node under rclpy.experimental.EventsExecutor: latency, loss, and whether SIGINT stops it.
6. ``processing_period_s`` 0 against ``--period`` (0.02 s) at 1 kHz, beside the echo, alternating, three
   rounds: CPU per floor sample (and its ratio per round), latency, received == sent.
The last lines are one summary line per section (held / not held) with the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

RELIABLE_DEPTH = 1000
FASTEST = ["metrics_period_s=0.01", "marker_period_s=0.01", "sth_update_s=0.1"]
IDLE_END_S = 3.0  # the receiver stops this long after its last message


def _qos():  # type: ignore[no-untyped-def]
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE)


def _loadavg() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "n/a"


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
    """Publishes rate * seconds Imu samples, each when due: sleeps (no busy wait), late ones at once."""
    import rclpy
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    pub = node.create_publisher(Imu, "/imu", _qos())
    while pub.get_subscription_count() < 1:  # the node or echo; main has checked the receiver
        time.sleep(0.05)
    time.sleep(1.0)
    n = int(rate * seconds)
    msg = Imu()
    msg.header.frame_id = "imu"
    period = 1.0 / rate
    late: list[float] = []
    last_stamp = 0
    start = time.perf_counter()
    for k in range(n):
        target = start + k * period
        now = time.perf_counter()
        if target > now:
            time.sleep(target - now)
        late.append(time.perf_counter() - target)
        stamp = max(time.time_ns(), last_stamp + 1)  # strictly increasing, as a driver's stamps are
        last_stamp = stamp
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        msg.linear_acceleration.z = 9.80665 + 0.5 * ((k % 100) / 50.0 - 1.0)
        pub.publish(msg)
    elapsed = time.perf_counter() - start
    late.sort()
    print(json.dumps({"sent": n, "seconds": elapsed, "late_p50_us": 1e6 * late[len(late) // 2],
                      "late_p99_us": 1e6 * late[int(0.99 * (len(late) - 1))]}), flush=True)
    time.sleep(1.0)
    node.destroy_node()
    rclpy.try_shutdown()


def run_receiver(all_outputs: bool, hang_s: float, out: str) -> None:
    """Counts every output topic's messages (raw), latency of the joint states; see the module docstring.

    No executor: one wait set (rclpy's own binding, as its executors use) holds every subscription, and
    each wake-up drains every queue with take loops, so the receiver costs a few us per message."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from rclpy.signals import SignalHandlerOptions

    from seated_occupant.live.topics import DIAGNOSTICS, JOINT_STATES, output_topics
    from seated_occupant.ros.messages import message_class, qos_profile

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("bench_receiver", start_parameter_services=False)
    topics = [JOINT_STATES] + ([t for t in output_topics() if t not in (JOINT_STATES, DIAGNOSTICS)]
                               if all_outputs else [])
    counts: Counter[str] = Counter()
    latencies: list[int] = []
    stamp = struct.Struct("<iI")
    subs = [(topic.name, topic is JOINT_STATES, node.create_subscription(
        message_class(topic.ros_type), "/" + topic.name, lambda _: None,
        _qos() if topic is JOINT_STATES else qos_profile(topic.qos), raw=True)) for topic in topics]
    while any(sub.get_publisher_count() < 1 for _, _, sub in subs):
        time.sleep(0.05)
    time.sleep(1.0)  # the publishers' side of the discovery
    print("ready", flush=True)
    context = node.context
    wait_set = rclpy_implementation.WaitSet(len(subs), 0, 0, 0, 0, 0, context.handle)
    deadline = time.monotonic() + hang_s
    cpu_start = time.process_time()
    last = time.monotonic() + 30.0  # the publisher starts and waits 1 s: do not stop before it has
    while time.monotonic() < deadline and time.monotonic() - last < IDLE_END_S:
        wait_set.clear_entities()
        for _, _, sub in subs:
            wait_set.add_subscription(sub.handle)
        wait_set.wait(100_000_000)
        for name, latency, sub in subs:
            handle, kind = sub.handle, sub.msg_type
            while True:
                taken = handle.take_message(kind, True)
                if taken is None:
                    break
                if latency:
                    sec, nsec = stamp.unpack_from(taken[0], 4)
                    latencies.append(time.time_ns() - (sec * 1_000_000_000 + nsec))
                counts[name] += 1
                last = time.monotonic()
    latencies.sort()
    Path(out).write_text(json.dumps({"received": dict(counts), "subscribed": [t.name for t in topics],
                                     "cpu_s": time.process_time() - cpu_start, "latency_ns": latencies}))
    node.destroy_node()
    rclpy.try_shutdown()


def run_echo(out: str) -> None:
    import rclpy
    from sensor_msgs.msg import Imu, JointState

    rclpy.init()
    node = rclpy.create_node("bench_echo")
    pub = node.create_publisher(JointState, "occupant/joint_states", _qos())
    counts = [0, 0]

    def on_imu(msg: Imu) -> None:
        counts[0] += 1
        out = JointState()
        out.header = msg.header
        out.position = [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z]
        pub.publish(out)
        counts[1] += 1

    node.create_subscription(Imu, "imu", on_imu, _qos())
    print("ready", flush=True)
    try:
        _spin_until_shutdown(node)
    finally:
        Path(out).write_text(json.dumps({"node_received": counts[0], "node_used": counts[0],
                                         "published": {"occupant/joint_states": counts[1]}}))


def _typed(text: str) -> int | float | str:
    """A NAME=VALUE parameter's value: an integer, a number, or the text (a node double takes an integer)."""
    for kind in (int, float):
        try:
            return kind(text)  # type: ignore[no-any-return]
        except ValueError:
            pass
    return text


def run_node(out: str, extra: list[str]) -> None:
    """The real node; hooks count its input callbacks (time and samples each) and its publishes."""
    import rclpy
    from rclpy.parameter import Parameter

    from seated_occupant.ros.node import OccupantNode

    rclpy.init()
    overrides = [Parameter("qos_overrides./imu.subscription.reliability", value="reliable"),
                 Parameter("qos_overrides./imu.subscription.depth", value=RELIABLE_DEPTH)]
    for item in extra:
        name, value = item.split("=", 1)
        overrides.append(Parameter(name, value=_typed(value)))
    node = OccupantNode(parameter_overrides=overrides)
    published: Counter[str] = Counter()
    for pub in node.publishers:
        def counting(msg: Any, _publish: Any = pub.publish, _name: str = pub.topic_name.lstrip("/")) -> None:
            _publish(msg)
            published[_name] += 1
        pub.publish = counting  # type: ignore[method-assign]
    status = node.pipeline.status
    calls: list[tuple[float, int]] = []  # (seconds, samples) of each batch the node processed
    clock: dict[str, float] = {}
    # The node's work on a batch of samples: pipeline, conversions, publishes (a node without the hook,
    # e.g. an older one, is measured by its counts only).
    process = getattr(node, "_process", None)
    callbacks = [0]

    def timed(samples: Any) -> None:
        if not clock:
            clock.update(cpu_start=time.process_time(), wall_start=time.perf_counter(), main_start=time.thread_time())
        start = time.perf_counter()
        assert process is not None
        process(samples)
        calls.append((time.perf_counter() - start, len(samples)))
        clock.update(cpu_end=time.process_time(), wall_end=time.perf_counter(), main_end=time.thread_time())

    if process is not None:
        node._process = timed  # type: ignore[method-assign]
    subscription = next(s for s in node.subscriptions if s.topic_name == "/imu")
    callback = subscription.callback

    def counted(raw: Any) -> None:
        callbacks[0] += 1
        callback(raw)

    subscription.callback = counted
    profile = None
    if os.environ.get("BENCH_PROFILE"):  # cProfile of the node process, for finding where the time goes
        import cProfile

        profile = cProfile.Profile(time.thread_time)  # main-thread CPU, not wall
        profile.enable()
    print("ready", flush=True)
    try:
        _spin_until_shutdown(node)
    finally:
        if profile is not None:
            profile.disable()
            profile.dump_stats(os.environ["BENCH_PROFILE"])
        stats: dict[str, Any] = {"sensors_received": {s.value: c.received for s, c in status.sensors.items()},
                                 "sensors_used": {s.value: c.used for s, c in status.sensors.items()},
                                 "node_received": status.received, "node_used": status.used,
                                 "node_dropped": status.dropped, "published": dict(published),
                                 "callbacks": callbacks[0], "batches": len(calls)}
        if calls:
            per_message = sorted(t / max(k, 1) for t, k in calls for _ in range(max(k, 1)))
            batch_times = sorted(t for t, _ in calls)
            stats.update(p50_us=1e6 * per_message[len(per_message) // 2],
                         p99_us=1e6 * per_message[int(0.99 * (len(per_message) - 1))],
                         batch_p99_us=1e6 * batch_times[int(0.99 * (len(calls) - 1))],
                         batch_max_us=1e6 * batch_times[-1],
                         samples_per_batch=sum(k for _, k in calls) / len(calls),
                         samples_per_callback=sum(k for _, k in calls) / max(callbacks[0], 1),
                         cpu_share=(clock["cpu_end"] - clock["cpu_start"]) / max(
                             clock["wall_end"] - clock["wall_start"], 1e-9),
                         main_thread_cpu_share=(clock["main_end"] - clock["main_start"]) / max(
                             clock["wall_end"] - clock["wall_start"], 1e-9),
                         cpu_us_per_sample=1e6 * (clock["cpu_end"] - clock["cpu_start"]) / max(status.received, 1))
        Path(out).write_text(json.dumps(stats))


def in_process_cost(n: int = 20000) -> dict[str, float]:
    """CPU time per input sample of the node's work without DDS (process_time, so other load on the
    machine counts less than in wall time): the pipeline one sample at a time and in bursts of 64 (what
    the node does with a queue), and the node's encoding of the messages, default and fastest periods."""
    import numpy as np

    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.pipeline import LivePipeline, warm_up
    from seated_occupant.ros.messages import Converter
    from seated_occupant.ros.wire import WireEncoder

    warm_up()
    stamps = 10**18 + np.arange(n, dtype=np.int64) * 500_000
    accel = np.zeros((n, 3))
    accel[:, 2] = 9.80665 + 0.5 * np.sin(np.arange(n) * 2 * np.pi * 4 / 2000.0)
    z, stamp_list = accel[:, 2].tolist(), stamps.tolist()
    out: dict[str, float] = {}
    for label, settings in (("default", LiveSettings()), ("fastest", LiveSettings(
            metrics_period_s=0.01, marker_period_s=0.01, sth_update_s=0.1))):
        pipeline, convert = LivePipeline(settings), Converter()
        start = time.process_time()
        emissions = [pipeline.push(s, 0.0, 0.0, v).emissions for s, v in zip(stamp_list, z, strict=True)]
        middle = time.process_time()
        for batch in emissions:
            for e in batch:
                convert(e)
        end = time.process_time()
        encoder = WireEncoder()
        encoder.prepare([e for batch in emissions[-2000:] for e in batch])  # layouts are built at node start
        encode_start = time.process_time()
        for batch in emissions:  # what the node does: serialized bytes, rclpy messages for the STH arrays
            for e in batch:
                if encoder.emission(e) is None:
                    convert(e)
        encode_end = time.process_time()
        pipeline = LivePipeline(settings)
        burst_start = time.process_time()
        for k in range(0, n, 64):
            pipeline.push_columns(stamps[k:k + 64], accel[k:k + 64])
        out[f"pipeline_us_{label}"] = 1e6 * (middle - start) / n
        out[f"pipeline_burst64_us_{label}"] = 1e6 * (time.process_time() - burst_start) / n
        out[f"convert_us_{label}"] = 1e6 * (end - middle) / n
        out[f"encode_us_{label}"] = 1e6 * (encode_end - encode_start) / n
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
    raise RuntimeError(f"process {proc.args!r} ended before it was ready (exit {proc.wait()})")


def stop_target(target: subprocess.Popen[str]) -> bool:
    """SIGINT to the target's process group; whether it stopped within 30 s (else it is killed)."""
    import signal

    os.killpg(target.pid, signal.SIGINT)
    try:
        target.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(target.pid, signal.SIGKILL)
        target.wait()
        return False
    return True


def trial(kind: str, rate: float, seconds: float, node_params: list[str] | None = None,
          executor: str = "single", all_outputs: bool = False) -> dict[str, Any]:
    """One run: the target (node or echo), the receiver, a paced publisher. Returns the three counts."""
    with tempfile.TemporaryDirectory() as tmp:
        node_out, receiver_out = os.path.join(tmp, "node.json"), os.path.join(tmp, "receiver.json")
        os.environ["BENCH_EXECUTOR"] = executor
        target = _start(["node", node_out, *(node_params or [])] if kind == "node" else ["echo", node_out])
        os.environ.pop("BENCH_EXECUTOR")
        _wait_ready(target)
        receiver = _start(["receiver", "all" if all_outputs else "joints", str(seconds * 5 + 120), receiver_out])
        _wait_ready(receiver)
        publisher = _start(["publisher", str(rate), str(seconds)])
        publisher_out, _ = publisher.communicate(timeout=seconds * 5 + 120)
        receiver.wait(timeout=seconds * 5 + 180)
        stopped = stop_target(target)
        got = json.loads(Path(receiver_out).read_text())
        node_data = json.loads(Path(node_out).read_text()) if stopped else {}
    sent = json.loads(publisher_out.strip().splitlines()[-1])
    n = sent["sent"]
    received: dict[str, int] = got["received"]
    published: dict[str, int] = node_data.pop("published", {})
    # Only what the receiver subscribed to (the node also publishes /diagnostics, to nobody here).
    transport_lost = {t: c - received.get(t, 0) for t, c in published.items()
                      if t in got["subscribed"] and c != received.get(t, 0)}
    joints = "occupant/joint_states"
    used = node_data.get("node_used", -1)
    held = stopped and used == n and published.get(joints) == used and not transport_lost
    lat = got["latency_ns"]
    result: dict[str, Any] = {
        "kind": kind, "executor": executor, "rate_hz": rate, "all_outputs": all_outputs, "held": held,
        "sent": n, "publisher_late_p99_us": round(sent["late_p99_us"]),
        "node_received": node_data.get("node_received"), "node_used": used,
        "joint_states_published": published.get(joints), "joint_states_received": received.get(joints, 0),
        "topics_published": len(published),
        "messages_published": sum(c for t, c in published.items() if t in got["subscribed"]),
        "messages_received": sum(received.values()), "lost_per_topic": transport_lost,
        "stopped_on_sigint": stopped, "receiver_cpu_s": round(got["cpu_s"], 2), "loadavg": _loadavg(),
        "published": published, "received": received}
    if lat:
        result.update(latency_p50_ms=lat[len(lat) // 2] / 1e6, latency_p99_ms=lat[int(0.99 * (len(lat) - 1))] / 1e6)
    result.update(node_data)
    print(json.dumps(result), flush=True)
    return result


def _counts(r: dict[str, Any]) -> str:
    return (f"sent {r['sent']}, node used {r['node_used']}, joint states published {r['joint_states_published']} "
            f"received {r['joint_states_received']}, all topics published {r['messages_published']} received "
            f"{r['messages_received']}")


def _held(flag: bool) -> str:
    return "HELD" if flag else "NOT HELD"


def all_outputs_section(seconds: float, summary: list[str]) -> list[dict[str, Any]]:
    print("4. 2 kHz with every output at its fastest, every output subscribed, three runs", flush=True)
    runs = [trial("node", 2000.0, seconds, FASTEST, all_outputs=True) for _ in range(3)]
    best = max(runs, key=lambda r: (r["held"], r["joint_states_received"], r["messages_received"]))
    summary.append(f"4. 2 kHz, every output at its fastest and subscribed (best of 3): {_held(best['held'])}; "
                   f"{sum(r['held'] for r in runs)}/3 held; best: {_counts(best)}; per-message p99 "
                   f"{best.get('p99_us', float('nan')):.0f} us; load {best['loadavg']}")
    return runs


def period_section(period: float, seconds: float, summary: list[str]) -> dict[str, Any]:
    """``processing_period_s``: the node at 0 (each message as it arrives) and at ``period``, beside the echo,
    at 1 kHz with the default outputs, in alternating runs (echo, 0, period; three rounds): CPU per floor
    sample with its ratio per round, latency beside the echo's, and whether every sample went through."""
    print(f"6. processing_period_s 0 against {period:g} s at 1 kHz beside the echo, alternating, three rounds",
          flush=True)
    runs: dict[str, list[dict[str, Any]]] = {"echo": [], "0": [], "period": []}
    for _ in range(3):
        runs["echo"].append(trial("echo", 1000.0, seconds))
        runs["0"].append(trial("node", 1000.0, seconds))
        runs["period"].append(trial("node", 1000.0, seconds, [f"processing_period_s={period!r}"]))
    nan = float("nan")

    def median(kind: str, field: str) -> float:
        return statistics.median(r.get(field, nan) for r in runs[kind])

    cpu_ratios = [p.get("cpu_us_per_sample", nan) / z.get("cpu_us_per_sample", nan)
                  for z, p in zip(runs["0"], runs["period"], strict=True)]
    out: dict[str, Any] = {kind: {field: median(kind, field) for field in (
        "cpu_share", "cpu_us_per_sample", "latency_p50_ms", "latency_p99_ms")} for kind in runs}
    out.update(period_s=period, cpu_ratio_per_round=cpu_ratios,
               held={kind: [r["held"] for r in rs] for kind, rs in runs.items()})
    echo = out["echo"]
    lines = [f"6. processing_period_s at 1 kHz, default outputs, {seconds:g} s runs (medians of 3; alternating):"]
    for kind, label in (("0", "0 (per message)"), ("period", f"{period:g} s")):
        m = out[kind]
        lines.append(f"   node {label}: CPU {100 * m['cpu_share']:.1f} % of a core, {m['cpu_us_per_sample']:.0f} us "
                     f"per floor sample; latency p50 {m['latency_p50_ms']:.2f} ms p99 {m['latency_p99_ms']:.2f} ms "
                     f"(echo p50 {echo['latency_p50_ms']:.2f} p99 {echo['latency_p99_ms']:.2f}; p99 ratio "
                     f"{m['latency_p99_ms'] / echo['latency_p99_ms']:.2f}); received == sent in "
                     f"{sum(r['held'] for r in runs[kind])}/3")
    lines.append(f"   CPU per floor sample, {period:g} s / 0, per round: {', '.join(f'{r:.2f}' for r in cpu_ratios)}; "
                 f"load {_loadavg()}")
    summary.append("\n".join(lines))
    return out


def main() -> int:
    modes = ("publisher", "receiver", "echo", "node")
    if len(sys.argv) > 1 and sys.argv[1] in modes:
        mode, rest = sys.argv[1], sys.argv[2:]
        if mode == "publisher":
            run_publisher(float(rest[0]), float(rest[1]))
        elif mode == "receiver":
            run_receiver(rest[0] == "all", float(rest[1]), rest[2])
        elif mode == "echo":
            run_echo(rest[0])
        else:
            run_node(rest[0], rest[1:])
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs")
    parser.add_argument("--cost-only", action="store_true", help="only the in-process cost per sample")
    parser.add_argument("--latency-only", action="store_true", help="only sections 0 and 2 (latency beside the echo)")
    parser.add_argument("--all-outputs-only", action="store_true",
                        help="only section 4 (2 kHz with every output at its fastest), three runs")
    parser.add_argument("--no-events", action="store_true", help="skip section 5 (EventsExecutor)")
    parser.add_argument("--period", type=float, default=0.02, metavar="S",
                        help="processing_period_s of section 6 (default 0.02)")
    parser.add_argument("--period-only", action="store_true",
                        help="only section 6 (processing_period_s 0 against --period, beside the echo)")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "91")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    drop_s, latency_s, rate_s = (5.0, 3.0, 2.0) if args.quick else (60.0, 10.0, 4.0)
    summary: list[str] = [f"load average at start: {_loadavg()} (2 cores; above about 1 the numbers are from a "
                          "loaded machine)"]
    report: dict[str, object] = {}
    if args.period_only:
        report["processing_period"] = period_section(args.period, latency_s, summary)
        print(json.dumps(report, indent=2))
        print("\n".join(["summary:", *summary]), flush=True)
        return 0
    if args.all_outputs_only:
        report["all_outputs_2khz"] = all_outputs_section(latency_s, summary)
        print(json.dumps(report, indent=2))
        print("\n".join(["summary:", *summary]), flush=True)
        return 0
    print("0. in-process CPU cost per sample (no DDS)", flush=True)
    cost = in_process_cost()
    report["in_process"] = cost
    summary.append(f"0. in-process CPU per sample: pipeline {cost['pipeline_us_default']:.1f} us one by one, "
                   f"{cost['pipeline_burst64_us_default']:.1f} us in bursts of 64, encoding "
                   f"{cost['encode_us_default']:.1f} us (rclpy message objects "
                   f"{cost['convert_us_default']:.1f} us), default periods; fastest periods "
                   f"{cost['pipeline_us_fastest']:.1f} / {cost['pipeline_burst64_us_fastest']:.1f} / "
                   f"{cost['encode_us_fastest']:.1f} ({cost['convert_us_fastest']:.1f}) us; load {_loadavg()}")
    if args.cost_only:
        print("\n".join(["summary:", *summary]), flush=True)
        return 0
    if not args.latency_only:
        print("1. 1 kHz, reliable, node", flush=True)
        drop = trial("node", 1000.0, drop_s)
        report["drop_1khz"] = drop
        summary.append(f"1. 1 kHz for {drop_s:g} s: {_held(drop['held'])}; {_counts(drop)}; per-message p50 "
                       f"{drop.get('p50_us', float('nan')):.0f} us p99 {drop.get('p99_us', float('nan')):.0f} us "
                       f"(aim <= 1000); CPU {100 * drop.get('cpu_share', float('nan')):.0f} % of a core; "
                       f"load {drop['loadavg']}")
    print("2. latency at 1 kHz, echo and node interleaved, three each", flush=True)
    runs: dict[str, list[dict[str, Any]]] = {"echo": [], "node": []}
    for _ in range(3):
        for kind in ("echo", "node"):
            runs[kind].append(trial(kind, 1000.0, latency_s))
    latency = {kind: {q: statistics.median(r.get(q, float("nan")) for r in rs)
                      for q in ("latency_p50_ms", "latency_p99_ms")} for kind, rs in runs.items()}
    ratio99 = latency["node"]["latency_p99_ms"] / latency["echo"]["latency_p99_ms"]
    report["latency"] = {**latency, "ratio_p50": latency["node"]["latency_p50_ms"] / latency["echo"]["latency_p50_ms"],
                         "ratio_p99": ratio99}
    summary.append(f"2. latency at 1 kHz (medians of 3): node p50 {latency['node']['latency_p50_ms']:.2f} ms p99 "
                   f"{latency['node']['latency_p99_ms']:.2f} ms, echo p50 {latency['echo']['latency_p50_ms']:.2f} ms "
                   f"p99 {latency['echo']['latency_p99_ms']:.2f} ms; p99 ratio {ratio99:.2f} "
                   f"({'HELD' if ratio99 <= 1.5 else 'NOT HELD'} against 1.5); losses "
                   f"{[r['sent'] - r['joint_states_received'] for r in runs['node']]} node, "
                   f"{[r['sent'] - r['joint_states_received'] for r in runs['echo']]} echo; load {_loadavg()}")
    if args.latency_only:
        print(json.dumps(report, indent=2))
        print("\n".join(["summary:", *summary]), flush=True)
        return 0
    print("3. highest rate without loss (best of three)", flush=True)
    highest: dict[str, float] = {}
    for kind in ("echo", "node"):
        highest[kind] = 0.0
        for rate in (1000.0, 2000.0, 3000.0, 4000.0, 6000.0, 8000.0):
            if not any(trial(kind, rate, rate_s)["held"] for _ in range(3)):
                break
            highest[kind] = rate
    report["highest_rate_hz"] = highest
    summary.append(f"3. highest rate held (best of 3, {rate_s:g} s runs, default periods): node "
                   f"{highest['node']:g} Hz, echo {highest['echo']:g} Hz; 2 kHz "
                   f"{_held(highest['node'] >= 2000)}; load {_loadavg()}")
    report["all_outputs_2khz"] = all_outputs_section(latency_s, summary)
    if not args.no_events:
        print("5. the node under rclpy.experimental.EventsExecutor, 1 kHz (three runs if the first works)",
              flush=True)
        events = [trial("node", 1000.0, latency_s, executor="events")]
        if events[0]["held"] and events[0]["stopped_on_sigint"]:
            events += [trial("node", 1000.0, latency_s, executor="events") for _ in range(2)]
        report["events_executor"] = {
            "latency_p50_ms": statistics.median(r.get("latency_p50_ms", float("nan")) for r in events),
            "latency_p99_ms": statistics.median(r.get("latency_p99_ms", float("nan")) for r in events),
            "lost": [r["sent"] - r["joint_states_received"] for r in events],
            "stopped_on_sigint": [r["stopped_on_sigint"] for r in events]}
        summary.append(f"5. EventsExecutor at 1 kHz: {report['events_executor']}; load {_loadavg()}")
    report["processing_period"] = period_section(args.period, latency_s, summary)
    print(json.dumps(report, indent=2))
    print("\n".join(["summary:", *summary]), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
