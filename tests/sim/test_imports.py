"""The simulation layer imports only downward (primitives, diagram, numerics, errors)
and its modules form no cycle, counting imports inside functions too (read from the
source with ast, so a lazy import cannot hide a cycle)."""

import ast
from pathlib import Path

import beltsync.sim

SIM = Path(beltsync.sim.__file__).parent
ABOVE = ("beltsync.analysis", "beltsync.paper", "beltsync.report", "beltsync.cli",
         "beltsync.bench")


def imports_of(path: Path) -> set:
    """The beltsync modules `path` imports, anywhere in it."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{alias.name}" for alias in node.names}
    return {name for name in names if name.startswith("beltsync")}


def sim_graph() -> dict:
    """module -> the other beltsync.sim modules it imports."""
    graph = {}
    for path in sorted(SIM.glob("*.py")):
        module = f"beltsync.sim.{path.stem}"
        imported = imports_of(path)
        assert not any(name.startswith(ABOVE) for name in imported), (module, imported)
        graph[module] = {name for name in imported
                         if name.startswith("beltsync.sim.") and name.count(".") == 2
                         and name != module and (SIM / f"{name.split('.')[2]}.py").exists()}
    return graph


def test_no_upward_imports_and_no_cycles():
    graph = sim_graph()
    assert "beltsync.sim.run" not in graph["beltsync.sim.compiled"]
    state = {}

    def visit(module, trail):
        state[module] = "open"
        for target in sorted(graph.get(module, ())):
            assert state.get(target) != "open", " -> ".join(trail + [target])
            if target not in state:
                visit(target, trail + [target])
        state[module] = "done"

    for module in graph:
        if module not in state:
            visit(module, [module])


def test_the_cycle_check_finds_a_cycle(monkeypatch):
    """The check can fail: were layout to import semantics (which imports layout),
    the search would report the cycle."""
    graph = sim_graph()
    assert "beltsync.sim.layout" in graph["beltsync.sim.semantics"]
    graph["beltsync.sim.layout"] = graph["beltsync.sim.layout"] | {"beltsync.sim.semantics"}
    monkeypatch.setattr(__import__(__name__), "sim_graph", lambda: graph)
    try:
        test_no_upward_imports_and_no_cycles()
    except AssertionError as error:
        assert "beltsync.sim.layout" in str(error) and "->" in str(error)
        return
    raise AssertionError("the cycle layout -> semantics -> layout was not found")
