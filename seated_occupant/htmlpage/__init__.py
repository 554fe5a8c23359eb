"""Self-contained HTML pages for reports people open in a browser: tables, verdicts, interactive plots.

This layer knows nothing of recordings, fleets or ISO 2631: it builds a page from blocks and writes one
HTML file with every script and style inline (the vendored uPlot for plots), so the file opens anywhere
without network access. The reports above it map their typed results onto these blocks:

- :class:`Value` (a number with its report.json path in ``data-key``), :class:`Verdict` (colour *and*
  words), :class:`Link` (relative only);
- :class:`Table` (a metrics table, or ``interactive=True``: sortable, filterable by status and by column);
- :class:`Plot` and its helpers :func:`time_history` (min/max envelopes, zoomable), :func:`distribution_plot`;
  :func:`min_max_envelope` decimates a long series for them; :class:`Spans` marks intervals of x (a
  recording's gaps and restarts on its time axis);
- :class:`Section`, :class:`Paragraph`, :class:`Notice`, :class:`Notes`, :class:`Facts`, :class:`Provenance`;
- :class:`Page` renders and writes them (:class:`PrintLayout` for A4 printing).

It imports numpy and the standard library only (no rclpy, numba, scipy or matplotlib).
"""

from __future__ import annotations

from seated_occupant.htmlpage._render import Block, Render
from seated_occupant.htmlpage.blocks import Facts, Notes, Notice, Paragraph, Provenance, Section
from seated_occupant.htmlpage.page import Page, PrintLayout, is_package_page
from seated_occupant.htmlpage.plots import (
    PALETTE,
    Axis,
    Band,
    Line,
    Mark,
    Plot,
    PlotKind,
    Scale,
    Spans,
    distribution_plot,
    min_max_envelope,
    time_history,
)
from seated_occupant.htmlpage.table import Column, Row, Table
from seated_occupant.htmlpage.values import (
    Cell,
    Link,
    Tone,
    Value,
    Verdict,
    format_number,
    join_key,
    relative_href,
)

__all__ = ["PALETTE", "Axis", "Band", "Block", "Cell", "Column", "Facts", "Line", "Link", "Mark", "Notes", "Notice",
           "Page", "Paragraph", "Plot", "PlotKind", "PrintLayout", "Provenance", "Render", "Row", "Scale", "Section",
           "Spans", "Table", "Tone", "Value", "Verdict", "distribution_plot", "format_number", "is_package_page",
           "join_key", "min_max_envelope", "relative_href", "time_history"]
