"""The output rule of every command that writes a folder (process, model_report, analyze), as users type them:
a target is replaced only where it is empty or carries the package's marker; anything else is refused
without --force, and even with --force nothing of the user's is deleted or replaced (a clash is refused
before any work, naming the path); a failed run leaves no folder where there was none; a path at or
inside a file is one line, exit 2.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pytest

if TYPE_CHECKING:
    from collections.abc import Callable

BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory, imu_bag: Callable[..., Path]) -> Path:
    """3 s of a 4 Hz vertical sine at 500 Hz over gravity, as an IMU would read it."""
    return imu_bag(tmp_path_factory.mktemp("bags") / "sine", 1500,
                   9.80665 + np.sin(2 * np.pi * 4.0 * np.arange(1500) / 500.0), speed=False)


def _run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300)


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry under ``folder`` with its bytes (None for a folder): what must stay as it was."""
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None) for p in sorted(folder.rglob("*"))}


def _one_line_refusal(done: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr, done.stderr
    for fragment in fragments:
        assert fragment in done.stderr, done.stderr


def test_process_checks_the_out_folder_itself(bag: Path, tmp_path: Path) -> None:
    """mkdir u7; echo mine > u7/summary.txt; echo x > u7/summary.json; process BAG --out u7"""
    u7 = tmp_path / "u7"
    u7.mkdir()
    (u7 / "summary.txt").write_text("mine\n")
    (u7 / "summary.json").write_text("x\n")
    before = _snapshot(u7)
    _one_line_refusal(_run(BIN / "process", bag, "--out", u7), "'" + str(u7) + "'", "did not make", "--force")
    # With --force the clash is refused before any work (no bag folder appears), naming the file.
    _one_line_refusal(_run(BIN / "process", bag, "--out", u7, "--force"), str(u7 / "summary.json"))
    assert _snapshot(u7) == before


@pytest.mark.parametrize("name", ["report.json", "time_history.png", "report.html", "outputs"])
def test_forced_process_never_replaces_a_users_file_in_the_bags_folder(bag: Path, tmp_path: Path, name: str) -> None:
    (tmp_path / "u3" / "sine").mkdir(parents=True)
    (tmp_path / "u3" / "sine" / name).write_text("the user's")
    before = _snapshot(tmp_path)
    _one_line_refusal(_run(BIN / "process", bag, "--out", tmp_path / "u3", "--force"), str(tmp_path / "u3" / "sine" /
                                                                                            name))
    assert _snapshot(tmp_path) == before


def test_forced_model_report_never_replaces_a_users_report(tmp_path: Path) -> None:
    (tmp_path / "u1").mkdir()
    (tmp_path / "u1" / "report.txt").write_text("my report")
    before = _snapshot(tmp_path)
    _one_line_refusal(_run(BIN / "model_report", "--out", tmp_path / "u1", "--force"), str(tmp_path / "u1" /
                                                                                          "report.txt"))
    assert _snapshot(tmp_path) == before


def test_an_unreadable_bag_or_compare_bag_is_refused_before_any_folder_is_made(bag: Path, tmp_path: Path) -> None:
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "broken.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\0" * 64)
    _one_line_refusal(_run(BIN / "process", bag, tmp_path / "broken", "--out", tmp_path / "a" / "b"), "broken.mcap")
    _one_line_refusal(_run(BIN / "process", bag, "--out", tmp_path / "c", "--compare", tmp_path / "nope"),
                      "--compare", "nope")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken"]


@pytest.mark.parametrize(("command", "where"), [(["process", "BAG", "--out"], "env.sh"),
                                                (["process", "BAG", "--out"], "env.sh/x"),
                                                (["analyze", "modes", "--out"], "env.sh/x"),
                                                (["model_report", "--out"], "env.sh/x/y")])
def test_an_out_path_at_or_inside_a_file_is_one_line(bag: Path, tmp_path: Path, command: list[str], where: str) -> None:
    (tmp_path / "env.sh").write_text("export A=1\n")
    args = [str(bag) if a == "BAG" else a for a in command]
    _one_line_refusal(_run(BIN / args[0], *args[1:], tmp_path / where, "--force"), "env.sh",
                      "is not a folder" if where == "env.sh" else f"{tmp_path / 'env.sh'}' is a file, not a folder")
    assert (tmp_path / "env.sh").read_text() == "export A=1\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["env.sh"]


# ---- the general property: every name each command writes, as a user's file or folder ----------------------


def _options(force: bool, plots: bool) -> list[str]:
    return [*(["--force"] if force else []), *([] if plots else ["--no-plots"])]


def _process(bag: Path, out: Path, force: bool, plots: bool) -> int:
    from seated_occupant.cli import process

    return process.main([str(bag), "--out", str(out), *_options(force, plots)])


def _model_report(bag: Path, out: Path, force: bool, plots: bool) -> int:
    from seated_occupant.cli import model_report

    return model_report.main(["--out", str(out), *_options(force, plots)])


# Each analyze subcommand on a small study (seconds at most where it runs) and the names it writes.
_ANALYZE: dict[str, tuple[list[str], tuple[str, ...]]] = {
    "modes": ([], ("modes.json", "modes.png")),
    "frf": (["--max-frequency", "5"], ("frf.json", "frf.png", "sth.png")),
    "posture": (["--step", "15"], ("posture.json", "posture.png")),
    "stiffness": (["--points", "3"], ("stiffness.json", "stiffness.png")),
    "veering": (["--points", "3"], ("veering.json", "veering.png")),
    "sweep": (["--amplitudes", "3", "--frequencies", "1,1.5,0.25", "--dwell", "2", "--workers", "1"],
              ("sweep.json", "sweep.png", "sweep_peaks.png")),
    "identify": (["--frequencies", "4.9", "--fit-stiffness", "seat"],
                 ("identify.json", "identify.png", "identified_occupant.yaml")),
}


