"""PNG figures of the linear analyses (matplotlib, Agg backend): modes, responses, posture, stiffness, veering.

Each function takes a result object and a path and returns the path. Every figure has a title naming
the occupant, axes with units, a legend, and the paper's reference points where the paper gives them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from seated_occupant.analysis.frf import NOTES_STH_POINTS, OUTPUT_UNITS, FrfStudy
from seated_occupant.analysis.parametric import PAPER_POSTURE_GRID_DEG, ParameterSweep
from seated_occupant.analysis.report import PAPER_TABLE_2_HZ, segment_points
from seated_occupant.analysis.veering import VEERING_PARAMETERS, VeeringStudy
from seated_occupant.occupant.linear import Output

if TYPE_CHECKING:
    from pathlib import Path

    from seated_occupant.analysis.modes import ModalAnalysis

__all__ = [
    "draw_reference_sth",
    "plot_frf",
    "plot_mode_shapes",
    "plot_posture",
    "plot_sth",
    "plot_stiffness",
    "plot_veering",
    "pyplot",
    "save",
]

_SEGMENT_COLOURS = ("tab:red", "tab:blue", "black")  # lower body, trunk, head (as the paper's Figure 3)
_ANGLE_LABELS = {"seat_pan_angle": "seat-pan angle theta10", "backrest_angle": "backrest angle theta20",
                 "head_angle": "head angle theta30"}
#: Half-range of the paper's Figure 5 axes, relative to the baseline frequency.
_POSTURE_AXIS = {"seat_pan_angle": 0.05, "backrest_angle": 0.30, "head_angle": 0.05}


def pyplot() -> Any:  # Any: matplotlib objects are untyped
    """matplotlib.pyplot with the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig: Any, path: Path, *, dpi: int = 110) -> Path:  # Any: matplotlib objects are untyped
    """Save and close ``fig``."""
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def plot_mode_shapes(result: ModalAnalysis, path: Path, *, title: str, scale_m: float = 0.08) -> Path:
    """Deformed posture of each mode over the equilibrium (paper Figure 3): solid rest, dashed mode."""
    plt = pyplot()
    lin = result.linear
    q0 = lin.q_ref
    base = segment_points(q0, lin.lengths)
    fig, axes = plt.subplots(1, 5, figsize=(16, 4.6))
    dominant = result.dominant_coordinates()
    for i, ax in enumerate(axes):
        shape = result.modes.shapes[:, i]
        probe = segment_points(q0 + 1e-4 * shape, lin.lengths)
        gain = scale_m / max(float(np.max(np.abs(probe - base))) / 1e-4, 1e-12)
        moved = segment_points(q0 + gain * shape, lin.lengths)
        for points, style, label in ((base, "-", "equilibrium"), (moved, "--", "mode shape")):
            for s, (a, b) in enumerate(((0, 1), (1, 2), (2, 3))):
                ax.plot(points[[a, b], 0], points[[a, b], 1], style, color=_SEGMENT_COLOURS[s], lw=2,
                        label=label if s == 1 else None)
            ax.plot(points[1, 0], points[1, 1], "o", color="0.3", ms=4)
        damping = result.damping_label(i)
        ax.set_title(f"mode {i + 1}: {result.frequencies_hz[i]:.2f} Hz (paper {PAPER_TABLE_2_HZ[i]:.2f})\n"
                     f"{damping}; mostly {dominant[i]}", fontsize=9)
        ax.set_xlim(-0.45, 0.7)
        ax.set_ylim(-0.2, 0.95)
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("x (forward), m")
        ax.set_ylabel("z (up), m")
    handles = [plt.Line2D([], [], color=c, lw=2) for c in _SEGMENT_COLOURS]
    handles += [plt.Line2D([], [], color="0.4", ls="-"), plt.Line2D([], [], color="0.4", ls="--")]
    fig.legend(handles, ["lower body", "trunk", "head", "equilibrium", "mode shape (scaled)"], loc="lower center",
               ncol=5, fontsize=9)
    fig.suptitle(f"Mode shapes of the linear model (cf. Bae & Kang 2018, Fig. 3) - {title}", fontsize=11)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    return save(fig, path)


