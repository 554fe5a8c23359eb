"""Bad bags as users meet them: a damaged index, a topic with nothing usable, a bad metadata.yaml, a folder
that is not a bag, options that do not apply, a repeated --param: one line on stderr naming the file and
what is wrong, exit 2, no traceback, no warning, nothing written.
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
def bags(tmp_path_factory: pytest.TempPathFactory, imu_bag: Callable[..., Path]) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bags")
    sine = 9.80665 + np.sin(2 * np.pi * 4.0 * np.arange(2000) / 500.0)
    with_nan = sine[:750].copy()
    with_nan[::7] = np.nan
    return {"good": imu_bag(root / "good", 2000, sine), "two": imu_bag(root / "two", 2, 9.80665),
            "out_of_range": imu_bag(root / "out_of_range", 1000, 1e7), "empty": imu_bag(root / "empty", 0, 0.0),
            "short_nan": imu_bag(root / "short_nan", 750, with_nan)}


def _run(*args: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=300)


def _one_line(code: int, err: str, *fragments: str) -> None:
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err and "Warning" not in err, err
    for fragment in fragments:
        assert fragment in err, err


def test_a_damaged_index_is_truncated_or_corrupt_for_comfort_process_and_bag_info(
        bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    from seated_occupant.cli import comfort, process
    from seated_occupant.io.mcap_index import read_summary

    bag = tmp_path / "damaged"
    shutil.copytree(bags["good"], bag)
    mcap = next(bag.glob("*.mcap"))
    chunk = read_summary(mcap).chunk_indexes[1]
    data = bytearray(mcap.read_bytes())
    at = min(chunk.message_index_offsets.values()) + 15 + 16 * 3 + 8  # 8 bytes of an index entry flipped
    data[at : at + 8] = bytes(b ^ 0xFF for b in data[at : at + 8])
    mcap.write_bytes(bytes(data))
    done = _run(BIN / "comfort", bag)
    _one_line(done.returncode, done.stderr, f"{mcap}: corrupt chunk at byte", "truncated or corrupt", "--salvage")
    info = _run(BIN / "bag_info", bag)
    _one_line(info.returncode, info.stderr, f"{mcap}: corrupt chunk at byte", "truncated or corrupt")
    assert process.main([str(bag), "--out", str(tmp_path / "out")]) == 2
    _one_line(2, capsys.readouterr().err, f"{mcap}: corrupt chunk at byte")
    assert not (tmp_path / "out").exists()
    assert comfort.main([str(bag), "--salvage"]) == 0
    assert "skipped the chunk" in capsys.readouterr().out


def test_a_topic_with_nothing_usable_is_an_error_naming_it(bags: dict[str, Path], tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.analysis.bag_process import process_recording
    from seated_occupant.cli import comfort
    from seated_occupant.errors import InputSignalError

    empty = _run(BIN / "process", bags["empty"], "--out", tmp_path / "out")
    _one_line(empty.returncode, empty.stderr, "topic /imu holds no messages")
    assert not (tmp_path / "out").exists()  # and no folder left where there was none
    assert comfort.main([str(bags["two"])]) == 2
    captured = capsys.readouterr()
    _one_line(2, captured.err, "topic /imu: 2 messages read", "at least 1 s of usable samples")
    assert captured.out == ""
    assert comfort.main([str(bags["out_of_range"])]) == 2
    _one_line(2, capsys.readouterr().err, "1000 messages read, 0 usable (dropped: 1000 out of range)")
    with pytest.raises(InputSignalError, match="holds no messages"):  # what the fleet turns into a failed row
        process_recording(bags["empty"], out_dir=tmp_path / "lib")
    assert not (tmp_path / "lib").exists()


def test_no_warning_is_raised(bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A record with non-finite samples (the envelope plot) and none of its running r.m.s. published (the
    legend): numpy and matplotlib warned on stderr about both."""
    import warnings

    from seated_occupant.cli import process

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = process.main([str(bags["short_nan"]), "--out", str(tmp_path / "out"), "--param",
                             "metrics_period_s=60"])
    assert code == 0, capsys.readouterr().err
    assert [str(w.message) for w in caught] == []
    assert (tmp_path / "out" / "short_nan" / "running_rms.png").is_file()


def test_a_bad_metadata_yaml_or_a_folder_that_is_not_a_bag(bags: dict[str, Path], tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    from seated_occupant.cli import comfort

    bag = tmp_path / "bag"
    shutil.copytree(bags["good"], bag)
    (bag / "metadata.yaml").write_text("other_tool_information:\n  version: 3\n")
    done = _run(BIN / "bag_info", bag)
    _one_line(done.returncode, done.stderr, f"{bag / 'metadata.yaml'}: rosbag2_bagfile_information: missing")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "a.txt").write_text("x")
    assert comfort.main([str(tmp_path / "notes")]) == 2
    _one_line(2, capsys.readouterr().err, "notes: not a rosbag2 bag (no metadata.yaml")


@pytest.mark.parametrize(("argv", "fragment"), [
    (["BAG", "--remove-gravity"], "--remove-gravity applies to a CSV record, not to a bag"),
    (["BAG", "--rate", "100"], "--rate applies to a CSV record, not to a bag"),
    (["BAG", "--weighting-z", "Wb"], "--weighting-z applies to a CSV record"),
    (["CSV", "--topic", "/imu"], "--topic applies to a bag, not to a CSV record"),
    (["CSV", "--salvage"], "--salvage applies to a bag"),
    (["BAG", "--exposure-hours", "1e9"], "daily exposure: 1000000000.0 h, expected a finite number in [0.01, 24] h"),
])
def test_options_that_do_not_apply_are_refused(bags: dict[str, Path], tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str], argv: list[str],
                                               fragment: str) -> None:
    from seated_occupant.cli import comfort

    csv = tmp_path / "record.csv"
    csv.write_text("t,az\n" + "".join(f"{k / 100},{9.8 + np.sin(k / 5):.4f}\n" for k in range(300)))
    args = [str(bags["good"]) if a == "BAG" else str(csv) if a == "CSV" else a for a in argv]
    try:
        code = comfort.main(args)
    except SystemExit as exit_:  # argparse's own errors
        code = int(exit_.code or 0)
    captured = capsys.readouterr()
    _one_line(code, captured.err, fragment)
    assert captured.out == ""


def test_every_comfort_option_is_classified_for_csv_and_bag() -> None:
    from seated_occupant.cli import comfort

    dests = {a.dest for a in comfort._parser()._actions if a.dest != "help"}
    groups = [set(comfort._CSV_ONLY), set(comfort._BAG_ONLY), set(comfort._BOTH)]
    assert set.union(*groups) == dests and sum(len(g) for g in groups) == len(dests)


def test_a_repeated_param_is_refused(bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import process

    assert process.main([str(bags["good"]), "--out", str(tmp_path / "out"), "--param", "sth_window_s=20",
                         "--param", "sth_window_s=30"]) == 2
    _one_line(2, capsys.readouterr().err, "--param sth_window_s given twice")
    assert not (tmp_path / "out").exists()
