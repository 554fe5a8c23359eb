"""``ros2 run seated_occupant comfort FILE``: ISO 2631-1 metrics of an acceleration record (CSV).

Prints a table for people or, with ``--json``, every metric with its unit per axis and the total value.
Errors (malformed file, missing column, bad cell, unusable signal, a bad option value) exit with code 2
and one line on stderr naming the file, line and column, or the option and its value. Heavy modules are
imported after argument parsing so that ``--help`` stays fast.

Total value: ``a_v`` (``total_value`` in ``--json``) is printed only where it is the ISO 2631-1 total
value: a seat location (seat-surface, or seat-floor labelled as floor values) with the ISO weightings
Wd (x, y) and Wk (z). Otherwise (head, trunk, or another weighting chosen) the root-sum-square of the
weighted r.m.s. is printed labelled "not an ISO total value" with the reason (``weighted_rss`` in
``--json``, which then has no ``total_value`` and no ``comfort``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    from seated_occupant.comfort.assessment import RecordAssessment
    from seated_occupant.comfort.records import AccelerationRecord

_WEIGHTINGS = ("Wk", "Wd", "Wf", "Wc", "We", "Wb")
_LOCATIONS = {"seat-floor": "SEAT_FLOOR", "seat-surface": "SEAT_SURFACE", "head": "OCCUPANT_HEAD",
              "trunk": "OCCUPANT_TRUNK"}


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2), like every other error of the command."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _number(*, unit: str, what: str, minimum: float, inclusive: bool) -> Callable[[str], float]:
    """argparse type: a finite float above (or at) ``minimum``; the error names the value and its unit."""
    suffix = f" {unit}" if unit else ""
    bound = f"{'>=' if inclusive else '>'} {minimum:g}{suffix}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what}{suffix})") from None
        if not (math.isfinite(value) and (value >= minimum if inclusive else value > minimum)):
            raise argparse.ArgumentTypeError(f"{value:g}{suffix}: {what} must be finite and {bound}")
        return value

    return parse


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="comfort",
        description="ISO 2631-1 whole-body vibration metrics (a_w, MTVV, VDV, MSDV, crest factor, health and "
                    "comfort assessment) of an acceleration record in a CSV file with a header line.",
        epilog="Units: a header name may carry its unit, 'time [ms]', 'az [g]', 'Seat_Z (m/s^2)' (or time_ms, "
               "time_s): time in s or ms, acceleration in m/s^2 or g, per column; any other unit on a column read "
               "is an error, and so is a header unit that contradicts --unit. "
               "Default weightings: Wd for x and y, Wk for z (Wk on every axis for head/trunk signals). "
               "Weightings block DC, so gravity never reaches the weighted values; --remove-gravity and "
               "--subtract change the unweighted statistics only. The filters start from the mean of the first "
               "second (the whole record if shorter), so neither a gravity offset nor the first sample's noise "
               "shows as a start-up spike. The total value a_v is printed only for a seat location (seat-surface, "
               "or seat-floor as floor values) with the ISO weightings Wd, Wd, Wk; otherwise the root-sum-square "
               "of the weighted r.m.s. is printed, labelled as not an ISO total value (--json: weighted_rss "
               "instead of total_value, and no comfort reactions). Irregular time stamps are resampled "
               "(linear interpolation at the median spacing) and the report says so; drop-outs (a spacing over "
               "5 x the median) are rejected, never bridged.",
    )
    parser.add_argument("file", metavar="FILE", help="CSV file: a header line, a time column in s or ms "
                        "(or --rate) and one to three acceleration columns")
    source = parser.add_argument_group("reading the file")
    source.add_argument("--rate", type=_number(unit="Hz", what="the sample rate", minimum=0.0, inclusive=False),
                        metavar="HZ", help="fixed sample rate; no time column needed")
    source.add_argument("--time-column", metavar="NAME", help="name of the time column (s, or ms with a [ms] unit)")
    for axis in "xyz":
        source.add_argument(f"--{axis}", metavar="COLUMN", help=f"column holding the {axis} acceleration")
    source.add_argument("--unit", default=None, choices=("m/s^2", "g"),
                        help="unit of acceleration columns whose header names none (default m/s^2); it must "
                             "agree with any unit the header names")
    source.add_argument("--stamp-tolerance", type=_number(unit="", what="the stamp tolerance", minimum=0.0,
                                                          inclusive=True),
                        default=0.01, metavar="FRACTION",
                        help="stamp spacing deviation beyond which the record is resampled (default 0.01)")
    source.add_argument("--remove-gravity", action="store_true", help="subtract each axis's record mean")
    source.add_argument("--subtract", action="append", default=[], metavar="AXIS=VALUE",
                        help="subtract a constant from an axis, in the file's unit of that column (header "
                             "unit, else --unit, else m/s^2), e.g. z=1 for a column in g; repeatable")
    evaluation = parser.add_argument_group("evaluation")
    for axis in "xyz":
        evaluation.add_argument(f"--weighting-{axis}", type=str.capitalize, choices=_WEIGHTINGS, metavar="W",
                                help=f"weighting of {axis}: {', '.join(_WEIGHTINGS)}")
    evaluation.add_argument("--location", default="seat-floor", choices=tuple(_LOCATIONS),
                            help="where the signal was measured (default seat-floor: reported as floor values)")
    evaluation.add_argument("--exposure-hours", type=_number(unit="h", what="the daily exposure", minimum=0.0,
                                                             inclusive=False),
                            default=8.0, metavar="H",
                            help="daily exposure the record represents, for A(8) and daily VDV (default 8)")
    evaluation.add_argument("--settle", type=_number(unit="s", what="the settle time", minimum=0.0, inclusive=True),
                            default=0.0, metavar="SECONDS",
                            help="leading seconds weighted but left out of the metrics (default 0: whole record); "
                                 "must leave at least 1 s")
    evaluation.add_argument("--running", default="linear", choices=("linear", "exponential"),
                            help="running r.m.s. for MTVV: ISO 2631-1 Eq. 2 (linear, default) or Eq. 3")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    from seated_occupant.cli.comfort_bag import add_bag_options

    add_bag_options(parser)  # FILE may be a bag: run through the node's live pipeline (cli/comfort_bag.py)
    return parser


def _offsets(items: list[str]) -> dict[str, float]:
    """``--subtract`` values by axis, in the file's unit of that axis (scaled once the file is read)."""
    from seated_occupant.errors import ParameterError

    offsets = {}
    for item in items:
        axis, _, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if axis.strip().lower() not in ("x", "y", "z") or not math.isfinite(number):
            raise ParameterError(f"--subtract: {item!r}; expected AXIS=VALUE with AXIS x, y or z and a finite number")
        offsets[axis.strip().lower()] = number
    return offsets


