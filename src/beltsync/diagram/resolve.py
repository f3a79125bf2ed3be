"""From a checked file to a resolved model: types found, parameters evaluated, wires
checked element by element.

:func:`load_model` is the entry point: it reads a diagram, finds every block type (a
primitive, or a composite ``NAME.yaml`` on the library path), evaluates parameters with
the ``--set`` overrides, resolves composites recursively, and checks every wire: ports
exist, sizes agree, each input element is driven exactly once. The result is a tree of
:class:`Model` and :class:`Node` objects, which :mod:`beltsync.diagram.build` turns into
python-control systems and :mod:`beltsync.diagram.flatten` into one flat graph.

Library path for composite types, first match wins: the folder of the file that uses the
type, the folders given with ``library=`` (``--library``), those of ``BELTSYNC_LIBRARY``,
then beltsync's own ``blocks/`` folder (:func:`beltsync.resources.library_path`).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.expressions import CONSTANTS
from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.spec import BlockSpec, ModelSpec, PortRef, load_spec
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.primitives.base import Block, block_types, make_block

__all__ = ["Port", "Node", "Connection", "Model", "SignalPath", "Solver", "Stop",
           "load_model", "resolve_spec", "default_library", "split_overrides"]


def default_library() -> list[Path]:
    """The folders of ``BELTSYNC_LIBRARY``, then beltsync's own ``blocks/``."""
    from beltsync.resources import library_path
    return library_path()


@dataclass(frozen=True)
class Port:
    """A resolved port: size, unit and (outputs) the inputs it feeds through from."""

    name: str
    size: int
    unit: str = "-"
    description: str = ""
    feedthrough: frozenset = frozenset()


@dataclass
class Node:
    """A block of a model: a primitive (`block`) or a composite (`model`)."""

    name: str
    spec: BlockSpec
    file: str
    inputs: dict
    outputs: dict
    block: Block | None = None
    model: "Model | None" = None

    @property
    def is_composite(self) -> bool:
        return self.model is not None

    @property
    def type_name(self) -> str:
        return self.spec.type


@dataclass(frozen=True)
class Connection:
    """A checked wire: elements ``[source_start, source_stop)`` of an output drive
    elements ``[target_start, target_stop)`` of an input."""

    source: str
    source_port: str
    source_start: int
    source_stop: int
    target: str
    target_port: str
    target_start: int
    target_stop: int
    line: int | None = None
    source_size: int = 0
    target_size: int = 0

    def text(self) -> str:
        """``source.port[a:b] -> target.port[c:d]``, ranges shown only where they are
        not the whole port."""
        return (f"{self.source}.{_label(self.source_port, self.source_start, self.source_stop, self.source_size)}"
                f" -> {self.target}.{_label(self.target_port, self.target_start, self.target_stop, self.target_size)}")


def _label(port: str, start: int, stop: int, size: int) -> str:
    if start == 0 and stop == size:
        return port
    return f"{port}[{start}:{stop}]" if stop - start > 1 else f"{port}[{start}]"


@dataclass
class ExposedInput:
    """A model input and the ports it feeds."""

    port: Port
    targets: list            # of (node, port, start, stop)
    line: int | None = None


@dataclass
class ExposedOutput:
    """A model output and the port it shows."""

    port: Port
    node: str
    node_port: str
    start: int
    stop: int
    line: int | None = None


@dataclass(frozen=True)
class SignalPath:
    """A primitive's output (or some of its elements), found from a dotted path that
    may name a composite's exposed output."""

    leaf: str            # dotted path of the primitive
    port: str
    start: int
    stop: int
    text: str

    @property
    def size(self) -> int:
        return self.stop - self.start


@dataclass(frozen=True)
class Solver:
    """Evaluated solver settings: `method`, `step` (s), `stop_time` (s), tolerances."""

    method: str
    step: float
    stop_time: float
    rtol: float
    atol: float


@dataclass(frozen=True)
class Stop:
    """Evaluated stop condition: ``signal`` below (or above) ``threshold`` once
    ``t >= after``."""

    signal: SignalPath
    threshold: float
    direction: str
    after: float


