"""``ros2 run seated_occupant make_bag OUT --signal ...``: synthetic seat-floor IMU bags (rosbag2, MCAP).

Signals: ``sine``, ``stepped-sine`` (the paper's 0.1-5 Hz up and down), ``chirp``, ``log-sweep``,
``random`` (band-limited, for STH estimation), ``road`` (ISO 8608 class or Gd(n0), at a speed, through a
quarter car), ``bumps`` (a smooth road with bumps and potholes) and ``drive`` (segments of classes and
speeds). The bag holds the IMU topic and the ground truth (see :mod:`seated_occupant.synthetic.bag`);
the signal, its options, the seed and the package version are in metadata.yaml's custom_data and in an
MCAP metadata record named ``seated_occupant``.
``--sensors seat,backrest,feet,head`` adds those sensors' IMU topics beside the floor's, with their truth
in custom_data's ``sensors`` (:mod:`._make_bag_sensors`).

Every option is checked before any work (``_make_bag_options``): its range, the options that go
together, an option that does not apply to the signal (refused, never ignored), the size of the work
against what make_bag holds in memory, and the floor acceleration against the readers' physical limit.

Exit codes: 0 written; 1 output not written (the disk filled or failed while writing); 2 bad option value,
or an OUT that exists (without ``--force``, or that is not a bag) or cannot be created (one line naming
the option and the value); 130 on SIGINT, 143 on SIGTERM, leaving no bag (an existing one is unchanged).
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
from typing import TYPE_CHECKING, Any, NoReturn

from seated_occupant.cli._common import Parser
from seated_occupant.cli._make_bag_sensors import MAX_RATE_HZ, MIN_RATE_HZ

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

DRIVE_HELP = ("LENGTH_M:CLASS:SPEED_M_S, CLASS an ISO 8608 letter A-H, a Gd(n0) in m^3 (e.g. 1e-4) or smooth; "
              "repeatable, in driving order")
BUMP_HELP = "POSITION_M:HEIGHT_MM:LENGTH_M (negative height for a pothole), raised-cosine shape; repeatable"
QUARTER_CARS = ("golden", "sedan")


class _Parser(Parser):
    """Parser whose option errors start with the option as typed (``--rate 50 Hz: ...``), said once."""

    def error(self, message: str) -> NoReturn:
        head, _, rest = message.partition(": ")
        if head.startswith("argument ") and rest.startswith(head[len("argument "):].split("/")[0] + " "):
            message = rest
        super().error(message)


def _interval(low: float, high: float, low_open: bool, unit: str) -> str:
    if high == math.inf:
        return f"{'>' if low_open else '>='} {low:g}{unit}"
    return f"in {'(' if low_open else '['}{low:g}, {high:g}]{unit}"


def _number(option: str, unit: str = "", *, low: float = 0.0, high: float | Callable[[], float] = math.inf,
            low_open: bool = True, integer: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number (or integer) in the option's range, refused naming the option."""
    def parse(text: str) -> float:
        top = high() if callable(high) else high
        kind = "an integer" if integer else "a finite number"
        try:
            value: float = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{option} {text!r}: expected {kind} {_interval(low, top, low_open, unit)}"
                                             ) from None
        if not (math.isfinite(value) and (value > low if low_open else value >= low) and value <= top):
            raise argparse.ArgumentTypeError(f"{option} {text}{unit}: expected {kind} "
                                             f"{_interval(low, top, low_open, unit)}")
        return value
    return parse


def _numbers(option: str, names: str, unit: str, limit: float) -> Callable[[str], tuple[float, ...]]:
    """An argparse type: comma-separated finite numbers, one per name in ``names``, each within +-``limit``."""
    def parse(text: str) -> tuple[float, ...]:
        try:
            values = tuple(float(p) for p in text.split(","))
        except ValueError:
            values = ()
        if len(values) != len(names.split(",")) or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"{option} {text!r}: expected {names} as comma-separated finite numbers")
        for name, value in zip(names.lower().split(","), values, strict=True):
            if not abs(value) <= limit:
                raise argparse.ArgumentTypeError(f"{option} {text}: {name} {value:g}{unit}, expected within "
                                                 f"+-{limit:g}{unit}")
        return values
    return parse


