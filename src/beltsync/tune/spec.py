"""Tuning studies: what to tune, toward what, under which constraints (docs/tuning.md).

A tuning study is a YAML file (or the same structure as a dict, for ``Model.tune``)::

    tune: dc_motor_tuning                 # the study's name
    diagram: ../diagrams/examples/dc_motor.yaml
    set: {v_max: 24}                      # fixed overrides (optional)
    parameters:                           # what to tune, as --set names them
      kp: {initial: 100, lower: 1, upper: 5000, scale: log}
      ki: {initial: 200, lower: 1, upper: 50000, scale: log}
    objective:                            # a weighted sum of terms (one term: a mapping)
      - {metric: settling_time, signal: speed, reference: 1}
    constraints:
      - {step: speed, reference: 1, overshoot: 5}
      - {margin: phase_margin, break_at: motor.y, min: 60}
      - {signal: voltage, lower: -24, upper: 24}
    robust: {combine: worst, seeds: [1, 2, 3]}     # optional
    optimizer: {method: nelder-mead, max_evaluations: 300}

:func:`load_tuning` reads and checks it: every error is one line naming the file, the
line and the field (exit status 2 on the command line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from beltsync.diagram.yamlio import line_of, load_yaml
from beltsync.errors import DiagramError
from beltsync.resources import find_diagram, find_study

__all__ = ["Parameter", "Term", "Constraint", "Scenario", "TuneSpec", "load_tuning",
           "tuning_from_dict", "INTEGRALS", "STEP_METRICS", "MARGIN_METRICS", "METHODS"]

#: Integral objectives of a logged signal y (minus its target r), over the run:
#: ise = int (y - r)^2 dt, iae = int |y - r| dt, itae = int t |y - r| dt,
#: energy = int y^2 dt (a control signal's energy; the target is ignored).
INTEGRALS = ("ise", "iae", "itae", "energy")
#: Step metrics of a logged signal against its step's final value (``reference``):
#: 10-90 % rise time (s), 2 % settling time (s), overshoot (%), the steady-state error
#: |y(end) - reference| and the peak time (s).
STEP_METRICS = ("rise_time", "settling_time", "overshoot", "steady_state_error",
                "peak_time")
#: Loop metrics at a break point (``beltsync bode --break``): phase margin (deg), gain
#: margin (dB), gain crossover (rad/s), closed-loop -3 dB bandwidth (rad/s).
MARGIN_METRICS = {"phase_margin": "phase_margin", "gain_margin": "gain_margin_db",
                  "crossover": "gain_crossover", "bandwidth": "closed_loop_bandwidth"}
#: Optimizers: scipy's Nelder-Mead, Powell and differential evolution, and L-BFGS-B on
#: gradients from forward differences evaluated as one batched run (``gradient``).
METHODS = ("nelder-mead", "powell", "differential-evolution", "gradient")
#: Step envelope bounds a ``step:`` constraint may give (each an upper bound).
ENVELOPE = ("overshoot", "rise_time", "settling_time", "steady_state_error")
#: Largest number of evaluations a study may ask for.
MAX_EVALUATIONS = 100_000


@dataclass(frozen=True)
class Parameter:
    """A tuned parameter: its ``--set`` name, bounds, initial value and scale (``log``:
    searched in log10; else a positive number, the search's unit step)."""

    name: str
    initial: float
    lower: float
    upper: float
    log: bool
    scale: float
    line: int | None = None


@dataclass(frozen=True)
class Term:
    """One objective term: ``kind`` (``integral``, ``step``, ``margin``, ``peak``,
    ``final``, ``engagement``), what it measures (``what``: an integral or metric name), of which
    ``signal`` (or break point), with ``weight``, ``target``/``reference``, ``window``."""

    kind: str
    what: str
    signal: str
    weight: float = 1.0
    target: float = 0.0
    window: tuple | None = None
    line: int | None = None
    overrides: tuple = ()              # margins: (name, value) pairs for the analysis

    @property
    def name(self) -> str:
        return f"{self.what}({self.signal})"


@dataclass(frozen=True)
class Constraint:
    """A requirement, its slack >= 0 when met: ``kind`` ``step`` (step metric ``what``
    of ``signal`` against ``reference`` at most ``upper``; a ``step:`` entry gives one
    per bound), ``margin`` (``what`` at least ``lower``), ``signal`` (within
    ``lower``..``upper`` over ``window``), ``engagement`` (engagement metric ``what``
    within ``lower``..``upper``)."""

    name: str
    kind: str
    signal: str
    what: str = ""
    lower: float | None = None
    upper: float | None = None
    reference: float = 1.0
    window: tuple | None = None
    line: int | None = None
    overrides: tuple = ()              # margins: (name, value) pairs for the analysis


@dataclass(frozen=True)
class Scenario:
    """One case every candidate is run in: a name, overrides, a seed (or None)."""

    name: str
    overrides: dict
    seed: int | None = None


@dataclass
class TuneSpec:
    """A checked tuning study (:func:`load_tuning`)."""

    name: str
    file: str
    diagram: Path
    overrides: dict
    parameters: list
    objective: list
    constraints: list
    scenarios: list
    combine: str = "mean"
    method: str = "nelder-mead"
    max_evaluations: int = 200
    tolerance: float = 1e-6
    seed: int = 0
    engine: str = "auto"
    description: str = ""
    stop_time: float | None = None
    step: float | None = None
    options: dict = field(default_factory=dict)


def _fail(message, file, line, where):
    raise DiagramError(message, file=file, line=line, field=where)


def _line(container, key):
    return line_of(container, key, getattr(container, "line", None))


def _number(container, key, file, where, default=None, required=False):
    value = container.get(key, None) if isinstance(container, dict) else None
    if value is None:
        if required:
            _fail(f"missing '{key}:'", file, getattr(container, "line", None),
                  f"{where}.{key}")
        return default
    if isinstance(value, str):              # YAML 1.1 reads 1e-4 (no dot) as a text
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(f"expected a number, got {value!r}", file, _line(container, key),
              f"{where}.{key}")
    value = float(value)
    if not math.isfinite(value):
        _fail(f"expected a finite number, got {value!r}", file, _line(container, key),
              f"{where}.{key}")
    return value


def _text(container, key, file, where, required=True, default=""):
    value = container.get(key)
    if value is None:
        if required:
            _fail(f"missing '{key}:'", file, getattr(container, "line", None),
                  f"{where}.{key}" if where else key)
        return default
    if not isinstance(value, str) or not value.strip():
        _fail(f"expected a text, got {value!r}", file, _line(container, key),
              f"{where}.{key}" if where else key)
    return value.strip()


def _mapping(value, file, line, where):
    if not isinstance(value, dict):
        _fail(f"expected a mapping, got {type(value).__name__}", file, line, where)
    return value


def _only(container, allowed, file, where):
    for key in container:
        if key not in allowed:
            _fail(f"unknown field '{key}' (expected {', '.join(allowed)})", file,
                  _line(container, key), f"{where}.{key}" if where else str(key))


def _window(container, file, where):
    raw = container.get("window")
    if raw is None:
        return None
    if (not isinstance(raw, list) or len(raw) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw)
            or not raw[0] < raw[1]):
        _fail(f"expected [start, end] in s with start < end, got {raw!r}", file,
              _line(container, "window"), f"{where}.window")
    return (float(raw[0]), float(raw[1]))


