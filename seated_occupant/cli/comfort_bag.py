"""``comfort BAG``: the comfort command on a rosbag2 bag, through the occupant node's live pipeline.

``cli/comfort.py`` hands over here when its input is a bag (a folder with metadata.yaml, a .mcap or a
.db3 file). The acceleration topic (``--topic``, default the bag's only IMU) goes through
:class:`~seated_occupant.live.pipeline.LivePipeline` exactly as the node runs it, so gaps, samples out of
time order, duplicate stamps and bad values are handled as the node handles them, and the report counts
them. Printed: the ISO 2631-1 metrics of the floor (or seat) signal and of the model's head and trunk,
the floor total value and comfort reactions, the STH peak; ``--json`` prints the same as ``process``'s
report.json (without plots or an output bag).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.cli._comfort_measured import measured_lines
from seated_occupant.cli._comfort_spinal import settings_changes, spinal_lines
from seated_occupant.cli._common import EXIT_USAGE, cell, emit, occupant_argument, to_json
from seated_occupant.cli._sensor_option import add_sensor_option

if TYPE_CHECKING:
    import argparse

    from seated_occupant.offline.report import ProcessReport

__all__ = ["add_bag_options", "is_bag", "main_bag"]


def is_bag(path: str) -> bool:
    """Whether ``path`` is read as a bag rather than a CSV file: a folder (a rosbag2 bag, or the error says
    why it is not one), a .mcap or .db3 file."""
    p = Path(path)
    return p.is_dir() or p.suffix in (".mcap", ".db3")


def add_bag_options(parser: argparse.ArgumentParser) -> None:
    """The options that apply to bags only (the comfort command's parser calls this)."""
    group = parser.add_argument_group("reading a bag (FILE is a rosbag2 folder, .mcap or .db3)")
    group.add_argument("--topic", help="acceleration topic (sensor_msgs/Imu or geometry_msgs/AccelStamped); "
                       "default: the bag's only IMU")
    add_sensor_option(group)
    group.add_argument("--axes", default="xyz", help="axes of the floor signal to report (default xyz)")
    group.add_argument("--salvage", action="store_true", help="use what can be read from a damaged bag")
    group.add_argument("--occupant", type=occupant_argument, metavar="FILE_OR_NAME",
                       help="occupant file or shipped occupant "
                       "(bae_kang_2018, iso5982_mean; default bae_kang_2018)")


def _table(report: ProcessReport, axes: str) -> str:
    from seated_occupant.comfort.axes import Axis
    from seated_occupant.offline.summary import claims_note

    counts = report.input
    dropped = report.dropped()
    occupant = report.provenance.occupant if report.provenance is not None else None
    reasons = dropped.nonzero()
    out = [f"{report.file}: occupant {occupant.name if occupant else '?'!r}, topic {report.topic} "
           f"({report.msgtype}), {report.samples} samples, "
           f"{report.duration_s:.6g} s, grid {report.grid_rate_hz:.6g} Hz",
           f"  input handled as the occupant node does (same pipeline): used {counts['used']}, dropped "
           f"{dropped.total}" + (f" ({', '.join(f'{k.value} {v}' for k, v in reasons.items())})" if reasons else "")
           + f", gaps bridged {counts['gaps_bridged']}, gap restarts {counts['gap_restarts']}"]
    out += [f"  damage: {line}" for line in report.damage]
    note = claims_note(report)
    out += [] if note is None else [f"  {note.split(': ', 1)[1]}"]
    wide = max(9, *(len(name) + 1 for name in report.locations))  # head_measured with extra sensors
    out += ["", f"{'location':<{wide}}{'axis':<5}{'a_w':>10}{'MTVV':>10}{'VDV':>10}{'peak':>10}{'CF':>7}{'MSDV':>10}",
            f"{'':<{wide + 5}}{'m/s^2':>10}{'m/s^2':>10}{'m/s^1.75':>10}{'m/s^2':>10}{'':>7}{'m/s^1.5':>10}"]
    for location, entry in report.locations.items():
        for axis, a in entry.axes.items():
            if location in ("floor", "seat") and axis.value not in axes:
                continue
            msdv = cell(entry.msdv if axis is Axis.Z else None)
            out.append(f"{location:<{wide}}{axis.value:<5}{cell(a.rms):>10}{cell(a.mtvv):>10}{cell(a.vdv):>10}"
                       f"{cell(a.peak):>10}{cell(a.crest_factor, 3):>7}{msdv:>10}")
    out.append("")
    sensor = report.sensor_location()
    if sensor is not None and "total_value" in sensor.entry:  # an ISO total value (else a weighted RSS)
        out.append(f"total value a_v ({report.sensor} values; Wd, Wd, Wk, k = 1): "
                   f"{cell(sensor.total_value)} m/s^2; comfort: {', '.join(sensor.comfort_reactions)}")
    if sensor is not None and sensor.health is not None:
        h = sensor.health
        out.append(f"health ({h.exposure_h or 0.0:g} h): A(8) {cell(h.a8)} m/s^2, {h.a8_zone}; daily VDV "
                   f"{cell(h.daily_vdv)} m/s^1.75, {h.vdv_zone}; ISO 2631-1 Annex B: {h.caution_zone}")
    if sensor is not None:
        missing = sensor.entry.get("spinal_dose_missing")
        out += spinal_lines(sensor.spinal, missing if isinstance(missing, str) else None)
    peak = report.sth_peak()
    if peak is not None:
        out.append(f"STH peak (model head / floor): {peak.gain:.3g} at {peak.frequency_hz:.3g} Hz")
    out += measured_lines(report)
    out.append("head and trunk: the occupant model's prediction (Wk on x and z; not ISO total values)")
    return "\n".join(out)


def main_bag(args: argparse.Namespace) -> int:
    """The comfort command on a bag; 0 done, 2 unusable bag or option, 130 on SIGINT."""
    from seated_occupant import __version__
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.offline.bag_process import ProcessOptions, live_settings, process_bag
    from seated_occupant.offline.measured_outputs import add_measured_outputs
    from seated_occupant.offline.recording import head_topic
    from seated_occupant.offline.report import ProcessReport

    axes = "".join(a for a in "xyz" if a in str(args.axes).lower())
    try:
        if not axes or set(str(args.axes).lower()) - set("xyz"):
            raise SeatedOccupantError(f"--axes {args.axes!r}: give one or more of x, y, z")
        settings = live_settings(occupant_file=args.occupant).replace(daily_exposure_h=args.exposure_hours,
                                                                     running_rms_method=args.running,
                                                                     **settings_changes(args))
        options = {"topic": args.topic, "axes": axes, "salvage": args.salvage,
                   **({"sensor": [f"{s}={t}" for s, t in args.sensor]} if args.sensor else {}),
                   "exposure_hours": args.exposure_hours, "running": args.running, **settings_changes(args)}
        result = process_bag(args.file, None, ProcessOptions(topic=args.topic, settings=settings,
                                                             salvage=args.salvage, sensors=tuple(args.sensor)),
                             provenance={"seated_occupant.version": __version__})
        report = add_measured_outputs(ProcessReport.from_result(result, options=options, tool="comfort"), None,
                                      model_check=result.model_checks, head_topic=head_topic(result))
        if (note := report.sensors_note()) is not None:
            print(f"comfort: {note}", file=sys.stderr)
    except SeatedOccupantError as error:  # SIGINT: the comfort command's run() makes it one line and 130
        print(f"comfort: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    return emit("comfort", to_json(report.to_dict()) if args.json else _table(report, axes))
