"""The layers of rimless/ (issue #26): its import graph, read statically from every module's
source with ast, has no cycle, every arrow points down the layers of `LAYERS`, and no module
compares a walker's name or DEFAULT_WALKER (code asks a capability instead).

An edge A -> B is any import of B in A, at module level or inside a function (a lazy import is an
edge too: it only moves the cycle to run time). ``from P import x`` is an edge to P.x where that is
a module, else to P. The import of a package that Python makes before a submodule's (rimless, for
every module) is not an edge: only the imports a module writes are. A run-time import
(``importlib.import_module(name)``, ``__import__(name)``) is an edge too where its name is a
string constant; one whose name is computed cannot be read, so none may name a module of rimless
(`test_no_module_imports_rimless_by_a_computed_name`): no hidden upward arrow.
"""
from __future__ import annotations

import ast
from pathlib import Path

import rimless

PACKAGE = Path(rimless.__file__).resolve().parent

#: The layers of rimless/, bottom up: a module imports its own layer's (no cycle) and those below,
#: never one above. A new module takes its place here (one line).
LAYERS = {
    # types and plumbing: the one result type, errors, parameters, the C library's binding
    "rimless.gait": 0, "rimless.errors": 0, "rimless._library": 0, "rimless._inputs": 0, "rimless._limits": 0,
    "rimless._interrupt": 0, "rimless._progress": 0, "rimless._optional": 0, "rimless._version": 0,
    "rimless._binding": 0, "rimless.params": 0, "rimless._typing": 0, "rimless._tasks": 0,
    # routes: the closed forms (C), the simulators (C, CasADi) and the route objects over them
    "rimless._hybrid_c": 1, "rimless.analytic": 1, "rimless.hybrid": 1, "rimless.hybrid._flow": 1,
    "rimless.hybrid._step": 1, "rimless.hybrid._fixed_point": 1, "rimless.hybrid._analyses": 1,
    "rimless._two_legged_route": 1, "rimless._search": 1, "rimless._batch": 1, "rimless._nstate": 1, "rimless._posture": 1, "rimless._routes": 1,
    # the registry: each walker's table and the protocol over its routes
    "rimless._walkers": 2,
    # the analyses, over the registry's walkers
    "rimless.atlas": 3, "rimless.design": 3, "rimless._slope_atlas": 3, "rimless._gait_map": 3,
    "rimless._input_design": 3, "rimless._through_map": 3, "rimless.chaos": 3,
    # the facade: the walker `rimless.walker` gives, with its analyses bound
    "rimless._facade": 4,
    # the command line and the package
    "rimless.cli": 5, "rimless.__main__": 5, "rimless._launcher": 5, "rimless": 5,
}
_RUN_TIME_IMPORTS = ("import_module", "__import__")


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def import_graph() -> dict[str, set[str]]:
    """module -> the rimless modules it imports."""
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                graph[module] |= {a.name for a in node.names if a.name in modules}
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(parts + ([node.module] if node.module else []))
                for alias in node.names:
                    target = f"{base}.{alias.name}"
                    if target in modules:
                        graph[module].add(target)
                    elif base in modules:
                        graph[module].add(base)
        graph[module] |= {name for name, _ in run_time_imports(path) if name in modules}
        graph[module].discard(module)
    return graph


def run_time_imports(path: Path) -> list[tuple[str | None, str]]:
    """The calls of importlib.import_module or __import__ in a module: (the module named, where a
    string constant names it, else None; the call's source)."""
    source = path.read_text(encoding="utf-8")
    out = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        function = node.func
        called = function.attr if isinstance(function, ast.Attribute) else getattr(function, "id", None)
        if called not in _RUN_TIME_IMPORTS:
            continue
        first = node.args[0] if node.args else None
        name = first.value if isinstance(first, ast.Constant) and isinstance(first.value, str) else None
        out.append((name, ast.get_source_segment(source, node) or ""))
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected component of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_graph_sees_the_imports(tmp_path):
    """The reader finds edges of every kind: absolute, from-package, lazy, relative and run-time."""
    graph = import_graph()
    assert "rimless._facade" in graph["rimless"]                       # from rimless._facade import ...
    assert "rimless.atlas" in graph["rimless"]                         # import rimless.atlas as atlas, lazy
    assert "rimless.analytic" in graph["rimless.atlas"]                # from rimless import analytic
    assert "rimless.hybrid" in graph["rimless._routes"]                # lazy, inside a method
    assert "rimless.hybrid._flow" in graph["rimless._nstate"]
    assert "rimless._walkers" in graph["rimless._slope_atlas"]


