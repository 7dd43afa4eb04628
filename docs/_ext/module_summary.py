"""Sphinx directive ``module-summary``: the summary table of one module's public members.

``.. module-summary:: jamflow.analysis.frame`` renders a table of the module's public classes
and functions (names not starting with ``_``, defined in that module), each linked to its
entry below and described by the first line of its docstring, the way freud's API pages open.
Made at build time from the module itself, so it never goes stale.
"""

from __future__ import annotations

import importlib
import inspect
import re

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList


def plain(line: str) -> str:
    """A docstring's first line as plain text: cross-reference roles and references become
    literals (their targets are relative to the module, not to the table) and a footnote or
    citation mark is dropped."""
    line = re.sub(r":[a-z]+(?::[a-z]+)?:`~?\.?([^`<]+?)(?:\s*<[^>]*>)?`", r"``\1``", line)
    line = re.sub(r"\s*\[[^\]]*\]_", "", line)
    line = re.sub(r"::$", ":", line)  # "::" would announce a literal block the table lacks
    if line.count("``") % 2:  # an unbalanced literal would break the table's markup
        line = line.replace("``", "")
    return line


def public_members(module) -> list[tuple[str, str, str]]:
    """(name, role, first docstring line) of the module's own public classes and functions."""
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isclass(obj):
            role = "class"
        elif inspect.isfunction(obj):
            role = "func"
        else:
            continue
        doc = inspect.getdoc(obj) or ""
        # the first paragraph, not the first line: a line may end inside a literal
        first = " ".join(doc.strip().split("\n\n")[0].split()) if doc.strip() else ""
        out.append((name, role, plain(first)))
    return out


class ModuleSummary(Directive):
    required_arguments = 1

    def run(self):
        modname = self.arguments[0]
        module = importlib.import_module(modname)
        members = public_members(module)
        if not members:
            return []
        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", "",
                 "   * - Name", "     - What it is"]
        for name, role, first in members:
            lines += [f"   * - :py:{role}:`~{modname}.{name}`", f"     - {first or '—'}"]
        node = nodes.container()
        self.state.nested_parse(StringList(lines, source=f"module-summary {modname}"),
                                self.content_offset, node)
        return node.children


def setup(app):
    app.add_directive("module-summary", ModuleSummary)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