def _analyze(subcommand: str) -> Callable[[Path, Path, bool, bool], int]:
    def run(bag: Path, out: Path, force: bool, plots: bool) -> int:
        from seated_occupant.cli import analyze

        return analyze.main([subcommand, *_ANALYZE[subcommand][0], "--out", str(out), *_options(force, plots)])

    return run


# (command, the folder it is given relative to the target, the names it writes there and in subfolders)
_COMMANDS: dict[str, tuple[Callable[[Path, Path, bool, bool], int], dict[str, tuple[str, ...]]]] = {
    "process": (_process, {".": ("summary.json", "summary.txt", "sine"),
                           "sine": ("report.json", "outputs", "time_history.png", "running_rms.png",
                                    "report.html")}),
    "model_report": (_model_report, {".": ("report.txt", "report.json", "sth.png", "modes.png")}),
    **{f"analyze {name}": (_analyze(name), {".": names}) for name, (_, names) in _ANALYZE.items()},
}


def _user_entries(target: Path, names: dict[str, tuple[str, ...]], kind: str) -> None:
    target.mkdir()
    (target / "thesis.tex").write_bytes(b"the user's own work\n")
    for folder, entries in names.items():
        for name in entries:
            if (target / folder / name).exists() or name in names:
                continue  # a folder the command writes into: it holds the user's entries of the next level
            path = target / folder / name
            path.parent.mkdir(parents=True, exist_ok=True)
            if kind == "file":
                path.write_bytes(f"the user's {name}\n".encode())
            else:
                path.mkdir()
                (path / "inside.txt").write_bytes(b"the user's file in a folder of theirs\n")


@pytest.mark.parametrize("force", [False, True])
@pytest.mark.parametrize("kind", ["file", "folder"])
@pytest.mark.parametrize("command", sorted(_COMMANDS))
def test_every_user_byte_stays_whatever_the_names(bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                  command: str, kind: str, force: bool) -> None:
    run, names = _COMMANDS[command]
    target = tmp_path / "target"
    _user_entries(target, names, kind)
    before = _snapshot(target)
    assert run(bag, target, force, True) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert ("--force" in err) if not force else ("would be replaced" in err), err
    assert _snapshot(target) == before, "nothing of the user's changed, nothing was added"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["target"], "no temporary folder left beside it"


@pytest.mark.parametrize("command", sorted(_COMMANDS))
def test_forced_into_a_users_folder_adds_beside_and_keeps_every_byte(bag: Path, tmp_path: Path, command: str) -> None:
    from seated_occupant.io.outdir import ADDED_NAME

    run, names = _COMMANDS[command]
    target = tmp_path / "target"
    target.mkdir()
    (target / "thesis.tex").write_bytes(b"the user's own work\n")
    (target / "data").mkdir()
    (target / "data" / "run1.csv").write_bytes(b"t,a\n0,1\n")
    before = _snapshot(target)
    assert run(bag, target, True, False) == 0
    if command == "process":
        assert run(bag, target, True, False) == 0  # again: it replaces what it added, still nothing of the user's
    after = _snapshot(target)
    assert {k: v for k, v in after.items() if k in before} == before
    assert {n for n in names["."] if not n.endswith(".png")} <= set(after) and ADDED_NAME in after


# ---- a user's plain file, or a folder of theirs where a bag goes: never replaced, with or without --force ----


def _make_bag(bag: Path, out: Path, force: bool, plots: bool) -> int:
    from seated_occupant.cli import make_bag

    return make_bag.main([str(out), "--signal", "random", "--duration", "1", "--quiet", *_options(force, True)])


def _fleet(bag: Path, out: Path, force: bool, plots: bool) -> int:
    pytest.importorskip("distributed")
    from seated_occupant.cli import fleet

    return fleet.main([str(bag), "--out", str(out), "--no-progress", *(["--force"] if force else [])])


_EVERY_WRITER = {**{name: run for name, (run, _) in _COMMANDS.items()}, "make_bag": _make_bag, "fleet": _fleet}


@pytest.mark.parametrize("force", [False, True])
@pytest.mark.parametrize("command", sorted(_EVERY_WRITER))
def test_a_users_plain_file_at_the_target_is_never_replaced(bag: Path, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str], command: str,
                                                              force: bool) -> None:
    target = tmp_path / "target"
    target.write_bytes(b"the user's own file\n")
    code = _EVERY_WRITER[command](bag, target, force, False)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err and "target" in err, err
    assert target.read_bytes() == b"the user's own file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["target"], "nothing made beside it"


@pytest.mark.parametrize("force", [False, True])
def test_make_bag_never_replaces_a_users_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                force: bool) -> None:
    """A forced make_bag replaces only a bag: a folder of the user's (no metadata.yaml) stays as it is."""
    target = tmp_path / "target"
    _user_entries(target, {".": ("metadata.yaml.bak", "notes")}, "folder")
    before = _snapshot(target)
    assert _make_bag(tmp_path, target, force, False) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "not a rosbag2 bag" in err, err
    assert _snapshot(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["target"]
