"""Running a chunk of a sweep: one row per run, whatever happens to the run.

:func:`run_chunk` is the one entry point the schedulers call (in a process of this
machine or on a Dask worker). :func:`run_chunk` runs the chunk's cases of each diagram
as one batch on the compiled fast path (``beltsync.sim.batch.simulate_batch`` given the
cases' overrides and a loader of the diagram, the study's block changes made in
memory): the first case is resolved from the file (read and checked once per
process), the others are derived from it (:mod:`beltsync.sim.rederive`: only what a
changed override reaches is evaluated again, the parameters a resolution gives).
:func:`run_case` loads and runs one case (``beltsync.sim.run.simulate``). The compiled
structure is built once per process and loaded from numba's cache directory when
another process compiled it before.

A row holds ``index``, ``diagram`` (a sweep with a choice of diagrams), the swept
values, ``seed``, ``stop_reason``, ``stop_time`` (s), ``message``, then the study's
metrics (:mod:`beltsync.sweep.metrics`: the final/min/max of logged signals, Table 3's
columns, the engagement's costs). A run that fails (a parameter value the diagram
rejects, an arithmetic error) is a row with stop reason ``error`` and the message; its
metrics are empty.
"""

from __future__ import annotations

import warnings

from beltsync.errors import SimulationError
from beltsync.sim.run import simulate
from beltsync.sweep.cases import Case
from beltsync.sweep.metrics import model_metrics
from beltsync.sweep.spec import SweepSpec

__all__ = ["run_chunk", "run_case", "metric_columns", "metric_set"]


def metric_set(spec: SweepSpec, model):
    """The study's metrics resolved against `model`'s log
    (:func:`beltsync.sweep.metrics.model_metrics`; raises its ValueError)."""
    return model_metrics(spec.metrics, model)


def _models_metrics(spec: SweepSpec, name) -> object:
    from beltsync.sweep.diagrams import load_choice
    return metric_set(spec, load_choice(spec.choice(name), dict(spec.fixed), check=False,
                                        allow_paths=spec.allow_paths))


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
    from beltsync.sweep.diagrams import load_choice
    row = _start(spec, case)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = load_choice(spec.choice(case.diagram), case.overrides(spec),
                                allow_paths=spec.allow_paths)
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
    diagram in one batch (:func:`beltsync.sim.batch.simulate_batch`: one compiled call,
    the cases after the first derived from it; runs keep their logs only when a metric
    needs them); returns their rows in the same order (dicts, see :func:`run_case`: the
    same rows). A case that does not load is a row with stop reason ``error`` and the
    load's message; a group the batch cannot take (cases of different structures) is
    run case by case."""
    rows = [None] * len(cases)
    groups = {}
    for i, case in enumerate(cases):
        groups.setdefault(case.diagram, []).append(i)
    for name, members in groups.items():
        for i, row in zip(members, _run_group(study, name, [cases[i] for i in members])):
            rows[i] = row
    return rows


class _Refused(Exception):
    """The load of a case of a batch raised: ``args`` are the case's overrides (the
    dict the batch gave the loader) and the load's error."""


def _loader(choice, allowed: tuple = ()):
    """``simulate_batch``'s loader of `choice`: the case's model, resolved with its
    overrides (``load_choice`` without the loop check, which the batch's layout makes
    again), :class:`_Refused` if the load raises. Its ``batch_overrides`` (none: a
    case's overrides are the study's fixed values, swept values and seed) let the batch
    derive the cases after the first from it (:mod:`beltsync.sim.rederive`)."""
    from beltsync.sweep.diagrams import load_choice

    def load(overrides):
        try:
            return load_choice(choice, overrides, check=False, allow_paths=allowed)
        except Exception as error:  # noqa: BLE001 - _run_group makes its error row
            raise _Refused(overrides, error) from error
    load.batch_overrides = {}
    return load


