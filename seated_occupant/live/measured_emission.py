"""The measured-motion stages' topics and messages (the emission step calls :class:`MeasuredEmitter`). No ROS.

Topics appear only where an extra sensor is configured (``{sensor}_input_type`` not empty); every one is a
standard type, stamped with the snapshot's stamp, frame ``frame_id``:

* ``comfort/<location>/<metric>`` (Vector3Stamped x, y, z per axis) for ``seat``, ``seat_rotation`` (rx, ry,
  rz on x, y, z, rad/s^2; where the seat sensor gives rotations), ``backrest``, ``feet`` and
  ``head_measured``, with the floor's metrics (rms, running_rms, mtvv, vdv, crest_factor; msdv with Wf for
  the translations) and the floor's layouts;
* ``comfort/<point>/total_value`` (x point total value a_v, y its share of the overall a_v^2, z the largest
  k a_w of its axes) and ``comfort/overall/total_value`` (x overall a_v, y the same without the seat
  rotations, z the number of points), and ``comfort/seat/exposure`` (the floor's layout) at the seat surface;
* ``comfort/seat/seat_factor``, ``comfort/seat/seat_factor_window``, ``comfort/seat/seat_vdv_ratio`` and
  ``comfort/seat/seat_vdv_ratio_window`` (x, y, z per axis; NaN on an axis without a SEAT);
* ``transmissibility/<path>/curve`` and ``.../peak`` in the STH's layouts.

Missing values: as elsewhere, a message whose numbers are not all finite is not published, with one
exception: the SEAT vectors carry NaN on an axis whose floor is too quiet for a ratio (REP-117's use of NaN
for "no reading"), so one quiet axis does not hide the others; a SEAT vector with no axis is not published.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from seated_occupant.comfort.locations import ComfortPoint, point_factors
from seated_occupant.live import topics as T
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.measured_comfort_stage import SEAT_ROTATION
from seated_occupant.live.measured_snapshots import (
    MeasuredComfortSnapshot,
    MeasuredSeatSnapshot,
    MeasuredTransferSnapshot,
)
from seated_occupant.live.outputs import ArrayData, Emission, EventKind, EventLevel, PipelineEvent, Vector3Data

if TYPE_CHECKING:
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.live.parameters import LiveSettings
    from seated_occupant.live.snapshots import Snapshot

__all__ = ["MeasuredEmitter", "configured_sensors", "markdown_table", "measured_topics"]

_RATE = "every metrics_period_s of stamp time"
_STH_RATE = "every sth_update_s of stamp time"
_LOCATIONS = {Sensor.SEAT: "seat", Sensor.BACKREST: "backrest", Sensor.FEET: "feet", Sensor.HEAD: "head_measured"}
_WEIGHTS = {location: ", ".join(f"{row.axis.value} {row.weighting.label} (k {row.k:g})" for row in point_factors(point))
            for location, point in (("seat", ComfortPoint.SEAT), (SEAT_ROTATION, ComfortPoint.SEAT_ROTATION),
                                    ("backrest", ComfortPoint.BACKREST), ("feet", ComfortPoint.FEET))}
_WEIGHTS["head_measured"] = "Wk on every axis (occupant convention: ISO has no head weighting; no verdict)"
_SEAT_VECTORS = (
    ("seat_factor", "cumulative", False, "field SEAT a_w,seat / a_w,floor (ISO 10326-1 Formula 2) since the path's "
     "start or last restart"),
    ("seat_factor_window", "window", False, "field SEAT over the sliding window (sth_window_s, 1 s steps)"),
    ("seat_vdv_ratio", "cumulative", True, "VDV_seat / VDV_floor beside SEAT (shocks), since the start"),
    ("seat_vdv_ratio_window", "window", True, "VDV_seat / VDV_floor over the sliding window"),
)


def configured_sensors(settings: LiveSettings) -> frozenset[Sensor]:
    """The configured sensors: the floor and the extra ones (``{sensor}_input_type`` not empty)."""
    return frozenset({Sensor.FLOOR, *settings.extra_sensors})


def _vector_topic(name: str, units: str, content: str, rate: str = _RATE) -> T.TopicSpec:
    return T.TopicSpec(name, "geometry_msgs/msg/Vector3Stamped", T.QosKind.RELIABLE, units, "frame_id", rate, content)


def _location_topics(location: str) -> list[T.TopicSpec]:
    rotation = location == SEAT_ROTATION
    out = []
    for metric, units, content in T.COMFORT_METRICS:
        if rotation and metric == "msdv":
            continue  # Wf is a translational (vertical) weighting
        if rotation:
            units = units.replace("m/s", "rad/s")
        weights = "Wf on every axis" if metric == "msdv" else _WEIGHTS[location]
        out.append(_vector_topic(f"comfort/{location}/{metric}", units, f"{content}; measured; {weights}"))
    return out


def _path_topics(path: MeasuredPath) -> list[T.TopicSpec]:
    what = f"measured {path.value.replace('_', ' ')} (vertical)"
    return [
        T.TopicSpec(f"transmissibility/{path.value}/peak", "geometry_msgs/msg/Vector3Stamped", T.QosKind.RELIABLE,
                    "Hz, 1, 1", "frame_id", _STH_RATE, f"{what}: x peak frequency, y peak gain (largest |H1| over the "
                    "excited, coherent bins of the STH band), z mean coherence over them; not published without one"),
        T.TopicSpec(f"transmissibility/{path.value}/curve", "std_msgs/msg/Float64MultiArray", T.QosKind.RELIABLE,
                    "Hz, 1, rad, 1", "", _STH_RATE, f"{what} H1 over the sliding window (sth_window_s), the excited, "
                    "coherent bins of the STH band only: rows frequency_hz, gain, phase_rad, coherence"),
    ]


def measured_topics(sensors: frozenset[Sensor]) -> tuple[T.TopicSpec, ...]:
    """Every topic the measured stages may emit with these sensors configured, in order of first emission."""
    from seated_occupant.live.measured_pair_stages import PATH_SENSORS

    extra = [s for s in Sensor if s in sensors and s is not Sensor.FLOOR]
    if not extra:
        return ()
    topics: list[T.TopicSpec] = []
    for sensor in extra:
        topics += _location_topics(_LOCATIONS[sensor])
        if sensor is Sensor.SEAT:
            topics += _location_topics(SEAT_ROTATION)
    points = ["floor"] if Sensor.SEAT not in sensors else ["seat", SEAT_ROTATION]
    points += [_LOCATIONS[s] for s in (Sensor.BACKREST, Sensor.FEET) if s in sensors]
    if any(s is not Sensor.HEAD for s in extra):
        for point in points:
            topics.append(_vector_topic(f"comfort/{point}/total_value", "m/s^2, 1, m/s^2", "ISO 2631-1 8.2 point "
                                        "vibration total value: x a_v = sqrt(sum (k a_w)^2) over the point's axes, y "
                                        "its share of the overall a_v^2, z the largest k a_w of its axes"))
        topics.append(_vector_topic("comfort/overall/total_value", "m/s^2, m/s^2, 1", "ISO 2631-1 8.2 overall "
                                    "vibration total value (root sum of squares of the point values; the floor stands "
                                    "in for the seat surface without a seat sensor): x a_v, y without the seat "
                                    "rotations, z number of points; Annex C reactions in the events"))
    if Sensor.SEAT in sensors:
        topics.append(_vector_topic("comfort/seat/exposure", "m/s^2", T.EXPOSURE_METRIC[2] + "; measured seat surface "
                                    "(health, ISO 2631-1 clause 7)"))
        topics += [_vector_topic(f"comfort/seat/{name}", "1", f"{text}; x Wd, y Wd, z Wk; NaN on an axis whose floor "
                                 "a_w is below seat_min_floor_rms_mps2; not published without any axis")
                   for name, _, _, text in _SEAT_VECTORS]
    for path, pair in PATH_SENSORS.items():
        if set(pair) <= sensors:
            topics += _path_topics(path)
    return tuple(topics)


def _finite(values: tuple[float, float, float]) -> bool:
    return all(math.isfinite(v) for v in values)


class MeasuredEmitter:
    """The measured snapshots' messages for one pipeline."""

    def __init__(self, settings: LiveSettings, sensors: frozenset[Sensor] | None = None) -> None:
        self.frame_id = settings.frame_id
        self.topics = measured_topics(configured_sensors(settings) if sensors is None else sensors)
        self._by_name = {t.name: t for t in self.topics}

    def _vector(self, emissions: list[Emission], name: str, stamp: int, values: tuple[float, float, float], *,
                nan_allowed: bool = False) -> None:
        topic = self._by_name.get(name)
        if topic is None:
            return
        if _finite(values) or (nan_allowed and any(math.isfinite(v) for v in values)):
            emissions.append(Emission(topic, stamp, self.frame_id, Vector3Data(*values)))

    def emit(self, snapshot: Snapshot, emissions: list[Emission], events: list[PipelineEvent]) -> bool:
        """Append a measured snapshot's messages and events; False for any other snapshot."""
        if isinstance(snapshot, MeasuredComfortSnapshot):
            self._comfort(snapshot, emissions, events)
        elif isinstance(snapshot, MeasuredSeatSnapshot):
            self._seat(snapshot, emissions)
        elif isinstance(snapshot, MeasuredTransferSnapshot):
            for path, transfer in snapshot.paths.items():
                if transfer.peak is not None:
                    self._vector(emissions, f"transmissibility/{path.value}/peak", snapshot.stamp_ns, transfer.peak)
                topic = self._by_name.get(f"transmissibility/{path.value}/curve")
                if topic is not None and transfer.window is not None:
                    emissions.append(Emission(topic, snapshot.stamp_ns, self.frame_id, ArrayData(
                        ("frequency_hz", "gain", "phase_rad", "coherence"), "bin", transfer.curve)))
        else:
            return False
        return True

    def _comfort(self, snapshot: MeasuredComfortSnapshot, emissions: list[Emission],
                 events: list[PipelineEvent]) -> None:
        stamp = snapshot.stamp_ns
        for location, m in snapshot.metrics.items():
            vectors = (m.rms, m.running_rms, m.mtvv, m.vdv, m.crest_factor, m.msdv)
            for (metric, _, _), vector in zip(T.COMFORT_METRICS, vectors, strict=True):
                self._vector(emissions, f"comfort/{location}/{metric}", stamp, vector)
        overall = snapshot.overall
        if overall is not None:
            total = overall.total_value
            for point in overall.points:
                share = point.value ** 2 / total ** 2 if total > 0.0 else 0.0
                largest = max(c.k_weighted_rms for c in point.components)
                self._vector(emissions, f"comfort/{point.point.value}/total_value", stamp,
                             (point.value, share, largest))
            translational = math.sqrt(sum(p.value ** 2 for p in overall.points if not p.point.rotational))
            self._vector(emissions, "comfort/overall/total_value", stamp,
                         (total, translational, float(len(overall.points))))
            if snapshot.reactions_changed:
                events.append(PipelineEvent(EventLevel.INFO, f"overall comfort a_v {total:.3g} m/s^2 (ISO 2631-1 8.2, "
                                            f"{', '.join(p.point.value for p in overall.points)}): "
                                            + " / ".join(r.label for r in snapshot.reactions), stamp, EventKind.BANDS))
        e = snapshot.exposure
        if e is not None:
            self._vector(emissions, "comfort/seat/exposure", stamp, (e.total_value, e.a8_so_far, e.a8_daily))

    def _seat(self, snapshot: MeasuredSeatSnapshot, emissions: list[Emission]) -> None:
        for name, span, vdv, _ in _SEAT_VECTORS:
            values = snapshot.seat.cumulative if span == "cumulative" else snapshot.seat.window
            if values is None:
                continue
            by_axis = {v.axis.value: (v.vdv_ratio if vdv else v.seat) for v in values}
            x, y, z = (math.nan if (v := by_axis.get(a)) is None else v for a in "xyz")
            self._vector(emissions, f"comfort/seat/{name}", snapshot.stamp_ns, (x, y, z), nan_allowed=True)


def markdown_table() -> str:
    """docs/ros_interface.md's table of the measured topics (every extra sensor configured)."""
    rows = ["| topic | type | units | frame | rate | content |", "| --- | --- | --- | --- | --- | --- |"]
    for topic in measured_topics(frozenset(Sensor)):
        frame = "`frame_id` parameter" if topic.frame else "none"
        rows.append(f"| `{topic.name}` | {topic.ros_type} | {topic.units} | {frame} | {topic.rate} | {topic.content} |")
    return "\n".join(rows)
