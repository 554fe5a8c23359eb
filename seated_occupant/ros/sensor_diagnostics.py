"""One /diagnostics status per configured extra sensor (seat, backrest, feet, head), from ``PipelineStatus.sensors``.

Beside the pipeline's own status (the floor's input, the model, the metrics), each extra sensor gets a status
named ``<node>: sensor <name>`` with its input topic as hardware_id: its counts (received, used, dropped by
reason, restarts, silences), its message rate over the last report period and its grid rate, OK or WARN with
every reason: waiting for its first message, no message for over :data:`STALE_AFTER_S`, silent (its stamps
``sensor_timeout_s`` behind the newest input: its outputs pause, the others go on), dropped samples, restarts;
ERROR when none of the period's messages was usable. Plain data (no ROS): the node makes the messages.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from seated_occupant.live.diagnostics import ERROR, OK, STALE_AFTER_S, WARN, DiagnosticData
from seated_occupant.live.drops import Dropped
from seated_occupant.live.status import SENSOR_COUNTS

if TYPE_CHECKING:
    from collections.abc import Mapping

    from seated_occupant.live.sensors import Sensor
    from seated_occupant.live.status import SensorStatus

__all__ = ["SensorDiagnostics"]


class SensorDiagnostics:
    """The extra sensors' statuses, one per call of :meth:`report`, with reasons from the counts since the
    previous call."""

    def __init__(self, node_name: str, topics: Mapping[Sensor, str]) -> None:
        self._node_name, self._topics = node_name, dict(topics)
        self._previous = {sensor: dict.fromkeys(SENSOR_COUNTS, 0) for sensor in topics}
        self._last_report: float | None = None

    def report(self, statuses: Mapping[Sensor, SensorStatus], last_input: Mapping[Sensor, float | None],
               now: float) -> list[DiagnosticData]:
        """The statuses now: ``last_input`` is each sensor's monotonic wall time of its last message (None: none
        yet), ``now`` the monotonic wall time."""
        elapsed = None if self._last_report is None else now - self._last_report
        self._last_report = now
        return [self._one(sensor, statuses[sensor], last_input.get(sensor), now, elapsed)
                for sensor in self._topics if sensor in statuses]

    def _one(self, sensor: Sensor, state: SensorStatus, last: float | None, now: float,
             elapsed: float | None) -> DiagnosticData:
        counts = state.counts()
        delta = {key: counts[key] - self._previous[sensor][key] for key in SENSOR_COUNTS}
        self._previous[sensor] = counts
        topic, name = self._topics[sensor], sensor.value
        warn: list[str] = []
        error: list[str] = []
        since = None if last is None else now - last
        if since is None:
            warn.append(f"waiting for sensor {name} on {topic}")
        elif since > STALE_AFTER_S:
            warn.append(f"no message from sensor {name} on {topic} for {since:.1f} s")
        if state.silent:
            warn.append(f"sensor {name} silent: its stamps are more than sensor_timeout_s behind the newest input; "
                        "its outputs pause, the others go on")
        if delta["received"] and not delta["used"] and not state.held:
            error.append(f"none of the {delta['received']} messages of sensor {name} in the last period was usable")
        dropped = Dropped.from_counts(delta)
        if dropped.total:
            warn.append(f"sensor {name} dropped {dropped.describe()}")
        restarts = delta["gap_restarts"] + delta["backward_restarts"]
        if restarts:
            warn.append(f"sensor {name}: {restarts} restart(s) after gaps or stamps going back")
        level = ERROR if error else WARN if warn else OK
        rate = delta["received"] / elapsed if elapsed else 0.0
        values = [("input_rate_hz", f"{rate:.6g}"), ("grid_rate_hz", f"{state.grid_rate_hz:.6g}"),
                  ("silent", str(state.silent).lower())]
        values += [(key, str(counts[key])) for key in SENSOR_COUNTS]
        values += [("held", str(state.held)),
                   ("last_stamp_s", "none" if state.last_stamp_ns is None else f"{state.last_stamp_ns / 1e9:.9f}"),
                   ("seconds_since_input", "none" if since is None or not math.isfinite(since) else f"{since:.3f}")]
        return DiagnosticData(level, f"{self._node_name}: sensor {name}",
                              "; ".join(error + warn) if level != OK else "OK", topic, tuple(values))
