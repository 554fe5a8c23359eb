"""Offline processing of a recorded bag through the live pipeline: output bag, report data, no ROS.

``process_bag`` streams the acceleration topic of a bag through :class:`~seated_occupant.live.pipeline.
LivePipeline` in chunks, as fast as the pipeline runs, and writes an output bag holding the input topic
(its recorded bytes), every output topic of the node with the node's names (under ``namespace``),
types and stamps, except ``/diagnostics`` (stamped by the node's wall clock, so it has no offline
equivalent). Memory stays flat: only decimated min/max envelopes, the metric time series and the
whole-record STH's Welch sums (:class:`~seated_occupant.comfort.transmissibility.RecordTransmissibility`,
the live STH's estimator and settings over the whole record) are kept for the report
(:class:`~seated_occupant.offline.report.ProcessReport`) and the plots (:mod:`.plots`).
:func:`~seated_occupant.offline.recording.process_recording` puts them together into ``process``'s output
folder.

Input handling is the node's (the same pipeline): samples out of time order, duplicate stamps,
non-finite or out-of-range values are dropped and counted, gaps are bridged or restart the model, and
the report lists the counts. A topic with nothing to assess (no message, or less than the metrics'
1 s of usable samples) raises :class:`~seated_occupant.errors.InputSignalError` naming the topic and
what it lacks, as a too-short CSV record does. Duration and sample count are what was read; what the
bag's description claims is kept beside them (``ProcessResult.claimed``).
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.codec.acceleration import ACCELERATION_FIELDS
from seated_occupant.comfort.transmissibility import (
    RecordTransmissibility,
    TransmissibilityEstimate,
)
from seated_occupant.errors import BagError, InputSignalError, ParameterError
from seated_occupant.io.bag_metadata import QosProfile
from seated_occupant.io.bag_reader import open_bag
from seated_occupant.io.bag_writer import BagWriter, TopicSpec
from seated_occupant.io.digest import file_sha256
from seated_occupant.io.occupant_file import load_model, load_occupant
from seated_occupant.live import topics as T
from seated_occupant.live.drops import Dropped
from seated_occupant.live.emission_cdr import EmissionEncoder
from seated_occupant.live.measured_block import Sensor
from seated_occupant.live.parameters import LiveSettings
from seated_occupant.live.pipeline import RATE_ESTIMATE_INTERVALS, LivePipeline
from seated_occupant.live.snapshots import ComfortSnapshot, LinearSth, OccupantRows, SthPeak, SthSnapshot
from seated_occupant.occupant.shipped import resolve_occupant_file
from seated_occupant.offline.measured_report import location_entries, report_blocks, stage_notes
from seated_occupant.offline.measured_series import MeasuredSeries
from seated_occupant.offline.sensor_topics import LogOrder, choose_sensors, sensor_mapping, with_sensors

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from seated_occupant.comfort.seat_factor import SeatFactorSnapshot
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.io.accel_reader import AccelChunk, AccelerationReader
    from seated_occupant.io.bag_reader import BagInfo, TopicInfo
    from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
    from seated_occupant.live.outputs import ColumnarOutput
    from seated_occupant.live.spinal_stage import SpinalResult
    from seated_occupant.live.status import SensorStatus

__all__ = ["FLOOR_TOPIC", "SENSOR_TOPICS", "ProcessOptions", "ProcessResult", "choose_topic", "live_settings",
           "occupant_provenance", "process_bag", "sensors_not_used"]

FLOOR_TOPIC = "/imu"
"""The floor's standard topic: the one read from a bag of standard sensor topics without --topic."""
SENSOR_TOPICS = ("/seat_imu", "/backrest_imu", "/feet_imu", "/head_imu")
"""The other sensors' standard topics (make_bag --sensors), read beside the floor's (:mod:`.sensor_topics`)."""

_ENVELOPE_BINS = 2000
_QOS = {kind: QosProfile(depth=q.depth, reliability=q.reliability, durability=q.durability)
        for kind, q in T.QOS.items()}  # the node's offered QoS of each kind of topic


@dataclass(frozen=True, kw_only=True)
class ProcessOptions:
    """What ``process_bag`` does: input topic (None: the bag's one acceleration topic), output namespace,
    pipeline settings (the node's parameters), whether to salvage a damaged bag, chunk size in samples, the
    extra sensors' topics named by option (:mod:`.sensor_topics`)."""

    topic: str | None = None
    namespace: str = ""
    settings: LiveSettings = field(default_factory=LiveSettings)
    salvage: bool = False
    chunk_size: int = 5_000
    sensors: tuple[tuple[str, str], ...] = ()  # --sensor NAME=TOPIC (the standard topics need none)


