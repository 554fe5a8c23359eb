"""Tables: a metrics table as plain HTML, and the same table sortable and filterable (``interactive``).

Every row is in the HTML (no virtual scrolling), so every number keeps its ``data-key`` and prints.
An interactive table sorts by any column (numbers by their exact value, empty cells last) and filters by
row status and by every column: a list of the values for a column of few distinct words, a search box for
one of many, a from/to range for a number column. ``assets/table.js`` does it in a few lines; without
JavaScript the table is still complete.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from seated_occupant.errors import ParameterError
from seated_occupant.htmlpage._text import attributes, escape
from seated_occupant.htmlpage.values import Cell, Link, Value, Verdict, render_cell, unit_html

if TYPE_CHECKING:
    from collections.abc import Sequence

    from seated_occupant.htmlpage._render import Render

__all__ = ["Column", "Row", "Table"]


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


def _numeric(cells: Sequence[Cell]) -> bool:
    """A column is numeric when every cell it has is a number (a null Value counts as an empty number)."""
    present = [c for c in cells if c is not None]
    return bool(present) and all(
        isinstance(c, Value) and (c.value is None or (isinstance(c.value, (int, float))
                                                      and not isinstance(c.value, bool))) for c in present)


@dataclass(frozen=True)
class Table:
    """A table of ``rows`` under ``columns`` (a str is a column without unit).

    ``interactive``: sortable and filterable; a text column with at most ``max_choices`` distinct values is
    filtered from a list of them, one with more by a search box.
    """

    columns: Sequence[Column | str]
    rows: Sequence[Row | Sequence[Cell]]
    caption: str = ""
    interactive: bool = False
    max_choices: int = 20

    def write(self, out: Render) -> None:
        """The filters (if interactive) and the table."""
        columns = [c if isinstance(c, Column) else Column(c) for c in self.columns]
        rows = [r if isinstance(r, Row) else Row(tuple(r)) for r in self.rows]
        where = f"table {self.caption!r}" if self.caption else "table"
        if not columns:
            raise ParameterError(f"{where}: no columns")
        for number, row in enumerate(rows, 1):
            if len(row.cells) != len(columns):
                raise ParameterError(f"{where}: row {number} has {len(row.cells)} cells, expected {len(columns)} "
                                     "(one per column)")
        numeric = [_numeric([row.cells[i] for row in rows]) for i in range(len(columns))]
        table_id = out.new_id("table")
        parts = []
        if self.interactive:
            out.interactive_tables += 1
            parts.append(self._filters(table_id, columns, rows, numeric))
        parts.append(f"<table{attributes(id=table_id, class_='data', data_interactive=self.interactive)}>")
        if self.caption:
            parts.append(f"<caption>{escape(self.caption)}</caption>")
        parts.append("<thead><tr>")
        for column, is_number in zip(columns, numeric, strict=True):
            heading = escape(column.title) + unit_html(column.unit)
            if self.interactive:
                heading = f'<button type="button" title="sort">{heading}</button>'
            parts.append(f'<th scope="col"{attributes(data_type="number" if is_number else "text")}>{heading}</th>')
        parts.append("</tr></thead><tbody>")
        for row in rows:
            parts.append(f"<tr{attributes(data_status=row.status)}>")
            for cell, is_number in zip(row.cells, numeric, strict=True):
                filter_words = _words(cell) if self.interactive and not is_number else None
                kind = "n" if is_number else "v" if isinstance(cell, Verdict) else None
                parts.append(f"<td{attributes(class_=kind, data_f=filter_words)}>{render_cell(cell)}</td>")
            parts.append("</tr>")
        parts.append("</tbody></table>")
        out.add(f'<div class="table-block">{"".join(parts)}</div>')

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
        shown = f"{len(rows)} of {len(rows)} rows"
        return (f'<div class="filters" role="search"{attributes(data_table=table_id)}>{"".join(controls)}'
                f'<output data-words aria-live="polite">{shown}</output></div>')


def _choice(title: str, options: Sequence[str], control: str) -> str:
    items = "".join(f"<option{attributes(value=o)}>{escape(o) or '(empty)'}</option>" for o in options)
    return f'<label data-words>{escape(title)} <select{control}><option value="">all</option>{items}</select></label>'

