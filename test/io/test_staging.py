"""Staging folders: named after their process and host, and removed by a later run once that process is gone."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from typing import TYPE_CHECKING

from seated_occupant.io import staging

if TYPE_CHECKING:
    from pathlib import Path


def _gone_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_staging_folder_names_its_process_and_host(tmp_path: Path) -> None:
    first = staging.staging_folder(tmp_path, "bag", mode=0o700)
    second = staging.staging_folder(tmp_path, "bag")
    host = socket.gethostname()
    assert first != second and first.name.startswith(f".bag.partial-{os.getpid()}@{host}-")
    assert first.stat().st_mode & 0o777 == 0o700 and not list(first.iterdir())


def test_only_folders_of_a_process_that_is_gone_are_removed(tmp_path: Path) -> None:
    host = socket.gethostname()
    dead, alive = _gone_pid(), os.getppid()
    stale = tmp_path / f".bag.partial-{dead}@{host}-0123abcd"
    (stale / "sub").mkdir(parents=True)
    (stale / "sub" / "bag_0.mcap").write_bytes(b"x" * 1000)
    kept = [tmp_path / f".bag.partial-{alive}@{host}-0123abcd",      # its process runs
            tmp_path / f".bag.partial-{dead}@elsewhere-0123abcd",    # another host sharing the folder
            tmp_path / f".other.partial-{dead}@{host}-0123abcd",     # another target
            tmp_path / ".bag.partial-1234",                           # not a staging name of this package
            tmp_path / "bag"]
    for path in kept:
        path.mkdir()
    notes: list[str] = []
    made = staging.staging_folder(tmp_path, "bag", note=notes.append)
    assert not stale.exists() and all(path.is_dir() for path in kept) and made.is_dir()
    assert len(notes) == 1 and f"PID {dead}" in notes[0] and "0.001 MB" in notes[0] and stale.name in notes[0]
    staging.staging_folder(tmp_path, "bag", note=notes.append)
    assert len(notes) == 1, "nothing stale the second time: no line"


def test_a_zombie_is_gone() -> None:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 30
    while staging.pid_alive(proc.pid) and time.monotonic() < deadline:  # exited, not yet reaped: a zombie
        time.sleep(0.05)
    assert not staging.pid_alive(proc.pid) and proc.poll() == 0
    assert staging.pid_alive(os.getpid())


def _entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_swap_in_puts_a_new_output_in_place_and_replaces_an_old_one_whole(tmp_path: Path) -> None:
    target = tmp_path / "out"
    new = staging.staging_folder(tmp_path, "out")
    (new / "a.txt").write_text("first")
    staging.swap_in(new, target)
    assert _entries(tmp_path) == ["out"] and (target / "a.txt").read_text() == "first"
    newer = staging.staging_folder(tmp_path, "out")
    (newer / "b.txt").write_text("second")
    staging.swap_in(newer, target)
    assert _entries(tmp_path) == ["out"] and _entries(target) == ["b.txt"]  # the old one whole gone, no staging left


def test_swap_in_replaces_a_file_by_a_folder(tmp_path: Path) -> None:
    target = tmp_path / "drive.mcap"
    target.write_bytes(b"old")
    new = staging.staging_folder(tmp_path, "drive.mcap")
    (new / "drive_0.mcap").write_bytes(b"new")
    staging.swap_in(new, target)
    assert _entries(tmp_path) == ["drive.mcap"] and _entries(target) == ["drive_0.mcap"]


def test_a_failed_swap_leaves_the_old_output_in_place(tmp_path: Path) -> None:
    target = tmp_path / "out"
    target.mkdir()
    (target / "kept.txt").write_text("old")
    missing = tmp_path / ".out.partial-gone"  # the new output vanished: the second rename fails
    try:
        staging.swap_in(missing, target)
    except FileNotFoundError:
        pass
    else:
        raise AssertionError("swap_in of a missing output did not fail")
    assert _entries(tmp_path) == ["out"] and (target / "kept.txt").read_text() == "old"


def test_an_old_output_left_by_a_killed_swap_is_removed_by_the_next(tmp_path: Path) -> None:
    host = socket.gethostname()
    left = tmp_path / f".out.replaced-{_gone_pid()}@{host}-0123abcd"  # killed between the two renames
    left.mkdir()
    (left / "old.txt").write_text("old")
    new = staging.staging_folder(tmp_path, "out")
    staging.swap_in(new, tmp_path / "out")
    new = staging.staging_folder(tmp_path, "out")
    staging.swap_in(new, tmp_path / "out")  # this one replaces: its staging name of kind "replaced" cleans up
    assert _entries(tmp_path) == ["out"]
