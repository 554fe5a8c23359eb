"""Page blocks besides tables and plots: sections, text, notices, facts (label: value) and provenance.

A block is anything with ``write(out)`` (see ``_render.Block``); these and :class:`~.table.Table` and
:class:`~.plots.Plot` are the ones the reports use. Text is always escaped; numbers are
:class:`~.values.Value` cells, so they carry their report.json path.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage._text import attributes, escape
from seated_occupant.htmlpage.values import Cell, Tone, Value, join_key, render_cell

if TYPE_CHECKING:
    from seated_occupant.htmlpage._render import Block, Render

__all__ = ["Facts", "Notes", "Notice", "Paragraph", "Provenance", "Section"]


@dataclass(frozen=True)
class Section:
    """A titled part of a page (``<section>`` with an ``<h2>``); ``anchor``: its id, for links to it."""

    title: str
    blocks: Sequence[Block]
    anchor: str | None = None

    def write(self, out: Render) -> None:
        """The heading, then each block."""
        out.add(f"<section{attributes(id=self.anchor)}><h2>{escape(self.title)}</h2>")
        for block in self.blocks:
            block.write(out)
        out.add("</section>")


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text."""

    text: str

    def write(self, out: Render) -> None:
        """The ``<p>``."""
        out.add(f"<p>{escape(self.text)}</p>")


@dataclass(frozen=True)
class Notice:
    """A boxed message in a verdict's colour and mark, e.g. a failed recording's error."""

    tone: Tone
    text: str

    def write(self, out: Render) -> None:
        """The box (role ``alert`` for a bad one, so a screen reader says it first)."""
        role = "alert" if self.tone is Tone.BAD else "note"
        out.add(f'<div class="notice v-{self.tone.value}" role="{role}"><span class="v-mark" aria-hidden="true">'
                f"{self.tone.mark}</span> {escape(self.text)}</div>")


@dataclass(frozen=True)
class Notes:
    """A bulleted list of remarks (e.g. the assessment's notes), with an optional heading."""

    items: Sequence[str]
    title: str = ""

    def write(self, out: Render) -> None:
        """The list (nothing for no items)."""
        if not self.items:
            return
        heading = f"<h3>{escape(self.title)}</h3>" if self.title else ""
        out.add(heading + '<ul class="notes">' + "".join(f"<li>{escape(i)}</li>" for i in self.items) + "</ul>")


@dataclass(frozen=True)
class Facts:
    """Labelled values as a definition list (the input accounting: samples, drops, gaps, restarts)."""

    items: Sequence[tuple[str, Cell]]
    title: str = ""

    def write(self, out: Render) -> None:
        """The ``<dl>``."""
        heading = f"<h3>{escape(self.title)}</h3>" if self.title else ""
        body = "".join(f"<dt>{escape(label)}</dt><dd>{render_cell(cell)}</dd>" for label, cell in self.items)
        out.add(f'{heading}<dl class="facts">{body}</dl>')


@dataclass(frozen=True)
class Provenance:
    """Where the numbers came from: a report's provenance mapping, shown nested and complete.

    Every leaf (number, text, bool, null) is a :class:`Value` keyed ``key.path.to.leaf``, so the page's
    provenance is checked against the report's JSON like its metrics. A mapping of more than
    ``fold_after`` entries below the top (the occupant's parameters) is folded; it opens on a click.
    """

    mapping: Mapping[str, Any]
    key: str = "provenance"
    title: str = "Provenance"
    fold_after: int = 8

    def write(self, out: Render) -> None:
        """The heading and the nested lists."""
        out.add(f'<div class="provenance"><h3>{escape(self.title)}</h3>{self._mapping(self.mapping, self.key, 0)}'
                "</div>")

    # Any: JSON/YAML-ready values of mixed types
    def _mapping(self, mapping: Mapping[str, Any], key: str, depth: int) -> str:
        items = []
        for name, value in mapping.items():
            child = self._node(value, f"{key}.{join_key(name)}", depth + 1)
            items.append(f"<dt>{escape(name)}</dt><dd>{child}</dd>")
        body = f'<dl class="facts">{"".join(items)}</dl>'
        if depth > 0 and len(mapping) > self.fold_after:
            return f"<details><summary>{len(mapping)} entries</summary>{body}</details>"
        return body

    def _node(self, value: Any, key: str, depth: int) -> str:  # Any: values of mixed types (JSON-ready)
        if isinstance(value, Mapping):
            return self._mapping(value, key, depth) if value else "(none)"
        if isinstance(value, (list, tuple)):
            if not value:
                return "(none)"
            items = "".join("<li>" + self._node(v, f"{key}.{i}", depth + 1) + "</li>" for i, v in enumerate(value))
            return f'<ol class="plain">{items}</ol>'
        if value is None or isinstance(value, (str, bool)):
            return Value(value, key).html()
        if isinstance(value, numbers.Integral):
            return Value(int(value), key).html()
        if isinstance(value, numbers.Real):
            return Value(float(value), key, digits=None).html()  # settings exactly as given
        raise ParameterError(f"provenance {key}: {type(value).__name__} value, expected what JSON holds")

