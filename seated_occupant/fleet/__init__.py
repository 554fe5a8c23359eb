"""Fleet processing: every recording of a fleet through the process pipeline on Dask, one results table.

Modules:
    inputs: finding recordings (bag folders, .mcap files, folders searched recursively, list files).
    tasks: task keys (recording identity and a hash of options, occupant file, package version).
    schema: the results table's columns; rows: rows from a recording's report.
    adapter: the one call into the per-recording process pipeline.
    worker: the Dask task; parts: atomic, write-once part files; table: consolidation to Parquet and CSV.
    cluster: LocalCluster (hosted by local_host, in a session of its own) or an existing scheduler.
    outfolder: the output folder under the package-wide overwrite rule; tally: every count of a run.
    run: the whole command; summary: plots for managers; report_page: the report.html to open in a browser.

dask, distributed and pyarrow come with the ``fleet`` extra (``pip install seated_occupant[fleet]``); they
are imported only where used, so this package imports without them.
"""

from __future__ import annotations
