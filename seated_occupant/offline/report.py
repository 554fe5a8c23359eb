"""The report of one processed recording: :class:`ProcessReport`, the one type that ``process`` writes as
report.json, ``comfort BAG`` prints (as text, or the same JSON with ``--json``) and the fleet's rows copy;
:meth:`ProcessReport.read` reads report.json back, the one reader of it (``exposure`` takes its sensor
location's values through it, :mod:`seated_occupant.analysis.report_measurement`).

report.json holds, in this order: ``file``, ``topic``, ``type``, ``output_bag``; ``samples``, ``duration_s``
and ``grid_rate_hz`` (what was read); ``bag_claims`` (what the bag's own description lists for them);
``processing_s``; ``input`` (every count of the pipeline) and ``accounting`` (its totals,
:mod:`.accounting`); ``input_handling``; ``damage`` (what a salvaged bag lost); ``sensor`` (``floor`` or
``seat``); ``locations`` (per location the comfort command's assessment, :mod:`.location_report`, and at
the sensor location the ISO 2631-5 ``spinal_dose``, :mod:`.spinal_report`);
``sth_peak`` (the live STH's last window); ``messages_written`` (per output topic); ``provenance`` (package
version, occupant file, its SHA-256 and name, the pipeline settings, the command's options, the input
file, the tool); then ``sth_peak_whole_record`` (H1 over the whole record) or ``sth_whole_record_missing``
(why there is none), ``plots`` where they were drawn, ``sensors`` (per extra sensor read: its topic and
type, messages, grid rate and input counts) and ``sensors_not_used`` where the bag holds standard sensor
topics (``/seat_imu``, ...) that were not read (a floor other than ``/imu``), and ``model_check`` where a head sensor
was checked against the model (:mod:`.model_check_report`).

The STH peak of a recording is one rule (:meth:`ProcessReport.sth_peak`): the whole-record estimate's,
where there is one, else the live estimate's last window. Building a report from a run
(:meth:`ProcessReport.from_result`) needs the comfort layer; reading one back needs neither numpy nor it.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant import __version__
from seated_occupant.errors import ReportFormatError
from seated_occupant.live.drops import Dropped
from seated_occupant.offline._json import JsonObject, JsonValue, Reader
from seated_occupant.offline.accounting import Accounting
from seated_occupant.offline.location_report import LocationReport
from seated_occupant.offline.measured_report import MEASURED_KEYS
from seated_occupant.offline.spinal_report import spinal_entry

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.live.comfort_stage import LocationMetrics
    from seated_occupant.offline.bag_process import ProcessResult

__all__ = ["BagClaims", "LiveSthPeak", "OccupantProvenance", "ProcessReport", "Provenance", "RecordingMetadata",
           "SthPeak", "SthPeakSource", "WholeRecordSth"]

#: Where each of the pipeline's locations is, in the comfort command's terms (it decides the verdicts).
_LOCATIONS = {"floor": "SEAT_FLOOR", "seat": "SEAT_SURFACE", "head": "OCCUPANT_HEAD", "trunk": "OCCUPANT_TRUNK"}
_CLAIMS_NOTE = ("what the bag's own description lists for the topic (messages) and the bag (duration); samples and "
                "duration_s are what was read")
SENSORS_NOT_USED_NOTE = ("standard sensor topics present in the bag but not read: the floor is another topic than "
                         "/imu; name them with --sensor NAME=TOPIC to read them")
_INPUT_HANDLING = ("as the occupant node (live.input_stage): non-finite and out-of-range samples and stamps that do "
                   "not continue the stream are dropped and counted; gaps up to max_gap_s are bridged; "
                   "stream_restart_samples samples that continue each other after a longer gap or back in time "
                   "restart the model and the running r.m.s.")


class SthPeakSource(Enum):
    """Which STH estimate a recording's peak comes from."""

    WHOLE_RECORD = "whole record"  # H1 over every Welch segment of the recording
    LIVE_WINDOW = "live window"  # the live estimate over its last sth_window_s


