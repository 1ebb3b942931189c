"""The package's imports point down: no cycle, physics never imports the layers above it, nothing imports the CLI.

The graph is read from the source with :mod:`ast` — every ``import`` and
``from ... import`` statement, at module level and inside functions (a lazy
import is still a dependency) — so the test does not depend on what happens
to be imported at run time.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "balancecam"

#: The physics layer: engine, spring, cam, the thesis' cam construction, mechanism, dynamics,
#: machine elements, the design model's constraint registry, the measurement-chain and
#: variability models, the flywheel's physics (rim, disc, hoop stress, added inertia) and the
#: trigger-wheel chain that turns records into speed and torque (measured/).
PHYSICS_PREFIXES = ("balancecam.engine", "balancecam.elements", "balancecam.cam", "balancecam.measured")
PHYSICS_MODULES = {"balancecam.spring", "balancecam.construction", "balancecam.mechanism", "balancecam.dynamics",
                   "balancecam.instrument", "balancecam.variability", "balancecam.constraints",
                   "balancecam.signals", "balancecam.flywheel"}
#: What every layer may use: exceptions, the NumPy/CasADi operator shim, the config schema, file helpers.
FOUNDATION = {"balancecam", "balancecam.errors", "balancecam._backend", "balancecam.schema", "balancecam.output"}
CLI_PREFIXES = ("balancecam.commands", "balancecam.cli", "balancecam.__main__")


def _modules() -> dict:
    mods = {}
    for f in PACKAGE.rglob("*.py"):
        parts = list(f.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = f
    return mods


def _graph() -> dict:
    mods = _modules()
    edges = {m: set() for m in mods}
    for m, f in mods.items():
        package = m.split(".") if f.name == "__init__.py" else m.split(".")[:-1]
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = ".".join(package[:len(package) - node.level + 1]) if node.level else ""
                name = ".".join(p for p in (base, node.module or "") if p)
                targets = [f"{name}.{a.name}" if f"{name}.{a.name}" in mods else name for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            edges[m].update(t for t in targets if t in mods and t != m)
    return edges


def _cycles(edges: dict) -> list:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def _is_physics(m: str) -> bool:
    return m.startswith(PHYSICS_PREFIXES) or m in PHYSICS_MODULES


def test_the_graph_is_read():
    # the walker sees the package (guards the tests below against passing on an empty graph)
    edges = _graph()
    assert "balancecam.optimize.nlp" in edges["balancecam.optimize.solve"]
    assert "balancecam.engine.config" in edges["balancecam.engine.model"]
    assert "balancecam.pipeline" in edges["balancecam.optimize.pareto"]
    assert "balancecam.optimize.pareto" in edges["balancecam.commands.pareto"]
    assert "balancecam._plotting" in edges["balancecam.record"]


def test_no_import_cycle():
    assert _cycles(_graph()) == []


def test_a_cycle_is_found():
    # the detector itself, on a made-up graph
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_physics_imports_only_physics_and_the_foundation():
    edges = _graph()
    upward = {m: sorted(t for t in edges[m] if not (_is_physics(t) or t in FOUNDATION))
              for m in edges if _is_physics(m)}
    assert {m: t for m, t in upward.items() if t} == {}


def test_only_the_cli_imports_the_cli():
    edges = _graph()
    users = {m: sorted(t for t in edges[m] if t.startswith(CLI_PREFIXES))
             for m in edges if not m.startswith(CLI_PREFIXES)}
    assert {m: t for m, t in users.items() if t} == {}


#: The dependencies that may be imported inside a function (heavy, needed by few commands).
LAZY_ALLOWED = ("matplotlib", "ezdxf", "cvxpy", "dask", "pandas", "build123d", "OCP")


def _function_imports():
    """(file, line, top-level module, commented) of every import inside a function of the package."""
    out = []
    for f in PACKAGE.rglob("*.py"):
        src = f.read_text()
        lines = src.splitlines()
        for node in ast.walk(ast.parse(src)):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for sub in ast.walk(node):
                if isinstance(sub, ast.ImportFrom):
                    top = (sub.module or "").split(".")[0] if not sub.level else "balancecam"
                elif isinstance(sub, ast.Import):
                    top = sub.names[0].name.split(".")[0]
                else:
                    continue
                out.append((f.name, sub.lineno, top, "# lazy" in lines[sub.lineno - 1]))
    return out


def test_imports_are_at_module_level_except_heavy_commented_ones():
    # Issue 15: imports inside functions hide the dependency graph; only heavy
    # dependencies that few commands need may wait, each saying so with "# lazy".
    found = _function_imports()
    assert any(top == "matplotlib" for _, _, top, _ in found)   # the walker sees them
    bad = [(f, n, top) for f, n, top, commented in found if top not in LAZY_ALLOWED or not commented]
    assert bad == []
