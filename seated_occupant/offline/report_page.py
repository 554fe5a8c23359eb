"""A processed recording's ``report.html``: one self-contained page to open in a browser, beside report.json.

One source: every number and verdict on the page is read from the :class:`~.report.ProcessReport`'s JSON
document (what report.json holds, :meth:`~.report.ProcessReport.to_dict`) and carries ``data-key``, its
path there (``locations.floor.health.a8.value``), so a test compares the page with report.json. The
curves come from the :class:`~.bag_process.ProcessResult` of the same run, through the functions that
draw the PNG plots (:func:`~.plots.sth_curves`, :func:`~.plots.weighted_spectra`, the envelopes and the
running r.m.s. as the pipeline kept them), so the page and the PNGs cannot show different curves.

The page, top to bottom: the ISO 2631-1 comfort and health verdicts at the sensor location (colour and
words); per location its metrics per axis with weightings and k factors; the time histories (min/max
envelopes of 2000 bins and the running r.m.s., zoomed together: a 10 h recording's page is no larger than a
1 h one's); the whole-record STH with its coherence and the linear model's curve, and the Wk-weighted
spectra; the input accounting (dropped samples, gaps, restarts, what the bag claims, any damage); the
recording, its output files and the provenance. ``process`` writes it with the plots (``--no-plots``
leaves out both).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.htmlpage import (
    Axis,
    Band,
    Block,
    Cell,
    Column,
    Facts,
    Line,
    Link,
    Mark,
    Notes,
    Notice,
    Page,
    Paragraph,
    Plot,
    Provenance,
    Row,
    Scale,
    Section,
    Spans,
    Table,
    Tone,
    Value,
    Verdict,
    format_number,
    join_key,
    min_max_envelope,
    time_history,
)
from seated_occupant.offline.plots import sth_curves, weighted_spectra
from seated_occupant.offline.spinal_report import spinal_facts
from seated_occupant.offline.verdicts import verdict_tone

if TYPE_CHECKING:
    from seated_occupant.offline.bag_process import ProcessResult
    from seated_occupant.offline.report import ProcessReport

__all__ = ["ENVELOPE_BINS", "PSD_DECADES", "RUNNING_RMS_MAX_POINTS", "SPECTRUM_HIGH_HZ", "recording_page",
           "write_report_page"]

#: Bins of a running r.m.s. drawn as min/max bands; below RUNNING_RMS_MAX_POINTS values (1.1 h at the
#: default metrics period of 0.1 s) every value is drawn as a line.
ENVELOPE_BINS = 2000
RUNNING_RMS_MAX_POINTS = 40_000
SPECTRUM_HIGH_HZ = 100.0  # the upper band limit of ISO 2631-1's frequency weightings
PSD_DECADES = 8  # the weighted spectra's y axis: this many decades below their highest value

_METRICS = {"rms": "a_w (weighted r.m.s.)", "mtvv": "MTVV", "vdv": "VDV", "peak": "weighted peak",
            "crest_factor": "crest factor", "mtvv_ratio": "MTVV / a_w", "vdv_ratio": "VDV / (a_w T^1/4)",
            "unweighted_mean": "mean, unweighted", "unweighted_rms": "r.m.s., unweighted",
            "unweighted_rms_about_mean": "r.m.s. about the mean, unweighted", "unweighted_peak": "peak, unweighted"}
_SIGNALS = {"floor": "z as read (an IMU's specific force: gravity included)",
            "head": "head vertical acceleration (model)", "trunk": "trunk vertical acceleration (model)"}
_ACCELERATION = Axis("acceleration", "m/s^2")
_TIME = "time from the bag start"
# The input's gaps and restarts (accounting.interruptions.listed[].kind): words and the colour they are marked in.
_INTERRUPTIONS = {"gap_bridged": ("gap bridged", "#8c564b"), "gap_restart": ("restart after a gap", "#d62728"),
                  "backward_restart": ("restart: stamps went back", "#9467bd"),
                  "divergence_restart": ("restart: the model diverged", "#e377c2")}
Document = Mapping[str, Any]


def _value(document: Document, *path: str | int, unit: str = "", digits: int | None = 3) -> Value:
    node: Any = document
    for part in path:
        node = node[part]
    return Value(node, join_key(*path), unit=unit, digits=digits)


def _verdict(zone: str | None, *path: str | int) -> Verdict:
    if zone is None:  # no finite value to judge: no verdict, and none claimed
        return Verdict(Tone.NEUTRAL, "not assessed (no finite value)")
    return Verdict(verdict_tone(zone), zone, join_key(*path))


def _verdicts(document: Document, name: str) -> list[Block]:
    """The comfort and health verdicts of a location that has them (the sensor location)."""
    entry = document["locations"][name]
    where = ("locations", name)
    rows: list[Row] = []
    comfort = entry.get("comfort")
    if comfort is not None:
        total = _value(document, *where, "comfort", "total_value", "value", unit="m/s^2")
        reactions = comfort["reactions"] or [None]
        for i, reaction in enumerate(reactions):
            rows.append(Row(["comfort: total value a_v, ISO 2631-1 C.2.3" if i == 0 else "or",
                             total if i == 0 else None, _verdict(reaction, *where, "comfort", "reactions", i)]))
    health = entry.get("health")
    facts: list[tuple[str, Cell]] = []
    if health is not None:
        h = (*where, "health")
        rows += [Row(["health: A(8), EU 2002/44/EC", _value(document, *h, "a8", "value", unit="m/s^2"),
                      _verdict(health["a8_eu_2002_44"], *h, "a8_eu_2002_44")]),
                 Row(["health: daily VDV, EU 2002/44/EC", _value(document, *h, "daily_vdv", "value", unit="m/s^1.75"),
                      _verdict(health["vdv_eu_2002_44"], *h, "vdv_eu_2002_44")]),
                 Row(["health: k a_w of the governing axis, ISO 2631-1 Annex B",
                      _value(document, *h, "k_weighted_rms", health["governing_axis"], "value", unit="m/s^2"),
                      _verdict(health["iso_caution_zone_rms"]["zone"], *h, "iso_caution_zone_rms", "zone")]),
                 Row(["health: daily VDV, ISO 2631-1 Annex B", _value(document, *h, "daily_vdv", "value",
                                                                       unit="m/s^1.75"),
                      _verdict(health["iso_caution_zone_vdv"]["zone"], *h, "iso_caution_zone_vdv", "zone")])]
        facts += [("daily exposure", _value(document, *h, "exposure_h", unit="h")),
                  ("governing axis (r.m.s.)", _value(document, *h, "governing_axis")),
                  ("governing axis (VDV)", _value(document, *h, "daily_vdv_axis"))]
        for which in ("rms", "vdv"):
            zone = (*h, f"iso_caution_zone_{which}")
            unit = health[zone[-1]]["unit"]
            facts += [(f"Annex B caution zone ({which}) from", _value(document, *zone, "bounds", 0, unit=unit)),
                      (f"Annex B caution zone ({which}) to", _value(document, *zone, "bounds", 1, unit=unit))]
    if not rows:
        return []
    return [Table(["assessment", "value", "verdict"], rows, caption=f"{name} ({entry['location']})"),
            Facts(facts)]


def _metrics(document: Document, name: str) -> list[Block]:
    """A location's metrics per axis (weighting, every metric, k factors) and its location-wide values."""
    entry = document["locations"][name]
    where = ("locations", name)
    axes = list(entry["axes"])
    rows: list[Row] = [Row(["weighting", *(_value(document, *where, "axes", a, "weighting") for a in axes)])]
    metrics = list(dict.fromkeys(m for a in axes for m in entry["axes"][a]["metrics"]))
    for metric in metrics:
        cells: list[Cell] = [_METRICS.get(metric, metric)]
        for a in axes:
            item = entry["axes"][a]["metrics"].get(metric)
            cells.append(None if item is None else _value(document, *where, "axes", a, "metrics", metric, "value",
                                                          unit="" if item["unit"] == "1" else item["unit"]))
        rows.append(Row(cells))
    for block, label in (("total_value", "k, comfort (total value)"), ("health", "k, health")):
        if block in entry:
            rows.append(Row([label, *(_value(document, *where, block, "k", a) if a in entry[block]["k"] else None
                                      for a in axes)]))
    if "health" in entry:
        rows.append(Row(["k a_w, health", *(_value(document, *where, "health", "k_weighted_rms", a, "value",
                                                   unit="m/s^2") for a in axes)]))
    facts: list[tuple[str, Cell]] = [("measured", _value(document, *where, "measured_s", unit="s")),
                                     ("running r.m.s.", _value(document, *where, "running_rms"))]
    if "total_value" in entry:
        facts.append(("total value a_v", _value(document, *where, "total_value", "value", unit="m/s^2")))
    if "weighted_rss" in entry:
        facts += [("root-sum-square of the weighted axes", _value(document, *where, "weighted_rss", "value",
                                                                  unit="m/s^2")),
                  ("not an ISO total value", _value(document, *where, "weighted_rss", "reason"))]
    if "motion_sickness" in entry:
        facts.append(("MSDV z (Wf)", _value(document, *where, "motion_sickness", "msdv", "value", unit="m/s^1.5")))
    dose = entry.get("spinal_dose")
    if isinstance(dose, Mapping) and "D_z" in dose:  # ISO 2631-5, where an entry carries it
        facts += [(label, _value(document, *where, "spinal_dose", *path, unit=unit))
                  for label, path, unit in spinal_facts(dose)]
    return [Table(["metric", *axes], rows, caption=f"{name} ({entry['location']}): metrics per axis"),
            Facts(facts), Notes(entry["notes"])]


