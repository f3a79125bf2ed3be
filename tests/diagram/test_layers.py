"""The diagram layer imports only downward (errors, primitives, numerics), and its
modules import each other without cycles."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "beltsync"
ABOVE = ("beltsync.sim", "beltsync.analysis", "beltsync.paper", "beltsync.report",
         "beltsync.cli", "beltsync.bench")


def imports_of(path: Path) -> set[str]:
    """Every ``beltsync...`` module `path` imports, anywhere in the file."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {name for name in found if name.startswith("beltsync")}


@pytest.mark.parametrize("path", sorted((SRC / "diagram").glob("*.py"))
                         + sorted((SRC / "numerics").glob("*.py")), ids=lambda p: p.name)
def test_no_upward_imports(path):
    upward = sorted(m for m in imports_of(path) if m.startswith(ABOVE))
    if path.parent.name == "numerics":
        upward += sorted(m for m in imports_of(path) if m.startswith("beltsync.diagram"))
    assert not upward, f"{path.name} imports {upward}"


def test_no_cycles_among_diagram_modules():
    graph = {p.stem: {m.rsplit(".", 1)[1] for m in imports_of(p)
                      if m.startswith("beltsync.diagram.")}
             for p in (SRC / "diagram").glob("*.py")}
    state: dict = {}

    def visit(node, trail):
        state[node] = "open"
        for child in sorted(graph.get(node, ())):
            assert state.get(child) != "open", " -> ".join(trail + [node, child])
            if child not in state:
                visit(child, trail + [node])
        state[node] = "done"
    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    # the edge this split removed: flatten needs the model, not the resolver
    assert "resolve" not in graph["flatten"] and "flatten" in graph["resolve"]
