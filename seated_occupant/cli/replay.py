"""``ros2 run seated_occupant replay BAG``: play a bag over DDS with its recorded timing.

Works on any rosbag2 bag (MCAP or sqlite3 folder) and on a bare .mcap or .db3 file. Harness mode
(``--record TOPIC... --record-output BAG``) records a node's outputs while playing and stops when every
recorded topic has a message stamped at or after the last input stamp (exit 0), or after
``--drain-timeout`` (exit 1, naming the topics that fell short). A topic published on a schedule of
stamp time (metrics every 0.1 s) is complete once its next message would be stamped after the last
input stamp (its latest stamp plus its median interval). SIGINT or SIGTERM ends playback, closes
the recorded bag (complete, under its final name) and exits 0, saying so. Bad input exits 2 with one
line naming the file, topic or option, before replay joins the DDS domain: every option naming a topic
must name one the bag plays (:func:`seated_occupant.ros.replay.plan_topics`), names must be valid ROS 2
names, the window must hold a message, ``--loop`` does not go with ``--record``, and the record output
follows the bag writers' rule (:mod:`seated_occupant.io.bag_output`: with ``--force`` only a bag is
replaced). Progress (elapsed / total bag time) is shown on a terminal only.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import Parser, file_argument, path_argument, with_options
from seated_occupant.names import topic_option

if TYPE_CHECKING:
    from collections.abc import Callable
    from types import FrameType

_PROG = "replay"


_MAX_WAIT_S = 3600.0  # the harness's longest wait, for subscribers, publishers or the last outputs


def _positive(what: str, *, allow_zero: bool = False, maximum: float = math.inf) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what})") from None
        if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
            raise argparse.ArgumentTypeError(f"{what} {text}: must be finite and {'>=' if allow_zero else '>'} 0")
        if value > maximum:
            raise argparse.ArgumentTypeError(f"{what} {text} s: expected at most {maximum:g} s")
        return value

    return parse


def _remap(text: str) -> tuple[str, str]:
    source, sep, target = text.partition(":=")
    if not sep or not source or not target:
        raise argparse.ArgumentTypeError(f"{text!r}: expected FROM:=TO")
    try:
        topic_option(target)
    except argparse.ArgumentTypeError as error:
        raise argparse.ArgumentTypeError(f"{text!r}: TO {error}") from None
    return source, target


def _clock_rate(text: str) -> float:
    from seated_occupant.ros.replay import MAX_CLOCK_HZ

    rate = _positive("--clock")(text)
    if rate > MAX_CLOCK_HZ:
        raise argparse.ArgumentTypeError(f"--clock {text} Hz: expected at most {MAX_CLOCK_HZ:g} Hz (/clock every ms "
                                         "of bag time)")
    return rate


# replay's option for each ReplayOptions field an error may name (cli._common.with_options).
_OPTIONS = {"topics": "--topics", "exclude_topics": "--exclude-topics", "remaps": "--remap",
            "qos_overrides": "--qos-profile-overrides-path", "start_offset_s": "--start-offset",
            "duration_s": "--duration", "clock_hz": "--clock", "force": "--force"}


def _parser() -> argparse.ArgumentParser:
    parser = Parser(prog=_PROG, description="Publish a rosbag2 bag's topics with their recorded timing, "
                     "optionally recording a node's outputs into a bag (harness mode).")
    parser.add_argument("bag", type=file_argument, metavar="BAG",
                        help="rosbag2 folder (MCAP or sqlite3) or a .mcap / .db3 file")
    play = parser.add_argument_group("playback")
    play.add_argument("--rate", type=_positive("--rate"), default=1.0, help="rate factor (default 1: real time)")
    play.add_argument("--start-offset", type=_positive("--start-offset", allow_zero=True), default=0.0,
                      metavar="S", help="start this many seconds into the bag")
    play.add_argument("--duration", type=_positive("--duration"), metavar="S", help="play this much bag time")
    play.add_argument("--loop", action="store_true", help="play again from the start until interrupted")
    play.add_argument("--topics", nargs="+", default=[], metavar="TOPIC", help="play only these topics")
    play.add_argument("--exclude-topics", nargs="+", default=[], metavar="TOPIC", help="do not play these")
    play.add_argument("--remap", action="append", type=_remap, default=[], metavar="FROM:=TO",
                      help="publish bag topic FROM as TO (repeatable)")
    play.add_argument("--clock", nargs="?", type=_clock_rate, const=100.0, default=0.0, metavar="HZ",
                      help="publish /clock with the bag time at HZ (default 100, at most 1000) for use_sim_time nodes")
    play.add_argument("--qos-profile-overrides-path", type=path_argument, metavar="FILE",
                      help="YAML {topic: {reliability, durability, history, depth}} replacing the bag's QoS")
    play.add_argument("--salvage", action="store_true", help="play what can be read from a damaged bag")
    play.add_argument("--wait-for-subscribers", action="store_true",
                      help="start only once every played topic has a subscriber (always on with --record)")
    harness = parser.add_argument_group("harness mode (record while playing)")
    harness.add_argument("--record", nargs="+", default=[], type=topic_option, metavar="TOPIC",
                         help="topics to record")
    harness.add_argument("--record-output", type=path_argument, metavar="BAG", help="output bag folder (MCAP)")
    harness.add_argument("--force", action="store_true", help="replace an existing output bag")
    harness.add_argument("--wait-timeout", type=_positive("--wait-timeout", maximum=_MAX_WAIT_S), default=60.0,
                         metavar="S", help="how long to wait for subscribers and recorded publishers (default 60, "
                                           f"at most {_MAX_WAIT_S:g})")
    harness.add_argument("--drain-timeout", type=_positive("--drain-timeout", maximum=_MAX_WAIT_S), default=30.0,
                         metavar="S", help="after playback, how long to wait for the recorded topics (default 30, "
                                           f"at most {_MAX_WAIT_S:g})")
    return parser


class _Progress:
    """``replay: 12.3 / 60.0 s`` rewritten in place on a terminal; silent otherwise."""

    def __init__(self, total_s: float) -> None:
        self.total_s, self.enabled = total_s, sys.stderr.isatty()

    def __call__(self, elapsed_s: float) -> None:
        if self.enabled:
            sys.stderr.write(f"\r{_PROG}: {elapsed_s:8.1f} / {self.total_s:.1f} s bag time")
            sys.stderr.flush()

    def done(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def _say(text: str) -> None:
    print(f"{_PROG}: {text}", file=sys.stderr, flush=True)


def _check_output(args: argparse.Namespace) -> None:
    from seated_occupant.errors import ParameterError
    from seated_occupant.io.bag_output import check_output_option, check_writable

    if bool(args.record) != (args.record_output is not None):
        raise ParameterError("--record and --record-output go together (topics to record, and where)")
    if args.loop and args.record:
        raise ParameterError("--loop and --record: a looped playback never ends, so the recording would never "
                             "complete; record one pass")
    out: Path | None = args.record_output
    if out is None:
        return
    check_output_option(out, force=args.force)
    check_writable(out)


# Any: types from lazily imported modules (keep --help light)
def _check_window(bag: Any, options: Any, plan: list[Any]) -> None:
    """Refuse a window that holds no message of the played topics (the first one is read, no more)."""
    from seated_occupant.errors import BagError
    from seated_occupant.io.bag_messages import iter_messages_in_log_order
    from seated_occupant.ros.replay import play_window

    start, stop = play_window(bag, options)
    names = [p.info.name for p in plan]
    messages = iter_messages_in_log_order(bag.path, names, start_ns=start, stop_ns=stop, salvage=options.salvage,
                                          problems=[], info=bag)
    if next(messages, None) is None:
        end = (min(stop, bag.end_ns + 1) - bag.start_ns) * 1e-9
        raise BagError(f"{bag.path}: no message of the played topics ({', '.join(names)}) lies in the played window "
                       f"({(start - bag.start_ns) * 1e-9:g} s to {end:g} s of the bag)",
                       parameters=("start_offset_s", "duration_s"))


def _wait(what: Callable[[], list[str]], timeout_s: float, stop: threading.Event) -> list[str]:
    """Poll ``what`` (the names still missing) until it is empty, stopped, or the timeout passes."""
    deadline = time.monotonic() + timeout_s
    missing = what()
    while missing and time.monotonic() < deadline and not stop.wait(0.1):
        missing = what()
    return missing


def _provenance(args: argparse.Namespace, argv: list[str]) -> dict[str, str]:
    import json

    from seated_occupant import __version__

    return {"seated_occupant.version": __version__, "seated_occupant.tool": _PROG,
            "seated_occupant.input": str(Path(args.bag).resolve()),
            "seated_occupant.options": json.dumps(argv)}


def main(argv: list[str] | None = None) -> int:
    """Entry point; 0 done or interrupted, 1 harness timeout, 2 unusable input."""
    raw = list(sys.argv[1:] if argv is None else argv)
    # Our FROM:=TO remaps look like ROS 1 remap rules to rcl: only what follows --ros-args goes to rclpy.
    split = raw.index("--ros-args") if "--ros-args" in raw else len(raw)
    args = _parser().parse_args(raw[:split])
    try:  # after parsing, so that --help works where ROS is not installed
        import rclpy
        from rclpy.executors import ExternalShutdownException
        from rclpy.utilities import try_shutdown
    except ImportError as error:
        _say(f"error: replay publishes over ROS 2 and needs rclpy ({error}); source a ROS 2 Jazzy install")
        return 2
    if args.clock:
        try:
            import rosgraph_msgs.msg  # noqa: F401
        except ImportError:
            _say("error: --clock needs rosgraph_msgs (apt install ros-jazzy-rosgraph-msgs, or pip install "
                 "ros-jazzy-rosgraph-msgs)")
            return 2
    from seated_occupant.errors import BagError, SeatedOccupantError
    from seated_occupant.io.bag_qos import load_qos_overrides
    from seated_occupant.io.bag_reader import check_readable, open_bag
    from seated_occupant.ros.replay import PlaybackStats, Player, ReplayOptions, plan_topics, play_window

    stop = threading.Event()
    signalled: list[str] = []

    def on_signal(number: int, frame: FrameType | None) -> None:
        signalled.append(signal.Signals(number).name)
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:  # everything that can be refused is, before anything joins the DDS domain
        _check_output(args)
        overrides = load_qos_overrides(args.qos_profile_overrides_path) if args.qos_profile_overrides_path else {}
        bag = open_bag(args.bag, salvage=args.salvage)
        if not args.salvage:
            check_readable(bag)  # refuse a damaged file before anything is published
        options = ReplayOptions(rate=args.rate, start_offset_s=args.start_offset, duration_s=args.duration,
                                loop=args.loop, topics=tuple(args.topics), exclude_topics=tuple(args.exclude_topics),
                                remaps=tuple(args.remap), clock_hz=args.clock,
                                qos_overrides=tuple(overrides.items()), salvage=args.salvage)
        play_window(bag, options)  # before the notes on what is skipped: an impossible window says only that
        plan = plan_topics(bag, options, _say)
        if not plan:
            raise BagError(f"{bag.path}: nothing to play (no selected topic with an installed type and a valid name)")
        _check_window(bag, options, plan)
    except SeatedOccupantError as error:
        for number, handler in previous.items():
            signal.signal(number, handler)
        _say(f"error: {with_options(str(error), error.parameters, _OPTIONS)}")
        return 2
    rclpy.init(args=["replay", *raw[split:]], signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node("replay")
    recorder: Any = None
    executor: Any = None
    spinner: threading.Thread | None = None

    def stop_spinning() -> None:
        # Before the recorder destroys its subscriptions: an executor still spinning in its thread would
        # touch their destroyed handles (rclpy raises InvalidHandle there, a traceback in the thread).
        nonlocal executor, spinner
        if executor is not None:
            executor.shutdown(timeout_sec=5.0)
            executor = None
        if spinner is not None:
            spinner.join(timeout=5.0)
            spinner = None

    try:
        player = Player(node, bag, options, stop=stop, note=_say, plan=plan)
        if args.record:
            from rclpy.executors import SingleThreadedExecutor

            from seated_occupant.ros.recorder import OutputRecorder

            executor = SingleThreadedExecutor()
            executor.add_node(node)
            spinner = threading.Thread(target=executor.spin, name="replay-record", daemon=True)
            spinner.start()
            recorder = OutputRecorder(node, args.record, args.record_output, metadata=_provenance(args, raw),
                                      force=args.force, note=_say)
            if missing := _wait(recorder.missing_publishers, args.wait_timeout, stop):
                _say(f"error: no publisher of {', '.join(missing)} after {args.wait_timeout:g} s "
                     "(is the node running, in this ROS_DOMAIN_ID?)")
                return 1
            for line in recorder.subscribe():
                _say(line)
            _wait(recorder.unmatched, args.wait_timeout, stop)
        if args.record or args.wait_for_subscribers:
            def unsubscribed() -> list[str]:
                return [t for t, n in player.subscription_counts().items() if n == 0]

            if missing := _wait(unsubscribed, args.wait_timeout, stop):
                _say(f"error: no subscriber of {', '.join(missing)} after {args.wait_timeout:g} s")
                if recorder is not None:
                    recorder.abort()
                return 1
            stop.wait(0.5)  # the subscriber side completes its match too
        start_ns, stop_ns = player.window_ns()
        progress = _Progress(max(0, min(stop_ns, bag.end_ns) - start_ns) * 1e-9)
        _say(f"playing {len(player.topics)} topic(s) of {bag.path} at rate {args.rate:g}")
        stats = player.play(PlaybackStats(), progress=progress)
        progress.done()
        _say(f"published {stats.published} message(s)" + (f" in {stats.loops} loop(s)" if args.loop else ""))
        if stats.published == 0 and not stop.is_set():
            if recorder is not None:
                recorder.abort()
            _say(f"error: {bag.path}: no message of the played topics lies in the played window "
                 f"(--start-offset {args.start_offset:g} s" + (f", --duration {args.duration:g} s)" if args.duration
                                                                 else ")"))
            return 2
        if recorder is not None:
            short = [] if stop.is_set() else _wait(lambda: recorder.short_of(stats.last_input_stamp_ns),
                                                   args.drain_timeout, stop)
            stop_spinning()
            count = recorder.close()
            if stop.is_set():
                _say(f"interrupted by {signalled[0] if signalled else 'a signal'}: {args.record_output} is a "
                     f"complete bag with the {count} message(s) recorded so far")
                return 0
            _say(f"recorded {count} message(s) into {args.record_output}: "
                 + ", ".join(f"{t} {n}" for t, n in recorder.counts.items()))
            if short:
                _say(f"error: after --drain-timeout {args.drain_timeout:g} s, no message stamped at or after the "
                     f"last input stamp on {', '.join(short)}")
                return 1
        elif stop.is_set():
            _say(f"interrupted by {signalled[0] if signalled else 'a signal'} after {stats.published} message(s)")
        return 0
    except SeatedOccupantError as error:
        if recorder is not None:
            recorder.abort()
        _say(f"error: {with_options(str(error), error.parameters, _OPTIONS)}")
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        if recorder is not None:
            stop_spinning()
            recorder.close()
        _say("interrupted")
        return 0
    finally:
        stop_spinning()
        node.destroy_node()
        try_shutdown()
        for number, handler in previous.items():
            signal.signal(number, handler)


if __name__ == "__main__":
    sys.exit(main())
