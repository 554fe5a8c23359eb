"""Target STH curves from CSV files, their peaks, and the occupant file writer."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pytest

from seated_occupant.errors import RecordFormatError
from seated_occupant.io.occupant_file import load_occupant, write_occupant_yaml
from seated_occupant.io.targets import curve_peaks, read_target_csv
from seated_occupant.occupant.parameters import Backrest, OccupantParameters

if TYPE_CHECKING:
    from pathlib import Path


def _rows(n: int = 12) -> list[str]:
    return [f"{0.5 * (i + 1)},{1 + 0.1 * i},{-10.0 * i}" for i in range(n)]


def test_reads_units_phase_and_comments(tmp_path: Path) -> None:
    file = tmp_path / "t.csv"
    file.write_text("# measured\nFrequency [Hz],STH,Phase [deg]\n" + "\n".join(_rows()) + "\n")
    curve = read_target_csv(file)
    assert curve.frequencies_hz[0] == 0.5 and curve.magnitude[-1] == pytest.approx(2.1)
    assert curve.phase_rad is not None and curve.phase_rad[1] == pytest.approx(-math.radians(10))


def test_whitespace_and_radians(tmp_path: Path) -> None:
    file = tmp_path / "t.txt"
    file.write_text("f gain phase_rad\n" + "\n".join(r.replace(",", " ") for r in _rows()) + "\n")
    curve = read_target_csv(file)
    assert curve.phase_rad is not None and curve.phase_rad[1] == pytest.approx(-10.0)


@pytest.mark.parametrize(("text", "message"), [
    ("time,az\n" + "\n".join(_rows()), r"no frequency column among \['time', 'az'\]"),
    ("frequency,magnitude\n1,1\n2,1\n", "2 data rows; at least 8"),
    ("frequency,magnitude\n" + "\n".join(f"{f},1" for f in (1, 2, 3, 2.5, 4, 5, 6, 7, 8)),
     r"line 5: frequency 2.5 Hz does not follow 3.0 Hz"),
    ("frequency,magnitude\n" + "\n".join(f"{f},x" for f in range(1, 10)), r"line 2, column 'magnitude': 'x'"),
    ("frequency [kHz],magnitude\n" + "\n".join(_rows()), "unit 'khz' not supported"),
])
def test_bad_files_name_file_line_and_value(tmp_path: Path, text: str, message: str) -> None:
    file = tmp_path / "bad.csv"
    file.write_text(text)
    with pytest.raises(RecordFormatError, match=message) as info:
        read_target_csv(file)
    assert str(file) in str(info.value)


def test_peak_of_an_analytic_resonance() -> None:
    # Base-excited 1-DOF: |H| peaks where d|H|/df = 0, found here on a very fine grid.
    wn, zeta = 2 * math.pi * 4.2, 0.15

    def gain(f: np.ndarray) -> np.ndarray:
        s = 2j * math.pi * f
        return np.abs((2 * zeta * wn * s + wn ** 2) / (s ** 2 + 2 * zeta * wn * s + wn ** 2))

    fine = np.linspace(3.5, 4.5, 200001)
    exact = fine[np.argmax(gain(fine))]
    coarse = np.arange(0.5, 20.0, 0.25)
    (peak,) = curve_peaks(coarse, gain(coarse))
    assert peak == pytest.approx(exact, abs=0.02)


def test_occupant_file_round_trip(tmp_path: Path) -> None:
    params = OccupantParameters(name='subject "A"', backrest=Backrest.FIXED, seat_spring_1_stiffness=71234.5678901)
    file = write_occupant_yaml(params, tmp_path / "o.yaml", comments=["made by a test"])
    assert load_occupant(file) == params