#: Attribute under which :func:`beltsync.sim.run.simulate` keeps a model's flat layout
#: and compiled runner (built once per model, step and solver).
SIMULATION_CACHE = "_simulation_cache"


@dataclass
class Model:
    """A resolved diagram or composite block. Treat it as read-only: simulations keep
    what they build from it (see :data:`SIMULATION_CACHE`)."""

    spec: ModelSpec
    params: dict
    nodes: dict
    connections: list
    inputs: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)
    solver: Solver | None = None
    stop: Stop | None = None
    log: dict = field(default_factory=dict)       # label -> SignalPath
    fail_on: tuple = ()                           # SignalPaths of flags (> 0.5 ends a run)

    def __getstate__(self):
        """Pickle (and copy) the model's data, not what simulations cached on it."""
        state = dict(self.__dict__)
        state.pop(SIMULATION_CACHE, None)
        return state

    def signal(self, path: tuple, port: str, start=None, stop=None, text="") -> SignalPath:
        """The primitive output behind ``path.port`` (through composites' outputs).

        Raises
        ------
        KeyError
            With a message naming what is missing.
        """
        model, prefix = self, ()
        for i, name in enumerate(path[:-1]):
            if model is None or name not in model.nodes:
                raise KeyError(f"no block {'.'.join(path[:i + 1])!r}")
            model = model.nodes[name].model
            prefix += (name,)
            if model is None:
                raise KeyError(f"{'.'.join(prefix)!r} is a primitive, not a composite")
        name = path[-1]
        if name not in model.nodes:
            raise KeyError(f"no block {'.'.join(prefix + (name,))!r}")
        node = model.nodes[name]
        if port not in node.outputs:
            raise KeyError(f"block {'.'.join(prefix + (name,))!r} has no output {port!r} "
                           f"(outputs: {', '.join(node.outputs) or 'none'})")
        size = node.outputs[port].size
        start = 0 if start is None else start
        stop = size if stop is None else stop
        if stop > size:
            raise KeyError(f"{text or port}: the port has {size} elements")
        while node.is_composite:
            exposed = node.model.outputs[port]
            prefix += (name,)
            name, port = exposed.node, exposed.node_port
            start, stop = exposed.start + start, exposed.start + stop
            node = node.model.nodes[name]
        return SignalPath(".".join(prefix + (name,)), port, start, stop,
                          text or ".".join(path + (port,)))

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def file(self) -> str:
        return self.spec.file

    def find(self, path: tuple[str, ...]) -> Node:
        """The node at `path` (``("manipulator", "arm")``)."""
        model, node = self, None
        for i, name in enumerate(path):
            if model is None or name not in model.nodes:
                raise KeyError(".".join(path[:i + 1]))
            node = model.nodes[name]
            model = node.model
        return node

    def leaves(self, prefix: tuple = ()):
        """``(path, Block)`` of every primitive, depth first in file order."""
        for name, node in self.nodes.items():
            if node.is_composite:
                yield from node.model.leaves(prefix + (name,))
            else:
                yield prefix + (name,), node.block


def split_overrides(overrides: dict) -> tuple[dict, dict]:
    """Split ``{"a": v, "b.c": w, "b.d.e": z}`` into own names ``{"a": v}`` and per
    block ``{"b": {"c": w, "d.e": z}}``."""
    own, per_block = {}, {}
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if rest:
            per_block.setdefault(head, {})[rest] = value
        else:
            own[key] = value
    return own, per_block


def load_model(path: str | Path, overrides: dict | None = None,
               library: list | None = None) -> Model:
    """Read, resolve and check the diagram in `path`.

    Parameters
    ----------
    path : str or Path
        The diagram file.
    overrides : dict, optional
        ``{"manipulator.arm.m1": "12", "v_belt": "1.0"}``: raw values (strings are
        expressions, evaluated in the diagram's parameter scope) for diagram parameters
        (no dot), block parameters (``block.param``) or parameters deep inside composites.
    library : list of path, optional
        More folders to search for composite blocks.

    Raises
    ------
    DiagramError, ParameterError
        With the file, line and field of the first problem.
    """
    from beltsync.diagram.flatten import flatten
    spec = load_spec(path, kind="diagram")
    model = resolve_spec(spec, _raw_overrides(overrides or {}), library or [])
    flatten(model)  # the algebraic-loop check, port by port
    return model