def _running_rms(result: ProcessResult, spans: list[Spans]) -> list[Block]:
    """The running r.m.s. of every location: each value as a line up to RUNNING_RMS_MAX_POINTS, else min/max
    bands of ENVELOPE_BINS bins (a 10 h record's page is no larger than a 1 h one's)."""
    series = sorted(result.running_rms.items())
    if not series or series[0][1][0].size == 0:
        return [Paragraph("No running r.m.s. was published: the record is shorter than one metrics period.")]
    groups: dict[bytes, tuple[np.ndarray, list[tuple[str, np.ndarray]]]] = {}
    for name, (stamps, values) in series:  # the locations share their stamps (one comfort snapshot for all)
        groups.setdefault(stamps.tobytes(), (stamps, []))[1].append((name, values))
    blocks: list[Block] = []
    for times, located in groups.values():
        title = "running r.m.s. (Wk), " + ", ".join(n for n, _ in located)
        if times.size <= RUNNING_RMS_MAX_POINTS:
            blocks.append(time_history(title, times, [Line(f"{n} z", v) for n, v in located], _ACCELERATION,
                                       time_label=_TIME, spans=spans))
            continue
        bands = [(n, min_max_envelope(times, v, ENVELOPE_BINS)) for n, v in located]
        blocks.append(time_history(title, bands[0][1][0], [Band(f"{n} z", b[1], b[2]) for n, b in bands],
                                   _ACCELERATION, caption=f"min/max of {times.size} values in {ENVELOPE_BINS} bins",
                                   time_label=_TIME, spans=spans))
    return blocks


