"""make_bag's options checked before any work, in the options' own names and units.

The argparse types check each value on its own (ranges, in make_bag.py); this module checks what
depends on several options. Every refusal is one line naming the option as typed, its value and unit,
and the rule: the options that go together, an option that does not apply to the chosen signal, and the size of the work
(samples, stepped-sine steps, road profile points) against the limit make_bag holds in memory. The
library's own checks (signals, roads, ImuModel, BagWriter) stay as a backstop in its own terms; an error
they raise gets the options that would fix it appended (:data:`LIBRARY_OPTIONS`).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, cast

from seated_occupant.errors import ParameterError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

MAX_SEGMENTS = 1000
"""Most ``--segment`` of one drive."""
MAX_BUMPS = 1000
"""Most ``--bump`` of one bag."""
MAX_FRAME_ID = 255
"""Longest ``--frame-id``, characters (it is repeated in every IMU message)."""
BYTES_PER_SAMPLE = 170
"""Memory make_bag holds per sample while it builds a signal (signals.MAX_SAMPLES's estimate)."""
MAX_STAMP_NS = (2**31 - 1) * 10**9 + 999_999_999
"""Latest header stamp: builtin_interfaces/Time holds whole seconds as int32 (2038-01-19T03:14:07Z)."""
GROUND_TRUTH = ("/ground_truth/floor_displacement", "/ground_truth/floor_velocity",
                "/ground_truth/floor_acceleration", "/ground_truth/road_profile", "/vehicle/speed")

SIGNALS = ("sine", "stepped-sine", "chirp", "log-sweep", "random", "road", "bumps", "drive")
_TIMED = ("sine", "chirp", "log-sweep", "random", "road", "bumps")  # a drive and a stepped sine last as they do
APPLIES: dict[str, tuple[str, ...]] = {
    "duration": _TIMED, "frequency": ("sine",), "amplitude_mm": ("sine", "stepped-sine", "chirp", "log-sweep"),
    "amplitude_mps2": ("sine", "chirp", "log-sweep"), "start_hz": ("stepped-sine", "chirp", "log-sweep"),
    "stop_hz": ("stepped-sine", "chirp", "log-sweep"), "step_hz": ("stepped-sine",), "dwell": ("stepped-sine",),
    "up_only": ("stepped-sine",), "low_hz": ("random",), "high_hz": ("random",), "rms": ("random",),
    "road_class": ("road",), "gd0": ("road",), "waviness": ("road", "drive"), "band": ("road", "drive"),
    "speed": ("road", "bumps"), "segment": ("drive",), "bump": ("road", "bumps", "drive"),
    "quarter_car": ("road", "bumps", "drive"),
}
"""The signals each signal-specific option applies to; given with another signal it is refused."""

LIBRARY_OPTIONS = {"force": "--force", "step_hz": "--step-hz", "dwell_s": "--dwell", "segments": "--segment",
                   "gd0_m3": "--gd0", "waviness": "--waviness", "n_min": "--band", "n_max": "--band",
                   "low_hz": "--low-hz", "high_hz": "--high-hz", "duration_s": "--duration"}
"""make_bag's option for each library parameter an error may name (cli._common.with_options)."""


def flag(dest: str) -> str:
    """The option as typed, from its argparse destination."""
    return "--class" if dest == "road_class" else "--" + dest.replace("_", "-")


def given_options(parser: argparse.ArgumentParser, argv: Sequence[str]) -> frozenset[str]:
    """The destinations of the options ``argv`` gives explicitly (defaults left out)."""
    for action in parser._actions:  # noqa: SLF001 - argparse has no public list of its options
        action.default = argparse.SUPPRESS
    return frozenset(vars(parser.parse_args(argv)))


class Segment(NamedTuple):
    """One ``--segment`` as typed and read: its text, length (m), Gd(n0) (m^3, None when smooth), speed (m/s)."""

    text: str
    length_m: float
    gd0_m3: float | None
    speed_m_s: float


class Bump(NamedTuple):
    """One ``--bump`` as typed and read: its text, position (m), height (mm) and length (m)."""

    text: str
    position_m: float
    height_mm: float
    length_m: float


def _g(value: float) -> str:
    return f"{value:g}"


def parse_segments(items: Sequence[str], help_text: str) -> list[Segment]:
    """The ``--segment`` values, each checked (length, class or Gd(n0), speed)."""
    from seated_occupant.synthetic import roads, signals

    if len(items) > MAX_SEGMENTS:
        raise ParameterError(f"--segment: {len(items)} segments, more than the {MAX_SEGMENTS} a drive may have")
    result = []
    for item in items:
        parts = item.split(":")
        try:
            if len(parts) != 3:
                raise ValueError
            length, speed = float(parts[0]), float(parts[2])
        except ValueError:
            raise ParameterError(f"--segment {item!r}: expected {help_text}") from None
        kind = parts[1].strip()
        gd0: float | None
        if kind.lower() == "smooth":
            gd0 = None
        elif kind.upper() in roads.ISO_CLASSES and len(kind) == 1:
            gd0 = roads.class_gd0(kind)
        else:
            try:
                gd0 = float(kind)
            except ValueError:
                raise ParameterError(f"--segment {item!r}: class {kind!r} is not A-H, a Gd(n0) or smooth") from None
            if not (math.isfinite(gd0) and 0 <= gd0 <= roads.MAX_GD0_M3):
                raise ParameterError(f"--segment {item!r}: Gd(n0) {_g(gd0)} m^3, expected 0 to "
                                     f"{_g(roads.MAX_GD0_M3)} m^3 "
                              "(the upper limit of ISO 8608 class H)")
        if not (math.isfinite(length) and length > 0):
            raise ParameterError(f"--segment {item!r}: length {_g(length)} m, expected a finite length > 0 m")
        if not (math.isfinite(speed) and 0 < speed <= signals.MAX_SPEED_M_S):
            raise ParameterError(f"--segment {item!r}: speed {_g(speed)} m/s, expected (0, "
                                 f"{_g(signals.MAX_SPEED_M_S)}] m/s")
        result.append(Segment(item, length, gd0, speed))
    return result


def parse_bumps(items: Sequence[str], help_text: str) -> list[Bump]:
    """The ``--bump`` values, each checked on its own (where it lies is checked against the drive later)."""
    from seated_occupant.synthetic import roads

    if len(items) > MAX_BUMPS:
        raise ParameterError(f"--bump: {len(items)} bumps, more than the {MAX_BUMPS} a bag may have")
    result = []
    limit_mm = roads.MAX_BUMP_HEIGHT_M * 1000.0
    for item in items:
        try:
            position, height_mm, length = (float(v) for v in item.split(":"))
        except ValueError:
            raise ParameterError(f"--bump {item!r}: expected {help_text}") from None
        if not (math.isfinite(height_mm) and 0 < abs(height_mm) <= limit_mm):
            raise ParameterError(f"--bump {item!r}: height {_g(height_mm)} mm, expected a height (or a negative depth) "
                          f"within +-{_g(limit_mm)} mm, not 0")
        if not (math.isfinite(length) and length > 0):
            raise ParameterError(f"--bump {item!r}: length {_g(length)} m, expected a finite length > 0 m")
        if not (math.isfinite(position) and position >= 0):
            raise ParameterError(f"--bump {item!r}: position {_g(position)} m, expected >= 0 m (from the start of "
                                 "the road)")
        result.append(Bump(item, position, height_mm, length))
    return result


def _samples_check(n: float, what: str) -> None:
    from seated_occupant.synthetic.signals import MAX_SAMPLES

    if n > MAX_SAMPLES:
        raise ParameterError(f"{what}: {n:.4g} samples (about {n * BYTES_PER_SAMPLE / 1e9:.3g} GB), more than the "
                      f"{MAX_SAMPLES} (about {MAX_SAMPLES * BYTES_PER_SAMPLE / 1e9:.3g} GB) make_bag holds in memory")
    if n < 2:
        raise ParameterError(f"{what}: {n:.4g} sample(s), expected at least 2")


def _below_nyquist(args: argparse.Namespace, *dests: str) -> None:
    for dest in dests:
        value = getattr(args, dest)
        if value is not None and not value < args.rate / 2:
            raise ParameterError(f"{flag(dest)} {_g(value)} Hz: expected below --rate / 2 = {_g(args.rate / 2)} Hz")


def _one_amplitude(args: argparse.Namespace) -> None:
    if args.amplitude_mm is not None and args.amplitude_mps2 is not None:
        raise ParameterError(f"--signal {args.signal}: --amplitude-mm and --amplitude-mps2: give one of them")
    if args.amplitude_mm is None and args.amplitude_mps2 is None:
        raise ParameterError(f"--signal {args.signal}: needs --amplitude-mm or --amplitude-mps2")


def _stepped(args: argparse.Namespace) -> int:
    from seated_occupant.synthetic.signals import stepped_sine_steps

    start, stop = args.start_hz or 0.1, args.stop_hz or 5.0
    _below_nyquist(args, "start_hz", "stop_hz")
    if not start < stop:
        raise ParameterError(f"--start-hz {_g(start)} Hz: expected below --stop-hz {_g(stop)} Hz")
    if args.step_hz > (stop - start) * (1 + 1e-9):
        raise ParameterError(f"--step-hz {_g(args.step_hz)} Hz: expected at most the {_g(stop - start)} Hz from "
                             f"--start-hz {_g(start)} to --stop-hz {_g(stop)} Hz (a larger step never reaches the "
                             "stop)")
    steps = stepped_sine_steps(start, stop, args.step_hz, down=not args.up_only)
    per_step = round(args.dwell * args.rate)
    if per_step < 1:
        raise ParameterError(f"--dwell {_g(args.dwell)} s at --rate {_g(args.rate)} Hz: no sample per step, expected "
                             "at "
                      f"least {_g(1 / args.rate)} s")
    _samples_check(float(steps) * per_step, f"--start-hz {_g(start)} to --stop-hz {_g(stop)} Hz in --step-hz "
                   f"{_g(args.step_hz)} Hz ({steps:.4g} steps) of --dwell {_g(args.dwell)} s at --rate "
                   f"{_g(args.rate)} Hz")
    return cast("int", steps * per_step)


def _random_band(args: argparse.Namespace, n: int) -> None:
    _below_nyquist(args, "high_hz")
    if not args.low_hz < args.high_hz:
        raise ParameterError(f"--low-hz {_g(args.low_hz)} Hz: expected below --high-hz {_g(args.high_hz)} Hz")
    resolution = args.rate / n
    if math.ceil(args.low_hz / resolution) > math.floor(args.high_hz / resolution):
        raise ParameterError(f"--low-hz {_g(args.low_hz)} to --high-hz {_g(args.high_hz)} Hz holds no frequency of a "
                      f"{_g(n / args.rate)} s record (they are 1/--duration = {_g(resolution)} Hz apart)")


def _road(args: argparse.Namespace) -> None:
    from seated_occupant.synthetic import roads

    if args.road_class is not None and args.gd0 is not None:
        raise ParameterError("--class and --gd0: give one of them")
    if args.road_class is None and args.gd0 is None:
        raise ParameterError(f"--signal {args.signal}: needs --class A-H or --gd0")
    if args.road_class is not None and args.road_class.strip().upper() not in roads.CLASS_GD0_M3:
        raise ParameterError(f"--class {args.road_class}: road class {args.road_class!r} is not an ISO 8608 class "
                             "(A-H)")


def _shape(args: argparse.Namespace) -> None:
    from seated_occupant.synthetic import roads

    low, high = args.band
    if not 0 < low < high <= roads.MAX_SPATIAL_FREQUENCY:
        raise ParameterError(f"--band {_g(low)},{_g(high)} cycle/m: expected 0 < N_MIN < N_MAX <= "
                      f"{_g(roads.MAX_SPATIAL_FREQUENCY)} cycle/m")


def _drive(args: argparse.Namespace, segments: Sequence[Segment], given: frozenset[str]) -> int:
    from seated_occupant.synthetic import roads, signals

    if not segments:
        raise ParameterError("--signal drive: needs at least one --segment")
    if all(s.gd0_m3 is None for s in segments):
        for dest in ("waviness", "band"):
            if dest in given:
                raise ParameterError(f"{flag(dest)}: every --segment is smooth; it applies to rough segments only")
    seconds = sum(s.length_m / s.speed_m_s for s in segments)
    n = round(seconds * args.rate)
    _samples_check(n, f"--segment: a drive of {_g(seconds)} s at --rate {_g(args.rate)} Hz")
    shape = roads.RoadSpec(1.0, args.waviness, args.band[0], args.band[1])
    spacing, points = signals.road_grid([signals.Segment(s.length_m, shape, s.speed_m_s) for s in segments],
                                        args.rate)
    if points > signals.MAX_ROAD_POINTS:
        raise ParameterError(f"--segment: a drive of {_g(sum(s.length_m for s in segments))} m needs a road profile of "
                      f"{points:.4g} points {spacing:.3g} m apart (the slowest speed / --rate, or 1/20 of the shortest "
                      f"--band wavelength), more than the {signals.MAX_ROAD_POINTS} make_bag holds in memory")
    return cast("int", n)


def _bumps_on_road(args: argparse.Namespace, bumps: Sequence[Bump], segments: Sequence[Segment]) -> None:
    edges = [0.0]
    for s in segments:
        edges.append(edges[-1] + s.length_m)
    distance = edges[-1]
    for bump in bumps:
        if bump.position_m + bump.length_m > distance:
            raise ParameterError(f"--bump {bump.text!r}: it ends at {_g(bump.position_m + bump.length_m)} m, beyond "
                                 "the "
                          f"{_g(distance)} m driven" + (" (--speed x --duration)" if args.signal != "drive" else ""))
        where = next((k for k in range(len(segments)) if bump.position_m < edges[k + 1]), len(segments) - 1)
        step = segments[where].speed_m_s / args.rate
        if bump.length_m < 2 * step:
            raise ParameterError(f"--bump {bump.text!r}: {_g(bump.length_m)} m long, shorter than two samples "
                          f"({_g(2 * step)} m at {_g(segments[where].speed_m_s)} m/s and --rate {_g(args.rate)} Hz)")


def _imu(args: argparse.Namespace) -> None:
    from seated_occupant.names import plain_topic

    topic = plain_topic("--topic", args.topic)
    if topic in GROUND_TRUTH:
        raise ParameterError(f"--topic {args.topic}: the bag's ground truth has that topic; choose another name")
    frame = args.frame_id
    if not 0 < len(frame) <= MAX_FRAME_ID or not frame.isprintable():
        shown = f"{frame[:40]!r}{'...' if len(frame) > 40 else ''}"
        raise ParameterError(f"--frame-id {shown}: expected 1 to {MAX_FRAME_ID} "
                      "printable characters")


def _stamps(args: argparse.Namespace, n: int) -> None:
    from seated_occupant.synthetic.bag import DEFAULT_START_NS

    start = DEFAULT_START_NS if args.start_ns is None else args.start_ns
    span = round((n - 1) * 1e9 / args.rate)
    if not 0 <= start <= MAX_STAMP_NS - span:
        raise ParameterError(f"--start-ns {start}: expected 0 to {MAX_STAMP_NS - span} ns (a header stamp holds whole "
                      f"seconds as int32, so the last of this {_g(span / 1e9)} s record must be at most "
                      "2038-01-19T03:14:07Z)")


def check_options(args: argparse.Namespace, given: frozenset[str], help_texts: tuple[str, str]
                  ) -> tuple[list[Segment], list[Bump]]:
    """Refuse (ParameterError) any option value or combination make_bag cannot honour; ``given``: the options
    typed (:func:`given_options`). Returns the parsed ``--segment`` and ``--bump`` values."""
    sig = args.signal
    for dest in sorted(given & APPLIES.keys()):
        if sig not in APPLIES[dest]:
            uses = ", ".join(APPLIES[dest])
            raise ParameterError(f"{flag(dest)} does not apply to --signal {sig} (only to {uses})")
    if "compression_level" in given and args.compression == "none":
        raise ParameterError("--compression-level does not apply to --compression none")
    segments = parse_segments(args.segment, help_texts[0])
    bumps = parse_bumps(args.bump, help_texts[1])
    n = round(args.duration * args.rate)
    if sig in _TIMED:
        _samples_check(n, f"--duration {_g(args.duration)} s at --rate {_g(args.rate)} Hz")
    if sig == "sine":
        if args.frequency is None:
            raise ParameterError("--signal sine: needs --frequency")
        _one_amplitude(args)
        _below_nyquist(args, "frequency")
        _direct_peak(args, "amplitude_mps2")
    elif sig == "stepped-sine":
        n = _stepped(args)
    elif sig in ("chirp", "log-sweep"):
        if args.start_hz is None or args.stop_hz is None:
            raise ParameterError(f"--signal {sig}: needs --start-hz and --stop-hz")
        _one_amplitude(args)
        _below_nyquist(args, "start_hz", "stop_hz")
        _direct_peak(args, "amplitude_mps2")
        if args.start_hz == args.stop_hz:
            raise ParameterError(f"--start-hz and --stop-hz are both {_g(args.start_hz)} Hz: a sweep needs two "
                                 "frequencies")
    elif sig == "random":
        _random_band(args, n)
        _direct_peak(args, "rms")
    elif sig == "bumps" and not bumps:
        raise ParameterError("--signal bumps: needs at least one --bump")
    if sig == "road":
        _road(args)
    if sig in ("road", "drive"):
        _shape(args)
    if sig in ("road", "bumps"):
        segments = [Segment("", args.speed * args.duration, None, args.speed)]
    if sig == "drive":
        n = _drive(args, segments, given)
    if bumps:
        _bumps_on_road(args, bumps, segments)
    _imu(args)
    _stamps(args, n)
    return segments if sig == "drive" else [], bumps


def amplitude_options(args: argparse.Namespace) -> str:
    """The options that set the size of the floor motion of ``args.signal``, as typed (for a message)."""
    sig = args.signal
    if sig in ("sine", "chirp", "log-sweep", "stepped-sine"):
        amplitude = (f"--amplitude-mps2 {_g(args.amplitude_mps2)} m/s^2" if args.amplitude_mps2 is not None
                     else f"--amplitude-mm {_g(args.amplitude_mm if args.amplitude_mm is not None else 3.0)} mm")
        top = {"sine": args.frequency, "stepped-sine": args.stop_hz or 5.0}.get(sig, max(args.start_hz or 0,
                                                                                        args.stop_hz or 0))
        return f"{amplitude} at {_g(top)} Hz"
    if sig == "random":
        return f"--rms {_g(args.rms)} m/s^2"
    if sig == "drive":
        return "--segment " + " --segment ".join(args.segment)
    if sig == "bumps":
        return "--bump " + " --bump ".join(args.bump) + f" at --speed {_g(args.speed)} m/s"
    road = f"--class {args.road_class}" if args.road_class is not None else f"--gd0 {_g(args.gd0)} m^3"
    return f"{road} at --speed {_g(args.speed)} m/s" + ("".join(f" --bump {b}" for b in args.bump))


def _direct_peak(args: argparse.Namespace, dest: str) -> None:
    """An acceleration amplitude typed as such is refused before any work (the floor peak is at least it)."""
    value = getattr(args, dest)
    if value is not None:
        _peak_check(value, lambda: f"{flag(dest)} {_g(value)} m/s^2")


def _peak_check(peak: float, what: Callable[[], str]) -> None:
    from seated_occupant.limits import MAX_ACCELERATION_MPS2

    if not peak <= MAX_ACCELERATION_MPS2:
        raise ParameterError(f"{what()}: the IMU would read up to {peak:.3g} m/s^2, beyond the "
                             f"{MAX_ACCELERATION_MPS2:g} "
                      "m/s^2 the package's readers take as a measurement (they drop larger values as sensor faults)")


# Any: a type from a lazily imported module (keeps --help light)
def check_peak(args: argparse.Namespace, floor_acceleration: Any) -> None:
    """Refuse a signal whose IMU reading would exceed the readers' physical limit (limits.py)."""
    import numpy as np

    from seated_occupant.limits import STANDARD_GRAVITY_MPS2

    with np.errstate(invalid="ignore", over="ignore"):
        top = float(np.max(np.abs(floor_acceleration))) if floor_acceleration.size else 0.0
    peak = top + (0.0 if args.no_gravity else STANDARD_GRAVITY_MPS2) + max(map(abs, args.bias)) + 10 * args.noise
    _peak_check(peak if math.isfinite(top) else math.inf, lambda: amplitude_options(args))


def check_out(out: str, force: bool) -> Path:
    """OUT as a Path, refused when it names no folder, exists (without ``force``, or is not a bag) or cannot be
    created (nothing is created by the check)."""
    from seated_occupant.io.bag_output import check_output_option, check_writable

    path = Path(out)
    if not path.name or path.name in (".", ".."):
        raise ParameterError(f"OUT {out!r}: expected a path ending in the bag folder's name")
    check_output_option(path, force=force)
    check_writable(path)
    return path
