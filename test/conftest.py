"""Suite-wide pytest set-up: DDS isolation for every test and a few shared fixtures."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent


def pytest_configure(config: pytest.Config) -> None:
    # scripts/test.sh sets these; a bare `python -m pytest` gets the same isolation: discovery stays on
    # this host and the run gets its own domain (1..101, from the PID), away from other runs and live nodes.
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(os.getpid() % 101 + 1))
    # The real-browser harness (fixtures `browser`, `open_page`) serves every folder's report tests; in
    # importlib mode a test module cannot import it by name, so it is registered as a plugin.
    spec = importlib.util.spec_from_file_location("browser_harness", REPO_ROOT / "test" / "htmlpage" / "harness.py")
    assert spec is not None and spec.loader is not None
    harness = sys.modules[spec.name] = importlib.util.module_from_spec(spec)  # dataclasses look it up there
    spec.loader.exec_module(harness)
    config.pluginmanager.register(harness, "browser_harness")


def pytest_report_header(config: pytest.Config) -> str:
    return (
        f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')} "
        f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID')}"
    )


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository checkout under test (the folder holding package.xml)."""
    return REPO_ROOT
