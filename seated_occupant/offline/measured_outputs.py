"""``process``'s measured-motion outputs of one recording, from the library results: plots and report block.

:func:`add_measured_outputs` takes what the measured stages give over a recording (the field SEAT over
time, the whole-record measured transmissibilities, the model-check snapshots), draws their plots into the
recording's folder (:mod:`.measured_plots`) and returns the report with the ``model_check`` block
(:mod:`.model_check_report`) and the plots listed. Whatever is not given is left out, so a floor-only
recording's report and plots are unchanged.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from seated_occupant.offline.measured_plots import write_measured_plots
from seated_occupant.offline.model_check_report import model_check_block

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence
    from pathlib import Path

    from seated_occupant.comfort.seat_factor import SeatFactorSnapshot
    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.comfort.transmissibility import TransmissibilityEstimate
    from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
    from seated_occupant.offline.measured_plots import Curve
    from seated_occupant.offline.report import ProcessReport

__all__ = ["add_measured_outputs"]


def add_measured_outputs(report: ProcessReport, folder: Path | None, *, head_topic: str | None = None,
                         seat_factor: Sequence[tuple[float, SeatFactorSnapshot]] | None = None,
                         transmissibilities: Mapping[MeasuredPath, TransmissibilityEstimate] | None = None,
                         references: Mapping[MeasuredPath, Curve] | None = None,
                         model_check: Sequence[ModelCheckSnapshot] | None = None, start_ns: int = 0,
                         shown_dir: Path | None = None) -> ProcessReport:
    """The report with the measured outputs added: the plots drawn into ``folder`` (None: none drawn) and
    listed under ``shown_dir`` (the folder's final name, as :func:`~seated_occupant.offline.recording.
    process_recording` lists its plots; default ``folder``), and ``model_check`` from the last snapshot
    (``head_topic`` names the head sensor's topic in the identify command)."""
    block, plots = report.model_check, report.plots
    if model_check:
        provenance = report.provenance
        occupant = None if provenance is None or provenance.occupant is None else provenance.occupant.file
        block = model_check_block(
            model_check[-1], bag=report.file or "BAG", floor_topic=report.topic or "/imu",
            head_topic=head_topic or "/head_imu", occupant_file=occupant)
    if folder is not None:
        high = None if report.provenance is None else report.provenance.settings.get("sth_band_high_hz")
        band_high = float(high) if isinstance(high, (int, float)) else 20.0
        drawn = write_measured_plots(folder, title=(report.file or "recording").rstrip("/").rsplit("/", 1)[-1],
                                     seat_factor=seat_factor, transmissibilities=transmissibilities,
                                     references=references, model_check=model_check, start_ns=start_ns,
                                     band_high_hz=band_high)
        if drawn:
            where = shown_dir if shown_dir is not None else folder
            plots = (*(report.plots or ()), *(str(where / p.name) for p in drawn))
    if block is report.model_check and plots is report.plots:
        return report
    return dataclasses.replace(report, model_check=block, plots=plots)