@dataclass(frozen=True)
class SthPeak:
    """A recording's seat-to-head transmissibility peak (model head vertical over floor z)."""

    frequency_hz: float
    gain: float
    source: SthPeakSource

    def to_dict(self) -> dict[str, JsonValue]:
        """``{"frequency_hz", "gain", "source"}`` (the summary's entry)."""
        return {"frequency_hz": self.frequency_hz, "gain": self.gain, "source": self.source.value}


@dataclass(frozen=True)
class LiveSthPeak:
    """The live STH's peak in its last window (the node's ``occupant/sth/peak``): largest |H1| over the coherent
    bins of the band, and the mean coherence over the band."""

    frequency_hz: float
    gain: float
    mean_coherence: float | None

    @classmethod
    def read(cls, block: Reader) -> LiveSthPeak:
        """From a report's ``sth_peak`` block."""
        return cls(block.required_number("frequency_hz"), block.required_number("gain"),
                   block.number("mean_coherence"))

    def to_dict(self) -> dict[str, JsonValue]:
        """The report's ``sth_peak`` block."""
        return {"frequency_hz": self.frequency_hz, "gain": self.gain, "mean_coherence": self.mean_coherence}


@dataclass(frozen=True)
class WholeRecordSth:
    """The peak of the whole-record STH (H1 over every Welch segment; the comfort module's peak rule: largest
    |H1| over the coherent, excited bins of the band), its coherence, the segments averaged and the method."""

    frequency_hz: float
    gain: float
    coherence: float | None
    segments: int | None
    method: str | None

    @classmethod
    def read(cls, block: Reader) -> WholeRecordSth:
        """From a report's ``sth_peak_whole_record`` block."""
        return cls(block.required_number("frequency_hz"), block.required_number("gain"), block.number("coherence"),
                   block.integer("segments"), block.text("method"))

    def to_dict(self) -> dict[str, JsonValue]:
        """The report's ``sth_peak_whole_record`` block."""
        return {"frequency_hz": self.frequency_hz, "gain": self.gain, "coherence": self.coherence,
                "segments": self.segments, "method": self.method}


@dataclass(frozen=True)
class BagClaims:
    """What the bag's own description (metadata.yaml or the MCAP summary) lists, beside what was read."""

    source: str
    messages: int | None  # of the topic
    duration_s: float | None  # of the bag

    def differs(self, samples: int, duration_s: float) -> bool:
        """Whether the claims differ from what was read (a salvaged or truncated bag)."""
        return self.messages is not None and (self.messages != samples
                                              or abs((self.duration_s or 0.0) - duration_s) >= 0.5)


@dataclass(frozen=True)
class OccupantProvenance:
    """The occupant file a run used (resolved), its SHA-256 and the occupant's name."""

    file: str
    sha256: str
    name: str


@dataclass(frozen=True)
class Provenance:
    """Where a report's numbers came from: the package version, occupant, pipeline settings (the node's
    parameters by name), the command's options, the input file and the tool."""

    version: str | None
    occupant: OccupantProvenance | None
    settings: JsonObject
    options: JsonObject
    input_file: str | None
    tool: str | None

    def to_dict(self) -> dict[str, JsonValue]:
        """The report's ``provenance`` block."""
        occupant = None if self.occupant is None else dataclasses.asdict(self.occupant)
        return {"package": "seated_occupant", "version": self.version, "occupant": occupant,
                "settings": dict(self.settings), "options": dict(self.options), "input_file": self.input_file,
                "tool": self.tool}


@dataclass(frozen=True)
class RecordingMetadata:
    """What a recording's bag carries about the drive (custom_data), where it does: the fleet table's columns."""

    road_class: str | None
    speed_mps: float | None


