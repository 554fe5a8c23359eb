"""Tables: a metrics table as plain HTML, and a sortable, filterable, paged one (``interactive``).

A static table has every row in the HTML. An interactive table carries its rows as one inline JSON data
block (each row's HTML, its status and its sort key per column: the exact number, or the words a filter
compares) and only one page of them in the DOM (``page_rows``, 100 by default; the reader picks 50, 100,
500 or all): a page's open time grows with the table cells it lays out, and a fleet of 1000 recordings has
tens of thousands. ``assets/table.js`` sorts by any column (numbers by their exact value, empty cells
last) and filters by row status and by every column (a list of the values for a column of few distinct
words, a search box for one of many, a from/to range for a number column) on the data, then draws the
page again; the pager says which rows are shown ("rows 1-100 of 963, 37 filtered out"). Every row's
HTML is the same as a static table's, so every number drawn keeps its ``data-key`` and ``data-v``.
Without JavaScript the first page shows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant import _checks
from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage._text import attributes, escape, json_script
from seated_occupant.htmlpage.values import Cell, Link, Value, Verdict, render_cell, unit_html

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.htmlpage._render import Render

__all__ = ["PAGE_CHOICES", "Column", "Row", "Table"]

#: The rows per page a reader of an interactive table can pick (0: all).
PAGE_CHOICES = (50, 100, 500, 0)


@dataclass(frozen=True)
class Column:
    """A column heading and the unit of its values (shown in the heading)."""

    title: str
    unit: str = ""


@dataclass(frozen=True)
class Row:
    """One row: a cell per column; ``status`` (e.g. ``"ok"``, ``"failed"``) is what the status filter picks."""

    cells: Sequence[Cell]
    status: str | None = None


def _words(cell: Cell) -> str:
    """What a cell says, as a filter compares it."""
    if cell is None:
        return ""
    if isinstance(cell, str):
        return cell
    return cell.text


def _sort_key(cell: Cell, is_number: bool) -> float | int | str | None:
    """What table.js sorts and filters a cell by: a number column's exact value (None: empty), else its words."""
    if is_number:
        return cell.value if isinstance(cell, Value) and not isinstance(cell.value, (str, bool)) else None
    return _words(cell)


def _numeric(cells: Sequence[Cell]) -> bool:
    """A column is numeric when every cell it has is a number (a null Value counts as an empty number)."""
    present = [c for c in cells if c is not None]
    return bool(present) and all(
        isinstance(c, Value) and (c.value is None or (isinstance(c.value, (int, float))
                                                      and not isinstance(c.value, bool))) for c in present)


