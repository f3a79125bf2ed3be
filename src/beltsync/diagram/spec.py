"""The structure of diagram and composite-block files, checked as they are read.

:func:`load_spec` turns a YAML file into a :class:`ModelSpec`: names, types, raw
parameter values, wires and the rest, each with its file and line. It checks the shape
of the file (which keys, of which kinds) but not the meaning (whether a port exists, or a
size fits): that is :mod:`beltsync.diagram.resolve`'s job, once block types are known.
The format is documented in ``docs/diagrams.md``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from beltsync.diagram.limits import (MAX_NAME_LENGTH, MAX_REFERENCE_LENGTH,
                                     MAX_TEXT_LENGTH, over)
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import DiagramError, brief

__all__ = ["PortRef", "BlockSpec", "WireSpec", "SolverSpec", "StopSpec", "LoopSpec",
           "ModelSpec", "load_spec", "spec_from_data", "parse_port_ref"]

#: A name: ASCII letters, digits and _, not starting with a digit. The patterns are
#: matched whole (``fullmatch``: a trailing newline is not part of a name) and shared
#: with the JSON Schema (:mod:`beltsync.diagram.schema`).
NAME_PATTERN = r"[A-Za-z_][A-Za-z0-9_]*"
_INDEX = r"(?:\[[ ]*(?P<start>[0-9]+)[ ]*(?::[ ]*(?P<stop>[0-9]+)[ ]*)?\])?"
#: A signal path: ``block.port``, ``path.to.block.port[i]`` or ``...[i:j]``.
REFERENCE_PATTERN = (rf"[ \t]*(?P<path>{NAME_PATTERN}(?:\.{NAME_PATTERN})*)\."
                     rf"(?P<port>{NAME_PATTERN}){_INDEX}[ \t]*")
#: A port of a block at the same level (wires, inputs, outputs): ``block.port[i:j]``.
LOCAL_REFERENCE_PATTERN = (rf"[ \t]*(?P<path>{NAME_PATTERN})\.(?P<port>{NAME_PATTERN})"
                           rf"{_INDEX}[ \t]*")
_NAME_RE = re.compile(NAME_PATTERN)
_REF_RE = re.compile(REFERENCE_PATTERN)
#: Names a parameter or a block may not take (the time of expressions).
RESERVED = ("t", "time")
_RESERVED = set(RESERVED)
DIAGRAM_KEYS = ("diagram", "description", "parameters", "blocks", "wires", "inputs",
                "outputs", "solver", "stop", "fail_on", "log", "seed", "algebraic_loops")
BLOCK_KEYS = ("block", "description", "parameters", "blocks", "wires", "inputs", "outputs",
              "enable", "trigger")
#: Keys of a composite's ``enable:`` and ``trigger:`` (enabled and triggered
#: subsystems, :mod:`beltsync.primitives.conditional`), with their allowed values.
CONDITION_KEYS = {"enable": {"states": ("held", "reset"), "outputs": ("held", "reset")},
                  "trigger": {"edge": ("rising", "falling", "either")}}
SOLVER_KEYS = ("method", "step", "stop_time", "rtol", "atol", "zero_crossing")
STOP_KEYS = ("signal", "below", "above", "after")
#: Keys of one entry of ``algebraic_loops:`` (see :mod:`beltsync.diagram.loops`).
LOOP_KEYS = ("signal", "tolerance", "max_iterations")


@dataclass(frozen=True)
class PortRef:
    """A reference to a port, or some of its elements: ``arm.theta[0]``.

    ``path`` is the block name (several names for a signal inside composites,
    ``manipulator.arm``), ``port`` the port name, ``start``/``stop`` the element range
    (``None`` for the whole port).
    """

    path: tuple[str, ...]
    port: str
    start: int | None = None
    stop: int | None = None
    text: str = ""
    line: int | None = None

    @property
    def block(self) -> str:
        return self.path[0]

    def __str__(self) -> str:
        return self.text or ".".join(self.path + (self.port,))


@dataclass(frozen=True)
class BlockSpec:
    """A block in a model: its name, its type and its raw parameter values."""

    name: str
    type: str
    params: dict
    line: int | None
    param_lines: dict
    description: str = ""


@dataclass(frozen=True)
class WireSpec:
    """A wire from an output (or some of its elements) to an input."""

    source: PortRef
    target: PortRef
    line: int | None


@dataclass(frozen=True)
class SolverSpec:
    """Solver settings: method name, step (s), stop time (s), tolerances (variable step)."""

    method: str = "ode5"
    step: Any = 1e-4
    stop_time: Any = 1.0
    rtol: Any = 1e-6
    atol: Any = 1e-9
    zero_crossing: Any = "on"
    lines: dict = field(default_factory=dict)


@dataclass(frozen=True)
class StopSpec:
    """Stop condition: end the run when `signal` goes below (or above) a threshold,
    once the time is past `after` (s)."""

    signal: PortRef
    threshold: Any
    direction: str            # "below" or "above"
    after: Any = 0.0
    line: int | None = None
    lines: dict = field(default_factory=dict)


@dataclass(frozen=True)
class LoopSpec:
    """An entry of ``algebraic_loops:``: the signals at which a loop is torn and the
    raw `tolerance` and `max_iterations` of its Newton solve (None: the defaults)."""

    signals: tuple            # of PortRef
    tolerance: Any = None
    max_iterations: Any = None
    line: int | None = None
    lines: dict = field(default_factory=dict)
    index: int = 0


@dataclass(frozen=True)
class ModelSpec:
    """A diagram (``kind == "diagram"``) or a composite block (``kind == "block"``)."""

    kind: str
    name: str
    file: str
    description: str
    parameters: dict           # name -> raw value, in order
    parameter_lines: dict
    blocks: dict               # name -> BlockSpec, in order
    wires: tuple
    inputs: dict               # name -> tuple of PortRef (fan-out)
    outputs: dict              # name -> PortRef
    solver: SolverSpec | None = None
    stop: StopSpec | None = None
    log: dict = field(default_factory=dict)      # name -> PortRef
    fail_on: tuple = ()                          # PortRefs of flags that end a run
    seed: Any = None
    lines: dict = field(default_factory=dict)
    algebraic_loops: tuple = ()                  # LoopSpecs of loops to solve
    conditions: dict = field(default_factory=dict)   # "enable"/"trigger" -> settings


def parse_port_ref(text: Any, *, file: str, line: int | None, field_name: str,
                   single_block: bool = True) -> PortRef:
    """Parse ``block.port``, ``block.port[i]`` or ``block.port[i:j]``.

    With ``single_block=False`` the block may be a path into composites
    (``manipulator.arm.theta``).
    """
    if not isinstance(text, str):
        raise DiagramError(f"expected a port like 'block.port', got {text!r}",
                           file=file, line=line, field=field_name)
    if len(text) > MAX_REFERENCE_LENGTH:
        raise over("length", len(text), MAX_REFERENCE_LENGTH, file=file, line=line,
                   field=field_name)
    match = _REF_RE.fullmatch(text)
    if not match:
        raise DiagramError(f"expected a port like 'block.port' or 'block.port[0:2]', "
                           f"got {text!r}", file=file, line=line, field=field_name)
    path = tuple(match["path"].split("."))
    if single_block and len(path) > 1:
        raise DiagramError(f"{text!r}: a wire joins ports of blocks at the same level "
                           "(write 'block.port')", file=file, line=line, field=field_name)
    start = int(match["start"]) if match["start"] is not None else None
    stop = int(match["stop"]) if match["stop"] is not None else (
        start + 1 if start is not None else None)
    if start is not None and stop <= start:
        raise DiagramError(f"{text!r}: empty element range", file=file, line=line,
                           field=field_name)
    return PortRef(path, match["port"], start, stop, text.strip(), line)


_SPEC_CACHE: dict = {}


def load_spec(path: str | Path, kind: str | None = None) -> ModelSpec:
    """Read and structurally check a diagram or composite-block file (cached per
    process by path, size and modification time: a batch of runs of one diagram reads
    each file once).

    Parameters
    ----------
    path : str or Path
        The YAML file.
    kind : {"diagram", "block"}, optional
        What the file must be; by default whatever its first key says.

    Raises
    ------
    DiagramError
        Naming the file, line and field of the first problem found.
    """
    try:
        stat = Path(path).stat()
        key = (str(path), kind, stat.st_mtime_ns, stat.st_size)
    except OSError:
        key = None
    if key is not None and key in _SPEC_CACHE:
        return _SPEC_CACHE[key]
    spec = _load_spec(path, kind)
    if key is not None:
        _SPEC_CACHE[key] = spec
    return spec


def _load_spec(path: str | Path, kind: str | None) -> ModelSpec:
    return spec_from_data(load_yaml(path), str(path), kind)


def spec_from_data(data, file: str, kind: str | None = None) -> ModelSpec:
    """Structurally check a diagram or composite block already read into memory.

    Parameters
    ----------
    data : LineDict
        The file's structure, as :func:`~beltsync.diagram.yamlio.load_yaml` reads it
        from YAML or :func:`~beltsync.diagram.yamlio.from_plain` makes it from a dict
        (without lines: errors then name the field only).
    file : str
        The file's name, or what errors call the source (``<dict>``, ``<string>``).
    kind : {"diagram", "block"}, optional
        What it must be; by default whatever its first key says.

    Raises
    ------
    DiagramError
        Naming the file, line (where known) and field of the first problem found.
    """
    if not isinstance(data, LineDict):
        in_memory = isinstance(data, LineList) and data.line is None   # from_plain's
        raise DiagramError("expected a mapping with 'diagram:' or 'block:' at the top",
                           file=file, line=None if in_memory else 1)
    if kind is None:
        kind = "block" if "block" in data and "diagram" not in data else "diagram"
    keys = DIAGRAM_KEYS if kind == "diagram" else BLOCK_KEYS
    if kind not in data:
        raise DiagramError(f"a {kind} file starts with '{kind}: NAME'", file=file,
                           line=data.line, field=kind)
    check_keys(data, keys, file, "")
    name = _name(data[kind], file, data.line_of(kind), kind)
    if kind == "block" and Path(file).stem != name:
        raise DiagramError(f"the block is called {name!r} but its file is "
                           f"{Path(file).name!r}; name the file {name}.yaml",
                           file=file, line=data.line_of(kind), field="block")
    parameters, parameter_lines = _parameters(data, file)
    blocks = _blocks(data, file)
    wires = _wires(data, file)
    inputs = _inputs(data, file)
    outputs = _refs_mapping(data, "outputs", file, single_block=True)
    spec = dict(kind=kind, name=name, file=file,
                description=_text(data, "description", file),
                parameters=parameters, parameter_lines=parameter_lines, blocks=blocks,
                wires=wires, inputs=inputs, outputs=outputs, lines=dict(data.lines))
    if kind == "block":
        spec.update(conditions=_conditions(data, file))
    if kind == "diagram":
        spec.update(solver=_solver(data, file), stop=_stop(data, file),
                    log=_log(data, file), fail_on=_fail_on(data, file),
                    seed=data.get("seed"), algebraic_loops=_algebraic_loops(data, file))
    return ModelSpec(**spec)


def check_keys(mapping: LineDict, allowed, file: str, where: str) -> None:
    """Refuse a key of `mapping` not in `allowed`, naming the closest allowed one: the
    one check of unknown keys for every file kind (diagrams, studies, sweeps, scenarios).

    Raises
    ------
    DiagramError
        ``FILE:LINE: WHEREKEY: unknown key 'KEY'; did you mean ...? (allowed: ...)``.
    """
    import difflib
    for key in mapping:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise DiagramError(f"unknown key {key!r}{hint} (allowed: {', '.join(allowed)})",
                               file=file, line=mapping.line_of(key),
                               field=f"{where}{key}")


def _name(value, file, line, field_name) -> str:
    if isinstance(value, bool):
        raise DiagramError(f"expected a name, got the boolean {str(value).lower()} (YAML "
                           "reads unquoted yes, no, on, off, true and false as booleans; "
                           "quote the name)", file=file, line=line, field=field_name)
    if isinstance(value, str) and len(value) > MAX_NAME_LENGTH:
        raise over("length", len(value), MAX_NAME_LENGTH, file=file, line=line,
                   field=field_name)
    if not isinstance(value, str) or not _NAME_RE.fullmatch(value):
        raise DiagramError(f"expected a name (letters, digits, _), got {value!r}",
                           file=file, line=line, field=field_name)
    return value


def _text(data, key, file, field_name: str | None = None) -> str:
    value = data.get(key, "")
    if value is None:
        return ""
    if not isinstance(value, str):
        raise DiagramError("expected text", file=file, line=data.line_of(key),
                           field=field_name or key)
    if len(value) > MAX_TEXT_LENGTH:
        raise over("length", len(value), MAX_TEXT_LENGTH, file=file,
                   line=data.line_of(key), field=field_name or key)
    return value


def _mapping(data: LineDict, key: str, file: str, field_name: str | None = None):
    value = data.get(key)
    if value is None:
        out = LineDict()
        out.line, out.lines = data.line_of(key), {}
        return out
    if not isinstance(value, LineDict):
        raise DiagramError(f"expected a mapping, got {type(value).__name__}",
                           file=file, line=data.line_of(key), field=field_name or key)
    return value


def _conditions(data, file) -> dict:
    """A composite's ``enable:`` and ``trigger:`` settings (each a mapping, possibly
    empty, of CONDITION_KEYS), with their defaults filled in and their line."""
    out = {}
    for key, allowed in CONDITION_KEYS.items():
        if key not in data:
            continue
        mapping = _mapping(data, key, file)
        check_keys(mapping, tuple(allowed), file, f"{key}.")
        settings = {"line": data.line_of(key)}
        for name, choices in allowed.items():
            value = mapping.get(name, choices[0])
            if value not in choices:
                raise DiagramError(f"expected {' or '.join(choices)}, got {brief(value)}",
                                   file=file, line=mapping.line_of(name) or data.line_of(key),
                                   field=f"{key}.{name}")
            settings[name] = value
        out[key] = settings
    return out


def _parameters(data, file):
    params = _mapping(data, "parameters", file)
    for key in params:
        _name(key, file, params.line_of(key), f"parameters.{key}")
        if key in _RESERVED:
            raise DiagramError(f"{key!r} is reserved", file=file, line=params.line_of(key),
                               field=f"parameters.{key}")
    return dict(params), dict(params.lines)


def _blocks(data, file) -> dict:
    blocks = _mapping(data, "blocks", file)
    if not blocks:
        raise DiagramError("a model needs at least one block", file=file,
                           line=blocks.line, field="blocks")
    out = {}
    for name, body in blocks.items():
        line = blocks.line_of(name)
        _name(name, file, line, f"blocks.{name}")
        if name in _RESERVED:
            raise DiagramError(f"{name!r} is reserved", file=file, line=line,
                               field=f"blocks.{name}")
        if not isinstance(body, LineDict):
            raise DiagramError("expected a mapping with 'type:' and the block's "
                               "parameters", file=file, line=line, field=f"blocks.{name}")
        if "type" not in body:
            raise DiagramError("missing 'type:' (a primitive block type or a composite "
                               "block's name)", file=file, line=line,
                               field=f"blocks.{name}.type")
        type_name = _name(body["type"], file, body.line_of("type"), f"blocks.{name}.type")
        params = {k: v for k, v in body.items() if k not in ("type", "description")}
        lines = {k: body.line_of(k) for k in params}
        for key in params:
            _name(key, file, lines[key], f"blocks.{name}.{key}")
        out[name] = BlockSpec(name, type_name, params, line, lines,
                              description=_text(body, "description", file,
                                                f"blocks.{name}.description"))
    return out


def _wires(data, file) -> tuple:
    wires = data.get("wires")
    if wires is None:
        return ()
    if not isinstance(wires, LineList):
        raise DiagramError("expected a list of wires like '- arm.theta -> sensor.u'",
                           file=file, line=data.line_of("wires"), field="wires")
    out = []
    for i, item in enumerate(wires):
        line = wires.line_of(i)
        where = f"wires[{i}]"
        if isinstance(item, str):
            parts = item.split("->")
            if len(parts) != 2:
                raise DiagramError(f"expected 'source.port -> target.port', got {item!r}",
                                   file=file, line=line, field=where)
            source, target = parts
        elif isinstance(item, LineDict) and set(item) == {"from", "to"}:
            source, target = item["from"], item["to"]
        else:
            raise DiagramError("expected 'source.port -> target.port' or a mapping with "
                               "'from:' and 'to:'", file=file, line=line, field=where)
        targets = target if isinstance(target, LineList) else [target]
        src = parse_port_ref(source, file=file, line=line, field_name=where)
        for tgt in targets:
            out.append(WireSpec(src, parse_port_ref(tgt, file=file, line=line,
                                                    field_name=where), line))
    return tuple(out)


def _inputs(data, file) -> dict:
    inputs = _mapping(data, "inputs", file)
    out = {}
    for name, value in inputs.items():
        line = inputs.line_of(name)
        _name(name, file, line, f"inputs.{name}")
        values = value if isinstance(value, LineList) else [value]
        if not values:
            raise DiagramError("an input must feed at least one port", file=file,
                               line=line, field=f"inputs.{name}")
        out[name] = tuple(parse_port_ref(v, file=file, line=line,
                                         field_name=f"inputs.{name}") for v in values)
    return out


def _refs_mapping(data, key, file, single_block) -> dict:
    mapping = _mapping(data, key, file)
    out = {}
    for name, value in mapping.items():
        line = mapping.line_of(name)
        _name(name, file, line, f"{key}.{name}")
        out[name] = parse_port_ref(value, file=file, line=line, field_name=f"{key}.{name}",
                                   single_block=single_block)
    return out


def _solver(data, file) -> SolverSpec:
    solver = _mapping(data, "solver", file)
    check_keys(solver, SOLVER_KEYS, file, "solver.")
    values = {k: solver[k] for k in SOLVER_KEYS if k in solver}
    if "method" in values and not isinstance(values["method"], str):
        raise DiagramError("expected a solver name such as ode5", file=file,
                           line=solver.line_of("method"), field="solver.method")
    return SolverSpec(**values, lines=dict(solver.lines))


def _stop(data, file) -> StopSpec | None:
    if data.get("stop") is None:
        return None
    stop = _mapping(data, "stop", file)
    check_keys(stop, STOP_KEYS, file, "stop.")
    line = data.line_of("stop")
    if "signal" not in stop:
        raise DiagramError("missing 'signal:' (the signal the condition watches)",
                           file=file, line=line, field="stop.signal")
    directions = [k for k in ("below", "above") if k in stop]
    if len(directions) != 1:
        raise DiagramError("give exactly one of 'below:' and 'above:'", file=file,
                           line=line, field="stop")
    signal = parse_port_ref(stop["signal"], file=file, line=stop.line_of("signal"),
                            field_name="stop.signal", single_block=False)
    return StopSpec(signal, stop[directions[0]], directions[0], stop.get("after", 0.0),
                    line, dict(stop.lines))


def _log(data, file) -> dict:
    log = data.get("log")
    if log is None:
        return {}
    if isinstance(log, LineList):
        out = {}
        for i, item in enumerate(log):
            ref = parse_port_ref(item, file=file, line=log.line_of(i),
                                 field_name=f"log[{i}]", single_block=False)
            out[str(ref)] = ref
        return out
    if isinstance(log, LineDict):
        out = {}
        for name, item in log.items():
            out[name] = parse_port_ref(item, file=file, line=log.line_of(name),
                                       field_name=f"log.{name}", single_block=False)
        return out
    raise DiagramError("expected a list of signals like 'arm.theta'", file=file,
                       line=data.line_of("log"), field="log")


def _fail_on(data, file) -> tuple:
    flags = data.get("fail_on")
    if flags is None:
        return ()
    if not isinstance(flags, LineList):
        raise DiagramError("expected a list of flag signals like 'guidance.no_solution'",
                           file=file, line=data.line_of("fail_on"), field="fail_on")
    return tuple(parse_port_ref(item, file=file, line=flags.line_of(i),
                                field_name=f"fail_on[{i}]", single_block=False)
                 for i, item in enumerate(flags))


def _algebraic_loops(data, file) -> tuple:
    """The entries of ``algebraic_loops:``: each a mapping with ``signal:`` (a signal
    path, or a list of them) and optional ``tolerance:`` and ``max_iterations:``."""
    loops = data.get("algebraic_loops")
    if loops is None:
        return ()
    if not isinstance(loops, LineList):
        raise DiagramError("expected a list of loops like '- signal: sum1.y'", file=file,
                           line=data.line_of("algebraic_loops"), field="algebraic_loops")
    out = []
    for i, item in enumerate(loops):
        where = f"algebraic_loops[{i}]"
        line = loops.line_of(i)
        if not isinstance(item, LineDict):
            raise DiagramError("expected a mapping with 'signal:' (the signal at which "
                               "the loop is torn)", file=file, line=line, field=where)
        check_keys(item, LOOP_KEYS, file, f"{where}.")
        if "signal" not in item:
            raise DiagramError("missing 'signal:' (the signal at which the loop is torn)",
                               file=file, line=line, field=f"{where}.signal")
        value = item["signal"]
        signal_line = item.line_of("signal")
        if isinstance(value, LineList):
            if not value:
                raise DiagramError("expected at least one signal", file=file,
                                   line=signal_line, field=f"{where}.signal")
            refs = tuple(parse_port_ref(v, file=file, line=value.line_of(k) or signal_line,
                                        field_name=f"{where}.signal[{k}]",
                                        single_block=False)
                         for k, v in enumerate(value))
        else:
            refs = (parse_port_ref(value, file=file, line=signal_line,
                                   field_name=f"{where}.signal", single_block=False),)
        out.append(LoopSpec(refs, item.get("tolerance"), item.get("max_iterations"), line,
                            dict(item.lines), i))
    return tuple(out)


def file_kind(path: str | Path) -> str | None:
    """What a YAML file of this project is, from its first key: ``"diagram"``,
    ``"block"``, ``"scenarios"``, ``"study"``, or None for anything else."""
    try:
        with open(path, encoding="utf-8") as handle:
            for line in handle:
                stripped = line.strip()
                if not stripped or stripped.startswith("#"):
                    continue
                key = stripped.split(":", 1)[0].strip()
                return key if key in ("diagram", "block", "scenarios", "study") else None
    except OSError:
        return None
    return None
