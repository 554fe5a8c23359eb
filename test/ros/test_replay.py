"""replay over real DDS: every message arrives with its stamp, harness recording and its stop rule,
remaps, /clock, bare .mcap and sqlite3 bags, skipped types, signals and bad input.

Waits are generous and nothing asserts on timing, so the tests hold on a loaded 2-core machine.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import time
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from pathlib import Path
    from types import SimpleNamespace


def test_harness_records_every_message_of_a_node_with_its_stamp(kit, imu_bag, replay_exe, relay,
                                                               tmp_path: Path) -> None:
    bag, stamps = imu_bag
    relay()
    out = tmp_path / "recorded"
    result = kit.run([replay_exe, bag, "--topics", "/imu", "--record", "/relay/out", "--record-output", out,
                  "--rate", "2"])
    assert result.returncode == 0, result.stderr
    recorded = kit.read_bag(out)
    assert [kit.stamp_ns(m) for _, m in recorded["/relay/out"]] == stamps
    assert recorded["/relay/out"][10][1].vector.x == pytest.approx(0.1)
    meta = (out / "metadata.yaml").read_text()
    assert "seated_occupant.version" in meta and str(bag.resolve()) in meta
    assert not list(tmp_path.glob(".recorded*")), "the staging folder is removed"


def test_drain_timeout_names_the_topic_that_fell_short(kit, imu_bag, replay_exe, relay, tmp_path: Path) -> None:
    bag, _ = imu_bag
    relay("100")  # answers the first 100 samples only
    out = tmp_path / "recorded"
    result = kit.run([replay_exe, bag, "--topics", "/imu", "--record", "/relay/out", "--record-output", out,
                  "--rate", "4", "--drain-timeout", "2"])
    assert result.returncode == 1
    assert "/relay/out" in result.stderr.splitlines()[-1] and "drain-timeout" in result.stderr
    assert len(kit.read_bag(out)["/relay/out"]) == 100, "what was recorded is kept, as a complete bag"


def test_remap_clock_and_skipped_types_recorded_from_replay_itself(kit, imu_bag, replay_exe, tmp_path: Path) -> None:
    bag, stamps = imu_bag
    out = tmp_path / "self"
    result = kit.run([replay_exe, bag, "--remap", "/imu:=/imu_copy", "--clock", "50", "--rate", "2",
                  "--record", "/imu_copy", "/clock", "/note", "--record-output", out])
    assert result.returncode == 0, result.stderr
    assert "skipping /thing: its type not_installed_pkg/msg/Thing is not installed" in result.stderr
    recorded = kit.read_bag(out)
    assert [kit.stamp_ns(m) for _, m in recorded["/imu_copy"]] == stamps
    assert len(recorded["/note"]) == 5
    clock = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in recorded["/clock"]]
    assert clock == sorted(clock) and clock[0] >= stamps[0] and clock[-1] <= stamps[-1]
    assert len(clock) >= 40  # 50 Hz over 1 s of bag time; some may be lost before the match


@pytest.mark.parametrize("kind", ["bare_mcap", "sqlite3"])
def test_other_storage_forms(kit, kind: str, replay_exe, tmp_path: Path) -> None:
    if kind == "bare_mcap":
        folder = tmp_path / "folder"
        stamps = kit.write_imu_bag(folder, n=200)
        bag = tmp_path / "bare.mcap"
        shutil.copy(next(folder.glob("*.mcap")), bag)
    else:
        bag = tmp_path / "sqlite_bag"
        stamps = kit.write_imu_bag(bag, n=200, storage="sqlite3")
    out = tmp_path / "out"
    result = kit.run([replay_exe, bag, "--topics", "/imu", "--remap", "/imu:=/copy", "--record", "/copy",
                  "--record-output", out, "--rate", "2"])
    assert result.returncode == 0, result.stderr
    assert [kit.stamp_ns(m) for _, m in kit.read_bag(out)["/copy"]] == stamps


def test_start_offset_and_duration_select_a_window(kit, imu_bag, replay_exe, tmp_path: Path) -> None:
    bag, stamps = imu_bag  # 500 samples at 500 Hz
    out = tmp_path / "window"
    result = kit.run([replay_exe, bag, "--topics", "/imu", "--remap", "/imu:=/w", "--start-offset", "0.2",
                  "--duration", "0.5", "--record", "/w", "--record-output", out])
    assert result.returncode == 0, result.stderr
    assert [kit.stamp_ns(m) for _, m in kit.read_bag(out)["/w"]] == stamps[100:350]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_leaves_a_complete_bag_and_exits_0(kit, sig: signal.Signals, replay_exe, tmp_path: Path) -> None:
    bag = tmp_path / "long"
    kit.write_imu_bag(bag, n=3000, rate_hz=100.0, extra_topics=False)  # 30 s
    out = tmp_path / "partial"
    proc = subprocess.Popen([str(replay_exe), str(bag), "--remap", "/imu:=/sig", "--record", "/sig",
                             "--record-output", str(out)], stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    deadline = time.monotonic() + 90
    for line in proc.stderr:
        if "playing" in line or time.monotonic() > deadline:
            break
    time.sleep(2.0)
    proc.send_signal(sig)
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == 0
    assert f"interrupted by {sig.name}" in rest and "complete bag" in rest
    assert 0 < len(kit.read_bag(out)["/sig"]) < 3000


def test_bad_input_is_named(kit, imu_bag, replay_exe, tmp_path: Path) -> None:
    bag, _ = imu_bag
    missing = kit.run([replay_exe, tmp_path / "nope"])
    assert missing.returncode == 2 and "nope: no such bag" in missing.stderr
    topic = kit.run([replay_exe, bag, "--topics", "/absent"])
    assert topic.returncode == 2
    assert "'/absent'" in topic.stderr and "/imu (sensor_msgs/msg/Imu, 500 messages)" in topic.stderr
    existing = tmp_path / "existing"
    existing.mkdir()
    (existing / "keep.txt").write_text("mine")
    refused = kit.run([replay_exe, bag, "--record", "/x", "--record-output", existing, "--force"])
    assert refused.returncode == 2 and "not a rosbag2 bag" in refused.stderr
    assert (existing / "keep.txt").read_text() == "mine"
    broken = tmp_path / "broken"
    shutil.copytree(bag, broken)
    mcap = next(broken.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    damaged = kit.run([replay_exe, broken, "--topics", "/imu"])
    assert damaged.returncode == 2 and str(broken) in damaged.stderr


def test_offered_qos_from_the_bag_is_used(kit, replay_exe, tmp_path: Path) -> None:
    bag = tmp_path / "latched"
    kit.write_imu_bag(bag, n=50, extra_topics=False, qos="transient_local")
    out = tmp_path / "out"
    result = kit.run([replay_exe, bag, "--record", "/imu", "--record-output", out])
    assert result.returncode == 0, result.stderr
    assert "recording /imu (sensor_msgs/msg/Imu) with reliable/transient_local" in result.stderr
    assert "durability: transient_local" in (out / "metadata.yaml").read_text()


def test_salvage_plays_what_a_truncated_bag_holds(kit: SimpleNamespace, replay_exe: Path, tmp_path: Path) -> None:
    broken = tmp_path / "broken"
    stamps = kit.write_imu_bag(broken, n=8000, rate_hz=2000.0, extra_topics=False)  # rosbags: 1 MiB chunks
    mcap = next(broken.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])  # the first chunk stays whole
    out = tmp_path / "salvaged"
    result = kit.run([replay_exe, broken, "--topics", "/imu", "--remap", "/imu:=/s", "--salvage", "--rate", "4",
                      "--record", "/s", "--record-output", out])
    assert result.returncode == 0, result.stderr
    assert f"{mcap}: truncated or corrupt" in result.stderr and "played what could be read" in result.stderr
    got = [kit.stamp_ns(m) for _, m in kit.read_bag(out)["/s"]]
    assert 0 < len(got) < len(stamps) and got == stamps[: len(got)]
