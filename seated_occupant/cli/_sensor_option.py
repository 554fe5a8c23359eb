"""``--sensor NAME=TOPIC`` of ``process`` and ``comfort BAG``: one spelling, parsed without numerics (--help)."""

from __future__ import annotations

import argparse

from seated_occupant.cli._make_bag_sensors import SENSOR_NAMES as EXTRA_SENSOR_NAMES
from seated_occupant.errors import ParameterError
from seated_occupant.names import plain_topic

__all__ = ["SENSOR_NAMES", "add_sensor_option", "sensor_option"]

#: The sensors' names, spelled out (so --help loads no numerics): ``live.measured_block.Sensor``'s, in order.
SENSOR_NAMES = ("floor", *EXTRA_SENSOR_NAMES)


def sensor_option(text: str) -> tuple[str, str]:
    """argparse type of ``--sensor NAME=TOPIC``: the name and the topic as typed (ArgumentTypeError, shown after
    the option's name, for anything else)."""
    name, sep, topic = text.partition("=")
    known = ", ".join(SENSOR_NAMES)
    if not sep or not topic:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=TOPIC with NAME one of {known}")
    if name not in SENSOR_NAMES:
        raise argparse.ArgumentTypeError(f"{text!r}: unknown sensor {name!r}; known: {known}")
    try:
        plain_topic("", topic)
    except ParameterError as error:
        raise argparse.ArgumentTypeError(f"{text!r}: {error}") from None
    return name, topic


def add_sensor_option(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--sensor NAME=TOPIC``, repeatable."""
    parser.add_argument("--sensor", action="append", default=[], type=sensor_option, metavar="NAME=TOPIC",
                        help="the topic of a sensor (repeatable; NAME one of " + ", ".join(SENSOR_NAMES) + "); the "
                        "standard topics /imu, /seat_imu, /backrest_imu, /feet_imu, /head_imu need none")
