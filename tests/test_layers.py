"""jamflow's imports point one way: no circle between modules, and no package imports upward.

Every ``import`` of a jamflow module is read from the source with :mod:`ast` — at module level
and inside functions alike, so an import moved into a function to dodge a circle still counts.
The packages follow the pipeline (:data:`PACKAGES`, lowest first), and :data:`ALLOWED` says,
for each, the packages it may import besides its own: the table is the rule. Inside
:mod:`jamflow.simulate` a run's life reads in one direction (:data:`SIMULATE_ORDER`). A new
module must belong to a package here, which is the point: where it sits is a decision, not an
accident.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: jamflow's packages, lowest first, and the modules each holds (a module, or a package with
#: everything under it)
PACKAGES: dict[str, tuple[str, ...]] = {
    "foundation": ("jamflow", "jamflow._arrays", "jamflow.params", "jamflow.relaxers"),
    "io": ("jamflow.io",),
    "analysis": ("jamflow.analysis",),
    "simulate": ("jamflow.simulate",),
    "campaign": ("jamflow.campaign",),
    "figures": ("jamflow.figures",),
    "interface": ("jamflow.commands", "jamflow.cli"),
}

#: the packages each package may import besides its own. The simulation imports the analysis
#: for the rows of thinned frames; the figures draw campaign tables and frames but never run
#: anything; only the interface sees every package.
ALLOWED: dict[str, set[str]] = {
    "foundation": set(),
    "io": {"foundation"},
    "analysis": {"foundation", "io"},
    "simulate": {"foundation", "io", "analysis"},
    "campaign": {"foundation", "io", "analysis", "simulate"},
    "figures": {"foundation", "io", "analysis", "campaign"},
    "interface": {"foundation", "io", "analysis", "simulate", "campaign", "figures"},
}

#: a run's life in :mod:`jamflow.simulate`, the tools first, then plan -> start -> frames ->
#: finish, the orchestrator and the packing (a run of its own): a module imports only those
#: before it (the package's ``__init__``, which gathers the public names, is not in the order)
SIMULATE_ORDER = ("process", "plugin", "plan", "inputs", "start", "frames", "finish", "run",
                  "prepare")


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


def package_of(module: str) -> str:
    """The package of :data:`PACKAGES` that holds ``module`` (the longest name that matches)."""
    best, length = None, -1
    for package, names in PACKAGES.items():
        for name in names:
            matches = module == name or (name != "jamflow" and module.startswith(name + "."))
            if matches and len(name) > length:
                best, length = package, len(name)
    if best is None:
        raise KeyError(module)
    return best


def forbidden_imports(graph: dict[str, set[str]]) -> list[str]:
    """'a (package) imports b (package)' for every import that :data:`ALLOWED` does not allow."""
    bad = []
    for module, targets in sorted(graph.items()):
        mine = package_of(module)
        for target in sorted(targets):
            theirs = package_of(target)
            if theirs != mine and theirs not in ALLOWED[mine]:
                bad.append(f"{module} ({mine}) imports {target} ({theirs})")
    return bad


def backward_in_simulate(graph: dict[str, set[str]]) -> list[str]:
    """'a imports b' for every import inside :mod:`jamflow.simulate` of a module that comes
    later in :data:`SIMULATE_ORDER` (or of the package itself)."""
    bad = []
    for module, targets in sorted(graph.items()):
        if not module.startswith("jamflow.simulate."):
            continue
        rank = SIMULATE_ORDER.index(module.split(".")[2])
        for target in sorted(targets):
            if target == "jamflow.simulate" or (
                    target.startswith("jamflow.simulate.")
                    and SIMULATE_ORDER.index(target.split(".")[2]) > rank):
                bad.append(f"{module} imports {target}")
    return bad


# ---------------------------------------------------------------- the rules, on jamflow itself
GRAPH = import_graph(SRC, "jamflow")


def test_every_module_has_a_package():
    unplaced = []
    for module in GRAPH:
        try:
            package_of(module)
        except KeyError:
            unplaced.append(module)
    assert not unplaced, f"give these modules a package in PACKAGES: {unplaced}"


def test_the_table_points_one_way():
    order = list(PACKAGES)
    assert set(ALLOWED) == set(order)
    for package, allowed in ALLOWED.items():
        assert all(order.index(other) < order.index(package) for other in allowed), package


def test_no_import_circle():
    assert import_cycles(GRAPH) == []


def test_every_import_is_allowed():
    assert forbidden_imports(GRAPH) == []


def test_a_run_reads_in_one_direction():
    modules = {m.split(".")[2] for m in GRAPH if m.startswith("jamflow.simulate.")}
    assert modules == set(SIMULATE_ORDER), "give new modules of jamflow.simulate a place"
    assert backward_in_simulate(GRAPH) == []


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


def test_checker_finds_an_import_against_the_table():
    graph = {m: set(t) for m, t in GRAPH.items()}
    graph["jamflow.io.runfile"].add("jamflow.analysis.run")
    graph["jamflow.figures.frame"].add("jamflow.simulate.run")
    assert forbidden_imports(graph) == [
        "jamflow.figures.frame (figures) imports jamflow.simulate.run (simulate)",
        "jamflow.io.runfile (io) imports jamflow.analysis.run (analysis)"]


def test_checker_finds_a_run_read_backwards():
    graph = {m: set(t) for m, t in GRAPH.items()}
    graph["jamflow.simulate.plan"].add("jamflow.simulate.start")
    graph["jamflow.simulate.frames"].add("jamflow.simulate")
    assert backward_in_simulate(graph) == [
        "jamflow.simulate.frames imports jamflow.simulate",
        "jamflow.simulate.plan imports jamflow.simulate.start"]


def test_a_package_is_told_from_its_modules():
    assert package_of("jamflow") == "foundation"
    assert package_of("jamflow.relaxers.quench") == "foundation"
    assert package_of("jamflow.analysis.rigidity._locality") == "analysis"
    assert package_of("jamflow.cli") == "interface"
    with pytest.raises(KeyError):
        package_of("jamflow.elsewhere")