def _parameters(data, file):
    raw = data.get("parameters")
    if not isinstance(raw, dict) or not raw:
        _fail("expected a mapping of the parameters to tune (name: {initial, lower, "
              "upper})", file, _line(data, "parameters"), "parameters")
    out = []
    for name, entry in raw.items():
        where = f"parameters.{name}"
        entry = _mapping(entry, file, _line(raw, name), where)
        _only(entry, ("initial", "lower", "upper", "scale"), file, where)
        initial = _number(entry, "initial", file, where, required=True)
        lower = _number(entry, "lower", file, where, default=-math.inf)
        upper = _number(entry, "upper", file, where, default=math.inf)
        line = _line(raw, name)
        if not lower < upper:
            _fail(f"empty bounds: lower {lower:g} is not below upper {upper:g}", file,
                  line, where)
        if not lower <= initial <= upper:
            _fail(f"initial {initial:g} is outside the bounds [{lower:g}, {upper:g}]",
                  file, _line(entry, "initial"), f"{where}.initial")
        scale = entry.get("scale", None)
        log = scale == "log"
        if log:
            if lower <= 0:
                _fail(f"scale: log needs lower > 0, got {lower:g}", file,
                      _line(entry, "scale"), f"{where}.scale")
            step = 1.0
        elif scale is None:
            finite = math.isfinite(lower) and math.isfinite(upper)
            step = (upper - lower) / 10 if finite else max(abs(initial), 1.0)
        else:
            step = _number(entry, "scale", file, where)
            if step <= 0:
                _fail(f"expected 'log' or a positive number, got {scale!r}", file,
                      _line(entry, "scale"), f"{where}.scale")
        out.append(Parameter(str(name), initial, lower, upper, log, step, line))
    return out


