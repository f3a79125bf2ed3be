"""The ``sweep:`` section of a study file: what to run, read and checked.

A study declares a sweep (paths relative to the study file)::

    study: belt_speed_sweep
    sweep:
      diagram: ../diagrams/engagement.yaml   # required
      set: {catch_tolerance: 0.01}            # overrides every run shares (optional)
      grid:                                   # every combination of these (optional)
        v_belt: [0.5, 1.0, 1.5]               #   parameter paths as `--set` names them
        guidance.v_Pe: [3.0, 4.25]
      random:                                 # points drawn uniformly (optional)
        count: 100
        seed: 7                               #   the draws are a function of this seed
        ranges: {x_P0: [-1.0, -0.5]}          #   [low, high) per parameter
      seeds: [1, 2, 3]                        # or {first: 1, count: 20} (optional)
      stop_time: 2.0                          # s, overrides the diagram's (optional)
      chunk: 64                               # runs per chunk of work (optional)

The runs are the product grid x random x seeds (each part absent counts as one case);
``seeds`` sets the diagram's ``seed`` parameter. Every problem is a
:class:`~beltsync.errors.DiagramError` naming the study file, the line and the field;
every parameter path is checked against the diagram (with its first value) before
anything runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.spec import check_keys
from beltsync.diagram.yamlio import LineDict, LineList, load_yaml
from beltsync.errors import BeltsyncError, DiagramError

__all__ = ["SweepSpec", "load_sweep", "SEED_LIMIT"]

SEED_LIMIT = 2 ** 53          # the diagram seeds' range (beltsync.primitives.sources)
_KEYS = ("diagram", "set", "grid", "random", "seeds", "stop_time", "chunk")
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
        return n * max(self.random_count, 1) * max(len(self.seeds), 1)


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


def _grid(section: LineDict, file: str) -> tuple:
    grid = _mapping(section, "grid", file, "sweep.grid")
    if grid is None:
        return ()
    out = []
    for name, values in grid.items():
        where = f"sweep.grid.{name}"
        _parameter_name(name, file, grid.line_of(name), where)
        if not isinstance(values, LineList) or not values:
            _fail("expected a non-empty list of values", file, grid.line_of(name), where)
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


def _check_parameters(spec: SweepSpec, section: LineDict, file: str) -> None:
    """Load the diagram once per swept parameter (its first value, with the fixed
    overrides) so that an unknown path or a bad value names the study's line."""
    from beltsync.diagram.resolve import load_model
    grid = section.get("grid") or {}
    ranges = (section.get("random") or {}).get("ranges") or {}
    try:
        load_model(spec.diagram, dict(spec.fixed))
    except BeltsyncError as error:
        _fail(f"the diagram with these overrides does not load: {error}", file,
              section.line_of("set"), "sweep.set")
    trials = [(name, values[0], grid.line_of(name), f"sweep.grid.{name}")
              for name, values in spec.grid]
    trials += [(name, low, ranges.line_of(name), f"sweep.random.ranges.{name}")
               for name, low, _ in spec.ranges]
    if spec.seeds:
        trials.append(("seed", float(spec.seeds[0]), section.line_of("seeds"), "sweep.seeds"))
    for name, value, line, where in trials:
        try:
            load_model(spec.diagram, {**spec.fixed, name: value})
        except BeltsyncError as error:
            _fail(f"the diagram does not take {name} = {value!r}: {error}", file, line,
                  where)


def load_sweep(path: str | Path, check: bool = True) -> SweepSpec:
    """Read the ``sweep:`` section of the study file `path`.

    Parameters
    ----------
    path : str or Path
        The study file.
    check : bool
        Also load the diagram with each swept parameter (default), so that a bad path or
        value fails here.

    Raises
    ------
    DiagramError
        ``FILE:LINE: FIELD: what is wrong`` for the first problem.
    """
    file = str(path)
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
    raw = section.get("diagram")
    if not isinstance(raw, str) or not raw.strip():
        _fail("expected a diagram file name", file, section.line_of("diagram"),
              "sweep.diagram")
    diagram = (Path(path).parent / raw).resolve()
    if not diagram.is_file():
        _fail(f"no diagram {raw!r} (looked for {diagram})", file,
              section.line_of("diagram"), "sweep.diagram")
    fixed = _mapping(section, "set", file, "sweep.set") or {}
    for key, value in fixed.items():
        _parameter_name(key, file, fixed.line_of(key), f"sweep.set.{key}")
        if not (_is_number(value) or (isinstance(value, str) and value.strip())):
            _fail(f"value {value!r}: expected a number or an expression", file,
                  fixed.line_of(key), f"sweep.set.{key}")
    grid = _grid(section, file)
    count, random_seed, ranges = _random(section, file)
    seeds = _seeds(section, file)
    if not (grid or count or seeds):
        _fail("a sweep needs grid, random or seeds", file, section.line, "sweep")
    seen = {}
    for where, names in (("grid", [n for n, _ in grid]),
                         ("random.ranges", [r[0] for r in ranges]),
                         ("set", list(fixed))):
        for name in names:
            if name in seen:
                lines = {"grid": section.get("grid"), "set": fixed,
                         "random.ranges": (section.get("random") or {}).get("ranges")}
                _fail(f"{name} is also given in sweep.{seen[name]}", file,
                      lines[where].line_of(name), f"sweep.{where}.{name}")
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
    spec = SweepSpec(name=study_name.strip(), file=file, diagram=str(diagram),
                     fixed={k: (float(v) if _is_number(v) else v) for k, v in fixed.items()},
                     grid=grid, random_count=count, random_seed=random_seed, ranges=ranges,
                     seeds=seeds, stop_time=None if stop_time is None else float(stop_time),
                     chunk=chunk)
    if check:
        _check_parameters(spec, section, file)
    return spec
