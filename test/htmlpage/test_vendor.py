"""The vendored uPlot is the npm release it says it is: the checksums recorded by tools/vendor_uplot.sh are
recomputed, its version is the one the package names, its licence travels with it, and setup.py installs
it as package data (pip and colcon alike)."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

from seated_occupant.htmlpage import assets

VENDOR = Path(assets.__file__).parent / "vendor"
REPO = Path(__file__).resolve().parents[2]


def _sums() -> tuple[str, dict[str, str]]:
    lines = (VENDOR / "uPlot.SHA256SUMS").read_text(encoding="utf-8").splitlines()
    header = lines[0]
    return header, {name: digest for digest, name in (line.split() for line in lines[1:] if line.strip())}


def test_vendored_files_match_their_recorded_checksums() -> None:
    header, sums = _sums()
    assert set(sums) == {"uPlot.iife.min.js", "uPlot.min.css", "uPlot.LICENSE"}
    for name, digest in sums.items():
        assert hashlib.sha256((VENDOR / name).read_bytes()).hexdigest() == digest, f"{name} was changed by hand"
    assert {p.name for p in VENDOR.iterdir()} == {*sums, "uPlot.SHA256SUMS"}


def test_the_version_is_named_the_same_everywhere() -> None:
    header, _ = _sums()
    match = re.match(r"# uplot (\S+), npm tarball sha256 ([0-9a-f]{64})$", header)
    assert match is not None, header
    assert match.group(1) == assets.UPLOT_VERSION
    assert f"(v{assets.UPLOT_VERSION})" in assets.uplot_script()[:100]  # the minified file's own banner
    script = (REPO / "tools" / "vendor_uplot.sh").read_text(encoding="utf-8")
    assert f"version=${{1:-{assets.UPLOT_VERSION}}}" in script and f"want=${{2:-{match.group(2)}}}" in script


def test_the_licence_is_mit_and_the_bundle_inlines_safely() -> None:
    licence = assets.uplot_licence()
    assert licence.startswith("The MIT License") and "Leon Sorokin" in licence
    for text in (assets.uplot_script(), assets.uplot_css(), *(assets.own_asset(n) for n in
                                                              ("plots.js", "table.js", "page.css", "print.css"))):
        assert "</script" not in text.lower() and "<!--" not in text and "</style" not in text.lower()


def test_setup_installs_the_assets_as_package_data() -> None:
    setup = (REPO / "setup.py").read_text(encoding="utf-8")
    assert '"htmlpage/assets/*", "htmlpage/vendor/*"' in setup
