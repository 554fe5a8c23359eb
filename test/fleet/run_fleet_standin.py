"""The fleet command with the stand-in processor (test support, see fleet_standin.py).

    python run_fleet_standin.py ARGS...
"""

from __future__ import annotations

import sys

from seated_occupant.cli.fleet import run

if __name__ == "__main__":
    import fleet_standin

    sys.exit(run(sys.argv[1:], processor=fleet_standin.PROCESSOR))