def _interruption_text(item: Mapping[str, Any]) -> str:
    """What the hover text says of one listed gap or restart."""
    at, length = format_number(item["t_s"], 6), item["length_s"]
    if length is None:
        return f"{_INTERRUPTIONS[item['kind']][0]} at {at} s"
    if length < 0:
        return f"{_INTERRUPTIONS[item['kind']][0]} at {at} s (back by {format_number(-length)} s)"
    return f"{_INTERRUPTIONS[item['kind']][0]} of {format_number(length)} s, ending at {at} s"


def _interruption_spans(document: Document) -> list[Spans]:
    """The listed gaps and restarts of report.json as spans on the time axis, one legend entry per kind: a gap
    from its start to the sample after it, a restart back in time or after a divergence as a line."""
    listed = document["accounting"]["interruptions"]["listed"]
    spans = []
    for kind, (label, colour) in _INTERRUPTIONS.items():
        items = [i for i in listed if i["kind"] == kind]
        if items:
            ends = [i["t_s"] for i in items]
            starts = [i["t_s"] - max(0.0, i["length_s"] or 0.0) for i in items]
            spans.append(Spans(label, starts, ends, [_interruption_text(i) for i in items], colour=colour))
    return spans


def _time_histories(result: ProcessResult, document: Document) -> list[Block]:
    spans = _interruption_spans(document)
    blocks: list[Block] = []
    for name, (t, low, high) in result.envelopes.items():
        if t.size == 0:
            blocks.append(Paragraph(f"{name}: no sample to draw."))
            continue
        blocks.append(time_history(f"{name}: {_SIGNALS.get(name, name)}", t, [Band(f"{name} z", low, high)],
                                   _ACCELERATION, caption=f"min/max envelope in {t.size} time bins",
                                   time_label=_TIME, spans=spans))
    return [*blocks, *_running_rms(result, spans)]


