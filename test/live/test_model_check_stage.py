"""The model-check stage against a synthetic measured head whose truth is known: the model's own prediction
(the linear model's response to a band-random floor), the same scaled, and no head at all."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seated_occupant.live.diagnostics import WARN, DiagnosticsReporter
from seated_occupant.live.emission import Emitter
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.measured_stages import MEASURED_STAGES, MeasuredContext
from seated_occupant.live.model_check_emission import HEAD_RMS_RATIO, STH_BAND_ERROR, STH_COMPARISON
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.live.model_check_stage import ModelCheckStage
from seated_occupant.live.outputs import EventKind, EventLevel
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.status import PipelineStatus
from seated_occupant.occupant.linear import Output, frequency_response, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.synthetic.signals import band_random

FLOOR_HZ, HEAD_HZ = 1000.0, 200.0
# A 20 s window at the default 0.25 Hz resolution (4 s Welch segments, 9 of them at 50 % overlap).
SETTINGS = LiveSettings(sth_window_s=20.0)
MODEL = build_model()


def _head_at(spectrum: np.ndarray, n: int, rate_hz: float) -> np.ndarray:
    """The real signal of the rfft ``spectrum`` of an ``n``-sample 1 kHz record, evaluated at ``rate_hz``
    (exact: the spectrum ends well below both Nyquist frequencies)."""
    m = round(n * rate_hz / FLOOR_HZ)
    return np.fft.irfft(spectrum[: m // 2 + 1], m) * (m / n)


def _record(duration_s: float, seed: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Floor z (1 kHz), predicted head x, z (1 kHz) and the same head at 200 Hz: the linear model's response."""
    floor = band_random(low_hz=0.5, high_hz=20.0, rms_mps2=1.0, duration_s=duration_s, rate_hz=FLOOR_HZ,
                        rng=np.random.default_rng(seed)).acceleration
    n = floor.size
    f = np.fft.rfftfreq(n, 1 / FLOOR_HZ)
    spectrum = np.fft.rfft(floor)
    linear = linearize(MODEL)
    heads = [spectrum * frequency_response(linear, f, output) for output in (Output.HEAD_FORE_AFT,
                                                                             Output.HEAD_VERTICAL)]
    predicted = np.column_stack([np.fft.irfft(h, n) for h in heads])
    measured = np.column_stack([_head_at(h, n, HEAD_HZ) for h in heads])
    return floor, predicted, measured


