"""Real-browser harness of the HTML report tests: Debian's Chromium driven by Playwright, network blocked.

test/conftest.py registers this module as a pytest plugin, so its fixtures serve every test folder:

    def test_report(open_page, tmp_path):
        opened = open_page(tmp_path / "report.html")      # fresh browser context, network blocked
        assert opened.wait_for_plots() == 7                # every plot drew
        assert opened.problems() == []                     # no console error, no request, no uncaught error
        assert opened.key_mismatches(json.loads((tmp_path / "report.json").read_text())) == []

One browser per test session (starting Playwright's driver and Chromium costs seconds), a fresh context per
page. Chromium is `/usr/bin/chromium` (Debian's package; `playwright install` is never used, its downloads
are unreachable here) with a fresh temporary profile that Playwright makes per launch; its crash reporter's
files go to a temporary folder too. Without playwright or the browser the tests skip, saying why. Every
wait has a 30 s timeout: a hang guard, never a speed target (benchmarks/bench_html.py measures speed).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import tempfile
import urllib.parse
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

CHROMIUM = Path("/usr/bin/chromium")
LAUNCH_FLAGS = ("--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                "--no-first-run", "--disable-dev-shm-usage")
TIMEOUT_MS = 30_000
VIEWPORT = {"width": 1280, "height": 900}
# Two animation frames after the last plot drew: the canvas is composited and a screenshot shows it.
TWO_FRAMES = "() => new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)))"
ALL_DRAWN = ("() => { const plots = [...document.querySelectorAll('[data-plot]')];"
             " return plots.every(p => p.dataset.drawn && window.reportPlots && window.reportPlots[p.id]); }")
# Decimal numbers in the text (integers are too often names: ISO 2631-1, drive_0017).
DECIMAL = re.compile(r"(?<![\w.])[-+\u2212]?\d+[.,]\d+(?:[eE][-+]?\d+)?")
_UNKEYED_TEXT = """() => {
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const found = [];
  for (let node = walker.nextNode(); node; node = walker.nextNode()) {
    if (node.parentElement.closest('script, style, [data-key], [data-words], .uplot')) continue;
    if (node.textContent.trim()) found.push(node.textContent.trim());
  }
  return found;
}"""


def browser_unavailable() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (`pip install -e .[test]`, scripts/setup_env.sh does it)"
    if not os.access(CHROMIUM, os.X_OK):
        return (f"{CHROMIUM} is missing (Debian's chromium: as root `apt-get install chromium fonts-dejavu-core`, "
                "which scripts/setup_env.sh does)")
    return None


def _pdf_pages(pdf: bytes) -> int:
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", pdf))


@dataclass
class OpenedPage:
    """A page open in its own browser context, with what it logged and what it tried to fetch."""

    path: Path
    page: Any  # playwright.sync_api.Page
    console_errors: list[str] = field(default_factory=list)
    blocked: list[str] = field(default_factory=list)

    def goto(self, path: Path, *, wait_for_plots: bool = True) -> None:
        """Load the file ``path`` (until its load event, then until every plot drew)."""
        self.path = Path(path).absolute()
        self.page.goto(self.path.as_uri(), wait_until="load", timeout=TIMEOUT_MS)
        if wait_for_plots:
            self.wait_for_plots()

    def problems(self) -> list[str]:
        """Console errors, uncaught exceptions and blocked requests (a blocked one also logs an error)."""
        return [*self.console_errors, *(f"request blocked: {url}" for url in self.blocked)]

    def wait_for_plots(self) -> int:
        """Wait until every plot of the page has drawn (then two frames); the number of plots."""
        from playwright.sync_api import TimeoutError as PlaywrightTimeout

        try:
            self.page.wait_for_function(ALL_DRAWN, polling="raf", timeout=TIMEOUT_MS)
        except PlaywrightTimeout:
            raise AssertionError(f"{self.path.name}: not every plot drew within {TIMEOUT_MS / 1000:g} s; "
                                 f"page problems: {self.problems()}") from None
        self.page.evaluate(TWO_FRAMES)
        return int(self.page.evaluate("() => document.querySelectorAll('[data-plot]').length"))

    def plot_points(self) -> dict[str, list[int]]:
        """Points per series of each plot, read from uPlot's data (x left out)."""
        points: dict[str, list[int]] = self.page.evaluate(
            "() => Object.fromEntries(Object.entries(window.reportPlots)"
            ".map(([id, u]) => [id, u.data.slice(1).map(s => s.length)]))")
        return points

    def plot_specs(self) -> list[dict[str, Any]]:
        """The page's plot descriptions (ids, titles, series labels and colours) from its plot-data element."""
        specs: list[dict[str, Any]] = self.page.evaluate(
            "() => { const e = document.getElementById('plot-data'); return e ? JSON.parse(e.textContent) : []; }")
        for spec in specs:
            spec.pop("data")
        return specs

    def series_pixels(self, plot_id: str, colour: str, tolerance: int = 40) -> tuple[int, int]:
        """(pixels near ``colour``, pixels in all) in a screenshot of the plot area of ``plot_id``.

        Counting the series' own colour, not "not white": the axes, grid and labels alone ink thousands of
        pixels, so a plot whose series did not draw would still look busy.
        """
        from PIL import Image

        png = self.page.locator(f"#{plot_id} .u-over").screenshot(timeout=TIMEOUT_MS)
        rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)
        target = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)], dtype=np.int16)
        near = np.all(np.abs(rgb - target) <= tolerance, axis=2)
        return int(near.sum()), int(near.size)

    def keyed_values(self) -> list[tuple[str, str | None]]:
        """(data-key, data-v) of every keyed element, in page order."""
        pairs: list[tuple[str, str | None]] = [tuple(p) for p in self.page.evaluate(
            "() => [...document.querySelectorAll('[data-key]')].map(e => [e.dataset.key, e.dataset.v ?? null])")]
        return pairs

    def key_mismatches(self, document: Mapping[str, Any]) -> list[str]:
        """Every keyed element whose exact value is not the one at its path in ``document`` (empty: all equal)."""
        wrong = []
        for key, shown in self.keyed_values():
            try:
                want = lookup(document, key)
            except LookupError as missing:
                wrong.append(f"{key}: not in the document ({missing})")
                continue
            if shown is None:
                wrong.append(f"{key}: no data-v")
            elif json.loads(shown) != want or type(json.loads(shown)) is not type(want):
                wrong.append(f"{key}: page {shown}, document {json.dumps(want)}")
        return wrong

    def unkeyed_numbers(self) -> list[str]:
        """Text holding a decimal number outside any keyed element (words marked data-words excepted)."""
        texts: list[str] = self.page.evaluate(_UNKEYED_TEXT)
        return [t for t in texts if DECIMAL.search(t)]

    def link_problems(self) -> list[str]:
        """Every link that is not relative or does not lead to an existing file (or an id of this page)."""
        hrefs: list[str] = self.page.evaluate("() => [...document.querySelectorAll('a[href]')]"
                                              ".map(a => a.getAttribute('href'))")
        ids = set(self.page.evaluate("() => [...document.querySelectorAll('[id]')].map(e => e.id)"))
        problems = []
        for href in hrefs:
            parts = urllib.parse.urlsplit(href)
            if parts.scheme or parts.netloc or href.startswith("/"):
                problems.append(f"{href}: not a relative link")
            elif not parts.path:
                if parts.fragment not in ids:
                    problems.append(f"{href}: no element with that id")
            elif not (self.path.parent / urllib.parse.unquote(parts.path)).is_file():
                problems.append(f"{href}: no file {self.path.parent / urllib.parse.unquote(parts.path)}")
        return problems

    def links(self) -> list[Path]:
        """The files the page's relative links lead to."""
        hrefs: list[str] = self.page.evaluate("() => [...document.querySelectorAll('a[href]')]"
                                              ".map(a => a.getAttribute('href'))")
        return [self.path.parent / urllib.parse.unquote(urllib.parse.urlsplit(h).path) for h in hrefs
                if urllib.parse.urlsplit(h).path]

    def table_state(self, index: int = 0) -> dict[str, int]:
        """What the ``index``-th interactive table shows: ``first`` row (0-based), rows ``shown`` on this page,
        rows ``matching`` the filters, ``rows`` in all (table.js keeps them on the table element)."""
        state: dict[str, str] = self.page.locator("table[data-interactive]").nth(index).evaluate(
            "t => ({first: t.dataset.first, shown: t.dataset.shown, matching: t.dataset.matching,"
            " rows: t.dataset.rows})")
        return {k: int(v) for k, v in state.items()}

    def pages(self, index: int = 0) -> Iterator[Any]:
        """Show every page of the ``index``-th interactive table in turn, first to last, moving on by a click
        on the pager's next button as a reader does; yields the table's locator on each page. The table is
        left on its first page."""
        table = self.page.locator("table[data-interactive]").nth(index)
        pager = self.page.locator(f".pager[data-table='{table.get_attribute('id')}']")
        first, following = pager.locator("button[data-page=first]"), pager.locator("button[data-page=next]")
        if not first.is_disabled():
            first.click()
        yield table
        while not following.is_disabled():
            following.click()
            yield table
        if not first.is_disabled():
            first.click()

    def every_row(self, read: str, index: int = 0) -> list[Any]:
        """``read`` (JavaScript: a function of a ``<tr>``) of every row of the ``index``-th interactive table
        that the filters keep, in the order shown, page by page."""
        rows = f"t => [...t.tBodies[0].rows].map({read})"
        return [row for table in self.pages(index) for row in table.evaluate(rows)]

    def paged_key_mismatches(self, document: Mapping[str, Any], index: int = 0) -> tuple[list[str], set[str]]:
        """(:meth:`key_mismatches` on every page of the ``index``-th interactive table, every data-key seen)."""
        wrong: set[str] = set()
        keys: set[str] = set()
        for _ in self.pages(index):
            wrong.update(self.key_mismatches(document))
            keys.update(k for k, _ in self.keyed_values())
        return sorted(wrong), keys

    def pdf_pages(self) -> int:
        """Pages of the page printed to A4 (print stylesheet, backgrounds on)."""
        return _pdf_pages(self.page.pdf(format="A4", print_background=True, prefer_css_page_size=True))


