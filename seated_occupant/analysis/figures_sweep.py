"""PNG figures of the nonlinear stepped-sine study (paper Figures 9 and 10)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.analysis.figures import pyplot, save
from seated_occupant.analysis.frf import NOTES_STH_POINTS
from seated_occupant.analysis.stepped_sine import MEASURED
from seated_occupant.analysis.sweep import PAPER_SECTION_4, SweepStudy

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["plot_sweep", "plot_sweep_peaks"]

_LABELS = {"hip_vertical": ("hip vertical zh", "|zh| / |zb|, m/m"),
           "head_angle": ("head angle theta3", "|theta3| / |zb|, rad/m"),
           "head_vertical": ("head vertical (STH)", "|head z| / |zb|, m/m")}


def plot_sweep(study: SweepStudy, path: Path, *, title: str) -> Path:
    """Response per floor amplitude against frequency, up (solid) and down (dashed), with the linear model."""
    plt = pyplot()
    fig, axes = plt.subplots(len(MEASURED), 1, figsize=(9, 3.3 * len(MEASURED)), sharex=True)
    f = study.settings.frequencies_hz
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, name in zip(axes, MEASURED, strict=True):
        ax.plot(f, study.linear_gain[name], color="k", lw=1.2, label="linear model")
        for k, r in enumerate(study.results):
            up = r.direction == 1
            colour = colours[k % len(colours)]
            ax.plot(r.frequencies_hz[up], r.amplitudes[name][up] / r.amplitude_m, "-", color=colour,
                    label=f"{1e3 * r.amplitude_m:g} mm, up")
            ax.plot(r.frequencies_hz[~up], r.amplitudes[name][~up] / r.amplitude_m, "--", color=colour,
                    label=f"{1e3 * r.amplitude_m:g} mm, down")
            fp, gp = r.refined_peak(name)
            ax.plot([fp], [gp / r.amplitude_m], "v", color=colour, ms=6)
        paper = PAPER_SECTION_4["peak_hz_small_amplitude"]
        if name in paper:
            ax.axvline(paper[name], color="0.5", ls=":", label=f"paper: peak {paper[name]} Hz at small amplitude")
        if name == "head_vertical":
            fx, gx = zip(*[p for p in NOTES_STH_POINTS if p[0] <= f[-1]], strict=True)
            ax.plot(fx, gx, "kx", label="linear STH reference (docs/model.md)")
        heading, unit = _LABELS[name]
        ax.set_title(heading, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("floor frequency, Hz")
    s = study.settings
    fig.suptitle(f"Stepped sine, {s.step_hz:g} Hz steps of {s.dwell_s:g} s, up and down (cf. Figs. 9-10) - {title}",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return save(fig, path)


def plot_sweep_peaks(study: SweepStudy, path: Path, *, title: str) -> Path:
    """Refined peak frequency against amplitude (up and down), paper's statements, and contact loss."""
    plt = pyplot()
    fig, (ax, ax_contact) = plt.subplots(1, 2, figsize=(15, 6.2), gridspec_kw={"width_ratios": (1, 1.25)})
    amplitudes = np.array(study.settings.amplitudes_m) * 1e3
    peaks = study.refined_peaks()
    for name in ("hip_vertical", "head_angle", "head_vertical"):
        line, = ax.plot(amplitudes, peaks[name]["up"], "o-", label=f"{_LABELS[name][0]}, up")
        ax.plot(amplitudes, peaks[name]["down"], "s--", color=line.get_color(), mfc="none",
                label=f"{_LABELS[name][0]}, down")
    paper_peak = PAPER_SECTION_4["peak_hz_small_amplitude"]
    paper_drop = PAPER_SECTION_4["softening_3_to_12_mm"]
    for name, marker in (("hip_vertical", "P"), ("head_angle", "X")):
        f3 = paper_peak[name]
        ax.plot([3, 12], [f3, f3 * (1 + paper_drop[name])], marker, color="k", ms=9, ls="none",
                label=f"paper text: {_LABELS[name][0]} {f3} Hz, {100 * paper_drop[name]:+.0f} % by 12 mm")
    ax.set_xlabel("floor displacement amplitude, mm")
    ax.set_ylabel("refined peak frequency, Hz")
    ax.set_title("softening of the first resonance", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, r in enumerate(study.results):
        up = r.direction == 1
        if r.contact_loss is None:
            continue
        for e, style in ((0, "-"), (1, ":")):
            ax_contact.plot(r.frequencies_hz[up], 100 * r.contact_loss[up, e], style, color=colours[k % len(colours)],
                            label=f"{1e3 * r.amplitude_m:g} mm, element {e + 1} ({'rear' if e == 0 else 'front'})")
    ax_contact.set_xlabel("floor frequency, Hz")
    ax_contact.set_ylabel("time a seat-pan element is off the cushion, %")
    rest = ", ".join(f"element {e + 1} {'touches' if c else 'is off the cushion'}"
                     for e, c in enumerate(study.contact_at_rest))
    ax_contact.set_title(f"contact loss (up sweep, measurement window)\nat rest {rest}", fontsize=9)
    ax_contact.grid(True, alpha=0.3)
    ax_contact.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"Peak frequencies and contact loss of the stepped sine - {title}", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return save(fig, path)
