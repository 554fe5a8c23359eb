"""Live == offline with extra sensors: a ``make_bag --sensors seat,head`` bag (floor and seat at 1 kHz, head at
200 Hz) replayed into ``occupant_node`` with the seat and head inputs configured, and recorded, equals
``process`` of the same bag (which reads the standard sensor topics by itself) on every topic the pipeline
lists for these settings, the measured-motion ones included (taken from ``LivePipeline.topics``, so that a
topic added to the pipeline is covered too): the same stamps, and no number different. The three inputs
arrive over DDS in whatever order the executor takes them; the merge's blocks do not depend on it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.live.topics import DIAGNOSTICS

BIN = Path(sys.executable).parent
PARAMS = {"sth_window_s": 10.0, "sth_resolution_hz": 0.5, "sth_update_s": 2.0}
SENSORS = {"seat_input_type": "imu", "head_input_type": "imu"}


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_the_node_with_seat_and_head_sensors_gives_the_messages_of_offline_processing(kit, replay_exe,
                                                                                    tmp_path: Path) -> None:
    topics = [t.name for t in LivePipeline(LiveSettings(**PARAMS, **SENSORS)).topics if t is not DIAGNOSTICS]
    assert {"comfort/seat/seat_factor", "comfort/overall/total_value", "transmissibility/floor_to_head/peak",
            "model_check/head_rms_ratio", "comfort/head_measured/rms"} <= set(topics)
    bag = tmp_path / "road"
    made = kit.run([BIN / "make_bag", bag, "--signal", "road", "--class", "C", "--speed", "15", "--duration", "15",
                    "--sensors", "seat,head", "--sensor-rate", "head=200", "--quiet"])
    assert made.returncode == 0, made.stderr
    deep = [a for t in topics for a in ("-p", f"qos_overrides./{t}.publisher.depth:=20000")]
    recorded = tmp_path / "recorded"
    kit.replay_into_node(replay_exe, bag, [*deep, *[a for k, v in {**PARAMS, **SENSORS}.items()
                                                    for a in ("-p", f"{k}:={v}")]],
                         ["/" + t for t in topics], recorded, inputs=("/imu", "/seat_imu", "/head_imu"))
    processed = tmp_path / "processed"
    done = kit.run([BIN / "process", bag, "--out", processed, "--no-plots",
                    *[a for k, v in PARAMS.items() for a in ("--param", f"{k}={v}")]], timeout=400)
    assert done.returncode == 0, done.stderr
    offline_bag = processed / "road" / "outputs"
    offline_topics = {name.lstrip("/") for name in kit.read_bag(offline_bag)} & set(topics)  # those with messages
    expected = sorted(offline_topics)
    assert {"comfort/seat/seat_factor", "comfort/overall/total_value", "model_check/head_rms_ratio"} <= set(expected)
    kit.assert_live_equals_offline(recorded, offline_bag, expected)
