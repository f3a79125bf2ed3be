"""Study files: which diagrams a report runs, with which overrides, and what it shows.

A study file (YAML; paths relative to the file)::

    study: dc_motor_study                 # name (required): an identifier, used for
                                          # the report's file, reports/NAME.pdf
    title: DC motor speed loop            # the report's title (required)
    description: >                        # optional: the report's opening paragraph
      ...
    runs:                                 # simulations (optional)
      - name: nominal                     # unique, shown in tables and legends
        diagram: ../diagrams/examples/dc_motor.yaml
        set: {v_max: 24}                  # overrides, as `beltsync simulate --set`
        description: ...                  # optional
        engine: compiled                  # optional: compiled (default), python, reference
    step:                                 # linear analyses, as `beltsync step` (optional)
      - {name: ..., diagram: ..., set: {...}, output: theta_dot,
         figures: [7, 8],                 # optional: a paper's figure number per input
         break: arm.theta_dot[0]}         # optional: a loop for the 'bode' section
    choices:                              # modelling choices (optional)
      - choice: Catch tolerance
        param: catch_tolerance            # read from the diagram; or `value: text`
        why: ...
    units: {speed: rad/s}                 # units of logged signals, for figures
    include: [diagram, parameters, signals, metrics]
    sweep: {...}                          # optional: read by the sweep command, passed
                                          # through here unchecked (Study.sweep)

Other keys come from study extensions (:mod:`beltsync.report.extensions`): the paper's
application adds ``paper:`` (its engagements: a scenario file and noise seeds) and
``guidance:`` (the guidance laws compared), with their sections (``table1``,
``table3``, ``laws``, ...).

A study is named on the command line by its file or, for the packaged ones, by the
file's name without ``.yaml`` (``beltsync report paper``; :func:`load_study`).

Every problem is a :class:`~beltsync.errors.DiagramError` naming the study file, the
line and the field. Each run's and analysis's diagram is loaded (with its overrides)
when the study is read, so a bad override fails before anything runs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.limits import MAX_TEXT_LENGTH
from beltsync.diagram.resolve import load_model
from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.resources import find_study

__all__ = ["CORE_SECTIONS", "CORE_KEYS", "ENTRY_KEYS", "CHOICE_KEYS", "ENGINES", "Entry",
           "Choice", "Study", "load_study", "default_study", "parameter_value",
           "sections", "study_keys"]

#: The report's own sections, with the study-file keys of which each needs one
#: ("diagrams": ``runs:`` or an extension's key that gives diagrams).
CORE_SECTIONS = {
    "diagram": ("runs", "diagrams"),
    "composites": ("runs", "diagrams"),
    "parameters": ("runs",),
    "step": ("step",),
    "bode": ("step",),
    "signals": ("runs",),
    "metrics": ("runs",),
}

#: The report's own keys of a study file (``sweep`` is passed through for the sweep
#: command); study extensions add theirs (:func:`study_keys`).
CORE_KEYS = ("study", "title", "description", "runs", "step", "choices", "units",
             "include", "sweep")
#: The keys of an entry of ``runs:`` and of ``step:``.
ENTRY_KEYS = {"runs": ("name", "diagram", "set", "description", "engine"),
              "step": ("name", "diagram", "set", "description", "output", "engine",
                       "figures", "break")}
CHOICE_KEYS = ("choice", "param", "value", "unit", "diagram", "why")
#: The engines an entry may name.
ENGINES = ("compiled", "python", "reference")
#: A study's name: an identifier (it names the report's file; never a path).
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_]*$"
#: Characters of an entry's name (a run or step entry): it fills table cells and
#: legends, which must fit on a page; texts (title, descriptions) are held to the
#: diagrams' MAX_TEXT_LENGTH.
MAX_ENTRY_NAME_LENGTH = 200


@dataclass(frozen=True)
class Entry:
    """A run or a linear analysis: a diagram with overrides."""

    name: str
    diagram: Path
    overrides: dict
    description: str = ""
    output: str | None = None
    engine: str = "compiled"
    figures: tuple = ()
    line: int | None = None
    model: object = field(default=None, compare=False, repr=False)
    break_at: str | None = None       # a step entry's loop break point (``break:``)


@dataclass(frozen=True)
class Choice:
    """A modelling choice: what was chosen (a diagram parameter or a text) and why."""

    choice: str
    why: str
    param: str | None = None
    value: str | None = None
    unit: str = ""
    diagram: Path | None = None
    line: int | None = None


def sections() -> dict:
    """Every section a study may include, in the order the report shows them:
    ``{name: (order, needs, writer or None)}`` (the report's own writers are
    :mod:`beltsync.report.build`'s; an extension's come with it)."""
    from beltsync.report.extensions import CORE_ORDER, study_extensions
    out = {name: (CORE_ORDER[name], needs, None) for name, needs in CORE_SECTIONS.items()}
    for key, extension in study_extensions().items():
        for section in extension.sections:
            out[section.name] = (section.order, tuple(section.needs) or (key,),
                                 section.writer)
    return dict(sorted(out.items(), key=lambda item: item[1][0]))


def study_keys() -> tuple:
    """The keys a study file may have: the report's own and the study extensions'."""
    from beltsync.report.extensions import study_extensions
    return CORE_KEYS + tuple(study_extensions())


@dataclass(frozen=True)
class Study:
    """A study file, checked."""

    name: str
    title: str
    file: str
    include: tuple
    description: str = ""
    runs: tuple = ()
    steps: tuple = ()
    choices: tuple = ()
    units: dict = field(default_factory=dict)
    sweep: object = None          # the file's ``sweep:`` section, unchecked here
    extensions: dict = field(default_factory=dict)  # key -> its extension's parse()

    def includes(self, section: str) -> bool:
        return section in self.include


def default_study() -> Path:
    """``studies/paper.yaml``: the paper's study."""
    return find_study("paper")