def lookup(document: Any, key: str) -> Any:
    """The value at the dotted path ``key`` in ``document`` (list items by index); LookupError if none."""
    node = document
    for part in key.split("."):
        if isinstance(node, Mapping):
            if part not in node:
                raise KeyError(part)
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            raise LookupError(f"{part!r} under a {type(node).__name__}")
    return node


class Browser:
    """One Chromium for the session; :meth:`open` gives each page a fresh context with the network blocked."""

    def __init__(self, browser: Any) -> None:
        self.browser = browser

    def new_page(self) -> tuple[OpenedPage, Any]:
        """A blank page in a new context, listening and blocking; (the page, its context, to close)."""
        context = self.browser.new_context(service_workers="block", viewport=VIEWPORT)
        opened = OpenedPage(Path(), None)

        def route(request_route: Any) -> None:  # the report's own file is all it may load
            if request_route.request.url.startswith(("file:", "data:", "blob:")):
                request_route.continue_()
            else:
                opened.blocked.append(request_route.request.url)
                request_route.abort()

        context.route("**/*", route)
        page = context.new_page()
        page.set_default_timeout(TIMEOUT_MS)
        page.on("console", lambda message: message.type == "error" and opened.console_errors.append(message.text))
        page.on("pageerror", lambda error: opened.console_errors.append(f"uncaught: {error}"))
        opened.page = page
        return opened, context

    def open(self, path: Path, *, wait_for_plots: bool = True) -> tuple[OpenedPage, Any]:
        """``path`` opened in a new context; (the page, its context, to close)."""
        opened, context = self.new_page()
        opened.goto(path, wait_for_plots=wait_for_plots)
        return opened, context


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    """Headless Debian Chromium through Playwright, one per test module, closed at its end; skips with the
    reason when unusable. Not one per session: while it runs, Playwright holds the main thread's event loop,
    and later modules run asyncio there (a Dask client in the fleet tests fails with "asyncio.run() cannot
    be called from a running event loop")."""
    with launched() as chromium:
        yield chromium


