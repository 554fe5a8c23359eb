"""Demo pages from synthetic data, at the sizes of the real reports: the htmlpage tests and benchmark.

Test code, loaded by path (test/htmlpage/conftest.py's `demo` fixture, benchmarks/bench_html.py): the
package ships no demo.

- :func:`recording_signals` and :func:`recording_page`: a page shaped like one recording's report (1 h at
  1 kHz by default): a metrics table with verdicts, three min/max envelopes of 2000 bins, running r.m.s.
  every 0.1 s (as min/max bands beyond 40 000 values), the STH with its coherence and a model curve,
  weighted spectra, input accounting and provenance; :func:`exposure_page`: a sheet for one A4 page;
- :func:`fleet_document` and :func:`fleet_page`: a page shaped like a fleet report: a sortable, filterable
  table of N recordings (1000 by default) linking to each recording's report, and the distribution of A(8)
  against the EU action and limit values.

Each page comes with the JSON document its ``data-key`` paths refer to, built first, the page from it (as
the real reports do: one source). The numbers are made up (unweighted statistics of random signals);
only their amount and layout are real.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.comfort.assessment import EU_A8_ACTION, EU_A8_LIMIT, REFERENCE_DURATION_S, ExposureZone
from seated_occupant.htmlpage import (
    Axis,
    Band,
    Column,
    Facts,
    Line,
    Link,
    Mark,
    Notice,
    Page,
    Plot,
    PrintLayout,
    Provenance,
    Row,
    Scale,
    Section,
    Table,
    Tone,
    Value,
    Verdict,
    distribution_plot,
    join_key,
    min_max_envelope,
    time_history,
)

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = ["RecordingSignals", "exposure_page", "fleet_document", "fleet_page", "recording_page",
           "recording_signals"]

LOCATIONS = ("floor", "head", "trunk")
ENVELOPE_BINS = 2000
RUNNING_RMS_STEP_S = 0.1
RUNNING_RMS_MAX_POINTS = 40_000
SPECTRUM_BINS = 2048
TONE_OF_ZONE = {ExposureZone.BELOW_ACTION: Tone.GOOD, ExposureZone.ABOVE_ACTION: Tone.CAUTION,
                ExposureZone.ABOVE_LIMIT: Tone.BAD}


@dataclass(frozen=True, eq=False)
class RecordingSignals:
    """What a recording's report plots, already decimated (as ``process`` keeps it), and its document."""

    envelopes: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]
    running_rms_t: NDArray[np.float64]
    running_rms: dict[str, NDArray[np.float64]]
    frequencies_hz: NDArray[np.float64]
    sth: NDArray[np.float64]
    sth_model: NDArray[np.float64]
    coherence: NDArray[np.float64]
    spectra: dict[str, NDArray[np.float64]]
    document: dict[str, Any]


def recording_signals(duration_s: float = 3600.0, rate_hz: float = 1000.0, seed: int = 21) -> RecordingSignals:
    """What a recording of ``duration_s`` at ``rate_hz`` plots, and its report document.

    Drawn directly at the decimated sizes (the tests check min_max_envelope on raw samples themselves):
    Gaussian vibration of 0.7 m/s^2 r.m.s. with a few 9 m/s^2 shocks; per envelope bin of n samples the
    extremes of n normal samples; head and trunk are the floor scaled.
    """
    rng = np.random.default_rng(seed)
    sigma, per_bin = 0.7, duration_s * rate_hz / ENVELOPE_BINS
    centres = (np.arange(ENVELOPE_BINS) + 0.5) * duration_s / ENVELOPE_BINS
    spread = sigma * np.sqrt(2.0 * np.log(per_bin))  # about the largest of per_bin normal samples
    high = spread + 0.3 * sigma * rng.normal(size=ENVELOPE_BINS)
    low = -spread - 0.3 * sigma * rng.normal(size=ENVELOPE_BINS)
    shocks = rng.integers(0, ENVELOPE_BINS, 12)
    high[shocks[:6]], low[shocks[6:]] = 9.0, -9.0
    running_t = np.arange(int(duration_s / RUNNING_RMS_STEP_S)) * RUNNING_RMS_STEP_S
    floor_running = sigma * np.sqrt(rng.chisquare(100, running_t.size) / 100)  # r.m.s. of 100 samples
    vdv = (3.0 * sigma**4 * duration_s) ** 0.25  # Gaussian: E[x^4] = 3 sigma^4
    gains = {"floor": 1.0, "head": 0.8, "trunk": 0.9}
    envelopes, running, locations = {}, {}, {}
    for name in LOCATIONS:
        gain = gains[name]
        envelopes[name] = (centres, gain * low, gain * high)
        running[name] = gain * floor_running
        rms = gain * sigma
        axes = {axis: {"metrics": {"rms": {"value": rms * scale, "unit": "m/s^2"},
                                   "vdv": {"value": gain * vdv * scale, "unit": "m/s^1.75"},
                                   "crest_factor": {"value": 9.0 / sigma, "unit": ""}}}
                for axis, scale in (("x", 0.3), ("y", 0.25), ("z", 1.0))}
        a8 = 1.4 * 0.3 * rms * math.sqrt(duration_s / REFERENCE_DURATION_S)
        locations[name] = {"measured_s": duration_s, "axes": axes,
                           "health": {"a8": {"value": a8, "unit": "m/s^2"}, "a8_eu_2002_44": _zone(a8)}}
    f = np.linspace(0.0, rate_hz / 2, SPECTRUM_BINS + 1)[1:]
    model = 1.0 / np.sqrt((1 - (f / 5.0) ** 2) ** 2 + (0.7 * f / 5.0) ** 2)
    measured = model * np.exp(rng.normal(0.0, 0.05, f.size))
    coherence = np.clip(1.0 - 0.3 * (f / f[-1]) - np.abs(rng.normal(0.0, 0.05, f.size)), 0.0, 1.0)
    spectra = {"floor": np.exp(rng.normal(-4.0, 0.3, f.size)) / (1 + (f / 20) ** 2)}
    spectra["head"] = spectra["floor"] * model**2
    document = {
        "recording": "synthetic_drive", "duration_s": duration_s, "sample_rate_hz": rate_hz,
        "locations": locations,
        "accounting": {"samples": round(duration_s * rate_hz), "dropped": 3, "gaps": 1, "restarts": 0},
        "sth_peak": {"frequency_hz": float(f[np.argmax(measured)]), "magnitude": float(np.max(measured))},
        "provenance": {"package": "seated_occupant", "version": "0.1.0", "command": "demo",
                       "options": {"daily_exposure_h": 8.0, "sth_band_high_hz": 20.0, "force": False,
                                   "sensor": "floor"},
                       "occupant": {"file": "occupant_bae_kang_2018.yaml", "sha256": "0" * 64,
                                    "parameters": {f"k{i}": 1000.0 * i + 0.5 for i in range(1, 13)}},
                       "created_utc": "2026-12-19T12:00:00+00:00"},
    }
    return RecordingSignals(envelopes, running_t, running, f, measured, model, coherence, spectra, document)


