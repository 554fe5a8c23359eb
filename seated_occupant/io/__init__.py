"""Reading and writing files: CSV acceleration records, YAML 1.2 files, output folders, target curves,
occupant files and bag recordings.

Modules:
    records, record_units: CSV acceleration records (time column or fixed rate), the units in their header.
    digest: the SHA-256 of a file (occupant files, files added to a user's folder).
    staging: hidden staging folders beside an output, and the one atomic swap that puts it in place.
    yaml12: flat YAML 1.2 files with line numbers.
    outdir: output folders this package made (marker file), replaced atomically, others refused.
    targets, occupant_file: target curves (analyze identify), occupant YAML files read and written.
    mcap_format, mcap_index, bag_metadata: the MCAP file writer and reader, rosbag2 metadata.yaml (the bytes
        of messages and records: :mod:`seated_occupant.codec`).
    bag_writer: rosbag2 MCAP writing (atomic).
    bag_reader, bag_messages, accel_reader: opening bags (MCAP, sqlite3, bare .mcap) and what they hold, their
        raw messages streamed (file or log-time order), acceleration topics decoded into numpy chunks.

Readers refuse values beyond :mod:`seated_occupant.limits` and name the file, line and column of a bad
cell; their messages name the data, never a command-line option (the commands add those).

Test signals, roads, synthetic sensors and bags moved to :mod:`seated_occupant.synthetic`, the STH from
a bag to :mod:`seated_occupant.analysis.bag_sth`; the old module names still import (CHANGELOG.md,
"moved import paths").
"""

from seated_occupant._moved import register_moved

# Modules that moved (CHANGELOG.md, "moved import paths"); the old names import the new modules.
register_moved({
    f"{__name__}.signals": "seated_occupant.synthetic.signals",
    f"{__name__}.roads": "seated_occupant.synthetic.roads",
    f"{__name__}.synthetic_sensors": "seated_occupant.synthetic.sensors",
    f"{__name__}.synthetic_bag": "seated_occupant.synthetic.bag",
    f"{__name__}.bag_sth": "seated_occupant.analysis.bag_sth",
    f"{__name__}.cdr": "seated_occupant.codec.cdr",
    f"{__name__}.emission_cdr": "seated_occupant.live.emission_cdr",
})
