"""Analyses built on the occupant model: the model report, its plots, stepped-sine studies.

Offline processing of bags moved from here to :mod:`seated_occupant.offline` (CHANGELOG.md, "moved import
paths"); ``seated_occupant.analysis.bag_process`` still imports, with its old names and results
(:mod:`._bag_process_compat`).
"""

from seated_occupant._moved import register_moved

register_moved({f"{__name__}.bag_process": f"{__name__}._bag_process_compat"})
