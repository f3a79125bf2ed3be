"""Where a tuning search's cases run and are measured: in this process, or as chunks on
Dask workers.

A case is one (candidate, scenario) pair: the overrides of one run. :func:`measure`
runs a list of cases as one batched run (:func:`beltsync.sim.batch.simulate_batch`)
and measures each: its objective (the weighted sum of the study's terms) and each
constraint's slack, or the message of why it failed (a run that cannot be loaded, a
raised flag, non-finite values, a solver failure, a measure that raises). The search
(:mod:`beltsync.tune.search`) combines a candidate's cases over its scenarios.

:class:`LocalEvaluator` measures every case of an optimizer iteration (a candidate's
scenarios, a generation of differential evolution, a gradient's n + 1 points) in one
batch in this process. :class:`DaskEvaluator` splits them into one chunk per worker of
a Dask cluster (a ``LocalCluster`` of this machine, or the scheduler at an address),
each chunk one batch on its worker, and puts the measures back in order. A case's run
does not depend on the others of its batch (each is its own compiled loop, its
parameters derived or loaded to the same values), so the search is the same, bit for
bit, on both. A worker lost mid-chunk costs that chunk's time: Dask runs the chunk
again on another worker (up to its ``distributed.scheduler.allowed-failures``); a chunk
that still fails makes its cases failed (infeasible candidates, logged), and the
search goes on, as a sweep's chunk becomes error rows.
"""

from __future__ import annotations

import math

from beltsync.errors import BeltsyncError
from beltsync.tune import measures

__all__ = ["measure", "measure_chunk", "LocalEvaluator", "DaskEvaluator",
           "evaluator_for"]

#: Stop reasons that end a case as failed.
TROUBLE = ("flag", "nonfinite", "failed")


def _text(value: float) -> str:
    return repr(float(value))


def _runs(spec, model, cases: list[dict], threads: int | None = None) -> list:
    """One batched run of `cases` (overrides) of `model` on `threads` threads
    (``simulate_batch``'s); a list of SimulationResult, or the message of a case that
    could not be loaded or run."""
    from beltsync.sim.batch import simulate_batch
    try:
        batch = simulate_batch(model, overrides=cases, engine=spec.engine, step=spec.step,
                               stop_time=spec.stop_time, log=True, threads=threads)
        return list(batch.results)
    except BeltsyncError:
        if len(cases) == 1:
            raise
    out = []                               # find the case(s) at fault, one by one
    for case in cases:
        try:
            out.extend(_runs(spec, model, [case], threads))
        except BeltsyncError as error:
            out.append(str(error))
    return out


_ANALYSIS: dict = {}                       # overrides -> the model a margin is taken on


def _analysis_model(spec, case: dict, overrides: tuple):
    """The model a margin is computed on: the case's overrides without its seed (a
    linearization has no noise) and the margin's own; one load per distinct set and
    process (the seeds of a scenario share it)."""
    from beltsync.diagram.resolve import load_model
    full = {**{k: v for k, v in case.items() if k != "seed"}, **dict(overrides)}
    key = (str(spec.diagram), tuple(sorted(full.items())))
    if key not in _ANALYSIS:
        if len(_ANALYSIS) > 64:             # the last candidate's cases suffice
            _ANALYSIS.clear()
        _ANALYSIS[key] = load_model(spec.diagram, full)
    return _ANALYSIS[key]


def _term(term, result, model) -> float:
    if term.kind == "integral":
        return measures.integral(result, term.what, term.signal, term.target, term.window)
    if term.kind == "step":
        return measures.step_metric(result, term.what, term.signal, term.target)
    if term.kind == "margin":
        return measures.margin_metric(model, term.what, term.signal)
    if term.kind == "engagement":
        return measures.engagement_metric(result, term.what)
    if term.kind == "peak":
        return measures.peak(result, term.signal, term.window)
    import numpy as np
    values = np.asarray(result[term.signal], dtype=float)
    return float(np.sum(values[-1]))                      # final


def _measure_one(spec, result, case: dict):
    """``(objective, {constraint: slack})`` of one case's run, or its failure's
    message (a str)."""
    if isinstance(result, str):
        return result
    if result.stop_reason in TROUBLE:
        return result.message
    models = {}
    for item in [*spec.objective, *spec.constraints]:
        if item.kind == "margin" and item.overrides not in models:
            try:
                models[item.overrides] = _analysis_model(spec, case, item.overrides)
            except BeltsyncError as error:
                return str(error)
    try:
        objective = sum(t.weight * _term(t, result, models.get(t.overrides))
                        for t in spec.objective)
        slacks = {c.name: measures.slack(c, result, models.get(c.overrides))
                  for c in spec.constraints}
    except BeltsyncError as error:
        return str(error)
    return objective, slacks


