"""What a forced bag write may replace: a bag, and nothing else of the user's (every byte of theirs stays)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from seated_occupant.errors import OutputExistsError, OutputFolderError
from seated_occupant.io.bag_output import check_output, check_writable
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.io.bag_writer import BagWriter, TopicSpec

if TYPE_CHECKING:
    from collections.abc import Callable


def _bag(path: Path, n: int = 3) -> Path:
    with BagWriter(path, force=True) as bag:
        bag.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu"))
        bag.write_columns("imu", list(range(1, n + 1)), {"linear_acceleration.z": [9.8] * n})
    return path


def _snapshot(root: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


def _plain_file(p: Path) -> None:
    p.write_text("mine")


def _user_folder(p: Path) -> None:
    p.mkdir()
    (p / "notes.txt").write_text("mine")


def _bag_with_notes(p: Path) -> None:
    _bag(p)
    (p / "notes.txt").write_text("mine")


def _bag_with_subfolder(p: Path) -> None:
    _bag(p)
    (p / "plots").mkdir()
    (p / "plots" / "a.png").write_bytes(b"png")


def _foreign_metadata(p: Path) -> None:
    p.mkdir()
    (p / "metadata.yaml").write_text("camera: {exposure: 3}\n")


def _fake_mcap(p: Path) -> None:
    p.write_bytes(b"not an mcap file")


def _symlink_to_bag(p: Path) -> None:
    _bag(p.parent / "real_bag")
    p.symlink_to(p.parent / "real_bag")


REFUSED: dict[str, tuple[Callable[[Path], None], str]] = {
    "plain file": (_plain_file, "is a file, not a bag"),
    "user folder": (_user_folder, "not a rosbag2 bag (no metadata.yaml)"),
    "bag with notes": (_bag_with_notes, "also holds 'notes.txt'"),
    "bag with a subfolder": (_bag_with_subfolder, "also holds 'plots'"),
    "foreign metadata.yaml": (_foreign_metadata, "metadata.yaml is not rosbag2 metadata"),
    "fake .mcap": (_fake_mcap, "not an MCAP file"),
    "symlink": (_symlink_to_bag, "symbolic link"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_force_replaces_nothing_that_is_not_a_bag(tmp_path: Path, case: str) -> None:
    make, reason = REFUSED[case]
    target = tmp_path / ("out.mcap" if case == "fake .mcap" else "out")
    make(target)
    before = _snapshot(tmp_path)
    for force in (False, True):
        with pytest.raises(OutputExistsError, match=re.escape(reason)) as refused:
            BagWriter(target, force=force)
        assert "a forced write replaces only a bag" in str(refused.value)
    assert _snapshot(tmp_path) == before


def test_force_replaces_a_bag_an_empty_folder_and_an_mcap_file(tmp_path: Path) -> None:
    old = _bag(tmp_path / "bag", n=5)
    with pytest.raises(OutputExistsError, match="exists; pass force=True") as refused:
        check_output(old, force=False)
    assert refused.value.parameters == ("force",)
    assert open_bag(_bag(old, n=2)).message_count == 2
    (tmp_path / "empty").mkdir()
    assert open_bag(_bag(tmp_path / "empty")).message_count == 3
    bare = tmp_path / "bare.mcap"
    bare.write_bytes(next((tmp_path / "bag").glob("*.mcap")).read_bytes())
    assert open_bag(_bag(bare, n=4)).message_count == 4 and bare.is_dir()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag", "bare.mcap", "empty"], "no staging folder left"


def test_an_output_that_cannot_be_created_is_named(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("mine")
    with pytest.raises(OutputExistsError, match="file' is a file, not a folder"):
        check_output(tmp_path / "file" / "sub" / "bag", force=True)
    with pytest.raises(OutputFolderError, match="cannot create it in '/proc'"):
        check_writable(Path("/proc/no_such/bag"))
    check_writable(tmp_path / "new" / "deeper" / "bag")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"], "the check creates nothing"