def _blocks(floor: np.ndarray, predicted: np.ndarray, measured: np.ndarray | None, scale: np.ndarray | None = None):
    """The merged 100 ms blocks: floor, the measured head (times ``scale`` per head sample) and the prediction."""
    per_floor, per_head = round(FLOOR_HZ * MERGE_BLOCK_NS * 1e-9), round(HEAD_HZ * MERGE_BLOCK_NS * 1e-9)
    zeros = np.zeros((floor.size, 1))
    floor3 = np.column_stack([zeros, zeros, floor])
    predicted3 = np.column_stack([predicted[:, 0], zeros[:, 0], predicted[:, 1]])
    for k in range(floor.size // per_floor):
        start = k * MERGE_BLOCK_NS
        sensors = {Sensor.FLOOR: SensorBlock(FLOOR_HZ, start, floor3[k * per_floor:(k + 1) * per_floor])}
        if measured is not None:
            rows = measured[k * per_head:(k + 1) * per_head]
            gain = 1.0 if scale is None else scale[k * per_head:(k + 1) * per_head, None]
            head = np.column_stack([rows[:, 0], np.zeros(per_head), rows[:, 1]]) * gain
            sensors[Sensor.HEAD] = SensorBlock(HEAD_HZ, start, head)
        yield MeasuredBlock(start, start + MERGE_BLOCK_NS, sensors,
                            SensorBlock(FLOOR_HZ, start, predicted3[k * per_floor:(k + 1) * per_floor]))


def _run(stage: ModelCheckStage, blocks, every: int = 10) -> list[ModelCheckSnapshot]:
    """Push the blocks; a snapshot every ``every`` blocks (1 s)."""
    out = []
    for k, block in enumerate(blocks):
        stage.push_block(block)
        if k % every == every - 1:
            snapshot = stage.snapshot(block.end_ns, SETTINGS)
            if snapshot is not None:
                out.append(snapshot)
    return out


def test_the_table_builds_the_stage_for_a_head_sensor():
    spec = next(s for s in MEASURED_STAGES if s.name == "model_check")
    assert spec.applies(frozenset({Sensor.FLOOR, Sensor.HEAD})) and not spec.applies(frozenset({Sensor.FLOOR}))
    assert isinstance(spec.build(MeasuredContext(SETTINGS, frozenset({Sensor.HEAD}), MODEL)), ModelCheckStage)


def test_a_head_equal_to_the_prediction_gives_ratio_one_and_band_errors_near_zero():
    floor, predicted, measured = _record(60.0)
    stage = ModelCheckStage(SETTINGS, MODEL, keep_record=True)
    last = _run(stage, _blocks(floor, predicted, measured))[-1]
    assert last.window is not None and last.in_range is True and not last.changed
    # The same signal weighted at 200 Hz and at 1 kHz: each Wk realisation is within 0.7 % of the analog one
    # up to 0.3 x its rate (docs/model.md), so the two agree within 1.5 %.
    for comparison in (last.window, last.cumulative):
        assert comparison.ratio[0] == pytest.approx(1.0, abs=0.015)
        assert comparison.ratio[2] == pytest.approx(1.0, abs=0.015)
        assert comparison.ratio[1] == 0.0
    assert last.window.duration_s == pytest.approx(20.0, abs=0.01)
    # The measured STH is the model's (no noise: coherence 1); what is left is the Welch (Hann) bias of the
    # 0.25 Hz resolution, largest at the 4-6 Hz resonance (1.8 % at damping 0.3 for a 1-DOF filter,
    # comfort.transmissibility's docstring; the occupant's main mode is less damped): 2.5 % r.m.s. in 2-8 Hz,
    # 1 % in the bands around it.
    for sth in (last.sth_window, last.sth_record):
        assert sth is not None
        for row, limit in zip(sth.band_errors, (0.01, 0.025, 0.01), strict=True):
            assert row.bins > 0
            assert abs(row.rms_relative_error) < limit, row
            assert abs(row.largest_phase_error_deg) < 6.0, row
    assert last.sth_record.estimate.n_averages > last.sth_window.estimate.n_averages


def test_a_head_twice_the_prediction_warns_and_its_return_is_told():
    floor, predicted, measured = _record(80.0, seed=5)
    scale = np.where(np.arange(measured.shape[0]) < 40 * HEAD_HZ, 2.0, 1.0)
    stage = ModelCheckStage(SETTINGS, MODEL)
    snapshots = _run(stage, _blocks(floor, predicted, measured, scale))
    at_35 = snapshots[34]  # 35 s: the window holds the doubled head alone
    assert at_35.window.ratio[2] == pytest.approx(2.0, abs=0.03)
    assert at_35.window.ratio[0] == pytest.approx(2.0, abs=0.03)
    assert at_35.out_of_range
    changes = [s for s in snapshots if s.changed]
    assert [s.out_of_range for s in changes] == [True, False]  # left once, came back once
    # Back once the window's ratio falls under 1.5: with a share s of the 20 s window still doubled, ratio^2 =
    # 1 + 3 s (stationary power), so at s = 0.42, about 51.7 s (the realisation's power moves it a little), and at
    # the latest when the window holds none of it (60 s, plus the weighting's 1 s start window).
    assert 48 * 10**9 <= changes[1].stamp_ns <= 61 * 10**9
    assert snapshots[-1].window.ratio[2] == pytest.approx(1.0, abs=0.015)
    # The emission step: a WARN when it leaves, an INFO when it returns, the ratio on its topic.
    emitter = Emitter(SETTINGS)
    levels = []
    for snapshot in changes:
        emissions, events = [], []
        emitter.emit(snapshot, emissions, events)
        assert [e.kind for e in events] == [EventKind.MODEL_CHECK]
        levels.append(events[0].level)
        ratio = next(e.payload for e in emissions if e.topic == HEAD_RMS_RATIO)
        assert ratio.y == 0.0 and ratio.z == pytest.approx(snapshot.window.ratio[2])
        assert {STH_BAND_ERROR, STH_COMPARISON} <= {e.topic for e in emissions} or snapshot.sth_window is None
    assert levels == [EventLevel.WARN, EventLevel.INFO]
    # Diagnostics: WARN with the status text while out of range.
    status = PipelineStatus()
    status.latest[ModelCheckSnapshot] = at_35
    report = DiagnosticsReporter("occupant_node", "test").report(status, 0.1)
    assert report.level == WARN and "outside [0.667, 1.5]" in report.message
    assert dict(report.values)["model_check"] == at_35.status_text


def test_no_head_or_no_prediction_gives_nothing():
    floor, predicted, _ = _record(20.0)
    stage = ModelCheckStage(SETTINGS, MODEL)
    assert _run(stage, _blocks(floor, predicted, None)) == []
    assert stage.snapshot(20 * 10**9, SETTINGS) is None
    _, _, measured = _record(20.0)
    without_model = ModelCheckStage(SETTINGS, None)
    assert _run(without_model, _blocks(floor, predicted, measured)) == []


def test_the_docs_table_equals_the_topics():
    from pathlib import Path

    from seated_occupant.live.model_check_emission import MODEL_CHECK_TOPICS
    from seated_occupant.live.topics import markdown_table

    docs = (Path(__file__).resolve().parents[2] / "docs" / "ros_interface.md").read_text(encoding="utf-8")
    assert markdown_table(MODEL_CHECK_TOPICS) in docs
    assert all(not t.name.startswith("/") and t.ros_type.split("/")[0] in ("geometry_msgs", "std_msgs")
               for t in MODEL_CHECK_TOPICS)


def test_a_snapshot_every_block_gives_the_sth_comparison_of_a_fresh_stage_across_a_floor_restart() -> None:
    # The stage reuses its STH comparison while no Welch segment completes: a snapshot every block gives what a
    # stage read only now and then computes afresh, before and after a floor restart starts the live estimate again.
    floor, predicted, measured = _record(60.0, seed=5)
    blocks = list(_blocks(floor, predicted, measured))
    restart = 250  # 25 s: the live window fills again before the end
    restarted = dataclasses.replace(blocks[restart].sensors[Sensor.FLOOR], restarted=True)
    blocks[restart] = dataclasses.replace(blocks[restart], sensors={**blocks[restart].sensors, Sensor.FLOOR: restarted})
    every_block, rare = ModelCheckStage(SETTINGS, MODEL, keep_record=True), ModelCheckStage(SETTINGS, MODEL,
                                                                                           keep_record=True)
    checked = 0
    for k, block in enumerate(blocks):
        every_block.push_block(block)
        rare.push_block(block)
        often = every_block.snapshot(block.end_ns, SETTINGS)
        if k % 37 == 36:
            fresh = rare.snapshot(block.end_ns, SETTINGS)
            assert often is not None and fresh is not None
            for a, b in ((often.sth_window, fresh.sth_window), (often.sth_record, fresh.sth_record)):
                assert (a is None) == (b is None)
                if a is not None and b is not None:
                    np.testing.assert_array_equal(a.estimate.h1, b.estimate.h1)
                    assert a.band_errors == b.band_errors
                    checked += 1
    assert checked > 10
