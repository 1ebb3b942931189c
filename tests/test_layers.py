"""The package's imports point down: no cycle, physics never imports the layers above it, nothing imports the CLI.

The graph is read from the source with :mod:`ast` — every ``import`` and
``from ... import`` statement, at module level and inside functions (a lazy
import is still a dependency) — so the test does not depend on what happens
to be imported at run time.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "balancecam"

#: The layers of docs/architecture.md, bottom to top: (name, modules, package prefixes). A module may
#: import its own layer and those below it, never one above.
LAYERS = (
    ("foundation", {"balancecam", "balancecam.errors", "balancecam._backend", "balancecam.schema",
                    "balancecam.output", "balancecam.interrupt", "balancecam._plotting"}, ()),
    # engine, spring, cam, the thesis' cam construction, mechanism, dynamics, machine elements, the
    # measurement-chain and variability models, the flywheel's physics, the engine's transients and the
    # trigger-wheel chain that turns records into speed and torque
    ("physics", {"balancecam.spring", "balancecam.construction", "balancecam.mechanism", "balancecam.dynamics",
                 "balancecam.instrument", "balancecam.variability", "balancecam.signals", "balancecam.flywheel",
                 "balancecam.transients", "balancecam.spring_sheet"},
     ("balancecam.engine", "balancecam.elements", "balancecam.cam", "balancecam.measured")),
    ("design model", {"balancecam.constraints"}, ()),
    ("config", set(), ("balancecam.config",)),
    ("check", {"balancecam.design", "balancecam.seed", "balancecam.asbuilt", "balancecam.flywheel_study",
               "balancecam.simulate", "balancecam.phasing", "balancecam.cam_check"}, ()),
    ("I/O", {"balancecam.problem", "balancecam.record", "balancecam.report", "balancecam.export",
             "balancecam.export_check", "balancecam.export_outline", "balancecam.export_step", "balancecam.export_writers",
             "balancecam.drawing"}, ()),
    ("solvers", set(), ("balancecam.optimize",)),
    ("pipeline", {"balancecam.pipeline", "balancecam.api"}, ()),
    ("studies", set(), ("balancecam.studies",)),
    ("CLI", {"balancecam.cli", "balancecam.__main__"}, ("balancecam.commands",)),
)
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


def _layer(m: str) -> list:
    """The indices of the layers that claim module ``m`` (exactly one for every module)."""
    return [i for i, (_, mods, prefixes) in enumerate(LAYERS)
            if m in mods or any(m == p or m.startswith(p + ".") for p in prefixes)]


def test_the_graph_is_read():
    # the walker sees the package (guards the tests below against passing on an empty graph)
    edges = _graph()
    assert "balancecam.optimize.nlp" in edges["balancecam.optimize.solve"]
    assert "balancecam.engine.config" in edges["balancecam.engine.model"]
    assert "balancecam.pipeline" in edges["balancecam.studies.pareto"]
    assert "balancecam.studies.pareto" in edges["balancecam.commands.pareto"]
    assert "balancecam._plotting" in edges["balancecam.record"]


def test_no_import_cycle():
    assert _cycles(_graph()) == []


def test_a_cycle_is_found():
    # the detector itself, on a made-up graph
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_every_module_sits_in_one_layer():
    claims = {m: [LAYERS[i][0] for i in _layer(m)] for m in _graph()}
    assert {m: c for m, c in claims.items() if len(c) != 1} == {}


def test_no_import_points_up_a_layer():
    # docs/architecture.md's layers: an import of a higher layer is an arrow that runs up
    edges = _graph()
    up = {(m, t): (LAYERS[_layer(m)[0]][0], LAYERS[_layer(t)[0]][0])
          for m in edges for t in edges[m] if _layer(t)[0] > _layer(m)[0]}
    assert up == {}


def test_an_upward_import_is_found():
    # the check itself: the record (I/O) importing a study is refused, a solver importing the record is not
    assert _layer("balancecam.studies.bench")[0] > _layer("balancecam.record")[0]
    assert _layer("balancecam.record")[0] < _layer("balancecam.optimize.solve")[0]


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