class _Envelope:
    """Min/max of a signal in fixed time bins (a plot of any length from constant memory)."""

    def __init__(self, start_ns: int, end_ns: int, bins: int = _ENVELOPE_BINS) -> None:
        self.start_ns, self.width_ns = start_ns, max(1, (end_ns - start_ns) // bins + 1)
        self.low = np.full(bins, np.inf)
        self.high = np.full(bins, -np.inf)

    def add(self, stamps_ns: np.ndarray, values: np.ndarray) -> None:
        finite = np.isfinite(values)  # a non-finite sample is dropped by the pipeline: not plotted either
        if not finite.all():
            stamps_ns, values = stamps_ns[finite], values[finite]
        index = np.clip((stamps_ns - self.start_ns) // self.width_ns, 0, self.low.size - 1)
        np.minimum.at(self.low, index, values)
        np.maximum.at(self.high, index, values)

    def as_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bin centres (s from the start), minima, maxima, of the bins that hold a sample."""
        used = np.isfinite(self.low)
        centres = (np.arange(self.low.size) + 0.5) * self.width_ns * 1e-9
        return centres[used], self.low[used], self.high[used]


@dataclass
class ProcessResult:
    """Everything the report needs; arrays are small (decimated)."""

    bag: Path
    topic: str
    msgtype: str
    output_bag: Path | None
    settings: LiveSettings
    occupant: dict[str, str]
    status: Any
    metrics: dict[str, Any] | None
    samples: int
    duration_s: float
    sample_rate_hz: float
    elapsed_s: float
    problems: list[str]
    messages_written: dict[str, int]
    envelopes: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
    running_rms: dict[str, tuple[np.ndarray, np.ndarray]]
    sth_whole_record: TransmissibilityEstimate | None  # floor z to head vertical; None below min_averages
    sth_peak: SthPeak | None  # the live STH's last peak (occupant/sth/peak); None without one
    linear_sth: np.ndarray | None  # the pipeline's LinearSth curve (3, F): frequency_hz, gain, phase_rad
    claimed: dict[str, Any] = field(default_factory=dict)  # what the bag's metadata says: source, duration, count
    start_ns: int = 0  # the bag start: the time histories' (and the running r.m.s.') time origin
    spinal: SpinalResult | None = None  # the ISO 2631-5 dose at the sensor location (Formula 2's and the stream's)
    sensors_not_used: tuple[str, ...] = ()  # standard sensor topics present beside the ones read, not processed
    sensors: dict[str, dict[str, Any]] = field(default_factory=dict)  # the extra sensors read: topic, counts
    measured_locations: dict[str, Any] = field(default_factory=dict)  # seat, backrest, feet, head_measured entries
    measured_blocks: dict[str, Any] = field(default_factory=dict)  # report.json's measured blocks (measured_report)
    model_checks: tuple[ModelCheckSnapshot, ...] = ()  # with a head sensor (offline.model_check_series)
    seat_factor: tuple[tuple[float, SeatFactorSnapshot], ...] = ()  # (s from the start, SEAT) with a seat sensor
    transmissibilities: dict[MeasuredPath, TransmissibilityEstimate] = field(default_factory=dict)  # whole record


def choose_topic(bag: Path, topic: str | None, *, salvage: bool = False,
                 exclude: Sequence[str] = (), info: BagInfo | None = None) -> tuple[str, str]:
    """The acceleration topic to read (given; else the only IMU; else /imu where every IMU topic has a standard
    sensor name, :data:`FLOOR_TOPIC` and :data:`SENSOR_TOPICS`; else the only one of a supported type), leaving
    out the topics of ``exclude`` (the other sensors'); ``info``: the bag opened already."""
    info = info if info is not None else open_bag(bag, salvage=salvage)
    if topic is not None:
        chosen = info.topic(topic)
        if chosen.msgtype not in ACCELERATION_FIELDS:
            raise BagError(f"{info.path}: topic {chosen.name} has type {chosen.msgtype}, which is not read as "
                           f"acceleration (supported: {', '.join(ACCELERATION_FIELDS)})")
        return chosen.name, chosen.msgtype
    # An IMU is what the node reads by default (input_type imu); other acceleration types only when alone.
    excluded = {name.lstrip("/") for name in exclude}
    topics = [t for t in info.topics if t.name.lstrip("/") not in excluded]
    candidates = [t for t in topics if t.msgtype == "sensor_msgs/msg/Imu"] or [
        t for t in topics if t.msgtype in ACCELERATION_FIELDS]
    present = ", ".join(f"{t.name} ({t.msgtype})" for t in info.topics) or "none"
    names = {t.name for t in candidates}
    if len(candidates) > 1 and FLOOR_TOPIC in names and names <= {FLOOR_TOPIC, *SENSOR_TOPICS}:
        return FLOOR_TOPIC, next(t.msgtype for t in candidates if t.name == FLOOR_TOPIC)
    if len(candidates) != 1:
        which = "no" if not candidates else "more than one"
        raise BagError(f"{info.path}: {which} acceleration topic (types {', '.join(ACCELERATION_FIELDS)}); choose "
                       f"one with --topic; topics present: {present}")
    return candidates[0].name, candidates[0].msgtype


def sensors_not_used(bag: Path, topics: str | Sequence[str], *, salvage: bool = False,
                     info: BagInfo | None = None) -> tuple[str, ...]:
    """The standard sensor topics of ``bag`` (:data:`FLOOR_TOPIC` and :data:`SENSOR_TOPICS`, of an acceleration
    type) other than the ``topics`` read: measured motion that is present but not processed (the run says so,
    never silently); ``info``: the bag opened already."""
    info = info if info is not None else open_bag(bag, salvage=salvage)
    standard = (FLOOR_TOPIC, *SENSOR_TOPICS)
    read = {topics} if isinstance(topics, str) else set(topics)
    return tuple(t.name for t in info.topics
                 if t.name in standard and t.name not in read and t.msgtype in ACCELERATION_FIELDS)


def occupant_provenance(settings: LiveSettings) -> dict[str, str]:
    """The occupant file used, its SHA-256 and the occupant's name (the shipped file when the setting is empty)."""
    path = resolve_occupant_file(settings.occupant_file)
    try:
        digest = file_sha256(path)
    except OSError:
        digest = "unreadable"
    return {"file": str(path.resolve()), "sha256": digest, "name": load_occupant(path).name}


def process_bag(bag: str | Path, output_bag: Path | None, options: ProcessOptions, *, provenance: dict[str, str],
                progress: Callable[[float], None] | None = None) -> ProcessResult:
    """Run the live pipeline over ``bag`` and write ``output_bag`` (None: no bag, the report data only)."""
    started = time.perf_counter()
    bag = Path(bag)
    floor_topic, explicit = sensor_mapping(options.sensors, options.topic)
    opened = open_bag(bag, salvage=options.salvage)  # read once, for the topic choice and every topic's reader
    topic, msgtype = choose_topic(bag, floor_topic, salvage=options.salvage, exclude=tuple(explicit.values()),
                                  info=opened)
    settings = options.settings
    if settings.input_type != ("imu" if msgtype == "sensor_msgs/msg/Imu" else "accel_stamped"):
        settings = settings.replace(input_type="imu" if msgtype == "sensor_msgs/msg/Imu" else "accel_stamped")
    chosen = choose_sensors(opened, topic, explicit, settings)
    settings = with_sensors(settings, chosen)
    # The inputs' recorded bytes go to the output bag unchanged: the readers give them with the values. With
    # extra sensors, every topic's samples go in in windows of log time (sensor_topics.LogOrder).
    order = LogOrder(bag, {Sensor.FLOOR: topic, **{s: t.name for s, t in chosen.items()}},
                     window_ns=int(settings.sensor_timeout_s * 5e8), salvage=options.salvage,
                     payloads=output_bag is not None, chunk_size=options.chunk_size, info=opened)
    reader = order.readers[Sensor.FLOOR]
    source = order if chosen else ((Sensor.FLOOR, chunk) for chunk in reader)
    info = reader.info
    pipeline = LivePipeline(settings, model=load_model(settings.occupant_file or None) if settings.model_driven
                            else None, keep_records=True)  # the spinal dose's Formula 2 beside the stream's
    prefix = "/" + "/".join(p for p in options.namespace.strip("/").split("/") if p) + "/"
    encoder = EmissionEncoder(prefix.replace("//", "/"))
    envelopes = {k: _Envelope(info.start_ns, info.end_ns) for k in ("floor", "head", "trunk")}
    series: dict[str, tuple[list[int], list[float]]] = {}
    whole_record: RecordTransmissibility | None = None
    sth_peak: SthPeak | None = None
    linear_sth: np.ndarray | None = None
    measured = MeasuredSeries()  # the measured stages' snapshots where extra sensors are fed
    samples = 0
    first_ns: int | None = None  # log times of the samples read: the duration is what was read
    last_ns: int | None = None
    written: dict[str, int] = {}
    writer = BagWriter(output_bag, custom_data=provenance) if output_bag is not None else None
    with writer if writer is not None else contextlib.nullcontext():
        if writer is not None:
            for read in order.readers.values():
                writer.add_topic(TopicSpec(read.topic.name, read.topic.msgtype, offered_qos=tuple(
                    QosProfile.from_dict(q) for q in read.topic.offered_qos) or (QosProfile(),)))
            for spec in pipeline.topics:
                if spec.name != T.DIAGNOSTICS.name:
                    writer.add_topic(TopicSpec(encoder.topic_name(spec.name), spec.ros_type,
                                               offered_qos=(_QOS[spec.qos],)))
        for sensor, chunk in source:
            if sensor is not Sensor.FLOOR:
                measured.add(_push_sensor(pipeline, sensor, chunk, chosen[sensor], encoder, writer, written))
                continue
            out = pipeline.push_columns(chunk.stamps_ns, chunk.values, receive_ns=chunk.log_times_ns)
            if writer is not None:
                batch = encoder.encode_blocks(out.blocks)
                batch.update(encoder.encode(out.emissions))
                assert chunk.payloads is not None
                batch[topic] = (chunk.log_times_ns, chunk.payloads)
                writer.write_batch(batch)
                for name, (stamps, _) in batch.items():
                    written[name] = written.get(name, 0) + len(stamps)
            samples += chunk.stamps_ns.shape[0]
            low, high = int(chunk.log_times_ns.min()), int(chunk.log_times_ns.max())
            first_ns = low if first_ns is None else min(first_ns, low)
            last_ns = high if last_ns is None else max(last_ns, high)
            envelopes["floor"].add(chunk.stamps_ns, chunk.values[:, 2])
            for occupant in out.of(OccupantRows):  # the published samples' occupant rows
                head_z = occupant.column("head_vertical_accel")
                envelopes["head"].add(occupant.stamps_ns, head_z)
                envelopes["trunk"].add(occupant.stamps_ns, occupant.column("trunk_vertical_accel"))
                if pipeline.status.grid_rate_hz:
                    if whole_record is None:
                        whole_record = RecordTransmissibility(pipeline.status.grid_rate_hz,
                                                              settings=settings.sth_settings())
                    # The floor z at the published stamps (increasing: a subset of the chunk's stamps).
                    at = np.minimum(np.searchsorted(occupant.stamps_ns, chunk.stamps_ns), occupant.stamps_ns.size - 1)
                    keep = occupant.stamps_ns[at] == chunk.stamps_ns
                    whole_record.push(chunk.values[keep, 2], head_z[at[keep]])
            for comfort in out.of(ComfortSnapshot):
                for location, at_location in comfort.metrics.items():
                    stamps_list, values = series.setdefault(location, ([], []))
                    stamps_list.append(comfort.stamp_ns)
                    values.append(at_location.running_rms[2])
            for sth in out.of(SthSnapshot):
                if sth.peak is not None:  # the live peak published last
                    sth_peak = sth.peak
            for linear in out.of(LinearSth):
                linear_sth = linear.curve
            measured.add(out)
            if progress is not None:
                progress((int(chunk.stamps_ns[-1]) - info.start_ns) * 1e-9)
    metrics = pipeline.metrics()
    _require_usable(info.path, topic, samples, pipeline.status, metrics)
    duration = (last_ns - first_ns) * 1e-9 if first_ns is not None and last_ns is not None else 0.0
    # What the bag's own description (metadata.yaml or the MCAP summary) claims, reported beside it.
    claimed = {"source": info.source, "messages": reader.topic.message_count,
               "bag_duration_s": max(0, info.end_ns - info.start_ns) * 1e-9}
    return ProcessResult(
        bag=bag, topic=topic, msgtype=msgtype, output_bag=output_bag, settings=settings,
        occupant=occupant_provenance(settings), status=pipeline.status, metrics=metrics,
        samples=samples, duration_s=duration, sample_rate_hz=pipeline.status.grid_rate_hz,
        elapsed_s=time.perf_counter() - started, problems=order.problems, messages_written=written,
        envelopes={k: v.as_arrays() for k, v in envelopes.items()},
        running_rms={k: ((np.asarray(s, np.int64) - info.start_ns) * 1e-9, np.asarray(v)) for k, (s, v) in
                     series.items()},
        sth_whole_record=None if whole_record is None else whole_record.estimate(), sth_peak=sth_peak,
        linear_sth=linear_sth, claimed=claimed, start_ns=info.start_ns, spinal=pipeline.spinal_dose(),
        sensors_not_used=sensors_not_used(bag, (topic, *(t.name for t in chosen.values())), salvage=options.salvage,
                                          info=opened),
        sensors={s.value: _sensor_read(t, order.readers[s], pipeline.status.sensors[s]) for s, t in chosen.items()},
        measured_locations=location_entries(pipeline.measured_stages, settings.daily_exposure_h * 3600.0),
        measured_blocks=report_blocks(pipeline.latest, notes=stage_notes(pipeline.measured_stages)),
        model_checks=measured.checks.snapshots(), seat_factor=measured.seat_factor(info.start_ns),
        transmissibilities=measured.transmissibilities())


def _push_sensor(pipeline: LivePipeline, sensor: Sensor, chunk: AccelChunk, topic: TopicInfo,
                 encoder: EmissionEncoder, writer: BagWriter | None, written: dict[str, int]) -> ColumnarOutput:
    """An extra sensor's samples through the pipeline (the node's call), its bytes and outputs to the bag; the
    pipeline's output (the measured blocks this push closed give their snapshots here)."""
    gyro = topic.msgtype == "sensor_msgs/msg/Imu"  # its angular_velocity; an accel message's angular as is
    out = pipeline.push_sensor_columns(sensor, chunk.stamps_ns, chunk.values, receive_ns=chunk.log_times_ns,
                                       angular_velocity=chunk.angular if gyro else None,
                                       angular_accel=None if gyro else chunk.angular)
    if writer is None:
        return out
    batch = encoder.encode(out.emissions)
    assert chunk.payloads is not None
    batch[topic.name] = (chunk.log_times_ns, chunk.payloads)
    writer.write_batch(batch)
    for name, (stamps, _) in batch.items():
        written[name] = written.get(name, 0) + len(stamps)
    return out


def _sensor_read(topic: TopicInfo, reader: AccelerationReader, status: SensorStatus) -> dict[str, Any]:
    """What the report says of one extra sensor: its topic and type, and its input counts and grid rate."""
    return {"topic": topic.name, "type": topic.msgtype, "messages": reader.topic.message_count,
            "grid_rate_hz": status.grid_rate_hz, "input": status.counts()}


# Any: the pipeline's status record; JSON-ready metrics
def _require_usable(bag: Path, topic: str, samples: int, status: Any, metrics: dict[str, Any] | None) -> None:
    """InputSignalError naming the topic and what it lacks when nothing of it can be assessed (as the comfort
    command refuses a CSV record too short for the metrics): never an empty result passed off as done."""
    if metrics and any(m.axes for m in metrics.values()):
        return
    if samples == 0:
        raise InputSignalError(f"{bag}: topic {topic} holds no messages; nothing to assess")
    dropped = Dropped.from_counts(status.counts()).describe()
    raise InputSignalError(f"{bag}: topic {topic}: {samples} messages read, {status.used} usable"
                           + (f" (dropped: {dropped})" if dropped else "")
                           + f"; the metrics need at least 1 s of usable samples, and {RATE_ESTIMATE_INTERVALS + 1} "
                             "to set their grid rate")


# ---- the settings of a run (``process``, ``comfort`` on a bag and the fleet take them alike) ---------------

def live_settings(params: Sequence[str] = (), *, occupant_file: str | Path | None = None) -> LiveSettings:
    """The pipeline settings from ``NAME=VALUE`` node parameters (YAML values) and an occupant file."""
    import yaml

    values: dict[str, Any] = {}
    for item in params:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ParameterError(f"--param {item!r}: expected NAME=VALUE")
        if name.strip() in values:
            raise ParameterError(f"--param {name.strip()} given twice ({item!r} after an earlier value); give each "
                                 "parameter once")
        try:
            values[name.strip()] = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ParameterError(f"--param {item!r}: the value is not a YAML scalar") from None
    if occupant_file:  # a file or a shipped occupant's name; an unknown one is refused naming the shipped ones
        values["occupant_file"] = str(resolve_occupant_file(occupant_file).resolve())
    return LiveSettings.from_mapping(values)
