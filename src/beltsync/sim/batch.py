"""Batched ensembles: many runs of one diagram structure, compiled, on every core.

:func:`simulate_batch` runs a model for a list of cases (seeds and/or parameter
overrides): each case is the model loaded with its overrides, exactly as a run on its
own would load it; every case must have the structure of the first (the same blocks,
wiring and parameter types: only values differ). The first case is loaded from its
file; the others are derived from it (:mod:`beltsync.sim.rederive`: only what a
changed override reaches is evaluated again, the same values as a load) or, where
that cannot be, loaded too. The compiled engine runs the cases in chunks on worker
threads, one per core (:mod:`beltsync.sim.batch_threads`: the generated module's loop
``run_batch_serial`` of :mod:`beltsync.sim.steploop`, called without the GIL), while
the calling thread prepares the next chunks and finishes those done. Without
``log=True`` no run keeps its rows: each keeps its last row and the smallest and
largest value of every logged signal, so the memory of a batch does not grow with the
runs' length, only with the number of cases (a few numbers each).

What surrounds the loop is the same code as a single run's
(:func:`beltsync.sim.semantics.ending`: the stop reason, its message, the crossing
located inside the last step), so each case's stop reason, stop time and logged
values are bit for bit those of :func:`beltsync.sim.run.simulate` on that case.

A model the compiled engine cannot run (a variable-step solver, a block numba cannot
compile) is run case after case on the engine `simulate` would choose, with the same
result arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from beltsync.diagram.resolve import resolve_spec
from beltsync.diagram.scopes import raw_overrides
from beltsync.diagram.spec import load_spec
from beltsync.errors import SimulationError
from beltsync.numerics import get_solver, is_fixed_step
from beltsync.sim.batch_threads import ChunkRuns, token, typed_params
from beltsync.sim.compiled import fast_call
from beltsync.sim.layout import make_layout
from beltsync.sim.numba_support import type_key
from beltsync.sim.rederive import (CaseDeriver, NeedsResolution, StructureChanged,
                                   rules_for)
from beltsync.sim.results import Run
from beltsync.sim.run import compiled_runner, input_vector, run_settings, simulate
from beltsync.sim.semantics import Rules, ending, finish

__all__ = ["simulate_batch", "BatchResult", "batch_cases"]


@dataclass
class BatchResult:
    """Per-case results of :func:`simulate_batch`, case ``i`` at index ``i``.

    Attributes
    ----------
    overrides : list of dict
        Each case's overrides (the seed as ``"seed"``).
    seed : list
        Each case's diagram seed (or None).
    stop_reason : list of str
        As :attr:`Run.stop_reason`.
    stop_time : ndarray, shape (n_cases,)
        When each run ended (s).
    message : list of str
        One line per run.
    final, minimum, maximum : dict of ndarray
        Per logged signal label: its last logged value, smallest and largest over the
        run (the rows a single run logs, the located crossing included), shape
        ``(n_cases,)`` or ``(n_cases, size)``.
    results : list of Run or None
        With ``log=True``: each case's whole result, as ``simulate`` gives it.
    engine : str
        ``"compiled"`` (one call for every case) or the engine run case by case.
    """

    overrides: list
    seed: list
    stop_reason: list
    stop_time: np.ndarray
    message: list
    final: dict
    minimum: dict
    maximum: dict
    results: list | None = None
    engine: str = "compiled"
    _columns: dict = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return len(self.stop_reason)

    def metrics(self) -> dict:
        """``LABEL_final``, ``LABEL_min``, ``LABEL_max`` (``LABEL1_...`` per element of a
        vector signal) of every logged signal, each an array of shape (n_cases,)."""
        out = {}
        for label in self.final:
            for suffix, table in (("final", self.final), ("min", self.minimum),
                                  ("max", self.maximum)):
                values = table[label]
                if values.ndim == 1:
                    out[f"{label}_{suffix}"] = values
                else:
                    for i in range(values.shape[1]):
                        out[f"{label}{i + 1}_{suffix}"] = values[:, i]
        return out


def batch_cases(seeds=None, overrides=None) -> list:
    """The overrides of each case: ``overrides[i]`` (dicts of ``load_model``
    overrides) with ``seeds[i]`` as the diagram parameter ``seed``; either may be
    omitted, and both, when given, have one entry per case.

    Raises
    ------
    SimulationError
        For lists of different lengths, or no case at all.
    """
    seeds = None if seeds is None else list(seeds)
    overrides = None if overrides is None else [dict(o or {}) for o in overrides]
    if seeds is not None and overrides is not None and len(seeds) != len(overrides):
        raise SimulationError(f"seeds has {len(seeds)} entries and overrides "
                              f"{len(overrides)}: give one of each per case")
    n = len(seeds) if seeds is not None else len(overrides) if overrides is not None else 0
    if n == 0:
        raise SimulationError("a batch needs at least one case (seeds or overrides)")
    cases = overrides if overrides is not None else [{} for _ in range(n)]
    if seeds is not None:
        for case, seed in zip(cases, seeds):
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
                raise SimulationError(f"a seed must be a whole number, got {seed!r}")
            case["seed"] = str(int(seed))
    return cases


def _default_loader(model):
    """``load_model`` of the model's file with a case's overrides, without its check for
    algebraic loops: ``make_layout`` flattens each case again (and raises the same
    errors), so the check would flatten every case twice. The loader's
    ``batch_overrides`` (none) are what it adds to a case's own: a batch derives the
    cases after the first from it (:mod:`beltsync.sim.rederive`)."""
    path = getattr(model.spec, "file", None)
    if not path or str(path).startswith("<"):
        raise SimulationError("this model was not loaded from a file: pass loader= "
                              "(a function of the overrides returning the case's model)")

    def load(overrides):
        return resolve_spec(load_spec(path, kind="diagram"), raw_overrides(overrides), [])
    load.batch_overrides = {}
    return load


def _structure(layout, rules, params) -> tuple:
    """What must be the same in every case of a batch: the compiled code and the loop's
    structural arguments."""
    return (type_key(params), tuple(layout.flat.order),
            tuple(tuple(g.tolist()) for g in layout.gathers),
            tuple(layout.x_offsets.tolist()), tuple(layout.y_offsets.tolist()),
            tuple(layout.held), tuple(rules.log_index.tolist()), rules.stop_index,
            rules.sign, tuple(rules.flag_index.tolist()), tuple(rules.columns))


def simulate_batch(model, seeds=None, overrides=None, *, models=None,
                   engine: str = "compiled",
                   inputs=None, solver: str | None = None, step: float | None = None,
                   stop_time: float | None = None, log: bool = False, loader=None,
                   threads: int | None = None, progress=None) -> BatchResult:
    """Run `model` once per case (see the module docstring).

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        A resolved diagram (:func:`beltsync.diagram.resolve.load_model`): the structure,
        solver settings and file of every case.
    seeds : sequence of int, optional
        Each case's diagram seed.
    overrides : sequence of dict, optional
        Each case's overrides, as ``load_model`` takes them (``{"v_belt": "1.0"}``).
    models : sequence of beltsync.diagram.tree.Subsystem, optional
        Each case's model, loaded already (instead of `seeds` and `overrides`).
    engine : {"compiled", "auto", "python", "reference"}
        ``compiled`` and ``auto``: all cases in one compiled call (or case by case on
        the python engine if the model cannot be compiled); ``python`` and
        ``reference``: case by case on that engine.
    inputs : array_like, optional
        The diagram inputs, held for every run (default zeros).
    solver, step, stop_time : optional
        Override the diagram's solver settings, for every case.
    log : bool
        Keep every run's logged rows (``BatchResult.results``); memory then grows with
        the number of cases times the steps.
    loader : callable, optional
        ``loader(overrides) -> Subsystem`` for a case; default: ``load_model`` of the
        model's file with the case's overrides. A loader with an attribute
        ``batch_overrides`` (a dict: the overrides it adds to each case's, a case's
        own winning) lets the compiled batch derive the cases after the first from
        the first (:mod:`beltsync.sim.rederive`: the same parameters, without
        resolving each case); any other loader is called for every case.
    threads : int, optional
        Worker threads of the compiled runs (default numba's number of threads for
        the calling thread: every core, or ``numba.set_num_threads``'). 1 runs the
        cases one after the other in the calling thread: what a worker process of a
        pool should ask (one process per core).
    progress : callable, optional
        As for :func:`beltsync.sim.run.simulate` (told before a compile).

    Returns
    -------
    BatchResult

    Raises
    ------
    SimulationError
        For a case whose structure differs from the first's, or bad settings.
    """
    if models is not None:
        models = list(models)
        if not models:
            raise SimulationError("a batch needs at least one case")
        cases = [{} for _ in models]
        load = None
        first = models[0]
    else:
        cases = batch_cases(seeds, overrides)
        load = loader or _default_loader(model)
        first = load(cases[0])
    method, step, stop_time = run_settings(first, solver, step, stop_time)
    if first.algebraic_loops:          # each run keeps its loops' memory: case by case
        models = models or [first] + [load(case) for case in cases[1:]]
        return _one_by_one(models, cases, engine, inputs, method, step, stop_time, log,
                           keep_engine=True)
    if engine not in ("compiled", "auto") or not is_fixed_step(method) or callable(inputs):
        models = models or [first] + [load(case) for case in cases[1:]]
        return _one_by_one(models, cases, engine, inputs, method, step, stop_time, log)
    runner = compiled_runner(first, step, method, progress)
    if runner is None:
        models = models or [first] + [load(case) for case in cases[1:]]
        return _one_by_one(models, cases, "python", inputs, method, step, stop_time, log)
    base = getattr(load, "batch_overrides", None)
    prepared = _Prepared(runner, first, step)
    deriver = None
    if base is not None and len(cases) > 1:
        deriver = CaseDeriver(first, {**base, **cases[0]}, runner.layout, runner.rules)
    u = input_vector(inputs, runner.layout)
    n = len(cases)
    n_threads = _threads(threads)
    chunk = max(1, min(_CHUNK, n // (4 * n_threads))) if n_threads > 1 else n
    collect = _Collector(runner, cases, prepared, u, method, step, stop_time, log)
    with ChunkRuns(runner, method, step, stop_time, u, log, n_threads) as runs:
        given, taken = [], 0        # chunk starts given to the runs, and collected
        for i in range(1, n + 1):
            if i < n:
                if models is not None:
                    prepared.add_model(i, models[i], cases[i])
                else:
                    prepared.add(i, cases[i], deriver,
                                 {**base, **cases[i]} if deriver else None, load)
            ready, start = min(i + 1, n), len(given) * chunk
            if ready - start >= chunk or (i == n and ready > start):
                runs.submit(start, *prepared.chunk(start, min(start + chunk, ready)))
                given.append(start)
            while taken < len(given):          # finish the chunks done meanwhile
                outcome = runs.outcome(given[taken], wait=i == n)
                if outcome is None:
                    break
                collect.add(given[taken], outcome)
                taken += 1
    return collect.result()


#: Cases per chunk of a batch (at most): about 30 ms of runs of the engagement, small
#: enough that the cores end together, large enough that a chunk's call costs little.
_CHUNK = 8


def _threads(threads: int | None) -> int:
    """Worker threads of a batch: `threads`, default numba's number for this thread."""
    if threads is not None:
        return max(1, int(threads))
    import numba
    return max(1, numba.get_num_threads())


class _Prepared:
    """Every case's run arguments, filled case by case: the parameter tuples, initial
    states and stop conditions (handed to the runs a chunk at a time, :meth:`chunk`),
    and each case's layout and rules (the first case's objects, unless a case had to
    be loaded on its own)."""

    def __init__(self, runner, first, step):
        layout, rules = runner.layout, runner.rules
        self.step, self.first = step, first
        self.layouts, self.rules = [layout], [rules]
        self.params = [runner.params]
        self.x0s = [runner._x0]
        self.thresholds, self.afters = [rules.threshold], [rules.after]
        self.seeds = [_seed(first.params.get("seed"))]
        self.reference = _structure(layout, rules, runner.params)

    def add(self, i: int, case: dict, deriver, merged: dict | None, load) -> None:
        """Case `i`: derived from the first (`merged`: its overrides with the
        loader's), or loaded with `load` when it cannot be."""
        if deriver is not None:
            try:
                derived = deriver.derive(merged)
            except StructureChanged as error:
                raise SimulationError(
                    f"case {i} ({_case_text(case)}) changes the structure of block "
                    f"{error.args[0]!r} (ports, sizes, states, sample time or parameter "
                    "types); a batch holds cases of one structure: run it on its own"
                ) from None
            except NeedsResolution:
                derived = None
            if derived is not None:
                layout = self.layouts[0]
                self._append(layout, rules_for(self.rules[0], derived, self.first, layout),
                             derived.params, derived.x0, derived.seed)
                return
        self.add_model(i, load(case), case)

    def add_model(self, i: int, model, case: dict) -> None:
        """Case `i` from its resolved `model` (its structure checked)."""
        layout = make_layout(model, self.step)
        rules = Rules(model, layout)
        params = tuple(leaf.block.params for leaf in layout.flat.leaves)
        if _structure(layout, rules, params) != self.reference:
            raise SimulationError(f"case {i} ({_case_text(case)}) changes the diagram's "
                                  "structure (blocks, wiring, sizes or parameter types); "
                                  "a batch holds cases of one structure: run it on its own")
        self._append(layout, rules, params, layout.initial_state(),
                     model.params.get("seed"))

    def chunk(self, start: int, stop: int) -> tuple:
        """The run arguments of cases ``start .. stop - 1``: their parameter tuples in
        numba's typed list, initial states (n, n_states), thresholds and arming times."""
        x0s = np.empty((stop - start, self.x0s[0].size))
        for c in range(start, stop):
            x0s[c - start] = self.x0s[c]
        return (typed_params(self.params[start:stop]), x0s,
                np.array(self.thresholds[start:stop], dtype=float),
                np.array(self.afters[start:stop], dtype=float))

    def _append(self, layout, rules, params, x0, seed) -> None:
        self.layouts.append(layout)
        self.rules.append(rules)
        self.params.append(params)
        self.x0s.append(x0)
        self.thresholds.append(rules.threshold)
        self.afters.append(rules.after)
        self.seeds.append(_seed(seed))


def _vector(a) -> np.ndarray:
    """`a` as a C-contiguous float vector (what the compiled functions take)."""
    return np.ascontiguousarray(a, dtype=float).reshape(-1)


def _seed(seed):
    return int(seed) if isinstance(seed, float) else seed


def _settings_text(case) -> str:
    return ", ".join(f"{k}={v}" for k, v in case.items())


_case_text = _settings_text


class _Collector:
    """The BatchResult of the chunks' outcomes (``run_batch_serial``'s): each case finished
    as a single run is (:func:`ending`, or :func:`finish` with `log`)."""

    def __init__(self, runner, cases, prepared, u, method, step, stop_time, log):
        self.cases, self.prepared, self.log = cases, prepared, log
        self.method, self.step, self.stop_time = method, step, stop_time
        _, self.tableau = get_solver(method)
        n, width = len(cases), prepared.rules[0].log_index.size
        self.reasons, self.messages = [None] * n, [None] * n
        self.results = [None] * n if log else None
        self.stops = np.zeros(n)
        self.final, self.low, self.high = (np.zeros((n, width)) for _ in range(3))
        self.u_of = lambda _t: u  # noqa: E731
        self.functions = (fast_call(runner.module, "signals"),
                          fast_call(runner.module, "derivatives"), token(runner._key))

    def add(self, start: int, outcome) -> None:
        """The cases of the chunk from `start`."""
        status, rows, t_last, h_last, x_last, x_end, k_last, times, table, extremes = \
            outcome
        layouts, rules, params = (self.prepared.layouts, self.prepared.rules,
                                  self.prepared.params)
        u_of, tableau, stop_time = self.u_of, self.tableau, self.stop_time
        for j in range(status.size):
            c = start + j
            engine = _CaseEngine(self.functions, params[c])
            if self.log:
                result = finish(rules[c], layouts[c], engine, tableau,
                                (int(status[j]), int(rows[j]), times[j], table[j],
                                 x_last[j], x_end[j], k_last[j], float(t_last[j]),
                                 float(h_last[j])),
                                u_of, method=self.method, step=self.step,
                                stop_time=stop_time)
                self.results[c] = result
                self.reasons[c], self.stops[c] = result.stop_reason, result.stop_time
                self.messages[c] = result.message
                logged = _logged_table(rules[c], result)
                self.final[c], self.low[c], self.high[c] = (logged[-1], logged.min(axis=0),
                                                            logged.max(axis=0))
                continue
            reason, t_end, message, crossing, _ = ending(
                rules[c], layouts[c], engine, tableau, int(status[j]), x_last[j],
                x_end[j], k_last[j], float(t_last[j]), float(h_last[j]), u_of, stop_time)
            self.reasons[c], self.stops[c], self.messages[c] = reason, t_end, message
            self.final[c], self.low[c], self.high[c] = (table[j, 0], extremes[j, 0],
                                                        extremes[j, 1])
            if crossing is not None:
                row = crossing[rules[c].log_index]
                self.final[c] = row
                self.low[c] = _extreme(np.minimum, self.low[c], row)
                self.high[c] = _extreme(np.maximum, self.high[c], row)

    def result(self) -> BatchResult:
        return _result(self.cases, self.prepared.seeds, self.prepared.rules[0],
                       self.reasons, self.stops, self.messages, self.final, self.low,
                       self.high, self.results, "compiled")


class _CaseEngine:
    """One case's compiled ``signals`` and ``derivatives`` with the engines' call shape
    (:class:`beltsync.sim.compiled._SignalsEngine`, keyed by a token of the parameters'
    type): what locating a crossing calls."""

    name = "compiled"

    def __init__(self, functions, params):
        self._signals, self._derivatives, self._token = functions
        self.params = params

    def signals(self, t, x, u):
        x, u = _vector(x), _vector(u)
        return self._signals((self._token, type_key(x), type_key(u)), float(t), x, u,
                             self.params)

    def derivatives(self, t, x, u):
        x, u = _vector(x), _vector(u)
        return self._derivatives((self._token, type_key(x), type_key(u)), float(t), x, u,
                                 self.params)


def _extreme(function, current, row):
    """`function` (np.minimum or np.maximum) of the running extremes and a new row:
    NaN, once there, stays (as np.min over a column with a NaN gives NaN)."""
    return function(current, row)


def _logged_table(rules: Rules, result: Run) -> np.ndarray:
    """A result's logged signals as one table, the columns of ``rules.columns``."""
    parts = [np.asarray(result.signals[label], dtype=float).reshape(result.time.size, -1)
             for label in rules.columns]
    return np.hstack(parts) if parts else np.zeros((result.time.size, 0))


def _result(cases, seeds, rules, reasons, stops, messages, final, low, high, results,
            engine) -> BatchResult:
    def split(table):
        return {label: (table[:, columns][:, 0] if size == 1 else table[:, columns])
                for label, (columns, size) in rules.columns.items()}
    return BatchResult(cases, seeds, reasons, stops, messages, split(final), split(low),
                       split(high), results, engine)


def _one_by_one(models, cases, engine, inputs, method, step, stop_time, log,
                keep_engine=False):
    """Each case through :func:`beltsync.sim.run.simulate` (what a batch does when the
    compiled engine cannot run it; with `keep_engine`, on the engine asked for)."""
    if not keep_engine:
        engine = "python" if engine in ("compiled", "auto") else engine
    n = len(models)
    reasons, stops, messages, results = [], np.zeros(n), [], []
    first = make_layout(models[0], step)
    rules = Rules(models[0], first)
    width = rules.log_index.size
    final, low, high = (np.zeros((n, width)) for _ in range(3))
    for c, model in enumerate(models):
        result = simulate(model, engine=engine, inputs=inputs, solver=method, step=step,
                          stop_time=stop_time)
        reasons.append(result.stop_reason)
        stops[c] = result.stop_time
        messages.append(result.message)
        logged = _logged_table(rules, result)
        final[c], low[c], high[c] = logged[-1], logged.min(axis=0), logged.max(axis=0)
        results.append(result)
    return _result(cases, [_seed(m.params.get("seed")) for m in models], rules, reasons,
                   stops, messages, final, low, high, results if log else None, engine)
