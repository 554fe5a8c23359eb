"""A self-contained HTML page: every script and style inline, nothing fetched when it is opened.

    page = Page("drive_01", [Section("Metrics", [Table(...)]), time_history(...), Provenance(report["provenance"])])
    page.write(folder / "report.html")

The page carries a Content-Security-Policy that allows no network request at all (inline scripts and
styles only), so a report opened on a test vehicle or a secured network never reaches out, whatever
a browser would otherwise do. Links between reports are relative (:class:`~.values.Link` refuses
anything else), so a zipped folder of reports still works. The uPlot library and its licence are inlined
only into pages with plots, the table script only into pages with an interactive table.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING

from seated_occupant.errors import OutputExistsError, OutputFolderError
from seated_occupant.htmlpage import assets
from seated_occupant.htmlpage._render import Block, Render
from seated_occupant.htmlpage._text import attributes, escape, inline_script, inline_style, json_script

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["GENERATOR", "Page", "PrintLayout", "is_package_page"]

#: The generator meta tag's content prefix: a page holding it was written here (and may be replaced).
GENERATOR = "seated_occupant.htmlpage"

# No fetch of any kind (scripts, styles, images, fonts, frames, connections); inline scripts and styles
# only; images only as data: URLs. Navigation by a link is not a fetch and stays allowed.
CONTENT_SECURITY_POLICY = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                           "img-src data:; base-uri 'none'; form-action 'none'")


class PrintLayout(Enum):
    """How a page prints on A4."""

    PAGES = "pages"  # a long report: sections flow over pages, a table's header repeats on each
    ONE_PAGE = "one-page"  # a sheet meant for one page (the exposure sheet): tighter type, smaller plots


@dataclass(frozen=True)
class Page:
    """A page of ``blocks`` under the heading ``title`` (and ``subtitle``)."""

    title: str
    blocks: Sequence[Block]
    subtitle: str = ""
    print_layout: PrintLayout = PrintLayout.PAGES

    def render(self) -> str:
        """The whole HTML document."""
        from seated_occupant import __version__

        out = Render()
        for block in self.blocks:
            block.write(out)
        styles = [assets.own_asset("page.css"), assets.own_asset("print.css")]
        scripts = []
        credit = ""
        if out.plots:
            styles.append(assets.uplot_css())
            licence = f"/*! uPlot {assets.UPLOT_VERSION}, https://github.com/leeoniya/uPlot\n{assets.uplot_licence()}*/"
            scripts += [json_script("plot-data", out.plots), inline_script(assets.uplot_script(), preamble=licence),
                        inline_script(assets.own_asset("plots.js"))]
            credit = (f" Plots drawn with uPlot {assets.UPLOT_VERSION} (MIT licence; the licence is in this file's "
                      "source).")
        if out.interactive_tables:
            scripts.append(inline_script(assets.own_asset("table.js")))
        subtitle = f'<p class="subtitle">{escape(self.subtitle)}</p>' if self.subtitle else ""
        head = "".join((
            '<meta charset="utf-8">',
            '<meta name="viewport" content="width=device-width, initial-scale=1">',
            f"<meta{attributes(http_equiv='Content-Security-Policy', content=CONTENT_SECURITY_POLICY)}>",
            f"<meta{attributes(name='generator', content=f'{GENERATOR} (seated_occupant {__version__})')}>",
            f"<title>{escape(self.title)}</title>",
            *(inline_style(s) for s in styles),
        ))
        return "".join((
            f'<!DOCTYPE html>\n<html lang="en"><head>{head}</head>',
            f"<body{attributes(class_=f'print-{self.print_layout.value}')}>",
            f"<header><h1>{escape(self.title)}</h1>{subtitle}</header><main>",
            *out.parts,
            f"</main><footer data-words>Written by seated_occupant {escape(__version__)}.{escape(credit)}</footer>",
            *scripts,
            "</body></html>\n",
        ))

    def write(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the page to ``path`` (atomically: a reader never sees half a page) and return it.

        An existing file is replaced only if this package wrote it (its generator tag says so), or with
        ``force``; anything else raises :class:`OutputExistsError` and is left as it was.
        """
        target = Path(path)
        if target.is_dir():
            raise OutputFolderError(f"page {str(target)!r} is a folder; give a file path such as report.html")
        if target.exists() and not force and not is_package_page(target):
            raise OutputExistsError(f"page {str(target)!r} exists and was not written by this package; pass "
                                    "force=True to replace it", parameters=("force",))
        if not target.parent.is_dir():
            raise OutputFolderError(f"page {str(target)!r}: folder {str(target.parent)!r} does not exist")
        text = self.render()
        handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as stream:
                stream.write(text)
            os.chmod(temporary, 0o644)
            os.replace(temporary, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(temporary)
            raise
        return target


def is_package_page(path: str | Path) -> bool:
    """Whether the file at ``path`` is a page this package wrote (its head holds the generator tag)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as stream:
            head = stream.read(4096)
    except OSError:
        return False
    return f'name="generator" content="{GENERATOR} ' in head
