"""The seated basicentric axes (ISO 2631-1 Figure 1), shared by the metrics and the record readers."""

from __future__ import annotations

from enum import Enum

__all__ = ["Axis"]


class Axis(Enum):
    """Basicentric seated axes (x fore-aft, y lateral, z vertical; REP-103 body axes)."""

    X = "x"
    Y = "y"
    Z = "z"
