"""Offline processing of recorded bags through the occupant node's live pipeline: no ROS.

Modules, each knowing only those above it:
    files: what ``process`` writes, by name (light: the command checks its folders first).
    accounting: the accounting totals of a report (from the one count of drops, ``live.drops.Dropped``).
    bag_process: the live pipeline over a bag (:func:`process_bag`): output bag, :class:`ProcessResult`.
    location_report, report: :class:`ProcessReport`, the typed report of one recording (report.json):
        built from a ProcessResult, written, read back; its STH-peak rule and dropped counts.
    plots: the PNG plots of a recording (and the curves they draw).
    report_page: report.html, the recording's report to open in a browser.
    recording: ``process`` on one recording (:func:`process_recording`): the output folder.
    summary: summary.txt and summary.json over several recordings.
    compare: a live node's recorded outputs against the offline ones (``process --compare``).

Typical use::

    from seated_occupant.offline import ProcessReport, process_recording
    report = process_recording("road_bag", out_dir=Path("out/road_bag"))   # report.json and plots there
    print(report.sth_peak(), report.dropped().total)
    again = ProcessReport.read("out/road_bag/report.json")                  # no numpy needed to read it

The names below are imported on first use (module ``__getattr__``), so reading a report loads no numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seated_occupant._lazy import lazy_exports

if TYPE_CHECKING:
    from seated_occupant.offline.accounting import Accounting
    from seated_occupant.offline.bag_process import (
        ProcessOptions,
        ProcessResult,
        choose_topic,
        live_settings,
        occupant_provenance,
        process_bag,
    )
    from seated_occupant.offline.compare import TopicComparison, compare_output_bags
    from seated_occupant.offline.files import (
        OWNED_NAMES,
        PLOT_FILES,
        REPORT_FILE,
        REPORT_PAGE_FILE,
        output_name,
        owned_names,
    )
    from seated_occupant.offline.location_report import AxisValues, HealthValues, LocationReport
    from seated_occupant.offline.recording import process_recording
    from seated_occupant.offline.report import ProcessReport, SthPeak, SthPeakSource

_HOMES = {
    "accounting": ("Accounting",),
    "bag_process": ("ProcessOptions", "ProcessResult", "choose_topic", "live_settings", "occupant_provenance",
                    "process_bag"),
    "compare": ("TopicComparison", "compare_output_bags"),
    "files": ("OWNED_NAMES", "PLOT_FILES", "REPORT_FILE", "REPORT_PAGE_FILE", "output_name", "owned_names"),
    "location_report": ("AxisValues", "HealthValues", "LocationReport"),
    "recording": ("process_recording",),
    "report": ("ProcessReport", "SthPeak", "SthPeakSource"),
}
__all__ = [
    "OWNED_NAMES",
    "PLOT_FILES",
    "REPORT_FILE",
    "REPORT_PAGE_FILE",
    "Accounting",
    "AxisValues",
    "HealthValues",
    "LocationReport",
    "ProcessOptions",
    "ProcessReport",
    "ProcessResult",
    "SthPeak",
    "SthPeakSource",
    "TopicComparison",
    "choose_topic",
    "compare_output_bags",
    "live_settings",
    "occupant_provenance",
    "output_name",
    "owned_names",
    "process_bag",
    "process_recording",
]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _HOMES)
