"""replay's options as a user types them: every bad one is one line and exit 2, every option naming a topic
names one the bag holds, stored names that are not valid ROS 2 names are skipped, and /clock never holds
playback back (with a simulated clock: no timing assertion on the machine's speed)."""

from __future__ import annotations

import subprocess
import threading
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from seated_occupant.errors import BagError, ParameterError
from seated_occupant.io.bag_reader import BagInfo, TopicInfo
from seated_occupant.ros import replay
from seated_occupant.ros.replay import PlaybackStats, Player, ReplayOptions, plan_topics


def _cases(tmp_path: Path) -> list[tuple[list[Any], str]]:
    (tmp_path / "mine.txt").write_text("mine")
    (tmp_path / "nope.yaml").write_text("/nope: {depth: 5}\n")
    (tmp_path / "broken.yaml").write_text("/imu: {depth: [\n")
    out = tmp_path / "out"
    return [  # the first ones run through the executable: one case of each issue item
        (["--clock", "1e6"], "--clock 1e6 Hz: expected at most 1000 Hz"),
        (["--remap", "/imu:=bad topic"], "TO 'bad topic' is not a valid ROS 2 topic name (character 4 ' '"),
        (["--loop", "--record", "/x", "--record-output", out], "--loop and --record"),
        (["--start-offset", "1000"], "a start offset of 1000 s is past the end of the bag (0.998 s long)"),
        (["--exclude-topics", "/nope"], "no topic '/nope'; topics present: /imu (sensor_msgs/msg/Imu, 500 messages)"),
        (["--record", "/x", "--record-output", tmp_path / "mine.txt", "--force"], "is a file, not a bag"),
        (["--qos-profile-overrides-path", tmp_path / "broken.yaml"], "broken.yaml' line 2, column 1: not valid YAML"),
        (["--remap", "/imu:=1x"], "TO '1x' is not a valid ROS 2 topic name (character 1 '1'"),
        (["--remap", "/imu:=/a:=/b"], "TO '/a:=/b' is not a valid ROS 2 topic name (character 3 ':'"),
        (["--record", "bad topic", "--record-output", out], "'bad topic' is not a valid ROS 2 topic name"),
        (["--topics", "/nope"], "no topic '/nope'; topics present: /imu (sensor_msgs/msg/Imu, 500 messages)"),
        (["--remap", "/nope:=/x"], "no topic '/nope'; topics present: /imu"),
        (["--qos-profile-overrides-path", tmp_path / "nope.yaml"], "no topic '/nope'; topics present: /imu"),
        (["--topics", "/imu", "--remap", "/note:=/x"], "topic /note is remapped but not played (option --remap)"),
        (["--topics", "/note", "--start-offset", "0.5", "--duration", "0.05"],  # /note: one message every 0.2 s
         "no message of the played topics (/note) lies in the played window (0.5 s to 0.55 s of the bag) (options "
         "--start-offset, --duration)"),
    ]


_THROUGH_THE_EXECUTABLE = 7
_OPTION_NAMED = {"--exclude-topics": "--exclude-topics", "--remap /nope": "--remap",
                 "--qos-profile-overrides-path /": "--qos-profile-overrides-path", "--start-offset": "--start-offset"}


def _check(argv: list[Any], text: str, code: int, err: str) -> None:
    assert code == 2 and text in err and err.count("\n") == 1 and "Traceback" not in err, (argv, err)
    typed = " ".join(map(str, argv))
    for given, option in _OPTION_NAMED.items():
        if typed.startswith(given) and "YAML" not in text:
            assert err.rstrip().endswith(f"(option {option})"), err


