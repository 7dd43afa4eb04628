"""The documentation pages say each thing once: no page repeats a paragraph or a bullet heading.

A repeated block is how a page goes stale: one copy gets the new number, the other keeps the
old one (issue 28 found physics.md's "Δγ" and "Quasi-static step" bullets twice, the first
copy contradicting the second).
"""

from __future__ import annotations

import re
import sys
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


# -- The built site: links, images and the tutorials' outputs --------------------------------
#
# ``make docs`` reads every page of the build back when it finishes (docs/_ext/jamflow_docs.py)
# and warns, an error under -W, on an internal link or image that does not resolve and on a
# tutorial that shows no output or figure. CI runs ``make docs`` after ``make test``, so the
# check itself is tested here on a made-up site, and a build under docs/_build/html, if there
# is one, is crawled again.

sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import jamflow_docs  # noqa: E402  (docs/_ext is not a package)

BUILT = ROOT / "docs" / "_build" / "html"


def _site(tmp_path: Path, pages: dict[str, str]) -> Path:
    for name, body in pages.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(body if not name.endswith(".html") else f"<html><body>{body}</body></html>")
    return tmp_path


def test_the_crawl_finds_broken_links_anchors_and_images(tmp_path):
    site = _site(tmp_path, {
        "index.html": '<a href="guide/">guide</a> <a href="a.html#here">a</a>'
                      ' <a href="https://example.org/x.html">out</a> <a href="#top">top</a>'
                      ' <a href="mailto:x@example.org">mail</a> <img src="_images/f.png">'
                      ' <h1 id="top">T</h1>',
        "guide/index.html": '<a href="../a.html">a</a> <a href="../index.html#top">top</a>',
        "a.html": '<section id="here"></section><a href="b.html">b</a>'
                  ' <a href="index.html#gone">gone</a> <img src="_images/missing.png">'
                  ' <link rel="stylesheet" href="_static/x.css"> <a href="../../etc/passwd">up</a>',
        "_images/f.png": "png",
    })
    problems = jamflow_docs.broken_links(site)
    assert problems == [
        "a.html: a.href b.html (no such file)",
        "a.html: a.href index.html#gone (no id 'gone')",
        "a.html: img.src _images/missing.png (no such file)",
        "a.html: link.href _static/x.css (no such file)",
        "a.html: a.href ../../etc/passwd (outside the build)",
    ]


def test_the_crawl_finds_tutorials_without_outputs_or_figures(tmp_path):
    out = '<div class="cell_output docutils container"><pre>4 0 1</pre></div>'
    fig = ('<div class="cell_output docutils container"><div><img src="../_images/a.png">'
           '</div></div>')
    site = _site(tmp_path, {
        "tutorials/index.html": "no cells",
        "tutorials/shown.html": out + fig,
        "tutorials/text-only.html": out + '<img src="../_images/a.png">',  # not an output
        "tutorials/none.html": '<div class="cell_input"><pre>x = 1</pre></div>',
        "_images/a.png": "png",
    })
    patterns = ["tutorials/*.html", "!tutorials/index.html", "!nowhere/*.html", "recipes/*.html"]
    assert jamflow_docs.missing_outputs(site, patterns) == [
        "recipes/*.html: no page",
        "tutorials/none.html: shows no output of its code",
        "tutorials/text-only.html: shows no figure drawn by its code",
    ]
    assert jamflow_docs.broken_links(site) == []


@pytest.mark.skipif(not (BUILT / "index.html").is_file(), reason="no docs/_build/html (make docs)")
def test_the_built_site_has_no_broken_link():
    assert jamflow_docs.broken_links(BUILT) == []
    assert jamflow_docs.missing_outputs(
        BUILT, ["tutorials/*.html", "!tutorials/index.html"]) == []


# -- Code that fits the page ------------------------------------------------------------------

#: Pages whose code blocks must fit the page: furo's column holds 88 characters of code at a
#: desktop width (1280 px, measured in Chromium: an 89-character line fits, 91 scroll).
FITTING_PAGES = [ROOT / "docs" / "getting-started.md",
                 *sorted((ROOT / "docs" / "tutorials").glob("*.md"))]
CODE_WIDTH = 88


def long_code_lines(text: str, width: int = CODE_WIDTH) -> list[str]:
    """Lines of the page's fenced blocks longer than ``width`` characters."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
        elif fenced and len(line) > width:
            out.append(line)
    return out


def test_the_width_check_finds_long_lines():
    page = "text " * 40 + "\n```bash\nshort\n" + "x" * 89 + "\n```\n"
    assert long_code_lines(page) == ["x" * 89]


@pytest.mark.parametrize("page", FITTING_PAGES, ids=[p.name for p in FITTING_PAGES])
def test_code_fits_the_page(page):
    assert long_code_lines(page.read_text()) == [], (
        f"{page.name}: code lines over {CODE_WIDTH} characters scroll sideways; wrap them "
        "(a shell command with \\, LAMMPS input with &)")
