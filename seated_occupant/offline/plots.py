"""The PNG plots of a processed recording (matplotlib, Agg): what ``process`` draws beside report.json.

time_history.png: floor and head vertical acceleration (the min/max envelopes, so a recording of any
length draws from constant memory); running_rms.png: the weighted running r.m.s. the pipeline published;
sth.png: the whole-record STH (H1) with its coherence, against the linear model's STH that the pipeline
computed for the same occupant (``ProcessResult.linear_sth``, the node's ``occupant/sth/linear``);
weighted_spectra.png: Wk-weighted acceleration spectra of floor and head. Names: :data:`~seated_occupant.
offline.files.PLOT_FILES`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from pathlib import Path

    from matplotlib.figure import Figure

    from seated_occupant.offline.bag_process import ProcessResult

__all__ = ["write_plots"]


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
    if result.running_rms:
        ax.legend()
    else:  # none published: the record is shorter than metrics_period_s
        ax.text(0.5, 0.5, f"no running r.m.s. published (one every metrics_period_s = "
                f"{result.settings.metrics_period_s:g} s)", ha="center", va="center", transform=ax.transAxes)
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{name}: weighted running r.m.s. (Wk)")
    written.append(_save(fig, folder / "running_rms.png"))

    sth = result.sth_whole_record
    if sth is not None:
        f = sth.frequencies_hz
        band = (f > 0) & (f <= result.settings.sth_band_high_hz)
        h1, coherence = np.abs(sth.h1), sth.coherence
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        ax1.plot(f[band], h1[band], label=f"H1 estimate ({sth.n_averages} segments)")
        if result.linear_sth is not None:  # the pipeline's: frequency_hz, gain, phase_rad rows on the live bins
            linear_f, linear_gain = result.linear_sth[0], result.linear_sth[1]
            shown = (linear_f > 0) & (linear_f <= result.settings.sth_band_high_hz)
            ax1.plot(linear_f[shown], linear_gain[shown], "--", label="linear model")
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
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.semilogy(f[1:], (sth.seat_psd * weight)[1:], label="floor z, Wk")
        ax.semilogy(f[1:], (sth.head_psd * weight)[1:], label="head vertical, Wk")
        ax.set_xlim(0, min(80.0, f[-1]))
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