def test_run_time_imports_are_found(tmp_path):
    module = tmp_path / "m.py"
    module.write_text('import importlib\nimportlib.import_module("rimless.atlas")\n'
                      'def f(kind):\n    return __import__(f"rimless.{kind}")\nimport_module("x")\n')
    assert sorted(run_time_imports(module), key=str) == [
        ("rimless.atlas", 'importlib.import_module("rimless.atlas")'), ("x", 'import_module("x")'),
        (None, '__import__(f"rimless.{kind}")')]


def test_no_module_imports_rimless_by_a_computed_name():
    """Every run-time import in rimless/ names its module by a constant (an edge of the graph, so
    the layers and the cycle test see it), and none a module of rimless/ at all: the one there is
    loads the installed data's package (rimless._data, no module of the source tree)."""
    modules = set(_modules())
    found = {str(path.relative_to(PACKAGE)): calls for path in sorted(PACKAGE.rglob("*.py"))
             if (calls := [c for name, c in run_time_imports(path) if name is None or name in modules])}
    assert found == {}


def test_every_arrow_points_down_the_layers():
    graph = import_graph()
    assert sorted(set(graph) - set(LAYERS)) == []        # a new module: give it its layer in LAYERS
    upward = sorted(f"{a} ({LAYERS[a]}) -> {b} ({LAYERS[b]})" for a in graph for b in graph[a] if LAYERS[b] > LAYERS[a])
    assert upward == []


def test_cycles_are_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_import_graph_of_rimless_has_no_cycle():
    assert cycles(import_graph()) == []


def test_the_registry_sits_below_the_analyses():
    graph = import_graph()

    def reaches(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for nxt in graph[todo.pop()] - seen:
                seen.add(nxt)
                todo.append(nxt)
        return seen

    below = reaches("rimless._walkers")
    assert not below & {"rimless.atlas", "rimless.design", "rimless._slope_atlas", "rimless._through_map", "rimless._gait_map",
                        "rimless._input_design", "rimless._facade", "rimless.cli"}
    assert "rimless.gait" in below and not reaches("rimless.gait")
    assert not any("rimless._facade" in graph[m] for m in graph if m not in ("rimless", "rimless.cli", "rimless.__main__"))


def _name_tests(path: Path) -> list[str]:
    """The comparisons in a module with a walker's name (a string constant) or DEFAULT_WALKER."""
    names = set(rimless.walkers())
    source = path.read_text(encoding="utf-8")
    out = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Compare):
            continue
        for side in [node.left, *node.comparators]:
            parts = side.elts if isinstance(side, (ast.Tuple, ast.List, ast.Set)) else [side]
            if any((isinstance(p, ast.Constant) and p.value in names)
                   or (isinstance(p, ast.Name) and p.id == "DEFAULT_WALKER")
                   or (isinstance(p, ast.Attribute) and p.attr == "DEFAULT_WALKER") for p in parts):
                out.append(ast.get_source_segment(source, node))
                break
    return out


def test_no_module_compares_a_walkers_name():
    found = {str(path.relative_to(PACKAGE)): tests for path in sorted(PACKAGE.rglob("*.py"))
             if (tests := _name_tests(path))}
    assert found == {}


def test_the_name_test_finds_one(tmp_path):
    module = tmp_path / "m.py"
    module.write_text('if name == "rimless_wheel" or w in (DEFAULT_WALKER, "x"):\n    pass\n'
                      'if kind == "atlas":\n    pass\n')
    assert _name_tests(module) == ['name == "rimless_wheel"', 'w in (DEFAULT_WALKER, "x")']
