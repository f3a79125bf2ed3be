"""Scenario files: a diagram and the configurations to run it in.

A scenario file (``diagrams/scenarios.yaml`` holds the paper's reconstructed Table 2)::

    scenarios: table2
    description: ...
    diagram: engagement.yaml        # relative to this file
    seed: 1                         # the diagram's seed for every configuration
    configurations:
      - conf: 1
        parameters: {x_P0: -0.5, y_P0: -0.5, v_belt: 0.5, v_Pe: 2.8}
        evidence: Figure 9's caption names the start point and the belt speed.
        figures: [9, 10, 11, 12, 13]

Each configuration's ``parameters`` are ``--set`` overrides of the diagram (diagram
parameters or ``block.param``); ``reconstructed`` lists the names whose values the paper
does not give; ``evidence`` says where each value comes from; ``figures`` names the
paper's figures the configuration is drawn in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.sweep.values import ValueSource, fail, is_number

__all__ = ["Configuration", "Scenarios", "load_scenarios", "default_scenarios",
           "grid_values", "sweep_values"]

_KEYS = ("scenarios", "description", "diagram", "seed", "configurations", "choices")
_CONF_KEYS = ("conf", "parameters", "reconstructed", "evidence", "figures")


@dataclass(frozen=True)
class Configuration:
    """One configuration: its number, overrides, and where they come from."""

    conf: int
    parameters: dict
    reconstructed: tuple = ()
    evidence: str = ""
    figures: tuple = ()
    line: int | None = None

    def overrides(self, seed=None) -> dict:
        """``--set`` overrides (strings) for the diagram, with the seed if given."""
        out = {name: str(value) for name, value in self.parameters.items()}
        if seed is not None:
            out["seed"] = str(int(seed))
        return out


@dataclass(frozen=True)
class Scenarios:
    """A scenario file: the diagram, the seed, the configurations, modelling choices."""

    name: str
    file: str
    diagram: Path
    seed: int
    configurations: tuple
    description: str = ""
    choices: dict = field(default_factory=dict)

    def get(self, conf: int) -> Configuration:
        for c in self.configurations:
            if c.conf == conf:
                return c
        raise KeyError(conf)


def default_scenarios() -> Path:
    """``diagrams/scenarios.yaml``: the paper's engagements."""
    from beltsync.resources import data_folder
    return data_folder("diagrams") / "scenarios.yaml"


def _fail(message, file, line, field_name):
    raise DiagramError(message, file=file, line=line, field=field_name)


