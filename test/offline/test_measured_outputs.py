"""process's measured-motion plots and the model_check block, from library results computed directly from a
make_bag --sensors bag: the field SEAT over time, the measured transmissibilities, and the model check fed
with merged blocks of the bag's floor and head and the live pipeline's predicted head."""

from __future__ import annotations

import dataclasses
import json
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.cli import make_bag
from seated_occupant.comfort.seat_factor import SeatFactorStream
from seated_occupant.comfort.transfer_paths import MeasuredPath
from seated_occupant.comfort.transmissibility import RecordTransmissibility
from seated_occupant.io.accel_reader import AccelerationReader
from seated_occupant.live.measured_block import MERGE_BLOCK_NS, MeasuredBlock, Sensor, SensorBlock
from seated_occupant.live.model_check_stage import ModelCheckStage
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.live.snapshots import OccupantRows
from seated_occupant.occupant.linear import frequency_response, linearize
from seated_occupant.occupant.model import build_model
from seated_occupant.offline.files import MEASURED_PLOT_FILES, OWNED_NAMES
from seated_occupant.offline.measured_outputs import add_measured_outputs
from seated_occupant.offline.recording import process_recording
from seated_occupant.offline.report import ProcessReport
from seated_occupant.synthetic.sensors import CUSHION

if TYPE_CHECKING:
    from pathlib import Path

G = 9.80665
DURATION_S = 60.0
SETTINGS = LiveSettings(sth_window_s=20.0)


