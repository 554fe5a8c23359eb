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
=================================== ================================ =================================

Every message of one sample carries the same header stamp, which is also its log time. IMU and
ground truth run at the IMU rate; the speed at the IMU rate too (one stamp for all topics keeps the
writer on its fastest path, and a consumer may decimate).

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

    from seated_occupant.synthetic.signals import FloorSignal

__all__ = ["BATCH_SAMPLES", "DEFAULT_START_NS", "STANDARD_GRAVITY", "ImuModel", "write_signal_bag"]

DEFAULT_START_NS = 1_767_225_600_000_000_000  # 2026-01-01T00:00:00Z: a fixed start keeps bags reproducible
BATCH_SAMPLES = 20_000


def write_signal_bag(out: str, signal: FloorSignal, imu: ImuModel, *, rng: np.random.Generator,
                     custom_data: Mapping[str, str], start_ns: int = DEFAULT_START_NS, imu_topic: str = "imu",
                     compression: str = "zstd", compression_level: int = 1, force: bool = False,
                     progress: Callable[[float], None] | None = None, note: Callable[[str], None] | None = None
                     ) -> None:
    """Write ``signal`` as read by ``imu`` plus its ground truth to the bag folder ``out`` (atomically);
    ``note`` gets the writer's remarks (stale staging folders it removed)."""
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
            bag.write_aligned(stamps[a:b], columns)
            if progress is not None:
                progress(b / n)
