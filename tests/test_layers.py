"""The import graph of beltsync: layers that only import downward, and no cycles.

Every module under src/beltsync is parsed (``ast``; imports at module level and inside
functions alike, since both are dependencies at run time). The layers, lowest first
(docs/develop.md, "Layer map"):

====== ====================================================== =================
rank   layer                                                  modules
====== ====================================================== =================
0      errors, numerics, where the data is, figure text,      ``beltsync.errors``,
       the extension points: what everything may use          ``beltsync.numerics*``,
                                                              ``beltsync.resources``,
                                                              ``beltsync.figtext``,
                                                              ``beltsync.extensions``
1      primitives: block types                                ``beltsync.primitives*``
2      diagram: YAML files to models                          ``beltsync.diagram*``
3      sim: running models                                    ``beltsync.sim*``
4      analysis: metrics, linear analysis, figures            ``beltsync.analysis*``
5      paper: the reproduction                                ``beltsync_assembly_line.paper*``
6      sweep: bench, parameter sweeps, guidance laws,         ``beltsync.bench*``,
       tuning                                                 ``beltsync.sweep*``,
                                                              ``beltsync_assembly_line.capture*``,
                                                              ``beltsync.tune*``
7      report: the PDF of a study; the interactive view       ``beltsync.report*``,
                                                              ``beltsync.view*``
8      api: the package's front door                          ``beltsync`` (its
                                                              ``__init__``),
                                                              ``beltsync.api*``,
                                                              ``beltsync.schemas*``
9      cli: the command, one module per subcommand            ``beltsync.cli*``,
                                                              ``*.__main__``
10     the application beside the toolbox: the paper's        ``beltsync_assembly_line*``
       blocks, reproduction, capture maps, report sections,
       fused kernel, commands
====== ====================================================== =================

The toolbox (every ``beltsync`` module) imports nothing of the application
(``beltsync_assembly_line``): the application adds itself through the toolbox's
extension points (entry points, :mod:`beltsync.extensions`), as a third party's library
would; :func:`test_the_core_imports_nothing_of_the_application` says so in its own
words, and the rank above every layer of the toolbox makes any such import upward too.

A module may import modules of its own layer or of lower ranks, never higher ones; and
no set of modules may import each other in a cycle (a package's ``__init__`` importing
its own modules is fine, as long as they do not import it back). A ``__main__`` module
(``python -m beltsync_assembly_line.capture``) is a way into the command: layer cli.

The command line is one seam (docs/develop.md, "The command line"): argparse is imported
under ``beltsync.cli`` only; a module of ``beltsync.cli`` imports the standard library,
``beltsync.api`` (the package: its names load their modules on first use),
``beltsync.errors``, ``beltsync.version`` and its own modules, nothing else, and at
module level only (what a command needs is loaded through the api when it runs).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "beltsync"
#: The paper's application, beside the toolbox in the same distribution.
APPLICATION = "beltsync_assembly_line"
#: The top-level packages checked here: the toolbox and the application.
PACKAGES = ("beltsync", APPLICATION)

# (rank, layer, test of a module name); the first match wins
LAYERS = (
    (9, "cli", lambda m: m.endswith(".__main__")),
    (10, "application", lambda m: _under(m, APPLICATION)),
    (0, "errors", lambda m: m == "beltsync.errors"),
    (0, "numerics", lambda m: _under(m, "beltsync.numerics")),
    (0, "resources", lambda m: m in ("beltsync.resources", "beltsync.figtext",
                                     "beltsync.version", "beltsync.extensions")),
    (1, "primitives", lambda m: _under(m, "beltsync.primitives")),
    (2, "diagram", lambda m: _under(m, "beltsync.diagram")),
    (3, "sim", lambda m: _under(m, "beltsync.sim")),
    (4, "analysis", lambda m: _under(m, "beltsync.analysis")),
    (5, "paper", lambda m: _under(m, "beltsync_assembly_line.paper")),
    (6, "sweep", lambda m: _under(m, "beltsync.bench") or _under(m, "beltsync.sweep")
        or _under(m, "beltsync_assembly_line.capture") or _under(m, "beltsync.tune")),
    (7, "report", lambda m: _under(m, "beltsync.report")),
    (7, "view", lambda m: _under(m, "beltsync.view")),
    (8, "api", lambda m: m == "beltsync" or m.startswith("beltsync.api")
        or _under(m, "beltsync.schemas")),
    (9, "cli", lambda m: _under(m, "beltsync.cli")),
)


def _under(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def layer_of(module: str) -> tuple[int, str] | None:
    for rank, name, matches in LAYERS:
        if matches(module):
            return rank, name
    return None


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _ours(name: str) -> bool:
    """Whether `name` is a module of the toolbox or of the application."""
    return any(_under(name, package) for package in PACKAGES)


def all_modules() -> dict[str, Path]:
    return {module_name(path): path for package in PACKAGES
            for path in sorted((SRC / package).rglob("*.py"))}


def _resolve(name: str, modules: dict) -> str:
    """The module `name` refers to: itself, or the nearest enclosing module that exists
    (``from beltsync.primitives.base import Block`` names beltsync.primitives.base)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The module `node` imports from, relative imports made absolute."""
    base = node.module or ""
    if node.level:
        anchor = module.split(".")
        anchor = anchor if is_package else anchor[:-1]
        anchor = anchor[:len(anchor) - (node.level - 1)]
        base = ".".join(anchor + ([base] if base else []))
    return base


def imports_of(module: str, path: Path, modules: dict) -> list[tuple[int, str]]:
    """``(line, imported beltsync module)`` for every import in the file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node, module, is_package)
            # `from package import module` names the module; `from module import name`
            # the module
            names = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                     for alias in node.names]
        for name in names:
            if _ours(name):
                target = _resolve(name, modules)
                if target and target != module and (node.lineno, target) not in out:
                    out.append((node.lineno, target))
    return sorted(out)


