"""``seated_occupant.analysis.bag_process`` as it was before offline processing moved to
:mod:`seated_occupant.offline`: the same names, and :func:`process_recording` returning report.json's
content as a dict (the typed call, :func:`seated_occupant.offline.recording.process_recording`, returns a
:class:`~seated_occupant.offline.report.ProcessReport`). New code imports from :mod:`seated_occupant.offline`.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, ParamSpec

from seated_occupant.offline import recording
from seated_occupant.offline.bag_process import (
    ProcessOptions,
    ProcessResult,
    choose_topic,
    live_settings,
    occupant_provenance,
    process_bag,
)
from seated_occupant.offline.files import OWNED_NAMES, PLOT_FILES, REPORT_FILE, output_name, owned_names

if TYPE_CHECKING:
    from collections.abc import Callable

    from seated_occupant.offline._json import JsonValue
    from seated_occupant.offline.report import ProcessReport

__all__ = ["OWNED_NAMES", "PLOT_FILES", "REPORT_FILE", "ProcessOptions", "ProcessResult", "choose_topic",
           "live_settings", "occupant_provenance", "output_name", "owned_names", "process_bag", "process_recording"]

_Options = ParamSpec("_Options")


def _as_dict(run: Callable[_Options, ProcessReport]) -> Callable[_Options, dict[str, JsonValue]]:
    @functools.wraps(run)
    def as_dict(*args: _Options.args, **kwargs: _Options.kwargs) -> dict[str, JsonValue]:
        return run(*args, **kwargs).to_dict()

    return as_dict


process_recording = _as_dict(recording.process_recording)
