"""The PNG plots of a processed recording (matplotlib, Agg): what ``process`` draws beside report.json.

time_history.png: floor and head vertical acceleration (the min/max envelopes, so a recording of any
length draws from constant memory); running_rms.png: the weighted running r.m.s. the pipeline published;
sth.png: the whole-record STH (H1) with its coherence, against the linear model's STH that the pipeline
computed for the same occupant (``ProcessResult.linear_sth``, the node's ``occupant/sth/linear``);
weighted_spectra.png: Wk-weighted acceleration spectra of floor and head. Names: :data:`~seated_occupant.
offline.files.PLOT_FILES`. :func:`sth_curves` and :func:`weighted_spectra` give the curves of the last two,
which report.html (:mod:`.report_page`) draws too.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from pathlib import Path

    from matplotlib.figure import Figure
    from numpy.typing import NDArray

    from seated_occupant.offline.bag_process import ProcessResult

__all__ = ["SthCurves", "WeightedSpectra", "sth_curves", "weighted_spectra", "write_plots"]


class SthCurves(NamedTuple):
    """The whole-record STH in the band (0, sth_band_high_hz]: |H1| and coherence, and the linear model's gain
    on its own bins (the pipeline's, None where it published none); ``segments``: Welch segments averaged."""

    frequencies_hz: NDArray[np.float64]
    gain: NDArray[np.float64]
    coherence: NDArray[np.float64]
    model_frequencies_hz: NDArray[np.float64] | None
    model_gain: NDArray[np.float64] | None
    segments: int


class WeightedSpectra(NamedTuple):
    """Wk-weighted PSDs ((m/s^2)^2/Hz) of floor z and head vertical over the bins above 0 Hz."""

    frequencies_hz: NDArray[np.float64]
    floor: NDArray[np.float64]
    head: NDArray[np.float64]


def sth_curves(result: ProcessResult) -> SthCurves | None:
    """What sth.png (and report.html) draws of the whole-record STH; None where there is none."""
    sth = result.sth_whole_record
    if sth is None:
        return None
    f, high = sth.frequencies_hz, result.settings.sth_band_high_hz
    band = (f > 0) & (f <= high)
    model_f = model_gain = None
    if result.linear_sth is not None:  # the pipeline's: frequency_hz, gain, phase_rad rows on the live bins
        shown = (result.linear_sth[0] > 0) & (result.linear_sth[0] <= high)
        model_f, model_gain = result.linear_sth[0][shown], result.linear_sth[1][shown]
    return SthCurves(f[band], np.abs(sth.h1)[band], sth.coherence[band], model_f, model_gain, sth.n_averages)


def weighted_spectra(result: ProcessResult) -> WeightedSpectra | None:
    """What weighted_spectra.png (and report.html) draws; None where there is no whole-record STH."""
    from seated_occupant.comfort.weighting import Weighting, analog_response

    sth = result.sth_whole_record
    if sth is None:
        return None
    f = sth.frequencies_hz
    weight = np.abs(analog_response(Weighting.WK, np.maximum(f, 1e-6))) ** 2
    return WeightedSpectra(f[1:], (sth.seat_psd * weight)[1:], (sth.head_psd * weight)[1:])


def write_plots(result: ProcessResult, folder: Path) -> list[Path]:
    """time_history.png, running_rms.png, sth.png and weighted_spectra.png; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    if result.running_rms:
        ax.legend()
    else:  # none published: the record is shorter than metrics_period_s
        ax.text(0.5, 0.5, f"no running r.m.s. published (one every metrics_period_s = "
                f"{result.settings.metrics_period_s:g} s)", ha="center", va="center", transform=ax.transAxes)
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{name}: weighted running r.m.s. (Wk)")
    written.append(_save(fig, folder / "running_rms.png"))

    sth, spectra = sth_curves(result), weighted_spectra(result)
    if sth is not None and spectra is not None:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        ax1.plot(sth.frequencies_hz, sth.gain, label=f"H1 estimate ({sth.segments} segments)")
        if sth.model_gain is not None and sth.model_frequencies_hz is not None:
            ax1.plot(sth.model_frequencies_hz, sth.model_gain, "--", label="linear model")
        ax1.set_ylabel("|STH| head / floor")
        ax1.legend()
        ax1.grid(True, alpha=0.3)
        ax2.plot(sth.frequencies_hz, sth.coherence, color="C2")
        ax2.axhline(result.settings.sth_coherence_threshold, color="grey", linestyle=":")
        ax2.set_ylabel("coherence")
        ax2.set_xlabel("frequency, Hz")
        ax2.set_ylim(0, 1.05)
        ax2.grid(True, alpha=0.3)
        fig.suptitle(f"{name}: seat-to-head transmissibility over the whole record")
        written.append(_save(fig, folder / "sth.png"))

        fig, ax = plt.subplots(figsize=(8, 4))
        ax.semilogy(spectra.frequencies_hz, spectra.floor, label="floor z, Wk")
        ax.semilogy(spectra.frequencies_hz, spectra.head, label="head vertical, Wk")
        ax.set_xlim(0, min(80.0, spectra.frequencies_hz[-1]))
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("weighted PSD, (m/s^2)^2/Hz")
        ax.legend()
        ax.grid(True, alpha=0.3, which="both")
        ax.set_title(f"{name}: frequency-weighted acceleration spectra")
        written.append(_save(fig, folder / "weighted_spectra.png"))
    return written


def _save(fig: Figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
