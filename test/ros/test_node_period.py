"""``processing_period_s`` > 0 gives the same messages as per-message processing: a road bag replayed into
``occupant_node -p processing_period_s:=0.02`` and recorded equals ``process`` of the same bag (the
per-message path is held to that by ``test_replay_node_process.py``) on every topic the pipeline lists for
these settings, taken from ``LivePipeline.topics`` so that a topic added to the pipeline is covered too.

Compared with ``process --compare``'s own comparison (:func:`~seated_occupant.offline.compare.compare_output_bags`):
the same stamps, and no number different. Independent reader: rosbags, through the package's bag reader.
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
PERIOD_S = 0.02


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_a_processing_period_gives_the_messages_of_offline_processing(kit, replay_exe, tmp_path: Path) -> None:
    topics = [t.name for t in LivePipeline(LiveSettings(**PARAMS, processing_period_s=PERIOD_S)).topics
              if t is not DIAGNOSTICS]
    bag = tmp_path / "road"
    made = kit.run([BIN / "make_bag", bag, "--signal", "road", "--class", "C", "--speed", "15", "--duration", "15",
                    "--quiet"])
    assert made.returncode == 0, made.stderr
    deep = [a for t in topics for a in ("-p", f"qos_overrides./{t}.publisher.depth:=20000")]
    recorded = tmp_path / "recorded"
    kit.replay_into_node(replay_exe, bag, ["-p", f"processing_period_s:={PERIOD_S}", *deep,
                                           *[a for k, v in PARAMS.items() for a in ("-p", f"{k}:={v}")]],
                         ["/" + t for t in topics], recorded)
    processed = tmp_path / "processed"
    done = kit.run([BIN / "process", bag, "--out", processed, "--no-plots",
                    *[a for k, v in PARAMS.items() for a in ("--param", f"{k}={v}")]], timeout=400)
    assert done.returncode == 0, done.stderr
    offline_bag = processed / "road" / "outputs"
    offline_topics = {name.lstrip("/") for name in kit.read_bag(offline_bag)}  # those with messages
    expected = sorted(set(topics) & offline_topics)
    assert "occupant/joint_states" in expected and "comfort/floor/rms" in expected and len(expected) >= 15, expected
    kit.assert_live_equals_offline(recorded, offline_bag, expected)
