"""The report of an offline-processed bag: JSON summary and PNG plots (matplotlib, Agg).

JSON: per location (floor or seat, head, trunk) and axis the comfort command's metrics (a_w, MTVV, VDV,
crest factor, MSDV, the MTVV and VDV ratios), the floor total value a_v with its comfort reactions,
the live STH peak, the input counts (used, dropped and why, gaps bridged, restarts) and provenance
(package version, occupant file and SHA-256, settings, options, input file). Plots: time histories of
floor and head vertical acceleration (min/max envelopes), running r.m.s., the whole-record STH (H1)
with its coherence against the linear model, and Wk-weighted acceleration spectra of floor and head.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from seated_occupant import __version__
from seated_occupant.analysis.bag_process import ProcessResult

__all__ = ["report_dict", "summary_row", "write_plots", "SUMMARY_HEADER"]

_AXES = "xyz"


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _location(metrics: Any, axes: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    exposure = metrics.exposure_s
    for axis in axes:
        i = _AXES.index(axis)
        rms, mtvv, vdv = metrics.rms[i], metrics.mtvv[i], metrics.vdv[i]
        out[axis] = {
            "rms": {"value": _finite(rms), "unit": "m/s^2"}, "mtvv": {"value": _finite(mtvv), "unit": "m/s^2"},
            "vdv": {"value": _finite(vdv), "unit": "m/s^1.75"},
            "crest_factor": {"value": _finite(metrics.crest_factor[i]), "unit": "1"},
            "peak": {"value": _finite(metrics.crest_factor[i] * rms), "unit": "m/s^2"},
            "msdv": {"value": _finite(metrics.msdv[i]), "unit": "m/s^1.5"},
            "mtvv_ratio": {"value": _finite(mtvv / rms) if rms > 0 else None, "unit": "1"},
            "vdv_ratio": {"value": _finite(vdv / (rms * exposure ** 0.25)) if rms > 0 and exposure > 0 else None,
                          "unit": "1"},
        }
    return {"exposure_s": exposure, "axes": out}


def report_dict(result: ProcessResult, *, options: dict[str, Any], output_dir: Path) -> dict[str, Any]:
    """The JSON report of one processed bag."""
    from seated_occupant.comfort.assessment import comfort_reactions

    status = result.status
    sensor = "floor" if result.settings.model_driven else "seat"
    locations: dict[str, Any] = {}
    if result.metrics:
        for name, metrics in result.metrics.items():
            locations[name] = _location(metrics, "xyz" if name == sensor else "xz")
    report: dict[str, Any] = {
        "file": str(result.bag), "topic": result.topic, "type": result.msgtype,
        "output_bag": str(output_dir / result.output_bag.name) if result.output_bag else None,
        "samples": result.samples,
        "duration_s": result.duration_s, "grid_rate_hz": result.sample_rate_hz,
        "processing_s": result.elapsed_s,
        "input": {k: getattr(status, k) for k in ("received", "used", "dropped_non_finite", "dropped_out_of_range",
                                                   "dropped_backwards", "dropped_duplicate", "dropped_no_stamp",
                                                   "zero_stamps", "gaps_bridged", "gap_restarts",
                                                   "divergence_restarts")},
        "input_handling": "as the occupant node: out-of-order and duplicate stamps, non-finite and out-of-range "
                          "samples are dropped and counted; gaps up to max_gap_s are bridged, longer ones restart "
                          "the model and the running r.m.s.",
        "damage": result.problems, "locations": locations, "sth_peak": result.sth_peak,
        "messages_written": result.messages_written,
        "provenance": {"package": "seated_occupant", "version": __version__, "occupant": result.occupant,
                       "settings": dataclasses.asdict(result.settings), "options": options,
                       "input_file": str(result.bag.resolve())},
    }
    welch = result.welch
    if welch is not None and welch.count:
        f = np.fft.rfftfreq(welch.segment, 1.0 / result.sample_rate_hz)
        h1 = np.abs(welch.sxy) / np.maximum(welch.sxx, 1e-300)
        coherence = np.abs(welch.sxy) ** 2 / np.maximum(welch.sxx * welch.syy, 1e-300)
        s = result.settings
        ok = (f >= s.sth_band_low_hz) & (f <= s.sth_band_high_hz) & (coherence > s.sth_coherence_threshold)
        if ok.any():
            k = int(np.flatnonzero(ok)[np.argmax(h1[ok])])
            report["sth_peak_whole_record"] = {"frequency_hz": float(f[k]), "gain": float(h1[k]),
                                               "coherence": float(coherence[k]), "segments": welch.count,
                                               "method": "H1, Hann, 50 % overlap, floor z to head vertical"}
    floor = locations.get(sensor)
    if floor and result.metrics:
        m = result.metrics[sensor]
        total = math.sqrt(sum(v * v for v in m.rms))
        report["total_value"] = {"value": total, "unit": "m/s^2", "k": {"x": 1.0, "y": 1.0, "z": 1.0},
                                 "weightings": {"x": "Wd", "y": "Wd", "z": "Wk"}, "location": sensor}
        report["comfort"] = [r.label for r in comfort_reactions(total)]
    return report


SUMMARY_HEADER = (f"{'bag':<32}{'duration s':>11}{'samples':>10}{'dropped':>9}{'floor a_w z':>12}"
                  f"{'head a_w z':>11}{'a_v':>8}{'STH peak':>16}")


def summary_row(report: dict[str, Any]) -> str:
    """One line of the summary table."""
    def z(location: str) -> str:
        axes = report["locations"].get(location, {}).get("axes", {})
        value = axes.get("z", {}).get("rms", {}).get("value")
        return "-" if value is None else f"{value:.4g}"

    dropped = sum(v for k, v in report["input"].items() if k.startswith("dropped"))
    peak = report.get("sth_peak") or report.get("sth_peak_whole_record")
    peak_text = "-" if not peak else f"{peak['gain']:.3g} @ {peak['frequency_hz']:.3g} Hz"
    total = report.get("total_value", {}).get("value")
    name = Path(report["file"]).name
    return (f"{name[:31]:<32}{report['duration_s']:>11.1f}{report['samples']:>10}{dropped:>9}{z('floor'):>12}"
            f"{z('head'):>11}{'-' if total is None else f'{total:.3g}':>8}{peak_text:>16}")


def _linear_curve(result: ProcessResult, frequencies: np.ndarray) -> np.ndarray:
    from seated_occupant.occupant.linear import frequency_response, linearize
    from seated_occupant.occupant.model import load_model

    model = load_model(result.settings.occupant_file or None)
    return np.abs(frequency_response(linearize(model), frequencies))


def write_plots(result: ProcessResult, folder: Path) -> list[Path]:
    """time_history.png, running_rms.png, sth.png and weighted_spectra.png; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seated_occupant.comfort.weighting import Weighting, analog_response

    written = []
    name = result.bag.name
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, key, label in ((axes[0], "floor", "floor z (specific force)"), (axes[1], "head", "head vertical")):
        t, low, high = result.envelopes[key]
        if t.size:
            ax.fill_between(t, low, high, step="mid", linewidth=0.5, color="C0" if key == "floor" else "C1")
        ax.set_ylabel(f"{label}, m/s^2")
        ax.grid(True, alpha=0.3)
    axes[1].set_xlabel("time from the bag start, s (min/max envelope)")
    fig.suptitle(f"{name}: acceleration time histories")
    written.append(_save(fig, folder / "time_history.png"))

    fig, ax = plt.subplots(figsize=(10, 4))
    for key, (t, values) in sorted(result.running_rms.items()):
        ax.plot(t, values, label=f"{key} z", linewidth=0.8)
    ax.set_xlabel("time from the bag start, s")
    ax.set_ylabel("running r.m.s. (tau 1 s), m/s^2")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{name}: weighted running r.m.s. (Wk)")
    written.append(_save(fig, folder / "running_rms.png"))

    welch = result.welch
    if welch is not None and welch.count:
        f = np.fft.rfftfreq(welch.segment, 1.0 / result.sample_rate_hz)
        band = (f > 0) & (f <= result.settings.sth_band_high_hz)
        h1 = np.abs(welch.sxy) / np.maximum(welch.sxx, 1e-300)
        coherence = np.abs(welch.sxy) ** 2 / np.maximum(welch.sxx * welch.syy, 1e-300)
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        ax1.plot(f[band], h1[band], label=f"H1 estimate ({welch.count} segments)")
        ax1.plot(f[band], _linear_curve(result, f[band]), "--", label="linear model")
        ax1.set_ylabel("|STH| head / floor")
        ax1.legend()
        ax1.grid(True, alpha=0.3)
        ax2.plot(f[band], coherence[band], color="C2")
        ax2.axhline(result.settings.sth_coherence_threshold, color="grey", linestyle=":")
        ax2.set_ylabel("coherence")
        ax2.set_xlabel("frequency, Hz")
        ax2.set_ylim(0, 1.05)
        ax2.grid(True, alpha=0.3)
        fig.suptitle(f"{name}: seat-to-head transmissibility over the whole record")
        written.append(_save(fig, folder / "sth.png"))

        weight = np.abs(analog_response(Weighting.WK, np.maximum(f, 1e-6))) ** 2
        scale = 2.0 / (result.sample_rate_hz * float(np.sum(welch.window ** 2)) * welch.count)
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.semilogy(f[1:], (welch.sxx * weight * scale)[1:], label="floor z, Wk")
        ax.semilogy(f[1:], (welch.syy * weight * scale)[1:], label="head vertical, Wk")
        ax.set_xlim(0, min(80.0, f[-1]))
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("weighted PSD, (m/s^2)^2/Hz")
        ax.legend()
        ax.grid(True, alpha=0.3, which="both")
        ax.set_title(f"{name}: frequency-weighted acceleration spectra")
        written.append(_save(fig, folder / "weighted_spectra.png"))
    return written


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