def _fail(message: str, file: str, line, field_name: str):
    raise DiagramError(message, file=file, line=line, field=field_name)


def _text(container, key, file, where, required=False, limit=MAX_TEXT_LENGTH) -> str:
    value = container.get(key)
    if value is None:
        if required:
            _fail(f"missing '{key}:'", file, container.line, f"{where}{key}")
        return ""
    if isinstance(value, (dict, list)):
        _fail("expected a text", file, container.line_of(key), f"{where}{key}")
    text = str(value).strip()
    if len(text) > limit:
        _fail(f"{len(text):,} characters, over the limit of {limit:,}", file,
              container.line_of(key), f"{where}{key}")
    return text


def _diagram_path(base: Path, mapping: LineDict, key: str, file: str, where: str) -> Path:
    raw = mapping.get(key)
    if not isinstance(raw, str) or not raw.strip():
        _fail("expected a diagram file name", file, mapping.line_of(key), f"{where}{key}")
    path = (base / raw).resolve()
    if not path.is_file():
        _fail(f"no diagram {raw!r} (looked for {path})", file, mapping.line_of(key),
              f"{where}{key}")
    return path


def _load_entry_model(path: Path, overrides: dict, set_lines: LineDict | None, file: str,
                      line, where: str):
    """The diagram with its overrides; an override the diagram refuses is reported at
    its line in the study file."""
    try:
        return load_model(path, overrides)
    except BeltsyncError as error:
        if error.file == "--set" or error.message.startswith("--set"):
            key = error.field if error.field in overrides else next(
                (k for k in overrides if error.message.startswith(f"--set {k}")), None)
            at = set_lines.line_of(key) if (set_lines is not None and key) else line
            message = error.message.removeprefix(f"--set {key}: ") if key else error.message
            raise DiagramError(message, file=file, line=at,
                               field=f"{where}set" + (f".{key}" if key else "")) from None
        raise


def _entries(data: LineDict, kind: str, base: Path, file: str) -> tuple:
    items = data.get(kind)
    if items is None:
        return ()
    if not isinstance(items, LineList) or not items:
        _fail("expected a list of {name: ..., diagram: ...}", file, data.line_of(kind), kind)
    out, names = [], set()
    for i, item in enumerate(items):
        where = f"{kind}[{i}]."
        line = items.line_of(i)
        if not isinstance(item, LineDict):
            _fail("expected a mapping with 'name:' and 'diagram:'", file, line, where[:-1])
        check_keys(item, ENTRY_KEYS[kind], file, where)
        name = _text(item, "name", file, where, required=True, limit=MAX_ENTRY_NAME_LENGTH)
        if name in names:
            _fail(f"a second entry named {name!r}", file, item.line_of("name"),
                  f"{where}name")
        names.add(name)
        if "diagram" not in item:
            _fail("missing 'diagram:'", file, item.line, f"{where}diagram")
        path = _diagram_path(base, item, "diagram", file, where)
        overrides = item.get("set") or LineDict()
        if not isinstance(overrides, dict):
            _fail("expected a mapping of overrides (name or block.param: value)", file,
                  item.line_of("set"), f"{where}set")
        for key, value in overrides.items():
            if value is None or isinstance(value, dict):
                _fail("expected a number, a list or an expression", file,
                      overrides.line_of(key) if isinstance(overrides, LineDict) else line,
                      f"{where}set.{key}")
        overrides_dict = dict(overrides)
        output = item.get("output")
        if output is not None and not isinstance(output, str):
            _fail("expected an output port name", file, item.line_of("output"),
                  f"{where}output")
        engine = item.get("engine", "compiled" if kind == "runs" else "python")
        if engine not in ENGINES:
            _fail(f"expected compiled, python or reference, got {engine!r}", file,
                  item.line_of("engine"), f"{where}engine")
        figures = item.get("figures", [])
        if not isinstance(figures, list) or any(
                isinstance(f, bool) or not isinstance(f, int) for f in figures):
            _fail("expected a list of figure numbers, one per input", file,
                  item.line_of("figures"), f"{where}figures")
        model = _load_entry_model(path, overrides_dict,
                                  overrides if isinstance(overrides, LineDict) else None,
                                  file, item.line, where)
        if output is not None and output not in model.outputs:
            _fail(f"the diagram has no output {output!r} (outputs: "
                  f"{', '.join(model.outputs) or 'none'})", file, item.line_of("output"),
                  f"{where}output")
        break_at = _break_point(item, model, file, where)
        out.append(Entry(name, path, overrides_dict, _text(item, "description", file, where),
                         output, engine, tuple(figures), line, model, break_at))
    return tuple(out)