def _gd0_limit() -> float:
    from seated_occupant.synthetic.roads import MAX_GD0_M3

    return MAX_GD0_M3


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="make_bag", description="Write a synthetic seat-floor IMU bag (rosbag2 folder, MCAP storage) "
                "with its ground truth, reproducible from --seed.")
    p.add_argument("out", metavar="OUT", help="bag folder to create (refused if it exists, unless --force)")
    p.add_argument("--signal", required=True,
                   choices=("sine", "stepped-sine", "chirp", "log-sweep", "random", "road", "bumps", "drive"))
    p.add_argument("--rate", type=_number("--rate", " Hz", low=MIN_RATE_HZ, high=MAX_RATE_HZ, low_open=False),
                   default=1000.0, metavar="HZ", help=f"IMU rate, {MIN_RATE_HZ:g} to {MAX_RATE_HZ:g} Hz (default 1000)")
    p.add_argument("--duration", type=_number("--duration", " s"), default=60.0, metavar="S",
                   help="record length (default 60 s; a drive lasts as long as its segments, a stepped sine "
                        "as its steps times --dwell)")
    p.add_argument("--seed", type=_number("--seed", low_open=False, integer=True), default=0,
                   help="random seed, an integer >= 0 (default 0): same seed, same messages")
    amp = p.add_argument_group("sine, sweeps and stepped sine")
    amp.add_argument("--frequency", type=_number("--frequency", " Hz"), metavar="HZ", help="sine frequency")
    amp.add_argument("--amplitude-mm", type=_number("--amplitude-mm", " mm"), metavar="MM",
                     help="floor displacement amplitude (default 3 mm for stepped-sine)")
    amp.add_argument("--amplitude-mps2", type=_number("--amplitude-mps2", " m/s^2"), metavar="A",
                     help="floor acceleration amplitude instead (sine, chirp, log-sweep)")
    amp.add_argument("--start-hz", type=_number("--start-hz", " Hz"), metavar="HZ", help="sweep start (0.1 stepped)")
    amp.add_argument("--stop-hz", type=_number("--stop-hz", " Hz"), metavar="HZ", help="sweep stop (5 stepped)")
    amp.add_argument("--step-hz", type=_number("--step-hz", " Hz"), default=0.1, metavar="HZ",
                     help="stepped-sine step (default 0.1)")
    amp.add_argument("--dwell", type=_number("--dwell", " s"), default=10.0, metavar="S",
                     help="stepped-sine time per step (default 10 s)")
    amp.add_argument("--up-only", action="store_true", help="stepped-sine: only the upward sweep")
    rnd = p.add_argument_group("random")
    rnd.add_argument("--low-hz", type=_number("--low-hz", " Hz"), default=0.5, metavar="HZ", help="default 0.5")
    rnd.add_argument("--high-hz", type=_number("--high-hz", " Hz"), default=20.0, metavar="HZ", help="default 20")
    rnd.add_argument("--rms", type=_number("--rms", " m/s^2"), default=1.0, metavar="A",
                     help="acceleration r.m.s. (default 1 m/s^2)")
    road = p.add_argument_group("road, bumps and drive")
    road.add_argument("--class", dest="road_class", metavar="A-H", help="ISO 8608 class (geometric-mean Gd(n0))")
    road.add_argument("--gd0", type=_number("--gd0", " m^3", high=_gd0_limit), metavar="M3",
                      help="Gd(n0) at 0.1 cycle/m instead, up to class H's upper limit 0.524 m^3")
    road.add_argument("--waviness", type=_number("--waviness", high=5.0), default=2.0, help="PSD exponent (default 2)")
    road.add_argument("--band", type=_numbers("--band", "N_MIN,N_MAX", " cycle/m", 1000.0), default=(0.01, 10.0),
                      metavar="N_MIN,N_MAX",
                      help="spatial band, cycle/m (default 0.01,10)")
    road.add_argument("--speed", type=_number("--speed", " m/s", high=100.0), default=20.0, metavar="M_S",
                      help="vehicle speed (default 20 m/s)")
    road.add_argument("--segment", action="append", default=[], metavar="SEG", help=DRIVE_HELP)
    road.add_argument("--bump", action="append", default=[], metavar="BUMP", help=BUMP_HELP)
    road.add_argument("--quarter-car", choices=QUARTER_CARS, default="golden",
                      help="golden: IRI Golden Car (ASTM E1926); sedan: 300/60 kg, 16 kN/m, 1 kN s/m, 190 kN/m")
    imu = p.add_argument_group("IMU")
    imu.add_argument("--topic", default="imu", help="IMU topic (default imu)")
    imu.add_argument("--frame-id", default="imu_link", help="IMU frame (default imu_link)")
    imu.add_argument("--no-gravity", action="store_true", help="leave gravity out (default: REP-145 +g on z)")
    imu.add_argument("--noise", type=_number("--noise", " m/s^2", high=100.0, low_open=False), default=0.0,
                     metavar="STD",
                     help="white noise std per axis, m/s^2")
    imu.add_argument("--bias", type=_numbers("--bias", "X,Y,Z", " m/s^2", 100.0), default=(0.0, 0.0, 0.0),
                     metavar="X,Y,Z", help="m/s^2, each within +-100")
    imu.add_argument("--tilt", type=_numbers("--tilt", "ROLL,PITCH", " deg", 90.0), default=(0.0, 0.0),
                     metavar="ROLL,PITCH",
                     help="mounting tilt, degrees")
    sensors = p.add_argument_group("sensors beside the floor IMU (docs/bags.md)")
    sensors.add_argument("--sensors", metavar="NAMES",
                         help="any of seat,backrest,feet,head: topics /seat_imu, /backrest_imu, /feet_imu, /head_imu "
                              "through the documented transfers, each with its own noise")
    sensors.add_argument("--sensor-rate", action="append", default=[], metavar="NAME=HZ",
                         help=f"a sensor's rate, {MIN_RATE_HZ:g} to {MAX_RATE_HZ:g} Hz (default seat, backrest, feet "
                              "1000, head 200); repeatable")
    out = p.add_argument_group("output")
    out.add_argument("--compression", choices=("zstd", "none"), default="zstd", help="MCAP chunk compression")
    out.add_argument("--compression-level", type=int, choices=range(1, 23), default=1, metavar="1-22",
                     help="zstd level (default 1, fast; 19 for the smallest files)")
    out.add_argument("--start-ns", type=int, default=None, metavar="NS",
                     help="first stamp, ns since the epoch (default 2026-01-01T00:00:00Z)")
    out.add_argument("--force", action="store_true", help="replace an existing bag at OUT")
    out.add_argument("--quiet", action="store_true", help="no progress line")
    return p