def measure(spec, model, cases: list[dict], threads: int | None = None) -> list:
    """The measures of `cases` (overrides of `model`, a resolved diagram of `spec`'s),
    run as one batch (on `threads` threads, default every core): per case
    ``(objective, slacks)`` or a failure's message. A case's numbers do not depend on
    the threads or on the other cases of the batch."""
    try:
        results = _runs(spec, model, cases, threads)
    except BeltsyncError as error:
        results = [str(error)] * len(cases)
    return [_measure_one(spec, result, case) for result, case in zip(results, cases)]


_MODELS: dict = {}                         # (diagram, overrides) -> the resolved base


def base_overrides(spec) -> dict:
    """The overrides of the model every case is derived from: the study's ``set:`` and
    its first scenario's."""
    return {**spec.overrides, **spec.scenarios[0].overrides}


def measure_chunk(spec, cases: list[dict]) -> list:
    """:func:`measure` on a worker: the base model loaded once per process, one thread
    (a worker per core runs one chunk at a time, as the sweeps' workers do)."""
    from beltsync.diagram.resolve import load_model
    from pathlib import Path
    base = base_overrides(spec)
    # the file's time too: a worker that outlives a search may serve an edited diagram
    key = (str(spec.diagram), Path(spec.diagram).stat().st_mtime_ns,
           tuple(sorted(base.items())))
    if key not in _MODELS:
        _MODELS.clear()                    # one study at a time per worker
        _MODELS[key] = load_model(spec.diagram, base)
    return measure(spec, _MODELS[key], cases, threads=1)


class LocalEvaluator:
    """Every case of an iteration in one batch, in this process."""

    name = "local"
    workers = 1

    def __init__(self, spec, model):
        self.spec, self.model = spec, model

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None

    def measure(self, cases: list[dict]) -> list:
        """:func:`measure` of `cases` (overrides), in order."""
        return measure(self.spec, self.model, cases)


class DaskEvaluator:
    """The cases of an iteration as one chunk per worker of a Dask cluster: the
    scheduler at `address`, or a ``LocalCluster`` of `jobs` single-threaded worker
    processes (0: one per core); the cluster as the sweeps start it
    (:class:`beltsync.sweep.schedulers.DaskScheduler`)."""

    name = "dask"

    def __init__(self, spec, address: str | None = None, jobs: int = 0):
        from beltsync.sweep.schedulers import DaskScheduler
        self.spec = spec
        self._cluster = DaskScheduler(address, jobs)
        self.workers = 0

    def __enter__(self):
        self._cluster.__enter__()
        self.workers = self._cluster.workers
        self._client = self._cluster.client
        return self

    def __exit__(self, *exc):
        self._cluster.__exit__(*exc)

    def measure(self, cases: list[dict]) -> list:
        """:func:`measure` of `cases` (overrides), in order: a chunk per worker, the
        cases of a chunk that failed for good each its failure's message."""
        size = math.ceil(len(cases) / self.workers)
        chunks = [cases[i:i + size] for i in range(0, len(cases), size)]
        # the study goes with each chunk (small; a scattered copy would be lost with
        # the workers holding it)
        futures = [self._client.submit(measure_chunk, self.spec, chunk, pure=False)
                   for chunk in chunks]
        out = []
        for chunk, future in zip(chunks, futures):
            try:
                out.extend(future.result())
            except Exception as error:  # noqa: BLE001 - a lost chunk is failed cases
                text = " ".join(str(error).split()) or type(error).__name__
                out.extend([f"the worker running this chunk failed: "
                            f"{type(error).__name__}: {text}"] * len(chunk))
        return out


def evaluator_for(spec, model, scheduler: str = "local", address: str | None = None,
                  jobs: int = 0):
    """The evaluator of `scheduler` (``"local"`` or ``"dask"``), not yet entered."""
    if scheduler == "dask":
        return DaskEvaluator(spec, address, jobs)
    if scheduler != "local":
        raise BeltsyncError(f"scheduler {scheduler!r}: expected 'local' or 'dask'")
    if address:
        raise BeltsyncError("--address needs --scheduler dask")
    return LocalEvaluator(spec, model)
