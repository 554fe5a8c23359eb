"""The occupant node with five sensors over DDS, beside a bare rclpy echo (issue 18, Performance).

    python benchmarks/bench_node_sensors.py                      # 60 s bag, three runs each, about 12 minutes
    python benchmarks/bench_node_sensors.py --seconds 10 --runs 1  # a quick check of the script
    python benchmarks/bench_node_sensors.py --period 0.02        # the node with processing_period_s

A five-sensor bag (``make_bag --sensors seat,backrest,feet,head --sensor-rate head=200``: floor, seat,
backrest and feet at 1 kHz, head at 200 Hz, a class C road) is replayed at 1 x with reliable QoS overrides
(``replay --qos-profile-overrides-path``, depth 20000) into the target: the real OccupantNode with every
sensor configured, reliable deep inputs and per-sample outputs (``benchmarks/bench_node.py``'s node mode,
which counts its publishes and its CPU), or the bare echo (``/imu`` to ``occupant/joint_states``). One
receiver subscribes raw to every input topic and every output topic the pipeline lists, counts them, and takes
the latency of each joint state as its arrival minus the arrival of the ``/imu`` message of the same stamp
(the bag's stamps are not the wall clock). Runs alternate node and echo. Each run reports received == sent on
every input (the node's counts against the bag's) and every output (the receiver's against the node's
publishes), the node's CPU per floor sample, and the latency p50 / p99 beside the echo's.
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

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_node import IDLE_END_S, RELIABLE_DEPTH, _loadavg, _wait_ready, stop_target  # noqa: E402

SENSORS = ("seat", "backrest", "feet", "head")
REPLAY_DEPTH = 20000
INPUTS = ("/imu", *(f"/{s}_imu" for s in SENSORS))
SENSOR_PARAMS = [f"{s}_input_type=imu" for s in SENSORS] + [  # 20 s of every input's queue, the floor's too
    f"qos_overrides.{t}.subscription.{k}" for t in INPUTS for k in ("reliability=reliable", "depth=20000")] + [
    f"qos_overrides./occupant/{t}.publisher.depth=20000" for t in ("joint_states", "head/accel", "trunk/accel")]


def _node_topics() -> list[Any]:
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.pipeline import LivePipeline
    from seated_occupant.live.topics import DIAGNOSTICS

    settings = LiveSettings(**{f"{s}_input_type": "imu" for s in SENSORS})
    return [t for t in LivePipeline(settings).topics if t is not DIAGNOSTICS]


def run_receiver(hang_s: float, out: str) -> None:
    """Counts every input and output topic (raw), and the joint states' latency behind their /imu message."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import Imu

    from seated_occupant.live.topics import JOINT_STATES
    from seated_occupant.ros.messages import message_class, qos_profile

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("bench_receiver", start_parameter_services=False)
    reliable = QoSProfile(depth=RELIABLE_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    subs = [(name, node.create_subscription(Imu, name, lambda _: None, reliable, raw=True)) for name in INPUTS]
    subs += [("/" + t.name, node.create_subscription(message_class(t.ros_type), "/" + t.name, lambda _: None,
                                                     reliable if t is JOINT_STATES else qos_profile(t.qos), raw=True))
             for t in _node_topics()]
    while any(sub.get_publisher_count() < 1 for name, sub in subs if name == "/occupant/joint_states"):
        time.sleep(0.05)  # the target's side of the discovery (the replay is not up yet)
    time.sleep(1.0)
    print("ready", flush=True)
    stamp = struct.Struct("<iI")
    counts: Counter[str] = Counter()
    arrived: dict[int, int] = {}
    latencies: list[int] = []
    wait_set = rclpy_implementation.WaitSet(len(subs), 0, 0, 0, 0, 0, node.context.handle)
    deadline, last = time.monotonic() + hang_s, time.monotonic() + 60.0
    while time.monotonic() < deadline and time.monotonic() - last < IDLE_END_S:
        wait_set.clear_entities()
        for _, sub in subs:
            wait_set.add_subscription(sub.handle)
        wait_set.wait(100_000_000)
        for name, sub in subs:
            while (taken := sub.handle.take_message(sub.msg_type, True)) is not None:
                now = time.time_ns()
                counts[name] += 1
                last = time.monotonic()
                if name in ("/imu", "/occupant/joint_states"):
                    sec, nsec = stamp.unpack_from(taken[0], 4)
                    key = sec * 1_000_000_000 + nsec
                    if name == "/imu":
                        arrived[key] = now
                    elif key in arrived:
                        latencies.append(now - arrived.pop(key))
    latencies.sort()
    Path(out).write_text(json.dumps({"received": dict(counts), "latency_ns": latencies}))
    node.destroy_node()
    rclpy.try_shutdown()


def _start(args: list[str], script: Path) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, str(script), *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)


def _bag_counts(bag: Path) -> dict[str, int]:
    from seated_occupant.io.bag_reader import open_bag

    return {t.name: t.message_count for t in open_bag(bag).topics if t.name in INPUTS}


