"""The ``sweep:`` section of a study file: what to run, read and checked.

A study declares a sweep (paths relative to the study file)::

    study: belt_speed_sweep
    sweep:
      diagram: ../diagrams/engagement.yaml   # required: a file, or a choice (below)
      set: {catch_tolerance: 0.01}            # overrides every run shares (optional)
      grid:                                   # every combination of these (optional)
        v_belt: [0.5, 1.0, 1.5]               #   parameter paths as `--set` names them
        x_P0: {from: -1.0, to: -0.5, count: 6}    # 6 values, both ends included
        y_P0: {from: -0.5, to: 0.5, step: 0.25}   # from, from + step, ... up to `to`
        v_Pe: {scenarios: ../diagrams/scenarios.yaml, conf: [1, 2]}
                                              #   the values the configurations of a
                                              #   scenarios file give it (sorted)
      random:                                 # points drawn uniformly (optional)
        count: 100
        seed: 7                               #   the draws are a function of this seed
        ranges: {x_P0: [-1.0, -0.5]}          #   [low, high) per parameter
      seeds: [1, 2, 3]                        # or {first: 1, count: 20} (optional)
      stop_time: 2.0                          # s, overrides the diagram's (optional)
      chunk: 64                               # runs per chunk of work (optional)
      metrics: [table3, max(tip_speed), {peak_range: max(range)}]
                                              # the row's measurements (optional;
                                              # beltsync.sweep.metrics; default: signals)

A choice of diagrams is swept like a parameter, outermost, into the text column
``diagram``::

      diagram:
        lhg: ../diagrams/engagement.yaml
        soft: {file: ../diagrams/engagement.yaml,
               blocks: {guidance: {type: guidance_soft, catch_range: catch_tolerance}}}

(:mod:`beltsync.sweep.diagrams`: a file, or a file with some blocks' type and
parameters changed). The runs are the product diagrams x grid x random x seeds (each
part absent counts as one case); ``seeds`` sets the diagram's ``seed`` parameter. Every
problem is a :class:`~beltsync.errors.DiagramError` naming the study file, the line and
the field; every parameter path and every metric is checked against each diagram (with
the first value) before anything runs.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["SweepSpec", "load_sweep", "SEED_LIMIT", "RESERVED_COLUMNS", "fingerprint",
           "sweep_schema"]

SEED_LIMIT = 2 ** 53          # the diagram seeds' range (beltsync.primitives.sources)
_KEYS = ("diagram", "set", "grid", "random", "seeds", "stop_time", "chunk", "metrics")
_RANGE_KEYS = (("from", "to", "count"), ("from", "to", "step"))
#: Columns every table has; no parameter or metric may take these names.
RESERVED_COLUMNS = ("index", "diagram", "seed", "stop_reason", "stop_time", "message")
#: A ladder of `step` holds at most this many values (a mistyped step would otherwise
#: make a sweep of billions of runs before anything says so).
MAX_VALUES = 100_000
_RANDOM_KEYS = ("count", "seed", "ranges")
DEFAULT_CHUNK = 64


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep: everything a worker needs to run any of its cases (plain data,
    so it pickles to other processes and machines).

    Attributes
    ----------
    name : str
        The study's name.
    file : str
        The study file.
    diagram : str
        Absolute path of the diagram file.
    fixed : dict
        Overrides every run shares, ``{path: value}``.
    grid : tuple of (str, tuple)
        Parameter path and its values, in the file's order.
    random_count : int
        Number of random points (0: no random part).
    random_seed : int
        Seed of the random points.
    ranges : tuple of (str, float, float)
        Parameter path, low, high (the point is uniform in [low, high)).
    seeds : tuple of int
        Diagram seeds (empty: the diagram's own).
    stop_time : float or None
        s; None keeps the diagram's.
    chunk : int
        Runs per chunk.
    choices : tuple of Choice
        The diagrams swept as the ``diagram`` column (empty: the one file `diagram`).
    metrics : tuple of (str or None, str)
        ``(column, metric)`` of each item of ``metrics:`` (a set's name, or
        ``max(SIGNAL)`` etc.; column None: named as written);
        :mod:`beltsync.sweep.metrics`.
    """

    name: str
    file: str
    diagram: str
    fixed: dict = field(default_factory=dict)
    grid: tuple = ()
    random_count: int = 0
    random_seed: int = 0
    ranges: tuple = ()
    seeds: tuple = ()
    stop_time: float | None = None
    chunk: int = DEFAULT_CHUNK
    choices: tuple = ()
    metrics: tuple = ((None, "signals"),)

    @property
    def diagrams(self) -> tuple:
        """The :class:`~beltsync.sweep.diagrams.Choice` of every diagram (one, unnamed,
        for a sweep of one file)."""
        from beltsync.sweep.diagrams import Choice
        return self.choices or (Choice(None, self.diagram),)

    def choice(self, name):
        """The diagram called `name` (None: the sweep's one diagram)."""
        return next(c for c in self.diagrams if c.name == name)

    @property
    def parameters(self) -> tuple:
        """The swept parameter paths: grid first, then the random ones."""
        return tuple(name for name, _ in self.grid) + tuple(r[0] for r in self.ranges)

    @property
    def size(self) -> int:
        """Number of runs."""
        n = 1
        for _, values in self.grid:
            n *= len(values)
        return (n * max(self.random_count, 1) * max(len(self.seeds), 1)
                * max(len(self.choices), 1))


