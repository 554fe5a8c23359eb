"""Test support for the fleet machinery: small rosbag2 MCAP recordings and a STAND-IN processor.

The stand-in is NOT the process pipeline. It exists only so that the fleet machinery (discovery, keys,
part files, consolidation, Dask faults, resume) can be tested before `process` has landed: it reads the
IMU topic of a recording, measures the floor with the package's ISO 2631-1 code, drives the occupant model
for head and trunk, and returns a report dictionary of the shape fleet's adapter documents. Recordings whose
name contains "crash" kill the worker process processing them (Dask's KilledWorker path); the
environment variable FLEET_STANDIN_DELAY_S slows each recording down (to stop a run midway).

Workers import this module by name (``fleet_standin:process``), so its folder is put on sys.path and
PYTHONPATH by the test conftest.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np

IMU_TOPIC = "/imu/data"
GRAVITY = 9.80665
ROAD_CLASS_RMS = {"A": 0.1, "B": 0.2, "C": 0.4, "D": 0.8, "E": 1.6}  # m/s^2 vertical, rough per class
PROCESSOR = "fleet_standin:process"
DELAY_ENV = "FLEET_STANDIN_DELAY_S"  # seconds each recording takes longer (tests that stop a run midway)


def write_bag(folder: Path, *, duration_s: float, rate_hz: float = 200.0, road_class: str | None = "B",
              speed_mps: float | None = 15.0, seed: int = 0, topic: str = IMU_TOPIC) -> Path:
    """A rosbag2 bag folder (MCAP) of sensor_msgs/Imu: band-limited random vertical motion plus gravity."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    from scipy.signal import butter, sosfilt

    store = get_typestore(Stores.ROS2_JAZZY)
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    scale = ROAD_CLASS_RMS.get(road_class or "B", 0.2) * (1.0 + (speed_mps or 15.0) / 30.0)
    sos = butter(4, [0.5, 20.0], btype="bandpass", fs=rate_hz, output="sos")
    motion = sosfilt(sos, rng.standard_normal((3, n)), axis=1)
    motion *= scale / motion.std(axis=1, keepdims=True) * np.array([[0.3], [0.3], [1.0]])
    writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if road_class is not None:
        writer.set_custom_data("road_class", road_class)
    if speed_mps is not None:
        writer.set_custom_data("speed_mps", f"{speed_mps:g}")
    template, offsets = _imu_template()
    stamps_ns = 1_700_000_000_000_000_000 + np.round(np.arange(n) * 1e9 / rate_hz).astype(np.int64)
    with writer:
        connection = writer.add_connection(topic, "sensor_msgs/msg/Imu", typestore=store)
        for i in range(n):
            data = bytearray(template)
            sec, nanosec = divmod(int(stamps_ns[i]), 10**9)
            data[offsets["sec"]:offsets["sec"] + 8] = np.array([sec, nanosec], dtype="<i4").tobytes()
            accel = np.array([motion[0, i], motion[1, i], motion[2, i] + GRAVITY], dtype="<f8").tobytes()
            data[offsets["accel"]:offsets["accel"] + 24] = accel
            writer.write(connection, int(stamps_ns[i]), bytes(data))
    return folder


def _imu_template() -> tuple[bytes, dict[str, int]]:
    """One serialized Imu message and the byte offsets of its stamp and linear acceleration (CDR is fixed here)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    t = store.types
    covariance = np.zeros(9)
    message = t["sensor_msgs/msg/Imu"](
        header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=123456789, nanosec=987654321),
                                        frame_id="imu"),
        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=covariance,
        angular_velocity=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0), angular_velocity_covariance=covariance,
        linear_acceleration=t["geometry_msgs/msg/Vector3"](x=1.25e-7, y=2.5e-7, z=3.75e-7),
        linear_acceleration_covariance=covariance)
    data = bytes(store.serialize_cdr(message, "sensor_msgs/msg/Imu"))
    offsets = {"sec": data.index(np.array([123456789], dtype="<i4").tobytes()),
               "accel": data.index(np.array([1.25e-7], dtype="<f8").tobytes())}
    return data, offsets


def _read(path: Path) -> tuple[np.ndarray, np.ndarray, dict[str, str]]:
    """Stamps (s) and (n, 3) specific force of the IMU topic, and the bag's custom data."""
    import yaml
    from mcap.reader import make_reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    custom: dict[str, str] = {}
    if path.is_dir():
        metadata = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        custom = metadata.get("custom_data") or {}
        files = sorted(path.glob("*.mcap"))
    else:
        files = [path]
    stamps, values, topics = [], [], set()
    for file in files:
        with open(file, "rb") as stream:
            reader = make_reader(stream)
            for _, channel, message in reader.iter_messages():
                topics.add(channel.topic)
                if channel.topic != IMU_TOPIC:
                    continue
                imu = store.deserialize_cdr(message.data, "sensor_msgs/msg/Imu")
                a = imu.linear_acceleration
                stamps.append(imu.header.stamp.sec + imu.header.stamp.nanosec * 1e-9)
                values.append((a.x, a.y, a.z))
    if not stamps:
        raise ValueError(f"{path}: no messages on {IMU_TOPIC}; topics present: {', '.join(sorted(topics)) or 'none'}")
    return np.asarray(stamps), np.asarray(values), custom


