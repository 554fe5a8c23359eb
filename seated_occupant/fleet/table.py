"""Consolidation: the part files of this run's tasks become one Parquet table and a CSV of the same rows.

Only parts whose key belongs to a task of this run are read (parts of other options or versions stay on
disk for a later run with those). Each key is one part file, so each recording is in the table once; the
rows are sorted by recording and location (floor, trunk, head). Both files are written to a temporary name
and renamed, so a reader (or an interrupted consolidation) never sees half a table.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.fleet.parts import part_path, read_part, rows_table
from seated_occupant.fleet.schema import LOCATIONS

if TYPE_CHECKING:
    import pyarrow as pa

__all__ = ["CSV_NAME", "TABLE_NAME", "consolidate", "read_table"]

TABLE_NAME = "results.parquet"
CSV_NAME = "results.csv"


#: How a top-level file of the output folder is written: ``replace(name, write)`` where ``write(path)`` writes it.
Replace = Callable[[str, Callable[[Path], object]], None]


def _replacer(out_dir: Path) -> Replace:
    def replace(name: str, write: Callable[[Path], object]) -> None:
        final = out_dir / name
        temporary = final.with_name(f".{final.name}.{uuid.uuid4().hex}.tmp")
        try:
            write(temporary)
            os.replace(temporary, final)
        finally:
            temporary.unlink(missing_ok=True)

    return replace


def consolidate(out_dir: Path, parts_dir: Path, keys: Iterable[str], *, replace: Replace | None = None) -> pa.Table:
    """Write ``results.parquet`` and ``results.csv`` from the existing parts of ``keys``; the table.

    ``replace`` writes each file (default: a temporary file in ``out_dir`` renamed to its name).
    """
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.csv as pa_csv
    import pyarrow.parquet as pq

    tables = [read_part(path) for key in sorted(set(keys)) if (path := part_path(parts_dir, key)).exists()]
    table = pa.concat_tables(tables) if tables else rows_table([])
    order = pa.array([LOCATIONS.index(v) if v in LOCATIONS else -1 for v in table["location"].to_pylist()],
                     type=pa.int8())
    indices = pc.sort_indices(table.append_column("_order", order),
                              sort_keys=[("recording", "ascending"), ("_order", "ascending")])
    table = table.take(indices)
    write = replace or _replacer(out_dir)
    write(TABLE_NAME, lambda path: pq.write_table(table, path))
    write(CSV_NAME, lambda path: pa_csv.write_csv(table, path))
    return table


def read_table(out_dir: str | Path) -> pa.Table:
    """The consolidated table of a fleet output folder."""
    import pyarrow.parquet as pq

    return pq.read_table(Path(out_dir) / TABLE_NAME)
