"""From a checked file to a resolved model: types found, parameters evaluated, wires
checked element by element.

:func:`load_model` is the entry point: it reads a diagram, finds every block type (a
primitive, or a composite ``NAME.yaml`` on the library path), evaluates parameters with
the ``--set`` overrides, resolves composites recursively, and checks every wire: ports
exist, sizes agree, each input element is driven exactly once. The result is a tree of
:class:`Subsystem` and :class:`Node` objects, which :mod:`beltsync.diagram.build` turns into
python-control systems and :mod:`beltsync.diagram.flatten` into one flat graph.

Library path for composite types, first match wins: the folder of the file that uses the
type, the folders given with ``library=`` (``--library``), those of ``BELTSYNC_LIBRARY``,
then beltsync's own ``blocks/`` folder (:func:`beltsync.resources.library_path`).

The pieces live in modules of their own: :mod:`~beltsync.diagram.tree` (the resolved
data classes), :mod:`~beltsync.diagram.scopes` (parameters and
overrides), :mod:`~beltsync.diagram.wiring` (wires, exposed ports, coverage) and
:mod:`~beltsync.diagram.settings` (solver, stop, log, flags).
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path

from beltsync.diagram.datafiles import FilePlaces, allowed_folders
from beltsync.diagram.flatten import flatten
from beltsync.diagram.loops import resolve_loops
from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.scopes import (Raw, evaluate_with_overrides, is_word_default,
                                     origins_of, outside_origin, raw_overrides,
                                     split_overrides)
from beltsync.diagram.settings import check_seed, resolve_run_settings
from beltsync.diagram.sizes import Tally, check_block, check_values
from beltsync.diagram.spec import BlockSpec, ModelSpec, load_spec, spec_from_data
from beltsync.diagram.tree import Node, Port, Subsystem
from beltsync.diagram.conditions import expose_gates, gate_nodes
from beltsync.diagram.wiring import (check_coverage, resolve_inputs, resolve_outputs,
                                     resolve_wires)
from beltsync.diagram.yamlio import LineDict, LineList, from_plain
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.primitives.base import block_types, make_block
from beltsync.primitives.callables import allowed
from beltsync.resources import library_path, user_library

#: Parameter domains whose values are text (a string is taken as written unless it
#: names a parameter in scope).
TEXT_DOMAINS = ("choice", "text", "file", "callable")

__all__ = ["load_model", "load_model_data", "resolve_spec", "default_library"]


def default_library() -> list[Path]:
    """The folders of ``BELTSYNC_LIBRARY``, then beltsync's own ``blocks/``."""
    return library_path()


def load_model(path: str | Path, overrides: dict | None = None,
               library: list | None = None, folder: str | Path | None = None,
               allow_paths: list | None = None, allow_python: bool = False) -> Subsystem:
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
    folder : path, optional
        The folder relative file names written in `path` (``file`` parameters, as
        ``from_data``'s) are taken from; by default the folder of `path`. (The API
        gives the working folder for a diagram given as text.) Those written in a
        composite's file are always taken from that file's folder.
    allow_paths : list of path, optional
        Folders data files may be in besides the folder of the file naming them
        (``--allow-path``; :mod:`beltsync.diagram.datafiles`).
    allow_python : bool
        Whether the diagram may name Python functions to import (``module:function``
        parameters of ``python_function`` blocks); refused otherwise, so that loading
        a diagram never runs code by itself (:mod:`beltsync.primitives.callables`).

    Raises
    ------
    DiagramError, ParameterError
        With the file, line and field of the first problem.
    """
    user_library(library)  # each an existing folder, or --library: DIR: ...
    return _resolved(load_spec(path, kind="diagram"), overrides, library, folder,
                     allow_paths, allow_python)


def load_model_data(data, file: str = "<dict>", overrides: dict | None = None,
                    library: list | None = None, folder: str | Path | None = None,
                    allow_paths: list | None = None, allow_python: bool = False) -> Subsystem:
    """Resolve and check a diagram already in memory: no file is read or written.

    Parameters
    ----------
    data : dict or LineDict
        The diagram's structure: a plain dict (as a program or
        :meth:`beltsync.Diagram.to_dict` makes it; errors then name the field path,
        ``<dict>: blocks.plant.type: ...``) or YAML text read by
        :func:`~beltsync.diagram.yamlio.load_yaml` (errors name its lines).
    file : str
        What errors call the source (``<dict>``, ``<string>``).
    overrides, library, folder, allow_paths, allow_python
        As :func:`load_model`; composite blocks are found in the `library` folders
        (there is no file whose folder comes first), relative file names from `folder`
        (by default the working folder).
    """
    user_library(library)
    if not isinstance(data, (LineDict, LineList)):
        data = from_plain(data, file)
    spec = spec_from_data(data, file, kind="diagram")
    return _resolved(spec, overrides, library, Path.cwd() if folder is None else folder,
                     allow_paths, allow_python)


def _resolved(spec: ModelSpec, overrides: dict | None, library: list | None,
              folder: str | Path | None, allow_paths: list | None,
              allow_python: bool = False) -> Subsystem:
    """The model of a diagram's `spec`, checked (:func:`load_model`)."""
    places = FilePlaces({spec.file: Path(folder).resolve()} if folder is not None else {},
                        allowed_folders(allow_paths))
    with allowed(allow_python):
        model = resolve_spec(spec, raw_overrides(overrides or {}), library or [],
                             places=places)
    # the algebraic-loop check, port by port; the flat graph is kept for every engine
    # and analysis (computed once per load)
    model.flat = flatten(model)
    return model


