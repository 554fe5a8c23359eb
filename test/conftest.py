"""Suite-wide pytest set-up: DDS isolation for every test and a few shared fixtures."""

from __future__ import annotations

import importlib.util
import os
import shlex
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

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


class ReadOnly:
    """Runs commands with some folders read-only, as a system-wide install looks to its users.

    As root (whom permission bits do not stop) each command runs in a private mount namespace where the
    folders are read-only bind mounts (``unshare --mount``); as another user the folders lose their write
    bits for the duration of the ``with`` block.
    """

    def __init__(self, folders: list[Path]) -> None:
        self.folders = [f.resolve() for f in folders]
        self._modes: dict[Path, int] = {}

    def __enter__(self) -> ReadOnly:
        if os.geteuid() != 0:
            for folder in self.folders:
                for path in [folder, *folder.rglob("*")]:
                    if not path.is_symlink():
                        self._modes[path] = path.stat().st_mode
                        path.chmod(self._modes[path] & ~0o222)
        return self

    def __exit__(self, *exc: object) -> None:
        for path, mode in self._modes.items():
            path.chmod(mode)

    def command(self, argv: list[str]) -> list[str]:
        """``argv`` run where the folders are read-only."""
        if os.geteuid() != 0:
            return argv
        mounts = " && ".join(f"mount --bind {shlex.quote(str(f))} {shlex.quote(str(f))} && "
                             f"mount -o remount,bind,ro {shlex.quote(str(f))}" for f in self.folders)
        return ["unshare", "--mount", "--propagation", "private", "sh", "-c", f'{mounts} && exec "$@"', "sh", *argv]


@pytest.fixture(scope="session")
def read_only(tmp_path_factory: pytest.TempPathFactory) -> type[ReadOnly]:
    """:class:`ReadOnly`; skips where a root run cannot make a read-only bind mount (no ``unshare``)."""
    if os.geteuid() == 0:
        probe = tmp_path_factory.mktemp("read_only_probe")
        argv = ReadOnly([probe]).command(["sh", "-c", f"! touch {shlex.quote(str(probe / 'written'))} 2>/dev/null"])
        try:
            done = subprocess.run(argv, capture_output=True, text=True, timeout=60, check=False)
        except OSError as error:
            pytest.skip(f"cannot make a read-only folder as root: {error}")
        if done.returncode != 0:
            pytest.skip(f"cannot make a read-only folder as root (unshare --mount, mount --bind): {done.stderr}")
    return ReadOnly


def _write_process_report(path: Path, *, sensor: str, rms: dict[str, float], vdv: dict[str, float],
                          measured_s: float, spinal_dose: float | None = None, recording: str = "/data/drive") -> Path:
    """A whole report.json made by ``ProcessReport`` (as ``process`` writes one) whose sensor location holds the
    given a_w and VDV per axis (``{"z": 0.5}``), measured time and, where given, ISO 2631-5 dose D_z."""
    from seated_occupant.live.status import STATUS_COUNTS
    from seated_occupant.offline.accounting import Accounting
    from seated_occupant.offline.location_report import LocationReport
    from seated_occupant.offline.report import ProcessReport

    rate_hz = 1000.0
    samples = int(measured_s * rate_hz)
    entry: dict[str, Any] = {"measured_s": measured_s, "location": f"seat {sensor}", "axes": {
        a: {"weighting": "Wk" if a == "z" else "Wd", "metrics": {"rms": {"value": rms[a], "unit": "m/s^2"},
                                                              "vdv": {"value": vdv[a], "unit": "m/s^1.75"}}}
        for a in rms}}
    if spinal_dose is not None:
        entry["spinal_dose"] = {"D_z": {"value": spinal_dose, "unit": "m/s^2"}}
    counts = {**dict.fromkeys(STATUS_COUNTS, 0), "received": samples, "used": samples}
    report = ProcessReport(
        file=recording, topic="/imu", msgtype="sensor_msgs/msg/Imu", output_bag=None, samples=samples,
        duration_s=measured_s, grid_rate_hz=rate_hz, claims=None, processing_s=None, input=counts,
        accounting=Accounting.of(counts), damage=(), sensor=sensor,
        locations={sensor: LocationReport.of(sensor, entry)},
        live_sth_peak=None, messages_written={}, provenance=None)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(report.to_json(), encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def write_process_report() -> Callable[..., Path]:
    """``write_process_report(path, sensor=, rms=, vdv=, measured_s=, spinal_dose=None, recording=)``: a whole
    report.json made by ``ProcessReport`` at ``path``, with the given values at the sensor location."""
    return _write_process_report
