"""Reading and writing measured data: CSV acceleration records (and, later, rosbag2 recordings).

Modules:
    records: CSV acceleration records (time column or fixed rate, units from the header).

Readers refuse values beyond :mod:`seated_occupant.limits` and name the file, line and column of a bad
cell; their messages name the data, never a command-line option (the commands add those).
"""