def _zone(a8: float) -> str:
    return ExposureZone.of(a8, EU_A8_ACTION, EU_A8_LIMIT).value


def _tone(zone: str) -> Tone:
    return TONE_OF_ZONE[ExposureZone(zone)]


def _metrics_table(document: dict[str, Any], location: str) -> Table:
    entry = document["locations"][location]
    rows = []
    for metric, title in (("rms", "r.m.s."), ("vdv", "VDV"), ("crest_factor", "crest factor")):
        cells: list[Any] = [title]
        for axis in ("x", "y", "z"):
            item = entry["axes"][axis]["metrics"][metric]
            cells.append(Value(item["value"], join_key("locations", location, "axes", axis, "metrics", metric, "value"),
                               unit=item["unit"]))
        rows.append(Row(cells))
    zone = entry["health"]["a8_eu_2002_44"]
    rows.append(Row(["A(8), EU 2002/44/EC",
                     Value(entry["health"]["a8"]["value"], join_key("locations", location, "health", "a8", "value"),
                           unit="m/s^2"),
                     Verdict(_tone(zone), zone, join_key("locations", location, "health", "a8_eu_2002_44")), None]))
    return Table(["metric", "x", "y", "z"], rows, caption=f"{location}: metrics per axis")


def _running_rms_plot(signals: RecordingSignals, axis: Axis) -> Plot:
    """Every value as a line up to RUNNING_RMS_MAX_POINTS (1.1 h at one per 0.1 s), else min/max bands of
    ENVELOPE_BINS bins: a 10 h record's page is no larger than a 1 h one's."""
    t = signals.running_rms_t
    if t.size <= RUNNING_RMS_MAX_POINTS:
        return time_history("running r.m.s.", t, [Line(n, v) for n, v in signals.running_rms.items()], axis)
    bands = {name: min_max_envelope(t, values, ENVELOPE_BINS) for name, values in signals.running_rms.items()}
    centres = bands["floor"][0]
    return time_history("running r.m.s.", centres, [Band(n, b[1], b[2]) for n, b in bands.items()], axis,
                        caption=f"min/max of {t.size} values in {ENVELOPE_BINS} bins")


