"""The summary folder of a fleet run: a few plots and a text page a manager reads.

* ``exposure_distribution.png``: histograms of A(8) and daily VDV across the fleet (floor values, the
  location where the EU 2002/44/EC quantities are defined here) with the action and limit values.
* ``worst_recordings.png``: the recordings with the highest A(8), their daily VDV beside.
* ``sth_peak.png``: the estimated STH peak gain and frequency against vehicle speed, coloured by road
  class, where the recordings carry speed or class (left out otherwise, and the text page says so).
* ``summary.txt``: counts by status, the failed recordings with their errors, the worst recordings.

The folder is fleet's own: a file of these names that a run does not write (no plot without values) is
removed, so an earlier run's plot never stands beside a new summary.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.comfort.assessment import EU_A8_ACTION, EU_A8_LIMIT, EU_VDV_ACTION, EU_VDV_LIMIT
from seated_occupant.fleet.schema import Status

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

__all__ = ["SUMMARY_FILES", "WORST_COUNT", "write_summary"]

WORST_COUNT = 15
SUMMARY_FILES = ("exposure_distribution.png", "worst_recordings.png", "sth_peak.png", "summary.txt")
Row = dict[str, Any]


def _name(row: Row) -> str:
    return Path(row["recording"]).name


def _exposure_plot(floor: Sequence[Row], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, column, unit, action, limit, title in (
        (axes[0], "a8", "m/s^2", EU_A8_ACTION, EU_A8_LIMIT, "A(8)"),
        (axes[1], "daily_vdv", "m/s^1.75", EU_VDV_ACTION, EU_VDV_LIMIT, "daily VDV"),
    ):
        values = [r[column] for r in floor if r[column] is not None]
        ax.hist(values, bins=max(5, min(40, int(math.sqrt(len(values))) + 1)), color="tab:blue", alpha=0.8)
        ax.axvline(action, color="tab:orange", linestyle="--", label=f"EU action {action:g}")
        ax.axvline(limit, color="tab:red", linestyle="--", label=f"EU limit {limit:g}")
        ax.set_xlabel(f"{title} ({unit}), floor values")
        ax.set_ylabel("recordings")
        ax.set_title(f"{title} across {len(values)} recordings")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _worst_plot(worst: Sequence[Row], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 0.35 * len(worst) + 1.5))
    names = [_name(r) for r in reversed(worst)]
    values = [r["a8"] for r in reversed(worst)]
    colours = ["tab:red" if v >= EU_A8_LIMIT else "tab:orange" if v >= EU_A8_ACTION else "tab:blue" for v in values]
    ax.barh(names, values, color=colours)
    for y, row in enumerate(reversed(worst)):
        vdv = row["daily_vdv"]
        ax.text(row["a8"], y, f"  VDV {vdv:.3g}" if vdv is not None else "", va="center", fontsize=7)
    ax.axvline(EU_A8_ACTION, color="tab:orange", linestyle="--", linewidth=1)
    ax.axvline(EU_A8_LIMIT, color="tab:red", linestyle="--", linewidth=1)
    ax.set_xlabel("A(8) (m/s^2), floor values; daily VDV (m/s^1.75) beside each bar")
    ax.set_title(f"{len(worst)} recordings with the highest A(8)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _sth_plot(rows: Sequence[Row], path: Path) -> None:
    import matplotlib.pyplot as plt

    classes = sorted({r["road_class"] or "unknown" for r in rows})
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    by_speed = any(r["speed_mps"] is not None for r in rows)
    for ax, column, label in ((axes[0], "sth_peak_gain", "STH peak gain"),
                              (axes[1], "sth_peak_frequency_hz", "STH peak frequency (Hz)")):
        for index, road_class in enumerate(classes):
            chosen = [r for r in rows if (r["road_class"] or "unknown") == road_class]
            x = [r["speed_mps"] if by_speed else index for r in chosen]
            ax.scatter(x, [r[column] for r in chosen], label=f"class {road_class}", s=14)
        ax.set_ylabel(label)
        ax.ticklabel_format(axis="y", useOffset=False)
        if by_speed:
            ax.set_xlabel("vehicle speed (m/s)")
        else:
            ax.set_xticks(range(len(classes)), classes)
            ax.set_xlabel("road class")
    axes[0].legend(fontsize=8)
    fig.suptitle("estimated seat-to-head transmissibility peak per recording")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_summary(rows: Sequence[Row], folder: Path, *, counts: Mapping[str, int] | None = None) -> list[Path]:
    """Write the summary folder from the table's rows; the files written.

    ``counts``: recordings by status (the run's tally; default: counted from ``rows`` the same way).
    """
    import matplotlib

    from seated_occupant.fleet.tally import counts_text, status_counts

    matplotlib.use("Agg")
    folder.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    recordings = {r["recording"]: r for r in rows}
    counts = status_counts(rows) if counts is None else counts
    floor = [r for r in rows if r["location"] == "floor"]
    with_a8 = sorted((r for r in floor if r["a8"] is not None), key=lambda r: r["a8"], reverse=True)
    lines = [f"{sum(counts.values())} recording(s): {counts_text(counts)}"]
    if with_a8:
        _exposure_plot(floor, folder / "exposure_distribution.png")
        _worst_plot(with_a8[:WORST_COUNT], folder / "worst_recordings.png")
        written += [folder / "exposure_distribution.png", folder / "worst_recordings.png"]
        lines.append("")
        lines.append(f"highest A(8) (floor values, m/s^2; EU action {EU_A8_ACTION:g}, limit {EU_A8_LIMIT:g}):")
        lines += [f"  {r['a8']:8.4g}  daily VDV {r['daily_vdv'] or math.nan:8.4g}  {r['recording']}"
                  for r in with_a8[:WORST_COUNT]]
    sth = [r for r in floor if r["sth_peak_gain"] is not None]
    if sth and any(r["speed_mps"] is not None or r["road_class"] is not None for r in sth):
        _sth_plot(sth, folder / "sth_peak.png")
        written.append(folder / "sth_peak.png")
    else:
        lines.append("")
        lines.append("no STH peak plot: no processed recording carries a vehicle speed or road class")
    failed = [r for r in recordings.values() if r["status"] != Status.OK.value]
    if failed:
        lines.append("")
        lines.append("not processed:")
        lines += [f"  {r['status']}: " + (r["error"] if r["error"].startswith(r["recording"]) else
                                          f"{r['recording']}: {r['error']}") for r in failed]
    (folder / "summary.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    written.append(folder / "summary.txt")
    for stale in set(SUMMARY_FILES) - {p.name for p in written}:
        (folder / stale).unlink(missing_ok=True)
    return written