def import_graph() -> tuple[dict, dict]:
    modules = all_modules()
    edges = {m: imports_of(m, path, modules) for m, path in modules.items()}
    return modules, edges


def test_every_module_has_a_layer():
    modules = all_modules()
    missing = [m for m in modules if layer_of(m) is None]
    if missing:
        pytest.fail("modules outside every layer (add them to LAYERS here and to "
                    "docs/develop.md's Layer map): " + ", ".join(missing), pytrace=False)


def test_layers_only_import_downward():
    modules, edges = import_graph()
    offending = []
    for module, targets in edges.items():
        source = layer_of(module)
        for line, target in targets:
            destination = layer_of(target)
            if source is None or destination is None:
                continue                      # reported by test_every_module_has_a_layer
            if destination[0] > source[0]:
                where = modules[module].relative_to(SRC.parent)
                offending.append(f"{where}:{line}: {module} ({source[1]}) imports "
                                 f"{target} ({destination[1]}), a higher layer")
    if offending:
        pytest.fail("upward imports:\n  " + "\n  ".join(sorted(offending)), pytrace=False)


def test_the_core_imports_nothing_of_the_application():
    """No module of the toolbox imports the application (at module level or inside a
    function): what the application adds reaches the toolbox through its extension
    points only."""
    modules, edges = import_graph()
    offending = [f"{modules[module].relative_to(SRC.parent)}:{line}: {module} imports "
                 f"{target}"
                 for module, targets in edges.items() if _under(module, "beltsync")
                 for line, target in targets if _under(target, APPLICATION)]
    assert any(_under(m, APPLICATION) for m in modules), "no application modules found"
    if offending:
        pytest.fail("the toolbox imports the application:\n  " + "\n  ".join(offending),
                    pytrace=False)


def _cycles(edges: dict) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []
    counter = [0]

    def visit(node):
        index[node] = low[node] = counter[0]
        counter[0] += 1
        stack.append(node)
        on_stack.add(node)
        for _, target in edges.get(node, ()):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return out


