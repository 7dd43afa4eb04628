"""Sphinx extension of jamflow's site: shell cells shown as shell, and a check of the built pages.

* A tutorial's ``%%bash`` code cell (run by ``tutorial_cells.py``) is shown as the plain
  ``bash`` block it is, without the ``%%bash`` line, so that it can be pasted into a shell.
* When the HTML build finishes, every page is read back and each problem is a Sphinx warning
  (an error under ``make docs``'s ``-W``):

  - an internal link (``href``) or image (``src``) that names no file of the build, or a
    ``#fragment`` that names no ``id`` in its target page (:func:`broken_links`);
  - a page matched by ``jamflow_pages_with_outputs`` (the tutorials) that shows no output
    of its code or no figure drawn by it (:func:`missing_outputs`).
"""

from __future__ import annotations

import fnmatch
import os
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

from docutils import nodes
from sphinx.transforms import SphinxTransform
from sphinx.util import logging

logger = logging.getLogger(__name__)

SHELL_MAGIC = "%%bash\n"
#: link targets outside the build: other sites, mail, inline data
EXTERNAL_SCHEMES = ("http", "https", "mailto", "ftp", "data", "javascript", "tel")


class ShellCells(SphinxTransform):
    """Show a notebook's ``%%bash`` code cells as ``bash`` blocks without the magic line."""

    default_priority = 500

    def apply(self, **kwargs) -> None:
        for box in self.document.findall(nodes.container):
            if box.get("nb_element") != "cell_code_source":
                continue
            for block in box.findall(nodes.literal_block):
                text = block.astext()
                if not text.startswith(SHELL_MAGIC):
                    continue
                code = text[len(SHELL_MAGIC):]
                shown = nodes.literal_block(code, code, language="bash")
                shown.source, shown.line = block.source, block.line
                block.replace_self(shown)


class _Page(HTMLParser):
    """The ids, links and images of one HTML page, and its notebook cells' outputs."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[tuple[str, str]] = []  # (tag.attribute, url)
        self.outputs = 0  # cell output blocks
        self.output_images = 0  # images inside cell outputs
        self._stack: list[bool] = []  # per open <div>: inside a cell output?

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        for attr in ("href", "src"):
            if a.get(attr) is not None and tag in ("a", "img", "link", "script", "source"):
                self.links.append((f"{tag}.{attr}", a[attr]))
        inside = bool(self._stack and self._stack[-1])
        if tag == "div":
            starts = "cell_output" in (a.get("class") or "").split()
            self.outputs += starts
            self._stack.append(inside or starts)
        elif tag == "img" and inside:
            self.output_images += 1

    def handle_endtag(self, tag):
        if tag == "div" and self._stack:
            self._stack.pop()


def _read(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    page.close()
    return page


def _pages(html_dir: Path) -> dict[Path, _Page]:
    return {p: _read(p) for p in sorted(html_dir.rglob("*.html"))}


def broken_links(html_dir: str | Path, pages: dict[Path, _Page] | None = None) -> list[str]:
    """Every internal link or image of the HTML under ``html_dir`` that does not resolve.

    A link resolves if its path names a file of the build (a directory: its ``index.html``)
    and its ``#fragment``, if any, is an ``id`` of that page. Links with a scheme
    (``https:``, ``mailto:``, ...) or a host are external and not followed. Returns one
    ``"page: tag.attribute url (why)"`` line per broken link.
    """
    html_dir = Path(html_dir).resolve()
    pages = _pages(html_dir) if pages is None else pages
    problems = []
    for path, page in pages.items():
        for where, url in page.links:
            parts = urlsplit(url)
            if parts.scheme in EXTERNAL_SCHEMES or parts.netloc:
                continue
            if parts.path:
                target = (path.parent / unquote(parts.path)).resolve()
                if target.is_dir():
                    target = target / "index.html"
            else:
                target = path
            rel = os.path.relpath(path, html_dir)
            if target != html_dir and html_dir not in target.parents:
                problems.append(f"{rel}: {where} {url} (outside the build)")
            elif not target.is_file():
                problems.append(f"{rel}: {where} {url} (no such file)")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _read(target).ids
                if unquote(parts.fragment) not in ids:
                    problems.append(f"{rel}: {where} {url} (no id {parts.fragment!r})")
    return problems


def missing_outputs(html_dir: str | Path, patterns, pages: dict[Path, _Page] | None = None
                    ) -> list[str]:
    """Pages that show no output of their code cells, or no image among those outputs.

    ``patterns`` are paths relative to ``html_dir`` with ``fnmatch`` wildcards
    (``tutorials/*.html``); one starting with ``!`` takes pages out again
    (``!tutorials/index.html``). A pattern that matches no page is a problem too (one that
    takes pages out need not match).
    """
    html_dir = Path(html_dir).resolve()
    pages = _pages(html_dir) if pages is None else pages
    by_name = {p.relative_to(html_dir).as_posix(): page for p, page in pages.items()}
    problems, chosen = [], {}
    for pattern in patterns:
        drop = pattern.startswith("!")
        matched = fnmatch.filter(by_name, pattern.lstrip("!"))
        if not matched and not drop:
            problems.append(f"{pattern}: no page")
        for rel in matched:
            if drop:
                chosen.pop(rel, None)
            else:
                chosen[rel] = by_name[rel]
    for rel, page in sorted(chosen.items()):
            if page.outputs == 0:
                problems.append(f"{rel}: shows no output of its code")
            elif page.output_images == 0:
                problems.append(f"{rel}: shows no figure drawn by its code")
    return problems


def _check_build(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    html_dir = Path(app.outdir)
    pages = _pages(html_dir)
    for problem in broken_links(html_dir, pages):
        logger.warning(f"broken link: {problem}", type="jamflow", subtype="links")
    for problem in missing_outputs(html_dir, app.config.jamflow_pages_with_outputs, pages):
        logger.warning(f"tutorial output: {problem}", type="jamflow", subtype="outputs")


def setup(app):
    app.add_config_value("jamflow_pages_with_outputs", [], "html")
    app.add_transform(ShellCells)
    app.connect("build-finished", _check_build)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
