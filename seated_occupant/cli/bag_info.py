"""``ros2 run seated_occupant bag_info BAG``: what a rosbag2 bag (MCAP or sqlite3) or .mcap file holds.

Prints files, size, storage, duration, start and end, message count, each topic with type, count and
offered QoS, the custom_data and the MCAP metadata record names, in the spirit of ``ros2 bag info``;
``--json`` gives the same as one JSON object. A missing, truncated or corrupt bag exits 2 with one line
naming the file; ``--salvage`` describes the readable part of a damaged MCAP file instead. The check
reads no chunk: the summary and its CRC, every chunk header and message index against the chunk
indexes and the statistics (16 bytes per message); ``--check`` also decompresses every chunk (chunk
CRCs where the writer computed them, every index entry against its record) and checks the
data-section CRC, reading the whole bag.
"""

from __future__ import annotations

import sys
from datetime import datetime, timezone
from typing import TYPE_CHECKING, Any

from seated_occupant.cli._common import EXIT_USAGE, Parser, emit, file_argument, run, to_json

if TYPE_CHECKING:
    import argparse
    from collections.abc import Sequence


def _parser() -> argparse.ArgumentParser:
    p = Parser(prog="bag_info", description="Describe a rosbag2 bag folder (MCAP or sqlite3) or a bare .mcap file.")
    p.add_argument("bag", type=file_argument, metavar="BAG")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--salvage", action="store_true", help="describe the readable part of a damaged MCAP file")
    p.add_argument("--check", action="store_true", help="also read every chunk (its CRC, its records against "
                   "the index) and the data-section CRC: finds damage inside the compressed data, reading it all")
    return p


def _stamp(ns: int) -> str:
    return f"{datetime.fromtimestamp(ns / 1e9, tz=timezone.utc).isoformat(timespec='milliseconds')} ({ns})"


def _qos(profiles: Sequence[Any]) -> str:  # Any: JSON/YAML-ready values of mixed types
    return "; ".join(f"{q.get('reliability', '?')}, {q.get('durability', '?')}, {q.get('history', '?')} "
                     f"{q.get('depth', '?')}" for q in profiles) or "-"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (0, 2 unusable bag, 130 SIGINT)."""
    args = _parser().parse_args(argv)
    return run("bag_info", lambda: _main(args))


def _main(args: argparse.Namespace) -> int:
    from seated_occupant.errors import SeatedOccupantError
    from seated_occupant.io.bag_reader import check_intact, open_bag

    try:
        info = open_bag(args.bag, salvage=args.salvage)
        if not args.salvage:
            check_intact(info, deep=args.check)  # a folder is described from metadata.yaml: damage is found here
    except SeatedOccupantError as exc:
        print(f"bag_info: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    size = sum(f.stat().st_size for f in info.files)
    duration = max(0, info.end_ns - info.start_ns)
    checked = ("nothing (--salvage describes the readable part)" if args.salvage else
               "every chunk read (records, CRCs where written) and the indexes" if args.check else
               "summary (CRC), chunk headers and message indexes; chunk contents not read (--check reads them)")
    if info.storage == "sqlite3" and not args.salvage:
        checked = "SQLite's quick_check" if args.check else "the tables read (--check runs SQLite's quick_check)"
    if args.json:
        document = {"path": str(info.path), "storage": info.storage, "files": [str(f) for f in info.files],
                    "size_bytes": size, "start_ns": info.start_ns, "end_ns": info.end_ns, "duration_ns": duration,
                    "message_count": info.message_count,
                    "topics": [{"name": t.name, "type": t.msgtype, "message_count": t.message_count,
                                "offered_qos_profiles": list(t.offered_qos)} for t in info.topics],
                    "custom_data": dict(info.custom_data), "described_from": info.source, "checked": checked,
                    "mcap_metadata": {k: dict(v) for k, v in info.mcap_metadata.items()}}
        return emit("bag_info", to_json(document))
    width = max([len(t.name) for t in info.topics] + [5])
    lines = [f"Files:             {', '.join(f.name for f in info.files)}",
             f"Bag size:          {size / 1e6:.3f} MB",
             f"Storage id:        {info.storage}",
             f"Duration:          {duration / 1e9:.3f} s",
             f"Start:             {_stamp(info.start_ns)}",
             f"End:               {_stamp(info.end_ns)}",
             f"Messages:          {info.message_count}",
             f"Described from:    {info.source}",
             f"Checked:           {checked}",
             "Topic information:"]
    for t in info.topics:
        lines.append(f"  {t.name:<{width}}  {t.msgtype:<36} {t.message_count:>9} msgs  QoS: {_qos(t.offered_qos)}")
    if info.custom_data:
        lines.append("Custom data:")
        lines.extend(f"  {k}: {v}" for k, v in info.custom_data.items())
    if info.mcap_metadata:
        lines.append(f"MCAP metadata:     {', '.join(info.mcap_metadata)}")
    return emit("bag_info", "\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
