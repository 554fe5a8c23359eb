"""``occupant_node``: the live ROS 2 node (``ros2 run seated_occupant occupant_node --ros-args ...``).

Exit codes: 0 on SIGINT or a ROS shutdown (no traceback), 2 on a bad start argument, parameter or occupant
file (one line naming it; rcl's own parse error line may stand above it), 3 without rclpy.
"""

from __future__ import annotations

import argparse
import re
import sys

from seated_occupant.cli._common import Parser

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    from seated_occupant.live.parameters import PARAMETER_TABLE

    params = "\n".join(f"  {s.name} ({s.type.value}, default {s.default!r}{', run-time' if s.runtime else ''})"
                       for s in PARAMETER_TABLE)
    parser = Parser(
        prog="occupant_node", formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="occupant_node [-h] [--ros-args -r imu:=TOPIC -p NAME:=VALUE --params-file FILE ...]",
        description="Seat-floor acceleration (sensor_msgs/Imu on 'imu') in; predicted head and trunk motion, ISO "
                    "2631-1 comfort metrics, seat-to-head transmissibility, posture markers and /diagnostics out. "
                    "Reset with: ros2 service call /occupant_node/reset std_srvs/srv/Trigger",
        epilog="ROS parameters (set with -p or --params-file; see config/occupant_node.yaml):\n" + params)
    parser.add_argument("--warm-up", action="store_true",
                        help="compile (or load) the numba kernels of this install, then exit; run once after an "
                             "install so that the first start of the node takes seconds, not a minute")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the process exit code."""
    args = list(sys.argv if argv is None else [sys.argv[0], *argv])
    user = args[1:args.index("--ros-args")] if "--ros-args" in args else args[1:]
    options = _parser().parse_args(user)  # --help, or refuses stray arguments (exit 2)
    if options.warm_up:
        from seated_occupant.live.pipeline import warm_up

        print(f"occupant_node: kernels ready in {warm_up():.1f} s")
        return 0
    try:
        import rclpy
        from rclpy.exceptions import (
            InvalidParameterTypeException,
            InvalidParameterValueException,
            ParameterException,
        )
        from rclpy.executors import ExternalShutdownException
        from rclpy.utilities import ok, try_shutdown
    except ImportError as error:
        print(f"occupant_node: cannot import rclpy ({error}); source a ROS 2 Jazzy install first", file=sys.stderr)
        return 3
    from seated_occupant.errors import SeatedOccupantError

    try:  # before the node's imports (numba, scipy: seconds), so that a bad argument is refused at once
        rclpy.init(args=args)
    except RuntimeError as error:  # rcl's RCLError: a --ros-args item it cannot parse (the only input here)
        print(f"occupant_node: bad ROS argument: {_rcl_text(error)}", file=sys.stderr)
        return 2
    node = None
    try:
        from seated_occupant.ros.node import OccupantNode

        node = OccupantNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (SeatedOccupantError, InvalidParameterTypeException, InvalidParameterValueException,
            ParameterException) as error:
        print(f"occupant_node: {error}", file=sys.stderr)
        return 2
    except Exception:
        if ok():
            raise
        # SIGINT while starting (e.g. during the kernel warm-up) invalidates the context: a clean stop.
    finally:
        if node is not None:
            node.destroy_node()
        try_shutdown()
    return 0


def _rcl_text(error: BaseException) -> str:
    """rcl's message on one line, without its source locations and empty details."""
    text = " ".join(str(error).split()).removeprefix("failed to initialize rcl: ")
    text = re.sub(r",? at /\S+:\d+", "", text).replace(". Error: error not set", "")
    if "remap rule" in text:  # rcl's detail is its lexer's ("Expected lexeme type (1) ...")
        text = text.split(". Error:")[0] + " (names: letters, digits, _ and /, no spaces, not starting with a digit)"
    return text


if __name__ == "__main__":
    sys.exit(main())
