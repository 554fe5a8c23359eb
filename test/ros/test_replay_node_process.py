"""The same bag through replay -> occupant node -> recorded outputs, and through `process`, gives the same
outputs: the same stamps on every recorded topic, and values within 1e-9 of each topic's r.m.s.

The node runs with a reliable, deep input queue (QoS overrides) and replay at half speed, so no sample is
lost on a loaded machine; everything else is the node's default. Independent reader: rosbags.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

BIN = Path(sys.executable).parent
# Every per-sample and periodic output that a 15 s bag produces (sth needs sth_window_s of data).
TOPICS = ["occupant/joint_states", "occupant/head/accel", "occupant/trunk/accel", "occupant/sth/linear",
          "occupant/sth/peak", "occupant/sth/curve", "occupant/markers", "comfort/floor/rms",
          "comfort/floor/running_rms", "comfort/floor/mtvv", "comfort/floor/vdv", "comfort/floor/crest_factor",
          "comfort/floor/msdv", "comfort/floor/exposure", "comfort/floor/spinal_dose", "comfort/head/rms",
          "comfort/head/vdv", "comfort/head/floor_ratio", "comfort/trunk/rms", "comfort/trunk/mtvv"]
PARAMS = {"sth_window_s": "10.0", "sth_resolution_hz": "0.5", "sth_update_s": "2.0"}


def _numbers(message: object) -> np.ndarray:
    """Every number of an output message except its stamp, flattened."""
    if hasattr(message, "markers"):
        return np.concatenate([np.array([[p.x, p.y, p.z] for p in m.points]).ravel() for m in message.markers])
    if hasattr(message, "position"):
        return np.concatenate([message.position, message.velocity])
    if hasattr(message, "accel"):
        a = message.accel
        return np.array([a.linear.x, a.linear.y, a.linear.z, a.angular.x, a.angular.y, a.angular.z])
    if hasattr(message, "vector"):
        return np.array([message.vector.x, message.vector.y, message.vector.z])
    return np.asarray(message.data, dtype=np.float64)


def _by_stamp(kit, messages: list) -> dict[int, np.ndarray]:
    """Numbers by header stamp (by position for the headerless Float64MultiArray curves)."""
    out = {}
    for k, (_, m) in enumerate(messages):
        if hasattr(m, "header"):
            key = kit.stamp_ns(m)
        elif hasattr(m, "markers"):
            key = kit.stamp_ns(m.markers[0])
        else:
            key = k
        out[key] = _numbers(m)
    return out


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_replay_into_the_node_equals_offline_process(kit, replay_exe, tmp_path: Path) -> None:
    bag = tmp_path / "road"
    made = kit.run([BIN / "make_bag", bag, "--signal", "road", "--class", "C", "--speed", "15", "--duration", "15",
                    "--quiet"])
    assert made.returncode == 0, made.stderr
    recorded = tmp_path / "recorded"
    kit.replay_into_node(replay_exe, bag, [a for k, v in PARAMS.items() for a in ("-p", f"{k}:={v}")],
                         ["/" + t for t in TOPICS], recorded, rate=0.5)
    processed = tmp_path / "processed"
    done = kit.run([BIN / "process", bag, "--out", processed, "--no-plots",
                    *[a for k, v in PARAMS.items() for a in ("--param", f"{k}={v}")]], timeout=400)
    assert done.returncode == 0, done.stderr
    live_bag, offline_bag = kit.read_bag(recorded), kit.read_bag(processed / "road" / "outputs")
    for topic in TOPICS:
        live = _by_stamp(kit, live_bag.get("/" + topic, []))
        offline = _by_stamp(kit, offline_bag.get("/" + topic, []))
        assert live, f"{topic}: nothing recorded from the node"
        assert sorted(live) == sorted(offline), f"{topic}: stamps differ ({len(live)} live, {len(offline)} offline)"
        values = np.concatenate([offline[s] for s in sorted(offline)])
        difference = np.concatenate([live[s] - offline[s] for s in sorted(offline)])
        rms = float(np.sqrt(np.mean(values ** 2)))
        assert np.max(np.abs(difference)) <= 1e-9 * max(rms, np.finfo(float).tiny), topic
