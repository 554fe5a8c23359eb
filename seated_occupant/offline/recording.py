"""``process`` on one recording as a library call (the command and the fleet call it): the output folder.

:func:`process_recording` runs :func:`~seated_occupant.offline.bag_process.process_bag` into a staging
folder, builds the :class:`~seated_occupant.offline.report.ProcessReport`, draws the plots
(:mod:`.plots`), writes report.json and, with the plots, report.html (:mod:`.report_page`), and the folder
is swapped in whole (:class:`~seated_occupant.io.outdir.OutputFolder`). It returns the report.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.io.bag_reader import open_bag
from seated_occupant.offline.bag_process import ProcessOptions, live_settings, process_bag
from seated_occupant.offline.files import REPORT_FILE, REPORT_PAGE_FILE, owned_names
from seated_occupant.offline.measured_outputs import add_measured_outputs
from seated_occupant.offline.report import ProcessReport

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    import numpy as np

    from seated_occupant.comfort.transfer_paths import MeasuredPath
    from seated_occupant.offline.bag_process import ProcessResult

__all__ = ["head_topic", "process_recording"]


def process_recording(bag: str | Path, *, out_dir: Path | None = None, topic: str | None = None,
                      namespace: str = "", params: Sequence[str] = (), occupant_file: str | Path | None = None,
                      salvage: bool = False, write_bag: bool = True, plots: bool = True, force: bool = False,
                      tool: str = "process", progress: Callable[[float, float], None] | None = None,
                      sensors: Sequence[tuple[str, str]] = ()) -> ProcessReport:
    """Run ``process`` on one recording and return its report (what report.json holds).

    ``out_dir``: the recording's output folder (``outputs/`` bag, ``report.json``, plots), an
    :class:`~seated_occupant.io.outdir.OutputFolder`: built under a temporary name beside it and swapped in
    when complete, so it is whole or absent. This package's earlier output there is replaced only with
    ``force`` (OutputExistsError otherwise); a folder it did not make is refused (OutputFolderError), and
    with ``force`` gets the new files beside the user's, none of theirs deleted. None: nothing is
    written, the report only. ``write_bag`` / ``plots``: leave out the output bag or the plots.
    ``params``, ``occupant_file``: the node parameters (``NAME=VALUE``) and occupant file; ``progress`` is
    called with (seconds done, seconds in the bag); ``sensors``: the extra sensors' topics named by option
    (``--sensor NAME=TOPIC``; the standard topics need none).
    """
    from seated_occupant import __version__
    from seated_occupant.io.outdir import OutputFolder
    from seated_occupant.offline.plots import write_plots
    from seated_occupant.offline.report_page import write_report_page

    settings = live_settings(params, occupant_file=occupant_file)
    options = {"topic": topic, "namespace": namespace, "param": list(params),
               "occupant": None if occupant_file is None else str(occupant_file), "salvage": salvage,
               **({"sensor": [f"{s}={t}" for s, t in sensors]} if sensors else {})}
    provenance = {"seated_occupant.tool": tool, "seated_occupant.input": str(Path(bag).resolve()),
                  "seated_occupant.options": json.dumps(options), "seated_occupant.version": __version__}
    process_options = ProcessOptions(topic=topic, namespace=namespace, settings=settings, salvage=salvage,
                                     sensors=tuple(sensors))
    report_progress: Callable[[float], None] | None = None
    if progress is not None:
        info = open_bag(bag, salvage=salvage)
        total_s = (info.end_ns - info.start_ns) * 1e-9
        report_progress = lambda done_s: progress(done_s, total_s)  # noqa: E731 - a closure over the total
    if out_dir is None:
        result = process_bag(bag, None, process_options, provenance=provenance, progress=report_progress)
        return add_measured_outputs(ProcessReport.from_result(result, options=options, tool=tool), None,
                                    model_check=result.model_checks, head_topic=head_topic(result))
    out_dir = Path(out_dir)
    with OutputFolder(out_dir, tool=tool, version=__version__, force=force, own_needs_force=True,
                      owned_names=owned_names(write_bag=write_bag, plots=plots)) as staging:
        result = process_bag(bag, staging / "outputs" if write_bag else None, process_options,
                             provenance=provenance, progress=report_progress)
        drawn = tuple(str(out_dir / p.name) for p in write_plots(result, staging)) if plots else None
        report = ProcessReport.from_result(result, options=options, tool=tool, output_dir=out_dir, plots=drawn)
        report = add_measured_outputs(report, staging if plots else None, model_check=result.model_checks,
                                      head_topic=head_topic(result), seat_factor=result.seat_factor,
                                      transmissibilities=result.transmissibilities,
                                      references=_model_reference(result), start_ns=result.start_ns,
                                      shown_dir=out_dir)  # nothing without the sensors
        (staging / REPORT_FILE).write_text(report.to_json())
        if plots:  # the page goes with the plots: --no-plots writes report.json alone
            write_report_page(report, result, staging / REPORT_PAGE_FILE)
    return report


def head_topic(result: ProcessResult) -> str | None:
    """The head sensor's topic as read (the identify command names it), or None without one."""
    head = result.sensors.get("head")
    topic = None if head is None else head.get("topic")
    return topic if isinstance(topic, str) else None


def _model_reference(result: ProcessResult) -> dict[MeasuredPath, tuple[np.ndarray, np.ndarray]]:
    """The model's linear STH as the reference of the measured floor-to-head path (its gain on its bins)."""
    from seated_occupant.comfort.transfer_paths import MeasuredPath

    if result.linear_sth is None or MeasuredPath.FLOOR_TO_HEAD not in result.transmissibilities:
        return {}
    return {MeasuredPath.FLOOR_TO_HEAD: (result.linear_sth[0], result.linear_sth[1])}