def _term(entry, file, where):
    entry = _mapping(entry, file, getattr(entry, "line", None), where)
    weight = _number(entry, "weight", file, where, default=1.0)
    window = _window(entry, file, where)
    line = getattr(entry, "line", None)
    if "integral" in entry:
        _only(entry, ("integral", "signal", "target", "weight", "window"), file, where)
        what = _text(entry, "integral", file, where)
        if what not in INTEGRALS:
            _fail(f"unknown integral {what!r} (expected {', '.join(INTEGRALS)})", file,
                  _line(entry, "integral"), f"{where}.integral")
        return Term("integral", what, _text(entry, "signal", file, where), weight,
                    _number(entry, "target", file, where, default=0.0), window, line)
    if "peak" in entry:
        _only(entry, ("peak", "weight", "window"), file, where)
        return Term("peak", "peak", _text(entry, "peak", file, where), weight,
                    window=window, line=line)
    if "final" in entry:
        _only(entry, ("final", "weight"), file, where)
        return Term("final", "final", _text(entry, "final", file, where), weight,
                    line=line)
    if "metric" in entry:
        what = _text(entry, "metric", file, where)
        if what in STEP_METRICS:
            _only(entry, ("metric", "signal", "reference", "weight"), file, where)
            return Term("step", what, _text(entry, "signal", file, where), weight,
                        _number(entry, "reference", file, where, default=1.0), line=line)
        if what in MARGIN_METRICS:
            _only(entry, ("metric", "break_at", "weight", "set"), file, where)
            return Term("margin", what, _text(entry, "break_at", file, where), weight,
                        line=line, overrides=_analysis_set(entry, file, where))
        if what.startswith("engagement."):
            _only(entry, ("metric", "weight"), file, where)
            return Term("engagement", what.removeprefix("engagement."), "", weight,
                        line=line)
        _fail(f"unknown metric {what!r} (expected one of {', '.join(STEP_METRICS)}, "
              f"{', '.join(MARGIN_METRICS)} or engagement.NAME)", file,
              _line(entry, "metric"), f"{where}.metric")
    _fail(f"expected 'integral:', 'metric:', 'peak:' or 'final:' (got "
          f"{', '.join(map(str, entry))})", file, line, where)


def _analysis_set(entry, file, where) -> tuple:
    """The overrides a margin's linearization adds to the case's (``set:``): for
    example a reference step set to 0, so that the loop is analysed at rest."""
    raw = _mapping(entry.get("set", {}) or {}, file, _line(entry, "set"), f"{where}.set")
    return tuple((str(k), _override(v)) for k, v in raw.items())


def _objective(data, file):
    raw = data.get("objective")
    if isinstance(raw, dict):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        _fail("expected a term (integral:, metric: or final:) or a list of them", file,
              _line(data, "objective"), "objective")
    return [_term(entry, file, f"objective[{k}]") for k, entry in enumerate(raw)]