def _break_point(item: LineDict, model, file: str, where: str) -> str | None:
    """A step entry's ``break:``, checked against its diagram (a one-element signal)."""
    # deferred: it imports matplotlib, python-control, scipy (heavy)
    from beltsync.analysis.frequency import parse_break_point
    raw = item.get("break")
    if raw is None:
        return None
    if not isinstance(raw, str) or not raw.strip():
        _fail("expected a signal path, as block.port[k]", file, item.line_of("break"),
              f"{where}break")
    try:
        parse_break_point(model, raw)
    except BeltsyncError as error:
        raise DiagramError(error.message, file=file, line=item.line_of("break"),
                           field=f"{where}break") from None
    return raw.strip()


def parameter_value(model, dotted: str):
    """The value of a parameter of `model` by its dotted path.

    ``catch_tolerance`` is a diagram parameter, ``manipulator.disturbance_sample_time``
    a composite's, ``controller.pi.derivative_time_constant`` a primitive's.

    Returns
    -------
    value, unit : object, str
        The parameter's value and unit (``""`` where none is declared: diagram and
        composite parameters carry no unit).

    Raises
    ------
    KeyError
        Naming the part of the path that does not exist.
    """
    *blocks, name = dotted.split(".")
    current = model
    for i, part in enumerate(blocks):
        if current is None or part not in current.nodes:
            raise KeyError(f"no block {'.'.join(blocks[:i + 1])!r}")
        node = current.nodes[part]
        if not node.is_composite:
            if i != len(blocks) - 1:
                raise KeyError(f"{'.'.join(blocks[:i + 1])!r} is a primitive block")
            if name not in {p.name for p in node.block.type.params}:   # not derived values
                raise KeyError(f"block {'.'.join(blocks)!r} has no parameter {name!r}")
            unit = next((p.unit for p in node.block.type.params if p.name == name), "")
            return getattr(node.block.params, name), unit
        current = node.model
    if name not in current.params:
        where = ".".join(blocks) or "the diagram"
        raise KeyError(f"{where} has no parameter {name!r}")
    return current.params[name], ""


def _choices(data: LineDict, base: Path, file: str, default_model) -> tuple:
    items = data.get("choices")
    if items is None:
        return ()
    if not isinstance(items, LineList):
        _fail("expected a list of {choice: ..., param: ... or value: ..., why: ...}", file,
              data.line_of("choices"), "choices")
    out = []
    for i, item in enumerate(items):
        where = f"choices[{i}]."
        line = items.line_of(i)
        if not isinstance(item, LineDict):
            _fail("expected a mapping with 'choice:' and 'why:'", file, line, where[:-1])
        check_keys(item, CHOICE_KEYS, file, where)
        choice = _text(item, "choice", file, where, required=True)
        why = _text(item, "why", file, where, required=True)
        param = _text(item, "param", file, where) or None
        value = _text(item, "value", file, where) or None
        if (param is None) == (value is None):
            _fail("give exactly one of 'param:' (read from the diagram) and 'value:'",
                  file, item.line, where[:-1])
        diagram = _diagram_path(base, item, "diagram", file, where) if "diagram" in item \
            else None
        if param is not None:
            model = load_model(diagram) if diagram is not None else default_model
            if model is None:
                from beltsync.report.extensions import study_extensions
                keys = ["diagram"] + [key for key, extension in study_extensions().items()
                                      if extension.default_model is not None] + ["runs"]
                given = ", ".join(f"'{k}:'" for k in keys[:-1]) + f" or '{keys[-1]}:'"
                _fail(f"'param:' needs a diagram: give {given}",
                      file, item.line_of("param"), f"{where}param")
            try:
                parameter_value(model, param)
            except KeyError as error:
                _fail(f"{error.args[0]} in {model.file}", file, item.line_of("param"),
                      f"{where}param")
        out.append(Choice(choice, why, param, value, _text(item, "unit", file, where),
                          diagram, line))
    return tuple(out)


