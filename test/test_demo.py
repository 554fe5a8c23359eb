"""scripts/demo.sh, the README's first command, end to end: it sets up (the venv of this run), makes a
road bag, runs the node, replays into it recording its outputs, prints a comfort summary, writes the plots,
and finds the live outputs equal to offline processing of the same bag."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent


@pytest.mark.skipif(not (BIN / "occupant_node").exists(), reason="occupant_node is not installed in this venv")
def test_demo_runs_end_to_end(tmp_path: Path) -> None:
    env = {**os.environ, "VENV": str(BIN.parent), "OUT": str(tmp_path / "demo"), "DURATION": "20"}
    done = subprocess.run(["bash", str(REPO / "scripts" / "demo.sh")], capture_output=True, text=True, env=env,
                          timeout=900)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "total value a_v (floor values" in done.stdout
    comparisons = [line for line in done.stdout.splitlines() if line.startswith("  /") and " offline " in line]
    assert len(comparisons) == 15 and all("same stamps" in line for line in comparisons), comparisons
    report = tmp_path / "demo" / "report" / "road_bag"
    for png in ("time_history.png", "running_rms.png", "sth.png", "weighted_spectra.png"):
        assert (report / png).stat().st_size > 10_000
    assert (tmp_path / "demo" / "recorded" / "metadata.yaml").is_file()
