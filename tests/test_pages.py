"""The documentation pages say each thing once: no page repeats a paragraph or a bullet heading.

A repeated block is how a page goes stale: one copy gets the new number, the other keeps the
old one (issue 28 found physics.md's "Δγ" and "Quasi-static step" bullets twice, the first
copy contradicting the second).
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
PAGES = [p for p in PAGES if "_build" not in p.parts]

#: A block shorter than this (after folding white space) is a label, not a paragraph.
MIN_PARAGRAPH = 80
BULLET_HEADING = re.compile(r"^\s*[-*] \*\*(.+?)\*\*")


def blocks(text: str) -> list[str]:
    """The page's prose blocks (blank-line separated), code fences left out, white space folded."""
    out, current, fenced = [], [], False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            current = []
            continue
        if fenced:
            continue
        if not line.strip():
            if current:
                out.append(" ".join(" ".join(current).split()))
            current = []
        else:
            current.append(line)
    if current and not fenced:
        out.append(" ".join(" ".join(current).split()))
    return out


def repeated_paragraphs(text: str) -> list[str]:
    counts = Counter(b for b in blocks(text) if len(b) >= MIN_PARAGRAPH
                     and not b.startswith(("#", "|", "![")))
    return [b for b, n in counts.items() if n > 1]


def repeated_bullet_headings(text: str) -> list[str]:
    """Bold leads of bullets (``- **Δγ** ...``) that stand twice in one list level of a page."""
    heads = Counter()
    fenced = False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
        m = None if fenced else BULLET_HEADING.match(line)
        if m:
            indent = len(line) - len(line.lstrip())
            heads[(indent, m.group(1).strip().rstrip(".:"))] += 1
    return [h for (_, h), n in heads.items() if n > 1]


def test_the_checks_find_repetition():
    para = "A paragraph long enough to count as prose, " * 3
    page = f"# T\n\n{para}\n\nother\n\n{para}\n"
    assert repeated_paragraphs(page) == [" ".join(para.split())]
    assert repeated_paragraphs(f"# T\n\n{para}\n\n```\n{para}\n```\n") == []
    bullets = "- **Δγ** is the step.\n- **Other**: x\n- **Δγ**: again\n  - **Other** nested\n"
    assert repeated_bullet_headings(bullets) == ["Δγ"]


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_page_says_each_thing_once(page):
    text = page.read_text()
    assert repeated_paragraphs(text) == [], f"{page.name} repeats a paragraph"
    assert repeated_bullet_headings(text) == [], f"{page.name} repeats a bullet heading"
