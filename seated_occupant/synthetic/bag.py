"""Synthetic IMU bags: a floor signal as an IMU would read it, with its ground truth, into a rosbag2 MCAP bag.

Topics (names relative in the options, stored fully qualified as ``ros2 bag record`` does):

=================================== ================================ =================================
topic                               type                             content
=================================== ================================ =================================
``imu``                             sensor_msgs/msg/Imu              specific force in the sensor frame
                                                                     (REP-145: +g on z at rest), noise,
                                                                     bias, tilt; no orientation or
                                                                     angular velocity (covariance[0] -1)
``ground_truth/floor_displacement`` geometry_msgs/msg/Vector3Stamped vector.z, m (base_link)
``ground_truth/floor_velocity``     geometry_msgs/msg/Vector3Stamped vector.z, m/s (base_link)
``ground_truth/floor_acceleration`` geometry_msgs/msg/AccelStamped   accel.linear.z, m/s^2, no gravity
``ground_truth/road_profile``       geometry_msgs/msg/PointStamped   point.x distance travelled, point.z
                                                                     road height under the wheel, m
                                                                     (frame road; road signals only)
``vehicle/speed``                   geometry_msgs/msg/TwistStamped   twist.linear.x, m/s (base_link;
                                                                     road signals only)
``seat_imu``, ``backrest_imu``,     sensor_msgs/msg/Imu              the synthetic sensors asked for
``feet_imu``, ``head_imu``                                           (:mod:`.sensors`), each at its
                                                                     own rate: specific force (+g on z
                                                                     unless gravity is off), level, its
                                                                     own noise; the seat's gyro in
                                                                     angular_velocity
=================================== ================================ =================================

Every message of one sample carries the same header stamp, which is also its log time. IMU and
ground truth run at the IMU rate; the speed at the IMU rate too (one stamp for all topics keeps the
writer on its fastest path, and a consumer may decimate). The sensor topics are stamped on the same time
base at their own rates and merged into time order batch by batch.

The reading comes from :class:`~.imu.ImuModel` (pure, imported here too); the bag from the package's
rosbag2 MCAP writer (:class:`~seated_occupant.io.bag_writer.BagWriter`), the layer below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.io.bag_metadata import RELIABLE_QOS, SENSOR_DATA_QOS
from seated_occupant.io.bag_writer import BagWriter, TopicSpec
from seated_occupant.synthetic.imu import STANDARD_GRAVITY, ImuModel

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

    from seated_occupant.synthetic.sensors import SensorRecord, SyntheticSensor
    from seated_occupant.synthetic.signals import FloorSignal

__all__ = ["BATCH_SAMPLES", "DEFAULT_START_NS", "STANDARD_GRAVITY", "ImuModel", "write_signal_bag"]

DEFAULT_START_NS = 1_767_225_600_000_000_000  # 2026-01-01T00:00:00Z: a fixed start keeps bags reproducible
BATCH_SAMPLES = 20_000


def write_signal_bag(out: str, signal: FloorSignal, imu: ImuModel, *, rng: np.random.Generator,
                     custom_data: Mapping[str, str], start_ns: int = DEFAULT_START_NS, imu_topic: str = "imu",
                     compression: str = "zstd", compression_level: int = 1, force: bool = False,
                     progress: Callable[[float], None] | None = None, note: Callable[[str], None] | None = None,
                     sensors: Mapping[SyntheticSensor, SensorRecord] | None = None) -> None:
    """Write ``signal`` as read by ``imu`` plus its ground truth to the bag folder ``out`` (atomically);
    ``note`` gets the writer's remarks (stale staging folders it removed); ``sensors``: the synthetic
    sensors' records to write beside it (on their default topics, times from the floor's first stamp)."""
    n = signal.acceleration.shape[0]
    step_ns = 1e9 / signal.rate_hz
    stamps = start_ns + np.round(np.arange(n) * step_ns).astype(np.int64)
    readings = imu.read(signal.acceleration, rng)
    road = signal.road is not None and signal.distance is not None and signal.speed is not None
    gt = "ground_truth/"
    topics = [TopicSpec(imu_topic, "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)),
              TopicSpec(gt + "floor_displacement", "geometry_msgs/msg/Vector3Stamped", offered_qos=(RELIABLE_QOS,)),
              TopicSpec(gt + "floor_velocity", "geometry_msgs/msg/Vector3Stamped", offered_qos=(RELIABLE_QOS,)),
              TopicSpec(gt + "floor_acceleration", "geometry_msgs/msg/AccelStamped", offered_qos=(RELIABLE_QOS,))]
    if road:
        topics += [TopicSpec(gt + "road_profile", "geometry_msgs/msg/PointStamped", offered_qos=(RELIABLE_QOS,)),
                   TopicSpec("vehicle/speed", "geometry_msgs/msg/TwistStamped", offered_qos=(RELIABLE_QOS,))]
    sensors = dict(sensors or {})
    topics += [TopicSpec(sensor.value, "sensor_msgs/msg/Imu", offered_qos=(SENSOR_DATA_QOS,)) for sensor in sensors]
    variance = imu.noise_std_mps2**2
    mcap_meta = {"seated_occupant": dict(custom_data)}
    with BagWriter(out, force=force, compression=compression, compression_level=compression_level,
                   custom_data=custom_data,
                   mcap_metadata=mcap_meta, note=note) as bag:
        for spec in topics:
            bag.add_topic(spec)
        base = {"header.frame_id": "base_link"}
        imu_strings = {"header.frame_id": imu.frame_id}
        for a in range(0, n, BATCH_SAMPLES):
            b = min(n, a + BATCH_SAMPLES)
            columns: dict[str, tuple[dict[str, Any], dict[str, str]]] = {
                imu_topic: ({"orientation_covariance.0": -1.0, "angular_velocity_covariance.0": -1.0,
                             "linear_acceleration.x": readings[a:b, 0], "linear_acceleration.y": readings[a:b, 1],
                             "linear_acceleration.z": readings[a:b, 2], "linear_acceleration_covariance.0": variance,
                             "linear_acceleration_covariance.4": variance,
                             "linear_acceleration_covariance.8": variance}, imu_strings),
                gt + "floor_displacement": ({"vector.z": signal.displacement[a:b]}, base),
                gt + "floor_velocity": ({"vector.z": signal.velocity[a:b]}, base),
                gt + "floor_acceleration": ({"accel.linear.z": signal.acceleration[a:b]}, base),
            }
            if road:
                assert signal.distance is not None and signal.road is not None and signal.speed is not None
                columns[gt + "road_profile"] = ({"point.x": signal.distance[a:b], "point.z": signal.road[a:b]},
                                                {"header.frame_id": "road"})
                columns["vehicle/speed"] = ({"twist.linear.x": signal.speed[a:b]}, base)
            if sensors:
                until = stamps[b] if b < n else None
                batch = {name: (stamps[a:b], bag.encode_columns(name, stamps[a:b], values, strings=strings))
                         for name, (values, strings) in columns.items()}
                batch.update(_sensor_batch(bag, sensors, start_ns, stamps[a], until, imu.gravity))
                bag.write_batch(batch)
            else:
                bag.write_aligned(stamps[a:b], columns)
            if progress is not None:
                progress(b / n)


def _sensor_batch(bag: BagWriter, sensors: Mapping[SyntheticSensor, SensorRecord], start_ns: int, since_ns: int,
                  until_ns: int | None, gravity: bool) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The sensors' messages stamped in [since_ns, until_ns) (None: to the end), CDR-encoded per topic."""
    out = {}
    for sensor, record in sensors.items():
        stamps = start_ns + np.round(record.times_s * 1e9).astype(np.int64)
        keep = (stamps >= since_ns) & (stamps < until_ns if until_ns is not None else True)
        if not keep.any():
            continue
        reading = record.acceleration[keep]
        variance = record.noise_std_mps2**2
        values: dict[str, Any] = {"orientation_covariance.0": -1.0,
                                  "linear_acceleration.x": reading[:, 0], "linear_acceleration.y": reading[:, 1],
                                  "linear_acceleration.z": reading[:, 2] + (STANDARD_GRAVITY if gravity else 0.0)}
        for i in (0, 4, 8):
            values[f"linear_acceleration_covariance.{i}"] = variance
        if record.angular_velocity is None:
            values["angular_velocity_covariance.0"] = -1.0
        else:
            omega = record.angular_velocity[keep]
            values.update({"angular_velocity.x": omega[:, 0], "angular_velocity.y": omega[:, 1],
                           "angular_velocity.z": omega[:, 2]})
        name = sensor.value
        out[name] = (stamps[keep], bag.encode_columns(name, stamps[keep], values,
                                                      strings={"header.frame_id": f"{name.removesuffix('_imu')}_link"}))
    return out
