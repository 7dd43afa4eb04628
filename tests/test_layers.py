"""jamflow's imports point one way: no circle between modules, and no layer imports upward.

Every ``import`` of a jamflow module is read from the source with :mod:`ast` — at module level
and inside functions alike, so an import moved into a function to dodge a circle still counts.
The layers, lowest first, are :data:`LAYERS`; a module may import its own layer and the ones
below. A new module must be given a layer here, which is the point: where it sits is a
decision, not an accident.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: lowest first; a module belongs to the first layer naming it or one of its parent packages
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("foundation", ("jamflow", "jamflow._arrays", "jamflow.analysis._graph", "jamflow.params",
                    "jamflow.relaxers")),
    ("data", ("jamflow.io", "jamflow.analysis.stress", "jamflow.analysis.synthetic")),
    ("analysis", ("jamflow.analysis", "jamflow.thinning", "jamflow.campaign.aggregate",
                  "jamflow.campaign.transition")),
    ("simulation", ("jamflow.simulate",)),
    ("planning", ("jamflow.campaign", "jamflow.campaign.schema", "jamflow.campaign.costs",
                  "jamflow.campaign.resources")),
    ("presentation", ("jamflow.figures",)),
    ("interface", ("jamflow.commands", "jamflow.cli")),
]


def module_files(src: Path, package: str) -> dict[str, Path]:
    """Dotted module name -> source file, for every module of ``package`` under ``src``."""
    mods = {}
    for path in (src / package).rglob("*.py"):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        mods[".".join(parts)] = path
    return mods


def import_graph(src: Path, package: str) -> dict[str, set[str]]:
    """Module -> the modules of ``package`` it imports anywhere in its source.

    ``from a.b import c`` is an edge to ``a.b.c`` when that is a module, else to ``a.b`` (the
    package or module that defines ``c``); relative imports are resolved against the module's
    package.
    """
    mods = module_files(src, package)

    def owner(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        here = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets.update(filter(None, (owner(a.name) for a in node.names)))
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = here.split(".")[: len(here.split(".")) - node.level + 1]
                    base = ".".join(parts + ([base] if base else []))
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    target = full if full in mods else owner(base)
                    if target:
                        targets.add(target)
        targets.discard(name)
        graph[name] = targets
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def layer_of(module: str) -> int:
    for rank, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes if p != "jamflow"):
            return rank
    if module == "jamflow":
        return 0
    raise KeyError(module)


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """'a (layer) -> b (layer)' for every import of a higher layer."""
    bad = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            if layer_of(target) > layer_of(module):
                bad.append(f"{module} ({LAYERS[layer_of(module)][0]}) imports {target} "
                           f"({LAYERS[layer_of(target)][0]})")
    return bad


# ---------------------------------------------------------------- the rules, on jamflow itself
GRAPH = import_graph(SRC, "jamflow")


def test_every_module_has_a_layer():
    unplaced = []
    for module in GRAPH:
        try:
            layer_of(module)
        except KeyError:
            unplaced.append(module)
    assert not unplaced, f"give these modules a layer in LAYERS: {unplaced}"


def test_no_import_circle():
    assert import_cycles(GRAPH) == []


def test_no_import_points_upward():
    assert upward_imports(GRAPH) == []


def test_only_the_interface_imports_commands():
    users = sorted(m for m, targets in GRAPH.items()
                   if any(t.startswith("jamflow.commands") for t in targets)
                   and not (m.startswith("jamflow.commands") or m == "jamflow.cli"))
    assert users == []


# ------------------------------------------------------ the checker finds what it should find
@pytest.fixture
def toy(tmp_path):
    """A package whose modules a and b import each other (b only inside a function), and whose
    low module imports the top one."""
    pkg = tmp_path / "toy"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from toy.b import thing\n")
    (pkg / "b.py").write_text("def thing():\n    from toy import a\n    return a\n")
    (pkg / "sub" / "__init__.py").write_text("from . import leaf\n")
    (pkg / "sub" / "leaf.py").write_text("from ..a import thing\nimport numpy\n")
    (pkg / "c.py").write_text("import toy.sub.leaf\n")
    return tmp_path


def test_checker_reads_every_kind_of_import(toy):
    graph = import_graph(toy, "toy")
    assert graph["toy.a"] == {"toy.b"}
    assert graph["toy.b"] == {"toy.a"}  # the function-level import counts
    assert graph["toy.sub"] == {"toy.sub.leaf"}
    assert graph["toy.sub.leaf"] == {"toy.a"}  # relative, two levels up; numpy is not ours
    assert graph["toy.c"] == {"toy.sub.leaf"}


def test_checker_finds_a_circle_hidden_in_a_function(toy):
    assert import_cycles(import_graph(toy, "toy")) == [["toy.a", "toy.b"]]


def test_checker_finds_a_circle_in_jamflow_when_one_is_added():
    # the circle that issue 20 removed: the campaign asking the cost model for its run times
    graph = {m: set(t) for m, t in GRAPH.items()}
    graph["jamflow.campaign.config"].add("jamflow.campaign.costs")
    assert ["jamflow.campaign.config", "jamflow.campaign.costs"] in [
        c for c in import_cycles(graph) if "jamflow.campaign.costs" in c and len(c) == 2]


def test_checker_finds_an_upward_import():
    graph = {m: set(t) for m, t in GRAPH.items()}
    graph["jamflow.thinning"].add("jamflow.commands.analyze")
    assert upward_imports(graph) == [
        "jamflow.thinning (analysis) imports jamflow.commands.analyze (interface)"]
