"""The study that reconstructs the lost Table 2: a search over what the paper leaves open.

For each configuration, the start point is fixed by the text (docs/paper.md: configurations
1-3 at (-0.5, -0.5) m, 4-5 at (-1.0, -0.5) m). The belt speed is fixed where a figure
caption names it (configuration 1: 0.5 m/s) and searched elsewhere over the speeds the
discussion allows (0.5 to 2.5 m/s); the initial engagement speed v_Pe is searched for
every configuration. Every other modelling choice is the diagram's and the same for
all five. Each candidate is one engagement (ODE5, 1e-4 s, noise on, the scenario seed),
scored by the number of Table 3 cells within tolerance, ties broken by the summed
deviation in units of the tolerance.

Run it from Python: ``choose(search())`` is Table 2 by the rule (about 10 minutes on
all cores); docs/reproduction.md records the outcome and how Table 2 was chosen from it.
"""

from __future__ import annotations

import os
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from beltsync.paper.table3 import COLUMNS, paper_table3, tolerance

__all__ = ["candidates", "evaluate", "search", "best", "choose"]

START = {1: (-0.5, -0.5), 2: (-0.5, -0.5), 3: (-0.5, -0.5), 4: (-1.0, -0.5),
         5: (-1.0, -0.5)}
V_PE = tuple(np.round(np.arange(0.5, 5.01, 0.25), 2))
_SPEEDS = (0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5)
BELT = {1: (0.5,), 2: _SPEEDS, 3: _SPEEDS, 4: _SPEEDS, 5: _SPEEDS}


def candidates(conf: int, belts: dict | None = None):
    """``(conf, x_P0, y_P0, v_belt, v_Pe)`` for every candidate of `conf`."""
    x, y = START[conf]
    return [(conf, x, y, belt, v) for belt in (belts or BELT)[conf] for v in V_PE]


def evaluate(candidate, seed: int = 1, diagram: str | None = None,
             choices: dict | None = None) -> dict:
    """Run one candidate (with the global `choices`, ``--set`` overrides applied to
    every configuration); returns its metrics (wrapped angles) and score."""
    from beltsync.analysis.engagement import engagement_metrics
    from beltsync.diagram.resolve import load_model
    from beltsync.paper.scenarios import load_scenarios
    from beltsync.sim.run import simulate
    conf, x, y, belt, v_pe = candidate
    overrides = {"x_P0": str(x), "y_P0": str(y), "v_belt": str(belt), "v_Pe": str(v_pe),
                 "seed": str(seed)}
    overrides.update(choices or {})
    model = load_model(diagram or load_scenarios().diagram, overrides)
    with warnings.catch_warnings():       # a candidate that fails is scored, not shown
        warnings.simplefilter("ignore")
        result = simulate(model, stop_time=1.5)
    metrics = engagement_metrics(result, wrapped=True)
    paper = paper_table3()[conf]
    within, cost = 0, 0.0
    for column in COLUMNS:
        value = metrics[column]
        tol = tolerance(column, paper[column])
        if value is None:
            cost += 10.0
            continue
        within += abs(value - paper[column]) <= tol
        cost += min(abs(value - paper[column]) / tol, 10.0)
    return {"conf": conf, "x_P0": x, "y_P0": y, "v_belt": belt, "v_Pe": v_pe,
            "within": int(within), "cost": float(cost), "caught": metrics["caught"],
            "metrics": {c: metrics[c] for c in COLUMNS}}


def search(confs=(1, 2, 3, 4, 5), seed: int = 1, jobs: int = 0, progress=None,
           choices: dict | None = None, belts: dict | None = None) -> list:
    """Evaluate every candidate of `confs` on `jobs` processes (0: all cores).

    `progress`, if given, is called as ``progress(done, total)`` after each candidate.
    """
    tasks = [c for conf in confs for c in candidates(conf, belts)]
    out = []
    n = len(tasks)
    with ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        for i, row in enumerate(pool.map(evaluate, tasks, [seed] * n, [None] * n,
                                         [choices] * n)):
            out.append(row)
            if progress is not None:
                progress(i + 1, n)
    return out


def best(rows: list, conf: int, belt: float | None = None) -> dict:
    """The best candidate of `conf` (optionally at one belt speed)."""
    pool = [r for r in rows if r["conf"] == conf and (belt is None or r["v_belt"] == belt)]
    return max(pool, key=lambda r: (r["within"], -r["cost"]))


def choose(rows: list) -> dict:
    """Table 2 from the study, by the rule of docs/reproduction.md: each configuration
    takes its best candidate (most cells within tolerance, then the smallest summed
    deviation in tolerances) among those the text allows: configuration 1 at 0.5 m/s
    (Figure 9), configuration 5 at 2.5 m/s (Figure 15; the only start point and speed
    left for it), and one of configurations 2 and 3 at 1.0 m/s (Figure 14)."""
    picks = {conf: best(rows, conf) for conf in (1, 4)}
    picks[5] = best(rows, 5, 2.5)
    options = []
    for fixed, free in ((2, 3), (3, 2)):
        pair = {fixed: best(rows, fixed, 1.0), free: best(rows, free)}
        key = (sum(p["within"] for p in pair.values()), -sum(p["cost"] for p in pair.values()))
        options.append((key, pair))
    picks.update(max(options, key=lambda item: item[0])[1])
    return dict(sorted(picks.items()))
