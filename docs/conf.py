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
    return {"parallel_read_safe": True}
