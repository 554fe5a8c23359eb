"""Every fleet option with bad values (0, -1, huge, NaN, text, empty): one line, exit 2, nothing written, at once.

All of these are refused before any cluster starts (the scheduler given is one nobody listens on, so a
check that came too late would show as a connection error instead of the option's own message).
"""

from __future__ import annotations

import socket
from typing import TYPE_CHECKING

import fleet_testing
import pytest

from seated_occupant.cli.fleet import run
from seated_occupant.errors import ParameterError
from seated_occupant.fleet.cluster import MAX_ALLOWED_FAILURES, ClusterSettings, check_settings, worker_limit

if TYPE_CHECKING:
    from pathlib import Path

    from conftest import Fleet

BAD_VALUES = {
    "--workers": ["0", "-1", "1000", "1e3", "nan", "many", ""],
    "--allowed-failures": ["-1", str(MAX_ALLOWED_FAILURES + 1), "1e9", "nan", "some", ""],
    "--connect-timeout": ["0", "-1", "1e300", "inf", "nan", "soon", ""],
    "--scheduler": ["garbage!!", "http://127.0.0.1:8786", "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999", "tcp://",
                    "inproc://x", ""],
    "--out": [""],
    "--list": ["", "missing.txt", "/dev/zero", "garbage.yaml"],
    "--param": ["no_such_parameter=1", "sth_window_s", "=1", "sth_window_s=text", ""],
    "--occupant": ["", "missing.yaml", "garbage.yaml"],
    "INPUT": ["", "missing_drive"],
}
CASES = [(option, value) for option, values in BAD_VALUES.items() for value in values]


def _dead_scheduler() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp://127.0.0.1:{probe.getsockname()[1]}"


@pytest.mark.parametrize("option, value", CASES, ids=[f"{o}={v!r}" for o, v in CASES])
def test_a_bad_option_value_is_one_line_exit_2_nothing_written(
        fleet: Fleet, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
        option: str, value: str) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "garbage.yaml").write_bytes(b"\x00\xff not yaml [\n")
    out = tmp_path / "out"
    args = {"INPUT": str(fleet.good[0]), "--out": str(out), "--scheduler": _dead_scheduler()}
    if option in ("--workers", "--allowed-failures"):
        del args["--scheduler"]  # LocalCluster options; refused before one starts
    args[option] = value
    argv = [args.pop("INPUT"), *(item for pair in args.items() for item in pair)]
    before = sorted(p.name for p in tmp_path.iterdir())
    try:
        code = run(argv, processor=fleet_testing.PROCESSOR)
    except SystemExit as stop:  # argparse's refusal
        code = stop.code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("fleet: error: ") and "Traceback" not in err, err
    assert "cannot reach" not in lines[0]  # refused by its own check, before any cluster
    if option != "INPUT":  # the option, or what it named (a file, a parameter)
        assert option in lines[0] or (value and value.partition("=")[0] in lines[0]), lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_more_workers_than_the_machine_takes_are_refused_naming_the_limit() -> None:
    limit = worker_limit()
    check_settings(ClusterSettings(workers=limit.workers))
    with pytest.raises(ParameterError) as error:
        check_settings(ClusterSettings(workers=limit.workers + 1))
    message = str(error.value)
    assert f"--workers {limit.workers + 1}" in message and f"1 to {limit.workers}" in message
    assert f"on {limit.cores} core(s)" in message


@pytest.mark.parametrize("extra, word", [
    (["--allowed-failures", "2", "--scheduler", "tcp://head:8786"], "LocalCluster"),
    (["--connect-timeout", "5"], "--scheduler only"),
    (["--workers", "2", "--scheduler", "tcp://head:8786"], "LocalCluster"),
])
def test_an_option_that_does_not_apply_is_refused(fleet: Fleet, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                  extra: list[str], word: str) -> None:
    with pytest.raises(SystemExit) as stop:
        run([str(fleet.good[0]), "--out", str(tmp_path / "out"), *extra], processor=fleet_testing.PROCESSOR)
    lines = capsys.readouterr().err.splitlines()
    assert stop.value.code == 2 and len(lines) == 1 and extra[0] in lines[0] and word in lines[0]
    assert not (tmp_path / "out").exists()