def _check_settle(record: AccelerationRecord, settle_s: float) -> None:
    """--settle must leave at least tau = 1 s of the record (same sample arithmetic as the metrics)."""
    from seated_occupant.errors import ParameterError

    fs, n = record.sample_rate_hz, record.n_samples
    settle = int(round(settle_s * fs))
    if settle == 0:
        return  # a record shorter than tau: the metrics say so
    if settle >= n:
        relation = "exceeds" if settle > n else "is as long as"
        raise ParameterError(f"{record.source}: --settle {settle_s:g} s: the settle time {relation} the record "
                             f"({record.duration_s:g} s); nothing would be left to measure")
    if n - settle < max(1, int(round(fs))):
        raise ParameterError(f"{record.source}: --settle {settle_s:g} s leaves {(n - settle) / fs:g} s of the "
                             f"{record.duration_s:g} s record; MTVV needs at least 1 s (tau) after the settle time")


def _value(value: float) -> float | None:
    return None if not math.isfinite(value) else float(value)


def _report(record: AccelerationRecord, result: RecordAssessment, gravity: Any) -> dict[str, Any]:
    axes = {}
    for axis, m in result.axes.items():
        quantities = {
            "rms": (m.rms, "m/s^2"), "mtvv": (m.mtvv, "m/s^2"), "vdv": (m.vdv, "m/s^1.75"),
            "peak": (m.peak, "m/s^2"), "crest_factor": (m.crest_factor, "1"), "mtvv_ratio": (m.mtvv_ratio, "1"),
            "vdv_ratio": (m.vdv_ratio, "1"), "unweighted_mean": (m.unweighted_mean, "m/s^2"),
            "unweighted_rms": (m.unweighted_rms, "m/s^2"),
            "unweighted_rms_about_mean": (m.unweighted_rms_about_mean, "m/s^2"),
            "unweighted_peak": (m.unweighted_peak, "m/s^2"),
        }
        axes[axis.value] = {
            "column": record.columns[axis], "weighting": m.weighting.label if m.weighting else None,
            "unit_in_file": record.units[axis].value, "unit_from_header": record.units_from_header[axis],
            "metrics": {k: {"value": _value(v), "unit": u} for k, (v, u) in quantities.items()},
            "additional_methods": list(m.additional_methods_reasons),
        }
    weightings = {a.value: m.weighting.label if m.weighting else None for a, m in result.axes.items()}
    common_unit = record.unit
    report: dict[str, Any] = {
        "file": str(record.source), "location": result.location.value, "notes": list(result.notes),
        "sample_rate_hz": record.sample_rate_hz, "n_samples": record.n_samples, "duration_s": record.duration_s,
        "unit_in_file": common_unit.value if common_unit else {a.value: u.value for a, u in record.units.items()},
        "time_column": record.time_column, "time_unit": record.time_unit.value if record.time_unit else None,
        "resampled": record.resampled,
        "stamp_spread": record.stamp_spread, "largest_gap_s": record.largest_gap_s, "gravity_removal": gravity,
        "running_rms": result.axes[next(iter(result.axes))].running_method.value, "axes": axes,
    }
    if result.total_value_caveat is None:
        report["total_value"] = {"value": result.weighted_rss, "unit": "m/s^2",
                                 "k": {a.value: 1.0 for a in result.axes}, "weightings": weightings}
    else:
        report["weighted_rss"] = {"value": result.weighted_rss, "unit": "m/s^2", "weightings": weightings,
                                  "iso_total_value": False, "reason": result.total_value_caveat}
    if result.motion_sickness is not None:
        report["motion_sickness"] = {"axis": "z", "weighting": "Wf",
                                     "msdv": {"value": result.motion_sickness.msdv, "unit": "m/s^1.5"}}
    if result.comfort is not None:
        report["comfort"] = {"total_value": {"value": result.comfort.total_value, "unit": "m/s^2"},
                             "reactions": [r.label for r in result.comfort.reactions]}
    if result.health is not None:
        h = result.health
        report["health"] = {
            "exposure_h": h.exposure_s / 3600, "k": {a.value: k for a, k in _health_k(result).items()},
            "k_weighted_rms": {a.value: {"value": v, "unit": "m/s^2"} for a, v in h.k_weighted_rms.items()},
            "governing_axis": h.governing_axis.value, "a8": {"value": h.a8, "unit": "m/s^2"},
            "a8_eu_2002_44": h.a8_zone.value, "daily_vdv": {"value": h.daily_vdv, "unit": "m/s^1.75"},
            "daily_vdv_axis": h.governing_vdv_axis.value, "vdv_eu_2002_44": h.vdv_zone.value,
            "iso_caution_zone_rms": {"bounds": list(h.rms_caution_bounds), "unit": "m/s^2",
                                     "zone": h.rms_caution_zone.value},
            "iso_caution_zone_vdv": {"bounds": [8.5, 17.0], "unit": "m/s^1.75", "zone": h.vdv_caution_zone.value},
        }
    return report


