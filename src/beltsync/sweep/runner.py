"""Running a chunk of a sweep: one row per run, whatever happens to the run.

:func:`run_chunk` is the one entry point the schedulers call (in a process of this
machine or on a Dask worker). Each run loads its diagram with the run's overrides (the
file is read and checked once per process, then only resolved); :func:`run_chunk` runs
the chunk's cases of each diagram as one batch on the compiled fast path
(``beltsync.sim.batch.simulate_batch``), :func:`run_case` one case
(``beltsync.sim.run.simulate``); the compiled structure is built once per process and
loaded from numba's cache directory when another process compiled it before.

A row holds ``index``, ``diagram`` (a sweep with a choice of diagrams), the swept
values, ``seed``, ``stop_reason``, ``stop_time`` (s), ``message``, then the study's
metrics (:mod:`beltsync.sweep.metrics`: the final/min/max of logged signals, Table 3's
columns, the engagement's costs). A run that fails (a parameter value the diagram
rejects, an arithmetic error) is a row with stop reason ``error`` and the message; its
metrics are empty.
"""

from __future__ import annotations

import warnings

from beltsync.sweep.cases import Case
from beltsync.sweep.spec import SweepSpec

__all__ = ["run_chunk", "run_case", "metric_columns", "metric_set"]


def metric_set(spec: SweepSpec, model):
    """The study's metrics resolved against `model`'s log
    (:func:`beltsync.sweep.metrics.model_metrics`; raises its ValueError)."""
    from beltsync.sweep.metrics import model_metrics
    return model_metrics(spec.metrics, model)


def _models_metrics(spec: SweepSpec, name) -> object:
    from beltsync.sweep.diagrams import load_choice
    return metric_set(spec, load_choice(spec.choice(name), dict(spec.fixed), check=False))


_METRICS: dict = {}


def _metrics_of(spec: SweepSpec, name):
    """The MetricSet of the diagram `name` of `spec` (per process, by fingerprint of the
    metrics and the diagram)."""
    key = (spec.metrics, spec.choice(name), tuple(sorted(spec.fixed.items())))
    if key not in _METRICS:
        _METRICS[key] = _models_metrics(spec, name)
    return _METRICS[key]


def metric_columns(spec: SweepSpec) -> tuple:
    """``(name, kind)`` of every metric column (``kind`` ``"float"``, ``"bool"`` or
    ``"text"``), from the first diagram's log (no run needed)."""
    return _metrics_of(spec, spec.diagrams[0].name).columns()


def _start(spec: SweepSpec, case: Case) -> dict:
    row = {"index": case.index}
    if spec.choices:
        row["diagram"] = case.diagram
    row.update(case.values)
    row["seed"] = case.seed
    return row


def _seed_of(row: dict, model) -> None:
    if row["seed"] is None and isinstance(model.params.get("seed"), float):
        row["seed"] = int(model.params["seed"])


def _error(row: dict, error: Exception) -> dict:
    text = " ".join(str(error).split()) or type(error).__name__
    row.update(stop_reason="error", stop_time=None, message=f"{type(error).__name__}: {text}")
    return row


def run_case(spec: SweepSpec, case: Case) -> dict:
    """The row of one run (see the module docstring), on its own."""
    from beltsync.sim.run import simulate
    from beltsync.sweep.diagrams import load_choice
    row = _start(spec, case)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = load_choice(spec.choice(case.diagram), case.overrides(spec))
            _seed_of(row, model)
            result = simulate(model, engine="compiled", stop_time=spec.stop_time)
        row.update(stop_reason=result.stop_reason, stop_time=float(result.stop_time),
                   message=result.message)
        row.update(_metrics_of(spec, case.diagram).from_result(result))
    except Exception as error:  # noqa: BLE001 - a failed run is a row, never lost
        _error(row, error)
    return row


def run_chunk(study: SweepSpec, cases: list) -> list:
    """Run `cases` (:class:`~beltsync.sweep.cases.Case`) of `study`: the cases of each
    diagram that load in one batch (:func:`beltsync.sim.batch.simulate_batch`: one
    compiled call; runs keep their logs only when a metric needs them); returns their
    rows in the same order (dicts, see :func:`run_case`: the same rows). A case that does
    not load is a row with stop reason ``error``; a group the batch cannot take (cases
    of different structures) is run case by case."""
    rows = [None] * len(cases)
    groups = {}
    for i, case in enumerate(cases):
        groups.setdefault(case.diagram, []).append(i)
    for name, members in groups.items():
        for i, row in zip(members, _run_group(study, name, [cases[i] for i in members])):
            rows[i] = row
    return rows


def _run_group(study: SweepSpec, name, cases: list) -> list:
    from beltsync.errors import SimulationError
    from beltsync.sim.batch import simulate_batch
    from beltsync.sweep.diagrams import load_choice
    choice = study.choice(name)
    rows, loaded, models = [None] * len(cases), [], []
    for i, case in enumerate(cases):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                models.append(load_choice(choice, case.overrides(study), check=False))
            loaded.append(i)
        except Exception:  # noqa: BLE001 - run_case makes the error row
            rows[i] = run_case(study, case)
    if not loaded:
        return rows
    metrics = _metrics_of(study, name)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # one thread: the schedulers run one chunk per worker process, a process
            # per core
            batch = simulate_batch(models[0], models=models, stop_time=study.stop_time,
                                   log=metrics.needs_log, threads=1)
    except SimulationError:
        batch = None
    for position, i in enumerate(loaded):
        if batch is None:
            rows[i] = run_case(study, cases[i])
            continue
        row = _start(study, cases[i])
        _seed_of(row, models[position])
        row.update(stop_reason=batch.stop_reason[position],
                   stop_time=float(batch.stop_time[position]),
                   message=batch.message[position])
        try:
            if batch.results is not None:
                row.update(metrics.from_result(batch.results[position]))
            else:
                pick = {label: values[position] for label, values in batch.final.items()}
                low = {label: values[position] for label, values in batch.minimum.items()}
                high = {label: values[position] for label, values in batch.maximum.items()}
                row.update(metrics.from_extremes(pick, low, high, row["stop_reason"],
                                                 row["stop_time"]))
        except Exception as error:  # noqa: BLE001 - a failed row is a row
            _error(row, error)
        rows[i] = row
    return rows
