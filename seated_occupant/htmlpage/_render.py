"""What blocks write into while a page renders: its HTML, its plots' data and the scripts it needs.

Private to the htmlpage package: a block (a table, a plot, a section) is anything with
``write(out: Render)``; the page renders its blocks in order into one Render and then adds the data and
the scripts that the blocks asked for, so a page without plots carries no plotting library.
"""

from __future__ import annotations

from collections import Counter
from typing import Any, Protocol

__all__ = ["Block", "Render"]


class Render:
    """One page's HTML parts, plot specs and needed scripts, filled by its blocks in order."""

    def __init__(self) -> None:
        self.parts: list[str] = []
        self.plots: list[dict[str, Any]] = []
        self.interactive_tables = 0
        self._ids: Counter[str] = Counter()

    def add(self, html: str) -> None:
        """Append ``html`` to the page body."""
        self.parts.append(html)

    def new_id(self, prefix: str) -> str:
        """A new element id of the page: ``prefix-1``, ``prefix-2``, ..."""
        self._ids[prefix] += 1
        return f"{prefix}-{self._ids[prefix]}"

    def add_plot(self, spec: dict[str, Any]) -> None:  # Any: JSON/YAML-ready values of mixed types
        """Register a plot's spec (its data goes into the page's one plot-data element)."""
        self.plots.append(spec)


class Block(Protocol):
    """Anything a page can hold: it writes its own HTML (and plot data) into ``out``."""

    def write(self, out: Render) -> None:
        """Write the block into ``out``."""