def _transmissibility(document: Document, result: ProcessResult) -> list[Block]:
    sth, spectra = sth_curves(result), weighted_spectra(result)
    if sth is None or spectra is None:
        missing = document.get("sth_whole_record_missing")
        return [Facts([("whole-record STH", Value(missing, "sth_whole_record_missing") if missing else
                        "none (the sensor is not the seat floor)")])]
    f = sth.frequencies_hz
    series: list[Line | Band] = [Line(f"H1 estimate ({sth.segments} segments)", sth.gain)]
    if sth.model_frequencies_hz is not None and sth.model_gain is not None and sth.model_frequencies_hz.size:
        model_f, model_gain = sth.model_frequencies_hz, sth.model_gain
        same = model_f.shape == f.shape and np.allclose(model_f, f)
        series.append(Line("linear model", model_gain if same else np.interp(f, model_f, model_gain, left=np.nan,
                                                                             right=np.nan), dashed=True))
    series.append(Line("coherence", sth.coherence, right_axis=True))
    marks = [Mark(result.settings.sth_coherence_threshold, "coherence threshold", right_axis=True)]
    whole = document.get("sth_peak_whole_record")
    if whole is not None:
        marks.append(Mark(whole["frequency_hz"], "peak", on_x=True, colour="#b22222"))
    plot = Plot("seat-to-head transmissibility over the whole record", f, series, Axis("frequency", "Hz", Scale.LOG),
                Axis("|STH| head / floor", scale=Scale.LOG), y2_axis=Axis("coherence", limits=(0.0, 1.05)),
                marks=marks, caption="floor z to the model's head vertical acceleration")
    facts: list[tuple[str, Cell]] = []
    if whole is not None:
        facts += [(f"whole record: {label}", _value(document, "sth_peak_whole_record", key, unit=unit))
                  for key, label, unit in (("frequency_hz", "peak frequency", "Hz"), ("gain", "peak gain", ""),
                                           ("coherence", "coherence at the peak", ""),
                                           ("segments", "segments averaged", ""), ("method", "method", ""))]
    if document.get("sth_peak") is not None:
        facts += [(f"live, last window: {label}", _value(document, "sth_peak", key, unit=unit))
                  for key, label, unit in (("frequency_hz", "peak frequency", "Hz"), ("gain", "peak gain", ""),
                                           ("mean_coherence", "mean coherence in the band", ""))]
    # Up to Wk's band limit, and PSD_DECADES below the highest value: near Nyquist an anti-aliasing filter
    # leaves values 30 decades down, and a log axis over 30 decades takes uPlot some 30 s to draw.
    shown = spectra.frequencies_hz <= SPECTRUM_HIGH_HZ
    highest = float(max(np.max(spectra.floor[shown]), np.max(spectra.head[shown])))
    limits = (highest * 10.0**-PSD_DECADES, highest * 2.0) if np.isfinite(highest) and highest > 0 else None
    spectrum = Plot("frequency-weighted acceleration spectra (Wk)", spectra.frequencies_hz[shown],
                    [Line("floor z", spectra.floor[shown]), Line("head vertical", spectra.head[shown])],
                    Axis("frequency", "Hz", Scale.LOG), Axis("weighted PSD", "(m/s^2)^2/Hz", Scale.LOG, limits=limits),
                    caption="up to Wk's band limit of 100 Hz")
    return [plot, Facts(facts), spectrum]


def _interruptions(document: Document) -> list[Block]:
    """The listed gaps and restarts as a table (sortable, paged), and how many there were in all."""
    block = document["accounting"]["interruptions"]
    where = ("accounting", "interruptions")
    listed = len(block["listed"])
    facts: list[tuple[str, Cell]] = [("gaps and restarts", _value(document, *where, "total")),
                                     ("listed at most", _value(document, *where, "listed_max"))]
    if not listed:
        return [Facts(facts, title="Gaps and restarts")]
    tone = {"gap_bridged": Tone.NEUTRAL}  # the model ran on; a restart is a caution
    rows = [Row([Verdict(tone.get(item["kind"], Tone.CAUTION), _INTERRUPTIONS[item["kind"]][0]),
                 _value(document, *where, "listed", i, "t_s", digits=6),
                 _value(document, *where, "listed", i, "length_s"),
                 _value(document, *where, "listed", i, "stamp_ns", digits=None)])
            for i, item in enumerate(block["listed"])]
    return [Facts(facts, title="Gaps and restarts"),
            Table(["what", Column("time from the bag start", "s"), Column("length (back: negative)", "s"),
                   Column("stamp of the sample after it", "ns")], rows,
                  caption="the gaps and restarts, marked on the time histories", interactive=True)]


