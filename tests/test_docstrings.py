"""The API reference describes the parameters of jamflow's public callables (issue 29).

``benchmarks/docstring_coverage.py`` counts the public callables whose every parameter has a
numpydoc entry of its own with a description; the share must not fall below ``FLOOR``. The
counter imports every public module once (about a second). Issue 29 asks for 90 %.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the share (%) of public callables taking parameters that describe every one of them
FLOOR = 90.0


@pytest.fixture(scope="module")
def coverage():
    spec = importlib.util.spec_from_file_location(
        "docstring_coverage", ROOT / "benchmarks" / "docstring_coverage.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_the_parser_counts_one_name_per_entry(coverage):
    doc = '''Summary.

    Parameters
    ----------
    a : int
        Described.
    b, c : float
        Two names on one line: napoleon renders this as "c (b,)".
    d : str
    *args
        Any more.

    Returns
    -------
    int
        Something.
    '''
    secs = coverage.sections(doc)
    assert set(secs) == {"Parameters", "Returns"}
    assert coverage.described_names(secs["Parameters"]) == {"a", "args"}


def test_no_entry_names_several_parameters(coverage):
    entries, _ = coverage.all_entries()
    assert [(e.name, names) for e in entries for names in e.combined] == []


def test_every_public_module_imports(coverage):
    _, failed = coverage.all_entries()
    assert not failed


def test_enough_callables_describe_every_parameter(coverage):
    entries, _ = coverage.all_entries()
    s = coverage.summary(entries)
    assert s["percent"] >= FLOOR, (
        f"{s['complete']} of {s['with_params']} public callables ({s['percent']:.1f} %) "
        f"describe every parameter, below {FLOOR} %: "
        "python benchmarks/docstring_coverage.py --missing")
