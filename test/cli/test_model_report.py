"""The `model_report` command: what it writes, and its errors."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import TYPE_CHECKING

import pytest

from seated_occupant.cli.model_report import main

if TYPE_CHECKING:
    from pathlib import Path

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TABLE_2_HZ = (4.20, 7.50, 9.99, 19.70, 21.35)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    assert main(["--out", str(out)]) == 0
    return out


def test_writes_text_json_and_plots(report_dir: Path) -> None:
    for name in ("report.txt", "report.json", "sth.png", "modes.png"):
        assert (report_dir / name).is_file(), name
    for name in ("sth.png", "modes.png"):
        assert (report_dir / name).read_bytes()[:8] == PNG_MAGIC
    assert not list(report_dir.parent.glob(".*partial*")) and (report_dir / ".seated_occupant_output").is_file()


def test_json_holds_the_paper_numbers(report_dir: Path) -> None:
    document = json.loads((report_dir / "report.json").read_text())
    frequencies = document["natural_frequencies_hz"]
    for ours, paper, tolerance in zip(frequencies, TABLE_2_HZ, (0.01, 0.01, 0.01, 0.01, 0.03), strict=True):
        assert ours == pytest.approx(paper, rel=tolerance)
    fixed = document["sth"]["fixed"]
    assert fixed["peak_gain"] == pytest.approx(3.163, rel=0.003)  # docs/model.md section 3
    assert fixed["peak_hz"] == pytest.approx(4.16, abs=0.01)
    assert document["sth"]["moving"]["peak_gain"] < fixed["peak_gain"]
    assert sum(document["equilibrium"]["element_forces"][k] for k in ("seat_1", "seat_2")) == pytest.approx(
        -9.80665 * (10.49 + 33.98 + 6.67), rel=1e-9)


def test_text_report_names_the_occupant_and_modes(report_dir: Path) -> None:
    text = (report_dir / "report.txt").read_text()
    assert "bae_kang_2018" in text and "Natural frequencies" in text and "hip vertical" in text


def test_no_plots_leaves_no_plot_of_an_earlier_run(tmp_path: Path) -> None:
    out = tmp_path / "report"
    assert main(["--out", str(out)]) == 0 and (out / "sth.png").is_file()
    assert main(["--output", str(out), "--no-plots"]) == 0  # --output is the old name of --out
    assert not (out / "sth.png").exists() and (out / "report.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no temporary folder left


def test_a_folder_it_did_not_make_is_refused_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    (mine / "sth.png").write_bytes(b"my own plot")
    assert main(["--out", str(mine), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "did not make" in err and "--force" in err
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt", "sth.png"]
    assert main(["--out", str(mine), "--no-plots", "--force"]) == 0
    assert (mine / "notes.txt").read_text() == "keep me" and (mine / "report.json").is_file()
    assert (mine / "sth.png").read_bytes() == b"my own plot"  # the user's, though named like a plot: kept
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["--out", str(empty), "--no-plots"]) == 0 and (empty / ".seated_occupant_output").is_file()


def test_interrupted_run_keeps_the_last_report_whole(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from seated_occupant.analysis import plots

    out = tmp_path / "report"
    assert main(["--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()

    def interrupted(*args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "plot_modes", interrupted)
    assert main(["--out", str(out), "--backrest", "fixed"]) == 130
    assert capsys.readouterr().err == "model_report: interrupted\n"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_stdout_that_cannot_be_written_is_one_line(tmp_path: Path) -> None:
    with open("/dev/full", "w") as full:
        result = subprocess.run([sys.executable, "-m", "seated_occupant.cli.model_report", "--out",
                                 str(tmp_path / "r"), "--no-plots", "--json"], stdout=full, stderr=subprocess.PIPE,
                                text=True, timeout=120)
    assert result.returncode == 1 and result.stderr.count("\n") == 1, result.stderr
    assert "cannot write the output to stdout: No space left on device" in result.stderr
    assert (tmp_path / "r" / "report.json").is_file()


@pytest.mark.parametrize("content", ["trunk_mass: [1\n", "trunk_mass: -3\n", "[1, 2]: 3\n",
                                     f"trunk_mass: {'9' * 400}\n", "a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\n",
                                     "trunk_mass: 1:30\n"])
def test_bad_occupant_file_exits_2_naming_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   content: str) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(content)
    assert main(["--occupant", str(bad), "--output", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and " line " in err[0] and len(err[0]) < 400
    assert not (tmp_path / "out").exists()


def test_output_that_is_a_file_or_unwritable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "file"
    target.write_text("keep me")
    assert main(["--out", str(target), "--no-plots"]) == 2
    assert target.read_text() == "keep me"
    blocked = tmp_path / "blocked"
    (blocked / "report.txt").mkdir(parents=True)
    assert main(["--out", str(blocked), "--no-plots", "--force"]) == 1
    assert "report.txt" in capsys.readouterr().err
    assert (blocked / "report.txt").is_dir() and sorted(p.name for p in tmp_path.iterdir()) == ["blocked", "file"]


def test_the_iso5982_reference_beside_a_shipped_occupant_by_name(tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    import numpy as np

    from seated_occupant.analysis.iso5982 import iso5982_sth

    out = tmp_path / "report"
    assert main(["--occupant", "iso5982_mean", "--reference", "iso5982", "--out", str(out), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["occupant"]["name"] == "iso5982_mean"
    reference = document["reference_sth"]
    f = np.array(reference["frequencies_hz"])
    assert f[0] >= 0.5 and f[-1] == pytest.approx(20.0)
    assert reference["gain"] == pytest.approx(np.abs(iso5982_sth(f)).tolist(), rel=1e-12)
    # The occupant identified to the curve is within 10 % of it up to 6.3 Hz on the report's grid too.
    assert abs(reference["errors_per_band"]["fixed backrest"]["0.5-6.3 Hz"]["largest_relative_error"]) < 0.10
    text = (out / "report.txt").read_text()
    assert text.startswith("seated_occupant model report: occupant 'iso5982_mean'")
    assert "rigid-body mode" in text and "Against the ISO 5982:2001 mean STH" in text
    assert (out / "sth.png").read_bytes()[:8] == PNG_MAGIC


def test_an_unknown_occupant_name_lists_the_shipped_ones(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--occupant", "iso5982", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "bae_kang_2018, iso5982_mean" in err and "'iso5982_mean'" in err
    assert not (tmp_path / "r").exists()