def _location(result: Any) -> dict[str, Any]:
    """The comfort --json fields fleet reads, from a RecordAssessment."""
    entry: dict[str, Any] = {"axes": {a.value: {"metrics": {
        "rms": {"value": m.rms}, "vdv": {"value": m.vdv}, "mtvv": {"value": m.mtvv},
        "crest_factor": {"value": m.crest_factor}}} for a, m in result.axes.items()}}
    if result.total_value_caveat is None:
        entry["total_value"] = {"value": result.weighted_rss}
    else:
        entry["weighted_rss"] = {"value": result.weighted_rss}
    if result.motion_sickness is not None:
        entry["motion_sickness"] = {"msdv": {"value": result.motion_sickness.msdv}}
    if result.comfort is not None:
        entry["comfort"] = {"reactions": [r.label for r in result.comfort.reactions]}
    if result.health is not None:
        h = result.health
        entry["health"] = {"a8": {"value": h.a8}, "a8_eu_2002_44": h.a8_zone.value,
                           "daily_vdv": {"value": h.daily_vdv}, "vdv_eu_2002_44": h.vdv_zone.value}
    return entry


def process(path: str, *, options: dict[str, Any], occupant_file: str, report_dir: str | None) -> dict[str, Any]:
    """STAND-IN processor (see the module docstring): a report dictionary for one recording."""
    from seated_occupant.comfort.assessment import Axis, MeasurementLocation, assess_record
    from seated_occupant.comfort.transmissibility import TransmissibilitySettings, estimate_transmissibility
    from seated_occupant.occupant.model import load_model
    from seated_occupant.occupant.stepper import simulate_base_acceleration

    if "crash" in Path(path).name:
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(float(os.environ.get(DELAY_ENV, "0")))
    stamps, force, custom = _read(Path(path))
    rate = (stamps.size - 1) / (stamps[-1] - stamps[0])
    floor = {Axis.X: force[:, 0], Axis.Y: force[:, 1], Axis.Z: force[:, 2] - GRAVITY}
    response = simulate_base_acceleration(load_model(occupant_file), stamps - stamps[0], floor[Axis.Z])
    head = {Axis.X: response["head_fore_aft_accel"], Axis.Z: response["head_vertical_accel"]}
    trunk = {Axis.X: response["trunk_fore_aft_accel"], Axis.Z: response["trunk_vertical_accel"]}
    sth = estimate_transmissibility(floor[Axis.Z], head[Axis.Z], rate,
                                    settings=TransmissibilitySettings(resolution_hz=0.5, min_averages=4))
    peak = sth.peak()
    report = {
        "duration_s": float(stamps[-1] - stamps[0]), "sample_rate_hz": float(rate),
        "samples": {"processed": int(stamps.size), "dropped": 0, "invalid": 0},
        "locations": {
            "floor": _location(assess_record(floor, rate, location=MeasurementLocation.SEAT_FLOOR)),
            "trunk": _location(assess_record(trunk, rate, location=MeasurementLocation.OCCUPANT_TRUNK)),
            "head": _location(assess_record(head, rate, location=MeasurementLocation.OCCUPANT_HEAD)),
        },
        "sth_peak": {"frequency_hz": peak.frequency_hz if peak else None, "gain": peak.gain if peak else None},
        "recording_metadata": {"road_class": custom.get("road_class"),
                               "speed_mps": float(custom["speed_mps"]) if "speed_mps" in custom else None},
    }
    if report_dir is not None:
        Path(report_dir).mkdir(parents=True, exist_ok=True)
        (Path(report_dir) / "standin_report.txt").write_text(f"{path}\n")
    return report