def _parse_extension(extension, data: LineDict, key: str, base: Path, file: str,
                     name: str):
    """A study extension's key parsed; an error without a line gets the key's."""
    try:
        return extension.parse(data[key], base, file, name)
    except DiagramError as error:
        if error.line is None:
            raise DiagramError(error.message, file=error.file or file,
                               line=data.line_of(key), field=error.field) from None
        raise


def load_study(path: str | Path | None = None) -> Study:
    """Read and check a study file (default: :func:`default_study`).

    Parameters
    ----------
    path : str or path, optional
        The study file, or a packaged study's name (``"paper"``, ``"dc_motor"``).

    Raises
    ------
    DiagramError
        Naming the file, line and field of the first problem (or the diagram's own
        error, with its file and line, for a diagram that does not load).
    """
    path = find_study(path)
    file = str(path)
    data = load_yaml(path)
    if not isinstance(data, LineDict) or "study" not in data:
        _fail("a study file starts with 'study: NAME'", file, 1, "study")
    keys = study_keys()
    check_keys(data, keys, file, "")
    name = _text(data, "study", file, "", required=True)
    if not re.match(NAME_PATTERN, name):
        _fail(f"expected a name (letters, digits and _, not starting with a digit), got "
              f"{name!r}: the name is the report's file name, never a path", file,
              data.line_of("study"), "study")
    title = _text(data, "title", file, "", required=True)
    base = path.resolve().parent
    runs = _entries(data, "runs", base, file)
    steps = _entries(data, "step", base, file)
    from beltsync.report.extensions import study_extensions
    extensions = {key: _parse_extension(extension, data, key, base, file, name)
                  for key, extension in study_extensions().items() if key in data}
    default_model = None
    for key, spec in sorted(extensions.items()):
        extension = study_extensions()[key]
        if default_model is None and extension.default_model is not None:
            default_model = extension.default_model(spec)
    if default_model is None and runs:
        default_model = runs[0].model
    choices = _choices(data, base, file, default_model)
    units = data.get("units") or {}
    if not isinstance(units, dict) or any(not isinstance(v, str) for v in units.values()):
        _fail("expected a mapping of logged signal -> unit", file, data.line_of("units"),
              "units")
    known = sections()
    if "include" not in data and "sweep" in data:
        _fail("missing 'include:': this study has a sweep only; run it with "
              "`beltsync sweep FILE`, or name the report's sections (include: "
              f"{', '.join(known)})", file, data.line, "include")
    if "include" not in data:
        _fail("missing 'include:' (the sections to show: "
              f"{', '.join(known)})", file, data.line, "include")
    include = data["include"]
    if not isinstance(include, LineList) or not include:
        _fail(f"expected a list of sections ({', '.join(known)})", file,
              data.line_of("include"), "include")
    have = {"runs": bool(runs), "step": bool(steps), "choices": bool(choices),
            **{key: key in extensions for key in study_extensions()}}
    # the keys that give diagrams to draw: runs:, and the extensions' that do
    drawn = [key for key, extension in study_extensions().items()
             if extension.diagrams is not None]
    for i, section in enumerate(include):
        at = include.line_of(i)
        if not isinstance(section, str) or section not in known:
            _fail(f"unknown section {section!r} (sections: {', '.join(known)})", file,
                  at, f"include[{i}]")
        needs = [n for need in known[section][1]
                 for n in (drawn if need == "diagrams" else [need])]
        if not any(have[n] for n in needs):
            wanted = " or ".join(f"'{n}:'" for n in needs)
            _fail(f"section {section!r} needs {wanted} in the study file", file, at,
                  f"include[{i}]")
    if "bode" in include and not any(entry.break_at for entry in steps):
        at = include.line_of(list(include).index("bode"))
        _fail("section 'bode' needs a 'step:' entry with 'break:' (the loop's break "
              "point)", file, at, f"include[{list(include).index('bode')}]")
    ordered = tuple(s for s in known if s in include)
    return Study(name, title, file, ordered, _text(data, "description", file, ""), runs,
                 steps, choices, dict(units), data.get("sweep"), extensions)
