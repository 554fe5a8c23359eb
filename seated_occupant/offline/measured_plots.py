"""The measured-motion plots of a processed recording (matplotlib, Agg), in the style of :mod:`.plots`.

Each function draws library results, so it serves ``process`` and anyone holding those results:

* :func:`plot_seat_factor` (seat_factor.png): field SEAT per axis over time, cumulative and over the
  sliding window, from :class:`~seated_occupant.comfort.seat_factor.SeatFactorSnapshot` s;
* :func:`plot_transmissibilities` (transmissibilities.png): the measured transmissibilities (|H1| and
  coherence) of :class:`~seated_occupant.comfort.transfer_paths.MeasuredPath` s, from
  :class:`~seated_occupant.comfort.transmissibility.TransmissibilityEstimate` s (whole record), the
  excited, coherent bins marked, with a reference curve per path where given (a cushion transfer, the
  model's STH);
* :func:`plot_model_check` (model_check.png): the predicted against the measured head: a_w over time per
  axis (the window values) and the measured STH beside the model's, from
  :class:`~seated_occupant.live.model_check_snapshot.ModelCheckSnapshot` s.

:func:`write_measured_plots` draws those whose results are given into a folder (names:
:data:`~seated_occupant.offline.files.MEASURED_PLOT_FILES`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence
    from pathlib import Path

    from seated_occupant.comfort.seat_factor import SeatFactorSnapshot
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot

__all__ = ["plot_model_check", "plot_seat_factor", "plot_transmissibilities", "write_measured_plots"]

Curve = tuple[np.ndarray, np.ndarray]  # frequencies (Hz) and |H|


def _save(fig: Any, path: Path) -> Path:  # Any: matplotlib objects are untyped
    """As offline.plots draws its figures: tight layout, 110 dpi, closed."""
    plt = _pyplot()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _pyplot() -> Any:  # Any: matplotlib objects are untyped
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_seat_factor(series: Sequence[tuple[float, SeatFactorSnapshot]], path: Path, *, title: str) -> Path:
    """SEAT per axis against time (s): cumulative (solid) and over the sliding window (dashed); SEAT = 1 dotted.
    ``series``: (time s, snapshot) in time order; an axis without a SEAT at a time (floor below the
    threshold) leaves a gap."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4))
    axes = [v.axis for v in next((s.cumulative for _, s in series if s.cumulative), ())]
    t = np.array([time for time, _ in series])
    for i, axis in enumerate(axes):
        for windowed, style in ((False, "-"), (True, "--")):
            values = [s.seat(axis, windowed=windowed) for _, s in series]
            ax.plot(t, [np.nan if v is None else v for v in values], style, color=f"C{i}",
                    label=f"{axis.value} {'window' if windowed else 'cumulative'}")
    ax.axhline(1.0, color="grey", linestyle=":")
    ax.set_xlabel("time from the bag start, s")
    ax.set_ylabel("SEAT, seat a_w / floor a_w")
    if axes:
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no SEAT yet (less than 1 s measured)", ha="center", va="center", transform=ax.transAxes)
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{title}: field SEAT (ISO 10326-1 Formula 2 on the road)")
    return _save(fig, path)


def plot_transmissibilities(estimates: Mapping[MeasuredPath, TransmissibilityEstimate], path: Path, *,
                            title: str, band_high_hz: float = 20.0,
                            references: Mapping[MeasuredPath, Curve] | None = None) -> Path:
    """|H1| (top) and coherence (bottom) of each path over (0, ``band_high_hz``], the excited, coherent bins
    as dots, the coherence threshold dotted, and each path's reference |H| dashed where given."""
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    threshold = None
    for i, (which, est) in enumerate(estimates.items()):
        f = est.frequencies_hz
        band = (f > 0) & (f <= band_high_hz)
        gain, used = np.abs(est.h1), est.coherent_mask() & band
        ax1.plot(f[band], gain[band], color=f"C{i}", label=f"{which.value} H1 ({est.n_averages} segments)")
        ax1.plot(f[used], gain[used], ".", color=f"C{i}", markersize=3)
        ax2.plot(f[band], est.coherence[band], color=f"C{i}", label=which.value)
        threshold = est.settings.coherence_threshold
        if references is not None and which in references:
            rf, rg = references[which]
            shown = (rf > 0) & (rf <= band_high_hz)
            ax1.plot(rf[shown], rg[shown], "--", color=f"C{i}", label=f"{which.value} reference")
    if threshold is not None:
        ax2.axhline(threshold, color="grey", linestyle=":")
    ax1.set_ylabel("|H1|, output / input")
    if estimates:
        ax1.legend(fontsize=8)
    ax1.grid(True, alpha=0.3)
    ax2.set_ylabel("coherence")
    ax2.set_xlabel("frequency, Hz")
    ax2.set_ylim(0, 1.05)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"{title}: measured transmissibilities over the whole record (dots: excited, coherent bins)")
    return _save(fig, path)


