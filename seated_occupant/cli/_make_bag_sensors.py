"""make_bag's ``--sensors`` and ``--sensor-rate``: the seat, backrest, feet and head sensors beside the floor IMU.

The sensors come from :func:`seated_occupant.synthetic.sensors.synthetic_sensors` (the documented cushion,
backrest and feet transfers; the head from the shipped occupant model driven by the floor, simulated from
its static equilibrium as the node predicts it). Their truth, what a test or a user needs to compute the
expected values (topic, transfer, rate, noise), goes into the bag's custom data as JSON
(:func:`sensor_truth`).
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    import argparse
    from collections.abc import Mapping, Sequence

SENSOR_NAMES = ("seat", "backrest", "feet", "head")
"""The names ``--sensors`` takes, in the order the bag lists them (SyntheticSensor's)."""
MIN_RATE_HZ, MAX_RATE_HZ = 100.0, 2000.0
"""make_bag's IMU rate range: the floor's ``--rate`` and each sensor's ``--sensor-rate``."""
_SIMULATION_CHUNK = 100_000  # floor samples per call of the occupant model for the head


def parse_sensors(text: str | None) -> tuple[str, ...]:
    """The ``--sensors`` names (comma-separated, any subset, each once), in :data:`SENSOR_NAMES` order."""
    if text is None:
        return ()
    names = [p.strip().lower() for p in text.split(",")]
    for name in names:
        if name not in SENSOR_NAMES:
            raise ParameterError(f"--sensors {text!r}: unknown sensor {name!r}; known: {', '.join(SENSOR_NAMES)}")
    if len(set(names)) != len(names):
        raise ParameterError(f"--sensors {text!r}: a sensor named twice; give each once")
    return tuple(n for n in SENSOR_NAMES if n in names)


def parse_rates(items: Sequence[str], sensors: Sequence[str]) -> dict[str, float]:
    """The ``--sensor-rate NAME=HZ`` values, each for a sensor of ``--sensors``, within the rate range."""
    rates: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip().lower()
        try:
            rate = float(value) if sep else math.nan
        except ValueError:
            rate = math.nan
        if name not in SENSOR_NAMES or not math.isfinite(rate):
            raise ParameterError(f"--sensor-rate {item!r}: expected NAME=HZ, NAME one of {', '.join(SENSOR_NAMES)}")
        if name not in sensors:
            raise ParameterError(f"--sensor-rate {item!r}: sensor {name} is not in --sensors")
        if not MIN_RATE_HZ <= rate <= MAX_RATE_HZ:
            raise ParameterError(f"--sensor-rate {item}: {rate:g} Hz, expected {MIN_RATE_HZ:g} to "
                                 f"{MAX_RATE_HZ:g} Hz")
        if name in rates:
            raise ParameterError(f"--sensor-rate {item!r}: sensor {name} given twice")
        rates[name] = rate
    return rates


# Any: types from lazily imported modules (keeps --help light)
def sensor_specs(sensors: Sequence[str], rates: Mapping[str, float]) -> dict[Any, Any]:
    """SyntheticSensor -> SensorSpec: the documented defaults (DEFAULT_SENSORS) with the rates given."""
    import dataclasses

    from seated_occupant.synthetic.sensors import DEFAULT_SENSORS, SyntheticSensor

    specs = {}
    for name in sensors:
        sensor = SyntheticSensor[name.upper()]
        spec = DEFAULT_SENSORS[sensor]
        specs[sensor] = dataclasses.replace(spec, rate_hz=rates[name]) if name in rates else spec
    return specs


def check_whole_samples(args: argparse.Namespace, n: int, specs: Mapping[Any, Any]) -> None:
    """Refuse a record that is not a whole number of samples of every sensor (the resampling needs it), or
    whose sensors with the floor hold more samples than make_bag holds in memory (signals.MAX_SAMPLES)."""
    from seated_occupant.synthetic.signals import MAX_SAMPLES

    duration = n / args.rate
    total = n + sum(duration * spec.rate_hz for spec in specs.values())
    if total > MAX_SAMPLES:
        raise ParameterError(f"--sensors {','.join(s.name.lower() for s in specs)}: {total:.4g} samples with the "
                             f"floor's {n}, more than the {MAX_SAMPLES} make_bag holds in memory (shorten --duration)")
    for sensor, spec in specs.items():
        count = duration * spec.rate_hz
        if abs(count - round(count)) > 1e-6 * max(1.0, count):
            raise ParameterError(f"--sensors {sensor.name.lower()} at {spec.rate_hz:g} Hz: the {duration:g} s record "
                                 f"is {count:.6g} of its samples, expected a whole number (change --sensor-rate, "
                                 "or the record's length: --duration, --segment or --dwell)")


def periodic_floor(args: argparse.Namespace) -> bool:
    """Whether the floor record is one period of a periodic signal (band random; whole cycles of a sine)."""
    if args.signal == "random":
        return True
    if args.signal == "sine":
        cycles = float(args.frequency) * float(args.duration)
        return abs(cycles - round(cycles)) < 1e-9 * max(1.0, cycles)
    return False


def build_sensors(args: argparse.Namespace, floor: Any, specs: Mapping[Any, Any], rng: Any
                  ) -> tuple[dict[Any, Any], dict[str, str]]:
    """The sensors' records for the floor signal and the custom-data entries that describe their truth."""
    import numpy as np

    from seated_occupant.synthetic.sensors import SyntheticSensor, synthetic_sensors

    periodic = periodic_floor(args)
    others = {s: spec for s, spec in specs.items() if s is not SyntheticSensor.HEAD}
    records = synthetic_sensors(floor, rng=rng, sensors=others, periodic=periodic) if others else {}
    occupant = None
    if SyntheticSensor.HEAD in specs:
        from seated_occupant.io.digest import file_sha256
        from seated_occupant.io.occupant_file import load_model, load_occupant
        from seated_occupant.occupant.shipped import shipped_occupant_file
        from seated_occupant.occupant.stepper import OccupantStepper

        path = shipped_occupant_file()
        stepper = OccupantStepper(load_model(path))  # as simulate_base_acceleration, in chunks: flat memory
        n = floor.acceleration.shape[0]
        head = np.zeros((n, 3))
        for a in range(0, n, _SIMULATION_CHUNK):
            b = min(n, a + _SIMULATION_CHUNK)
            response = stepper.push_many(np.arange(a, b) / floor.rate_hz, floor.acceleration[a:b])
            head[a:b, 0], head[a:b, 2] = response["head_fore_aft_accel"], response["head_vertical_accel"]
        # The simulation starts at rest, so the head record is not periodic even where the floor is.
        records.update(synthetic_sensors(floor, rng=rng, sensors={SyntheticSensor.HEAD: specs[SyntheticSensor.HEAD]},
                                         head_acceleration=head, periodic=False))
        occupant = {"name": load_occupant(path).name, "sha256": file_sha256(path)}
    ordered = {s: records[s] for s in SyntheticSensor if s in records}
    return ordered, {"sensors": json.dumps(sensor_truth(specs, occupant, periodic), sort_keys=True)}


def sensor_truth(specs: Mapping[Any, Any], occupant: Mapping[str, str] | None, periodic: bool) -> dict[str, Any]:
    """Per sensor: topic, rate, noise and the transfer from the floor (JSON-ready)."""
    from seated_occupant.synthetic.sensors import (
        BACKREST_FORE_AFT_GAIN,
        BACKREST_VERTICAL,
        CUSHION,
        SyntheticSensor,
    )

    def sdof(transfer: Any) -> dict[str, Any]:
        return {"kind": "sdof_base_excitation", "natural_frequency_hz": transfer.natural_frequency_hz,
                "damping_ratio": transfer.damping_ratio}

    transfers: dict[Any, dict[str, Any]] = {
        SyntheticSensor.SEAT: {"z": sdof(CUSHION), "x": "zero", "y": "zero"},
        SyntheticSensor.BACKREST: {"z": sdof(BACKREST_VERTICAL), "x": {"gain_of_z": BACKREST_FORE_AFT_GAIN},
                                   "y": "zero"},
        SyntheticSensor.FEET: {"z": "identity", "x": "zero", "y": "zero"},
        SyntheticSensor.HEAD: {"z": "occupant model head_vertical_accel", "x": "occupant model head_fore_aft_accel",
                               "y": "zero", "occupant": dict(occupant or {}),
                               "simulation": "nonlinear model from its static equilibrium at the floor rate"},
    }
    out: dict[str, Any] = {}
    for sensor, spec in specs.items():
        out[sensor.name.lower()] = {
            "topic": "/" + sensor.value, "rate_hz": spec.rate_hz, "noise_density_mps2_per_sqrt_hz": spec.noise_density,
            "noise_std_mps2": spec.noise_std(spec.noise_density),
            "gyro_noise_density_radps_per_sqrt_hz": spec.gyro_noise_density, "time_offset_s": spec.time_offset_s,
            "transfer_from_floor_acceleration": transfers[sensor],
            "periodic_floor": periodic if sensor is not SyntheticSensor.HEAD else False}
    return out


def check_topic(topic: str, specs: Mapping[Any, Any]) -> None:
    """Refuse a floor ``--topic`` that is one of the sensors' topics."""
    if topic.strip("/") in {sensor.value for sensor in specs}:
        raise ParameterError(f"--topic {topic}: the {topic.strip('/').removesuffix('_imu')} sensor of --sensors has "
                             "that topic; choose another name")