def fingerprint(spec: SweepSpec) -> str:
    """A text that changes when anything a table's rows depend on changes: the runs
    (diagrams and their files' contents, overrides, grid, random points, seeds, stop
    time) and the metrics; not the chunk size, the study's name or file."""
    import hashlib
    import json
    digest = hashlib.sha256()
    for choice in spec.diagrams:
        digest.update(Path(choice.file).read_bytes())
    what = dataclasses.asdict(dataclasses.replace(spec, name="", file="", chunk=1))
    digest.update(json.dumps(what, sort_keys=True, default=repr).encode())
    return digest.hexdigest()[:20]


def _fail(message: str, file: str, line, where: str):
    raise DiagramError(message, file=file, line=line, field=where)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def _is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _mapping(container, key, file, where, required=False) -> LineDict | None:
    value = container.get(key)
    if value is None:
        if required or key in container:
            _fail("expected a mapping", file, container.line_of(key), where)
        return None
    if not isinstance(value, LineDict):
        _fail("expected a mapping", file, container.line_of(key), where)
    return value


def _parameter_name(name, file, line, where) -> str:
    if not isinstance(name, str) or not name.strip() or any(c.isspace() for c in name):
        _fail(f"parameter name {name!r}: expected a path such as v_belt or "
              "controller.zeta_c", file, line, where)
    return name


def _grid_values(spec: LineDict, file: str, base: Path, where: str) -> tuple:
    """The values of a grid parameter given as a range or as a scenarios file's."""
    if "scenarios" in spec:
        return _scenario_values(spec, file, base, where)
    keys = tuple(spec)
    if tuple(sorted(keys)) not in [tuple(sorted(k)) for k in _RANGE_KEYS]:
        _fail(f"expected {{from, to, count}}, {{from, to, step}} or {{scenarios: FILE}}, "
              f"got the keys {', '.join(map(str, keys)) or 'none'}", file, spec.line, where)
    low, high = spec["from"], spec["to"]
    for key in ("from", "to"):
        if not _is_number(spec[key]):
            _fail(f"{key} {spec[key]!r}: expected a number", file, spec.line_of(key),
                  f"{where}.{key}")
    if not low < high:
        _fail(f"from {low:g} must be below to {high:g}", file, spec.line_of("to"),
              f"{where}.to")
    if "count" in spec:
        count = spec["count"]
        if not _is_integer(count) or not 2 <= count <= MAX_VALUES:
            _fail(f"count {count!r}: expected a whole number of values, 2 to "
                  f"{MAX_VALUES}", file, spec.line_of("count"), f"{where}.count")
        # both ends included, as numpy.linspace
        return tuple(float(v) for v in np.linspace(float(low), float(high), count))
    step = spec["step"]
    if not (_is_number(step) and step > 0) or (high - low) / step >= MAX_VALUES:
        _fail(f"step {step!r}: expected a positive number giving at most {MAX_VALUES} "
              "values", file, spec.line_of("step"), f"{where}.step")
    # k steps from `from` while within `to` (a relative 1e-9 of a step absorbs the
    # round-off of (to - from) / step); each value rounded to 12 decimals so that
    # 0.1 + 2 * 0.1 is written 0.3
    n = int(math.floor((high - low) / step + 1e-9)) + 1
    return tuple(round(float(low) + k * float(step), 12) for k in range(n))


