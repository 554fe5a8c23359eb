"""The scripts and styles a page inlines: the vendored uPlot and the package's own JS and CSS.

uPlot (MIT licence) is vendored from its npm tarball by ``tools/vendor_uplot.sh``, which checks the
tarball's sha256 and writes ``vendor/uPlot.SHA256SUMS``; a test recomputes those sums. The files are
package data (setup.py), read with importlib.resources, so pip, ``pip install -e`` and colcon install them
alike and nothing is fetched at install or view time.
"""

from __future__ import annotations

import functools
from importlib import resources

__all__ = ["UPLOT_VERSION", "own_asset", "uplot_css", "uplot_licence", "uplot_script"]

#: The vendored uPlot release (tools/vendor_uplot.sh and vendor/uPlot.SHA256SUMS name the same).
UPLOT_VERSION = "1.6.32"


@functools.cache
def _read(folder: str, name: str) -> str:
    return (resources.files("seated_occupant.htmlpage") / folder / name).read_text(encoding="utf-8")


def uplot_script() -> str:
    """uPlot's minified IIFE build (defines the global ``uPlot``)."""
    return _read("vendor", "uPlot.iife.min.js")


def uplot_css() -> str:
    """uPlot's stylesheet."""
    return _read("vendor", "uPlot.min.css")


def uplot_licence() -> str:
    """uPlot's MIT licence text, which every page that inlines uPlot carries beside it."""
    return _read("vendor", "uPlot.LICENSE")


def own_asset(name: str) -> str:
    """One of the package's own scripts or stylesheets in ``assets/`` (``plots.js``, ``page.css``, ...)."""
    return _read("assets", name)
