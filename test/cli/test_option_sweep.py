"""Every option of every executable with bad values: one line on stderr, no traceback, exit 2, no file written.

The options come from the commands' argparse parsers (and the node's parameter table), so a new option is
swept without anyone listing it. Each option is given each of :data:`BAD_VALUES` on an otherwise valid
command line chosen so that the option applies (make_bag's signal, comfort's CSV or bag mode), in an empty
folder as the current directory with every output path inside it; the folder must still be empty after.
A value that is legitimately accepted for an option (0 for a count that allows 0, any name for a folder
to create) is listed in :data:`ACCEPTED` with the reason; those are checked to parse, not run.

Commands run in this process (their ``main(argv)``, stderr captured); a few representative cases run as
the installed executables, to show that what a user types gets the same one line. The node's argparse
options are swept like the others; its ``--ros-args`` (parsed by rcl) have their own tests.
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pytest

from seated_occupant.cli import (
    analyze,
    bag_info,
    comfort,
    exposure,
    make_bag,
    model_report,
    occupant_node,
    process,
    replay,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

BIN = Path(sys.executable).parent
HUGE = "1" + "0" * 20
BAD_VALUES = ("0", "-1", HUGE, "1e400", "nan", "inf", "text", "")
"""A handful of values no option should take blindly: zero, negative, huge (an integer and beyond the float
range), not a number, infinite, text, empty."""

NAMES = frozenset(BAD_VALUES) - {""}
"""Every value above but the empty one: each is a valid file, folder or frame name."""
ROS_NAMES = frozenset({"text", "nan", "inf"})
"""The values above that are valid ROS 2 topic names and namespaces."""


class Option(NamedTuple):
    """One argument of a parser: its flag as typed (the metavar for a positional), dest, whether it takes a
    value, and its other spellings."""

    flag: str
    dest: str
    takes_value: bool
    positional: bool
    spellings: tuple[str, ...]


def parser_options(parser: argparse.ArgumentParser) -> list[Option]:
    """The arguments of ``parser`` (help left out), as argparse holds them."""
    found = []
    for action in parser._actions:  # argparse has no public list of its arguments
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        positional = not action.option_strings
        flag = (action.metavar or action.dest.upper()) if positional else action.option_strings[0]
        found.append(Option(str(flag), action.dest, action.nargs != 0, positional, tuple(action.option_strings)))
    return found


def subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommands of ``parser`` by name (analyze's)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


# ---- the inputs every sweep shares -----------------------------------------------------------------------


@dataclass(frozen=True)
class Inputs:
    """Valid inputs outside the swept folder: a CSV record, an IMU bag (with /imu and /speed), an occupant file."""

    csv: Path
    bag: Path
    scheduler: str = ""  # a Dask scheduler address nobody listens on (fleet)


def _dead_scheduler() -> str:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp://127.0.0.1:{probe.getsockname()[1]}"


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory, imu_bag: Callable[..., Path]) -> Inputs:
    root = tmp_path_factory.mktemp("sweep_inputs")
    t = np.arange(1000) / 100.0
    rows = "\n".join(f"{s:.2f},{0.1 * np.sin(5 * s):.6f},0,{9.81 + np.sin(2 * np.pi * 4 * s):.6f}" for s in t)
    (root / "record.csv").write_text("time,x,y,z\n" + rows + "\n")
    bag = imu_bag(root / "drive", 1500, 9.80665 + np.sin(2 * np.pi * 4.0 * np.arange(1500) / 500.0))
    return Inputs(root / "record.csv", bag, _dead_scheduler())


# ---- the command lines: a valid one per executable (and mode) that the swept option goes into -------------


@dataclass(frozen=True)
class Line:
    """A valid command line: positionals, then options (flag -> value, None for a flag without one)."""

    positionals: list[str]
    options: dict[str, str | None] = field(default_factory=dict)

    def argv(self, option: Option, value: str) -> list[str]:
        positionals, options = list(self.positionals), dict(self.options)
        for spelling in option.spellings:
            options.pop(spelling, None)
        if option.positional:
            positionals[POSITIONAL_INDEX.get(option.dest, len(positionals) - 1)] = value
            tail: list[str] = []
        elif option.takes_value:
            tail = [option.flag, value]
        else:
            tail = [f"{option.flag}={value}"]  # a flag given a value
        return [*positionals, *(t for f, v in options.items() for t in ((f,) if v is None else (f, v))), *tail]


POSITIONAL_INDEX = {"command": 0}


@dataclass(frozen=True)
class Sweep:
    """One executable (or one mode of it): its entry point, parser, and the valid line for each option."""

    name: str
    main: Callable[[list[str]], int]
    parser: argparse.ArgumentParser  # the options swept (a subcommand's own parser)
    line: Callable[[Inputs, Option], Line]
    only: Callable[[Option], bool] = lambda option: True
    command_parser: argparse.ArgumentParser | None = None  # what parses the whole line, when not ``parser``


def _comfort_csv(inputs: Inputs, option: Option) -> Line:
    return Line([str(inputs.csv)])


def _comfort_bag(inputs: Inputs, option: Option) -> Line:
    return Line([str(inputs.bag)], {"--topic": "/imu"})


def _process(inputs: Inputs, option: Option) -> Line:
    return Line([str(inputs.bag)], {"--out": "out", "--no-plots": None})


def _bag_info(inputs: Inputs, option: Option) -> Line:
    return Line([str(inputs.bag)])


def _exposure(inputs: Inputs, option: Option) -> Line:
    return Line([f"{inputs.bag}:1h"], {"--out": "out"})


def _model_report(inputs: Inputs, option: Option) -> Line:
    return Line([], {"--out": "out", "--no-plots": None})


# Small studies: a value that got through by mistake costs a second or two, not minutes.
_ANALYZE = {"modes": {}, "frf": {"--max-frequency": "5"}, "posture": {"--step": "15"}, "stiffness": {"--points": "3"},
            "veering": {"--points": "3"},
            "sweep": {"--amplitudes": "3", "--frequencies": "1,1.5,0.25", "--dwell": "2", "--workers": "1"},
            "identify": {"--frequencies": "4.9", "--fit-stiffness": "seat"}}


def _analyze(subcommand: str) -> Callable[[Inputs, Option], Line]:
    def line(inputs: Inputs, option: Option) -> Line:
        options: dict[str, str | None] = {"--out": "out", "--no-plots": None, **_ANALYZE[subcommand]}
        if option.dest in ("bag", "floor_topic", "head_topic", "resolution"):  # the options of a bag, with one
            options.update({"--bag": str(inputs.bag), "--floor-topic": "/imu", "--head-topic": "/speed"})
        return Line([subcommand], options)

    return line


_SIGNAL_LINES = {"sine": {"--frequency": "4", "--amplitude-mm": "1", "--duration": "1"},
                 "stepped-sine": {"--start-hz": "1", "--stop-hz": "1.2", "--dwell": "0.5"},
                 "chirp": {"--start-hz": "1", "--stop-hz": "5", "--amplitude-mm": "1", "--duration": "1"},
                 "log-sweep": {"--start-hz": "1", "--stop-hz": "5", "--amplitude-mm": "1", "--duration": "1"},
                 "random": {"--duration": "1"},
                 "road": {"--class": "A", "--duration": "1"},
                 "bumps": {"--bump": "5:10:0.5", "--duration": "1"},
                 "drive": {"--segment": "20:A:20"}}
_ALTERNATIVES = {"amplitude_mps2": "--amplitude-mm", "gd0": "--class"}  # given instead of the other


def _make_bag(inputs: Inputs, option: Option) -> Line:
    from seated_occupant.cli._make_bag_options import APPLIES

    signal = APPLIES.get(option.dest, ("random",))[0]
    options: dict[str, str | None] = {"--signal": signal, "--rate": "100", "--quiet": None, **_SIGNAL_LINES[signal]}
    options.pop(_ALTERNATIVES.get(option.dest, ""), None)
    return Line(["bag"], options)


def _replay(inputs: Inputs, option: Option) -> Line:
    options: dict[str, str | None] = {"--duration": "0.05"}
    if option.dest in ("record", "record_output", "force", "wait_timeout", "drain_timeout"):
        options.update({"--record": "/nobody", "--record-output": "recorded", "--wait-timeout": "0.5"})
    return Line([str(inputs.bag)], options)


def _fleet(inputs: Inputs, option: Option) -> Line:
    options: dict[str, str | None] = {"--out": "out", "--no-progress": None}
    if option.dest not in ("workers", "allowed_failures"):  # LocalCluster options: no --scheduler with them
        options.update({"--scheduler": inputs.scheduler, "--connect-timeout": "1"})
    return Line([str(inputs.bag)], options)


def _fleet_main(argv: list[str]) -> int:
    from seated_occupant.cli import fleet

    return fleet.main(argv)


def _fleet_parser() -> argparse.ArgumentParser:
    from seated_occupant.cli import fleet

    return fleet._parser()


def _sweeps() -> list[Sweep]:
    analyze_parsers = subparsers(analyze._parser())
    sweeps = [
        Sweep("comfort (CSV)", comfort.main, comfort._parser(), _comfort_csv,
              lambda o: o.dest in comfort._CSV_ONLY + comfort._BOTH),
        Sweep("comfort (bag)", comfort.main, comfort._parser(), _comfort_bag,
              lambda o: o.dest in comfort._BAG_ONLY + comfort._BOTH),
        Sweep("process", process.main, process._parser(), _process),
        Sweep("bag_info", bag_info.main, bag_info._parser(), _bag_info),
        Sweep("model_report", model_report.main, model_report._parser(), _model_report),
        Sweep("exposure", exposure.main, exposure._parser(), _exposure),
        *(Sweep(f"analyze {name}", analyze.main, sub, _analyze(name), command_parser=analyze._parser())
          for name, sub in analyze_parsers.items()),
        Sweep("make_bag", make_bag.main, make_bag._parser(), _make_bag),
        Sweep("replay", replay.main, replay._parser(), _replay),
        Sweep("occupant_node", occupant_node.main, occupant_node._parser(), lambda inputs, option: Line([])),
    ]
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:  # the fleet extra is not installed: its own tests skip too
        return sweeps
    return [*sweeps, Sweep("fleet", _fleet_main, _fleet_parser(), _fleet)]


SWEEPS = {sweep.name: sweep for sweep in _sweeps()}


# ---- the values an option legitimately takes --------------------------------------------------------------

ACCEPTED: dict[tuple[str, str], tuple[frozenset[str], str]] = {
    # (sweep, option): (values accepted, why)
    **{(name, "--out"): (NAMES, "the name of a folder to create") for name in SWEEPS
       if name.startswith(("process", "model_report", "analyze", "fleet", "exposure"))},
    **{("exposure", f"--{name}"): (frozenset(BAD_VALUES), "free text of the sheet's heading")
       for name in ("operator", "machine", "date", "measured-at", "instrument")},
    ("make_bag", "OUT"): (NAMES, "the name of a bag folder to create"),
    ("replay", "--record-output"): (NAMES, "the name of a bag folder to create"),
    ("analyze identify", "--name"): (NAMES, "a name for the identified occupant"),
    ("make_bag", "--frame-id"): (NAMES, "a frame name (any printable text)"),
    ("make_bag", "--topic"): (ROS_NAMES, "a valid ROS 2 topic name"),
    ("replay", "--record"): (ROS_NAMES, "a valid ROS 2 topic name (recorded once a node publishes it)"),
    ("fleet", "--topic"): (ROS_NAMES, "a valid ROS 2 topic name; a recording without it is a failed row"),
    ("process", "--namespace"): (ROS_NAMES | {""}, "a valid ROS 2 namespace ('' the root, the default)"),
    ("fleet", "--namespace"): (ROS_NAMES | {""}, "a valid ROS 2 namespace ('' the root, the default)"),
    ("make_bag", "--seed"): (frozenset({"0", HUGE}), "any integer >= 0 seeds numpy's generator"),
    ("make_bag", "--noise"): (frozenset({"0"}), "no noise, the default"),
    ("make_bag", "--start-ns"): (frozenset({"0"}), "the epoch is a valid first stamp"),
    ("comfort (CSV)", "--stamp-tolerance"): (frozenset({"0"}), "resample at any jitter"),
    ("comfort (CSV)", "--settle"): (frozenset({"0"}), "measure the whole record, the default"),
    ("replay", "--start-offset"): (frozenset({"0"}), "from the start, the default"),
    ("replay", "--rate"): (frozenset({HUGE}), "as fast as messages can be published (as ros2 bag play --rate)"),
    ("replay", "--duration"): (frozenset({HUGE}), "longer than the bag: the whole bag"),
    ("exposure", "--start-age"): (frozenset({"0"}), "SpinalOccupant takes any age b >= 0 (Annex C sets no lower one)"),
    ("comfort (CSV)", "--start-age"): (frozenset({"0"}), "the node's spinal_start_age_years takes any b >= 0"),
    ("comfort (bag)", "--start-age"): (frozenset({"0"}), "the node's spinal_start_age_years takes any b >= 0"),
    ("fleet", "--allowed-failures"): (frozenset({"0"}), "no worker death allowed"),
}


def _accepted(sweep: str, option: Option, value: str) -> bool:
    values, _ = ACCEPTED.get((sweep, option.flag), (frozenset(), ""))
    return value in values


# ---- running one case -------------------------------------------------------------------------------------


class Outcome(NamedTuple):
    code: object
    lines: list[str]
    left: list[str]


def _call(main: Callable[[list[str]], int], argv: list[str], capsys: pytest.CaptureFixture[str],
          folder: Path) -> Outcome:
    capsys.readouterr()
    try:
        code: object = main(argv)
    except SystemExit as exited:  # argparse's refusal
        code = exited.code
    except Exception as error:  # noqa: BLE001 - a traceback the user would see
        code = f"traceback: {type(error).__name__}: {error}"
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    left = sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))
    return Outcome(code, lines, left)


def _problem(prog: str, option: Option, value: str, outcome: Outcome) -> str | None:
    """What is wrong with a refusal (None: one line from the command naming the option or the value, exit 2,
    nothing written)."""
    code, lines, left = outcome
    if code != 2:
        return f"exit {code}"
    if len(lines) != 1 or any("Traceback" in line for line in lines):
        return f"{len(lines)} lines: {lines}"
    if not lines[0].startswith(prog.split(maxsplit=1)[0]):
        return f"not the command's line: {lines[0]!r}"
    if not option.positional and not _names_option(option, value, lines[0]):
        return f"does not name {option.flag}: {lines[0]!r}"
    if option.takes_value and not _names_value(value, lines[0]):
        return f"does not name {value!r}: {lines[0]!r}"
    if left:
        return f"wrote {left}"
    return None


def _names_option(option: Option, value: str, line: str) -> bool:
    """Whether ``line`` says which option is wrong: it names the option as typed, the thing it sets
    (``--occupant``: "occupant file ..."), or quotes the value given ("no column 'text' for time")."""
    return (any(s in line for s in option.spellings) or option.dest.replace("_", " ") in line.lower()
            or repr(value) in line)


def _names_value(value: str, line: str) -> bool:
    """Whether ``line`` names ``value``: as typed, as the number it is (``1e+20``), or as empty."""
    if not value:
        return "''" in line or "empty" in line
    shown = {value.lower()}
    try:
        shown.add(f"{float(value):g}")
    except ValueError:
        pass
    return any(s in line.lower() for s in shown)


def _cases() -> Iterator[tuple[str, Option]]:
    for name, sweep in SWEEPS.items():
        for option in parser_options(sweep.parser):
            if option.dest == "command" or not sweep.only(option):
                continue
            yield name, option


CASES = list(_cases())


@pytest.mark.parametrize(("sweep_name", "option"), CASES, ids=[f"{s}:{o.flag}" for s, o in CASES])
def test_every_bad_value_of_every_option_is_one_line_exit_2_nothing_written(
        inputs: Inputs, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        sweep_name: str, option: Option) -> None:
    sweep = SWEEPS[sweep_name]
    folder = tmp_path / "cwd"
    folder.mkdir()
    monkeypatch.chdir(folder)
    line = sweep.line(inputs, option)
    problems = []
    for value in BAD_VALUES:
        argv = line.argv(option, value)
        if _accepted(sweep_name, option, value):
            (sweep.command_parser or sweep.parser).parse_args(argv)  # taken as typed; not run (it would do the work)
            continue
        problem = _problem(sweep_name, option, value, _call(sweep.main, argv, capsys, folder))
        if problem is not None:
            problems.append(f"{' '.join(argv)!r}: {problem}")
            for entry in sorted(folder.iterdir(), reverse=True):
                _remove(entry)
    assert not problems, "\n".join(problems)


def _remove(path: Path) -> None:
    import shutil

    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def test_the_sweep_covers_every_executable_and_the_exceptions_are_options() -> None:
    from importlib.metadata import entry_points

    swept = {s.split()[0] for s, _ in CASES}
    installed = {e.name for e in entry_points(group="console_scripts") if e.value.startswith("seated_occupant.")}
    assert installed - ({"fleet"} if "fleet" not in SWEEPS else set()) <= swept, "an executable is not swept"
    assert {"comfort", "process", "bag_info", "model_report", "analyze", "make_bag", "replay", "occupant_node",
            "exposure"} <= swept
    known = {(s, o.flag) for s, o in CASES}
    assert set(ACCEPTED) <= known | {k for k in ACCEPTED if k[0] not in SWEEPS}, set(ACCEPTED) - known
    for (_, _), (values, reason) in ACCEPTED.items():
        assert values <= set(BAD_VALUES) and reason


# ---- as the user types it: the installed executables ---------------------------------------------------------

# (executable, arguments after the valid inputs, what the line names): one bad value each, in a subprocess.
AS_TYPED = [("make_bag", ["bag", "--signal", "random", "--duration", "1", "--start-ns", "-1"], "--start-ns"),
            ("process", ["{bag}", "--out", "out", "--jobs", "text"], "--jobs"),
            ("occupant_node", ["--warm-up=1"], "--warm-up")]


@pytest.mark.parametrize(("executable", "arguments", "named"), AS_TYPED, ids=[a[0] for a in AS_TYPED])
def test_an_installed_executable_gives_the_same_one_line(inputs: Inputs, tmp_path: Path, executable: str,
                                                         arguments: list[str], named: str) -> None:
    argv = [str(BIN / executable), *(a.format(bag=inputs.bag) for a in arguments)]
    done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and lines[0].startswith(f"{executable}:") and named in lines[0], done.stderr
    assert "Traceback" not in done.stderr and not list(tmp_path.iterdir())
