"""The import graph of ``maglev/`` and ``app/``: no circle (lazy imports inside functions included), and no
study package importing another.

The graph is read from the source (``ast``), nothing is imported: an edge ``a -> b`` is every ``import``
or ``from ... import`` anywhere in ``a`` (module level, inside a function, under ``TYPE_CHECKING``) that
names the module ``b`` of the tree; ``from pkg import name`` points at ``pkg.name`` when that is a module,
else at ``pkg`` (its ``__init__.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOPS = ("maglev", "app")
STUDIES = ("maglev", "studies")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for top in TOPS for p in (ROOT / top).rglob("*.py")}


def _in_tree(name: str, modules) -> str | None:
    """``name`` or its nearest enclosing module of the tree (``maglev.x.y`` for ``maglev.x.y.Name``)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _targets(node, package: str, modules) -> list[str]:
    if isinstance(node, ast.Import):
        return [t for a in node.names if (t := _in_tree(a.name, modules))]
    if node.level:
        base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
        origin = ".".join(base + ([node.module] if node.module else []))
    else:
        origin = node.module or ""
    found = []
    for a in node.names:
        full = f"{origin}.{a.name}"
        t = full if full in modules else _in_tree(origin, modules)
        if t:
            found.append(t)
    return found


def import_graph() -> dict[str, set[str]]:
    """``{module: the modules of the tree it imports}`` over ``maglev/`` and ``app/``."""
    modules = _modules()
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        out: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                out.update(_targets(node, package, modules))
        out.discard(name)
        graph[name] = out
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    found.append(sorted(comp))
    return found


def _study(module: str) -> str | None:
    """The study package ``module`` belongs to (``maglev.studies.ride.kernel`` -> ``ride``), else None."""
    parts = module.split(".")
    return parts[2] if len(parts) > 3 and tuple(parts[:2]) == STUDIES else None


def test_the_finder_sees_a_lazy_circle_and_a_cross_study_import():
    graph = {"maglev.a": {"maglev.b"}, "maglev.b": {"maglev.c"}, "maglev.c": {"maglev.a"}, "maglev.d": {"maglev.a"}}
    assert circles(graph) == [["maglev.a", "maglev.b", "maglev.c"]]
    assert circles({"maglev.a": {"maglev.b"}, "maglev.b": set()}) == []
    tree = ast.parse("def f():\n    from ..ride import kernel\n")
    modules = {"maglev.studies.ride": 0, "maglev.studies.ride.kernel": 0}
    (node,) = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert _targets(node, "maglev.studies.coupled", modules) == ["maglev.studies.ride.kernel"]
    assert _study("maglev.studies.ride.kernel") == "ride" and _study("maglev.studies.warmup") is None


def test_the_graph_reads_the_tree():
    graph = import_graph()
    assert len(graph) > 150  # every module of maglev/ and app/
    assert "maglev.status" in graph["maglev.periodic.results"]


def test_no_import_circle_in_maglev_or_app():
    found = circles(import_graph())
    assert not found, "import circles: " + "; ".join(" <-> ".join(c) for c in found)


def test_no_study_package_imports_another():
    graph = import_graph()
    crossing = sorted(f"{a} -> {b}" for a, outs in graph.items() for b in outs
                      if _study(a) and _study(b) and _study(a) != _study(b))
    assert not crossing, "study packages importing each other: " + "; ".join(crossing)


def test_the_library_never_imports_the_dashboard():
    """``maglev/`` below its front end (``maglev.cli``, which starts the dashboard) never imports ``app/``."""
    graph = import_graph()
    bad = sorted(f"{a} -> {b}" for a, outs in graph.items() if a.startswith("maglev") and not
                 a.startswith("maglev.cli") for b in outs if b.startswith("app"))
    assert not bad, bad