def _scenario_values(spec: LineDict, file: str, base: Path, where: str) -> tuple:
    """The sorted distinct values of the grid parameter (the last part of `where`) in
    the configurations of a scenarios file (``diagrams/scenarios.yaml``: the paper's
    Table 2), optionally only those of the configurations listed in ``conf``."""
    from beltsync.paper.scenarios import load_scenarios
    check_keys(spec, ("scenarios", "conf"), file, f"{where}.")
    raw = spec["scenarios"]
    if not isinstance(raw, str) or not (base / raw).is_file():
        _fail(f"no scenarios file {raw!r} (looked for {(base / str(raw)).resolve()})",
              file, spec.line_of("scenarios"), f"{where}.scenarios")
    try:
        scenarios = load_scenarios((base / raw).resolve())
    except BeltsyncError as error:
        _fail(f"the scenarios file does not load: {error}", file,
              spec.line_of("scenarios"), f"{where}.scenarios")
    name = where.split(".", 2)[2]
    chosen = spec.get("conf")
    known = [c.conf for c in scenarios.configurations]
    if chosen is not None and (not isinstance(chosen, LineList) or not chosen
                               or any(c not in known for c in chosen)):
        _fail(f"conf {chosen!r}: expected a list of configurations of the file "
              f"({', '.join(map(str, known))})", file, spec.line_of("conf"), f"{where}.conf")
    values = set()
    for configuration in scenarios.configurations:
        if chosen is not None and configuration.conf not in chosen:
            continue
        value = configuration.parameters.get(name)
        if not _is_number(value):
            _fail(f"configuration {configuration.conf} of {raw} gives no number for "
                  f"{name}", file, spec.line_of("scenarios"), f"{where}.scenarios")
        values.add(float(value))
    return tuple(sorted(values))


def _grid(section: LineDict, file: str, base: Path) -> tuple:
    grid = _mapping(section, "grid", file, "sweep.grid")
    if grid is None:
        return ()
    out = []
    for name, values in grid.items():
        where = f"sweep.grid.{name}"
        _parameter_name(name, file, grid.line_of(name), where)
        if isinstance(values, LineDict):
            out.append((name, _grid_values(values, file, base, where)))
            continue
        if not isinstance(values, LineList) or not values:
            _fail("expected a non-empty list of values, {from, to, count}, {from, to, "
                  "step} or {scenarios: FILE}", file, grid.line_of(name), where)
        for i, value in enumerate(values):
            if not (_is_number(value) or (isinstance(value, str) and value.strip())):
                _fail(f"value {value!r}: expected a number or an expression", file,
                      values.line_of(i), f"{where}[{i}]")
        if len(set(map(repr, values))) != len(values):
            _fail("a value is listed twice", file, grid.line_of(name), where)
        kinds = {isinstance(v, str) for v in values}
        if len(kinds) > 1:
            _fail("mixes numbers and expressions (one column type per parameter)", file,
                  grid.line_of(name), where)
        out.append((name, tuple(float(v) if _is_number(v) else v for v in values)))
    if not out:
        _fail("expected at least one parameter", file, section.line_of("grid"), "sweep.grid")
    return tuple(out)


