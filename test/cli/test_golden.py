"""Golden files pinning what ``comfort --json`` and ``model_report --json`` print (fields and values).

A refactoring must not change the published output. The records are built here from fixed formulas
(no randomness), written to CSV with a fixed format, and each command's JSON is compared with the
committed file in ``test/cli/golden/``: the same keys, the same strings and numbers within 1e-9 relative
(1e-12 absolute for values that are round-off around zero).
Regenerate after an intended change with ``SEATED_OCCUPANT_REGENERATE_GOLDEN=1 python -m pytest
test/cli/test_golden.py`` and review the diff.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from seated_occupant.cli import comfort, model_report

GOLDEN = Path(__file__).resolve().parent / "golden"
REGENERATE = os.environ.get("SEATED_OCCUPANT_REGENERATE_GOLDEN") == "1"
RELATIVE = 1e-9


def _record(path: Path, *, fs: float, duration_s: float, jitter: bool, time_header: str | None) -> Path:
    """Three axes of sines, a gravity offset and a deterministic 'noise' of incommensurate tones."""
    n = int(round(duration_s * fs))
    t = np.arange(n) / fs
    if jitter:  # irregular stamps, deterministic: resampled by the reader
        t = t + 0.03 / fs * (-1.0) ** np.arange(n)
    noise = 0.05 * np.sin(2 * np.pi * 17.3 * t) + 0.03 * np.sin(2 * np.pi * 29.1 * t + 0.4)
    x = 0.3 * np.sin(2 * np.pi * 1.3 * t) + noise
    y = 0.2 * np.sin(2 * np.pi * 2.1 * t + 0.5) - noise
    z = 9.80665 + 0.9 * np.sin(2 * np.pi * 4.7 * t + 1.0) + 0.4 * np.sin(2 * np.pi * 11.0 * t) + 2 * noise
    z[n // 2 : n // 2 + 3] += 60.0  # one shock: crest factor and additional methods
    if time_header is None:
        np.savetxt(path, np.column_stack([x, y, z]), delimiter=",", header="ax,ay,az", comments="", fmt="%.9f")
    else:
        stamps = t * 1e3 if "ms" in time_header else t
        np.savetxt(path, np.column_stack([stamps, x, y, z]), delimiter=",", header=f"{time_header},ax,ay,az",
                   comments="", fmt="%.9f")
    return path


COMFORT_CASES: dict[str, tuple[dict[str, Any], list[str]]] = {
    "comfort_default": (dict(fs=200.0, duration_s=30.0, jitter=False, time_header="time"), ["--remove-gravity"]),
    "comfort_rate_head": (dict(fs=100.0, duration_s=20.0, jitter=False, time_header=None),
                          ["--rate", "100", "--location", "head", "--subtract", "z=9.80665"]),
    "comfort_resampled_options": (dict(fs=250.0, duration_s=25.0, jitter=True, time_header="time [ms]"),
                                  ["--weighting-z", "Wb", "--settle", "2", "--exposure-hours", "2",
                                   "--running", "exponential", "--location", "seat-surface"]),
    "comfort_seat_iso": (dict(fs=200.0, duration_s=12.0, jitter=False, time_header="time"),
                         ["--location", "seat-surface", "--exposure-hours", "0.5"]),
}


def _compare(actual: Any, expected: Any, where: str = "$") -> None:
    if isinstance(expected, dict):
        assert isinstance(actual, dict), where
        assert list(actual) == list(expected), f"{where}: keys {list(actual)} != {list(expected)}"
        for key in expected:
            _compare(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), f"{where}: {actual!r} != {expected!r}"
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            _compare(a, e, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(expected, bool):
        assert isinstance(actual, (int, float)) and not isinstance(actual, bool), f"{where}: {actual!r}"
        assert math.isclose(actual, expected, rel_tol=RELATIVE, abs_tol=1e-12), f"{where}: {actual!r} != {expected!r}"
    else:
        assert type(actual) is type(expected) and actual == expected, f"{where}: {actual!r} != {expected!r}"


def _check(name: str, document: Any) -> None:
    golden = GOLDEN / f"{name}.json"
    if REGENERATE:
        golden.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    _compare(document, json.loads(golden.read_text(encoding="utf-8")))


@pytest.mark.parametrize("name", sorted(COMFORT_CASES))
def test_comfort_json_is_unchanged(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    record_options, argv = COMFORT_CASES[name]
    path = _record(tmp_path / "record.csv", **record_options)
    assert comfort.main([str(path), "--json", *argv]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["file"] == str(path)
    document["file"] = "record.csv"  # the temporary folder differs per run
    _check(name, document)


@pytest.mark.parametrize("backrest", ["file", "fixed"])
def test_model_report_json_is_unchanged(backrest: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["--output", str(tmp_path / "report"), "--no-plots", "--json"]
    if backrest != "file":
        argv += ["--backrest", backrest]
    assert model_report.main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "report" / "report.json").read_text(encoding="utf-8"))
    _compare(written, printed)
    _check(f"model_report_{backrest}", printed)


def test_json_output_never_holds_nan() -> None:
    from seated_occupant.cli._common import to_json

    text = to_json({"a": float("nan"), "b": [1.0, float("inf")], "c": {"d": -float("inf"), "e": "nan"}})
    assert json.loads(text) == {"a": None, "b": [1.0, None], "c": {"d": None, "e": "nan"}}
