"""Running a chunk of a sweep: one row per run, whatever happens to the run.

:func:`run_chunk` is the one entry point the schedulers call (in a process of this
machine or on a Dask worker). Each run loads the diagram with the run's overrides
(``load_model``: the file is read and checked once per process, then only resolved);
:func:`run_chunk` runs the chunk's cases as one batch on the compiled fast path
(``beltsync.sim.batch.simulate_batch``, parallel over the cores), :func:`run_case` one
case (``beltsync.sim.run.simulate``); the compiled structure is built once per process
and loaded from numba's cache directory when another process compiled it before.

Metrics (columns after the run's parameters, seed and stop):

- an engagement (a diagram logging ``theta``, ``theta_dot``, ``tip_speed`` and
  ``range``): :func:`beltsync.analysis.engagement.engagement_metrics`, i.e. ``caught``,
  ``engagement_time_s``, ``miss_distance_m`` and the Table 3 extremes;
- any other diagram: ``LABEL_final``, ``LABEL_min``, ``LABEL_max`` of every logged
  signal (``LABEL1_...``, ``LABEL2_...`` per element of a vector).

A run that fails (a parameter value the diagram rejects, an arithmetic error) is a row
with stop reason ``error`` and the message; its metrics are empty.
"""

from __future__ import annotations

import warnings

import numpy as np

from beltsync.sweep.cases import Case
from beltsync.sweep.spec import SweepSpec

__all__ = ["run_chunk", "run_case", "metric_columns", "ENGAGEMENT_METRICS"]

ENGAGEMENT_METRICS = ("caught", "engagement_time_s", "miss_distance_m", "vP_max_m_s",
                      "theta1_min_deg", "theta1_max_deg", "theta2_min_deg",
                      "theta2_max_deg", "dtheta1_min_rad_s", "dtheta1_max_rad_s",
                      "dtheta2_min_rad_s", "dtheta2_max_rad_s")


def metric_columns(spec: SweepSpec) -> tuple:
    """``(name, kind)`` of every metric column, ``kind`` ``"bool"`` or ``"float"``; from
    the diagram's logged signals (no run needed)."""
    from beltsync.analysis.engagement import ENGAGEMENT_SIGNALS
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.layout import make_layout
    model = load_model(spec.diagram, dict(spec.fixed))
    log = make_layout(model, model.solver.step).log
    if all(label in log for label in ENGAGEMENT_SIGNALS):
        return tuple((name, "bool" if name == "caught" else "float")
                     for name in ENGAGEMENT_METRICS)
    out = []
    for label, (_, size) in log.items():
        names = [label] if size == 1 else [f"{label}{i + 1}" for i in range(size)]
        for name in names:
            out += [(f"{name}_final", "float"), (f"{name}_min", "float"),
                    (f"{name}_max", "float")]
    return tuple(out)


def _metrics(result) -> dict:
    from beltsync.analysis.engagement import engagement_metrics, is_engagement
    if is_engagement(result):
        metrics = engagement_metrics(result)
        return {name: metrics[name] for name in ENGAGEMENT_METRICS}
    out = {}
    for label, values in result.signals.items():
        values = np.asarray(values, dtype=float)
        columns = [values] if values.ndim == 1 else list(values.T)
        names = [label] if values.ndim == 1 else [f"{label}{i + 1}" for i in range(len(columns))]
        for name, column in zip(names, columns):
            if column.size == 0:
                continue
            out[f"{name}_final"] = float(column[-1])
            out[f"{name}_min"] = float(np.min(column))
            out[f"{name}_max"] = float(np.max(column))
    return out


def run_case(spec: SweepSpec, case: Case) -> dict:
    """The row of one run: ``index``, the swept values, ``seed``, ``stop_reason``,
    ``stop_time`` (s), ``message`` and the metrics."""
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    row = {"index": case.index, **case.values, "seed": case.seed}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = load_model(spec.diagram, case.overrides(spec))
            if case.seed is None and isinstance(model.params.get("seed"), float):
                row["seed"] = int(model.params["seed"])
            result = simulate(model, engine="compiled", stop_time=spec.stop_time)
        row.update(stop_reason=result.stop_reason, stop_time=float(result.stop_time),
                   message=result.message)
        row.update(_metrics(result))
    except Exception as error:  # noqa: BLE001 - a failed run is a row, never lost
        text = " ".join(str(error).split()) or type(error).__name__
        row.update(stop_reason="error", stop_time=None,
                   message=f"{type(error).__name__}: {text}")
    return row


def run_chunk(study: SweepSpec, cases: list) -> list:
    """Run `cases` (:class:`~beltsync.sweep.cases.Case`) of `study`: every case that
    loads in one batch (:func:`beltsync.sim.batch.simulate_batch`: one compiled call,
    parallel over the cores); returns their rows in the same order (dicts, see
    :func:`run_case`: the same rows). A case that does not load is a row with stop
    reason ``error``; a chunk the batch cannot take (cases of different structures) is
    run case by case."""
    from beltsync.diagram.resolve import load_model
    from beltsync.errors import SimulationError
    from beltsync.sim.batch import simulate_batch
    rows, loaded, models = [None] * len(cases), [], []
    for i, case in enumerate(cases):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                models.append(load_model(study.diagram, case.overrides(study)))
            loaded.append(i)
        except Exception:  # noqa: BLE001 - run_case makes the error row
            rows[i] = run_case(study, case)
    if loaded:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                # one thread: the schedulers run one chunk per worker process, a
                # process per core
                batch = simulate_batch(models[0], models=models, stop_time=study.stop_time,
                                       threads=1)
        except SimulationError:
            batch = None
        for position, i in enumerate(loaded):
            rows[i] = (_batch_row(cases[i], models[position], batch, position)
                       if batch is not None else run_case(study, cases[i]))
    return rows


def _batch_row(case: Case, model, batch, c: int) -> dict:
    """The row of case `c` of a batch: :func:`run_case`'s, from the batch's arrays."""
    from beltsync.analysis.engagement import ENGAGEMENT_SIGNALS
    row = {"index": case.index, **case.values, "seed": case.seed}
    if case.seed is None and isinstance(model.params.get("seed"), float):
        row["seed"] = int(model.params["seed"])
    row.update(stop_reason=batch.stop_reason[c], stop_time=float(batch.stop_time[c]),
               message=batch.message[c])
    if all(label in batch.final for label in ENGAGEMENT_SIGNALS):
        caught = batch.stop_reason[c] == "condition"
        low, high = batch.minimum, batch.maximum
        row.update({
            "caught": bool(caught),
            "engagement_time_s": float(batch.stop_time[c]) if caught else None,
            "miss_distance_m": float(low["range"][c]),
            "vP_max_m_s": float(high["tip_speed"][c]),
            # degrees of the extremes are the extremes of the degrees (monotone)
            "theta1_min_deg": float(np.degrees(low["theta"][c, 0])),
            "theta1_max_deg": float(np.degrees(high["theta"][c, 0])),
            "theta2_min_deg": float(np.degrees(low["theta"][c, 1])),
            "theta2_max_deg": float(np.degrees(high["theta"][c, 1])),
            "dtheta1_min_rad_s": float(low["theta_dot"][c, 0]),
            "dtheta1_max_rad_s": float(high["theta_dot"][c, 0]),
            "dtheta2_min_rad_s": float(low["theta_dot"][c, 1]),
            "dtheta2_max_rad_s": float(high["theta_dot"][c, 1])})
    else:
        row.update({name: float(values[c]) for name, values in batch.metrics().items()})
    return row
