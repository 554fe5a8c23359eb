"""PNG figure of an identification: target against fitted STH, and the target frequencies."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.analysis.figures import pyplot, save

if TYPE_CHECKING:
    from seated_occupant.analysis.identify import Identification

__all__ = ["plot_identification"]


def plot_identification(result: Identification, path: Path, *, title: str) -> Path:
    """Left: target STH points, the starting and the fitted model; right: target and fitted frequencies."""
    plt = pyplot()
    fig, (ax, ax_f) = plt.subplots(1, 2, figsize=(13, 4.8), gridspec_kw={"width_ratios": (2.2, 1)})
    curve = result.curve
    if curve is not None and result.fitted_curve is not None and result.start_curve is not None:
        f = curve.frequencies_hz
        ax.plot(f, curve.magnitude, "k.", ms=4, label=f"target ({Path(curve.source).name})")
        ax.plot(f, np.abs(result.start_curve), color="0.6", ls="--", label="starting occupant")
        rms = result.curve_rms_error()
        ax.plot(f, np.abs(result.fitted_curve), color="tab:red",
                label=f"fitted occupant ({100 * rms:.1f} % r.m.s. over 1-10 Hz)" if rms is not None else "fitted")
        low, high = result.settings.band_hz
        ax.axvspan(max(low, float(f[0])), min(high, float(f[-1])), color="tab:blue", alpha=0.05, label="fitted band")
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("|head z / floor z|, m/m")
        ax.set_title("seat-to-head transmissibility (step 3: damping, Eqs. 11-13)", fontsize=10)
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no target curve: stiffness step only", ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
    ax.grid(True, alpha=0.3)
    modes = np.arange(1, len(result.target_frequencies_hz) + 1)
    kind = "STH peak" if result.frequency_kind == "sth_peak" else "natural frequency"
    ax_f.plot(modes, result.target_frequencies_hz, "ks", mfc="none", ms=10, label=f"target ({kind})")
    ax_f.plot(modes, result.fitted_frequencies_hz, "r+", ms=12, mew=2, label="fitted occupant")
    for m, target, got in zip(modes, result.target_frequencies_hz, result.fitted_frequencies_hz, strict=True):
        ax_f.annotate(f"{100 * (got / target - 1):+.2f} %", (m, got), textcoords="offset points", xytext=(10, -4),
                      fontsize=8)
    values = [*result.target_frequencies_hz, *result.fitted_frequencies_hz]
    ax_f.set_ylim(0.9 * min(values), 1.1 * max(values))  # an error of a fraction of a percent looks like one
    ax_f.set_xticks(modes)
    ax_f.set_xlim(0.5, len(modes) + 0.9)
    ax_f.set_xlabel("mode")
    ax_f.set_ylabel("frequency, Hz")
    ax_f.set_title("step 2: stiffness (Eq. 10)", fontsize=10)
    ax_f.grid(True, alpha=0.3)
    ax_f.legend(fontsize=8)
    undetermined = result.undetermined()
    note = "not determined by the targets: " + (", ".join(undetermined) if undetermined else "none")
    fig.suptitle(f"Identification of occupant {title}\n{note}", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    return save(fig, path)