def _random(section: LineDict, file: str) -> tuple[int, int, tuple]:
    spec = _mapping(section, "random", file, "sweep.random")
    if spec is None:
        return 0, 0, ()
    check_keys(spec, _RANDOM_KEYS, file, "sweep.random.")
    count = spec.get("count")
    if not _is_integer(count) or count < 1:
        _fail(f"count {count!r}: expected a whole number of points >= 1", file,
              spec.line_of("count"), "sweep.random.count")
    seed = spec.get("seed", 0)
    if not _is_integer(seed) or not 0 <= seed < SEED_LIMIT:
        _fail(f"seed {seed!r}: expected a whole number in [0, 2**53)", file,
              spec.line_of("seed"), "sweep.random.seed")
    ranges = _mapping(spec, "ranges", file, "sweep.random.ranges", required=True)
    out = []
    for name, bounds in ranges.items():
        where = f"sweep.random.ranges.{name}"
        _parameter_name(name, file, ranges.line_of(name), where)
        if not (isinstance(bounds, LineList) and len(bounds) == 2
                and all(_is_number(b) for b in bounds)):
            _fail(f"{bounds!r}: expected [low, high], two numbers", file,
                  ranges.line_of(name), where)
        low, high = float(bounds[0]), float(bounds[1])
        if not low < high:
            _fail(f"low {low:g} must be below high {high:g}", file, ranges.line_of(name),
                  where)
        out.append((name, low, high))
    if not out:
        _fail("expected at least one parameter range", file, spec.line_of("ranges"),
              "sweep.random.ranges")
    return count, seed, tuple(out)


def _seeds(section: LineDict, file: str) -> tuple:
    if "seeds" not in section:
        return ()
    seeds, line = section["seeds"], section.line_of("seeds")
    if isinstance(seeds, LineDict):
        check_keys(seeds, ("first", "count"), file, "sweep.seeds.")
        first, count = seeds.get("first", 0), seeds.get("count")
        if not _is_integer(count) or count < 1:
            _fail(f"count {count!r}: expected a whole number >= 1", file,
                  seeds.line_of("count"), "sweep.seeds.count")
        if not _is_integer(first) or first < 0 or first + count > SEED_LIMIT:
            _fail(f"first {first!r}: expected a whole number, the seeds in [0, 2**53)",
                  file, seeds.line_of("first"), "sweep.seeds.first")
        return tuple(range(first, first + count))
    if not isinstance(seeds, LineList) or not seeds:
        _fail("expected a list of seeds or {first: N, count: N}", file, line, "sweep.seeds")
    for i, seed in enumerate(seeds):
        if not _is_integer(seed) or not 0 <= seed < SEED_LIMIT:
            _fail(f"seed {seed!r}: expected a whole number in [0, 2**53)", file,
                  seeds.line_of(i), f"sweep.seeds[{i}]")
    if len(set(seeds)) != len(seeds):
        _fail("a seed is listed twice", file, line, "sweep.seeds")
    return tuple(int(s) for s in seeds)


def _choices(section: LineDict, file: str, base: Path) -> tuple:
    """The diagrams: ``()`` and the one file, or the named choices and the first file."""
    from beltsync.sweep.diagrams import Choice
    raw = section.get("diagram")
    line = section.line_of("diagram")

    def existing(name, where, at):
        if not isinstance(name, str) or not name.strip():
            _fail("expected a diagram file name", file, at, where)
        path = (base / name).resolve()
        if not path.is_file():
            _fail(f"no diagram {name!r} (looked for {path})", file, at, where)
        return str(path)
    if not isinstance(raw, LineDict):
        return (), existing(raw, "sweep.diagram", line)
    if not raw:
        _fail("expected a diagram file, or a mapping of names to diagrams", file, line,
              "sweep.diagram")
    out = []
    for name, body in raw.items():
        where, at = f"sweep.diagram.{name}", raw.line_of(name)
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_]\w*", name):
            _fail(f"choice {name!r}: expected a name (letters, digits, _)", file, at, where)
        if not isinstance(body, LineDict):
            out.append(Choice(name, existing(body, where, at)))
            continue
        check_keys(body, ("file", "blocks"), file, f"{where}.")
        path = existing(body.get("file"), f"{where}.file", body.line_of("file") or at)
        blocks = body.get("blocks") or LineDict()
        if not isinstance(blocks, LineDict) or not blocks:
            _fail("expected {BLOCK: {type: TYPE, PARAMETER: VALUE, ...}}", file,
                  body.line_of("blocks") or at, f"{where}.blocks")
        changes = []
        for block, items in blocks.items():
            if not isinstance(items, LineDict) or not items:
                _fail("expected {type: TYPE, PARAMETER: VALUE, ...}", file,
                      blocks.line_of(block), f"{where}.blocks.{block}")
            for key, value in items.items():
                if isinstance(value, LineDict) or (value is None and key == "type"):
                    _fail(f"{key}: expected a value (a number, a list or an expression; "
                          "null removes a parameter)",
                          file, items.line_of(key), f"{where}.blocks.{block}.{key}")
            changes.append((str(block), tuple((str(k), _plain(v)) for k, v in items.items())))
        out.append(Choice(name, path, tuple(changes)))
    return tuple(out), out[0].file