def resolve_spec(spec: ModelSpec, overrides: dict, library: list,
                 given: dict | None = None, given_lines: dict | None = None,
                 given_file: str | None = None, stack: tuple = (),
                 given_origins: dict | None = None, path: tuple = (),
                 tally: Tally | None = None, places: FilePlaces | None = None) -> Subsystem:
    """Resolve `spec` (see :func:`load_model`); `given` are a composite's parameter
    values from its use site, `stack` the composite files being resolved, `tally` the
    running totals of the whole model (checked against the limits as blocks are made).

    `given_origins` gives, for each name in `given`, ``(file, line, field)`` of the place
    its value was written (the use site, or further out when the use site only passes a
    parameter of its own on); `path` is the composite's place in the diagram
    (``("manipulator",)``), for naming ``--set`` fields. `places` says where relative
    file names are taken from and which folders files may be in
    (:class:`~beltsync.diagram.datafiles.FilePlaces`).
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
    scope = evaluate_with_overrides(spec, params_spec, lines, given, given_lines,
                                     given_file, own, path)
    origins = origins_of(spec, params_spec, lines, given, given_lines, given_file,
                       given_origins or {}, own, path)
    if spec.kind == "diagram" and "seed" in scope:
        where = (("--set", None, "seed") if "seed" in own else
                 (spec.file, lines.get("seed"),
                  "parameters.seed" if "seed" in spec.parameters else "seed"))
        check_seed(scope["seed"], file=where[0], line=where[1], field=where[2])
    tally = tally if tally is not None else Tally()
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
                                    library, stack, origins, path, tally, places)
    if spec.conditions:
        nodes = gate_nodes(spec, nodes)
    model = Subsystem(spec=spec, params=scope, nodes=nodes, connections=[])
    resolve_wires(model)
    resolve_inputs(model)
    if spec.conditions:
        expose_gates(model)
    resolve_outputs(model)
    check_coverage(model)
    if spec.kind == "diagram":
        resolve_run_settings(model)
        model.algebraic_loops = resolve_loops(model)
    return model


def _resolve_node(spec: ModelSpec, block_spec: BlockSpec, scope: dict, overrides: dict,
                  library: list, stack: tuple, origins: dict | None = None,
                  path: tuple = (), tally: Tally | None = None,
                  places: FilePlaces | None = None) -> Node:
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
                                       text=domains.get(key) in TEXT_DOMAINS)
            if domains.get(key) == "file":
                values[key] = _file_from(values[key], raw, spec.file, origins, places,
                                         line=block_spec.param_lines.get(key),
                                         field=f"{field_prefix}.{key}")
        for key, raw in overrides.items():
            if "." in key:
                full = ".".join(path + (block_spec.name, key))
                raise DiagramError(f"--set {full}: {block_spec.name!r} is "
                                   f"a primitive ({block_spec.type}); set "
                                   f"{block_spec.name}.PARAM", file="--set", field=full)
            text = raw.text if isinstance(raw, Raw) else raw
            values[key] = evaluate_raw(text, scope, file="--set", line=None,
                                       field=".".join(path + (block_spec.name, key)),
                                       words=False,
                                       text=domains.get(key) in TEXT_DOMAINS)
            if domains.get(key) == "file" and isinstance(values[key], str) and values[key]:
                values[key] = (places or FilePlaces()).place(
                    values[key], "--set", file="--set", line=None,
                    field=".".join(path + (block_spec.name, key)))
        try:
            check_values(kind, values)
            block = make_block(kind, block_spec.name, values)
            check_block(block)
        except BeltsyncError as error:
            key = _param_in_message(error.message, values)
            line = block_spec.param_lines.get(key, block_spec.line)
            message = _one_line(error.message)
            if key in overrides:
                raise DiagramError(message, file="--set",
                                   field=".".join(path + (block_spec.name, key))) from None
            raw = block_spec.params.get(key)
            origin = outside_origin(raw, origins or {}, spec.file)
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
        if tally is not None:
            tally.add(block, file=spec.file, line=block_spec.line, field=field_prefix)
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
                                   words=is_word_default(inner_spec.parameters, name))
        given_origins[name] = outside_origin(raw, origins or {}, spec.file) or (
            spec.file, block_spec.param_lines.get(name), f"{field_prefix}.{name}")
        if (isinstance(given[name], str) and name in inner_spec.parameters
                and not is_word_default(inner_spec.parameters, name)):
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
                         path=path + (block_spec.name,), tally=tally,
                         places=places)
    inputs = {name: e.port for name, e in inner.inputs.items()}
    outputs = {name: e.port for name, e in inner.outputs.items()}
    return Node(block_spec.name, block_spec, spec.file, inputs, outputs, model=inner)


def _file_from(value, raw, file: str, origins: dict | None, places: FilePlaces | None,
               *, line: int | None, field: str):
    """A ``file`` parameter's `value` as written by `raw` in `file`: a name taken from
    the folder of the file where it was written (`file`, or the file further out that
    passed it in as a composite's parameter; ``--set``: the current folder), as the
    composite blocks a file uses are found from its folder first, and kept inside it or
    an allowed folder (:meth:`FilePlaces.place`). Other values go to the block's own
    checks unchanged."""
    if not isinstance(value, str) or not value:
        return value
    origin = outside_origin(raw, origins or {}, file)
    written_in, at = (origin[0], origin) if origin is not None else (file, None)
    file_, line_, field_ = at if at is not None else (file, line, field)
    return (places or FilePlaces()).place(value, written_in, file=file_, line=line_,
                                          field=field_)


def _one_line(message: str) -> str:
    """`message` on one line (numpy prints matrices over several)."""
    return re.sub(r"\s*\n\s*", " ", message).strip()


def _param_in_message(message: str, values: dict) -> str | None:
    match = re.search(r"parameter '([A-Za-z_0-9]+)'", message)
    return match.group(1) if match else None


def _own_folder(file: str) -> list[Path]:
    """The folder of `file`, searched first for the composites it uses; none for a
    diagram given in memory (``<dict>``, ``<string>``: the API lists the working folder
    in `library` instead)."""
    return [] if file.startswith("<") and file.endswith(">") else [Path(file).parent]


def _find_composite(type_name: str, file: str, library: list) -> Path | None:
    for folder in [*_own_folder(file), *map(Path, library), *default_library()]:
        candidate = folder / f"{type_name}.yaml"
        if candidate.is_file():
            return candidate
    return None


def _composite_names(file: str, library: list) -> list[str]:
    names = []
    for folder in [*_own_folder(file), *map(Path, library), *default_library()]:
        if folder.is_dir():
            names += [p.stem for p in folder.glob("*.yaml")]
    return names