def _constraint(entry, file, where):
    entry = _mapping(entry, file, getattr(entry, "line", None), where)
    line = getattr(entry, "line", None)
    name = entry.get("name")
    if "step" in entry:
        _only(entry, ("name", "step", "reference", *ENVELOPE), file, where)
        signal = _text(entry, "step", file, where)
        bounds = [(k, _number(entry, k, file, where)) for k in ENVELOPE if k in entry]
        if not bounds:
            _fail(f"a step envelope needs at least one of {', '.join(ENVELOPE)}", file,
                  line, where)
        reference = _number(entry, "reference", file, where, default=1.0)
        if reference == 0:
            _fail("the step's final value must not be 0", file, _line(entry, "reference"),
                  f"{where}.reference")
        prefix = f"{name}." if name else ""
        return [Constraint(f"{prefix}{metric}({signal})", "step", signal, metric,
                           upper=bound, reference=reference, line=_line(entry, metric))
                for metric, bound in bounds]
    if "margin" in entry:
        _only(entry, ("name", "margin", "break_at", "min", "set"), file, where)
        what = _text(entry, "margin", file, where)
        if what not in MARGIN_METRICS:
            _fail(f"unknown margin {what!r} (expected {', '.join(MARGIN_METRICS)})", file,
                  _line(entry, "margin"), f"{where}.margin")
        signal = _text(entry, "break_at", file, where)
        return [Constraint(str(name or f"{what}({signal})"), "margin", signal, what,
                           lower=_number(entry, "min", file, where, required=True),
                           line=line, overrides=_analysis_set(entry, file, where))]
    if "signal" in entry:
        _only(entry, ("name", "signal", "lower", "upper", "window"), file, where)
        signal = _text(entry, "signal", file, where)
        lower = _number(entry, "lower", file, where)
        upper = _number(entry, "upper", file, where)
        if lower is None and upper is None:
            _fail("a signal bound needs lower:, upper: or both", file, line, where)
        if lower is not None and upper is not None and not lower < upper:
            _fail(f"empty bounds: lower {lower:g} is not below upper {upper:g}", file,
                  line, where)
        return [Constraint(str(name or f"bounds({signal})"), "signal", signal,
                           lower=lower, upper=upper, window=_window(entry, file, where),
                           line=line)]
    if "engagement" in entry:
        _only(entry, ("name", "engagement", "lower", "upper"), file, where)
        what = _text(entry, "engagement", file, where)
        lower = _number(entry, "lower", file, where)
        upper = _number(entry, "upper", file, where)
        if lower is None and upper is None:
            _fail("an engagement bound needs lower:, upper: or both", file, line, where)
        return [Constraint(str(name or f"engagement.{what}"), "engagement", "", what,
                           lower=lower, upper=upper, line=line)]
    _fail(f"expected 'step:', 'margin:', 'signal:' or 'engagement:' (got "
          f"{', '.join(map(str, entry))})", file, line, where)


