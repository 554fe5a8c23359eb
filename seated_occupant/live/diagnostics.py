"""The node's diagnostic status, built without ROS from the pipeline's counts and the processing times.

:class:`DiagnosticsReporter` is called once per wall-clock period (1 s): it compares the counts with the
previous report and gives OK, WARN or ERROR with every reason, plus the counts as key/value text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from seated_occupant.live.drops import Dropped
from seated_occupant.live.measured_snapshots import MeasuredComfortSnapshot
from seated_occupant.live.model_check_snapshot import ModelCheckSnapshot
from seated_occupant.live.status import LOW_RATE_WARN_HZ, STATUS_COUNTS, PipelineStatus

__all__ = ["ERROR", "OK", "STALE_AFTER_S", "WARN", "DiagnosticData", "DiagnosticsReporter"]

OK, WARN, ERROR = 0, 1, 2  # diagnostic_msgs/DiagnosticStatus levels
STALE_AFTER_S = 2.0


class DiagnosticData(NamedTuple):
    """diagnostic_msgs/DiagnosticStatus: level, name, message, hardware_id and (key, value) pairs."""

    level: int
    name: str
    message: str
    hardware_id: str
    values: tuple[tuple[str, str], ...]


@dataclass
class ProcessingTimes:
    """Wall-clock processing time per input message over one report period."""

    count: int = 0
    total_s: float = 0.0
    max_s: float = 0.0

    def record(self, seconds: float) -> None:
        """Add one message's processing time (s)."""
        self.count += 1
        self.total_s += seconds
        self.max_s = max(self.max_s, seconds)

    def record_batch(self, seconds: float, count: int) -> None:
        """Add ``count`` messages processed together in ``seconds``: each counts its share (the max is of
        the shares, not of the batch)."""
        if count > 0:
            self.count += count
            self.total_s += seconds
            self.max_s = max(self.max_s, seconds / count)


_COUNTS = STATUS_COUNTS


class DiagnosticsReporter:
    """One status per call of :meth:`report`, with reasons from the counts since the previous call."""

    def __init__(self, name: str, hardware_id: str) -> None:
        self.name, self.hardware_id = name, hardware_id
        self._previous = dict.fromkeys(_COUNTS, 0)
        self.times = ProcessingTimes()

    def report(self, status: PipelineStatus, seconds_since_input: float | None) -> DiagnosticData:
        """The status now; ``seconds_since_input`` is wall time since the last input message (None: none yet)."""
        counts = status.counts()
        delta = {key: counts[key] - self._previous[key] for key in _COUNTS}
        self._previous = counts
        times, self.times = self.times, ProcessingTimes()
        warn: list[str] = []
        error: list[str] = []
        if seconds_since_input is None:
            warn.append("waiting for input")
        elif seconds_since_input > STALE_AFTER_S:
            warn.append(f"no input for {seconds_since_input:.1f} s")
        if status.metrics.startswith("no comfort metrics"):
            error.append(status.metrics)
        if delta["received"] and not delta["used"]:
            error.append(f"none of the {delta['received']} samples of the last period was usable")
        dropped = Dropped.from_counts(delta)
        if dropped.total:
            warn.append("dropped " + dropped.describe())
        if delta["gap_restarts"]:
            warn.append(f"{delta['gap_restarts']} restart(s) after input gaps")
        if delta["backward_restarts"]:
            warn.append(f"{delta['backward_restarts']} restart(s) after the input stamps went back")
        if delta["divergence_restarts"]:
            warn.append(f"{delta['divergence_restarts']} restart(s) after the integration diverged")
        if delta["zero_stamps"]:
            warn.append(f"{delta['zero_stamps']} zero stamps replaced by the receive time")
        if status.spinal_dose_refused:
            warn.append(status.spinal_dose_refused)
        check = status.latest.get(ModelCheckSnapshot)  # the measured head against the model, with a head sensor
        if isinstance(check, ModelCheckSnapshot) and check.out_of_range:
            warn.append(check.status_text)
        warn += [f"sensor {sensor.value} silent (sensor_timeout_s of stamp time behind)" for sensor, state in
                 status.sensors.items() if state.silent]
        rate = status.input_rate_hz
        if rate and rate < LOW_RATE_WARN_HZ:
            warn.append(f"input rate {rate:.4g} Hz below {LOW_RATE_WARN_HZ:g} Hz (weightings hold to 0.3 x the rate)")
        level = ERROR if error else WARN if warn else OK
        message = "; ".join(error + warn) if level != OK else "OK"
        mean_us = 1e6 * times.total_s / times.count if times.count else 0.0
        values = [("input_rate_hz", f"{rate:.6g}"), ("grid_rate_hz", f"{status.grid_rate_hz:.6g}")]
        values += [(key, str(counts[key])) for key in _COUNTS]
        values += [("dropped_total", str(status.dropped)), ("held", str(status.held)),
                   ("integration", status.model), ("metrics", status.metrics),
                   ("messages_last_period", str(times.count)),
                   ("processing_mean_us", f"{mean_us:.1f}"), ("processing_max_us", f"{1e6 * times.max_s:.1f}"),
                   ("last_stamp_s", "none" if status.last_stamp_ns is None else f"{status.last_stamp_ns / 1e9:.9f}"),
                   ("seconds_since_input", "none" if seconds_since_input is None or not math.isfinite(
                       seconds_since_input) else f"{seconds_since_input:.3f}"),
                   ("comfort", status.comfort or "not yet measured"), ("health", status.health or "not yet measured"),
                   ("spinal_dose", status.spinal_dose)]
        measured = status.latest.get(MeasuredComfortSnapshot)  # every instrumented point, with extra sensors
        if isinstance(measured, MeasuredComfortSnapshot) and measured.overall is not None:
            overall = measured.overall
            values.append(("overall_comfort", f"a_v {overall.total_value:.4g} m/s^2 (ISO 2631-1 8.2, points "
                           f"{', '.join(p.point.value for p in overall.points)}): "
                           f"{', '.join(r.label for r in overall.reactions)}"))
        if isinstance(check, ModelCheckSnapshot):
            values.append(("model_check", check.status_text))
        return DiagnosticData(level, self.name, message, self.hardware_id, tuple(values))