def _input(document: Document) -> list[Block]:
    blocks: list[Block] = []
    counts = {k: v for k, v in document["accounting"].items() if k != "interruptions"}
    if any(counts.values()):
        blocks.append(Notice(Tone.CAUTION, "Not every sample went through as recorded: see the counts below."))
    blocks.append(Facts([(k.replace("_", " "), _value(document, "accounting", k)) for k in counts],
                        title="Accounting"))
    blocks += _interruptions(document)
    blocks.append(Table(["count", "samples or events"], [[k.replace("_", " "), _value(document, "input", k)]
                                                          for k in document["input"]], caption="every input count"))
    if document["damage"]:
        blocks.append(Notice(Tone.BAD, "The bag is damaged: it was read as far as it could be (--salvage)."))
        blocks.append(Facts([("lost", _value(document, "damage", i)) for i in range(len(document["damage"]))]))
    claims = document.get("bag_claims")
    if claims is not None:
        blocks.append(Facts([(label, _value(document, "bag_claims", k, unit=unit)) for k, label, unit in
                             (("source", "from", ""), ("messages", "messages of the topic", ""),
                              ("duration_s", "duration of the bag", "s"), ("note", "note", ""))],
                            title="What the bag says of itself"))
    blocks.append(Facts([("input handling", _value(document, "input_handling"))]))
    return blocks


def _recording(document: Document) -> list[Block]:
    facts: list[tuple[str, Cell]] = [
        (label, _value(document, k, unit=unit)) for k, label, unit in (
            ("file", "bag", ""), ("topic", "topic", ""), ("type", "type", ""), ("samples", "samples read", ""),
            ("duration_s", "duration read", "s"), ("grid_rate_hz", "grid rate", "Hz"), ("sensor", "sensor at", ""),
            ("output_bag", "output bag", ""), ("processing_s", "processing time", "s"))]
    facts += [("PNG plot", Link(Path(p).name, Path(p).name)) for p in document.get("plots") or ()]
    written = [[topic, _value(document, "messages_written", topic)] for topic in document["messages_written"]]
    blocks: list[Block] = [Facts(facts), Table(["topic", "messages written"], written, caption="the output bag")]
    if document.get("provenance") is not None:
        blocks.append(Provenance(document["provenance"]))
    return blocks


def recording_page(report: ProcessReport, result: ProcessResult) -> Page:
    """The report page of one recording: numbers from ``report`` (its JSON), curves from ``result``."""
    document: Document = report.to_dict()
    locations = sorted(document["locations"], key=lambda n: n != document["sensor"])  # the sensor's first
    verdicts = [b for n in locations for b in _verdicts(document, n)]
    name = Path(report.file).name if report.file else "recording"
    return Page(f"Ride comfort: {name}", [
        Section("Verdicts", verdicts or [Paragraph("No location of this recording has an ISO 2631-1 verdict.")],
                anchor="verdicts"),
        Section("Metrics per location", [b for n in locations for b in _metrics(document, n)], anchor="metrics"),
        Section("Time histories", _time_histories(result, document), anchor="time"),
        Section("Transmissibility and spectra", _transmissibility(document, result), anchor="sth"),
        Section("Input accounting", _input(document), anchor="input"),
        Section("Recording and provenance", _recording(document), anchor="provenance"),
    ], subtitle="seated_occupant process: the numbers of report.json beside this page; the curves of the same run "
                "as the PNG plots. Drag over a plot to zoom, double-click to zoom out.")


def write_report_page(report: ProcessReport, result: ProcessResult, path: Path) -> Path:
    """Write :func:`recording_page` to ``path`` (refusing a file this package did not write); the path."""
    return recording_page(report, result).write(path)