def _plain(value):
    """A YAML value as plain (hashable) data: lists as tuples."""
    if isinstance(value, list):
        return tuple(_plain(v) for v in value)
    return value


def _metrics(section: LineDict, file: str) -> tuple:
    """``((column or None, text), ...)`` of ``metrics:``, their shape checked (what they
    name is checked against the diagrams by :func:`_check_metrics`)."""
    from beltsync.sweep.metrics import SETS, parse_metric
    if "metrics" not in section:
        return ((None, "signals"),)
    items = section["metrics"]
    if not isinstance(items, LineList) or not items:
        _fail("expected a list of metrics (final(SIGNAL), min(SIGNAL), max(SIGNAL), "
              f"{{COLUMN: METRIC}} or a set: {', '.join(SETS)})", file,
              section.line_of("metrics"), "sweep.metrics")
    out = []
    for i, item in enumerate(items):
        where, at = f"sweep.metrics[{i}]", items.line_of(i)
        column = None
        if isinstance(item, LineDict):
            if len(item) != 1:
                _fail("expected {COLUMN: METRIC}, one pair", file, at, where)
            ((column, item),) = item.items()
            if not isinstance(column, str) or not column.strip() or column in \
                    RESERVED_COLUMNS:
                _fail(f"column {column!r}: expected a name not among "
                      f"{', '.join(RESERVED_COLUMNS)}", file, at, where)
        if not isinstance(item, str):
            _fail(f"{item!r}: expected a metric such as max(tip_speed), or a set", file,
                  at, where)
        if column is not None or item.strip() not in SETS:
            try:
                parse_metric(item)
            except ValueError as error:
                _fail(str(error), file, at, where)
        out.append((column, item.strip()))
    return tuple(out)


def _load(spec: SweepSpec, choice, overrides: dict):
    from beltsync.sweep.diagrams import load_choice
    return load_choice(choice, overrides)


def _choice_text(choice) -> str:
    return f"the diagram {choice.name!r}" if choice.name else "the diagram"


def _check_parameters(spec: SweepSpec, section: LineDict, file: str) -> None:
    """Load each diagram once per swept parameter (its first value, with the fixed
    overrides) so that an unknown path or a bad value names the study's line; and check
    the metrics against each diagram's log."""
    grid = section.get("grid") or {}
    ranges = (section.get("random") or {}).get("ranges") or {}
    raw = section.get("diagram")
    for choice in spec.diagrams:
        line = (raw.line_of(choice.name) if choice.name else section.line_of("diagram"))
        try:
            model = _load(spec, choice, dict(spec.fixed))
        except BeltsyncError as error:
            at = (section.line_of("set"), "sweep.set") if spec.fixed and not choice.blocks \
                else (line, f"sweep.diagram.{choice.name}" if choice.name else "sweep.diagram")
            _fail(f"{_choice_text(choice)} does not load"
                  f"{' with these overrides' if spec.fixed else ''}: {error}", file, *at)
        trials = [(name, values[0], grid.line_of(name), f"sweep.grid.{name}")
                  for name, values in spec.grid]
        trials += [(name, low, ranges.line_of(name), f"sweep.random.ranges.{name}")
                   for name, low, _ in spec.ranges]
        if spec.seeds:
            trials.append(("seed", float(spec.seeds[0]), section.line_of("seeds"),
                           "sweep.seeds"))
        for name, value, at, where in trials:
            try:
                _load(spec, choice, {**spec.fixed, name: value})
            except BeltsyncError as error:
                _fail(f"{_choice_text(choice)} does not take {name} = {value!r}: {error}",
                      file, at, where)
        _check_metrics(spec, model, choice, section, file)