@dataclass(frozen=True)
class Table:
    """A table of ``rows`` under ``columns`` (a str is a column without unit).

    ``interactive``: sortable, filterable and paged, ``page_rows`` rows to a page at first (one of
    :data:`PAGE_CHOICES`, 0 for all); a text column with at most ``max_choices`` distinct values is filtered
    from a list of them, one with more by a search box.
    """

    columns: Sequence[Column | str]
    rows: Sequence[Row | Sequence[Cell]]
    caption: str = ""
    interactive: bool = False
    max_choices: int = 20
    page_rows: int = 100

    def write(self, out: Render) -> None:
        """The filters and the pager (if interactive), the table and its rows' data."""
        columns = [c if isinstance(c, Column) else Column(c) for c in self.columns]
        rows = [r if isinstance(r, Row) else Row(tuple(r)) for r in self.rows]
        where = f"table {self.caption!r}" if self.caption else "table"
        if not columns:
            raise ParameterError(f"{where}: no columns")
        for number, row in enumerate(rows, 1):
            if len(row.cells) != len(columns):
                raise ParameterError(f"{where}: row {number} has {len(row.cells)} cells, expected {len(columns)} "
                                     "(one per column)")
        if self.interactive and _checks.integer(f"{where}: rows per page", self.page_rows,
                                                minimum=0) not in PAGE_CHOICES:
            raise ParameterError(f"{where}: rows per page {self.page_rows}, expected one of {PAGE_CHOICES} (0: all)")
        numeric = [_numeric([row.cells[i] for row in rows]) for i in range(len(columns))]
        table_id = out.new_id("table")
        parts = []
        if self.interactive:
            out.interactive_tables += 1
            parts.append(self._filters(table_id, columns, rows, numeric))
        table = attributes(id=table_id, class_="data", data_interactive=self.interactive,
                           data_rows=len(rows) if self.interactive else None)
        parts.append(f"<table{table}>")
        if self.caption:
            parts.append(f"<caption>{escape(self.caption)}</caption>")
        parts.append("<thead><tr>")
        for column, is_number in zip(columns, numeric, strict=True):
            heading = escape(column.title) + unit_html(column.unit)
            if self.interactive:
                heading = f'<button type="button" title="sort">{heading}</button>'
            parts.append(f'<th scope="col"{attributes(data_type="number" if is_number else "text")}>{heading}</th>')
        parts.append("</tr></thead><tbody>")
        html_rows = [self._row(row, numeric) for row in rows]
        shown = len(rows) if not self.interactive or not self.page_rows else min(self.page_rows, len(rows))
        parts += html_rows[:shown]
        parts.append("</tbody></table>")
        if self.interactive:
            parts.append(self._pager(table_id, shown, len(rows)))
            data = [[html, row.status, *(_sort_key(cell, is_number) for cell, is_number in
                                        zip(row.cells, numeric, strict=True))]
                    for html, row in zip(html_rows, rows, strict=True)]
            parts.append(json_script(f"{table_id}-rows", data))
        out.add(f'<div class="table-block">{"".join(parts)}</div>')

    @staticmethod
    def _row(row: Row, numeric: Sequence[bool]) -> str:
        cells = []
        for cell, is_number in zip(row.cells, numeric, strict=True):
            kind = "n" if is_number else "v" if isinstance(cell, Verdict) else None
            cells.append(f"<td{attributes(class_=kind)}>{render_cell(cell)}</td>")
        return f"<tr{attributes(data_status=row.status)}>{''.join(cells)}</tr>"

    def _pager(self, table_id: str, shown: int, total: int) -> str:
        buttons = "".join(f'<button type="button"{attributes(data_page=page, aria_label=label, title=label)}'
                          f">{glyph}</button>"
                          for page, glyph, label in (("first", "\u00ab", "first page"), ("previous", "\u2039",
                                                     "previous page"), ("next", "\u203a", "next page"),
                                                     ("last", "\u00bb", "last page")))
        sizes = "".join(f"<option{attributes(value=n, selected=n == self.page_rows)}>{n or 'all'}</option>"
                        for n in PAGE_CHOICES)
        text = f"rows 1\u2013{shown} of {total}" if shown else "no rows"
        return (f'<div class="pager"{attributes(data_table=table_id)}>{buttons}'
                f'<output data-words aria-live="polite">{text}</output>'
                f'<label data-words>rows per page <select data-page-rows>{sizes}</select></label></div>')

    def _filters(self, table_id: str, columns: Sequence[Column], rows: Sequence[Row], numeric: Sequence[bool]) -> str:
        controls = []
        statuses = list(dict.fromkeys(r.status for r in rows if r.status is not None))
        if statuses:
            controls.append(_choice("status", statuses, attributes(data_filter="status")))
        for index, (column, is_number) in enumerate(zip(columns, numeric, strict=True)):
            if is_number:
                bounds = "".join("<input" + attributes(type="number", step="any", size=7, data_filter=bound,
                                                       data_col=index, aria_label=f"{column.title} {bound}",
                                                       placeholder=bound) + ">" for bound in ("min", "max"))
                controls.append(f'<label class="range" data-words>{escape(column.title)} {bounds}</label>')
                continue
            words = list(dict.fromkeys(_words(r.cells[index]) for r in rows))
            if statuses and all(_words(r.cells[index]) == (r.status or "") for r in rows):
                continue  # the column shows the row status: the status filter is its filter
            if any(isinstance(r.cells[index], Link) for r in rows) or len(words) > self.max_choices:
                box = attributes(type="search", size=12, data_filter="contains", data_col=index,
                                 placeholder="contains")
                controls.append(f"<label data-words>{escape(column.title)} <input{box}></label>")
            elif len(words) > 1:
                controls.append(_choice(column.title, words, attributes(data_filter="equals", data_col=index)))
        return f'<div class="filters" role="search"{attributes(data_table=table_id)}>{"".join(controls)}</div>'


def _choice(title: str, options: Sequence[str], control: str) -> str:
    items = "".join(f"<option{attributes(value=o)}>{escape(o) or '(empty)'}</option>" for o in options)
    return f'<label data-words>{escape(title)} <select{control}><option value="">all</option>{items}</select></label>'