def _read(bag: Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    chunks = list(AccelerationReader(bag, topic))
    values = np.concatenate([c.values for c in chunks])
    values[:, 2] -= G  # level sensors: gravity on z
    return np.concatenate([c.stamps_ns for c in chunks]), values


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("measured") / "seat_head"
    assert make_bag.main([str(out), "--signal", "random", "--rms", "1.0", "--duration", f"{DURATION_S:g}",
                          "--sensors", "seat,head", "--seed", "7", "--quiet"]) == 0
    return out


def _blocks(floor: tuple[np.ndarray, np.ndarray], head: tuple[np.ndarray, np.ndarray],
            predicted: tuple[np.ndarray, np.ndarray]):
    """The merged 100 ms blocks (on stamp time, at multiples of the block length) of floor, head, prediction."""
    origin = floor[0][0] // MERGE_BLOCK_NS * MERGE_BLOCK_NS
    edges = np.arange(origin, floor[0][-1] + MERGE_BLOCK_NS, MERGE_BLOCK_NS)

    def cut(stamps: np.ndarray, values: np.ndarray, rate_hz: float, lo: int, hi: int) -> SensorBlock | None:
        a, b = np.searchsorted(stamps, [lo, hi])
        return SensorBlock(rate_hz, int(stamps[a]), values[a:b]) if b > a else None

    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        parts = {Sensor.FLOOR: cut(*floor, 1000.0, lo, hi), Sensor.HEAD: cut(*head, 200.0, lo, hi)}
        yield MeasuredBlock(int(lo), int(hi), {k: v for k, v in parts.items() if v is not None},
                            cut(*predicted, 1000.0, lo, hi))


@pytest.fixture(scope="module")
def results(bag: Path):
    floor, seat, head = (_read(bag, t) for t in ("/imu", "/seat_imu", "/head_imu"))
    # The field SEAT over time (1 s pushes), z.
    seat_stream = SeatFactorStream(1000.0, window_s=20.0)
    series = []
    for k in range(0, floor[1].shape[0], 1000):
        seat_stream.push(floor[1][k:k + 1000, 2], seat[1][k:k + 1000, 2])
        series.append(((k + 1000) / 1000.0, seat_stream.current()))
    # The whole-record transmissibilities: the cushion at 1 kHz, the measured STH on the head's 200 Hz grid.
    paths = {MeasuredPath.FLOOR_TO_SEAT: RecordTransmissibility(1000.0, settings=SETTINGS.sth_settings()),
             MeasuredPath.FLOOR_TO_HEAD: RecordTransmissibility(200.0, settings=SETTINGS.sth_settings())}
    paths[MeasuredPath.FLOOR_TO_SEAT].push(floor[1][:, 2], seat[1][:, 2])
    paths[MeasuredPath.FLOOR_TO_HEAD].push(np.interp(head[0], floor[0], floor[1][:, 2]), head[1][:, 2])
    estimates = {path: est for path, r in paths.items() if (est := r.estimate()) is not None}
    f = estimates[MeasuredPath.FLOOR_TO_SEAT].frequencies_hz
    references = {MeasuredPath.FLOOR_TO_SEAT: (f, np.abs(CUSHION.response(f))),
                  MeasuredPath.FLOOR_TO_HEAD: (f, np.abs(frequency_response(linearize(build_model()), f)))}
    # The model's prediction: the live pipeline's occupant rows at every floor sample.
    pipeline = LivePipeline(SETTINGS, model=build_model())
    raw = list(AccelerationReader(bag, "/imu"))
    rows = [r for chunk in raw for r in pipeline.push_columns(chunk.stamps_ns, chunk.values).of(OccupantRows)]
    stamps = np.concatenate([r.stamps_ns for r in rows])
    predicted = np.column_stack([np.concatenate([r.column("head_fore_aft_accel") for r in rows]), np.zeros(stamps.size),
                                 np.concatenate([r.column("head_vertical_accel") for r in rows])])
    stage = ModelCheckStage(SETTINGS, build_model(), keep_record=True)
    checks = []
    for block in _blocks(floor, head, (stamps, predicted)):
        stage.push_block(block)
        if (block.end_ns - floor[0][0]) % 10**9 < MERGE_BLOCK_NS:
            snapshot = stage.snapshot(block.end_ns, SETTINGS)
            if snapshot is not None:
                checks.append(snapshot)
    return series, estimates, references, checks, int(floor[0][0])


def test_the_plots_are_written_and_the_model_check_is_reported(bag: Path, results, tmp_path: Path) -> None:
    series, estimates, references, checks, start_ns = results
    processed = tmp_path / "processed"
    report = process_recording(bag, out_dir=processed, params=["sth_window_s=20.0"], write_bag=False)
    for name in MEASURED_PLOT_FILES:  # process draws them from its own measured stages
        assert (processed / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and str(processed / name) in report.plots
    assert report.model_check is not None and report.model_check["in_range"] is True
    # The same outputs from the library results computed here, into a folder of their own.
    out = tmp_path / "seat_head"
    out.mkdir()
    report = dataclasses.replace(report, model_check=None, plots=())
    measured = add_measured_outputs(report, out, head_topic="/head_imu", seat_factor=series,
                                    transmissibilities=estimates, references=references, model_check=checks,
                                    start_ns=start_ns)
    for name in MEASURED_PLOT_FILES:
        png = (out / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000, name
        assert str(out / name) in (measured.plots or ()) and name in OWNED_NAMES
    block = json.loads(measured.to_json())["model_check"]
    assert ProcessReport.from_json(measured.to_json()).model_check == block
    # The bag's head is the occupant model's response to its floor (plus the head sensor's noise): the measured
    # a_w is the predicted one within 1.5 % (each Wk realisation, at 200 Hz and at 1 kHz, within 0.7 % of the
    # analog weighting; the 100 ug/sqrt(Hz) noise adds 0.01 % of the power).
    assert block["in_range"] is True
    for axis in ("x", "z"):
        assert block["head_rms"]["cumulative"]["ratio"][axis] == pytest.approx(1.0, abs=0.015)
        assert block["head_rms"]["window"]["ratio"][axis] == pytest.approx(1.0, abs=0.015)
    assert block["sth"]["source"] == "whole record" and len(block["sth"]["bands"]) == 3
    # The Welch bias at 0.25 Hz near the resonance (test/live/test_model_check_stage.py), and the noise.
    assert [abs(b["rms_relative_error"]) < limit for b, limit in zip(block["sth"]["bands"], (0.01, 0.025, 0.01),
                                                                      strict=True)] == [True] * 3
    command = block["identify"]["command"]
    assert command.startswith(f"ros2 run seated_occupant analyze identify --bag {bag} --floor-topic /imu "
                              "--head-topic /head_imu --occupant ")


def test_a_floor_only_report_is_unchanged(bag: Path) -> None:
    report = process_recording(bag, out_dir=None, params=["sth_window_s=20.0"])
    assert add_measured_outputs(report, None) is report


def test_the_series_process_keeps_is_small_and_ends_with_the_last_whole(results) -> None:
    from seated_occupant.offline.model_check_series import ModelCheckSeries

    checks = results[3]  # one a second
    series = ModelCheckSeries(every_s=5.0)
    series.add(checks[:7])
    series.add(checks[7:])
    kept = series.snapshots()
    assert kept[-1] is checks[-1] and kept[-1].sth_record is not None
    assert [s.stamp_ns for s in kept[:-1]] == [s.stamp_ns for s in checks[:-1:5]]
    assert all(s.sth_window is None and s.sth_record is None and s.window == c.window
               for s, c in zip(kept[:-1], checks[:-1:5], strict=True))
    assert ModelCheckSeries().snapshots() == ()