def _check_metrics(spec, model, choice, section, file) -> None:
    from beltsync.sweep.metrics import model_metrics
    items = section.get("metrics")

    def fail(position, message):
        at = items.line_of(position) if isinstance(items, LineList) else \
            (section.line_of("metrics") or section.line)
        where = f"sweep.metrics[{position}]" if isinstance(items, LineList) else \
            "sweep.metrics"
        suffix = f" (in {_choice_text(choice)})" if choice.name else ""
        _fail(message + suffix, file, at, where)
    try:
        columns = model_metrics(spec.metrics, model).columns()
    except ValueError as error:
        fail(*error.args)
    first = spec.diagrams[0]
    if choice != first:
        expected = model_metrics(spec.metrics, _load(spec, first, dict(spec.fixed))).columns()
        if columns != expected:
            fail(0, f"these metrics give other columns than in the diagram "
                 f"{first.name!r} (their logs differ): name the signals both log")


def load_sweep(path: str | Path, check: bool = True) -> SweepSpec:
    """Read the ``sweep:`` section of the study file `path`.

    Parameters
    ----------
    path : str or Path
        The study file.
    check : bool
        Also load each diagram with each swept parameter and check the metrics against
        its log (default), so that a bad path, value or metric fails here.

    Raises
    ------
    DiagramError
        ``FILE:LINE: FIELD: what is wrong`` for the first problem.
    """
    file = str(path)
    base = Path(path).parent
    data = load_yaml(path)
    if not isinstance(data, LineDict):
        _fail("expected a study (a mapping)", file, getattr(data, "line", 1), "study")
    study_name = data.get("study")
    if not isinstance(study_name, str) or not study_name.strip():
        _fail("expected the study's name", file, data.line_of("study"), "study")
    section = _mapping(data, "sweep", file, "sweep")
    if section is None:
        _fail("this study declares no sweep (a 'sweep:' section)", file, data.line, "sweep")
    check_keys(section, _KEYS, file, "sweep.")
    choices, diagram = _choices(section, file, base)
    fixed = _mapping(section, "set", file, "sweep.set") or {}
    for key, value in fixed.items():
        _parameter_name(key, file, fixed.line_of(key), f"sweep.set.{key}")
        if not (_is_number(value) or (isinstance(value, str) and value.strip())):
            _fail(f"value {value!r}: expected a number or an expression", file,
                  fixed.line_of(key), f"sweep.set.{key}")
    grid = _grid(section, file, base)
    count, random_seed, ranges = _random(section, file)
    seeds = _seeds(section, file)
    if not (grid or count or seeds or choices):
        _fail("a sweep needs grid, random or seeds (or a choice of diagrams)", file,
              section.line, "sweep")
    seen = {}
    for where, names in (("grid", [n for n, _ in grid]),
                         ("random.ranges", [r[0] for r in ranges]),
                         ("set", list(fixed))):
        for name in names:
            lines = {"grid": section.get("grid"), "set": fixed,
                     "random.ranges": (section.get("random") or {}).get("ranges")}
            if name in seen:
                _fail(f"{name} is also given in sweep.{seen[name]}", file,
                      lines[where].line_of(name), f"sweep.{where}.{name}")
            if name in RESERVED_COLUMNS and name != "seed":
                _fail(f"{name!r} names a column of every table; a parameter may not be "
                      "called so", file, lines[where].line_of(name), f"sweep.{where}.{name}")
            seen[name] = where
    if seeds and "seed" in seen:
        _fail("the seed is swept by sweep.seeds; do not also give it here", file,
              section.line_of("seeds"), f"sweep.{seen['seed']}.seed")
    stop_time = section.get("stop_time")
    if stop_time is not None and not (_is_number(stop_time) and stop_time > 0):
        _fail(f"stop_time {stop_time!r}: expected a positive number of seconds", file,
              section.line_of("stop_time"), "sweep.stop_time")
    chunk = section.get("chunk", DEFAULT_CHUNK)
    if not _is_integer(chunk) or chunk < 1:
        _fail(f"chunk {chunk!r}: expected a whole number of runs >= 1", file,
              section.line_of("chunk"), "sweep.chunk")
    metrics = _metrics(section, file)
    spec = SweepSpec(name=study_name.strip(), file=file, diagram=diagram,
                     fixed={k: (float(v) if _is_number(v) else v) for k, v in fixed.items()},
                     grid=grid, random_count=count, random_seed=random_seed, ranges=ranges,
                     seeds=seeds, stop_time=None if stop_time is None else float(stop_time),
                     chunk=chunk, choices=choices, metrics=metrics)
    if check:
        _check_parameters(spec, section, file)
    return spec