def plot_frf(study: FrfStudy, path: Path, *, title: str, reference: str | None = None) -> Path:
    """Gain of every output for both backrests; the STH panel carries the docs/model.md reference points
    (and the ``reference`` STH, e.g. ``iso5982``, when given)."""
    plt = pyplot()
    n = len(study.outputs)
    cols = min(n, 4)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False, sharex=True)
    f = study.frequencies_hz
    for k, output in enumerate(study.outputs):
        ax = axes[k // cols, k % cols]
        for backrest, per in study.curves.items():
            fp, gp = study.peaks[backrest][output]
            line, = ax.plot(f, np.abs(per[output]), label=f"{backrest.value} backrest")
            ax.plot([fp], [gp], "v", color=line.get_color(), ms=6, label=f"peak {gp:.2f} at {fp:.2f} Hz")
        if output is Output.HEAD_VERTICAL:
            fx, gx = zip(*NOTES_STH_POINTS, strict=True)
            ax.plot(fx, gx, "kx", ms=6, label="reference, paper model (docs/model.md)")
            if reference is not None:
                draw_reference_sth(ax, None, reference)
        for fr in PAPER_TABLE_2_HZ[:2]:
            ax.axvline(fr, color="0.6", ls=":", lw=1)
        name = "STH: head vertical" if output is Output.HEAD_VERTICAL else output.value.replace("_", " ")
        ax.set_title(name, fontsize=10)
        ax.set_ylabel(f"|response|, {OUTPUT_UNITS[output]}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency, Hz")
    for k in range(n, rows * cols):
        axes[k // cols, k % cols].set_visible(False)
    fig.suptitle(f"Linear responses to floor displacement (cf. Fig. 4; dotted: paper f1, f2 = 4.2, 7.5 Hz) - {title}",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return save(fig, path)


# Any: matplotlib objects are untyped
def draw_reference_sth(ax_gain: Any, ax_phase: Any | None, reference: str) -> None:
    """Draw the built-in reference STH ``reference`` (``iso5982``) on the gain (and phase) axes, over its band."""
    from seated_occupant.analysis.iso5982 import ISO5982_BAND_HZ, ISO5982_LABEL, iso5982_sth

    if reference != "iso5982":
        raise ValueError(f"unknown reference STH {reference!r}")
    f = np.linspace(*ISO5982_BAND_HZ, 400)
    h = iso5982_sth(f)
    ax_gain.plot(f, np.abs(h), "k--", lw=1.6, label=ISO5982_LABEL)
    if ax_phase is not None:
        ax_phase.plot(f, np.degrees(np.unwrap(np.angle(h))), "k--", lw=1.6, label="ISO 5982:2001 mean")


def plot_sth(study: FrfStudy, path: Path, *, title: str, reference: str | None = None) -> Path:
    """Seat-to-head transmissibility, gain and phase, both backrests, with the reference points (and the
    ``reference`` STH when given)."""
    plt = pyplot()
    fig, (ax_gain, ax_phase) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    f = study.frequencies_hz
    for backrest, per in study.curves.items():
        curve = per[Output.HEAD_VERTICAL]
        ax_gain.plot(f, np.abs(curve), label=f"linear model, {backrest.value} backrest")
        ax_phase.plot(f, np.degrees(np.unwrap(np.angle(curve))), label=f"{backrest.value} backrest")
    fx, gx = zip(*NOTES_STH_POINTS, strict=True)
    ax_gain.plot(fx, gx, "kx", label="reference: paper model, fixed backrest (docs/model.md)")
    if reference is not None:
        draw_reference_sth(ax_gain, ax_phase, reference)
    ax_gain.set_ylabel("|head z / floor z|, m/m")
    ax_gain.set_title(f"Seat-to-head vertical transmissibility (cf. Fig. 4) - {title}", fontsize=10)
    ax_phase.set_ylabel("phase, deg")
    ax_phase.set_xlabel("frequency, Hz")
    for ax in (ax_gain, ax_phase):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, path)


def plot_posture(study: dict[str, ParameterSweep], path: Path, *, title: str) -> Path:
    """Five rows (modes) x three columns (seat pan, backrest, head), as the paper's Figure 5."""
    plt = pyplot()
    names = list(study)
    fig, axes = plt.subplots(5, len(names), figsize=(4.3 * len(names), 12), squeeze=False)
    for c, name in enumerate(names):
        sweep = study[name]
        deg = np.degrees(sweep.values)
        base = sweep.baseline_frequencies_hz
        paper_grid = np.isin(np.round(deg, 6), np.round(PAPER_POSTURE_GRID_DEG[name], 6))
        for m in range(5):
            ax = axes[m, c]
            ax.plot(deg, sweep.frequencies_hz[:, m], "-", color="tab:blue", label="model")
            ax.plot(deg[paper_grid], sweep.frequencies_hz[paper_grid, m], "o", color="tab:blue", ms=4,
                    label="paper's grid points")
            ax.axvline(math.degrees(sweep.baseline), color="tab:green", ls=":", label="baseline posture")
            half = _POSTURE_AXIS[name]
            ax.set_ylim(base[m] * (1 - half), base[m] * (1 + half))
            ax.grid(True, alpha=0.3)
            if c == 0:
                ax.set_ylabel(f"f{m + 1}, Hz")
            if m == 0:
                ax.set_title(f"{_ANGLE_LABELS[name]} (axis +-{half:.0%} of baseline)", fontsize=10)
            if m == 4:
                ax.set_xlabel(f"{_ANGLE_LABELS[name]}, deg")
        if name == "backrest_angle":
            f1 = sweep.frequencies_hz[:, 0]
            note = (f"model: f1 {f1[0]:.2f} -> {f1[-1]:.2f} Hz ({100 * (f1[-1] / f1[0] - 1):+.0f} %)\n"
                    "paper text: f1 falls about 20 %")
            axes[0, c].text(0.03, 0.05, note, transform=axes[0, c].transAxes, fontsize=8,
                            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Natural frequencies against posture (cf. Bae & Kang 2018, Fig. 5) - {title}", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return save(fig, path)


def plot_stiffness(study: dict[str, ParameterSweep], path: Path, *, title: str) -> Path:
    """Five rows (modes) x one column per stiffness, frequency against k / baseline (paper Figure 6)."""
    plt = pyplot()
    names = list(study)
    fig, axes = plt.subplots(5, len(names), figsize=(3.0 * len(names), 12), squeeze=False, sharex=True)
    for c, name in enumerate(names):
        sweep = study[name]
        factor = sweep.values / sweep.baseline
        base = sweep.baseline_frequencies_hz
        for m in range(5):
            ax = axes[m, c]
            ax.semilogx(factor, sweep.frequencies_hz[:, m], "-", color="tab:blue", label="model")
            ax.axvline(1.0, color="k", ls=":", lw=1, label="baseline")
            ax.axhline(base[m], color="k", ls=":", lw=1)
            unstable = ~sweep.stable
            if np.any(unstable):
                ax.axvspan(factor[unstable].min(), factor[unstable].max(), color="tab:red", alpha=0.12,
                           label="statically unstable")
            ax.grid(True, alpha=0.3, which="major")
            # At least +-1 % of the baseline, so that a nearly flat curve looks flat.
            finite = sweep.frequencies_hz[np.isfinite(sweep.frequencies_hz[:, m]), m]
            low, high = min(float(finite.min()), base[m]), max(float(finite.max()), base[m])
            pad = max(0.01 * base[m], 0.05 * (high - low))
            ax.set_ylim(low - pad, high + pad)
            ax.ticklabel_format(axis="y", useOffset=False)
            if c == 0:
                ax.set_ylabel(f"f{m + 1}, Hz")
            if m == 0:
                ax.set_title(f"{sweep.symbol} (baseline {sweep.baseline:g} {sweep.unit})", fontsize=9)
            if m == 4:
                ax.set_xlabel(f"{sweep.symbol} / baseline")
    handles, labels = axes[0, -1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=9)
    fig.suptitle(f"Natural frequencies against stiffness, 1/1000 to 2 x baseline (cf. Fig. 6) - {title}", fontsize=11)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return save(fig, path)


def plot_veering(study: VeeringStudy, path: Path, *, title: str) -> Path:
    """Loci of f4 and f5 over (k2, kt2) (Fig. 7), cuts through the baseline, and the veering indices (Fig. 8)."""
    plt = pyplot()
    fa, fb = study.factors_k2, study.factors_kt2
    f4, f5 = study.frequencies_hz[..., 3], study.frequencies_hz[..., 4]
    fig = plt.figure(figsize=(16, 10))
    ax3d = fig.add_subplot(2, 3, 1, projection="3d")
    a_grid, b_grid = np.meshgrid(fa, fb, indexing="ij")
    ax3d.plot_surface(a_grid, b_grid, f4, cmap="Blues", alpha=0.8, linewidth=0)
    ax3d.plot_surface(a_grid, b_grid, f5, cmap="Oranges", alpha=0.6, linewidth=0)
    ax3d.set_xlabel("k2 / baseline")
    ax3d.set_ylabel("kt2 / baseline")
    ax3d.set_zlabel("frequency, Hz")
    ax3d.set_title("loci of f4 (blue) and f5 (orange) (cf. Fig. 7)", fontsize=10)
    ia, ib = int(np.argmin(np.abs(fa - 1))), int(np.argmin(np.abs(fb - 1)))
    vi_k2, vi_kt2 = (study.veering_index[name] for name in VEERING_PARAMETERS)
    cuts = ((fa, f4[:, ib], f5[:, ib], vi_k2[:, ib], "k2 / baseline (kt2 at baseline)"),
            (fb, f4[ia, :], f5[ia, :], vi_kt2[ia, :], "kt2 / baseline (k2 at baseline)"))
    for k, (x, a, b, vi, label) in enumerate(cuts):
        ax = fig.add_subplot(2, 3, 2 + k)
        ax.plot(x, a, label="f4")
        ax.plot(x, b, label="f5")
        ax.axvline(1.0, color="k", ls=":", lw=1, label="baseline")
        ax.set_xlabel(label)
        ax.set_ylabel("frequency, Hz")
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        twin.plot(x, vi, color="tab:green", ls="--", label="veering index")
        twin.set_ylim(0, 1)
        twin.set_ylabel("veering index VI45")
        lines = ax.get_legend_handles_labels()
        extra = twin.get_legend_handles_labels()
        ax.legend(lines[0] + extra[0], lines[1] + extra[1], fontsize=8, loc="upper left")
        ax.set_title("modes 4 and 5 approach and veer away", fontsize=10)
    maps: list[tuple[np.ndarray, str, tuple[float, float] | None, str, str]] = [
        (study.gap_hz(), "viridis", None, "f5 - f4, Hz", "gap between the loci")]
    maps += [(study.veering_index[name], "magma", (0.0, 1.0), "veering index VI45",
              f"veering index w.r.t. {symbol} (Eq. 14-19, cf. Fig. 8)")
             for name, symbol in zip(VEERING_PARAMETERS, ("k2", "kt2"), strict=True)]
    for k, (values, cmap, limits, label, heading) in enumerate(maps):
        ax = fig.add_subplot(2, 3, 4 + k)
        vmin, vmax = limits if limits is not None else (None, None)
        image = ax.pcolormesh(fb, fa, values, shading="auto", cmap=cmap, vmin=vmin, vmax=vmax)
        fig.colorbar(image, ax=ax, label=label)
        ax.plot([1.0], [1.0], "w+", ms=10, mew=2)
        ax.set_xlabel("kt2 / baseline")
        ax.set_ylabel("k2 / baseline")
        ax.set_title(heading, fontsize=10)
    fig.suptitle(f"Veering of modes 4 and 5 over k2 and kt2 - {title} (+: baseline)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return save(fig, path)
