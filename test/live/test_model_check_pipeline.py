"""The model check through the live pipeline and the sensor merge: a make_bag --sensors head bag (its head is the
occupant model's response to its floor, plus the head sensor's noise) pushed as the node pushes it, the floor
and the head in turns; the same head doubled for a while; and a floor-only pipeline that gives none of it."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.cli import make_bag
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.live.diagnostics import OK, DiagnosticsReporter
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.model_check_emission import HEAD_RMS_RATIO, MODEL_CHECK_TOPICS
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.live.outputs import EventKind, EventLevel
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline

if TYPE_CHECKING:
    from pathlib import Path

G = 9.80665
SETTINGS = LiveSettings(head_input_type="imu", sth_window_s=20.0)


def _read(bag: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    chunks = list(AccelerationReader(bag, topic))
    return np.concatenate([c.stamps_ns for c in chunks]), np.concatenate([c.values for c in chunks])


@pytest.fixture(scope="module")
def signals(tmp_path_factory: pytest.TempPathFactory) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    out = tmp_path_factory.mktemp("model_check") / "head"
    assert make_bag.main([str(out), "--signal", "random", "--duration", "70", "--sensors", "head", "--seed", "9",
                          "--quiet"]) == 0
    return _read(out, "/imu"), _read(out, "/head_imu")


def _run(pipeline: LivePipeline, floor: tuple[np.ndarray, np.ndarray], head: tuple[np.ndarray, np.ndarray]):
    """Push 0.2 s of floor, then the head up to the same stamp, as a node's two subscriptions would (in turns
    well within sensor_timeout_s, 0.5 s)."""
    snapshots, emissions, events = [], [], []
    for start in range(0, floor[0].size, 200):
        stop_ns = floor[0][min(start + 200, floor[0].size) - 1]
        outputs = [pipeline.push_columns(floor[0][start:start + 200], floor[1][start:start + 200])]
        rows = (head[0] > (floor[0][start - 1] if start else -1)) & (head[0] <= stop_ns)
        outputs.append(pipeline.push_sensor_columns(Sensor.HEAD, head[0][rows], head[1][rows],
                                                    angular_velocity=np.zeros((int(rows.sum()), 3))))
        for out in outputs:
            snapshots += out.of(ModelCheckSnapshot)
            emissions += [e for e in out.emissions if e.topic in MODEL_CHECK_TOPICS]
            events += [e for e in out.events if e.kind is EventKind.MODEL_CHECK]
    return snapshots, emissions, events


def test_the_bag_head_matches_the_model_through_the_pipeline(signals) -> None:
    floor, head = signals
    pipeline = LivePipeline(SETTINGS)
    snapshots, emissions, events = _run(pipeline, floor, head)
    assert snapshots and not events
    last = snapshots[-1]
    # The same head, weighted at 200 Hz (the sensor) and 1 kHz (the prediction): within 1.5 % (each Wk
    # realisation within 0.7 % of the analog one); the head sensor's noise adds 0.01 % of the power.
    assert last.window.ratio[0] == pytest.approx(1.0, abs=0.015)
    assert last.window.ratio[2] == pytest.approx(1.0, abs=0.015)
    assert last.cumulative.ratio[2] == pytest.approx(1.0, abs=0.015)
    # The measured STH against the model's: the Welch bias at 0.25 Hz (test_model_check_stage.py).
    assert [abs(row.rms_relative_error) < limit for row, limit in zip(last.sth_window.band_errors,
                                                                     (0.015, 0.03, 0.015), strict=True)] == [True] * 3
    ratios = [e.payload for e in emissions if e.topic is HEAD_RMS_RATIO]
    assert ratios and ratios[-1].y == 0.0 and ratios[-1].z == pytest.approx(last.window.ratio[2])
    assert {t.name for t in MODEL_CHECK_TOPICS} == {e.topic.name for e in emissions}
    assert set(MODEL_CHECK_TOPICS) <= set(pipeline.topics)  # the node makes their publishers
    report = DiagnosticsReporter("occupant_node", "imu").report(pipeline.status, 0.1)
    assert report.level == OK and "within [0.667, 1.5]" in dict(report.values)["model_check"]


def test_a_doubled_head_warns_through_the_pipeline_and_returns(signals) -> None:
    floor, head = signals
    doubled = head[1].copy()
    first = (head[0] - head[0][0]) < 30 * 10**9
    doubled[first] = (doubled[first] - [0.0, 0.0, G]) * 2.0 + [0.0, 0.0, G]  # the head's motion, not gravity
    pipeline = LivePipeline(SETTINGS)
    snapshots, _, events = _run(pipeline, floor, (head[0], doubled))
    assert [e.level for e in events] == [EventLevel.WARN, EventLevel.INFO]
    assert "outside [0.667, 1.5]" in events[0].text and "within" in events[1].text
    during = next(s for s in snapshots if s.stamp_ns - floor[0][0] >= 25 * 10**9)
    assert during.window.ratio[2] == pytest.approx(2.0, abs=0.03)
    assert snapshots[-1].in_range and snapshots[-1].window.ratio[2] == pytest.approx(1.0, abs=0.015)


def test_a_floor_only_pipeline_has_no_model_check(signals) -> None:
    floor, _ = signals
    pipeline = LivePipeline(LiveSettings())
    out = pipeline.push_columns(floor[0][:20_000], floor[1][:20_000])
    assert not out.of(ModelCheckSnapshot)
    assert not [e for e in out.emissions if e.topic in MODEL_CHECK_TOPICS]
    assert not set(MODEL_CHECK_TOPICS) & set(pipeline.topics)
    assert "model_check" not in dict(DiagnosticsReporter("n", "imu").report(pipeline.status, 0.1).values)


def test_a_silent_head_pauses_the_check_without_a_warning(signals) -> None:
    floor, head = signals
    kept = (head[0] - head[0][0]) < 30 * 10**9  # the head sensor stops after 30 s
    pipeline = LivePipeline(SETTINGS)
    snapshots, _, events = _run(pipeline, floor, (head[0][kept], head[1][kept]))
    assert not events and snapshots
    assert max(s.stamp_ns for s in snapshots) - floor[0][0] <= 31 * 10**9  # paused within sensor_timeout_s