def recording_page(signals: RecordingSignals) -> Page:
    """The recording report's page from ``signals`` (arrays and document)."""
    doc = signals.document
    acceleration = Axis("acceleration", "m/s^2")
    envelopes = [time_history(f"{name}: vertical acceleration", env[0], [Band(f"{name} z", env[1], env[2])],
                              acceleration, caption=f"min/max envelope of {ENVELOPE_BINS} bins")
                 for name, env in signals.envelopes.items()]
    running = _running_rms_plot(signals, acceleration)
    f = signals.frequencies_hz
    sth = Plot("seat-to-head transmissibility", f,
               [Line("H1 estimate", signals.sth), Line("model", signals.sth_model, dashed=True),
                Line("coherence", signals.coherence, right_axis=True)],
               Axis("frequency", "Hz", Scale.LOG), Axis("|STH| head / floor", scale=Scale.LOG),
               y2_axis=Axis("coherence", limits=(0.0, 1.05)),
               marks=[Mark(0.8, "coherence threshold", right_axis=True)])
    spectra = Plot("weighted spectra", f, [Line(name, psd) for name, psd in signals.spectra.items()],
                   Axis("frequency", "Hz"), Axis("PSD", "(m/s^2)^2/Hz", Scale.LOG))
    accounting = Facts([(label, Value(doc["accounting"][key], join_key("accounting", key)))
                        for key, label in (("samples", "samples"), ("dropped", "dropped samples"),
                                           ("gaps", "gaps"), ("restarts", "restarts"))], title="Input accounting")
    return Page(f"Ride comfort: {doc['recording']}", [
        Section("Metrics and verdicts", [_metrics_table(doc, name) for name in LOCATIONS], anchor="metrics"),
        Section("Time histories", [*envelopes, running], anchor="time"),
        Section("Transmissibility and spectra", [sth, spectra], anchor="sth"),
        Section("Input", [accounting, Provenance(doc["provenance"])], anchor="input"),
    ], subtitle=f"{doc['duration_s']:g} s at {doc['sample_rate_hz']:g} Hz (synthetic demo)")


def fleet_document(rows: int = 1000, seed: int = 21) -> dict[str, Any]:
    """A fleet results document of ``rows`` recordings (every 37th failed, without metrics)."""
    rng = np.random.default_rng(seed)
    recordings = []
    for i in range(rows):
        name = f"drive_{i:04d}"
        entry: dict[str, Any] = {"name": name, "road_class": "ABCDE"[i % 5], "speed_kmh": float(rng.uniform(20, 130)),
                                 "status": "failed" if i % 37 == 36 else "ok"}
        if entry["status"] == "ok":
            a8 = float(rng.lognormal(-1.0, 0.5))
            entry.update(a8=a8, vdv=float(rng.lognormal(1.6, 0.4)), a8_eu_2002_44=_zone(a8), error=None,
                         report=f"{name}/report.html")
        else:
            entry.update(a8=None, vdv=None, a8_eu_2002_44=None, error=f"bag {name}: topic /imu holds no message",
                         report=None)
        recordings.append(entry)
    return {"recordings": recordings, "provenance": {"package": "seated_occupant", "command": "demo fleet"}}


def fleet_page(document: dict[str, Any]) -> Page:
    """The fleet report's page from ``document``: the table of recordings and the A(8) distribution."""
    rows = []
    for i, r in enumerate(document["recordings"]):
        key = ("recordings", i)
        zone = r["a8_eu_2002_44"]
        rows.append(Row([Link(r["name"], r["report"]) if r["report"] else r["name"], r["road_class"],
                         Value(r["speed_kmh"], join_key(*key, "speed_kmh"), digits=3),
                         Value(r["a8"], join_key(*key, "a8")), Value(r["vdv"], join_key(*key, "vdv")),
                         Verdict(_tone(zone), zone, join_key(*key, "a8_eu_2002_44")) if zone else None,
                         r["status"], r["error"]], status=r["status"]))
    table = Table(["recording", "road class", Column("speed", "km/h"), Column("A(8)", "m/s^2"),
                   Column("VDV", "m/s^1.75"), "EU 2002/44/EC", "status", "error"], rows,
                  caption="recordings", interactive=True)
    a8 = [r["a8"] for r in document["recordings"] if r["a8"] is not None]
    marks = [Mark(EU_A8_ACTION, "EU action value", on_x=True, colour="#b8860b"),
             Mark(EU_A8_LIMIT, "EU limit value", on_x=True, colour="#b22222")]
    histogram = distribution_plot("A(8) of the recordings", a8, Axis("A(8)", "m/s^2"), marks=marks)
    cumulative = distribution_plot("A(8), cumulative", a8, Axis("A(8)", "m/s^2"), marks=marks, cumulative=True)
    return Page("Fleet: synthetic recordings", [
        Section("Recordings", [table], anchor="recordings"),
        Section("Distributions", [histogram, cumulative], anchor="distributions"),
        Section("Input", [Provenance(document["provenance"])]),
    ], subtitle=f"{len(rows)} recordings (synthetic demo)")


def exposure_page(signals: RecordingSignals) -> Page:
    """A sheet meant to print on one A4 page: the floor's verdict, metrics, vertical envelope and provenance."""
    document = signals.document
    zone = document["locations"]["floor"]["health"]["a8_eu_2002_44"]
    t, low, high = signals.envelopes["floor"]
    return Page("Daily exposure", [
        Notice(_tone(zone), f"floor: {zone}"), _metrics_table(document, "floor"),
        time_history("floor: vertical acceleration", t, [Band("floor z", low, high)], Axis("acceleration", "m/s^2")),
        Provenance({k: v for k, v in document["provenance"].items() if k != "occupant"}),
    ], subtitle=document["recording"], print_layout=PrintLayout.ONE_PAGE)
