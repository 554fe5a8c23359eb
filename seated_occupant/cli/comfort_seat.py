"""``comfort FILE.csv --seat-z COLUMN``: field SEAT from a CSV with floor and seat-surface columns.

``cli/comfort.py`` calls here for a CSV record. With ``--seat-x/--seat-y/--seat-z`` the floor columns
(``--x/--y/--z``, or found by name) are the platform and the named columns the seat surface: one file, so
one time base, the same rate, the same resampling and the same unit rules (header units, ``--unit``). The
seat columns are read by the same reader as the floor's. Printed beside the floor's metrics: the seat
surface's own metrics (location seat surface) and, per axis, the field SEAT of ISO 10326-1:2016 Formula 2
(:mod:`seated_occupant.comfort.seat_factor`: Wk on z, Wd on x and y, whatever ``--weighting-*`` chose for
the metrics) with the VDV ratio beside it; an axis whose floor a_w is below ``--seat-min-floor-rms``
(default 0.05 m/s^2, the library's ``DEFAULT_MIN_FLOOR_RMS_MPS2``) gives no SEAT, with the reason.
``--settle`` leaves the same leading seconds out of the SEAT. Heavy modules are imported when used, so
that ``--help`` stays fast.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import cell
from seated_occupant.errors import ParameterError, SeatedOccupantError

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable, Mapping

    from seated_occupant.io.records import AccelerationRecord

__all__ = ["SEAT_DESTS", "add_seat_options", "check_seat_options", "read_csv", "seat_section", "seat_table"]

SEAT_DESTS = ("seat_x", "seat_y", "seat_z", "seat_min_floor_rms")
"""The options of this module (CSV-only, listed in the command's ``_CSV_ONLY``)."""
_DEFAULT_THRESHOLD_TEXT = "0.05"  # the library's DEFAULT_MIN_FLOOR_RMS_MPS2 (numpy not imported for --help; tested)


def add_seat_options(parser: argparse.ArgumentParser, threshold_type: Callable[[str], float]) -> None:
    """The SEAT options (the comfort command's parser calls this; ``threshold_type`` parses m/s^2 > 0)."""
    group = parser.add_argument_group("SEAT (a CSV with floor and seat-surface columns; the floor is the platform)")
    for axis in "xyz":
        group.add_argument(f"--seat-{axis}", metavar="COLUMN",
                           help=f"column holding the seat surface's {axis} acceleration (needs the floor's {axis})")
    group.add_argument("--seat-min-floor-rms", type=threshold_type, metavar="M/S^2",
                       help="floor a_w below which an axis gives no SEAT (default "
                            f"{_DEFAULT_THRESHOLD_TEXT} m/s^2: ten times a MEMS sensor's weighted noise)")


def _given(args: argparse.Namespace) -> dict[str, str]:
    return {a: getattr(args, f"seat_{a}") for a in "xyz" if getattr(args, f"seat_{a}") is not None}


def check_seat_options(args: argparse.Namespace) -> None:
    """Options that contradict each other before the file is read; ParameterError naming the option."""
    given = _given(args)
    if not given and args.seat_min_floor_rms is not None:
        raise ParameterError(f"--seat-min-floor-rms {args.seat_min_floor_rms:g}: given without --seat-x/--seat-y/"
                             "--seat-z, expected seat-surface columns for a SEAT")
    if given and args.location != "seat-floor":
        first = next(iter(given))
        raise ParameterError(f"--location {args.location}: with --seat-{first} the floor columns are the platform, "
                             "expected seat-floor (the default)")


def read_csv(file: str, stdin: bytes | None, options: Mapping[str, Any]) -> AccelerationRecord:
    """The CSV record of ``file`` (``stdin``'s bytes for ``-``) read with the reader's ``options``."""
    from seated_occupant.io.records import parse_acceleration_csv, read_acceleration_csv

    if stdin is not None:
        return parse_acceleration_csv(stdin, source="<stdin>", **options)
    return read_acceleration_csv(file, **options)


def _seat_record(args: argparse.Namespace, floor: AccelerationRecord, stdin: bytes | None,
                 options: Mapping[str, Any]) -> AccelerationRecord:
    """The seat-surface columns, read as the floor's were; errors name the ``--seat-*`` option."""
    from seated_occupant.comfort.axes import Axis

    given = _given(args)
    for axis, column in given.items():
        if Axis(axis) not in floor.axes:
            raise ParameterError(f"--seat-{axis} {column!r}: the floor has no {axis} column (it has "
                                 f"{', '.join(a.value for a in floor.axes)}), expected the floor's {axis} too: "
                                 f"give --{axis}")
        if floor.columns[Axis(axis)] == column:
            raise ParameterError(f"--seat-{axis} {column!r}: that is the floor's {axis} column, expected the seat "
                                 f"surface's; name the floor's column with --{axis}")
    flags = ", ".join(f"--seat-{a} {c!r}" for a, c in given.items())
    try:
        return read_csv(args.file, stdin, {**options, "axis_columns": {Axis(a): c for a, c in given.items()}})
    except SeatedOccupantError as error:  # named by the seat options, not the floor's --x/--y/--z
        parameters = tuple(p for p in error.parameters if p != "axis_columns")
        raise type(error)(f"seat surface ({flags}): {error}", parameters=parameters) from None


# Any: JSON-ready layouts of the command (the seat surface's report is the floor's layout)
def seat_section(args: argparse.Namespace, floor: AccelerationRecord, stdin: bytes | None, options: Mapping[str, Any],
                 report: Callable[[AccelerationRecord, Any], dict[str, Any]],
                 offsets: Callable[[AccelerationRecord], AccelerationRecord]) -> dict[str, Any]:
    """``seat_surface`` (the seat columns' report, as ``report(record, location)`` makes it) and ``seat_factor``
    (per axis, :meth:`~seated_occupant.comfort.seat_factor.SeatAxisFactor.as_dict`); {} without seat columns.
    ``offsets`` applies ``--remove-gravity`` / ``--subtract`` to a record, as to the floor's."""
    if not _given(args):
        return {}
    import numpy as np

    from seated_occupant.comfort.locations import MeasurementLocation
    from seated_occupant.comfort.seat_factor import DEFAULT_MIN_FLOOR_RMS_MPS2, record_seat_factor

    seat = offsets(_seat_record(args, floor, stdin, options))
    axes = list(seat.axes)  # the seat's axes, each also a floor axis (checked)
    threshold = DEFAULT_MIN_FLOOR_RMS_MPS2 if args.seat_min_floor_rms is None else args.seat_min_floor_rms
    surface = report(seat, MeasurementLocation.SEAT_SURFACE)  # checks --settle against the record first
    start = round(args.settle * floor.sample_rate_hz)
    try:
        snapshot = record_seat_factor(np.column_stack([floor.axes[a][start:] for a in axes]),
                                      np.column_stack([seat.axes[a][start:] for a in axes]), floor.sample_rate_hz,
                                      axes=axes, min_floor_rms_mps2=threshold)
    except SeatedOccupantError as error:
        raise type(error)(f"{floor.source}: {error}", parameters=error.parameters) from None
    assert snapshot.cumulative is not None  # record_seat_factor raises otherwise
    factor = {"label": snapshot.label, "method": "ISO 10326-1:2016 10.2.2 Formula (2), per axis",
              "min_floor_rms": {"value": threshold, "unit": "m/s^2",
                                "default": args.seat_min_floor_rms is None},
              "span_s": [start / floor.sample_rate_hz, floor.duration_s],
              "axes": {v.axis.value: {"floor_column": floor.columns[v.axis], "seat_column": seat.columns[v.axis],
                                      **v.as_dict()} for v in snapshot.cumulative}}
    return {"seat_surface": surface, "seat_factor": factor}


def seat_table(report: dict[str, Any], table: Callable[[dict[str, Any]], str]) -> str:
    """The seat surface's table (``table`` as the floor's) and the SEAT lines; '' without seat columns."""
    if "seat_factor" not in report:
        return ""

    factor = report["seat_factor"]
    low = factor["min_floor_rms"]
    out = ["", "", "seat surface (the --seat-* columns):", table(report["seat_surface"]), "",
           f"{factor['label']}", f"  per axis, from {factor['span_s'][0]:g} s to {factor['span_s'][1]:g} s; no SEAT "
           f"where the floor a_w is below {low['value']:g} m/s^2"
           f"{' (default; --seat-min-floor-rms)' if low['default'] else ' (--seat-min-floor-rms)'}",
           f"{'axis':<5}{'W':<4}{'a_w floor':>11}{'a_w seat':>11}{'SEAT':>9}{'VDV floor':>11}{'VDV seat':>11}"
           f"{'VDV ratio':>11}",
           f"{'':<9}{'m/s^2':>11}{'m/s^2':>11}{'':>9}{'m/s^1.75':>11}{'m/s^1.75':>11}{'':>11}"]
    for axis, entry in factor["axes"].items():
        out.append(f"{axis:<5}{entry['weighting']:<4}{cell(entry['floor_rms']['value']):>11}"
                   f"{cell(entry['seat_rms']['value']):>11}{cell(entry['seat_factor']):>9}"
                   f"{cell(entry['floor_vdv']['value']):>11}{cell(entry['seat_vdv']['value']):>11}"
                   f"{cell(entry['vdv_ratio']):>11}")
    out += [f"  {axis}: {entry['reason']}" for axis, entry in factor["axes"].items() if "reason" in entry]
    return "\n".join(out)

