"""Bags written here, read by Foxglove's own npm readers (@mcap/core, @foxglove/rosmsg2-serialization) in node.

The npm packages are pinned in test/io/foxglove/package-lock.json and installed by ``npm ci`` on first
use (a session fixture); the tests skip, saying why, where node or npm is missing or the install fails.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from seated_occupant.cli import make_bag

FOXGLOVE = Path(__file__).resolve().parent / "foxglove"


@pytest.fixture(scope="session")
def foxglove_reader() -> Path:
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the Foxglove reader test (node 18 or newer)")
    stamp = FOXGLOVE / "node_modules" / ".package-lock.json"
    lock = FOXGLOVE / "package-lock.json"
    if not stamp.is_file() or stamp.stat().st_mtime < lock.stat().st_mtime:
        done = subprocess.run([npm, "ci", "--no-audit", "--no-fund"], cwd=FOXGLOVE, capture_output=True, text=True,
                              timeout=300)
        if done.returncode != 0:
            pytest.skip(f"npm ci in {FOXGLOVE} failed (no registry access?): {done.stderr.strip()[-300:]}")
    return FOXGLOVE / "read_bag.mjs"


def _read(script: Path, mcap: Path) -> dict:
    done = subprocess.run(["node", str(script), str(mcap)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_foxglove_reads_and_decodes_every_message(tmp_path: Path, foxglove_reader: Path, compression: str) -> None:
    out = tmp_path / "bag"
    assert make_bag.main([str(out), "--signal", "random", "--duration", "4", "--rate", "250", "--noise", "0.05",
                          "--compression", compression, "--quiet"]) == 0
    summary = _read(foxglove_reader, out / "bag_0.mcap")
    assert summary["profile"] == "ros2" and summary["ordered"] is True
    assert summary["streamed"] == int(summary["messageCount"]) == 4 * 1000
    topics = summary["topics"]
    assert {t: v["count"] for t, v in topics.items()} == {
        "/imu": 1000, "/ground_truth/floor_displacement": 1000, "/ground_truth/floor_velocity": 1000,
        "/ground_truth/floor_acceleration": 1000}
    imu = topics["/imu"]
    assert imu["type"] == "sensor_msgs/msg/Imu" and imu["encoding"] == "cdr"
    assert imu["metadata"]["topic_type_hash"].startswith("RIHS01_")
    assert "best_effort" in imu["metadata"]["offered_qos_profiles"]
    first = imu["first"]
    assert first["header"]["frame_id"] == "imu_link"
    assert first["header"]["stamp"] == {"sec": 1767225600, "nanosec": 0}
    cov = first["linear_acceleration_covariance"]
    np.testing.assert_allclose([cov[0], cov[4], cov[8]], 0.05**2)
    assert first["orientation_covariance"][0] == -1
    assert topics["/imu"]["last"]["header"]["stamp"] == {"sec": 1767225603, "nanosec": 996000000}
    assert set(summary["metadata"]) == {"rosbag2", "seated_occupant"}
    assert summary["metadata"]["seated_occupant"]["signal"] == "random"
