"""The codebase enforces its own style: ruff and mypy, pinned in setup.py's test extra, configured in
pyproject.toml, run from the repository root. A violation fails the test run on a fresh clone."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _tool(module: str) -> None:
    try:
        __import__(module)
    except ImportError:
        pytest.fail(f"{module} is not installed; `pip install -e .[test]` installs the pinned version")


def _run(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *argv], cwd=REPO, capture_output=True, text=True, timeout=600)


def test_ruff_finds_nothing() -> None:
    _tool("ruff")
    result = _run("ruff", "check", "--no-cache", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def test_mypy_finds_nothing() -> None:
    _tool("mypy")
    result = _run("mypy")  # files and options from pyproject.toml
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_pinned_versions_are_the_ones_running() -> None:
    setup = (REPO / "setup.py").read_text(encoding="utf-8")
    for tool in ("ruff", "mypy"):
        result = _run(tool, "--version")
        version = result.stdout.split()[1]
        assert f'"{tool}=={version}"' in setup, (tool, version)