@dataclass(frozen=True)
class _Raw:
    """An override from the command line, evaluated where it lands."""

    text: str


def _raw_overrides(overrides: dict) -> dict:
    return {key: value if not isinstance(value, str) else _Raw(value)
            for key, value in overrides.items()}


def resolve_spec(spec: ModelSpec, overrides: dict, library: list,
                 given: dict | None = None, given_lines: dict | None = None,
                 given_file: str | None = None, stack: tuple = (),
                 given_origins: dict | None = None, path: tuple = ()) -> Model:
    """Resolve `spec` (see :func:`load_model`); `given` are a composite's parameter
    values from its use site, `stack` the composite files being resolved.

    `given_origins` gives, for each name in `given`, ``(file, line, field)`` of the place
    its value was written (the use site, or further out when the use site only passes a
    parameter of its own on); `path` is the composite's place in the diagram
    (``("manipulator",)``), for naming ``--set`` fields.
    """
    own, per_block = split_overrides(overrides)
    params_spec = dict(spec.parameters)
    lines = dict(spec.parameter_lines)
    if spec.kind == "diagram" and spec.seed is not None:
        params_spec.setdefault("seed", spec.seed)
        lines.setdefault("seed", spec.lines.get("seed"))
    given = dict(given or {})
    given_lines = dict(given_lines or {})
    # Overrides of the model's own parameters are evaluated in order, each seeing the
    # parameters before it.
    scope = _evaluate_with_overrides(spec, params_spec, lines, given, given_lines,
                                     given_file, own, path)
    origins = _origins(spec, params_spec, lines, given, given_lines, given_file,
                       given_origins or {}, own, path)
    for name in per_block:
        if name not in spec.blocks:
            close = difflib.get_close_matches(name, list(spec.blocks), n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            key = ".".join(path + (name,))
            raise DiagramError(f"--set {key}...: no block or parameter {name!r}{hint}",
                               file=spec.file, field=key)
    nodes = {}
    for name, block_spec in spec.blocks.items():
        nodes[name] = _resolve_node(spec, block_spec, scope, per_block.get(name, {}),
                                    library, stack, origins, path)
    model = Model(spec=spec, params=scope, nodes=nodes, connections=[])
    _resolve_wires(model)
    _resolve_inputs(model)
    _resolve_outputs(model)
    _check_coverage(model)
    if spec.kind == "diagram":
        _resolve_run_settings(model)
    return model


def _number(raw, scope, file, line, field_name, *, positive=False, nonnegative=False):
    value = evaluate_raw(raw, scope, file=file, line=line, field=field_name, words=False)
    if isinstance(value, str) or getattr(value, "ndim", 0) != 0:
        raise DiagramError(f"expected a number, got {raw!r}", file=file, line=line,
                           field=field_name)
    value = float(value)
    if not value == value or value in (float("inf"), float("-inf")):
        raise DiagramError(f"expected a finite number, got {raw!r}", file=file, line=line,
                           field=field_name)
    if positive and value <= 0:
        raise DiagramError(f"must be positive, got {raw!r}", file=file, line=line,
                           field=field_name)
    if nonnegative and value < 0:
        raise DiagramError(f"must be non-negative, got {raw!r}", file=file, line=line,
                           field=field_name)
    return value


def _signal_path(model: Model, ref: PortRef, field_name: str) -> SignalPath:
    try:
        return model.signal(ref.path, ref.port, ref.start, ref.stop, str(ref))
    except KeyError as error:
        raise DiagramError(f"{ref}: {error.args[0]}", file=model.file, line=ref.line,
                           field=field_name) from None


def _resolve_run_settings(model: Model) -> None:
    """Evaluate and check the diagram's solver, stop condition and logged signals."""
    from beltsync.sim.solvers import get_solver
    spec, scope, file = model.spec, model.params, model.file
    solver_spec = spec.solver
    lines = solver_spec.lines
    try:
        method, _ = get_solver(solver_spec.method)
    except BeltsyncError as error:
        raise DiagramError(error.message, file=file, line=lines.get("method"),
                           field="solver.method") from None
    step = _number(solver_spec.step, scope, file, lines.get("step"), "solver.step",
                   positive=True)
    stop_time = _number(solver_spec.stop_time, scope, file, lines.get("stop_time"),
                        "solver.stop_time", positive=True)
    rtol = _number(solver_spec.rtol, scope, file, lines.get("rtol"), "solver.rtol",
                   positive=True)
    atol = _number(solver_spec.atol, scope, file, lines.get("atol"), "solver.atol",
                   positive=True)
    model.solver = Solver(method, step, stop_time, rtol, atol)
    if spec.stop is not None:
        stop = spec.stop
        signal = _signal_path(model, stop.signal, "stop.signal")
        if signal.size != 1:
            raise DiagramError(f"{stop.signal}: the stop condition watches one element; "
                               f"this signal has {signal.size} (select one, as "
                               f"{stop.signal}[0])", file=file, line=stop.signal.line,
                               field="stop.signal")
        threshold = _number(getattr(stop, "threshold"), scope, file,
                            stop.lines.get(stop.direction), f"stop.{stop.direction}")
        after = _number(stop.after, scope, file, stop.lines.get("after"), "stop.after",
                        nonnegative=True)
        model.stop = Stop(signal, threshold, stop.direction, after)
    for label, ref in spec.log.items():
        model.log[label] = _signal_path(model, ref, f"log.{label}")
    model.fail_on = tuple(_signal_path(model, ref, f"fail_on[{i}]")
                          for i, ref in enumerate(spec.fail_on))


def _is_word_default(params_spec: dict, name: str) -> bool:
    """Whether the default of parameter `name` is a bare word (a choice such as
    ``friction: paper``) rather than a number or an expression."""
    raw = params_spec.get(name)
    if not isinstance(raw, str) or not _WORD.match(raw.strip()):
        return False
    text = raw.strip()
    earlier = list(params_spec)[:list(params_spec).index(name)]
    if text in earlier:                # the value of an earlier parameter
        return _is_word_default(params_spec, text)
    return text not in CONSTANTS


_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _origins(spec, params_spec, lines, given, given_lines, given_file, given_origins,
             own, path) -> dict:
    """``(file, line, field)`` where the value of each of the model's parameters was
    written: ``--set``, the composite's use site (or further out), or its own default."""
    origins = {}
    for name in params_spec:
        if name in own:
            origins[name] = ("--set", None, ".".join(path + (name,)))
        elif name in given:
            origins[name] = given_origins.get(name, (given_file or spec.file,
                                                     given_lines.get(name), name))
        else:
            origins[name] = (spec.file, lines.get(name), f"parameters.{name}")
    return origins


def _evaluate_with_overrides(spec, params_spec, lines, given, given_lines, given_file,
                             own, path=()) -> dict:
    unknown = [k for k in own if k not in params_spec]
    if unknown:
        known = ", ".join(params_spec) or "none"
        key = ".".join(path + (unknown[0],))
        raise DiagramError(f"--set {key}: the {spec.kind} has no parameter "
                           f"{unknown[0]!r} (parameters: {known}; a block parameter is "
                           "set as block.param)", file=spec.file, field=key)
    scope: dict = {}
    for name, raw in params_spec.items():
        if name in own:
            value = own[name]
            # a bare word stands for itself only where the default is a word too, so
            # that a misspelt name is reported here and not deep inside the model
            scope[name] = evaluate_raw(value.text if isinstance(value, _Raw) else value,
                                       scope, file="--set", line=None,
                                       field=".".join(path + (name,)),
                                       words=_is_word_default(params_spec, name))
        elif name in given:
            scope[name] = given[name]
        else:
            scope[name] = evaluate_raw(raw, scope, file=spec.file, line=lines.get(name),
                                       field=f"parameters.{name}")
    extra = [k for k in given if k not in params_spec]
    if extra:
        close = difflib.get_close_matches(extra[0], list(params_spec), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        known = ", ".join(params_spec) or "none"
        raise DiagramError(f"composite block {spec.name!r} has no parameter {extra[0]!r}"
                           f"{hint} (parameters: {known})", file=given_file or spec.file,
                           line=given_lines.get(extra[0]), field=extra[0])
    return scope


def _resolve_node(spec: ModelSpec, block_spec: BlockSpec, scope: dict, overrides: dict,
                  library: list, stack: tuple, origins: dict | None = None,
                  path: tuple = ()) -> Node:
    field_prefix = f"blocks.{block_spec.name}"
    types = block_types()
    if block_spec.type in types:
        kind = types[block_spec.type]
        domains = {p.name: p.domain for p in kind.params}
        values = {}
        for key, raw in block_spec.params.items():
            values[key] = evaluate_raw(raw, scope, file=spec.file,
                                       line=block_spec.param_lines.get(key),
                                       field=f"{field_prefix}.{key}", words=False,
                                       text=domains.get(key) in ("choice", "text"))
        for key, raw in overrides.items():
            if "." in key:
                full = ".".join(path + (block_spec.name, key))
                raise DiagramError(f"--set {full}: {block_spec.name!r} is "
                                   f"a primitive ({block_spec.type}); set "
                                   f"{block_spec.name}.PARAM", file="--set", field=full)
            text = raw.text if isinstance(raw, _Raw) else raw
            values[key] = evaluate_raw(text, scope, file="--set", line=None,
                                       field=".".join(path + (block_spec.name, key)),
                                       words=False,
                                       text=domains.get(key) in ("choice", "text"))
        try:
            block = make_block(kind, block_spec.name, values)
        except BeltsyncError as error:
            key = _param_in_message(error.message, values)
            line = block_spec.param_lines.get(key, block_spec.line)
            message = _one_line(error.message)
            if key in overrides:
                raise DiagramError(message, file="--set",
                                   field=".".join(path + (block_spec.name, key))) from None
            raw = block_spec.params.get(key)
            origin = _outside_origin(raw, origins or {}, spec.file)
            if origin is not None:
                # the value was written outside this composite: point there
                file, origin_line, origin_field = origin
                raise DiagramError(f"{message} (passed in as parameter {raw.strip()!r} "
                                   f"of composite {spec.name!r}, used at "
                                   f"{spec.file}:{line})", file=file, line=origin_line,
                                   field=origin_field) from None
            raise DiagramError(message, file=spec.file, line=line,
                               field=f"{field_prefix}.{key}" if key else field_prefix) \
                from None
        inputs = {s.name: Port(s.name, s.size, s.unit, s.description) for s in block.inputs}
        outputs = {s.name: Port(s.name, s.size, s.unit, s.description,
                                frozenset(s.feedthrough)) for s in block.outputs}
        return Node(block_spec.name, block_spec, spec.file, inputs, outputs, block=block)
    composite_path = _find_composite(block_spec.type, spec.file, library)
    if composite_path is None:
        names = list(types) + _composite_names(spec.file, library)
        close = difflib.get_close_matches(block_spec.type, names, n=3, cutoff=0.5)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise DiagramError(f"unknown block type {block_spec.type!r}{hint} (neither a "
                           f"primitive nor a {block_spec.type}.yaml on the library path)",
                           file=spec.file, line=block_spec.line, field=f"{field_prefix}.type")
    key = str(composite_path.resolve())
    if key in stack:
        chain = " -> ".join(Path(s).stem for s in stack + (key,))
        raise DiagramError(f"composite block includes itself: {chain}", file=spec.file,
                           line=block_spec.line, field=f"{field_prefix}.type")
    inner_spec = load_spec(composite_path, kind="block")
    given, given_origins = {}, {}
    for name, raw in block_spec.params.items():
        # A bare word naming nothing here stands for itself only where the composite's
        # default is a word (a choice passed down); else it is a misspelt name.
        given[name] = evaluate_raw(raw, scope, file=spec.file,
                                   line=block_spec.param_lines.get(name),
                                   field=f"{field_prefix}.{name}",
                                   words=_is_word_default(inner_spec.parameters, name))
        given_origins[name] = _outside_origin(raw, origins or {}, spec.file) or (
            spec.file, block_spec.param_lines.get(name), f"{field_prefix}.{name}")
        if (isinstance(given[name], str) and name in inner_spec.parameters
                and not _is_word_default(inner_spec.parameters, name)):
            # a word (a choice, from a parameter of this model) where the composite
            # expects a number: report it where the word was written
            where = (origins or {}).get(raw.strip()) if isinstance(raw, str) else None
            file, line, field_name = where or given_origins[name]
            raise DiagramError(f"{given[name]!r} is a word, but parameter {name!r} of "
                               f"composite {inner_spec.name!r} takes a value like its "
                               f"default {inner_spec.parameters[name]!r}", file=file,
                               line=line, field=field_name)
    inner = resolve_spec(inner_spec, overrides, library, given=given,
                         given_lines=block_spec.param_lines, given_file=spec.file,
                         stack=stack + (key,), given_origins=given_origins,
                         path=path + (block_spec.name,))
    inputs = {name: e.port for name, e in inner.inputs.items()}
    outputs = {name: e.port for name, e in inner.outputs.items()}
    return Node(block_spec.name, block_spec, spec.file, inputs, outputs, model=inner)


def _one_line(message: str) -> str:
    """`message` on one line (numpy prints matrices over several)."""
    return re.sub(r"\s*\n\s*", " ", message).strip()


def _outside_origin(raw, origins: dict, file: str):
    """``(file, line, field)`` where the value of `raw` was written, if `raw` is just
    the name of a parameter whose value came from outside `file`; else None."""
    if not isinstance(raw, str):
        return None
    origin = origins.get(raw.strip())
    if origin is None or origin[0] == file:
        return None
    return origin


def _param_in_message(message: str, values: dict) -> str | None:
    import re
    match = re.search(r"parameter '([A-Za-z_0-9]+)'", message)
    return match.group(1) if match else None


def _find_composite(type_name: str, file: str, library: list) -> Path | None:
    for folder in [Path(file).parent, *map(Path, library), *default_library()]:
        candidate = folder / f"{type_name}.yaml"
        if candidate.is_file():
            return candidate
    return None


def _composite_names(file: str, library: list) -> list[str]:
    names = []
    for folder in [Path(file).parent, *map(Path, library), *default_library()]:
        if folder.is_dir():
            names += [p.stem for p in folder.glob("*.yaml")]
    return names


def _port(model: Model, ref: PortRef, direction: str, field_name: str) -> tuple:
    """``(node, Port, start, stop)`` for `ref`, checked."""
    spec = model.spec
    if ref.block not in model.nodes:
        close = difflib.get_close_matches(ref.block, list(model.nodes), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise DiagramError(f"{ref}: no block {ref.block!r}{hint}", file=spec.file,
                           line=ref.line, field=field_name)
    node = model.nodes[ref.block]
    ports = node.outputs if direction == "output" else node.inputs
    other = node.inputs if direction == "output" else node.outputs
    if ref.port not in ports:
        if ref.port in other:
            what = "an input" if direction == "output" else "an output"
            raise DiagramError(f"{ref}: {ref.port!r} is {what} of {ref.block!r}; expected "
                               f"{'an output' if direction == 'output' else 'an input'} "
                               f"({', '.join(ports) or 'none'})",
                               file=spec.file, line=ref.line, field=field_name)
        close = difflib.get_close_matches(ref.port, list(ports), n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise DiagramError(f"{ref}: block {ref.block!r} ({node.type_name}) has no {direction} "
                           f"{ref.port!r}{hint} ({direction}s: {', '.join(ports) or 'none'})",
                           file=spec.file, line=ref.line, field=field_name)
    port = ports[ref.port]
    start = 0 if ref.start is None else ref.start
    stop = port.size if ref.stop is None else ref.stop
    if stop > port.size:
        raise DiagramError(f"{ref}: {ref.block}.{ref.port} has {port.size} element"
                           f"{'s' if port.size != 1 else ''} (indices 0 to {port.size - 1})",
                           file=spec.file, line=ref.line, field=field_name)
    return node, port, start, stop


def _resolve_wires(model: Model) -> None:
    for i, wire in enumerate(model.spec.wires):
        where = f"wires[{i}]"
        src, src_port, s0, s1 = _port(model, wire.source, "output", where)
        dst, dst_port, t0, t1 = _port(model, wire.target, "input", where)
        if s1 - s0 != t1 - t0:
            raise DiagramError(f"{wire.source} -> {wire.target}: sizes differ ({s1 - s0} "
                               f"element{'s' if s1 - s0 != 1 else ''} to {t1 - t0})",
                               file=model.file, line=wire.line, field=where)
        model.connections.append(Connection(src.name, src_port.name, s0, s1, dst.name,
                                            dst_port.name, t0, t1, wire.line,
                                            src_port.size, dst_port.size))


def _resolve_inputs(model: Model) -> None:
    for name, refs in model.spec.inputs.items():
        targets, size, unit = [], None, "-"
        for ref in refs:
            node, port, start, stop = _port(model, ref, "input", f"inputs.{name}")
            if size is not None and stop - start != size:
                raise DiagramError(f"input {name!r} feeds ports of different sizes "
                                   f"({size} and {stop - start})", file=model.file,
                                   line=ref.line, field=f"inputs.{name}")
            size, unit = stop - start, port.unit
            targets.append((node.name, port.name, start, stop))
        model.inputs[name] = ExposedInput(Port(name, size, unit), targets, refs[0].line)


def _resolve_outputs(model: Model) -> None:
    for name, ref in model.spec.outputs.items():
        node, port, start, stop = _port(model, ref, "output", f"outputs.{name}")
        model.outputs[name] = ExposedOutput(Port(name, stop - start, port.unit,
                                                 port.description),
                                            node.name, port.name, start, stop, ref.line)
    feedthrough = _composite_feedthrough(model)
    for name, exposed in model.outputs.items():
        exposed.port = Port(name, exposed.port.size, exposed.port.unit,
                            exposed.port.description, frozenset(feedthrough[name]))


def _composite_feedthrough(model: Model) -> dict:
    """For each exposed output, the exposed inputs with a direct path to it."""
    drivers: dict = {}
    for c in model.connections:
        drivers.setdefault((c.target, c.target_port), set()).add((c.source, c.source_port))
    fed_by_input: dict = {}
    for name, exposed in model.inputs.items():
        for node, port, _, _ in exposed.targets:
            fed_by_input.setdefault((node, port), set()).add(name)
    out = {}
    for name, exposed in model.outputs.items():
        found, seen = set(), set()
        stack = [(exposed.node, exposed.node_port)]
        while stack:
            node_name, out_port = stack.pop()
            if (node_name, out_port) in seen:
                continue
            seen.add((node_name, out_port))
            node = model.nodes[node_name]
            for in_port in node.outputs[out_port].feedthrough:
                found |= fed_by_input.get((node_name, in_port), set())
                stack.extend(drivers.get((node_name, in_port), ()))
        out[name] = found
    return out


def _check_coverage(model: Model) -> None:
    driven: dict = {}
    for c in model.connections:
        for k in range(c.target_start, c.target_stop):
            driven.setdefault((c.target, c.target_port, k), []).append(
                (c.line, f"{c.source}.{c.source_port}"))
    for name, exposed in model.inputs.items():
        for node, port, start, stop in exposed.targets:
            for k in range(start, stop):
                driven.setdefault((node, port, k), []).append((exposed.line,
                                                               f"input {name!r}"))
    for node in model.nodes.values():
        for port in node.inputs.values():
            for k in range(port.size):
                label = f"{node.name}.{port.name}" + (f"[{k}]" if port.size > 1 else "")
                sources = driven.get((node.name, port.name, k), [])
                if len(sources) > 1:
                    (line1, src1), (line2, src2) = sources[0], sources[1]
                    raise DiagramError(f"{label} is wired twice: from {src1} (line {line1}) "
                                       f"and from {src2}", file=model.file, line=line2,
                                       field="wires")
                if not sources:
                    raise DiagramError(f"{label} is not wired (every input needs a source; "
                                       f"expose it under 'inputs:' or wire it)",
                                       file=model.file, line=node.spec.line,
                                       field=f"blocks.{node.name}")