def _scenarios(data, file):
    raw = data.get("robust")
    if raw is None:
        return [Scenario("nominal", {})], "mean"
    raw = _mapping(raw, file, _line(data, "robust"), "robust")
    _only(raw, ("combine", "seeds", "scenarios", "samples"), file, "robust")
    combine = raw.get("combine", "mean")
    if combine not in ("mean", "worst"):
        _fail(f"expected mean or worst, got {combine!r}", file, _line(raw, "combine"),
              "robust.combine")
    base = [Scenario("nominal", {})]
    if "scenarios" in raw:
        items = raw["scenarios"]
        if not isinstance(items, list) or not items:
            _fail("expected a list of {name, set}", file, _line(raw, "scenarios"),
                  "robust.scenarios")
        base = []
        for k, item in enumerate(items):
            where = f"robust.scenarios[{k}]"
            item = _mapping(item, file, getattr(items, "line", None), where)
            _only(item, ("name", "set"), file, where)
            overrides = _mapping(item.get("set", {}), file, _line(item, "set"),
                                 f"{where}.set")
            base.append(Scenario(_text(item, "name", file, where),
                                 {str(k2): _override(v) for k2, v in overrides.items()}))
    if "samples" in raw:
        base = [Scenario(f"{b.name} {s.name}" if len(base) > 1 else s.name,
                         {**b.overrides, **s.overrides}) for b in base
                for s in _samples(raw["samples"], file, _line(raw, "samples"))]
    if "seeds" in raw:
        seeds = raw["seeds"]
        if (not isinstance(seeds, list) or not seeds
                or any(isinstance(s, bool) or not isinstance(s, int) or s < 0
                       for s in seeds)):
            _fail(f"expected a list of whole numbers >= 0, got {seeds!r}", file,
                  _line(raw, "seeds"), "robust.seeds")
        base = [Scenario(f"{s.name} seed {seed}" if len(base) > 1 else f"seed {seed}",
                         s.overrides, int(seed)) for s in base for seed in seeds]
    return base, combine


def _samples(raw, file, line) -> list:
    """``samples: {count: N, seed: S, parameters: {name: [low, high]}}``: N parameter
    sets drawn uniformly in the ranges (numpy's default generator seeded with S), the
    same sets for every candidate."""
    where = "robust.samples"
    raw = _mapping(raw, file, line, where)
    _only(raw, ("count", "seed", "parameters"), file, where)
    count = _number(raw, "count", file, where, required=True)
    if count != int(count) or not 1 <= count <= 10_000:
        _fail("expected a whole number from 1 to 10000", file, _line(raw, "count"),
              f"{where}.count")
    seed = _number(raw, "seed", file, where, default=0)
    ranges = _mapping(raw.get("parameters"), file, _line(raw, "parameters"),
                      f"{where}.parameters")
    checked = {}
    for name, pair in ranges.items():
        if (not isinstance(pair, list) or len(pair) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in pair)
                or not pair[0] <= pair[1]):
            _fail(f"expected [low, high] with low <= high, got {pair!r}", file,
                  _line(ranges, name), f"{where}.parameters.{name}")
        checked[str(name)] = (float(pair[0]), float(pair[1]))
    import numpy as np
    rng = np.random.default_rng(int(seed))
    out = []
    for k in range(int(count)):
        values = {n: repr(float(rng.uniform(lo, hi))) for n, (lo, hi) in checked.items()}
        out.append(Scenario(f"sample {k + 1}", values))
    return out


