"""Sphinx configuration of jamflow's documentation site (``make docs``).

Sphinx, because the docstrings are written in reStructuredText with Sphinx's roles
(``:mod:``, ``:func:``, ``:data:``) and autodoc renders them in place; MyST, because every
narrative page (and the README it came from) is Markdown. The tutorials are MyST notebooks
(``{code-cell}`` blocks): MyST-NB runs them at every build and shows what their code prints
and draws; a cell that fails fails the build.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path

import jamflow

# docs/_ext: this site's Sphinx extension (jamflow_docs) and the tutorials' IPython extension
# (tutorial_cells), which the notebook kernels import, so it goes on their PYTHONPATH too.
# Their shell cells call jamflow, snakemake and lmp: the bin/ of the Python running Sphinx
# (.venv/bin under `make docs`) comes first on the PATH they inherit.
EXT = Path(__file__).resolve().parent / "_ext"
sys.path.insert(0, str(EXT))
os.environ["PYTHONPATH"] = os.pathsep.join(
    p for p in (str(EXT), os.environ.get("PYTHONPATH")) if p)
os.environ["PATH"] = os.pathsep.join((str(Path(sys.executable).parent), os.environ["PATH"]))

project = "jamflow"
author = "the jamflow developers"
release = jamflow.__version__
version = release

extensions = [
    "myst_nb",  # MyST-NB: myst_parser, plus executing the tutorials' code cells
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "jamflow_docs",  # %%bash cells shown as bash; the built pages' links and outputs checked
    "module_summary",  # the summary table of a module page
]
source_suffix = {".rst": "restructuredtext"}  # .md: MyST-NB's parser, notebook or not
exclude_patterns = ["_build"]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# The tutorials run at every build, each in a fresh temporary directory, and any error (a
# failed assert, a command with a non-zero exit status) is an error of the build. A page is a
# notebook only if its front matter names a kernel; every other page stays plain MyST.
nb_execution_mode = "force"
nb_execution_in_temp = True
nb_execution_timeout = 600  # seconds per cell
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
# every tutorial must show what its code printed and at least one figure it drew
jamflow_pages_with_outputs = ["tutorials/*.html", "!tutorials/index.html"]
# nbclient says "Executing notebook with kernel" at INFO, even under -q
logging.getLogger("traitlets").setLevel(logging.WARNING)

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
# "Attributes" sections as :ivar: fields: autodoc documents the attributes themselves once
napoleon_use_ivar = True

# every cross-reference inside jamflow must resolve (a renamed function breaks the build);
# types of other packages (numpy, pandas, pathlib) and the shape words of numpydoc type
# lines ("(N, 2) float") are not looked up
nitpicky = True
nitpick_ignore_regex = [("py:class", r"(?!jamflow\.).*")]

html_theme = "furo"
html_title = f"jamflow {release}"
html_static_path = ["_static"]
html_css_files = ["jamflow.css"]


def _documented_class():
    """The class whose members autodoc is filtering: the ``autodoc-skip-member`` event does
    not pass it, so it is read from the caller's frame (Sphinx 9's member finder holds it as
    ``props``); None if not found, and then nothing is skipped."""
    import inspect

    frame = inspect.currentframe()
    for _ in range(12):
        frame = frame.f_back if frame is not None else None
        if frame is None:
            return None
        props = frame.f_locals.get("props")
        obj = getattr(props, "_obj", None)
        if inspect.isclass(obj):
            return obj
    return None


def _public_signature(app, what, name, obj, options, signature, return_annotation):
    """Leave a class's private fields (``PebbleGameResult._region``) out of its signature and
    out of the types autodoc adds to its description; a dataclass whose docstring has an
    ``Attributes`` section gets no extra "Parameters" list of its fields' types (the
    attributes are described, with their types, once)."""
    import dataclasses
    import inspect

    if what != "class":
        return None
    if signature is None:
        return None
    annotations = app.env.temp_data.get("annotations", {}).get(name, {})
    if dataclasses.is_dataclass(obj) and "\nAttributes\n---" in (inspect.getdoc(obj) or ""):
        annotations.clear()
    for key in [k for k in annotations if k.startswith("_")]:
        del annotations[key]
    if "_" not in signature:
        return None
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    params = [p.replace(annotation=inspect.Parameter.empty)
              for p in sig.parameters.values() if not p.name.startswith("_")]
    return str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty)), \
        return_annotation


def _skip_field_stub(app, what, name, obj, skip, options):
    """No empty entry per dataclass field: the class's ``Attributes`` section describes them
    (as ``:ivar:``); a field with a ``#:`` comment of its own is still documented. Nor for a
    property without a docstring that the class's ``Attributes`` section describes
    (``PebbleGameResult.n_redundant``)."""
    import dataclasses
    import inspect
    import re

    if skip or what != "class":
        return None
    cls = _documented_class()
    if cls is None or inspect.isfunction(obj) or isinstance(obj, staticmethod | classmethod):
        return None
    described = re.search(rf"^\s*{re.escape(name)} :", inspect.getdoc(cls) or "", re.M)
    if isinstance(obj, property):
        return True if described and not inspect.getdoc(obj) else None
    if described and not dataclasses.is_dataclass(cls) and not _attr_doc(cls, name):
        return True  # an instance attribute (``RunReader.attrs``) the class describes
    if not dataclasses.is_dataclass(cls):
        return None
    if name not in {f.name for f in dataclasses.fields(cls)} or _attr_doc(cls, name):
        return None
    return True


def _attr_doc(cls, name: str) -> bool:
    """The attribute ``name`` of ``cls`` has a ``#:`` comment of its own."""
    from sphinx.pycode import ModuleAnalyzer

    try:
        attr_docs = ModuleAnalyzer.for_module(cls.__module__).find_attr_docs()
    except Exception:  # noqa: BLE001 - no source: nothing documented by comments
        return False
    return (cls.__qualname__, name) in attr_docs


# ``{jamflow-help} simulate`` renders ``jamflow simulate --help`` as it is today, so the
# command reference cannot drift from the parser.
def setup(app):
    import argparse
    import os

    from docutils import nodes
    from sphinx.util.docutils import SphinxDirective

    from jamflow.cli import build_parser

    class JamflowHelp(SphinxDirective):
        required_arguments = 0
        optional_arguments = 1

        def run(self):
            os.environ["COLUMNS"] = "92"  # the width argparse wraps to
            parser = build_parser()
            if self.arguments:
                sub = next(a for a in parser._actions
                           if isinstance(a, argparse._SubParsersAction))
                parser = sub.choices[self.arguments[0]]
            text = parser.format_help()
            return [nodes.literal_block(text, text)]

    app.add_directive("jamflow-help", JamflowHelp)
    app.connect("autodoc-process-signature", _public_signature, priority=600)
    app.connect("autodoc-skip-member", _skip_field_stub)
    return {"parallel_read_safe": True}
