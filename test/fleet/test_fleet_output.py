"""The fleet command and the output folder: the package-wide overwrite rule, and nothing left behind on failure.

A folder is fleet's (the package's) own only by its marker file; a folder of the user's is refused without
--force, and with --force every name fleet writes that the user already has is refused before any work,
so that every user byte survives. Runs go through the command's entry point (the test processor, on the
session's warm cluster where one is needed).
"""

from __future__ import annotations

import json
import os
import socket
from typing import TYPE_CHECKING

import fleet_testing
import pytest

from seated_occupant.cli.fleet import run
from seated_occupant.fleet.outfolder import OWN_FILES_NAME
from seated_occupant.io.outdir import MARKER_NAME, is_package_output

if TYPE_CHECKING:
    from pathlib import Path

    from conftest import Fleet

    from seated_occupant.fleet.cluster import ClusterSettings

#: A user's entry under each name fleet writes (a folder's content is given by a file inside it).
USER_ENTRIES = {
    "results.parquet": b"PAR1 my own table PAR1",
    "results.csv": b"drive,verdict\nA,fine\n",
    "report.html": b"<!DOCTYPE html><title>my notes on the fleet</title>\n",
    "fleet.json": json.dumps({"tool": "seated_occupant fleet", "state": "complete"}).encode(),
    "summary/summary.txt": b"my summary of last week\n",
    "parts/notes.parquet": b"mine",
    "reports/review.txt": b"my review\n",
}


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry below ``folder``: a file's bytes, None for a folder."""
    return {str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes() for p in sorted(folder.rglob("*"))}


def _user_folder(folder: Path, entries: dict[str, bytes]) -> dict[str, bytes | None]:
    for name, content in {"thesis.tex": b"\\section{mine}\n", **entries}.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(content)
    return _snapshot(folder)


def _fleet(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str]]:
    code = run(args, processor=fleet_testing.PROCESSOR)
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert not any("Traceback" in line for line in lines), lines
    return code, lines


@pytest.mark.parametrize("force", [False, True])
def test_user_files_of_every_name_fleet_writes_keep_every_byte(
        fleet: Fleet, tmp_path: Path, capsys: pytest.CaptureFixture[str], force: bool) -> None:
    out = tmp_path / "mine"
    before = _user_folder(out, USER_ENTRIES)
    code, lines = _fleet([str(fleet.good[0]), "--out", str(out), "--reports", *(["--force"] if force else [])],
                         capsys)
    assert code == 2 and len(lines) == 1 and lines[0].startswith("fleet: error: ")
    # refused before any work: without --force for the folder, with it for the first fleet name that is taken
    assert ("--force" in lines[0]) if not force else (str(out / "fleet.json") in lines[0])
    assert _snapshot(out) == before


@pytest.mark.parametrize("name", [*USER_ENTRIES, "summary (a file)", "results.csv (a symlink)"])
def test_force_refuses_each_name_clash_naming_the_path(fleet: Fleet, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str], name: str) -> None:
    out = tmp_path / "mine"
    if name == "summary (a file)":
        before = _user_folder(out, {"summary": b"not a folder\n"})
        clash = out / "summary"
    elif name == "results.csv (a symlink)":
        before = _user_folder(out, {"elsewhere.csv": b"keep me\n"})
        (out / "results.csv").symlink_to(out / "elsewhere.csv")
        before = _snapshot(out)
        clash = out / "results.csv"
    else:
        before = _user_folder(out, {name: USER_ENTRIES[name]})
        clash = out / name.split("/", maxsplit=1)[0]
    code, lines = _fleet([str(fleet.good[0]), "--out", str(out), "--force", "--reports"], capsys)
    assert code == 2 and len(lines) == 1
    assert repr(str(clash)) in lines[0] and "fleet did not make" in lines[0]
    assert _snapshot(out) == before


@pytest.mark.parametrize("content", [b"{}", b"not json at all"])
def test_a_users_fleet_json_does_not_make_a_folder_fleet_output(fleet: Fleet, tmp_path: Path,
                                                               capsys: pytest.CaptureFixture[str],
                                                               content: bytes) -> None:
    out = tmp_path / "mine"
    before = _user_folder(out, {"fleet.json": content})
    code, lines = _fleet([str(fleet.good[0]), "--out", str(out)], capsys)
    assert code == 2 and len(lines) == 1 and MARKER_NAME in lines[0] and "--force" in lines[0]
    assert _snapshot(out) == before


def test_force_adds_fleet_files_beside_the_users_and_knows_them_on_the_next_run(
        fleet: Fleet, tmp_path: Path, capsys: pytest.CaptureFixture[str], shared_cluster: ClusterSettings) -> None:
    out = tmp_path / "mine"
    before = _user_folder(out, {".hidden": b"x", "data/raw.bin": bytes(range(256))})
    args = [str(fleet.good[0]), "--out", str(out), "--scheduler", str(shared_cluster.scheduler), "--no-progress"]
    for _ in range(2):  # the second forced run finds fleet's own files of the first and replaces them
        code, lines = _fleet([*args, "--force"], capsys)
        assert code == 0, lines
        after = _snapshot(out)
        assert {k: after.get(k) for k in before} == before  # every user byte is still there
        assert {"fleet.json", "results.parquet", "results.csv", "report.html", "summary", "parts"} <= set(after)
        assert not is_package_output(out)  # the folder stays the user's
        assert is_package_output(out / "parts") and is_package_output(out / "summary")
        assert (out / "parts" / OWN_FILES_NAME).is_file()
    code, lines = _fleet(args, capsys)  # without --force it is still a folder of the user's
    assert code == 2 and "--force" in lines[0]
    (out / "results.csv").write_bytes(b"edited by the user\n")  # no longer fleet's own
    code, lines = _fleet([*args, "--force"], capsys)
    assert code == 2 and repr(str(out / "results.csv")) in lines[0]
    assert (out / "results.csv").read_bytes() == b"edited by the user\n"


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@pytest.mark.parametrize("failure", ["no_scheduler", "not_a_recording", "bad_param", "bad_occupant"])
@pytest.mark.parametrize("target", ["missing", "empty"])
def test_a_failed_run_leaves_no_output_behind(fleet: Fleet, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                             failure: str, target: str) -> None:
    out = tmp_path / "a" / "b" / "out" if target == "missing" else tmp_path / "empty"
    if target == "empty":
        out.mkdir()
    before = sorted(os.listdir(tmp_path))
    args = [str(fleet.good[0]), "--out", str(out), "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
            "--connect-timeout", "1"]
    if failure == "not_a_recording":
        (tmp_path / "notes.txt").write_text("hello")
        before = sorted(os.listdir(tmp_path))
        args[0] = str(tmp_path / "notes.txt")
    elif failure == "bad_param":
        args += ["--param", "no_such_parameter=1"]
    elif failure == "bad_occupant":
        (tmp_path / "occupant.yaml").write_text("head_mass: [\n")
        before = sorted(os.listdir(tmp_path))
        args += ["--occupant", str(tmp_path / "occupant.yaml")]
    code, lines = _fleet(args, capsys)
    assert code == 2 and len(lines) == 1, lines
    assert sorted(os.listdir(tmp_path)) == before
    if target == "empty":
        assert list(out.iterdir()) == []