@dataclass(frozen=True)
class ProcessReport:
    """One processed recording (see the module docstring for the JSON layout and the field meanings)."""

    file: str | None
    topic: str | None
    msgtype: str | None
    output_bag: str | None
    samples: int
    duration_s: float
    grid_rate_hz: float
    claims: BagClaims | None
    processing_s: float | None
    input: Mapping[str, int]
    accounting: Accounting
    damage: tuple[str, ...]
    sensor: str
    locations: Mapping[str, LocationReport]
    live_sth_peak: LiveSthPeak | None
    messages_written: Mapping[str, int]
    provenance: Provenance | None
    whole_record_sth: WholeRecordSth | None = None
    whole_record_sth_missing: str | None = None  # why there is no whole-record STH peak
    plots: tuple[str, ...] | None = None
    recording_metadata: RecordingMetadata | None = None  # added by the fleet; not in report.json
    sensors_not_used: tuple[str, ...] = ()  # standard sensor topics present but not processed
    sensors: Mapping[str, JsonValue] = dataclasses.field(default_factory=dict)  # the extra sensors read
    measured: JsonObject = dataclasses.field(default_factory=dict)  # the measured-motion blocks (MEASURED_KEYS)
    model_check: JsonObject | None = None  # the measured head against the model (offline/model_check_report.py)

    def sth_peak(self) -> SthPeak | None:
        """The recording's STH peak: the whole-record estimate's where there is one (every segment of the
        recording averaged: the record the report describes), else the live estimate's last window (the
        last sth_window_s only), else None."""
        if self.whole_record_sth is not None:
            return SthPeak(self.whole_record_sth.frequency_hz, self.whole_record_sth.gain,
                           SthPeakSource.WHOLE_RECORD)
        if self.live_sth_peak is not None:
            return SthPeak(self.live_sth_peak.frequency_hz, self.live_sth_peak.gain, SthPeakSource.LIVE_WINDOW)
        return None

    def dropped(self) -> Dropped:
        """The samples dropped, by reason (the ``dropped_*`` counts of ``input``)."""
        return Dropped.from_counts(self.input)

    def sensor_location(self) -> LocationReport | None:
        """The location of the sensor (``floor`` or ``seat``), where it was assessed."""
        return self.locations.get(self.sensor)

    def sensors_note(self) -> str | None:
        """One line saying which topics were read as which sensor, and which standard sensor topics were not
        (None where the bag holds no more than the one read)."""
        if not self.sensors_not_used and not self.sensors:
            return None
        floor = " (the floor)" if self.topic == "/imu" else ""
        read = [f"{entry['topic']} ({name})" for name, entry in self.sensors.items() if isinstance(entry, dict)]
        line = f"{self.file}: read {self.topic}{floor}" + "".join(f", {r}" for r in read)
        unused = ", ".join(self.sensors_not_used)
        return line + (f"; sensors present but not processed: {unused}" if unused else "")

    def measured_value(self, *path: str) -> float | None:
        """A number of the measured blocks by its JSON path, e.g. ``("seat_factor", "cumulative", "z",
        "seat_factor")``; None where the report does not have it."""
        value: object = self.measured
        for key in path:
            value = value.get(key) if isinstance(value, dict) else None
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None

    def total_value(self) -> float | None:
        """The sensor location's ISO 2631-1 total value a_v (m/s^2), or None where it has none."""
        location = self.sensor_location()
        return None if location is None else location.total_value

    # ---- JSON -----------------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, JsonValue]:
        """The report as JSON values, in report.json's layout and order."""
        claims = self.claims
        out: dict[str, JsonValue] = {
            "file": self.file, "topic": self.topic, "type": self.msgtype, "output_bag": self.output_bag,
            "samples": self.samples, "duration_s": self.duration_s, "grid_rate_hz": self.grid_rate_hz,
            "bag_claims": None if claims is None else {"source": claims.source, "messages": claims.messages,
                                                       "duration_s": claims.duration_s, "note": _CLAIMS_NOTE},
            "processing_s": self.processing_s, "input": dict(self.input), "accounting": self.accounting.to_dict(),
            "input_handling": _INPUT_HANDLING, "damage": list(self.damage), "sensor": self.sensor,
            "locations": {name: location.entry for name, location in self.locations.items()},
            "sth_peak": None if self.live_sth_peak is None else self.live_sth_peak.to_dict(),
            "messages_written": dict(self.messages_written),
            "provenance": None if self.provenance is None else self.provenance.to_dict(),
        }
        if self.whole_record_sth is not None:
            out["sth_peak_whole_record"] = self.whole_record_sth.to_dict()
        elif self.whole_record_sth_missing is not None:
            out["sth_whole_record_missing"] = self.whole_record_sth_missing
        out.update(self.measured)  # overall_comfort, seat_factor, measured_transmissibility (offline.measured_report)
        if self.plots is not None:
            out["plots"] = list(self.plots)
        if self.sensors:
            out["sensors"] = dict(self.sensors)
        if self.sensors_not_used:
            out["sensors_not_used"] = {"topics": list(self.sensors_not_used), "note": SENSORS_NOT_USED_NOTE}
        if self.model_check is not None:
            out["model_check"] = dict(self.model_check)
        if self.recording_metadata is not None:
            out["recording_metadata"] = dataclasses.asdict(self.recording_metadata)
        return out

    def to_json(self) -> str:
        """report.json's text: the report indented by 2, with a final newline."""
        return json.dumps(self.to_dict(), indent=2) + "\n"

    @classmethod
    def from_json(cls, document: str | bytes | Mapping[str, object], *, source: str = "report") -> ProcessReport:
        """A report from report.json's text (or its parsed object); ``source`` names it in errors.

        What was measured (``samples``, ``duration_s``, ``grid_rate_hz``, ``sensor``, ``accounting``,
        ``locations``) must be there; the context blocks are read where present (None or empty where not).
        A value of the wrong type raises ReportFormatError naming ``source`` and its JSON path.
        """
        if isinstance(document, (str, bytes)):
            try:
                document = json.loads(document)
            except ValueError as error:
                raise ReportFormatError(f"{source}: not JSON ({error})") from None
        top = Reader(document, source=source)
        sensor = top.text("sensor")
        if sensor is None:
            raise top.missing("sensor")
        if not top.has("locations"):
            raise top.missing("locations")
        counts = top.require("accounting")
        claims, live, whole = top.child("bag_claims"), top.child("sth_peak"), top.child("sth_peak_whole_record")
        metadata = top.child("recording_metadata")
        return cls(
            file=top.text("file"), topic=top.text("topic"), msgtype=top.text("type"),
            output_bag=top.text("output_bag"), samples=top.required_integer("samples"),
            duration_s=top.required_number("duration_s"), grid_rate_hz=top.required_number("grid_rate_hz"),
            claims=None if claims is None else BagClaims(claims.text("source") or "", claims.integer("messages"),
                                                         claims.number("duration_s")),
            processing_s=top.number("processing_s"), input=top.counts("input"),
            accounting=Accounting.read(counts),
            damage=top.texts("damage"), sensor=sensor,
            locations={name: LocationReport.read(name, entry) for name, entry in top.children("locations").items()},
            live_sth_peak=None if live is None else LiveSthPeak.read(live),
            messages_written=top.counts("messages_written"), provenance=_provenance(top.child("provenance")),
            whole_record_sth=None if whole is None else WholeRecordSth.read(whole),
            whole_record_sth_missing=top.text("sth_whole_record_missing"),
            plots=top.texts("plots") if top.has("plots") else None,
            sensors_not_used=unused.texts("topics") if (unused := top.child("sensors_not_used")) is not None else (),
            sensors=top.document("sensors"),
            measured={key: top.document(key) for key in MEASURED_KEYS if top.has(key)},
            model_check=top.document("model_check") if top.child("model_check") is not None else None,
            recording_metadata=None if metadata is None else RecordingMetadata(metadata.text("road_class"),
                                                                               metadata.number("speed_mps")))

    @classmethod
    def read(cls, path: str | Path) -> ProcessReport:
        """The report in the file ``path`` (report.json); ReportFormatError naming the file if it is not one."""
        try:
            text = Path(path).read_bytes()
        except OSError as error:
            raise ReportFormatError(f"{path}: cannot read the report ({error.strerror or error})") from None
        return cls.from_json(text, source=str(path))

    # ---- from a run -----------------------------------------------------------------------------------

    @classmethod
    def from_result(cls, result: ProcessResult, *, options: JsonObject, tool: str,
                    output_dir: Path | None = None, plots: tuple[str, ...] | None = None) -> ProcessReport:
        """The report of one run of the pipeline over a bag.

        ``options``: the command's options (provenance); ``tool``: the command; ``output_dir``: the folder the
        output bag ends up in (its path is reported there); ``plots``: the plot files written, if any.
        """
        counts = result.status.counts()
        daily_exposure_s = result.settings.daily_exposure_h * 3600.0
        spinal = result.spinal
        locations = {name: LocationReport.of(name, {**entry, **(spinal_entry(name, spinal.fft, spinal.recursive,
                                                                             spinal.refusal)
                                                                if spinal is not None and name == spinal.location
                                                                else {})})
                     for name, metrics in (result.metrics or {}).items()
                     if (entry := _location_entry(name, metrics, daily_exposure_s)) is not None}
        locations.update({name: LocationReport.of(name, entry) for name, entry in result.measured_locations.items()})
        sth = result.sth_whole_record
        peak = None if sth is None else sth.peak()
        whole, missing = None, None
        if sth is not None and peak is not None:
            s = sth.settings
            whole = WholeRecordSth(peak.frequency_hz, peak.gain, peak.coherence, sth.n_averages,
                                   f"H1, {s.window.value.capitalize()}, {s.overlap * 100:g} % overlap, floor z to head "
                                   "vertical")
        elif result.settings.model_driven:
            s, segment_s = result.settings.sth_settings(), 1 / result.settings.sth_resolution_hz
            missing = (f"no whole-record STH (and no sth.png / weighted_spectra.png): {result.duration_s:.1f} s of "
                       f"input give fewer than {s.min_averages} Welch segments of {segment_s:g} s at "
                       f"{s.overlap * 100:g} % overlap" if sth is None else
                       "no whole-record STH peak: no coherent, excited bin in the STH band")
        live = result.sth_peak
        output_bag = None
        if result.output_bag is not None:
            output_bag = str((output_dir if output_dir is not None else Path()) / result.output_bag.name)
        claimed = result.claimed
        return cls(
            file=str(result.bag), topic=result.topic, msgtype=result.msgtype, output_bag=output_bag,
            samples=result.samples, duration_s=result.duration_s, grid_rate_hz=result.sample_rate_hz,
            claims=BagClaims(str(claimed.get("source", "")), claimed.get("messages"), claimed.get("bag_duration_s")),
            processing_s=result.elapsed_s, input=counts,
            accounting=Accounting.of(counts, result.status.interruptions.listed, result.start_ns),
            damage=tuple(result.problems), sensor="floor" if result.settings.model_driven else "seat",
            locations=locations,
            live_sth_peak=None if live is None else LiveSthPeak(live.frequency_hz, live.gain, live.mean_coherence),
            messages_written=dict(result.messages_written),
            provenance=Provenance(version=__version__, occupant=OccupantProvenance(**result.occupant),
                                  settings=dataclasses.asdict(result.settings), options=options,
                                  input_file=str(result.bag.resolve()), tool=tool),
            whole_record_sth=whole, whole_record_sth_missing=missing, plots=plots,
            sensors_not_used=result.sensors_not_used, sensors=dict(result.sensors), measured=result.measured_blocks)


def _provenance(block: Reader | None) -> Provenance | None:
    if block is None:
        return None
    occupant = block.child("occupant")
    return Provenance(
        version=block.text("version"),
        occupant=None if occupant is None else OccupantProvenance(
            occupant.text("file") or "", occupant.text("sha256") or "", occupant.text("name") or ""),
        settings=block.document("settings"), options=block.document("options"), input_file=block.text("input_file"),
        tool=block.text("tool"))


def _location_entry(name: str, metrics: LocationMetrics, daily_exposure_s: float) -> dict[str, JsonValue] | None:
    """One location's entry: ``measured_s`` (the time covered at the location) and the comfort command's
    assessment of the pipeline's metrics there (``RecordAssessment.as_dict``); None where nothing was measured."""
    from seated_occupant.comfort.assessment import Axis, MeasurementLocation, assess_metrics

    if not metrics.axes:
        return None
    assessment = assess_metrics({Axis(a): m for a, m in metrics.axes.items()},
                                location=MeasurementLocation[_LOCATIONS[name]],
                                motion_sickness=metrics.motion_sickness, exposure_s=daily_exposure_s)
    return {"measured_s": metrics.exposure_s, **assessment.as_dict()}
