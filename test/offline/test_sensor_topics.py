"""The offline readers of the extra sensors (offline.sensor_topics, through process_bag): which topics are which
sensor, refusals naming the option, and the merged blocks of a bag processed offline equal to those of the same
messages pushed one at a time in log-time order, as the node gets them."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from seated_occupant.cli import make_bag
from seated_occupant.errors import BagError, ParameterError
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.live import sensor_merge
from seated_occupant.live.measured_block import MeasuredBlock, Sensor
from seated_occupant.live.measured_stages import MeasuredContext, MeasuredStageSpec
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import LivePipeline
from seated_occupant.offline.bag_process import ProcessOptions, process_bag
from seated_occupant.offline.sensor_topics import LogOrder, choose_sensors, sensor_mapping

if TYPE_CHECKING:
    from pathlib import Path

    from seated_occupant.live.snapshots import Snapshot


class Recorder:
    """A measured stage that records the blocks it gets."""

    built: list[Recorder] = []

    def __init__(self, context: MeasuredContext) -> None:
        self.blocks: list[MeasuredBlock] = []
        Recorder.built.append(self)

    def push_block(self, block: MeasuredBlock) -> None:
        self.blocks.append(block)

    def snapshot(self, stamp_ns: int, settings: LiveSettings) -> Snapshot | None:
        return None


@pytest.fixture(autouse=True)
def recorder(monkeypatch: pytest.MonkeyPatch) -> None:
    Recorder.built = []
    monkeypatch.setattr(sensor_merge, "MEASURED_STAGES",
                        (MeasuredStageSpec("recorder", frozenset(), frozenset(), (), Recorder),))


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sensors") / "three"
    assert make_bag.main([str(out), "--signal", "random", "--rms", "0.5", "--duration", "4", "--sensors",
                          "seat,feet,head", "--sensor-rate", "feet=500", "--seed", "2", "--quiet"]) == 0
    return out


def _comparable(blocks: list[MeasuredBlock]) -> list[tuple]:
    return [(b.start_ns, {s: (v.first_ns, v.rate_hz, v.accel.tobytes(), None if v.angular_accel is None
                              else v.angular_accel.tobytes(), v.restarted) for s, v in b.sensors.items()},
             None if b.predicted_head is None else b.predicted_head.accel.tobytes()) for b in blocks]


def test_offline_blocks_equal_the_messages_pushed_one_at_a_time_in_log_order(bag: Path) -> None:
    result = process_bag(bag, None, ProcessOptions(), provenance={})
    assert sorted(result.sensors) == ["feet", "head", "seat"] and result.sensors_not_used == ()
    offline = _comparable(Recorder.built[-1].blocks)
    assert len(offline) >= 35
    assert {s for b in offline for s in b[1]} == {Sensor.FLOOR, Sensor.SEAT, Sensor.FEET, Sensor.HEAD}
    # The node's way: every message by itself, in log-time order (the floor first on equal log times).
    topics = {Sensor.FLOOR: "/imu", Sensor.SEAT: "/seat_imu", Sensor.FEET: "/feet_imu", Sensor.HEAD: "/head_imu"}
    messages = []
    for sensor, chunk in LogOrder(bag, topics, window_ns=10**18, salvage=False, payloads=False, chunk_size=10**6):
        messages += [(int(t), list(Sensor).index(sensor), k, sensor, chunk) for k, t in enumerate(chunk.log_times_ns)]
    pipeline = LivePipeline(result.settings, keep_records=True)
    for _, _, k, sensor, chunk in sorted(messages, key=lambda m: m[:3]):
        if sensor is Sensor.FLOOR:
            pipeline.push(int(chunk.stamps_ns[k]), *chunk.values[k], receive_ns=int(chunk.log_times_ns[k]))
        else:
            assert chunk.angular is not None
            pipeline.push_sensor(sensor, int(chunk.stamps_ns[k]), *chunk.values[k], angular_velocity=chunk.angular[k])
    assert _comparable(Recorder.built[-1].blocks) == offline
    seat = pipeline.status.sensors[Sensor.SEAT]
    assert result.sensors["seat"]["input"] == seat.counts() and seat.used == 4000


def test_sensor_options_are_refused_naming_the_option() -> None:
    assert sensor_mapping([("seat", "/s"), ("floor", "/f")], None) == ("/f", {Sensor.SEAT: "/s"})
    for items, topic, match in (([("seat", "/a"), ("seat", "/b")], None, "--sensor seat=/b: sensor seat given twice"),
                                ([("floor", "/a")], "/b", "--sensor floor=/a: --topic /b names another floor topic"),
                                ([("seat", "/a"), ("head", "a")], None, "topic /a given for two sensors"),
                                ([("knee", "/a")], None, "unknown sensor 'knee'")):
        with pytest.raises(ParameterError, match=match):
            sensor_mapping(items, topic)


def test_which_topics_are_read_as_which_sensor(bag: Path) -> None:
    info = open_bag(bag)
    assert list(choose_sensors(info, "/imu", {}, LiveSettings())) == [Sensor.SEAT, Sensor.FEET, Sensor.HEAD]
    # On the seat surface the main sensor is the seat: /seat_imu is not read as a second one.
    on_seat = LiveSettings(sensor_location="seat_surface")
    assert list(choose_sensors(info, "/imu", {}, on_seat)) == [Sensor.FEET, Sensor.HEAD]
    with pytest.raises(ParameterError, match="seat_input_type.*sensor_location"):
        process_bag(bag, None, ProcessOptions(settings=on_seat, sensors=(("seat", "/seat_imu"),)), provenance={})
    assert list(choose_sensors(info, "/head_imu", {}, LiveSettings())) == []  # another floor: none unless named
    with pytest.raises(BagError, match="backrest_input_type configures the backrest sensor.*--sensor backrest="):
        choose_sensors(info, "/imu", {}, LiveSettings(backrest_input_type="imu"))
    with pytest.raises(BagError, match="/nothing"):
        choose_sensors(info, "/imu", {Sensor.SEAT: "/nothing"}, LiveSettings())
    with pytest.raises(BagError, match="--sensor head=ground_truth/floor_velocity: .* not read as acceleration"):
        choose_sensors(info, "/imu", {Sensor.HEAD: "ground_truth/floor_velocity"}, LiveSettings())
