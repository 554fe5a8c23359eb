"""What ``process`` writes, by name: light (no numpy), so the command checks its output folders first.

``DIR/<output_name(bag)>/`` holds :data:`REPORT_FILE`, the output bag ``outputs/``, the plots
(:data:`PLOT_FILES`) and, with them, :data:`REPORT_PAGE_FILE` (the report to open in a browser); ``DIR``
itself holds :data:`SUMMARY_FILES`.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["MEASURED_PLOT_FILES", "OWNED_NAMES", "PLOT_FILES", "REPORT_FILE", "REPORT_PAGE_FILE", "SUMMARY_FILES",
           "output_name", "owned_names"]

REPORT_FILE = "report.json"
REPORT_PAGE_FILE = "report.html"  # written with the plots (--no-plots leaves both out): offline/report_page.py
PLOT_FILES = ("time_history.png", "running_rms.png", "sth.png", "weighted_spectra.png")
MEASURED_PLOT_FILES = ("seat_factor.png", "transmissibilities.png", "model_check.png")
"""The measured-motion plots (offline/measured_plots.py), drawn where the recording has those sensors."""
OWNED_NAMES = (REPORT_FILE, "outputs", *PLOT_FILES, *MEASURED_PLOT_FILES, REPORT_PAGE_FILE)
"""What ``process`` writes into a recording's folder (for :class:`~seated_occupant.io.outdir.OutputFolder`)."""
SUMMARY_FILES = ("summary.json", "summary.txt")
"""What ``process`` writes into its ``--out`` folder beside the recordings' folders."""


def output_name(bag: str | Path) -> str:
    """The name of a recording's output folder (the bag folder's or .mcap file's name)."""
    return Path(bag).name.removesuffix(".mcap") or "bag"


def owned_names(*, write_bag: bool = True, plots: bool = True) -> tuple[str, ...]:
    """The names a run of ``process`` may write into a recording's folder (checked before the work)."""
    return (REPORT_FILE, *(("outputs",) if write_bag else ()),
            *((*PLOT_FILES, *MEASURED_PLOT_FILES, REPORT_PAGE_FILE) if plots else ()))