@contextlib.contextmanager
def launched() -> Iterator[Browser]:
    """Chromium under Playwright until the block ends (skips with the reason when unusable). While it runs,
    Playwright holds the thread's event loop (hence ``browser`` per module)."""
    reason = browser_unavailable()
    if reason:
        pytest.skip(reason)
    from playwright.sync_api import Error, sync_playwright

    with tempfile.TemporaryDirectory(prefix="seated-occupant-chromium-") as home, sync_playwright() as driver:
        # Debian's build writes crash-reporter files under the user's config folder: keep them out of $HOME.
        env = {**os.environ, "XDG_CONFIG_HOME": home, "XDG_CACHE_HOME": home}
        try:
            chromium = driver.chromium.launch(executable_path=str(CHROMIUM), args=list(LAUNCH_FLAGS), headless=True,
                                              timeout=TIMEOUT_MS, env=env)
        except Error as failed:
            pytest.skip(f"{CHROMIUM} did not start under Playwright: {str(failed).splitlines()[0]}")
        try:
            yield Browser(chromium)
        finally:
            chromium.close()


@pytest.fixture
def open_page(browser: Browser) -> Iterator[Callable[..., OpenedPage]]:
    """``open_page(path, wait_for_plots=True)``: the page in a fresh context (closed after the test)."""
    contexts: list[Any] = []

    def _open(path: Path, *, wait_for_plots: bool = True) -> OpenedPage:
        opened, context = browser.open(path, wait_for_plots=wait_for_plots)
        contexts.append(context)
        return opened

    yield _open
    for context in contexts:
        context.close()