def build_signal(args: argparse.Namespace, rng: Any, segments: Sequence[Any], bumps: Sequence[Any]
                 ) -> tuple[Any, dict[str, str]]:  # Any: types from lazily imported modules (keep --help light)
    """The floor signal the options ask for (checked by _make_bag_options.check_options, which read
    ``segments`` and ``bumps``), and the metadata entries describing it."""
    from seated_occupant.synthetic import roads, signals

    fs, kind = args.rate, args.signal
    disp = None if args.amplitude_mm is None else args.amplitude_mm / 1000.0
    meta: dict[str, str] = {}
    if kind == "sine":
        sig = signals.sine(frequency_hz=args.frequency, duration_s=args.duration, rate_hz=fs, displacement_m=disp,
                           acceleration_mps2=args.amplitude_mps2)
    elif kind == "stepped-sine":
        sig = signals.stepped_sine(start_hz=args.start_hz or 0.1, stop_hz=args.stop_hz or 5.0, step_hz=args.step_hz,
                                   dwell_s=args.dwell, rate_hz=fs, displacement_m=disp or 0.003,
                                   down=not args.up_only)
    elif kind in ("chirp", "log-sweep"):
        sig = signals.sweep(start_hz=args.start_hz, stop_hz=args.stop_hz, duration_s=args.duration, rate_hz=fs,
                            displacement_m=disp, acceleration_mps2=args.amplitude_mps2,
                            logarithmic=kind == "log-sweep")
    elif kind == "random":
        sig = signals.band_random(low_hz=args.low_hz, high_hz=args.high_hz, rms_mps2=args.rms,
                                  duration_s=args.duration, rate_hz=fs, rng=rng)
    else:
        car = roads.GOLDEN_CAR if args.quarter_car == "golden" else roads.QuarterCar(300, 60, 16000, 1000, 190000,
                                                                                    "sedan")
        meta["quarter_car"] = car.name
        band = (args.waviness, args.band[0], args.band[1])
        if kind == "drive":
            drive = [signals.Segment(s.length_m, None if s.gd0_m3 is None else roads.RoadSpec(s.gd0_m3, *band),
                                     s.speed_m_s) for s in segments]
            meta["segments"] = ";".join(args.segment)
        elif kind == "road":
            spec = roads.RoadSpec(roads.class_gd0(args.road_class) if args.road_class is not None else args.gd0, *band)
            drive = [signals.Segment(args.speed * args.duration, spec, args.speed)]
            meta.update(road_class=(args.road_class or "").upper(), gd0_m3=repr(spec.gd0_m3),
                        waviness=repr(spec.waviness), speed_m_s=repr(args.speed))
        else:  # bumps on a smooth road
            drive = [signals.Segment(args.speed * args.duration, None, args.speed)]
            meta["speed_m_s"] = repr(args.speed)
        if args.bump:
            meta["bumps"] = ";".join(args.bump)
        sig = signals.drive(drive, rate_hz=fs, rng=rng, car=car,
                            bumps=[roads.Bump(b.position_m, b.height_mm / 1000.0, b.length_m) for b in bumps])
    return sig, meta


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    from seated_occupant.cli._make_bag_options import given_options

    typed = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(typed)
    given = given_options(_parser(), typed)

    def on_term(signum: int, frame: object) -> None:
        raise SystemExit(143)

    signal.signal(signal.SIGTERM, on_term)
    try:
        return _run(args, given)
    except KeyboardInterrupt:
        print(f"make_bag: interrupted; no bag written ({args.out} unchanged)", file=sys.stderr)
        return 130
    except SystemExit as exc:
        if exc.code == 143:
            print(f"make_bag: terminated; no bag written ({args.out} unchanged)", file=sys.stderr)
        raise
    except BrokenPipeError:
        return 1


