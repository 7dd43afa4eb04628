"""Where a parameter set goes after ``run_simulation``: the files it passes through, in order.

    python benchmarks/parameter_set_walk.py [--src SRC] [--steps]

Issue 29 counted the walk of a parameter set from :func:`jamflow.simulate.run.run_simulation`
(30 stays in 13 files, 17 returns to a file it had left, 5 climbs back up). This script makes
that walk reproducible, on any source tree (``--src``: the ``src`` directory holding
``jamflow/``, default this repository's), by reading the source with :mod:`ast`; nothing is
imported or run.

The walk
--------
It starts in ``run_simulation`` with its ``param_set`` and reads every function in source
order, depth first. A call is *followed* when it hands on the parameter set: an argument, or
the object a method is called on, is a :class:`~jamflow.params.ParameterSet` or an object
that holds one (a class with an attribute of such a type, e.g. ``RunPlan.params``, a frame
collector's ``run``), or a method bound to such an object (a callback: ``on_poll=
frames.collect`` is followed where the callee calls ``on_poll``). Types come from annotations,
dataclass fields, ``self.x = ...`` assignments and return annotations; a call whose target or
types cannot be read statically is not followed. Each function is read once, at its first
call; building a class without an ``__init__`` is a step into the class's file. Attribute reads
(properties included) are not steps.

Each followed call is a step into the callee's file; once the callee is read, the reader is
back in the caller's file when the caller makes its next followed call (a return that is not
followed by another call is not a step). Counted:

- **stays**: maximal runs of consecutive steps in one file;
- **files**: distinct files;
- **returns**: stays in a file the walk had already left (and **files returned to**: how many
  distinct files those are);
- **climbs back up**: returns that are the caller's file again after a callee in another file
  (the reader going back up the call stack to read on), as opposed to a call down into a file
  seen before.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

ROOT = "jamflow"
START = ("jamflow.simulate.run", "run_simulation", "param_set")
CARRIER_ROOT = "jamflow.params.ParameterSet"


@dataclass
class Func:
    qual: str
    module: str
    node: ast.FunctionDef
    cls: str | None = None  # qualified class name of a method


@dataclass
class Cls:
    qual: str
    module: str
    node: ast.ClassDef
    methods: dict[str, Func] = field(default_factory=dict)
    attrs: dict[str, set[str]] = field(default_factory=dict)
    bases: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Bound:
    """A function value: ``target`` (a Func) bound to an instance of ``owner`` (or not)."""

    target: str
    owner: frozenset[str] = frozenset()


class Tree:
    """Every module, function and class of ``jamflow`` under ``src``, and how names resolve."""

    def __init__(self, src: Path):
        self.src = src
        self.files: dict[str, Path] = {}
        self.trees: dict[str, ast.Module] = {}
        for path in sorted((src / ROOT).rglob("*.py")):
            parts = list(path.relative_to(src).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            name = ".".join(parts)
            self.files[name] = path
            self.trees[name] = ast.parse(path.read_text(), str(path))
        self.funcs: dict[str, Func] = {}
        self.classes: dict[str, Cls] = {}
        self.names: dict[str, dict[str, ast.AST]] = {}  # module -> local name -> def/import
        for mod, tree in self.trees.items():
            local: dict[str, ast.AST] = {}
            for node in tree.body:
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    self.funcs[f"{mod}.{node.name}"] = Func(f"{mod}.{node.name}", mod, node)
                    local[node.name] = node
                elif isinstance(node, ast.ClassDef):
                    c = Cls(f"{mod}.{node.name}", mod, node)
                    for item in node.body:
                        if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                            f = Func(f"{c.qual}.{item.name}", mod, item, c.qual)
                            c.methods[item.name] = f
                            self.funcs[f.qual] = f
                    self.classes[c.qual] = c
                    local[node.name] = node
                elif isinstance(node, (ast.Import, ast.ImportFrom)):
                    for alias in node.names:
                        local[alias.asname or alias.name.split(".")[0]] = node
            self.names[mod] = local
        for c in self.classes.values():
            c.bases = sorted(set().union(*(self.type_of_annotation(c.module, b)
                                          for b in c.node.bases)) if c.node.bases else set())
        self._attribute_types()
        self.carriers = self._carrier_classes()

    # ------------------------------------------------------------------ name resolution
    def resolve(self, mod: str, name: str, depth: int = 0) -> str | None:
        """The qualified function, class or module that ``name`` means in module ``mod``."""
        if depth > 10 or mod not in self.names:
            return None
        node = self.names[mod].get(name)
        if node is None:
            sub = f"{mod}.{name}"
            return sub if sub in self.trees else None
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            return f"{mod}.{name}"
        if isinstance(node, ast.Import):
            for alias in node.names:
                if (alias.asname or alias.name.split(".")[0]) == name:
                    target = alias.name if alias.asname else alias.name.split(".")[0]
                    return target if target in self.trees else None
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                here = mod if self.files[mod].name == "__init__.py" else mod.rpartition(".")[0]
                parts = here.split(".")[: len(here.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            for alias in node.names:
                if (alias.asname or alias.name) == name:
                    if f"{base}.{alias.name}" in self.trees:
                        return f"{base}.{alias.name}"
                    return self.resolve(base, alias.name, depth + 1)
        return None

    def type_of_annotation(self, mod: str, ann: ast.AST | None) -> set[str]:
        """The jamflow classes an annotation names (every member of a union)."""
        if ann is None:
            return set()
        if isinstance(ann, ast.Constant) and isinstance(ann.value, str):
            try:
                ann = ast.parse(ann.value, mode="eval").body
            except SyntaxError:
                return set()
        out: set[str] = set()
        for node in ast.walk(ann):
            if isinstance(node, ast.Name):
                target = self.resolve(mod, node.id)
                if target in self.classes:
                    out.add(target)
            elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                base = self.resolve(mod, node.value.id)
                if base in self.trees:
                    target = self.resolve(base, node.attr)
                    if target in self.classes:
                        out.add(target)
        return out

    def method(self, cls: str, name: str) -> Func | None:
        seen = set()
        todo = [cls]
        while todo:
            c = todo.pop(0)
            if c in seen or c not in self.classes:
                continue
            seen.add(c)
            if name in self.classes[c].methods:
                return self.classes[c].methods[name]
            todo.extend(self.classes[c].bases)
        return None

    def attribute(self, types: set[str], name: str) -> set[str]:
        out: set[str] = set()
        for c in types:
            while c in self.classes:
                if name in self.classes[c].attrs:
                    out |= self.classes[c].attrs[name]
                    break
                c = self.classes[c].bases[0] if self.classes[c].bases else ""
        return out

    def returns(self, target: str) -> set[str]:
        if target in self.classes:
            return {target}
        f = self.funcs.get(target)
        return self.type_of_annotation(f.module, f.node.returns) if f else set()

    def _attribute_types(self) -> None:
        """Dataclass fields and ``self.x = <param or call>`` in methods, typed."""
        for c in self.classes.values():
            for item in c.node.body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    c.attrs[item.target.id] = self.type_of_annotation(c.module, item.annotation)
            for f in c.methods.values():
                params = {a.arg: self.type_of_annotation(c.module, a.annotation)
                          for a in f.node.args.args + f.node.args.kwonlyargs}
                for node in ast.walk(f.node):
                    if not isinstance(node, ast.Assign):
                        continue
                    for t in node.targets:
                        if (isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name)
                                and t.value.id == "self"):
                            types: set[str] = set()
                            if isinstance(node.value, ast.Name):
                                types = params.get(node.value.id, set())
                            elif isinstance(node.value, ast.Call):
                                target = self.callee_name(c.module, node.value.func)
                                types = self.returns(target) if target else set()
                            if types:
                                c.attrs.setdefault(t.attr, set()).update(types)

    def callee_name(self, mod: str, func: ast.AST) -> str | None:
        if isinstance(func, ast.Name):
            return self.resolve(mod, func.id)
        if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
            base = self.resolve(mod, func.value.id)
            if base in self.trees:
                return self.resolve(base, func.attr)
        return None

    def _carrier_classes(self) -> set[str]:
        carriers = {CARRIER_ROOT}
        changed = True
        while changed:
            changed = False
            for c in self.classes.values():
                if c.qual not in carriers and any(t & carriers for t in c.attrs.values()):
                    carriers.add(c.qual)
                    changed = True
        return carriers


class Walk:
    def __init__(self, tree: Tree):
        self.tree = tree
        self.seen: set[str] = set()
        self.steps: list[tuple[str, str, bool]] = []  # (file, function, is a return)

    def file(self, qual: str) -> str:
        mod = self.tree.funcs[qual].module if qual in self.tree.funcs else \
            self.tree.classes[qual].module
        return str(self.tree.files[mod].relative_to(self.tree.src))

    def step(self, qual: str, back: bool = False) -> None:
        self.steps.append((self.file(qual), qual, back))

    # -------------------------------------------------------------- expressions and calls
    def carries(self, value) -> bool:
        if isinstance(value, Bound):
            return bool(value.owner & self.tree.carriers)
        return bool(value & self.tree.carriers)

    def value(self, node: ast.AST, env: dict, fn: Func):
        """The types (a set of classes) or function value (:class:`Bound`) of an expression."""
        t = self.tree
        if isinstance(node, ast.Name):
            if node.id in env:
                return env[node.id]
            target = t.resolve(fn.module, node.id)
            if target in t.funcs:
                return Bound(target)
            return set()
        if isinstance(node, ast.Attribute):
            base = node.value
            if isinstance(base, ast.Name) and base.id not in env:
                mod = t.resolve(fn.module, base.id)
                if mod in t.trees:
                    target = t.resolve(mod, node.attr)
                    return Bound(target) if target in t.funcs else set()
                if mod in t.classes:
                    m = t.method(mod, node.attr)
                    return Bound(m.qual) if m else set()
            owner = self.value(base, env, fn)
            if isinstance(owner, Bound):
                return set()
            for c in owner:
                m = t.method(c, node.attr)
                if m and not _is_property(m):
                    return Bound(m.qual, frozenset(owner))
            return t.attribute(owner, node.attr)
        if isinstance(node, ast.Call):
            target = self.target(node, env, fn)
            if target is None:
                return set()
            qual, _ = target
            if qual in t.funcs and t.funcs[qual].node.name == "__call__":
                return t.returns(qual)
            if qual in t.funcs and t.funcs[qual].node.name in ("__init__", "__post_init__"):
                return {t.funcs[qual].cls}
            return t.returns(qual)
        return set()

    def target(self, call: ast.Call, env: dict, fn: Func):
        """(callee, receiver types) of a call, or None when it is not jamflow's."""
        t = self.tree
        func = call.func
        if isinstance(func, ast.Name) and func.id == "cls" and fn.cls:
            return self.construct(fn.cls)
        if (isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name)
                and func.value.id in ("cls", "self") and fn.cls and func.value.id not in env):
            m = t.method(fn.cls, func.attr)
            return (m.qual, {fn.cls}) if m else None
        v = self.value(func, env, fn)
        if isinstance(v, Bound):
            return v.target, set(v.owner)
        if isinstance(func, ast.Name):
            target = t.resolve(fn.module, func.id) if func.id not in env else None
            if target in t.classes:
                return self.construct(target)
        if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
            base = t.resolve(fn.module, func.value.id) if func.value.id not in env else None
            if base in t.trees:
                target = t.resolve(base, func.attr)
                if target in t.classes:
                    return self.construct(target)
        if isinstance(v, set) and v:  # an instance called: its __call__
            for c in v:
                m = t.method(c, "__call__")
                if m:
                    return m.qual, {c}
        return None

    def construct(self, cls: str):
        for name in ("__init__", "__post_init__"):
            m = self.tree.method(cls, name)
            if m:
                return m.qual, {cls}
        return cls, {cls}

    def expression(self, node: ast.AST, env: dict, fn: Func) -> None:
        """Follow the calls in ``node`` in evaluation order (arguments before the call)."""
        if isinstance(node, (ast.Lambda, ast.FunctionDef, ast.ClassDef)):
            return
        for child in ast.iter_child_nodes(node):
            self.expression(child, env, fn)
        if isinstance(node, ast.Call):
            self.call(node, env, fn)

    def call(self, call: ast.Call, env: dict, fn: Func) -> None:
        target = self.target(call, env, fn)
        if target is None:
            return
        qual, receiver = target
        args = [self.value(a, env, fn) for a in call.args]
        kwargs = {k.arg: self.value(k.value, env, fn) for k in call.keywords if k.arg}
        receiver_carries = bool(receiver & self.tree.carriers) and not (
            qual in self.tree.funcs and self.tree.funcs[qual].node.name
            in ("__init__", "__post_init__"))
        if not (receiver_carries or any(self.carries(a) for a in [*args, *kwargs.values()])):
            return
        if qual in self.seen:
            return
        self.seen.add(qual)
        self.step(fn.qual, back=True)  # back in the caller before it calls on
        self.step(qual)
        if qual in self.tree.funcs:
            callee = self.tree.funcs[qual]
            self.function(callee, self.bind(callee, args, kwargs, receiver))

    def bind(self, callee: Func, args: list, kwargs: dict, receiver: set[str]) -> dict:
        a = callee.node.args
        names = [p.arg for p in a.posonlyargs + a.args]
        env: dict = {}
        if callee.cls and names and names[0] in ("self", "cls"):
            env[names[0]] = receiver or {callee.cls}
            names = names[1:]
        params = {p.arg: p for p in a.posonlyargs + a.args + a.kwonlyargs}
        for name in params:
            if name not in env:
                env[name] = self.tree.type_of_annotation(callee.module, params[name].annotation)
        for name, v in zip(names, args, strict=False):
            env[name] = v if isinstance(v, Bound) else env[name] | v
        for name, v in kwargs.items():
            if name in params:
                env[name] = v if isinstance(v, Bound) else env[name] | v
        return env

    # ---------------------------------------------------------------------- statements
    def function(self, fn: Func, env: dict) -> None:
        self.block(fn.node.body, env, fn)

    def block(self, body: list[ast.stmt], env: dict, fn: Func) -> None:
        for stmt in body:
            self.statement(stmt, env, fn)

    def statement(self, stmt: ast.stmt, env: dict, fn: Func) -> None:
        if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            return
        if isinstance(stmt, (ast.Assign, ast.AnnAssign)):
            if stmt.value is not None:
                self.expression(stmt.value, env, fn)
                v = self.value(stmt.value, env, fn)
            else:
                v = set()
            if isinstance(stmt, ast.AnnAssign):
                v = v | self.tree.type_of_annotation(fn.module, stmt.annotation) \
                    if isinstance(v, set) else v
            targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
            for target in targets:
                if isinstance(target, ast.Name):
                    # a value of unknown type (e.g. dataclasses.replace(ps, ...)) keeps the
                    # name's type
                    if v or target.id not in env:
                        env[target.id] = v
                elif (isinstance(target, ast.Tuple) and isinstance(stmt.value, ast.Tuple)
                      and len(target.elts) == len(stmt.value.elts)):
                    for name, item in zip(target.elts, stmt.value.elts, strict=True):
                        if isinstance(name, ast.Name):
                            env[name.id] = self.value(item, env, fn)
            return
        if isinstance(stmt, (ast.With, ast.AsyncWith)):
            for item in stmt.items:
                self.expression(item.context_expr, env, fn)
                if isinstance(item.optional_vars, ast.Name):
                    env[item.optional_vars.id] = self.value(item.context_expr, env, fn)
            self.block(stmt.body, env, fn)
            return
        for name in ("test", "iter", "value", "exc", "subject"):
            child = getattr(stmt, name, None)
            if isinstance(child, ast.AST):
                self.expression(child, env, fn)
        for name in ("body", "orelse", "finalbody"):
            self.block(getattr(stmt, name, []) or [], env, fn)
        for handler in getattr(stmt, "handlers", []) or []:
            self.block(handler.body, env, fn)
        for case in getattr(stmt, "cases", []) or []:
            self.block(case.body, env, fn)

    def run(self) -> None:
        mod, name, param = START
        qual = f"{mod}.{name}"
        fn = self.tree.funcs[qual]
        self.seen.add(qual)
        self.step(qual)
        env = self.bind(fn, [], {}, set())
        env[param] = env.get(param, set()) | {CARRIER_ROOT}
        self.function(fn, env)