def plot_model_check(series: Sequence[ModelCheckSnapshot], path: Path, *, title: str, start_ns: int = 0) -> Path:
    """Top: head a_w over the window against time, measured (solid) and predicted (dashed), x and z;
    bottom: the measured STH (the whole record's where the run kept it, else the last window's) beside the
    model's linear STH on the same bins, the bins the band errors count as dots."""
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7))
    windows = [(s.stamp_ns, s.window) for s in series if s.window is not None]
    t = (np.array([stamp for stamp, _ in windows], dtype=np.int64) - start_ns) * 1e-9
    for i, axis in ((0, "x"), (2, "z")):
        ax1.plot(t, [w.measured[i] for _, w in windows], "-", color=f"C{i}", label=f"{axis} measured")
        ax1.plot(t, [w.predicted[i] for _, w in windows], "--", color=f"C{i}", label=f"{axis} predicted")
    ax1.set_xlabel("time from the bag start, s")
    ax1.set_ylabel("head a_w over the window, m/s^2 (Wk)")
    ax1.grid(True, alpha=0.3)
    if windows:
        ax1.legend(fontsize=8)
    last = series[-1] if series else None
    sth = None if last is None else (last.sth_record or last.sth_window)
    if sth is not None:
        est = sth.estimate
        f = est.frequencies_hz
        band = (f > 0) & (f <= est.settings.band_hz[1])
        gain = np.abs(est.h1)
        which = "whole record" if last is not None and last.sth_record is not None else "last window"
        ax2.plot(f[band], gain[band], label=f"measured H1, {which} ({est.n_averages} segments)")
        ax2.plot(f[sth.used], gain[sth.used], ".", color="C0", markersize=3)
        ax2.plot(f[band], np.abs(sth.model)[band], "--", color="C1", label="model (linear STH)")
        errors = ", ".join(f"{r.band_hz[0]:g}-{r.band_hz[1]:g} Hz {100 * r.rms_relative_error:+.1f} %"
                           for r in sth.band_errors if r.bins)
        ax2.set_title(f"r.m.s. error of |H1| / |model| - 1: {errors}" if errors else "no coherent bin", fontsize=9)
        ax2.legend(fontsize=8)
    else:
        ax2.text(0.5, 0.5, "no measured STH (fewer Welch segments than min_averages)", ha="center", va="center",
                 transform=ax2.transAxes)
    ax2.set_xlabel("frequency, Hz")
    ax2.set_ylabel("|STH| head z / floor z")
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"{title}: the model's predicted head against the measured head")
    return _save(fig, path)


def write_measured_plots(folder: Path, *, title: str,
                         seat_factor: Sequence[tuple[float, SeatFactorSnapshot]] | None = None,
                         transmissibilities: Mapping[MeasuredPath, TransmissibilityEstimate] | None = None,
                         references: Mapping[MeasuredPath, Curve] | None = None,
                         model_check: Sequence[ModelCheckSnapshot] | None = None, start_ns: int = 0,
                         band_high_hz: float = 20.0) -> list[Path]:
    """seat_factor.png, transmissibilities.png and model_check.png, each where its results are given (and
    not empty); returns the files written."""
    from seated_occupant.offline.files import MEASURED_PLOT_FILES

    seat_name, paths_name, check_name = MEASURED_PLOT_FILES
    written = []
    if seat_factor:
        written.append(plot_seat_factor(seat_factor, folder / seat_name, title=title))
    if transmissibilities:
        written.append(plot_transmissibilities(transmissibilities, folder / paths_name, title=title,
                                               band_high_hz=band_high_hz, references=references))
    if model_check:
        written.append(plot_model_check(model_check, folder / check_name, title=title, start_ns=start_ns))
    return written
