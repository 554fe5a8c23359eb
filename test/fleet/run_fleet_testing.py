"""The fleet command with the test processor (fleet_testing.py): python run_fleet_testing.py ARGS..."""

from __future__ import annotations

import sys

from seated_occupant.cli.fleet import run

if __name__ == "__main__":
    import fleet_testing

    sys.exit(run(sys.argv[1:], processor=fleet_testing.PROCESSOR))
