"""Part files: one Parquet file per finished recording, written atomically and at most once.

Dask may run a task twice (a worker lost after finishing, a speculative rerun). The part is written to a
temporary file in the same folder and then hard-linked to its final name, which fails if the name exists:
the first complete write wins and a second write of the same task changes nothing. A reader therefore
sees a whole part or none. File systems without hard links fall back to a rename guarded by an existence
check (the same outcome unless two writers race within microseconds).
"""

from __future__ import annotations

import os
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

from seated_occupant.fleet.schema import COLUMN_NAMES, arrow_schema

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    import pyarrow as pa

__all__ = ["PART_SUFFIX", "PartState", "part_path", "part_state", "read_part", "rows_table", "write_part"]

PART_SUFFIX = ".parquet"


def part_path(parts_dir: str | Path, key: str) -> Path:
    """Where the part file of task ``key`` lives."""
    return Path(parts_dir) / f"{key}{PART_SUFFIX}"


def rows_table(rows: Sequence[dict[str, Any]]) -> pa.Table:  # Any: JSON/YAML-ready values of mixed types
    """Rows (dicts with every column) as a table of the results schema."""
    import pyarrow as pa

    schema = arrow_schema()
    columns = {name: [row.get(name) for row in rows] for name in COLUMN_NAMES}
    return pa.Table.from_pydict(columns, schema=schema)


# Any: JSON/YAML-ready values of mixed types
def write_part(parts_dir: str | Path, key: str, rows: Sequence[dict[str, Any]]) -> bool:
    """Write the rows of task ``key`` unless its part exists; True if this call created it."""
    import pyarrow.parquet as pq

    final = part_path(parts_dir, key)
    if final.exists():
        return False
    final.parent.mkdir(parents=True, exist_ok=True)
    temporary = final.with_name(f".{final.name}.{uuid.uuid4().hex}.tmp")
    try:
        pq.write_table(rows_table(rows), temporary)
        with open(temporary, "rb") as stream:
            os.fsync(stream.fileno())
        try:
            os.link(temporary, final)
        except FileExistsError:
            return False
        except OSError:  # no hard links on this file system
            if final.exists():
                return False
            os.replace(temporary, final)
        return True
    finally:
        temporary.unlink(missing_ok=True)


def read_part(path: str | Path) -> pa.Table:
    """A part file as a table of the results schema."""
    import pyarrow.parquet as pq

    return pq.read_table(path, schema=arrow_schema())


class PartState(NamedTuple):
    """What a part file on disk says: the recording's status, or why it cannot be read."""

    status: str | None  # None: damaged
    damage: str  # empty when readable


def part_state(path: str | Path) -> PartState:
    """The status stored in a part file, or its damage (truncated, not Parquet, no row) as one line."""
    import pyarrow as pa

    try:
        statuses = read_part(path).column("status").to_pylist()
    except (OSError, ValueError, pa.ArrowException) as error:
        reason = str(error).strip().splitlines()
        return PartState(None, f"{type(error).__name__}: {reason[0] if reason else 'unreadable'}")
    if not statuses or statuses[0] is None:
        return PartState(None, "no row in it")
    return PartState(str(statuses[0]), "")


def remove_parts(paths: Iterable[Path]) -> int:
    """Remove part files (of failed recordings to retry, or all with --force); how many were removed."""
    removed = 0
    for path in paths:
        try:
            path.unlink()
            removed += 1
        except FileNotFoundError:
            pass
    return removed
