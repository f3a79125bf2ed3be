"""One engagement run as one row, and many runs through one scheduler.

:func:`run_row` runs the engagement under a law with overrides and returns a flat row:
the inputs, how it ended (``outcome``: ``catch`` or why it missed, see
:mod:`beltsync.analysis.engagement_metrics`; ``unreachable`` for a start point outside
the arm's reach; ``error`` with the message for a run that raised) and the metrics. A
run that fails is a row, never a lost one.

:func:`run_rows` is the one place that schedules runs: a process pool over the tasks,
one model loaded per run with its overrides (each worker loads the compiled structure
of a law from the disk cache once). The sweep package (``beltsync sweep``) takes its
place when it is available.
"""

from __future__ import annotations

import math
import os
import time
import warnings
from concurrent.futures import ProcessPoolExecutor

__all__ = ["ROW_FIELDS", "run_row", "run_rows", "reachable", "grid_points"]

#: The columns of a row, in order.
ROW_FIELDS = ("law", "x_P0", "y_P0", "v_belt", "v_Pe", "torque_limit", "seed", "outcome",
              "stop_reason", "engagement_time_s", "miss_distance_m", "impact_speed_m_s",
              "peak_torque1_N_m", "peak_torque2_N_m", "max_joint_speed_rad_s", "energy_J",
              "path_length_m", "within_joint_speed_limit", "joint_limit_time_s",
              "no_solution_time_s", "vP_max_m_s", "wall_time_s", "message")

#: Link lengths of the paper's arm (Table 1), m: the workspace is the disc of radius
#: a1 + a2 around the base (its inner radius |a1 - a2| is 0).
_A1 = _A2 = 1.25


def reachable(x: float, y: float, margin: float = 1e-9) -> bool:
    """Whether the arm's tip can start at (x, y) (m): ``|a1 - a2| <= r <= a1 + a2``,
    less `margin` (m) so that the elbow angle's arccosine stays defined."""
    r = math.hypot(x, y)
    return abs(_A1 - _A2) + margin <= r <= _A1 + _A2 - margin


def _blank(task: dict) -> dict:
    row = {field: None for field in ROW_FIELDS}
    row.update({k: task.get(k) for k in ("law", "x_P0", "y_P0", "v_belt", "v_Pe",
                                          "torque_limit", "seed")})
    row["law"] = task.get("law", "lhg")
    return row


def run_row(task: dict) -> dict:
    """Run one engagement; `task` holds ``law`` and the diagram parameters ``x_P0``,
    ``y_P0``, ``v_belt``, ``v_Pe`` (and optionally ``torque_limit``, ``seed``,
    ``stop_time``, ``engine``). Returns a row with the fields :data:`ROW_FIELDS`."""
    from beltsync.analysis.engagement import engagement_metrics
    from beltsync.capture.laws import engagement_model
    from beltsync.sim.run import simulate
    row = _blank(task)
    if not reachable(task["x_P0"], task["y_P0"]):
        row.update(outcome="unreachable", message="start point outside the arm's reach")
        return row
    overrides = {k: task[k] for k in ("x_P0", "y_P0", "v_belt", "v_Pe", "seed")
                 if task.get(k) is not None}
    if task.get("torque_limit") is not None:
        overrides["torque_limit"] = task["torque_limit"]
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = engagement_model(task.get("law", "lhg"), set=overrides)
            result = simulate(model, engine=task.get("engine", "compiled"),
                              stop_time=task.get("stop_time"))
        metrics = engagement_metrics(result)
    except Exception as error:             # a failed run is a row with its reason
        row.update(outcome="error", stop_reason="error",
                   message=f"{type(error).__name__}: {str(error).splitlines()[0]}",
                   wall_time_s=time.perf_counter() - start)
        return row
    row.update(
        seed=result.seed, outcome=metrics["outcome"], stop_reason=result.stop_reason,
        engagement_time_s=metrics["engagement_time_s"],
        miss_distance_m=metrics["miss_distance_m"],
        impact_speed_m_s=metrics["impact_speed_m_s"],
        peak_torque1_N_m=metrics["peak_torque_N_m"][0],
        peak_torque2_N_m=metrics["peak_torque_N_m"][1],
        max_joint_speed_rad_s=metrics["max_joint_speed_rad_s"],
        energy_J=metrics["energy_J"], path_length_m=metrics["path_length_m"],
        within_joint_speed_limit=metrics["within_joint_speed_limit"],
        joint_limit_time_s=metrics["joint_limit_time_s"],
        no_solution_time_s=metrics["no_solution_time_s"],
        vP_max_m_s=metrics["vP_max_m_s"], message=result.message,
        wall_time_s=time.perf_counter() - start)
    return row


def _warm(laws, engine: str) -> None:
    """Load (or compile, once per structure) each law's fast path in this process, so
    that the workers find it in the disk cache instead of compiling it side by side."""
    for law in laws:
        run_row({"law": law, "x_P0": -0.5, "y_P0": -0.5, "v_belt": 0.5, "v_Pe": 1.0,
                 "stop_time": 0.01, "engine": engine})


def grid_points(grid) -> tuple:
    """Cell-centred grid axes ``(xs, ys)`` (m) of ``(x_min, x_max, y_min, y_max, n)``."""
    import numpy as np
    x_min, x_max, y_min, y_max, n = grid
    xs = x_min + (np.arange(n) + 0.5) * (x_max - x_min) / n
    ys = y_min + (np.arange(n) + 0.5) * (y_max - y_min) / n
    return xs, ys


def run_rows(tasks: list, jobs: int = 0, progress=None, chunk: int = 16) -> list:
    """Run every task (see :func:`run_row`); rows in the order of `tasks`.

    Parameters
    ----------
    tasks : list of dict
    jobs : int
        Worker processes; 0: one per CPU (at most 2), 1: in this process.
    progress : callable, optional
        Called with ``(done, total)`` as rows come in.
    chunk : int
        Tasks per batch sent to a worker.
    """
    engines = {t.get("engine", "compiled") for t in tasks}
    for engine in engines:
        _warm(sorted({t.get("law", "lhg") for t in tasks}), engine)
    jobs = jobs or min(2, os.cpu_count() or 1)
    rows = []
    if jobs == 1 or len(tasks) <= chunk:
        for task in tasks:
            rows.append(run_row(task))
            if progress:
                progress(len(rows), len(tasks))
        return rows
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for row in pool.map(run_row, tasks, chunksize=chunk):
            rows.append(row)
            if progress and (len(rows) % chunk == 0 or len(rows) == len(tasks)):
                progress(len(rows), len(tasks))
    return rows
