"""Synthetic test data with known truth: seat-floor signals, ISO 8608 roads, sensors and IMU bags.

Modules:
    signals: sines, the paper's stepped-sine sweep, chirps, band-limited random, roads and drives as
        floor displacement, velocity and acceleration that belong together exactly (:class:`FloorSignal`).
    roads: ISO 8608 road profiles, bumps and potholes, and the quarter car that turns a road into floor motion.
    sensors: seat-surface, backrest, feet and head sensors made from a floor signal through stated transfers.
    imu: how an IMU reads the floor (gravity, noise, bias, tilt).
    bag: a floor signal as an IMU reads it, with its ground truth, written as a rosbag2 MCAP bag.

The generators are pure numpy and know nothing of files; only :mod:`.bag` writes, through
:mod:`seated_occupant.io`'s bag writer. The modules were ``seated_occupant.io.signals``, ``io.roads``,
``io.synthetic_sensors`` and ``io.synthetic_bag``; those names still import (CHANGELOG.md, "moved import
paths").
"""