def _health_k(result: RecordAssessment) -> dict[Any, float]:
    from seated_occupant.comfort.assessment import HEALTH_K

    return {a: HEALTH_K[a] for a in result.axes}


def _table(report: dict[str, Any]) -> str:
    def fmt(value: float | None, digits: int = 4) -> str:
        return "-" if value is None else f"{value:.{digits}g}"

    units = report["unit_in_file"]
    unit_text = units if isinstance(units, str) else ", ".join(f"{a} {u}" for a, u in units.items())
    if any(entry["unit_from_header"] for entry in report["axes"].values()):
        unit_text += " (from the header)"
    if report["time_unit"] == "ms":
        unit_text += "; time in ms"
    out = [f"{report['file']}: {len(report['axes'])} axis(es), {report['sample_rate_hz']:.6g} Hz, "
           f"{report['duration_s']:.6g} s ({report['n_samples']} samples), file unit {unit_text}"]
    if report["resampled"]:
        out.append(f"  irregular stamps (spread {100 * report['stamp_spread']:.3g} %, largest gap "
                   f"{report['largest_gap_s']:.4g} s): resampled by linear interpolation at the median spacing")
    out.append(f"  location: {report['location']}; " + "; ".join(report["notes"]))
    out.append(f"  running r.m.s.: {report['running_rms']}, tau 1 s; gravity removal: {report['gravity_removal']}")
    out.append("")
    head = (f"{'axis':<5}{'W':<4}{'a_w':>10}{'MTVV':>10}{'VDV':>10}{'peak':>10}{'CF':>7}{'MTVV/aw':>9}"
            f"{'VDVratio':>9}{'rms raw':>10}")
    units = f"{'':<9}{'m/s^2':>10}{'m/s^2':>10}{'m/s^1.75':>10}{'m/s^2':>10}{'':>7}{'':>9}{'':>9}{'m/s^2':>10}"
    out += [head, units]
    for axis, entry in report["axes"].items():
        m = {k: v["value"] for k, v in entry["metrics"].items()}
        out.append(f"{axis:<5}{entry['weighting'] or '-':<4}{fmt(m['rms']):>10}{fmt(m['mtvv']):>10}{fmt(m['vdv']):>10}"
                   f"{fmt(m['peak']):>10}{fmt(m['crest_factor'], 3):>7}{fmt(m['mtvv_ratio'], 3):>9}"
                   f"{fmt(m['vdv_ratio'], 3):>9}{fmt(m['unweighted_rms_about_mean']):>10}")
    for axis, entry in report["axes"].items():
        if entry["additional_methods"]:
            out.append(f"  {axis}: additional methods apply ({'; '.join(entry['additional_methods'])})")
    out.append("")
    if "total_value" in report:
        total = report["total_value"]
        used = ", ".join(f"{a} {w}" for a, w in total["weightings"].items())
        out.append(f"total value a_v (k = 1; {used}): {fmt(total['value'])} m/s^2")
    else:
        rss = report["weighted_rss"]
        out.append(f"RSS of the weighted r.m.s.: {fmt(rss['value'])} m/s^2, not an ISO total value ({rss['reason']})")
    if "motion_sickness" in report:
        out.append(f"MSDV z (Wf): {fmt(report['motion_sickness']['msdv']['value'])} m/s^1.5")
    if "comfort" in report:
        out.append(f"comfort: {', '.join(report['comfort']['reactions'])}")
    if "health" in report:
        h = report["health"]
        low, high = h["iso_caution_zone_rms"]["bounds"]
        k_text = ", ".join(f"{a} {k:g}" for a, k in h["k"].items())
        out.append(f"health (k = {k_text}; exposure {h['exposure_h']:g} h): governing axis {h['governing_axis']}")
        out.append(f"  A(8) {fmt(h['a8']['value'])} m/s^2: {h['a8_eu_2002_44']} (EU 2002/44/EC: 0.5 / 1.15)")
        out.append(f"  daily VDV {fmt(h['daily_vdv']['value'])} m/s^1.75 ({h['daily_vdv_axis']}): "
                   f"{h['vdv_eu_2002_44']} (EU: 9.1 / 21)")
        out.append(f"  ISO 2631-1 Annex B: r.m.s. {h['iso_caution_zone_rms']['zone']} ({low:.3g}-{high:.3g} m/s^2 "
                   f"at {h['exposure_h']:g} h); VDV {h['iso_caution_zone_vdv']['zone']} (8.5-17 m/s^1.75)")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 success, 2 unusable input)."""
    args = _parser().parse_args(argv)
    from seated_occupant.cli.comfort_bag import is_bag, main_bag

    if is_bag(args.file):
        return main_bag(args)
    from seated_occupant.comfort.assessment import Axis, MeasurementLocation, assess_record
    from seated_occupant.comfort.metrics import RunningRmsMethod
    from seated_occupant.comfort.records import AccelerationUnit, read_acceleration_csv, remove_offsets
    from seated_occupant.comfort.weighting import parse_weighting
    from seated_occupant.errors import SeatedOccupantError

    try:
        unit = AccelerationUnit.parse(args.unit) if args.unit is not None else None
        offsets = _offsets(args.subtract)
        mapping = {Axis(a): getattr(args, a) for a in "xyz" if getattr(args, a)}
        record = read_acceleration_csv(args.file, sample_rate_hz=args.rate, time_column=args.time_column,
                                       axis_columns=mapping or None, unit=unit, stamp_tolerance=args.stamp_tolerance)
        _check_settle(record, args.settle)
        offsets = {a: v * record.units.get(Axis(a), AccelerationUnit.MPS2).to_mps2 for a, v in offsets.items()}
        if args.remove_gravity or offsets:
            record = remove_offsets(record, mean=args.remove_gravity,
                                    constants={Axis(a): v for a, v in offsets.items()})
        gravity: Any = "record mean" if args.remove_gravity else "none"
        if offsets:
            gravity = {**{a: f"{v:g} m/s^2" for a, v in offsets.items()},
                       **({"then": "record mean"} if args.remove_gravity else {})}
        weightings = {Axis(a): parse_weighting(getattr(args, f"weighting_{a}")) for a in "xyz"
                      if getattr(args, f"weighting_{a}")}
        try:
            result = assess_record(record.axes, record.sample_rate_hz,
                                   location=MeasurementLocation[_LOCATIONS[args.location]], weightings=weightings,
                                   exposure_s=args.exposure_hours * 3600.0,
                                   running_method=RunningRmsMethod(args.running), settle_s=args.settle)
        except SeatedOccupantError as error:
            raise type(error)(f"{record.source}: {error}") from None
        report = _report(record, result, gravity)
    except SeatedOccupantError as error:
        print(f"comfort: error: {error}", file=sys.stderr)
        return 2
    try:
        print(json.dumps(report, indent=2) if args.json else _table(report), flush=True)
    except BrokenPipeError:  # e.g. piped into `head`: not an error; silence the flush at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


if __name__ == "__main__":
    sys.exit(main())
