"""How many of jamflow's public callables describe every parameter in a numpydoc section.

Usage::

    python benchmarks/docstring_coverage.py              # the figures
    python benchmarks/docstring_coverage.py --missing    # and the callables that fall short

Every module of ``jamflow`` is imported (``importlib``) and walked (``inspect``). A public
callable is a name not starting with ``_`` defined in that module (not imported into it;
private modules such as ``_arrays`` or ``analysis._graph`` are left out): a function, a class,
or a public method of a public class (``staticmethod`` and ``classmethod`` included;
properties take no parameters). Its parameters come from its signature, ``self``, ``cls`` and
private ones (``_region``) left out; a class's are its ``__init__``'s (a dataclass's are its
init fields). A parameter is *described* when the docstring's ``Parameters`` section (for a
class also its ``Attributes`` section, or ``__init__``'s own docstring) has an entry
``name : type`` for it, on its own line (``k, l : int`` does not count: napoleon renders it
as ``l (k,)``), followed by at least one indented line of description. ``*args`` may be
written ``*args`` or ``args``.

It also counts the callables with a ``Returns`` (or ``Yields``) section among the functions and
methods that return something (annotation other than ``None``), and those with an ``Examples``
section. ``tests/test_docstrings.py`` keeps the share of fully described callables at or above
90 %.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import inspect
import pkgutil
import re
import sys
from dataclasses import dataclass, field

#: a section heading: a title line, then a line of dashes at least as long
_HEADING = re.compile(r"^([A-Z][A-Za-z ]*)\n-{3,}\s*$", re.M)


@dataclass
class Entry:
    """One public callable: where it is, its parameters and what its docstring covers."""

    name: str
    kind: str  # "function", "class" or "method"
    params: list[str]
    described: set[str]
    has_returns: bool
    returns_something: bool
    has_examples: bool
    missing: list[str] = field(default_factory=list)
    #: entries that name several parameters on one line (``k, l : int``)
    combined: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return not self.missing


def sections(doc: str | None) -> dict[str, str]:
    """The numpydoc sections of a docstring, title -> body (dedented)."""
    if not doc:
        return {}
    text = inspect.cleandoc(doc)
    found = list(_HEADING.finditer(text))
    out: dict[str, str] = {}
    for i, m in enumerate(found):
        end = found[i + 1].start() if i + 1 < len(found) else len(text)
        out[m.group(1).strip()] = text[m.end():end].strip("\n")
    return out


def described_names(body: str) -> set[str]:
    """Names with an entry of their own and a description in a Parameters-like section."""
    lines = body.splitlines()
    names = set()
    for i, line in enumerate(lines):
        if not line or line[0].isspace():
            continue
        head = line.split(" : ", 1)[0].strip().rstrip(":")
        if "," in head:  # several names on one line: not counted (the napoleon bug)
            continue
        has_text = i + 1 < len(lines) and lines[i + 1][:1].isspace() and lines[i + 1].strip()
        if has_text:
            names.add(head.lstrip("*"))
    return names


def combined_names(body: str) -> list[str]:
    """Entries of a Parameters-like section that name several parameters on one line."""
    return [line.split(" : ", 1)[0].strip() for line in body.splitlines()
            if line and not line[0].isspace() and "," in line.split(" : ", 1)[0]]


def _params(func) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    return [p.name for p in sig.parameters.values()
            if p.name not in ("self", "cls") and not p.name.startswith("_")]


def _returns_something(func) -> bool:
    try:
        ann = inspect.signature(func).return_annotation
    except (TypeError, ValueError):
        return True
    return ann not in (None, "None", type(None))


def _entry(name: str, kind: str, params: list[str], docs: list[str | None],
           returns_something: bool) -> Entry:
    described: set[str] = set()
    combined: list[str] = []
    has_returns = has_examples = False
    for doc in docs:
        secs = sections(doc)
        for title in ("Parameters", "Other Parameters", "Attributes"):
            if title in secs and (title != "Attributes" or kind == "class"):
                described |= described_names(secs[title])
                combined += combined_names(secs[title])
        has_returns |= "Returns" in secs or "Yields" in secs
        has_examples |= "Examples" in secs or "Example" in secs
    e = Entry(name, kind, params, described, has_returns, returns_something, has_examples)
    e.missing = [p for p in params if p not in described]
    e.combined = combined
    return e


def module_entries(mod) -> list[Entry]:
    """The public callables defined in one module."""
    out = []
    for name, obj in vars(mod).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
            continue
        qual = f"{mod.__name__}.{name}"
        if inspect.isclass(obj):
            if dataclasses.is_dataclass(obj):
                params = [f.name for f in dataclasses.fields(obj)
                          if f.init and not f.name.startswith("_")]
            elif "__init__" in vars(obj) or "__new__" in vars(obj):
                params = _params(obj)
            else:
                params = []
            init_doc = vars(obj)["__init__"].__doc__ if "__init__" in vars(obj) else None
            out.append(_entry(qual, "class", params, [obj.__doc__, init_doc], False))
            for mname, member in vars(obj).items():
                if mname.startswith("_"):
                    continue
                func = member.__func__ if isinstance(member, (staticmethod, classmethod)) \
                    else member
                if not inspect.isfunction(func):
                    continue
                params = _params(func)
                if isinstance(member, staticmethod):
                    pass
                elif not isinstance(member, classmethod) and params[:1] == ["self"]:
                    params = params[1:]
                # a method without a docstring of its own inherits its base's, as autodoc
                # renders it
                doc = inspect.getdoc(getattr(obj, mname)) or func.__doc__
                out.append(_entry(f"{qual}.{mname}", "method", params, [doc],
                                  _returns_something(func)))
        elif inspect.isfunction(obj):
            out.append(_entry(qual, "function", _params(obj), [obj.__doc__],
                              _returns_something(obj)))
    return out


def all_entries(package: str = "jamflow") -> tuple[list[Entry], list[str]]:
    """Entries of every importable module of the package, and the modules that failed."""
    root = importlib.import_module(package)
    names = [package] + [m.name for m in pkgutil.walk_packages(root.__path__, package + ".")
                         if not any(part.startswith("_") for part in m.name.split("."))]
    entries, failed = [], []
    for modname in names:
        try:
            mod = importlib.import_module(modname)
        except Exception as exc:  # noqa: BLE001 - reported, not hidden
            failed.append(f"{modname}: {type(exc).__name__}: {exc}")
            continue
        entries.extend(module_entries(mod))
    return entries, failed


def summary(entries: list[Entry]) -> dict[str, float]:
    """The figures: callables with parameters, fully described, share, Returns, Examples."""
    with_params = [e for e in entries if e.params]
    complete = [e for e in with_params if e.complete]
    returning = [e for e in entries if e.kind != "class" and e.returns_something]
    return {
        "callables": len(entries),
        "with_params": len(with_params),
        "complete": len(complete),
        "percent": 100.0 * len(complete) / max(len(with_params), 1),
        "returning": len(returning),
        "with_returns": sum(e.has_returns for e in returning),
        "with_examples": sum(e.has_examples for e in entries),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--missing", action="store_true",
                    help="list the callables that leave a parameter undescribed")
    args = ap.parse_args(argv)
    entries, failed = all_entries()
    s = summary(entries)
    print(f"public callables:                   {s['callables']}")
    print(f"  taking parameters:                {s['with_params']}")
    print(f"  describing every parameter:       {s['complete']} ({s['percent']:.1f} %)")
    print(f"  returning a value:                {s['returning']}")
    print(f"    with a Returns section:         {s['with_returns']}")
    print(f"  with an Examples section:         {s['with_examples']}")
    for e in entries:
        for names in e.combined:
            print(f"several names on one line: {e.name}: {names}")
    for f in failed:
        print(f"not imported: {f}")
    if args.missing:
        print("\nundescribed parameters:")
        for e in entries:
            if e.params and not e.complete:
                print(f"  {e.name}: {', '.join(e.missing)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
