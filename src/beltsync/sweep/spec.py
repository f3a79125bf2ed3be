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
      max_runs: 2000000                       # raise the limit on the runs (optional)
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

A sweep has at most :data:`MAX_RUNS` runs unless it says ``max_runs: N`` (or the
command ``--max-runs N``): the count is the product of the parts' sizes, checked from
the file before any value list is made or any diagram loaded, so a mistyped count or
three long axes cannot start 10**15 runs and fill the disk.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.datafiles import allowed_folders
from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.sweep.diagrams import Choice
from beltsync.sweep.metrics import SETS, model_metrics, parse_metric
from beltsync.sweep.values import choices as diagram_choices
from beltsync.sweep.values import grid_values, is_integer, is_number, value_forms

__all__ = ["SweepSpec", "load_sweep", "SEED_LIMIT", "RESERVED_COLUMNS", "fingerprint",
           "MAX_RUNS"]

SEED_LIMIT = 2 ** 53          # the diagram seeds' range (beltsync.primitives.sources)
_KEYS = ("diagram", "set", "grid", "random", "seeds", "stop_time", "chunk", "metrics",
         "max_runs")
#: Runs of one sweep unless the study (``max_runs:``) or the command (``--max-runs``)
#: allows more: a million runs of the engagement take about a day on one core and
#: write a table of about 200 MB.
MAX_RUNS = 1_000_000
#: Columns every table has; no parameter or metric may take these names.
RESERVED_COLUMNS = ("index", "diagram", "seed", "stop_reason", "stop_time", "message")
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
    allow_paths : tuple of Path
        Folders the diagrams' data files may be in besides their own
        (:mod:`beltsync.diagram.datafiles`).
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
    allow_paths: tuple = ()

    @property
    def diagrams(self) -> tuple:
        """The :class:`~beltsync.sweep.diagrams.Choice` of every diagram (one, unnamed,
        for a sweep of one file)."""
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
    del what["allow_paths"]               # where files may be, not what the rows hold
    digest.update(json.dumps(what, sort_keys=True, default=repr).encode())
    return digest.hexdigest()[:20]


def _fail(message: str, file: str, line, where: str):
    raise DiagramError(message, file=file, line=line, field=where)


_is_number, _is_integer = is_number, is_integer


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


def _grid(section: LineDict, file: str, base: Path) -> tuple:
    grid = _mapping(section, "grid", file, "sweep.grid")
    if grid is None:
        return ()
    out = []
    for name, values in grid.items():
        where = f"sweep.grid.{name}"
        _parameter_name(name, file, grid.line_of(name), where)
        if isinstance(values, LineDict):
            out.append((name, grid_values(values, file, base, where)))
            continue
        if not isinstance(values, LineList) or not values:
            _fail(f"expected a non-empty list of values, {value_forms()}", file,
                  grid.line_of(name), where)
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


def _random(section: LineDict, file: str, limit: int) -> tuple[int, int, tuple]:
    spec = _mapping(section, "random", file, "sweep.random")
    if spec is None:
        return 0, 0, ()
    check_keys(spec, _RANDOM_KEYS, file, "sweep.random.")
    count = spec.get("count")
    if not _is_integer(count) or count < 1:
        _fail(f"count {count!r}: expected a whole number of points >= 1", file,
              spec.line_of("count"), "sweep.random.count")
    if count > limit:
        _fail(_over(count, limit), file, spec.line_of("count"), "sweep.random.count")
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


def _over(runs: int, limit: int) -> str:
    return (f"{runs} runs is over the limit of {limit} runs of a sweep (say max_runs: N "
            "in the sweep, or --max-runs N, to allow more on purpose)")


