"""The ISO 5982:2001 mean STH, and the shipped occupant identified to it, against the closed form."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.analysis.iso5982 import band_errors, builtin_target, iso5982_sth
from seated_occupant.io.occupant_file import load_occupant
from seated_occupant.io.targets import TargetCurve
from seated_occupant.occupant.linear import Output, frequency_response, linearize
from seated_occupant.occupant.model import build_model

REPO = Path(__file__).resolve().parents[2]


def _closed_form(f: np.ndarray) -> np.ndarray:
    """ISO 5982:2001 mean STH as the issue states it: s = j f, f in Hz."""
    s = 1j * np.asarray(f, dtype=float)
    return (275 * (s**2 + 13.16 * s + 149.65) * (s**2 + 4.24 * s + 38.0) * (s**2 + 3.62 * s + 9.83)
            / ((s**2 + 28.21 * s + 324) * (s**2 + 10.69 * s + 121) * (s**2 + 3.67 * s + 30.25)
               * (s**2 + 3.78 * s + 12.96)))


def test_the_curve_is_the_closed_form_with_its_published_values() -> None:
    f = np.linspace(0.0, 25.0, 2501)
    assert np.allclose(iso5982_sth(f), _closed_form(f), rtol=1e-13)
    gain = np.abs(iso5982_sth(np.array([0.0, 4.0, 5.0])))
    assert gain == pytest.approx([1.000, 1.472, 1.465], abs=5e-4)
    peak = int(np.argmax(np.abs(iso5982_sth(f))))
    assert f[peak] == pytest.approx(4.48, abs=0.01) and abs(iso5982_sth(f[peak])) == pytest.approx(1.50, abs=0.005)


def test_the_built_in_target_has_modulus_and_phase_over_the_standards_band() -> None:
    target = builtin_target("iso5982")
    assert target.frequencies_hz[0] == 0.5 and target.frequencies_hz[-1] == 20.0
    h = _closed_form(target.frequencies_hz)
    assert target.magnitude == pytest.approx(np.abs(h), rel=1e-12)
    assert target.phase_rad is not None and target.phase_rad == pytest.approx(np.angle(h), abs=1e-12)


def test_band_errors_are_relative_to_the_target() -> None:
    f = np.arange(1.0, 20.01, 0.5)
    curve = TargetCurve(f, np.ones(f.size), np.zeros(f.size), "flat")
    model = np.where(f < 10, 1.1, 0.5) * np.exp(1j * np.radians(np.where(f <= 6.3, 0.0, -20.0)))
    errors = band_errors(curve, model)
    assert errors["0.5-6.3 Hz"]["largest_relative_error"] == pytest.approx(0.1)
    assert errors["0.5-6.3 Hz"]["largest_phase_error_deg"] == pytest.approx(0.0, abs=1e-12)
    assert errors["6.3-10 Hz"]["points"] == 8 and errors["6.3-10 Hz"]["largest_relative_error"] == pytest.approx(-0.5)
    assert errors["10-20 Hz"]["rms_relative_error"] == pytest.approx(0.5)
    assert errors["10-20 Hz"]["largest_phase_error_deg"] == pytest.approx(-20.0)


def test_the_shipped_occupant_is_a_75_kg_adult_upright_without_a_backrest() -> None:
    p = load_occupant("iso5982_mean")
    # Dempster's fractions as Winter tabulates them: head and neck 0.081, trunk 0.497, arm 0.050, thigh 0.100.
    assert (p.head_mass, p.trunk_mass, p.lower_body_mass) == pytest.approx(
        (0.081 * 75, (0.497 + 2 * 0.050) * 75, 2 * 0.100 * 75), rel=1e-12)
    assert math.degrees(p.backrest_angle) == pytest.approx(90.0)
    assert p.element_stiffness[2:4] == (0.0, 0.0) and p.element_damping[2:4] == (0.0, 0.0)


def _shipped_sth(f: np.ndarray) -> np.ndarray:
    return frequency_response(linearize(build_model(load_occupant("iso5982_mean"))), f, Output.HEAD_VERTICAL)


def test_the_shipped_occupant_is_within_10_percent_of_the_mean_from_half_to_6_3_hz() -> None:
    f = np.round(np.arange(0.5, 6.3001, 0.05), 6)
    relative = np.abs(_shipped_sth(f)) / np.abs(_closed_form(f)) - 1
    worst = int(np.argmax(np.abs(relative)))
    assert abs(relative[worst]) < 0.10, f"{100 * relative[worst]:+.1f} % at {f[worst]} Hz"


def test_docs_state_the_fit_per_band_as_the_model_gives_it() -> None:
    # docs/model.md section 7 gives the largest and r.m.s. error per band on the target's 0.1 Hz points.
    target = builtin_target("iso5982")
    computed = band_errors(target, _shipped_sth(target.frequencies_hz))
    text = (REPO / "docs" / "model.md").read_text(encoding="utf-8")
    for band, e in computed.items():
        row = re.search(rf"^\| {re.escape(band)} \| ([+-]\d+\.\d) % at ([\d.]+) Hz \| (\d+\.\d) % \|", text,
                        re.MULTILINE)
        assert row is not None, f"docs/model.md has no row for {band}"
        assert float(row[1]) == pytest.approx(100 * e["largest_relative_error"], abs=0.051)
        assert float(row[2]) == pytest.approx(e["at_hz"], abs=1e-9)
        assert float(row[3]) == pytest.approx(100 * e["rms_relative_error"], abs=0.051)
    assert computed["6.3-10 Hz"]["largest_relative_error"] < -0.10  # the paper's 7-15 Hz: the model is low
