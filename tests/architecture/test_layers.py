"""The layering rule of docs/architecture.md, checked on the source: a module imports only from
its own layer or below (imports inside functions and ``importlib.import_module("tetherdyn...")``
included), and no two top-level packages import each other."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "tetherdyn"
# bottom to top; the names are the top-level modules and packages of tetherdyn
LAYERS = (
    ("tetherdyn", "errors", "interpolation", "jit_cache", "kernel_cache"),
    ("physics", "environment"),
    ("scenarios",),
    ("model",),
    ("numerics",),
    ("io",),
    ("solvers",),
    ("control", "analysis", "energy", "sweep"),
    ("plotting",),
    ("validation", "study"),
    ("cli", "__main__"),
)
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "tetherdyn"


def _imports() -> list[tuple[str, int, str]]:
    """(importing module, line, imported module) for every tetherdyn import in the package."""
    found = []
    for path in sorted(SRC.rglob("*.py")):
        module = ".".join(path.relative_to(SRC.parent).with_suffix("").parts).removesuffix(".__init__")
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("tetherdyn"):
                if node.module == "tetherdyn" and {a.name for a in node.names} == {"__version__"}:
                    continue
                found.append((module, node.lineno, node.module))
            elif isinstance(node, ast.Import):
                found += [(module, node.lineno, a.name) for a in node.names if a.name.startswith("tetherdyn")]
            elif (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module"
                  and node.args and isinstance(node.args[0], ast.Constant)
                  and str(node.args[0].value).startswith("tetherdyn")):
                found.append((module, node.lineno, node.args[0].value))
    return found


def test_every_top_level_name_has_a_layer():
    names = {p.stem for p in SRC.glob("*.py") if p.stem != "__init__"}
    names |= {p.parent.name for p in SRC.glob("*/__init__.py")}
    assert names - set(RANK) == set(), "add new top-level modules to LAYERS and docs/architecture.md"


def test_no_module_imports_from_a_higher_layer():
    upward = [f"{m}:{line} imports {t}" for m, line, t in _imports() if RANK[_unit(t)] > RANK[_unit(m)]]
    assert upward == []


def test_no_two_units_import_each_other():
    edges = {(_unit(m), _unit(t)) for m, _, t in _imports() if _unit(m) != _unit(t)}
    assert sorted((a, b) for a, b in edges if (b, a) in edges and a < b) == []


def _module_cycles(imports) -> list[list[str]]:
    """Cycles of the module import graph (every import, deferred ones included)."""
    modules = {m for m, _, _ in imports}
    graph: dict[str, set[str]] = {}
    for m, _, t in imports:
        while t not in modules and "." in t:  # `from pkg.mod import name` names a module
            t = t.rsplit(".", 1)[0]
        if t in modules and t != m and not m.startswith(t + "."):  # a package's own __init__
            graph.setdefault(m, set()).add(t)
    cycles, state = [], {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                cycles.append(path[path.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return cycles


def test_no_import_cycles_between_modules():
    assert _module_cycles(_imports()) == []


def test_the_cycle_check_sees_a_cycle():
    fake = [("tetherdyn.a", 1, "tetherdyn.b"), ("tetherdyn.b", 1, "tetherdyn.c.f"),
            ("tetherdyn.c", 1, "tetherdyn.a")]
    assert _module_cycles(fake) == [["tetherdyn.a", "tetherdyn.b", "tetherdyn.c", "tetherdyn.a"]]


def test_the_check_sees_an_upward_import(tmp_path, monkeypatch):
    """The checks above can fail: a physics module importing the solvers is reported."""
    fake = tmp_path / "tetherdyn"
    (fake / "physics").mkdir(parents=True)
    (fake / "physics" / "bad.py").write_text("from tetherdyn.solvers.simulate import simulate\n")
    monkeypatch.setattr(__import__(__name__, fromlist=["SRC"]), "SRC", fake)
    with pytest.raises(AssertionError, match="physics.bad:1 imports tetherdyn.solvers.simulate"):
        test_no_module_imports_from_a_higher_layer()