def load_scenarios(path: str | Path | None = None) -> Scenarios:
    """Read and check a scenario file.

    Raises
    ------
    DiagramError
        Naming the file, line and field of the first problem.
    """
    path = Path(path) if path is not None else default_scenarios()
    file = str(path)
    data = load_yaml(path)
    if not isinstance(data, LineDict) or "scenarios" not in data:
        _fail("a scenario file starts with 'scenarios: NAME'", file, 1, "scenarios")
    for key in data:
        if key not in _KEYS:
            _fail(f"unknown key {key!r} (allowed: {', '.join(_KEYS)})", file,
                  data.line_of(key), key)
    for key in ("diagram", "configurations"):
        if key not in data:
            _fail(f"missing '{key}:'", file, data.line, key)
    diagram = data["diagram"]
    if not isinstance(diagram, str):
        _fail("expected the diagram's file name", file, data.line_of("diagram"), "diagram")
    diagram_path = (path.parent / diagram).resolve()
    if not diagram_path.is_file():
        _fail(f"no diagram {diagram!r} next to the scenario file", file,
              data.line_of("diagram"), "diagram")
    seed = data.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        _fail(f"expected a whole number >= 0, got {seed!r}", file, data.line_of("seed"), "seed")
    confs = data["configurations"]
    if not isinstance(confs, LineList) or not confs:
        _fail("expected a list of configurations", file, data.line_of("configurations"),
              "configurations")
    out, seen = [], set()
    for i, item in enumerate(confs):
        line = confs.line_of(i)
        where = f"configurations[{i}]"
        if not isinstance(item, LineDict):
            _fail("expected a mapping with 'conf:' and 'parameters:'", file, line, where)
        for key in item:
            if key not in _CONF_KEYS:
                _fail(f"unknown key {key!r} (allowed: {', '.join(_CONF_KEYS)})", file,
                      item.line_of(key), f"{where}.{key}")
        conf = item.get("conf")
        if isinstance(conf, bool) or not isinstance(conf, int) or conf in seen:
            _fail(f"expected a new configuration number, got {conf!r}", file,
                  item.line_of("conf", line), f"{where}.conf")
        seen.add(conf)
        parameters = item.get("parameters") or LineDict()
        if not isinstance(parameters, dict):
            _fail("expected a mapping of parameter overrides", file,
                  item.line_of("parameters", line), f"{where}.parameters")
        for name, value in parameters.items():
            if isinstance(value, (dict, list)) or value is None:
                _fail("expected a number or an expression", file,
                      parameters.line_of(name) if isinstance(parameters, LineDict) else line,
                      f"{where}.parameters.{name}")
        reconstructed = tuple(item.get("reconstructed") or ())
        figures = tuple(item.get("figures") or ())
        out.append(Configuration(conf, dict(parameters), reconstructed,
                                 str(item.get("evidence") or ""), figures, line))
    choices = data.get("choices") or {}
    if not isinstance(choices, dict):
        _fail("expected a mapping of modelling choices", file, data.line_of("choices"),
              "choices")
    return Scenarios(str(data["scenarios"]), file, diagram_path, int(seed), tuple(out),
                     str(data.get("description") or ""), dict(choices))


def grid_values(spec: LineDict, file: str, base: Path, where: str) -> tuple:
    """The sorted distinct values of the grid parameter (the last part of `where`) in
    the configurations of a scenarios file (``diagrams/scenarios.yaml``: the paper's
    Table 2), optionally only those of the configurations listed in ``conf``."""
    check_keys(spec, ("scenarios", "conf"), file, f"{where}.")
    raw = spec["scenarios"]
    if not isinstance(raw, str) or not (base / raw).is_file():
        fail(f"no scenarios file {raw!r} (looked for {(base / str(raw)).resolve()})",
             file, spec.line_of("scenarios"), f"{where}.scenarios")
    try:
        scenarios = load_scenarios((base / raw).resolve())
    except BeltsyncError as error:
        fail(f"the scenarios file does not load: {error}", file,
             spec.line_of("scenarios"), f"{where}.scenarios")
    name = where.split(".", 2)[2]
    chosen = spec.get("conf")
    known = [c.conf for c in scenarios.configurations]
    if chosen is not None and (not isinstance(chosen, LineList) or not chosen
                               or any(c not in known for c in chosen)):
        fail(f"conf {chosen!r}: expected a list of configurations of the file "
             f"({', '.join(map(str, known))})", file, spec.line_of("conf"), f"{where}.conf")
    values = set()
    for configuration in scenarios.configurations:
        if chosen is not None and configuration.conf not in chosen:
            continue
        value = configuration.parameters.get(name)
        if not is_number(value):
            fail(f"configuration {configuration.conf} of {raw} gives no number for "
                 f"{name}", file, spec.line_of("scenarios"), f"{where}.scenarios")
        values.add(float(value))
    return tuple(sorted(values))


#: A sweep grid's values read from a scenario file (``v_Pe: {scenarios: FILE,
#: conf: [1, 2]}``), given to the toolbox through the extension point
#: ``beltsync.sweep_values`` (:data:`beltsync.sweep.values.VALUES_GROUP`).
sweep_values = ValueSource(
    values=grid_values,
    schema={"type": "object", "required": ["scenarios"], "additionalProperties": False,
            "properties": {"scenarios": {"type": "string", "minLength": 1},
                           "conf": {"type": "array", "minItems": 1,
                                    "items": {"type": "integer"}}}},
    form="{scenarios: FILE}")