def _override(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return value if isinstance(value, str) else repr(value)


def _optimizer(data, file):
    raw = data.get("optimizer", {}) or {}
    raw = _mapping(raw, file, _line(data, "optimizer"), "optimizer")
    _only(raw, ("method", "max_evaluations", "tolerance", "seed", "engine", "stop_time",
                "step"), file, "optimizer")
    method = raw.get("method", "nelder-mead")
    if method not in METHODS:
        _fail(f"unknown method {method!r} (expected {', '.join(METHODS)})", file,
              _line(raw, "method"), "optimizer.method")
    evaluations = _number(raw, "max_evaluations", file, "optimizer", default=200)
    if evaluations != int(evaluations) or not 1 <= evaluations <= MAX_EVALUATIONS:
        _fail(f"expected a whole number from 1 to {MAX_EVALUATIONS}, got "
              f"{raw.get('max_evaluations')!r}", file, _line(raw, "max_evaluations"),
              "optimizer.max_evaluations")
    tolerance = _number(raw, "tolerance", file, "optimizer", default=1e-6)
    if tolerance <= 0:
        _fail("expected a positive number", file, _line(raw, "tolerance"),
              "optimizer.tolerance")
    seed = _number(raw, "seed", file, "optimizer", default=0)
    engine = raw.get("engine", "auto")
    if engine not in ("auto", "compiled", "python", "reference"):
        _fail(f"unknown engine {engine!r}", file, _line(raw, "engine"), "optimizer.engine")
    stop = _number(raw, "stop_time", file, "optimizer")
    if stop is not None and stop <= 0:
        _fail("expected a positive stop time (s)", file, _line(raw, "stop_time"),
              "optimizer.stop_time")
    step = _number(raw, "step", file, "optimizer")
    if step is not None and step <= 0:
        _fail("expected a positive solver step (s)", file, _line(raw, "step"),
              "optimizer.step")
    return method, int(evaluations), tolerance, int(seed), engine, stop, step


def tuning_from_dict(data: dict, file: str = "<dict>", base: Path | None = None,
                     diagram: Path | None = None) -> TuneSpec:
    """Check a tuning study given as data (the structure of the YAML file).

    Parameters
    ----------
    data : dict
        The study (LineDict from the YAML reader gives lines in messages).
    file : str
        The name messages give.
    base : Path, optional
        The folder a relative ``diagram:`` is taken from (default: the working folder).
    diagram : Path, optional
        The diagram, when the caller has it already (``Model.tune``); then
        ``diagram:`` must not be given.
    """
    if not isinstance(data, dict):
        _fail("expected a mapping (tune:, diagram:, parameters:, objective:)", file, None,
              "")
    _only(data, ("tune", "description", "diagram", "set", "parameters", "objective",
                 "constraints", "robust", "optimizer"), file, "")
    name = _text(data, "tune", file, "", required=diagram is None, default="tuning")
    if diagram is None:
        raw = _text(data, "diagram", file, "")
        candidate = (Path(base or ".") / raw)
        path = candidate if candidate.is_file() else find_diagram(raw)
        if not Path(path).is_file():
            _fail(f"no diagram {raw!r} (looked for {candidate.resolve()})", file,
                  _line(data, "diagram"), "diagram")
        diagram = Path(path).resolve()
    overrides = _mapping(data.get("set", {}) or {}, file, _line(data, "set"), "set")
    raw_constraints = data.get("constraints", []) or []
    if not isinstance(raw_constraints, list):
        _fail("expected a list of constraints", file, _line(data, "constraints"),
              "constraints")
    scenarios, combine = _scenarios(data, file)
    method, evaluations, tolerance, seed, engine, stop, step = _optimizer(data, file)
    spec = TuneSpec(
        name=name, file=file, diagram=Path(diagram),
        overrides={str(k): _override(v) for k, v in overrides.items()},
        parameters=_parameters(data, file), objective=_objective(data, file),
        constraints=[c for k, entry in enumerate(raw_constraints)
                     for c in _constraint(entry, file, f"constraints[{k}]")],
        scenarios=scenarios, combine=combine, method=method,
        max_evaluations=evaluations, tolerance=tolerance, seed=seed, engine=engine,
        description=str(data.get("description", "") or "").strip(), stop_time=stop,
        step=step)
    for p in spec.parameters:
        if spec.method == "differential-evolution" and not (
                math.isfinite(p.lower) and math.isfinite(p.upper)):
            _fail("differential-evolution needs a finite lower and upper bound", file,
                  p.line, f"parameters.{p.name}")
        if p.name in spec.overrides:
            _fail(f"{p.name} is tuned and also fixed here: remove it from one of them",
                  file, _line(overrides, p.name), f"set.{p.name}")
    seen = set()
    for c in spec.constraints:
        if c.name in seen:
            _fail(f"two constraints named {c.name!r}", file, c.line, "constraints")
        seen.add(c.name)
    names = [p.name for p in spec.parameters]
    for k, p in enumerate(spec.parameters):
        if p.name in names[:k]:
            _fail(f"parameter {p.name!r} given twice", file, p.line, f"parameters.{p.name}")
    return spec


def load_tuning(path) -> TuneSpec:
    """Read and check the tuning study in `path` (a file, or a packaged study's name:
    ``dc_motor_tuning`` -> ``studies/dc_motor_tuning.yaml``)."""
    path = Path(find_study(path))
    data = load_yaml(path)
    return tuning_from_dict(data, str(path), base=path.parent)
