"""report.json's ``model_check`` block: the model's predicted head against the measured head of a recording.

:func:`model_check_block` writes it from the last
:class:`~seated_occupant.live.model_check_snapshot.ModelCheckSnapshot` of a run; :func:`identify_command`
is the command that fits the occupant to this recording's measured STH (``analyze identify --bag``, the
seat floor and the head topics). The layout::

    "model_check": {"note", "ratio_limit", "in_range",
                    "head_rms": {"window" | null, "cumulative": {"duration_s",
                                 "measured", "predicted": {"x", "z": {"value", "unit"}}, "ratio": {"x", "z"}}},
                    "sth": {"source", "segments", "method", "bands": [BandError.as_dict()]} | null,
                    "identify": {"command", "note"}}

A ratio is null where the predicted a_w is below 0.05 m/s^2. Light: no numpy.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Mapping
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from seated_occupant.live.model_check_snapshot import HeadRmsComparison, ModelCheckSnapshot
    from seated_occupant.offline._json import JsonValue

__all__ = ["FLEET_COLUMNS", "IDENTIFY_NOTE", "MODEL_CHECK_NOTE", "fleet_values", "identify_command",
           "model_check_block"]

MODEL_CHECK_NOTE = ("the model's predicted head (driven by the floor) against the measured head sensor: a_w with Wk "
                    "on x and z (the head location's convention; ISO 2631-1 has no weighting for the head), ratio "
                    "measured / predicted; the measured STH (floor z to head z) against the model's linear STH, "
                    "relative error of |H1| per band over the excited, coherent bins")
IDENTIFY_NOTE = ("fits the occupant's stiffness and damping (paper Eqs. 10-13) to this recording's measured STH; "
                 "the fitted occupant file can then be given to process with --occupant")


def identify_command(bag: str, *, floor_topic: str, head_topic: str, occupant_file: str | None = None,
                     out_dir: str | None = None) -> str:
    """``ros2 run seated_occupant analyze identify --bag BAG --floor-topic F --head-topic H`` (and the occupant
    the run used as the fit's start, and an output folder, where given), shell-quoted."""
    words = ["ros2", "run", "seated_occupant", "analyze", "identify", "--bag", bag, "--floor-topic", floor_topic,
             "--head-topic", head_topic]
    if occupant_file:
        words += ["--occupant", occupant_file]
    if out_dir:
        words += ["--out", out_dir]
    return shlex.join(words)


def _axes(values: tuple[float, float, float], unit: str | None) -> dict[str, JsonValue]:
    out: dict[str, JsonValue] = {}
    for axis, value in (("x", values[0]), ("z", values[2])):
        number = value if math.isfinite(value) else None
        out[axis] = number if unit is None else {"value": number, "unit": unit}
    return out


def _head_rms(comparison: HeadRmsComparison) -> dict[str, JsonValue]:
    return {"duration_s": comparison.duration_s, "measured": _axes(comparison.measured, "m/s^2"),
            "predicted": _axes(comparison.predicted, "m/s^2"), "ratio": _axes(comparison.ratio, None)}


def model_check_block(snapshot: ModelCheckSnapshot, *, bag: str, floor_topic: str, head_topic: str,
                      occupant_file: str | None = None) -> dict[str, JsonValue]:
    """The object under report.json's ``model_check`` key (module docstring): the STH of the whole record
    where the run kept it, else of the last window."""
    sth = snapshot.sth_record if snapshot.sth_record is not None else snapshot.sth_window
    sth_block: JsonValue = None
    if sth is not None:
        s = sth.estimate.settings
        sth_block = {"source": "whole record" if snapshot.sth_record is not None else "last window",
                     "segments": sth.estimate.n_averages,
                     "method": f"H1, {s.window.value.capitalize()}, {s.overlap * 100:g} % overlap, "
                               f"{s.resolution_hz:g} Hz, floor z to measured head z on the head's grid",
                     "bands": [row.as_dict() for row in sth.band_errors]}
    return {
        "note": MODEL_CHECK_NOTE, "ratio_limit": snapshot.ratio_limit, "in_range": snapshot.in_range,
        "head_rms": {"window": None if snapshot.window is None else _head_rms(snapshot.window),
                     "cumulative": _head_rms(snapshot.cumulative)},
        "sth": sth_block,
        "identify": {"command": identify_command(bag, floor_topic=floor_topic, head_topic=head_topic,
                                                 occupant_file=occupant_file),
                     "note": IDENTIFY_NOTE}}


#: The fleet table's columns of the block: (column, path in the block) (fleet.schema describes them).
FLEET_COLUMNS: tuple[tuple[str, tuple[str | int, ...]], ...] = (
    ("head_rms_ratio_x", ("head_rms", "cumulative", "ratio", "x")),
    ("head_rms_ratio_z", ("head_rms", "cumulative", "ratio", "z")),
    ("sth_gain_error_0_5_2_hz", ("sth", "bands", 0, "rms_relative_error")),
    ("sth_gain_error_2_8_hz", ("sth", "bands", 1, "rms_relative_error")),
    ("sth_gain_error_8_20_hz", ("sth", "bands", 2, "rms_relative_error")),
)


def fleet_values(block: Mapping[str, object] | None) -> dict[str, float | None]:
    """The fleet columns of a report's ``model_check`` block (all None without one, or where a value is null)."""
    out: dict[str, float | None] = {}
    for column, path in FLEET_COLUMNS:
        node: object = block
        for key in path:
            if isinstance(key, int):
                node = node[key] if isinstance(node, list) and len(node) > key else None
            else:
                node = node.get(key) if isinstance(node, Mapping) else None
        out[column] = float(node) if isinstance(node, (int, float)) and not isinstance(node, bool) else None
    return out