def _is_property(f: Func) -> bool:
    return any(isinstance(d, ast.Name) and d.id in ("property", "cached_property")
               for d in f.node.decorator_list)


def stays(steps: list[tuple[str, str, bool]]) -> list[tuple[str, bool, list[str]]]:
    """(file, entered by a return, functions) of each maximal run of steps in one file."""
    out: list[tuple[str, bool, list[str]]] = []
    for path, qual, back in steps:
        if out and out[-1][0] == path:
            if qual not in out[-1][2]:
                out[-1][2].append(qual)
            continue
        out.append((path, back, [qual]))
    return out


def measure(src: Path) -> dict:
    walk = Walk(Tree(src))
    walk.run()
    runs = stays(walk.steps)
    left: set[str] = set()
    returned_to: set[str] = set()
    returns = climbs = 0
    for k, (path, back, _) in enumerate(runs):
        if path in left:
            returns += 1
            climbs += back
            returned_to.add(path)
        if k:
            left.add(runs[k - 1][0])
    simulate = Counter(p for p, _, _ in runs if p.startswith(f"{ROOT}/simulate/"))
    return dict(stays=len(runs), files=len({p for p, _, _ in runs}), returns=returns,
                returned_to=len(returned_to), climbs=climbs, simulate=dict(simulate), runs=runs)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", type=Path, default=Path(__file__).resolve().parents[1] / "src",
                    help="the src directory that holds jamflow/ (default: this repository's)")
    ap.add_argument("--steps", action="store_true", help="print every stay of the walk")
    args = ap.parse_args(argv)
    m = measure(args.src)
    if args.steps:
        for k, (path, back, quals) in enumerate(m["runs"], start=1):
            names = ", ".join(q.rpartition(".")[2] for q in quals)
            print(f"{k:3d} {'<-' if back else '->'} {path}: {names}")
    visits = ", ".join(f"{Path(p).name} {n}" for p, n in
                       sorted(m["simulate"].items(), key=lambda kv: (-kv[1], kv[0])))
    print(f"{m['stays']} stays in {m['files']} files, {m['returns']} returns to a file it had "
          f"left ({m['returned_to']} files returned to), {m['climbs']} climbs back up; stays in "
          f"simulate/: {visits}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
