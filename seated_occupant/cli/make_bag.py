"""``ros2 run seated_occupant make_bag OUT --signal ...``: synthetic seat-floor IMU bags (rosbag2, MCAP).

Signals: ``sine``, ``stepped-sine`` (the paper's 0.1-5 Hz up and down), ``chirp``, ``log-sweep``,
``random`` (band-limited, for STH estimation), ``road`` (ISO 8608 class or Gd(n0), at a speed, through a
quarter car), ``bumps`` (a smooth road with bumps and potholes) and ``drive`` (segments of classes and
speeds). The bag holds the IMU topic and the ground truth (see :mod:`seated_occupant.io.synthetic_bag`);
the signal, its options, the seed and the package version are in metadata.yaml's custom_data and in an
MCAP metadata record named ``seated_occupant``.

Exit codes: 0 written; 2 bad option value or existing output without ``--force`` (one line naming the
option and the value); 130 on SIGINT, 143 on SIGTERM, leaving no bag (an existing one is unchanged).
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
from collections.abc import Sequence
from typing import Any

from seated_occupant.cli._common import Parser

DRIVE_HELP = ("LENGTH_M:CLASS:SPEED_M_S, CLASS an ISO 8608 letter A-H, a Gd(n0) in m^3 (e.g. 1e-4) or smooth; "
              "repeatable, in driving order")
BUMP_HELP = "POSITION_M:HEIGHT_MM:LENGTH_M (negative height for a pothole), raised-cosine shape; repeatable"
QUARTER_CARS = ("golden", "sedan")


def _positive(what: str, unit: str = "") -> Any:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what})") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"{what} {text}{unit}: must be finite and > 0")
        return value
    return parse


def _nonnegative(what: str, unit: str = "", *, integer: bool = False) -> Any:
    def parse(text: str) -> float | int:
        try:
            value: float | int = int(text) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if integer else 'a number'} ({what})") \
                from None
        if not (math.isfinite(value) and value >= 0):
            raise argparse.ArgumentTypeError(f"{what} {text}{unit}: must be finite and >= 0")
        return value
    return parse


def _triple(what: str) -> Any:
    def parse(text: str) -> tuple[float, ...]:
        parts = text.split(",")
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            values = ()
        if len(values) != len(what.split(",")) or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what} as comma-separated finite numbers")
        return values
    return parse


def _parser() -> argparse.ArgumentParser:
    p = Parser(prog="make_bag", description="Write a synthetic seat-floor IMU bag (rosbag2 folder, MCAP storage) "
                "with its ground truth, reproducible from --seed.")
    p.add_argument("out", metavar="OUT", help="bag folder to create (refused if it exists, unless --force)")
    p.add_argument("--signal", required=True,
                   choices=("sine", "stepped-sine", "chirp", "log-sweep", "random", "road", "bumps", "drive"))
    p.add_argument("--rate", type=_positive("--rate", " Hz"), default=1000.0, metavar="HZ",
                   help="IMU rate, 100 to 2000 Hz (default 1000)")
    p.add_argument("--duration", type=_positive("--duration", " s"), default=60.0, metavar="S",
                   help="record length (default 60 s; a drive lasts as long as its segments, a stepped sine "
                        "as its steps times --dwell)")
    p.add_argument("--seed", type=_nonnegative("--seed", integer=True), default=0,
                   help="random seed, an integer >= 0 (default 0): same seed, same messages")
    amp = p.add_argument_group("sine, sweeps and stepped sine")
    amp.add_argument("--frequency", type=_positive("--frequency", " Hz"), metavar="HZ", help="sine frequency")
    amp.add_argument("--amplitude-mm", type=_positive("--amplitude-mm", " mm"), metavar="MM",
                     help="floor displacement amplitude (default 3 mm for stepped-sine)")
    amp.add_argument("--amplitude-mps2", type=_positive("--amplitude-mps2", " m/s^2"), metavar="A",
                     help="floor acceleration amplitude instead (sine, chirp, log-sweep)")
    amp.add_argument("--start-hz", type=_positive("--start-hz", " Hz"), metavar="HZ", help="sweep start (0.1 stepped)")
    amp.add_argument("--stop-hz", type=_positive("--stop-hz", " Hz"), metavar="HZ", help="sweep stop (5 stepped)")
    amp.add_argument("--step-hz", type=_positive("--step-hz", " Hz"), default=0.1, metavar="HZ",
                     help="stepped-sine step (default 0.1)")
    amp.add_argument("--dwell", type=_positive("--dwell", " s"), default=10.0, metavar="S",
                     help="stepped-sine time per step (default 10 s)")
    amp.add_argument("--up-only", action="store_true", help="stepped-sine: only the upward sweep")
    rnd = p.add_argument_group("random")
    rnd.add_argument("--low-hz", type=_positive("--low-hz", " Hz"), default=0.5, metavar="HZ", help="default 0.5")
    rnd.add_argument("--high-hz", type=_positive("--high-hz", " Hz"), default=20.0, metavar="HZ", help="default 20")
    rnd.add_argument("--rms", type=_positive("--rms", " m/s^2"), default=1.0, metavar="A",
                     help="acceleration r.m.s. (default 1 m/s^2)")
    road = p.add_argument_group("road, bumps and drive")
    road.add_argument("--class", dest="road_class", metavar="A-H", help="ISO 8608 class (geometric-mean Gd(n0))")
    road.add_argument("--gd0", type=_positive("--gd0", " m^3"), metavar="M3", help="Gd(n0) at 0.1 cycle/m instead")
    road.add_argument("--waviness", type=_positive("--waviness"), default=2.0, help="PSD exponent (default 2)")
    road.add_argument("--band", type=_triple("N_MIN,N_MAX"), default=(0.01, 10.0), metavar="N_MIN,N_MAX",
                      help="spatial band, cycle/m (default 0.01,10)")
    road.add_argument("--speed", type=_positive("--speed", " m/s"), default=20.0, metavar="M_S",
                      help="vehicle speed (default 20 m/s)")
    road.add_argument("--segment", action="append", default=[], metavar="SEG", help=DRIVE_HELP)
    road.add_argument("--bump", action="append", default=[], metavar="BUMP", help=BUMP_HELP)
    road.add_argument("--quarter-car", choices=QUARTER_CARS, default="golden",
                      help="golden: IRI Golden Car (ASTM E1926); sedan: 300/60 kg, 16 kN/m, 1 kN s/m, 190 kN/m")
    imu = p.add_argument_group("IMU")
    imu.add_argument("--topic", default="imu", help="IMU topic (default imu)")
    imu.add_argument("--frame-id", default="imu_link", help="IMU frame (default imu_link)")
    imu.add_argument("--no-gravity", action="store_true", help="leave gravity out (default: REP-145 +g on z)")
    imu.add_argument("--noise", type=_nonnegative("--noise", " m/s^2"), default=0.0, metavar="STD",
                     help="white noise std per axis, m/s^2")
    imu.add_argument("--bias", type=_triple("X,Y,Z"), default=(0.0, 0.0, 0.0), metavar="X,Y,Z", help="m/s^2")
    imu.add_argument("--tilt", type=_triple("ROLL,PITCH"), default=(0.0, 0.0), metavar="ROLL,PITCH",
                     help="mounting tilt, degrees")
    out = p.add_argument_group("output")
    out.add_argument("--compression", choices=("zstd", "none"), default="zstd", help="MCAP chunk compression")
    out.add_argument("--compression-level", type=int, choices=range(1, 23), default=1, metavar="1-22",
                     help="zstd level (default 1, fast; 19 for the smallest files)")
    out.add_argument("--start-ns", type=int, default=None, metavar="NS",
                     help="first stamp, ns since the epoch (default 2026-01-01T00:00:00Z)")
    out.add_argument("--force", action="store_true", help="replace an existing bag at OUT")
    out.add_argument("--quiet", action="store_true", help="no progress line")
    return p


def _road_spec(text: str | None, gd0: float | None, args: argparse.Namespace) -> Any:
    from seated_occupant.errors import ParameterError
    from seated_occupant.io import roads

    if text is not None and gd0 is not None:
        raise ParameterError("--class and --gd0: give one of them")
    if text is None and gd0 is None:
        raise ParameterError(f"--signal {args.signal}: needs --class A-H or --gd0")
    value = roads.class_gd0(text) if text is not None else float(gd0)  # type: ignore[arg-type]
    return roads.RoadSpec(value, args.waviness, args.band[0], args.band[1])


def _segments(args: argparse.Namespace) -> list[Any]:
    from seated_occupant.errors import ParameterError
    from seated_occupant.io import roads, signals

    result = []
    for item in args.segment:
        parts = item.split(":")
        try:
            length, speed = float(parts[0]), float(parts[2])
            if len(parts) != 3:
                raise ValueError
        except (ValueError, IndexError):
            raise ParameterError(f"--segment {item!r}: expected {DRIVE_HELP}") from None
        kind = parts[1].strip()
        if kind.lower() == "smooth":
            spec = None
        elif kind.upper() in roads.ISO_CLASSES and len(kind) == 1:
            spec = roads.RoadSpec(roads.class_gd0(kind), args.waviness, args.band[0], args.band[1])
        else:
            try:
                spec = roads.RoadSpec(float(kind), args.waviness, args.band[0], args.band[1])
            except ValueError:
                raise ParameterError(f"--segment {item!r}: class {kind!r} is not A-H, a Gd(n0) or smooth") from None
        result.append(signals.Segment(length, spec, speed))
    return result


def _bumps(args: argparse.Namespace) -> list[Any]:
    from seated_occupant.errors import ParameterError
    from seated_occupant.io import roads

    result = []
    for item in args.bump:
        try:
            pos, height_mm, length = (float(v) for v in item.split(":"))
        except ValueError:
            raise ParameterError(f"--bump {item!r}: expected {BUMP_HELP}") from None
        result.append(roads.Bump(pos, height_mm / 1000.0, length))
    return result


def build_signal(args: argparse.Namespace, rng: Any) -> tuple[Any, dict[str, str]]:
    """The floor signal the options ask for, and the metadata entries describing it."""
    from seated_occupant.errors import ParameterError
    from seated_occupant.io import roads, signals

    fs, kind = args.rate, args.signal
    disp = None if args.amplitude_mm is None else args.amplitude_mm / 1000.0
    meta: dict[str, str] = {}
    if kind == "sine":
        if args.frequency is None:
            raise ParameterError("--signal sine: needs --frequency")
        if disp is None and args.amplitude_mps2 is None:
            raise ParameterError("--signal sine: needs --amplitude-mm or --amplitude-mps2")
        sig = signals.sine(frequency_hz=args.frequency, duration_s=args.duration, rate_hz=fs, displacement_m=disp,
                           acceleration_mps2=args.amplitude_mps2)
    elif kind == "stepped-sine":
        sig = signals.stepped_sine(start_hz=args.start_hz or 0.1, stop_hz=args.stop_hz or 5.0, step_hz=args.step_hz,
                                   dwell_s=args.dwell, rate_hz=fs, displacement_m=disp or 0.003,
                                   down=not args.up_only)
    elif kind in ("chirp", "log-sweep"):
        if args.start_hz is None or args.stop_hz is None:
            raise ParameterError(f"--signal {kind}: needs --start-hz and --stop-hz")
        if disp is None and args.amplitude_mps2 is None:
            raise ParameterError(f"--signal {kind}: needs --amplitude-mm or --amplitude-mps2")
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
        if kind == "drive":
            segments = _segments(args)
            if not segments:
                raise ParameterError("--signal drive: needs at least one --segment")
            meta["segments"] = ";".join(args.segment)
        elif kind == "road":
            spec = _road_spec(args.road_class, args.gd0, args)
            segments = [signals.Segment(args.speed * args.duration, spec, args.speed)]
            meta.update(road_class=(args.road_class or "").upper(), gd0_m3=repr(spec.gd0_m3),
                        waviness=repr(spec.waviness), speed_m_s=repr(args.speed))
        else:  # bumps on a smooth road
            if not args.bump:
                raise ParameterError("--signal bumps: needs at least one --bump")
            segments = [signals.Segment(args.speed * args.duration, None, args.speed)]
            meta["speed_m_s"] = repr(args.speed)
        if args.bump:
            meta["bumps"] = ";".join(args.bump)
        sig = signals.drive(segments, rate_hz=fs, rng=rng, bumps=_bumps(args), car=car)
    return sig, meta


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)

    def on_term(signum: int, frame: object) -> None:
        raise SystemExit(143)

    signal.signal(signal.SIGTERM, on_term)
    try:
        return _run(args)
    except KeyboardInterrupt:
        print(f"make_bag: interrupted; no bag written ({args.out} unchanged)", file=sys.stderr)
        return 130
    except SystemExit as exc:
        if exc.code == 143:
            print(f"make_bag: terminated; no bag written ({args.out} unchanged)", file=sys.stderr)
        raise
    except BrokenPipeError:
        return 1


def _run(args: argparse.Namespace) -> int:
    import numpy as np

    from seated_occupant import __version__
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.io import signals
    from seated_occupant.io.synthetic_bag import DEFAULT_START_NS, ImuModel, write_signal_bag

    try:
        if not 100.0 <= args.rate <= 2000.0:
            raise ValueError(f"--rate {args.rate:g} Hz: must be within 100 to 2000 Hz")
        if args.signal not in ("drive", "stepped-sine") and args.duration * args.rate > signals.MAX_SAMPLES:
            raise ValueError(f"--duration {args.duration:g} s at --rate {args.rate:g} Hz: "
                             f"{args.duration * args.rate:.3g} samples, more than the {signals.MAX_SAMPLES:.3g} "
                             "make_bag holds in memory")
        rng = np.random.default_rng(args.seed)
        imu = ImuModel(gravity=not args.no_gravity, noise_std_mps2=args.noise, bias_mps2=tuple(args.bias),
                       roll_rad=math.radians(args.tilt[0]), pitch_rad=math.radians(args.tilt[1]),
                       frame_id=args.frame_id)
        sig, meta = build_signal(args, rng)
        options = {k: v for k, v in vars(args).items() if k not in ("out", "force", "quiet", "compression",
                                                                     "compression_level")}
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
                         force=args.force, progress=progress)
        if progress is not None:
            print(file=sys.stderr)
    except (SeatedOccupantError, ValueError) as exc:
        print(f"make_bag: error: {exc}", file=sys.stderr)
        return 2
    n = sig.acceleration.shape[0]
    print(f"make_bag: wrote {args.out} ({args.signal}, {n} samples at {args.rate:g} Hz, {n / args.rate:g} s, "
          f"seed {args.seed})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
