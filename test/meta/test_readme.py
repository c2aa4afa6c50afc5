"""The documentation's generated tables are the code's, and its relative links resolve."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from wolfhunt_ros.tools.doc_tables import node_table, scenario_table, topic_table

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


@pytest.mark.parametrize(("table", "page"), [
    (scenario_table, "docs/parameters.md"),
    (node_table, "docs/parameters.md"),
    (topic_table, "README.md"),
])
def test_the_generated_tables_are_where_they_live(table, page):
    assert table() in text(ROOT / page), f"run python -m wolfhunt_ros.tools.doc_tables into {page}"


def prose(path: Path) -> str:
    """The page without its fenced code blocks (a usage line is no link)."""
    return re.sub(r"^```.*?^```", "", text(path), flags=re.M | re.S)


def anchors(path: Path) -> set[str]:
    """GitHub's anchors of a page's headings: lower case, punctuation dropped, - for space."""
    seen: dict[str, int] = {}
    for heading in re.findall(r"^#+ (.+)$", prose(path), flags=re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        seen[slug] = seen.get(slug, -1) + 1
        if seen[slug]:
            seen[f"{slug}-{seen[slug]}"] = 0
    return set(seen)


def relative_links(path: Path) -> list[str]:
    return [t for t in LINK.findall(prose(path)) if not re.match(r"[a-z]+:", t)]


def test_the_link_pattern_finds_links():
    assert "docs/method.md" in relative_links(README)
    assert "the-node-graph" in anchors(README)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    broken = []
    for target in relative_links(page):
        file, _, anchor = target.partition("#")
        resolved = (page.parent / file).resolve() if file else page
        if not resolved.exists():
            broken.append(f"{target}: no such file")
        elif anchor and resolved.suffix == ".md" and anchor not in anchors(resolved):
            broken.append(f"{target}: no such heading")
    assert not broken, f"{page.relative_to(ROOT)}: {broken}"