def _say(text: str) -> None:
    print(f"make_bag: {text}", file=sys.stderr, flush=True)


def _run(args: argparse.Namespace, given: frozenset[str]) -> int:
    import numpy as np

    from seated_occupant import __version__
    from seated_occupant.cli import _make_bag_sensors as sensor_options
    from seated_occupant.cli._common import EXIT_OUTPUT, EXIT_USAGE, with_options
    from seated_occupant.cli._make_bag_options import LIBRARY_OPTIONS, check_options, check_out, check_peak
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.synthetic.bag import DEFAULT_START_NS, ImuModel, write_signal_bag

    try:
        segments, bumps = check_options(args, given, (DRIVE_HELP, BUMP_HELP))
        names = sensor_options.parse_sensors(args.sensors)
        specs = sensor_options.sensor_specs(names, sensor_options.parse_rates(args.sensor_rate, names))
        sensor_options.check_topic(args.topic, specs)
        check_out(args.out, args.force)
        rng = np.random.default_rng(args.seed)
        imu = ImuModel(gravity=not args.no_gravity, noise_std_mps2=args.noise, bias_mps2=tuple(args.bias),
                       roll_rad=math.radians(args.tilt[0]), pitch_rad=math.radians(args.tilt[1]),
                       frame_id=args.frame_id)
        sig, meta = build_signal(args, rng, segments, bumps)
        check_peak(args, sig.acceleration)
        sensors: dict[Any, Any] = {}
        if specs:
            sensor_options.check_whole_samples(args, sig.acceleration.shape[0], specs)
            sensors, truth = sensor_options.build_sensors(args, sig, specs, rng)
            meta.update(truth)
        # The sensor options are recorded where sensors were asked for, so that a one-IMU bag's record of its
        # options stays what it was (the shipped sample bags regenerate to the same custom data).
        unused = () if specs else ("sensors", "sensor_rate")
        options = {k: v for k, v in vars(args).items() if k not in ("out", "force", "quiet", "compression",
                                                                     "compression_level", *unused)}
        custom = {"generator": "seated_occupant make_bag", "package_version": __version__, "signal": args.signal,
                  "seed": str(args.seed), "rate_hz": repr(args.rate), "gravity": str(imu.gravity).lower(),
                  "noise_std_mps2": repr(imu.noise_std_mps2), "bias_mps2": ",".join(map(repr, imu.bias_mps2)),
                  "tilt_deg": ",".join(map(repr, args.tilt)), **meta,
                  "options": json.dumps(options, sort_keys=True)}
        progress = None
        if not args.quiet and sys.stderr.isatty():
            def progress(fraction: float) -> None:
                print(f"\rmake_bag: {fraction * 100:5.1f} %", end="", file=sys.stderr, flush=True)
        write_signal_bag(args.out, sig, imu, rng=rng, custom_data=custom,
                         start_ns=DEFAULT_START_NS if args.start_ns is None else args.start_ns,
                         imu_topic=args.topic, compression=args.compression, compression_level=args.compression_level,
                         force=args.force, progress=progress, note=_say, sensors=sensors)
        if progress is not None:
            print(file=sys.stderr)
    except SeatedOccupantError as exc:
        _say(f"error: {with_options(str(exc), exc.parameters, LIBRARY_OPTIONS)}")
        return EXIT_USAGE
    except (OSError, MemoryError) as exc:  # while writing: a full disk, a failing device
        reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        _say(f"error: cannot write {args.out} ({reason}); output not written")
        return EXIT_OUTPUT
    n = sig.acceleration.shape[0]
    print(f"make_bag: wrote {args.out} ({args.signal}, {n} samples at {args.rate:g} Hz, {n / args.rate:g} s, "
          f"seed {args.seed})" + (f"; sensors {', '.join(names)}" if names else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
