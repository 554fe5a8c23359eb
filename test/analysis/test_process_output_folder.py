"""``process``'s output folder is an OutputFolder: whole or absent, its own earlier output replaced only with
force, a folder of the user's refused or (forced) given the new files beside theirs, none of theirs lost."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.analysis.bag_process import REPORT_FILE, process_recording
from seated_occupant.errors import OutputExistsError, OutputFolderError
from seated_occupant.io.bag_writer import BagWriter, TopicSpec
from seated_occupant.io.outdir import ADDED_NAME, MARKER_NAME, is_package_output

if TYPE_CHECKING:
    from pathlib import Path

T0 = 1_767_225_600_000_000_000


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """4 s of a 4 Hz, 1 m/s^2 vertical sine at 500 Hz over gravity, as an IMU would read it."""
    n = 2000
    stamps = T0 + np.arange(n, dtype=np.int64) * 2_000_000
    path = tmp_path_factory.mktemp("bags") / "sine"
    with BagWriter(path) as writer:
        writer.add_topic(TopicSpec("/imu", "sensor_msgs/msg/Imu"))
        writer.write_columns("/imu", stamps, {"linear_acceleration.z": 9.80665 + np.sin(2 * np.pi * 4.0 * (
            stamps - T0) * 1e-9), "orientation.w": 1.0}, strings={"header.frame_id": "imu"})
    return path


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _earlier_output(bag: Path, folder: Path) -> None:
    process_recording(bag, out_dir=folder, plots=False)
    (folder / "stale.txt").write_text("from an earlier run")


def _foreign(bag: Path, folder: Path) -> None:
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    (folder / "data").mkdir()
    (folder / "data" / "run1.csv").write_text("t,a\n")


@pytest.mark.parametrize(("existing", "force", "outcome"), [
    ("none", False, "written"),
    ("empty", False, "written"),
    ("own", False, "refused"),
    ("own", True, "replaced"),
    ("foreign", False, "refused"),
    ("foreign", True, "added"),
])
def test_output_folder_rule(bag: Path, tmp_path: Path, existing: str, force: bool, outcome: str) -> None:
    target = tmp_path / "sine"
    if existing == "empty":
        target.mkdir()
    elif existing == "own":
        _earlier_output(bag, target)
    elif existing == "foreign":
        _foreign(bag, target)
    before = _snapshot(target) if target.exists() else {}
    if outcome == "refused":
        error = OutputExistsError if existing == "own" else OutputFolderError
        with pytest.raises(error, match="--force"):
            process_recording(bag, out_dir=target, plots=False, force=force)
        assert _snapshot(target) == before, "nothing of what was there changed"
    else:
        report = process_recording(bag, out_dir=target, plots=False, force=force)
        assert report["output_bag"] == str(target / "outputs")
        assert (target / REPORT_FILE).is_file() and (target / "outputs" / "metadata.yaml").is_file()
    names = sorted(p.name for p in target.iterdir())
    if outcome in ("written", "replaced"):
        assert names == sorted([MARKER_NAME, REPORT_FILE, "outputs"]), "whole: no file of an earlier run left"
        assert is_package_output(target)
    if outcome == "added":  # the user's files stay, ours beside them (listed); the folder stays theirs (no marker)
        assert names == sorted(["data", "notes.txt", REPORT_FILE, "outputs", ADDED_NAME])
        assert {k: v for k, v in _snapshot(target).items() if k in before} == before
        assert not is_package_output(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sine"], "no temporary folder left beside it"


def test_forced_run_never_replaces_a_folder_of_the_user(bag: Path, tmp_path: Path) -> None:
    target = tmp_path / "sine"
    target.mkdir()
    (target / "outputs").mkdir()  # the user's own folder of that name
    (target / "outputs" / "thesis.tex").write_text("precious")
    with pytest.raises(OutputFolderError, match=r"outputs.*did not make"):
        process_recording(bag, out_dir=target, plots=False, force=True)
    assert sorted(p.name for p in target.iterdir()) == ["outputs"]
    assert (target / "outputs" / "thesis.tex").read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sine"]


def test_a_second_forced_run_into_the_users_folder_replaces_only_its_own_files(bag: Path, tmp_path: Path) -> None:
    target = tmp_path / "sine"
    _foreign(bag, target)
    process_recording(bag, out_dir=target, plots=False, force=True)
    assert is_package_output(target / "outputs"), "the bag folder moved in is marked as ours"
    (target / "outputs" / "stale.mcap").write_text("from the first run")
    process_recording(bag, out_dir=target, plots=False, force=True)  # replaces our bag folder, not theirs
    assert sorted(p.name for p in target.iterdir()) == sorted(["data", "notes.txt", REPORT_FILE, "outputs",
                                                               ADDED_NAME])
    assert (target / "notes.txt").read_text() == "mine" and (target / "data" / "run1.csv").read_text() == "t,a\n"
    assert not (target / "outputs" / "stale.mcap").exists() and (target / "outputs" / "metadata.yaml").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sine"]


@pytest.mark.parametrize("existing", ["none", "own"])
def test_interrupted_run_leaves_the_old_output_whole_or_none(bag: Path, tmp_path: Path, existing: str) -> None:
    target = tmp_path / "sine"
    if existing == "own":
        _earlier_output(bag, target)
    before = _snapshot(target) if target.exists() else None

    def interrupt(done_s: float, total_s: float) -> None:
        raise KeyboardInterrupt  # as SIGINT (or process's SIGTERM handler) does mid-bag

    with pytest.raises(KeyboardInterrupt):
        process_recording(bag, out_dir=target, plots=False, force=True, progress=interrupt)
    assert (_snapshot(target) if target.exists() else None) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ([] if existing == "none" else ["sine"])
