"""The one call from a fleet task into the per-recording ``process`` pipeline.

:func:`process_recording` is the default processor of every fleet task. It runs exactly what ``process
BAG`` runs, the same library call (:func:`seated_occupant.offline.recording.process_recording`) with the
same topic, namespace, node parameters, occupant file and salvage options, and returns process's report
(the :class:`~seated_occupant.offline.report.ProcessReport` that ``process`` writes as report.json) plus the
recording's own metadata. Then
:func:`seated_occupant.fleet.rows.rows_from_report` turns it into rows. Without ``--reports`` nothing is
written (no output bag, no plots); with it the output folder of ``process`` (output bag, report.json, plots)
goes to ``report_dir``.

The report fields fleet reads (see :mod:`seated_occupant.offline.report`): ``duration_s``,
``grid_rate_hz``, ``samples``, ``accounting`` (dropped, invalid, gaps bridged, model restarts), ``sensor``,
``locations.<floor|seat|trunk|head>`` (the comfort command's layout: ``axes.<x|y|z>.metrics.<rms|vdv|mtvv|
crest_factor>.value``, ``motion_sickness.msdv``, ``total_value``, ``comfort.reactions``, ``health.a8``,
``health.daily_vdv`` and their EU zones), ``sth_peak_whole_record`` (or the live ``sth_peak``).
``recording_metadata`` (``road_class``, ``speed_mps``) is added here from the bag's custom_data, where the
recording carries them (``make_bag`` writes ``road_class`` and ``speed_m_s``).

A processor is named ``module:function`` (:data:`DEFAULT_PROCESSOR`) so a worker imports it by name; it is
called as ``function(path, options=..., occupant_file=..., report_dir=...)`` and raises on a recording it
cannot process (the message becomes the row's error text).
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from seated_occupant.offline.report import ProcessReport, RecordingMetadata

__all__ = ["DEFAULT_PROCESSOR", "PROCESS_OPTIONS", "Processor", "load_processor", "process_recording"]

Processor = Callable[..., "ProcessReport | Mapping[str, object]"]
DEFAULT_PROCESSOR = "seated_occupant.fleet.adapter:process_recording"
#: The process options a fleet passes through, with their defaults (process's own).
PROCESS_OPTIONS: Mapping[str, Any] = {"topic": None, "namespace": "", "param": [], "salvage": False}


def _recording_metadata(path: str) -> RecordingMetadata:
    """Road class and vehicle speed from the bag's custom_data, where it carries them."""
    from seated_occupant.errors import BagError
    from seated_occupant.io.bag_reader import open_bag
    from seated_occupant.offline.report import RecordingMetadata

    try:
        custom = open_bag(path).custom_data
    except BagError:
        return RecordingMetadata(None, None)
    speed = custom.get("speed_m_s", custom.get("speed_mps"))
    try:
        speed_mps = float(speed) if speed not in (None, "") else None
    except ValueError:
        speed_mps = None
    return RecordingMetadata(custom.get("road_class") or None, speed_mps)


def process_recording(path: str, *, options: Mapping[str, Any], occupant_file: str,
                      report_dir: str | None) -> ProcessReport:  # Any: JSON/YAML-ready values of mixed types
    """Run the ``process`` pipeline on one recording and return its report, with the recording's metadata.

    ``report_dir``: where ``process``'s output folder for this recording goes (output bag, report.json,
    plots; ``--reports``; replaced when a rerun redoes the recording), or None to compute the report only
    (no output bag, no plots, nothing written).
    """
    from seated_occupant.offline.files import output_name
    from seated_occupant.offline.recording import process_recording as process

    unknown = sorted(set(options) - set(PROCESS_OPTIONS))
    if unknown:
        raise ParameterError(f"fleet options: unknown {', '.join(unknown)}; known: {', '.join(PROCESS_OPTIONS)}")
    chosen = {**PROCESS_OPTIONS, **options}
    out_dir = None
    if report_dir is not None:
        Path(report_dir).mkdir(parents=True, exist_ok=True)
        out_dir = Path(report_dir) / output_name(path)
    report = process(
        path, out_dir=out_dir, topic=chosen["topic"], namespace=chosen["namespace"], params=list(chosen["param"]),
        occupant_file=occupant_file, salvage=chosen["salvage"], force=True, tool="process")
    return dataclasses.replace(report, recording_metadata=_recording_metadata(path))


def load_processor(name: str) -> Processor:
    """The function named ``module:function`` (imported on the worker that runs the task)."""
    module_name, _, function_name = name.partition(":")
    if not module_name or not function_name:
        raise ParameterError(f"processor {name!r}: expected 'module:function'")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise ParameterError(f"processor {name!r}: cannot import {module_name!r} ({error})") from None
    function = getattr(module, function_name, None)
    if not callable(function):
        raise ParameterError(f"processor {name!r}: {module_name} has no function {function_name!r}")
    return cast("Processor", function)