def _run_group(study: SweepSpec, name, cases: list) -> list:
    """The rows of `cases`, all of the diagram `name`, derived in batches.

    A case the batch cannot derive is loaded, and a case whose load raises stops the
    batch (:class:`_Refused`): its row is its error (:func:`run_case`), the cases
    before it (derived or loaded already, so they will be again) are run as a batch of
    their own, and the cases after it as another. So each case that loads is derived
    at most twice, and a group whose cases all load is one batch."""
    rows = [None] * len(cases)
    load = _loader(study.choice(name), study.allow_paths)
    segments = [list(range(len(cases)))]
    while segments:
        segment = segments.pop()
        overrides = [cases[i].overrides(study) for i in segment]
        try:
            _batch_rows(study, name, [cases[i] for i in segment], overrides, load, rows,
                        segment)
            continue
        except _Refused as refused:
            at = _position(refused.args[0], overrides)
        except SimulationError:
            # cases of different structures (or settings the batch refuses): each run
            # on its own, as it would be alone
            for i in segment:
                rows[i] = run_case(study, cases[i])
            continue
        except Exception:  # noqa: BLE001 - whatever deriving met, loading meets too
            at = None
        if at is None:                    # load case by case, as a batch of models
            for i, row in zip(segment, _run_loaded(study, name,
                                                   [cases[i] for i in segment])):
                rows[i] = row
            continue
        rows[segment[at]] = run_case(study, cases[segment[at]])
        segments += [part for part in (segment[at + 1:], segment[:at]) if part]
    return rows


def _position(case: dict, overrides: list) -> int | None:
    """Which of `overrides` `case` is (the batch copies each dict, keeping its values:
    the first whose values are the same objects; None if none is)."""
    for position, given in enumerate(overrides):
        if given.keys() == case.keys() and all(given[k] is case[k] for k in given):
            return position
    return None


def _batch_rows(study: SweepSpec, name, cases: list, overrides: list, load, rows: list,
                where: list) -> None:
    """Run `cases` (their `overrides`, models from `load`) as one batch and put their
    rows into ``rows[where[k]]``; the batch's errors pass through."""
    # deferred: it imports numba, scipy (heavy)
    from beltsync.sim.batch import simulate_batch
    metrics = _metrics_of(study, name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # the loader gives every case's model, the first's included (no model needed);
        # one thread: the schedulers run one chunk per worker process, a process per
        # core
        batch = simulate_batch(None, overrides=overrides, loader=load,
                               stop_time=study.stop_time, log=metrics.needs_log,
                               threads=1)
    for position, case in enumerate(cases):
        rows[where[position]] = _batch_row(study, metrics, case, batch, position)


def _batch_row(study: SweepSpec, metrics, case: Case, batch, position: int) -> dict:
    """The row of case `position` of `batch` (a BatchResult)."""
    row = _start(study, case)
    seed = batch.seed[position]
    if row["seed"] is None and isinstance(seed, int) and not isinstance(seed, bool):
        row["seed"] = seed                     # the diagram's own seed (a whole float)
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
    return row


def _run_loaded(study: SweepSpec, name, cases: list) -> list:
    """The rows of `cases` of the diagram `name`, each case loaded on its own and the
    ones that load run as one batch given their models (what the derived batch falls
    back to)."""
    # deferred: it imports numba, scipy (heavy)
    from beltsync.sim.batch import simulate_batch
    from beltsync.sweep.diagrams import load_choice
    choice = study.choice(name)
    rows, loaded, models = [None] * len(cases), [], []
    for i, case in enumerate(cases):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                models.append(load_choice(choice, case.overrides(study), check=False,
                                          allow_paths=study.allow_paths))
            loaded.append(i)
        except Exception:  # noqa: BLE001 - run_case makes the error row
            rows[i] = run_case(study, case)
    if not loaded:
        return rows
    metrics = _metrics_of(study, name)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            batch = simulate_batch(models[0], models=models, stop_time=study.stop_time,
                                   log=metrics.needs_log, threads=1)
    except SimulationError:
        for i in loaded:
            rows[i] = run_case(study, cases[i])
        return rows
    for position, i in enumerate(loaded):
        rows[i] = _batch_row(study, metrics, cases[i], batch, position)
    return rows
