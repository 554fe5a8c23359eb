"""PNG plots of the model report (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.analysis.report import ModelReport, segment_points

if TYPE_CHECKING:
    from pathlib import Path

__all__ = ["plot_modes", "plot_sth"]


def _pyplot() -> Any:  # Any: matplotlib objects are untyped
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_sth(report: ModelReport, path: Path, *, reference: str | None = None) -> Path:
    """Seat-to-head transmissibility (gain and phase) for both backrest options, with the reference points of
    docs/model.md section 3 (and the ``reference`` STH, e.g. ``iso5982``, when given)."""
    from seated_occupant.analysis.figures import draw_reference_sth
    from seated_occupant.analysis.frf import NOTES_STH_POINTS

    plt = _pyplot()
    fig, (ax_gain, ax_phase) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for backrest, curve in report.sth.items():
        ax_gain.plot(report.frequencies_hz, np.abs(curve), label=f"linear model, {backrest.value} backrest")
        ax_phase.plot(report.frequencies_hz, np.degrees(np.unwrap(np.angle(curve))), label=backrest.value)
    fx, gx = zip(*NOTES_STH_POINTS, strict=True)
    ax_gain.plot(fx, gx, "k.", label="reference (paper model, fixed backrest)")
    if reference is not None:
        draw_reference_sth(ax_gain, ax_phase, reference)
    ax_gain.set_ylabel("|head z / floor z|")
    ax_gain.set_title(f"Seat-to-head vertical transmissibility, occupant {report.model.params.name}")
    ax_gain.grid(True, alpha=0.3)
    ax_gain.legend()
    ax_phase.set_ylabel("phase, deg")
    ax_phase.set_xlabel("frequency, Hz")
    ax_phase.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_modes(report: ModelReport, path: Path, *, scale_m: float = 0.08) -> Path:
    """Stick figures of the five mode shapes over the equilibrium posture."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 5, figsize=(15, 4), sharey=True)
    q0 = report.linear.q_ref
    base = segment_points(q0, report.linear.lengths)
    for i, ax in enumerate(axes):
        shape = report.modes.shapes[:, i]
        # Scale so that the largest point displacement is about scale_m.
        moved = segment_points(q0 + 1e-4 * shape, report.linear.lengths)
        gain = scale_m / max(np.max(np.abs(moved - base)) / 1e-4, 1e-12)
        deformed = segment_points(q0 + gain * shape, report.linear.lengths)
        ax.plot(base[:, 0], base[:, 1], "-o", color="0.6", label="equilibrium")
        ax.plot(deformed[:, 0], deformed[:, 1], "-o", color="C3", label="mode shape")
        ax.set_title(f"mode {i + 1}: {report.modes.frequencies_hz[i]:.2f} Hz")
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("x, m")
    axes[0].set_ylabel("z, m")
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