def test_every_bad_option_is_one_line_and_exit_2(imu_bag: tuple[Path, list[int]], replay_exe: Path, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import replay as replay_cli

    bag, _ = imu_bag
    cases = _cases(tmp_path)
    # Started together: most of each run is the interpreter starting, which two cores overlap.
    procs = [subprocess.Popen([str(replay_exe), str(bag), *map(str, argv)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for argv, _ in cases[:_THROUGH_THE_EXECUTABLE]]
    for proc, (argv, text) in zip(procs, cases, strict=False):
        _, err = proc.communicate(timeout=120)
        _check(argv, text, proc.returncode, err)
    for argv, text in cases[_THROUGH_THE_EXECUTABLE:]:  # the same code in this process: refused before DDS
        try:
            code = replay_cli.main([str(bag), *map(str, argv)])
        except SystemExit as exited:
            code = int(exited.code or 0)
        _check(argv, text, code, capsys.readouterr().err)
    assert (tmp_path / "mine.txt").read_text() == "mine" and not (tmp_path / "out").exists()


def test_stored_names_that_are_not_ros_names_are_skipped_with_a_note(kit: SimpleNamespace, replay_exe: Path,
                                                                     tmp_path: Path) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String

    store = get_typestore(Stores.ROS2_JAZZY)
    bag = tmp_path / "odd_names"
    with Writer(bag, version=9) as writer:  # rosbags writes any name; rosbag2 recorders of other stacks may too
        for name in ("/good", "/bad topic", "/9lives"):
            connection = writer.add_connection(name, "std_msgs/msg/String", typestore=store)
            messages = [(2 * 10**9 + k * 10**6, f"{name} {k}") for k in range(5)]
            if name == "/good":  # a lead of 1 s: the recorder's subscriptions finish matching meanwhile
                messages.insert(0, (10**9, "lead"))
            for stamp, text in messages:
                writer.write(connection, stamp, store.serialize_cdr(String(text), "std_msgs/msg/String"))
    out = tmp_path / "out"
    result = kit.run([replay_exe, bag, "--remap", "/9lives:=/cat", "--record", "/good", "/cat", "--record-output", out])
    assert result.returncode == 0, result.stderr
    assert "skipping '/bad topic': not a valid ROS 2 topic name (it may hold only letters" in result.stderr
    assert "9lives" not in result.stderr and "published 11 message(s)" in result.stderr
    recorded = kit.read_bag(out)
    assert [m.data for _, m in recorded["/cat"]] == [f"/9lives {k}" for k in range(5)]
    assert [m.data for _, m in recorded["/good"]][-5:] == [f"/good {k}" for k in range(5)]


def _bag(*names: str) -> BagInfo:
    topics = tuple(TopicInfo(n, "std_msgs/msg/String", 3) for n in names)
    return BagInfo(Path("b"), "mcap", (), topics, 0, 10**9, 3 * len(names), {}, {})


def test_every_option_naming_a_topic_names_one_that_is_played() -> None:
    bag = _bag("/imu", "/note", "/bad topic")
    notes: list[str] = []
    plan = plan_topics(bag, ReplayOptions(remaps=(("bad topic", "ok"),), exclude_topics=("note",),
                                          qos_overrides=(("/ok", replay.QosSpec(depth=7)),)), notes.append)
    assert [(p.info.name, p.target, p.qos.depth) for p in plan] == [("/bad topic", "ok", 7), ("/imu", "/imu", 10)]
    assert notes == []
    plan = plan_topics(bag, ReplayOptions(), notes.append)
    assert [p.info.name for p in plan] == ["/imu", "/note"] and notes[0].startswith("skipping '/bad topic'")
    refused = [(ReplayOptions(exclude_topics=("/nope",)), BagError, "exclude_topics"),
               (ReplayOptions(remaps=(("/nope", "/x"),)), BagError, "remaps"),
               (ReplayOptions(qos_overrides=(("/nope", replay.QosSpec()),)), BagError, "qos_overrides"),
               (ReplayOptions(topics=("/imu",), exclude_topics=("/note",)), ParameterError, "exclude_topics"),
               (ReplayOptions(remaps=(("/imu", "/a"), ("imu", "/b"))), ParameterError, "remaps"),
               (ReplayOptions(remaps=(("/imu", "a b"),)), ParameterError, ""),
               (ReplayOptions(exclude_topics=("/imu",), qos_overrides=(("/imu", replay.QosSpec()),)), ParameterError,
                "qos_overrides")]
    for options, error, parameter in refused:
        with pytest.raises(error) as caught:
            plan_topics(bag, options, notes.append)
        assert caught.value.parameters[:1] == ((parameter,) if parameter else ()), (options, caught.value)


class _FakeClock:
    """perf_counter and Event.wait of a simulated machine on which every publish takes ``cost_s``."""

    def __init__(self) -> None:
        self.now = 100.0

    def perf_counter(self) -> float:
        return self.now


class _Stop(threading.Event):
    def __init__(self, clock: _FakeClock) -> None:
        super().__init__()
        self.clock = clock

    def wait(self, timeout: float | None = None) -> bool:
        self.clock.now += timeout or 0.0
        return False


class _Publisher:
    def __init__(self, clock: _FakeClock, cost_s: float, sent: list[Any]) -> None:
        self.clock, self.cost_s, self.sent = clock, cost_s, sent

    def publish(self, message: Any) -> None:
        self.sent.append(message if isinstance(message, bytes) else message.clock.sec * 10**9 + message.clock.nanosec)
        self.clock.now += self.cost_s


def test_clock_ticks_behind_the_wall_clock_are_skipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("rosgraph_msgs")
    from seated_occupant.io.bag_reader import open_bag
    from seated_occupant.io.bag_writer import BagWriter, TopicSpec

    with BagWriter(tmp_path / "bag") as writer:  # 1 s of Imu at 200 Hz
        writer.add_topic(TopicSpec("imu", "sensor_msgs/msg/Imu"))
        writer.write_columns("imu", [10**9 + k * 5 * 10**6 for k in range(200)], {"linear_acceleration.z": 9.8})
    clock = _FakeClock()
    monkeypatch.setattr(replay, "time", clock)
    messages: list[Any] = []
    ticks: list[Any] = []
    node = SimpleNamespace(create_publisher=lambda cls, topic, qos: _Publisher(
        clock, 2e-3 if topic == "/clock" else 1e-5, ticks if topic == "/clock" else messages))
    # A /clock publish that takes 2 ms at 1 kHz: without skipping, the clock would fall behind by 1 s
    # over the bag and drag every message after it.
    player = Player(node, open_bag(tmp_path / "bag"), ReplayOptions(clock_hz=1000.0), stop=_Stop(clock), note=print)
    stats = player.play(PlaybackStats())
    errors = stats.timing_errors_s
    assert stats.published == 200 and max(errors) <= 4.1e-3, "late by two /clock publishes at most, not growing"
    assert ticks == sorted(ticks) and stats.clock_skipped > 0 and stats.clock_published + stats.clock_skipped <= 1000
    assert ticks[0] >= 10**9 and ticks[-1] <= 10**9 + 199 * 5 * 10**6


def test_sweep_every_numeric_option_with_bad_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from seated_occupant.cli import replay as replay_cli

    bag = tmp_path / "bag"  # never opened: a value that got through would be "no such bag", not this option
    numeric = [a.option_strings[0] for a in replay_cli._parser()._actions
               if a.type is not None and a.option_strings and a.dest not in ("remap", "record", "record_output",
                                                                            "qos_profile_overrides_path")]
    assert {"--rate", "--start-offset", "--duration", "--clock", "--wait-timeout", "--drain-timeout"} <= set(numeric)
    for option in numeric:
        for value in ("nan", "inf", "-1", "1e400", "text", ""):
            with pytest.raises(SystemExit) as exited:
                replay_cli.main([str(bag), option, value])
            err = capsys.readouterr().err
            assert exited.value.code == 2 and err.count("\n") == 1 and option in err, (option, value, err)
