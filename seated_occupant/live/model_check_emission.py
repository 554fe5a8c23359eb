"""The model check's messages: its topics and how a :class:`ModelCheckSnapshot` becomes them (no ROS).

The emission step (:meth:`seated_occupant.live.emission.Emitter.emit`) hands a model-check snapshot here.
Every topic is relative, stamped with the snapshot's stamp and the output ``frame_id``; a Vector3 with a
non-finite value is not published (the project's rule), so a ratio topic waits while an axis has no ratio.
The verdict's change is an event: WARN when measured / predicted head a_w over the window leaves
[1 / ``model_check_ratio``, ``model_check_ratio``], INFO when it returns.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from seated_occupant.live.outputs import ArrayData, Emission, EventKind, EventLevel, PipelineEvent, Vector3Data
from seated_occupant.live.topics import QosKind, TopicSpec

if TYPE_CHECKING:
    from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot

__all__ = ["MODEL_CHECK_TOPICS", "emit_model_check"]

_RATE = "every metrics_period_s of stamp time, with a head sensor and the model"
_HEAD = "x fore-aft, y 0 (planar model), z vertical, Wk on x and z (the head location's convention)"
_VECTOR = "geometry_msgs/msg/Vector3Stamped"


def _vector_topic(name: str, units: str, content: str) -> TopicSpec:
    return TopicSpec(f"model_check/{name}", _VECTOR, QosKind.RELIABLE, units, "frame_id", _RATE, content)


HEAD_RMS_MEASURED = _vector_topic("head_rms_measured", "m/s^2", f"measured head a_w over the sliding window "
                                  f"(sth_window_s); {_HEAD}")
HEAD_RMS_PREDICTED = _vector_topic("head_rms_predicted", "m/s^2", "the model's predicted head a_w over the same "
                                   f"window; {_HEAD}")
HEAD_RMS_RATIO = _vector_topic("head_rms_ratio", "1", "measured / predicted head a_w over the window: x, y 0, z; "
                               "not published while an axis's predicted a_w is below 0.05 m/s^2")
HEAD_RMS_RATIO_CUMULATIVE = _vector_topic("head_rms_ratio_cumulative", "1", "measured / predicted head a_w since "
                                          "the start, as head_rms_ratio")
STH_BAND_ERROR = _vector_topic("sth_band_error", "1", "measured STH (floor z to measured head z, sliding window) "
                               "against the model's linear STH: r.m.s. of the gain error (measured gain / model "
                               "gain - 1) over the excited, coherent bins of x 0.5-2 Hz, y 2-8 Hz, z 8-20 Hz; not "
                               "published while a band has no such bin")
STH_COMPARISON = TopicSpec(
    "model_check/sth", "std_msgs/msg/Float64MultiArray", QosKind.RELIABLE, "Hz, 1, 1, 1", "", _RATE,
    "measured STH over the sliding window beside the model's on its excited, coherent bins: rows frequency_hz, "
    "measured_gain, model_gain, coherence (layout dim[0] labels them, dim[1] 'bin')")
MODEL_CHECK_TOPICS = (HEAD_RMS_MEASURED, HEAD_RMS_PREDICTED, HEAD_RMS_RATIO, HEAD_RMS_RATIO_CUMULATIVE,
                      STH_BAND_ERROR, STH_COMPARISON)
"""Every topic of the model check, in order of first emission."""


def _vector(emissions: list[Emission], topic: TopicSpec, stamp: int, frame: str,
            values: tuple[float, float, float]) -> None:
    if all(math.isfinite(v) for v in values):  # never a non-finite value
        emissions.append(Emission(topic, stamp, frame, Vector3Data(*values)))


def emit_model_check(snapshot: ModelCheckSnapshot, frame: str, emissions: list[Emission],
                     events: list[PipelineEvent]) -> None:
    """Append the snapshot's messages to ``emissions`` and its verdict change to ``events``."""
    stamp = snapshot.stamp_ns
    if snapshot.window is not None:
        _vector(emissions, HEAD_RMS_MEASURED, stamp, frame, snapshot.window.measured)
        _vector(emissions, HEAD_RMS_PREDICTED, stamp, frame, snapshot.window.predicted)
        _vector(emissions, HEAD_RMS_RATIO, stamp, frame, snapshot.window.ratio)
    _vector(emissions, HEAD_RMS_RATIO_CUMULATIVE, stamp, frame, snapshot.cumulative.ratio)
    sth = snapshot.sth_window
    if sth is not None:
        errors = tuple(row.rms_relative_error for row in sth.band_errors)
        if len(errors) == 3:
            _vector(emissions, STH_BAND_ERROR, stamp, frame, (errors[0], errors[1], errors[2]))
        used = sth.used
        if used.any():
            est = sth.estimate
            curve = np.vstack([est.frequencies_hz[used], np.abs(est.h1[used]), np.abs(sth.model[used]),
                               est.coherence[used]])
            emissions.append(Emission(STH_COMPARISON, stamp, frame, ArrayData(
                ("frequency_hz", "measured_gain", "model_gain", "coherence"), "bin", curve)))
    if snapshot.changed:
        level = EventLevel.WARN if snapshot.out_of_range else EventLevel.INFO
        events.append(PipelineEvent(level, f"model check: {snapshot.status_text}", stamp, EventKind.MODEL_CHECK))
