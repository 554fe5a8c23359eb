"""The one call from a fleet task into the per-recording ``process`` pipeline.

:func:`process_recording` is the default processor of every fleet task. It must run exactly what
``process BAG`` runs (same topics, options and occupant file) and return its report dictionary, which
:func:`seated_occupant.fleet.rows.rows_from_report` turns into rows. The fields read from the report:

    duration_s, sample_rate_hz                 of the floor signal
    samples: {processed, dropped, invalid}     counts
    locations: {floor|trunk|head: <comfort --json fields: axes.<x|y|z>.metrics.{rms, vdv, mtvv,
               crest_factor}.value, total_value | weighted_rss, motion_sickness.msdv, comfort.reactions,
               health.{a8, a8_eu_2002_44, daily_vdv, vdv_eu_2002_44}>}
    sth_peak: {frequency_hz, gain}
    recording_metadata: {road_class, speed_mps}   where the recording carries them

A processor is named ``module:function`` (:data:`DEFAULT_PROCESSOR`) so a worker imports it by name; it is
called as ``function(path, options=..., occupant_file=..., report_dir=...)`` and raises on a recording it
cannot process (the message becomes the row's error text).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

from seated_occupant.errors import ParameterError

__all__ = ["DEFAULT_PROCESSOR", "Processor", "load_processor", "process_recording"]

Processor = Callable[..., Mapping[str, Any]]
DEFAULT_PROCESSOR = "seated_occupant.fleet.adapter:process_recording"


class ProcessPipelineMissing(RuntimeError):
    """The ``process`` library function is not part of this installation."""


def process_recording(path: str, *, options: Mapping[str, Any], occupant_file: str,
                      report_dir: str | None) -> Mapping[str, Any]:
    """Run the ``process`` pipeline on one recording and return its report dictionary.

    ``report_dir``: where ``process`` writes the output bag, report and plots (``--reports``), or None for
    the report dictionary only.
    """
    # The process pipeline (issue 8) has not landed on this branch: say so instead of inventing numbers.
    raise ProcessPipelineMissing(
        f"{path}: the per-recording process pipeline (seated_occupant process, issue 8) is not installed in "
        "this version of seated_occupant; fleet cannot compute comfort rows without it")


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
    return function
