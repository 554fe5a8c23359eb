"""The README stays the front door (at most 200 lines; the reference lives in docs/), and every relative link
in README.md and docs/*.md leads somewhere: the file exists and, where the link names an anchor, a heading
of that file makes it (GitHub's rule: lower case, punctuation dropped, spaces to hyphens)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README_MAX_LINES = 200
DOCUMENTS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
_FENCE = re.compile(r"^\s*(```|~~~)")


def _prose(path: Path) -> list[str]:
    """The lines of ``path`` outside code (fenced blocks and lines indented as code)."""
    lines, fenced = [], False
    for line in path.read_text(encoding="utf-8").splitlines():
        if _FENCE.match(line):
            fenced = not fenced
        elif not fenced and not line.startswith("    "):
            lines.append(line)
    return lines


def _slug(heading: str) -> str:
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """The anchors GitHub makes for the headings of ``path`` (a repeated heading gets -1, -2, ...)."""
    seen: dict[str, int] = {}
    for line in _prose(path):
        match = re.match(r"#{1,6} (.+)", line)
        if match:
            slug = _slug(match.group(1))
            count = seen.get(slug, 0)
            seen[slug] = count + 1
            if count:
                seen[f"{slug}-{count}"] = 1
    return set(seen)


def test_anchor_rule() -> None:
    assert _slug("Writing a bag: what `--force` may replace") == "writing-a-bag-what---force-may-replace"
    assert _slug("1. Points and axes (ISO 2631-1:1997 clause 8)") == "1-points-and-axes-iso-2631-11997-clause-8"
    assert _slug("`make_bag`: synthetic test bags") == "make_bag-synthetic-test-bags"


def test_readme_is_at_most_200_lines() -> None:
    lines = (REPO / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines; reference belongs in docs/"


def test_the_docs_named_by_the_issue_exist() -> None:
    for name in ("ros_interface.md", "architecture.md", "bags.md", "comfort.md", "analyses.md", "fleet.md",
                 "model.md", "processing.md"):
        assert (REPO / "docs" / name).is_file(), name


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_resolves(document: Path) -> None:
    broken = []
    for line in _prose(document):
        for target in _LINK.findall(line):
            if re.match(r"[a-z]+:", target):  # https:, mailto: ...
                continue
            name, _, anchor = target.partition("#")
            path = (document.parent / name).resolve() if name else document
            if not path.exists():
                broken.append(f"{target}: no file {path.relative_to(REPO) if path.is_relative_to(REPO) else path}")
            elif anchor and path.suffix == ".md" and anchor not in anchors(path):
                broken.append(f"{target}: no heading makes #{anchor} in {path.relative_to(REPO)}")
    assert not broken, f"{document.relative_to(REPO)}: " + "; ".join(broken)