def test_no_import_cycles():
    modules, edges = import_graph()
    messages = []
    for component in _cycles(edges):
        members = set(component)
        lines = [f"{modules[m].relative_to(SRC.parent)}:{line}: {m} imports {target}"
                 for m in component for line, target in edges[m] if target in members]
        messages.append("cycle between " + ", ".join(component) + ":\n    "
                        + "\n    ".join(lines))
    if messages:
        pytest.fail("import cycles:\n  " + "\n  ".join(messages), pytrace=False)


# -- the command line's seam -----------------------------------------------------------
#: What a module of beltsync.cli may import of beltsync (besides beltsync.cli itself).
CLI_MAY_IMPORT = ("beltsync.api", "beltsync.errors", "beltsync.version",
                  "beltsync.extensions")
#: What a module of the application's commands (beltsync_assembly_line.cli) may import
#: (besides its own package): the application's api, and what the toolbox's commands
#: share with a command of another distribution.
APPLICATION_CLI_MAY_IMPORT = ("beltsync.api", "beltsync.errors", "beltsync.cli.options",
                              f"{APPLICATION}.api")


def _top_level_names(path: Path) -> list[tuple[int, str, bool]]:
    """``(line, top-level package imported, at module level?)`` for every absolute
    import in the file (``import a.b`` and ``from a.b import c`` give ``a``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    module_level = {id(node) for node in tree.body}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level:
            names = [node.module or ""]
        else:
            continue
        out += [(node.lineno, name.split(".")[0], id(node) in module_level)
                for name in names]
    return out


def test_argparse_is_imported_only_by_the_cli():
    offending = [f"{path.relative_to(SRC.parent)}:{line}: imports argparse"
                 for module, path in all_modules().items()
                 if layer_of(module) != (9, "cli")
                 for line, name, _ in _top_level_names(path) if name == "argparse"]
    if offending:
        pytest.fail("argparse outside beltsync.cli:\n  " + "\n  ".join(offending),
                    pytrace=False)


def test_the_cli_imports_only_the_api_at_module_level():
    import sys
    modules = all_modules()
    offending = []
    for module, path in modules.items():
        if _under(module, "beltsync.cli"):
            package, allowed = "beltsync.cli", CLI_MAY_IMPORT
        elif _under(module, f"{APPLICATION}.cli"):
            package, allowed = f"{APPLICATION}.cli", APPLICATION_CLI_MAY_IMPORT
        else:
            continue
        where = path.relative_to(SRC.parent)
        for line, name, at_top in _top_level_names(path):
            if not at_top:
                offending.append(f"{where}:{line}: an import inside a function ({name})")
            elif name not in PACKAGES and name not in sys.stdlib_module_names:
                offending.append(f"{where}:{line}: imports {name} (not the standard "
                                 "library)")
        for line, target in imports_of(module, path, modules):
            if not (target in allowed or _under(target, package)):
                offending.append(f"{where}:{line}: imports {target}: the cli reaches "
                                 "beltsync through beltsync.api only")
    if offending:
        pytest.fail("the command line's seam:\n  " + "\n  ".join(offending),
                    pytrace=False)


# -- what modules share is public; no shims ------------------------------------------
def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_uses(module: str, path: Path, modules: dict) -> list[tuple[int, str]]:
    """``(line, what)`` for every private name of another beltsync module this file
    uses: ``from M import _name`` (absolute or relative), and ``M._name`` where ``M``
    is a beltsync module the file imported (``from beltsync.sim import run``,
    ``import beltsync.sim.run as run``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    aliases: dict = {}          # local name -> the beltsync module it is bound to
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if _ours(alias.name) and "." in alias.name and alias.asname:
                    aliases[alias.asname] = alias.name
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node, module, is_package)
            if not _ours(base):
                continue
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if full in modules:
                    aliases[alias.asname or alias.name] = full
                elif _is_private(alias.name) and _resolve(base, modules) != module:
                    out.append((node.lineno, f"from {base} import {alias.name}"))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and _is_private(node.attr)
                and isinstance(node.value, ast.Name) and node.value.id in aliases
                and aliases[node.value.id] != module):
            out.append((node.lineno, f"{aliases[node.value.id]}.{node.attr}"))
    return sorted(set(out))


