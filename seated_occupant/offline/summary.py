"""``process``'s summary of several recordings: summary.txt (one line per recording) and summary.json.

Every value comes from the recordings' :class:`~seated_occupant.offline.report.ProcessReport`: the floor and
head vertical a_w, the sensor location's total value, the dropped samples (every reason,
:meth:`~seated_occupant.offline.report.ProcessReport.dropped`) and the recording's STH peak (the one rule,
:meth:`~seated_occupant.offline.report.ProcessReport.sth_peak`). Light: no numpy.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.comfort.axes import Axis
from seated_occupant.offline.files import REPORT_FILE

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.offline._json import JsonValue
    from seated_occupant.offline.report import ProcessReport

__all__ = ["SUMMARY_HEADER", "claims_note", "summary_document", "summary_row"]

SUMMARY_HEADER = (f"{'bag':<32}{'duration s':>11}{'samples':>10}{'dropped':>9}{'floor a_w z':>12}"
                  f"{'head a_w z':>11}{'a_v':>8}{'STH peak':>16}")


def _name(report: ProcessReport) -> str:
    return Path(report.file or "?").name


def summary_row(report: ProcessReport) -> str:
    """One line of the summary table (under :data:`SUMMARY_HEADER`)."""
    def z(location: str) -> str:
        entry = report.locations.get(location)
        axis = None if entry is None else entry.axes.get(Axis.Z)
        value = None if axis is None else axis.rms
        return "-" if value is None else f"{value:.4g}"

    peak = report.sth_peak()
    peak_text = "-" if peak is None else f"{peak.gain:.3g} @ {peak.frequency_hz:.3g} Hz"
    total = report.total_value()
    name = _name(report)
    return (f"{name[:31]:<32}{report.duration_s:>11.1f}{report.samples:>10}{report.dropped().total:>9}"
            f"{z('floor'):>12}{z('head'):>11}{'-' if total is None else f'{total:.3g}':>8}{peak_text:>16}")


def claims_note(report: ProcessReport) -> str | None:
    """A line saying what the bag's description claims, where it differs from what was read (a salvaged bag)."""
    claims = report.claims
    if claims is None or not claims.differs(report.samples, report.duration_s):
        return None
    return (f"{_name(report)}: read {report.samples} samples over {report.duration_s:.1f} s; "
            f"{claims.source or 'the bag'} lists {claims.messages} messages over {claims.duration_s or 0.0:.1f} s")


def summary_document(reports: Sequence[ProcessReport], *, tool: str) -> dict[str, JsonValue]:
    """summary.json: per recording its file, report, total value, STH peak, input counts and accounting, and the
    first recording's provenance."""
    bags: list[JsonValue] = []
    for r in reports:
        peak = r.sth_peak()
        bags.append({"file": r.file, "report": str(Path(r.output_bag or ".").parent / REPORT_FILE),
                     "total_value": r.total_value(), "sth_peak": None if peak is None else peak.to_dict(),
                     "input": dict(r.input), "accounting": r.accounting.to_dict()})
    provenance = reports[0].provenance if reports else None
    return {"tool": tool, "bags": bags, "provenance": {} if provenance is None else provenance.to_dict()}