def sweep_schema() -> dict:
    """The JSON Schema of a ``sweep:`` section (its shape: what needs the diagram, such
    as parameter paths and logged signals, is for :func:`load_sweep`)."""
    from beltsync.sweep.metrics import SETS
    number = {"type": "number"}
    name = {"type": "string", "pattern": r"^\S+$"}
    value = {"type": ["number", "string"]}
    seed = {"type": "integer", "minimum": 0, "maximum": SEED_LIMIT - 1}
    diagram_file = {"type": "string", "minLength": 1}
    values = {"oneOf": [
        {"type": "array", "minItems": 1, "items": value},
        {"type": "object", "required": ["from", "to", "count"], "additionalProperties": False,
         "properties": {"from": number, "to": number,
                        "count": {"type": "integer", "minimum": 2, "maximum": MAX_VALUES}}},
        {"type": "object", "required": ["from", "to", "step"], "additionalProperties": False,
         "properties": {"from": number, "to": number,
                        "step": {"type": "number", "exclusiveMinimum": 0}}},
        {"type": "object", "required": ["scenarios"], "additionalProperties": False,
         "properties": {"scenarios": diagram_file,
                        "conf": {"type": "array", "minItems": 1,
                                 "items": {"type": "integer"}}}}]}
    metric = {"type": "string", "pattern": r"^\s*(final|min|max)\s*\(.+\)\s*$"}
    choice = {"oneOf": [diagram_file, {
        "type": "object", "required": ["file", "blocks"], "additionalProperties": False,
        "properties": {"file": diagram_file, "blocks": {
            "type": "object", "minProperties": 1, "additionalProperties": {
                "type": "object", "minProperties": 1,
                "properties": {"type": {"type": "string"}},
                "additionalProperties": {"not": {"type": "object"}}}}}}]}
    return {
        "type": "object", "required": ["diagram"], "additionalProperties": False,
        "description": "run by beltsync sweep (docs/scaling.md)",
        "anyOf": [{"required": [k]} for k in ("grid", "random", "seeds")]
        + [{"properties": {"diagram": {"type": "object"}}}],
        "properties": {
            "diagram": {"oneOf": [diagram_file, {
                "type": "object", "minProperties": 1,
                "propertyNames": {"pattern": r"^[A-Za-z_]\w*$"},
                "additionalProperties": choice}]},
            "set": {"type": "object", "additionalProperties": value},
            "grid": {"type": "object", "minProperties": 1, "propertyNames": name,
                     "additionalProperties": values},
            "random": {"type": "object", "required": ["count", "ranges"],
                       "additionalProperties": False,
                       "properties": {"count": {"type": "integer", "minimum": 1},
                                      "seed": seed,
                                      "ranges": {"type": "object", "minProperties": 1,
                                                 "additionalProperties": {
                                                     "type": "array", "items": number,
                                                     "minItems": 2, "maxItems": 2}}}},
            "seeds": {"oneOf": [
                {"type": "array", "minItems": 1, "items": seed, "uniqueItems": True},
                {"type": "object", "required": ["count"], "additionalProperties": False,
                 "properties": {"first": seed, "count": {"type": "integer", "minimum": 1}}}]},
            "stop_time": {"type": "number", "exclusiveMinimum": 0},
            "chunk": {"type": "integer", "minimum": 1},
            "metrics": {"type": "array", "minItems": 1, "items": {"oneOf": [
                {"enum": list(SETS)}, metric,
                {"type": "object", "minProperties": 1, "maxProperties": 1,
                 "propertyNames": {"not": {"enum": list(RESERVED_COLUMNS)}},
                 "additionalProperties": metric}]}},
        },
    }
