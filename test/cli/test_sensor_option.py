"""``--sensor NAME=TOPIC`` of process and comfort BAG: what it takes, and bad values exit 2 with one line naming the
option and the value (before any output is made)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from seated_occupant.cli import comfort, make_bag, process
from seated_occupant.cli._sensor_option import SENSOR_NAMES, sensor_option
from seated_occupant.live.measured_block import Sensor

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path


def test_the_names_are_the_library_s_and_values_parse() -> None:
    assert tuple(s.value for s in Sensor) == SENSOR_NAMES
    assert sensor_option("seat=/vehicle/seat/imu") == ("seat", "/vehicle/seat/imu")
    assert sensor_option("floor=imu") == ("floor", "imu")


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("option") / "two"
    assert make_bag.main([str(out), "--signal", "random", "--duration", "2", "--sensors", "seat", "--quiet"]) == 0
    return out


@pytest.mark.parametrize(("values", "message"), [
    (["knee=/imu"], "--sensor: 'knee=/imu': unknown sensor 'knee'; known: floor, seat, backrest, feet, head"),
    (["seat"], "--sensor: 'seat': expected NAME=TOPIC"),
    (["seat="], "--sensor: 'seat=': expected NAME=TOPIC"),
    (["seat=1x"], "--sensor: 'seat=1x'"),
    (["seat=/seat_imu", "seat=/imu"], "--sensor seat=/imu: sensor seat given twice"),
    (["head=/seat_imu", "seat=/seat_imu"], "topic /seat_imu given for two sensors"),
    (["head=/head_imu"], "/head_imu"),  # not in the bag: the error lists what is
])
def test_bad_values_exit_2_with_one_line(bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                         values: list[str], message: str) -> None:
    argv = [a for v in values for a in ("--sensor", v)]
    for command, args in ((process.main, [str(bag), "--out", str(tmp_path / "out"), "--no-plots", *argv]),
                          (comfort.main, [str(bag), *argv])):
        assert _exit_code(command, args) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err
    assert not (tmp_path / "out").exists()


def _exit_code(command: Callable[[list[str]], int], args: list[str]) -> int | str | None:
    """The command's exit code, returned or raised by argparse (SystemExit)."""
    try:
        return command(args)
    except SystemExit as stop:
        return stop.code


def test_a_csv_record_refuses_the_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "record.csv"
    csv.write_text("t,az\n" + "".join(f"{k / 100},{9.8 + 0.1 * (k % 7):.4f}\n" for k in range(300)))
    assert _exit_code(comfort.main, [str(csv), "--sensor", "seat=/seat_imu"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--sensor applies to a bag, not to a CSV record" in err, err