def trial(kind: str, bag: Path, sent: dict[str, int], seconds: float, period: float) -> dict[str, Any]:
    """One replay of the bag into the node or the echo, with the receiver; the counts, CPU and latency."""
    with tempfile.TemporaryDirectory() as tmp:
        node_out, receiver_out = os.path.join(tmp, "node.json"), os.path.join(tmp, "receiver.json")
        params = [*SENSOR_PARAMS, *([f"processing_period_s={period!r}"] if period else [])]
        target = _start(["node", node_out, *params] if kind == "node" else ["echo", node_out], HERE / "bench_node.py")
        _wait_ready(target)
        receiver = _start(["receiver", str(seconds * 5 + 120), receiver_out], Path(__file__))
        _wait_ready(receiver)
        qos = Path(tmp) / "qos.yaml"
        # The replay's writers keep 20 s too: a reliable keep-last writer drops what a reader starved of CPU
        # has not acknowledged within its depth (1000 lost a few hundred samples per input at load 7).
        qos.write_text("".join(f"{t}:\n  reliability: reliable\n  depth: {REPLAY_DEPTH}\n" for t in INPUTS))
        replay = subprocess.run([Path(sys.executable).parent / "replay", str(bag), "--topics", *INPUTS,
                                 "--qos-profile-overrides-path", str(qos), "--wait-for-subscribers",
                                 "--wait-timeout", "120"], capture_output=True, text=True, timeout=seconds * 5 + 180)
        receiver.wait(timeout=seconds * 5 + 180)
        stopped = stop_target(target)
        got = json.loads(Path(receiver_out).read_text())
        node_data = json.loads(Path(node_out).read_text()) if stopped else {}
    received: dict[str, int] = got["received"]
    published = {"/" + t: c for t, c in node_data.pop("published", {}).items() if t != "diagnostics"}
    node_inputs = {"/imu": node_data.get("node_received", -1), **{
        f"/{s}_imu": c for s, c in node_data.get("sensors_received", {}).items()}}
    inputs_held = all(node_inputs.get(t) == n for t, n in sent.items()) if kind == "node" else (
        node_data.get("node_received") == sent["/imu"])
    outputs_lost = {t: c - received.get(t, 0) for t, c in published.items() if c != received.get(t, 0)}
    lat = got["latency_ns"]
    result: dict[str, Any] = {
        "kind": kind, "period_s": period, "replay_exit": replay.returncode, "stopped_on_sigint": stopped,
        "sent": sent, "node_inputs": node_inputs if kind == "node" else {"/imu": node_data.get("node_received")},
        "receiver_inputs": {t: received.get(t, 0) for t in INPUTS},
        "inputs_held": inputs_held,  # the target's counts (the receiver may miss the first ms while it matches)
        "outputs_held": not outputs_lost and bool(published), "outputs_lost": outputs_lost,
        "output_topics": len(published), "output_messages": sum(published.values()), "loadavg": _loadavg(),
        "cpu_share": node_data.get("cpu_share"), "cpu_us_per_floor_sample": node_data.get("cpu_us_per_sample")}
    if lat:
        result.update(latency_p50_ms=lat[len(lat) // 2] / 1e6, latency_p99_ms=lat[int(0.99 * (len(lat) - 1))] / 1e6,
                      latency_samples=len(lat))
    print(json.dumps(result), flush=True)
    return result


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "receiver":
        run_receiver(float(sys.argv[2]), sys.argv[3])
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="bag length (default 60 s)")
    parser.add_argument("--runs", type=int, default=3, help="runs of the node and of the echo (default 3)")
    parser.add_argument("--period", type=float, default=0.0, help="the node's processing_period_s (default 0)")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "92")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    start_load = _loadavg()
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "five"
        made = subprocess.run([Path(sys.executable).parent / "make_bag", str(bag), "--signal", "road", "--class", "C",
                               "--speed", "20", "--duration", f"{args.seconds:g}", "--rate", "1000", "--sensors",
                               ",".join(SENSORS), "--sensor-rate", "head=200", "--seed", "1", "--quiet"],
                              capture_output=True, text=True, timeout=1800)
        if made.returncode != 0:
            print(made.stderr, file=sys.stderr)
            return 1
        sent = _bag_counts(bag)
        print(f"bag: {sent}", flush=True)
        runs: dict[str, list[dict[str, Any]]] = {"node": [], "echo": []}
        for _ in range(args.runs):
            for kind in ("node", "echo"):
                runs[kind].append(trial(kind, bag, sent, args.seconds, args.period))
    nan = float("nan")

    def median(kind: str, field: str) -> float:
        return statistics.median((r.get(field) or nan) for r in runs[kind])

    node, echo = runs["node"], runs["echo"]
    print("summary:")
    print(f"load average at start: {start_load}; at the end: {_loadavg()} (2 cores)")
    print(f"five-sensor replay at 1 x, {args.seconds:g} s, {args.runs} run(s), processing_period_s {args.period:g}: "
          f"sent {sent}")
    print(f"  inputs received == sent (the node's counts): {sum(r['inputs_held'] for r in node)}/{len(node)} runs; "
          f"per run {[r['node_inputs'] for r in node]}")
    print(f"  outputs received == published, every topic: {sum(r['outputs_held'] for r in node)}/{len(node)} runs "
          f"({node[0]['output_topics']} topics, {[r['output_messages'] for r in node]} messages; lost "
          f"{[r['outputs_lost'] for r in node]})")
    print(f"  node CPU (medians): {100 * median('node', 'cpu_share'):.1f} % of a core, "
          f"{median('node', 'cpu_us_per_floor_sample'):.0f} us per floor sample")
    print(f"  latency /imu -> joint_states (medians): node p50 {median('node', 'latency_p50_ms'):.2f} ms p99 "
          f"{median('node', 'latency_p99_ms'):.2f} ms; echo p50 {median('echo', 'latency_p50_ms'):.2f} ms p99 "
          f"{median('echo', 'latency_p99_ms'):.2f} ms; p99 ratio "
          f"{median('node', 'latency_p99_ms') / median('echo', 'latency_p99_ms'):.2f}; echo received == sent on "
          f"/imu {sum(r['inputs_held'] for r in echo)}/{len(echo)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