def test_no_module_uses_another_modules_private_names():
    """What two modules share is public API of the lower one (in its ``__all__``, with
    a docstring), never a ``_name`` reached across modules."""
    modules = all_modules()
    offending = [f"{path.relative_to(SRC)}:{line}: {what}"
                 for module, path in modules.items()
                 for line, what in private_uses(module, path, modules)]
    if offending:
        pytest.fail("private names used across modules:\n  " + "\n  ".join(offending),
                    pytrace=False)


def _module_level(path: Path):
    """``(imported: {name: beltsync module}, own: set of names defined, __all__)``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    imported, own, listed = {}, set(), []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("beltsync"):
            imported.update({alias.asname or alias.name: node.module
                             for alias in node.names})
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            own.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                for name in ast.walk(target):
                    if isinstance(name, ast.Name):
                        own.add(name.id)
                if isinstance(target, ast.Name) and target.id == "__all__":
                    listed = list(ast.literal_eval(node.value))
    own.discard("__all__")
    return imported, own, listed


#: Modules that still list in ``__all__`` names they import from another beltsync
#: module (issue 23: to go, callers importing from the defining module). The test fails
#: when an entry is no longer true, so that the list only shrinks.
KNOWN_RE_EXPORTS = {
    # base is where a block type is written: Signal, Parameter and the registration
    # call (beltsync.primitives.registry) at hand in one import
    "beltsync.primitives.base": {"Signal", "Parameter", "signal_labels", "register",
                                 "block_types", "get_type"},
}


def test_no_shim_modules():
    """No module (but a package's ``__init__``, the package's front door, and a
    ``__main__``) only re-exports: each defines something of its own, and lists in
    ``__all__`` only what it defines (beyond the shrinking KNOWN_RE_EXPORTS)."""
    offending = []
    for module, path in all_modules().items():
        if path.name in ("__init__.py", "__main__.py"):
            continue
        imported, own, listed = _module_level(path)
        where = path.relative_to(SRC)
        if imported and not own:
            offending.append(f"{where}: defines nothing, only imports (a shim)")
        re_exported = {name for name in listed if name in imported and name not in own}
        known = KNOWN_RE_EXPORTS.get(module, set())
        if re_exported - known:
            offending.append(f"{where}: __all__ re-exports "
                             f"{sorted(re_exported - known)} (import them from where "
                             "they are defined)")
        if known - re_exported:
            offending.append(f"{where}: no longer re-exports {sorted(known - re_exported)}"
                             ": remove it from KNOWN_RE_EXPORTS")
    if offending:
        pytest.fail("shims:\n  " + "\n  ".join(offending), pytrace=False)


def test_one_builder_of_python_control_interconnections():
    """``control.interconnect`` is called in one place,
    :func:`beltsync.diagram.build.build_interconnection`; every interconnection (nested,
    flat, with solved loops, broken for a loop transfer) is made through it."""
    calls = []
    for module, path in all_modules().items():
        tree = ast.parse(path.read_text(), filename=str(path))
        calls += [f"{module}:{node.lineno}" for node in ast.walk(tree)
                  if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                  and node.func.attr == "interconnect"]
    assert len(calls) == 1 and calls[0].startswith("beltsync.diagram.build:"), calls


# -- the checker itself, on made-up graphs -------------------------------------------
def test_cycle_finder_finds_a_cycle_and_ignores_a_chain():
    chain = {"a": [(1, "b")], "b": [(1, "c")], "c": []}
    assert _cycles(chain) == []
    looped = {"a": [(1, "b")], "b": [(1, "c")], "c": [(1, "a")], "d": [(1, "a")]}
    assert _cycles(looped) == [["a", "b", "c"]]


@pytest.mark.parametrize("module, layer", [
    ("beltsync.errors", "errors"), ("beltsync.numerics.roots", "numerics"),
    ("beltsync.primitives.base", "primitives"), ("beltsync.sim", "sim"),
    ("beltsync.bench", "sweep"), ("beltsync", "api"), ("beltsync.api", "api"),
    ("beltsync.cli", "cli"), ("beltsync.cli.simulate", "cli"),
    ("beltsync_assembly_line.capture.__main__", "cli"), ("beltsync.simulation", None),
    ("beltsync_assembly_line.blocks.arm", "application"),
    ("beltsync_assembly_line.paper.reproduce", "application"),
])
def test_layer_names(module, layer):
    found = layer_of(module)
    assert (found[1] if found else None) == layer


def test_imports_are_resolved_to_modules(tmp_path):
    modules = {"beltsync.sim": None, "beltsync.sim.run": None, "beltsync.errors": None,
               "beltsync.analysis": None, "beltsync.analysis.linear": None}
    source = tmp_path / "linear.py"
    source.write_text("from beltsync.sim.run import simulate\n"
                      "from beltsync import errors\n"
                      "def f():\n    import beltsync.sim\n    from . import linear\n"
                      "import numpy\n")
    found = imports_of("beltsync.analysis.linear", source, modules)
    # the relative import names this module itself: not an edge
    assert found == [(1, "beltsync.sim.run"), (2, "beltsync.errors"), (4, "beltsync.sim")]


def test_private_uses_are_found_and_own_names_are_not(tmp_path):
    modules = {"beltsync.sim": None, "beltsync.sim.run": None,
               "beltsync.sim.batch": None}
    source = tmp_path / "batch.py"
    source.write_text("from beltsync.sim.run import _settings, simulate, __doc__\n"
                      "from beltsync.sim import run\n"
                      "import beltsync.sim.run as r\n"
                      "from .run import _input_vector\n"
                      "from .batch import _own\n"
                      "x = run._steps + r._cache + run.simulate + self._mine\n")
    found = private_uses("beltsync.sim.batch", source, modules)
    assert found == [(1, "from beltsync.sim.run import _settings"),
                     (4, "from beltsync.sim.run import _input_vector"),
                     (6, "beltsync.sim.run._cache"), (6, "beltsync.sim.run._steps")]


def test_a_shim_is_found(tmp_path):
    shim = tmp_path / "solvers.py"
    shim.write_text('"""Old path."""\nfrom beltsync.numerics.registry import get_solver\n'
                    '__all__ = ["get_solver"]\n')
    imported, own, listed = _module_level(shim)
    assert imported == {"get_solver": "beltsync.numerics.registry"} and not own
    assert listed == ["get_solver"]


# -- one of each ---------------------------------------------------------------------
def classes_named(name: str) -> list[str]:
    """``module:line`` of every class `name` defined in the package."""
    return [f"{module}:{node.lineno}" for module, path in all_modules().items()
            for node in ast.walk(ast.parse(path.read_text(), filename=str(path)))
            if isinstance(node, ast.ClassDef) and node.name == name]


@pytest.mark.parametrize("name, where", [("Model", "beltsync.api.model"),
                                         ("Result", "beltsync.api.result")])
def test_one_model_and_one_result(name, where):
    """A newcomer meets one Model (:class:`beltsync.Model`, which holds the resolved
    tree, a :class:`beltsync.diagram.tree.Subsystem`) and one Result
    (:class:`beltsync.Result`, a :class:`beltsync.sim.results.Run` with its model);
    docs/develop.md, "One model, one result"."""
    found = classes_named(name)
    assert len(found) == 1 and found[0].startswith(where + ":"), found
