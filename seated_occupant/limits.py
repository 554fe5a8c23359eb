"""Physical limits shared by every reader of measured data (CSV records, the live node, bag tools).

A value beyond these is not a measurement but a unit mistake, a corrupt cell or a sensor fault, and is
refused (batch readers) or dropped and counted (the live pipeline) rather than propagated into metrics.
"""

from __future__ import annotations

STANDARD_GRAVITY_MPS2 = 9.80665
"""Standard acceleration of gravity g_n, m/s^2 (the value of 1 g in files, and the default occupant gravity)."""

MAX_ACCELERATION_MPS2 = 1.0e6
"""Largest acceleration magnitude taken as a measurement, m/s^2 (about 1e5 g; shock sensors top out lower)."""

MAX_SAMPLE_RATE_HZ = 1.0e6
"""Highest sample rate accepted from stamps or options, Hz (stamps 1 us apart).

Whole-body vibration lies below 100 Hz and vibration data loggers sample at most a few hundred kHz; a
higher rate is a unit mistake (stamps in us or ns read as s) and would make the weighting filters
(bilinear poles crowding z = 1) and the 1 s running windows meaningless or huge."""

MAX_STAMP_TOLERANCE = 1.0
"""Largest tolerance of a record's stamp spacing deviation, a fraction of the median spacing, below which the
stamps are taken as uniform (above it the record is resampled): a spacing off by the median spacing itself is
never jitter to ignore, and a larger tolerance would take any stamps up to the drop-out limit as uniform."""