def _max_runs(section: LineDict, file: str, given: int | None) -> int:
    """The sweep's limit on its runs: `given` (``--max-runs``), else ``max_runs:``,
    else MAX_RUNS."""
    if given is not None:
        if isinstance(given, bool) or not isinstance(given, int) or given < 1:
            raise BeltsyncError(f"--max-runs {given!r}: expected a whole number >= 1")
        return given
    if "max_runs" not in section:
        return MAX_RUNS
    value = section["max_runs"]
    if not _is_integer(value) or value < 1:
        _fail(f"max_runs {value!r}: expected a whole number of runs >= 1", file,
              section.line_of("max_runs"), "sweep.max_runs")
    return int(value)


def _seeds(section: LineDict, file: str, limit: int) -> tuple:
    if "seeds" not in section:
        return ()
    seeds, line = section["seeds"], section.line_of("seeds")
    if isinstance(seeds, LineDict):
        check_keys(seeds, ("first", "count"), file, "sweep.seeds.")
        first, count = seeds.get("first", 0), seeds.get("count")
        if not _is_integer(count) or count < 1:
            _fail(f"count {count!r}: expected a whole number >= 1", file,
                  seeds.line_of("count"), "sweep.seeds.count")
        if count > limit:                  # before the seeds are listed
            _fail(_over(count, limit), file, seeds.line_of("count"), "sweep.seeds.count")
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


def _metrics(section: LineDict, file: str) -> tuple:
    """``((column or None, text), ...)`` of ``metrics:``, their shape checked (what they
    name is checked against the diagrams by :func:`_check_metrics`)."""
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
    return load_choice(choice, overrides, allow_paths=spec.allow_paths)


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


def load_sweep(path: str | Path, check: bool = True, max_runs: int | None = None,
               allow_paths=None) -> SweepSpec:
    """Read the ``sweep:`` section of the study file `path`.

    Parameters
    ----------
    path : str or Path
        The study file.
    check : bool
        Also load each diagram with each swept parameter and check the metrics against
        its log (default), so that a bad path, value or metric fails here.
    max_runs : int, optional
        The limit on the sweep's runs (``--max-runs``); default the study's
        ``max_runs:``, else :data:`MAX_RUNS`. Checked before any diagram is loaded.
    allow_paths : list of path, optional
        Folders the diagrams' data files may be in besides their own folders
        (``--allow-path``; :mod:`beltsync.diagram.datafiles`).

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
    choices, diagram = diagram_choices(section, file, base)
    fixed = _mapping(section, "set", file, "sweep.set") or {}
    for key, value in fixed.items():
        _parameter_name(key, file, fixed.line_of(key), f"sweep.set.{key}")
        if not (_is_number(value) or (isinstance(value, str) and value.strip())):
            _fail(f"value {value!r}: expected a number or an expression", file,
                  fixed.line_of(key), f"sweep.set.{key}")
    limit = _max_runs(section, file, max_runs)
    grid = _grid(section, file, base)
    count, random_seed, ranges = _random(section, file, limit)
    seeds = _seeds(section, file, limit)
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
    items = section.get("metrics")
    for i, (column, _) in enumerate(metrics):
        if column in seen:
            _fail(f"column {column!r}: a swept parameter has this name", file,
                  items.line_of(i), f"sweep.metrics[{i}]")
    runs = max(count, 1) * max(len(seeds), 1) * max(len(choices), 1)
    for _, values in grid:
        runs *= len(values)
    if runs > limit:
        _fail(_over(runs, limit), file, section.line_of("max_runs") or section.line,
              "sweep.max_runs" if "max_runs" in section else "sweep")
    spec = SweepSpec(name=study_name.strip(), file=file, diagram=diagram,
                     fixed={k: (float(v) if _is_number(v) else v) for k, v in fixed.items()},
                     grid=grid, random_count=count, random_seed=random_seed, ranges=ranges,
                     seeds=seeds, stop_time=None if stop_time is None else float(stop_time),
                     chunk=chunk, choices=choices, metrics=metrics,
                     allow_paths=allowed_folders(allow_paths))
    if check:
        _check_parameters(spec, section, file)
    return spec
