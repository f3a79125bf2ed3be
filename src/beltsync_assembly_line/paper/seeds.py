"""Table 3 over many noise seeds, and the choice of Table 2 on the seed mean.

One engagement is one noise realisation: Table 2 chosen on a single seed is partly
fitted to that seed's noise. Here a candidate value of a configuration (belt speed and
initial engagement speed v_Pe) is run with every seed of a list and scored by the mean,
over the seeds, of its Table 3 cells within tolerance (and their spread); Table 2 is
chosen on that mean (:func:`choose`).

The score of a whole Table 2 for one seed is the sum over its five configurations, so
with the same seeds for every configuration the mean of the total is the sum of the
configurations' means, and each configuration can be chosen on its own (the rule of
:func:`choose` adds only the constraints the paper's figure captions set).

``beltsync reproduce --study select`` runs :func:`selection_study` and prints
:func:`selection_text`; docs/reproduction.md records its output.
"""

from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from beltsync.analysis.engagement import COLUMNS
from beltsync_assembly_line.paper.table3 import paper_table3, tolerance, within

__all__ = ["noise_seeds", "run_cells", "run_many", "cells_within", "deviation_cost",
           "seed_scores", "GRID_V_PE", "GRID_BELT", "START", "grid", "score_candidates",
           "choose", "selection_study", "selection_text"]

#: Start points fixed by the text (configurations 1-3 and 4-5; docs/paper.md).
START = {1: (-0.5, -0.5), 2: (-0.5, -0.5), 3: (-0.5, -0.5), 4: (-1.0, -0.5),
         5: (-1.0, -0.5)}
#: Initial engagement speeds searched (m/s), the grid of the seed-1 study.
GRID_V_PE = tuple(float(v) for v in np.round(np.arange(0.5, 5.01, 0.25), 2))
_SPEEDS = (0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5)
#: Belt speeds searched (m/s): configuration 1's is Figure 9's, 5's Figure 15's.
GRID_BELT = {1: (0.5,), 2: _SPEEDS, 3: _SPEEDS, 4: _SPEEDS, 5: (2.5,)}


def noise_seeds(seed: int, n: int) -> list:
    """The `n` seeds after the scenario's `seed`: those ``beltsync reproduce`` reports."""
    return [int(seed) + 1 + k for k in range(int(n))]


def run_cells(task) -> dict:
    """One engagement; `task` is ``(diagram path, {name: value string})``. Returns the
    ten Table 3 cells (wrapped angles; None where undefined, e.g. no catch)."""
    from beltsync_assembly_line.paper.reproduce import run_configuration
    diagram, overrides = task
    metrics = run_configuration((diagram, overrides, False))["wrapped"]
    return {c: metrics[c] for c in COLUMNS}


def run_many(tasks: list, jobs: int = 0, progress: bool = True, label: str = "runs") -> list:
    """:func:`run_cells` of every task, on `jobs` processes (0: all cores), in order."""
    out = []
    if not tasks:
        return out
    workers = jobs or os.cpu_count() or 1
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for i, cells in enumerate(pool.map(run_cells, tasks, chunksize=10)):
            out.append(cells)
            if progress and (i + 1) % 50 == 0 or progress and i + 1 == len(tasks):
                sys.stderr.write(f"\r  {label}: {i + 1}/{len(tasks)} engagements")
                sys.stderr.flush()
    if progress:
        sys.stderr.write("\n")
    return out


def cells_within(cells: dict, paper_row: dict) -> int:
    """Number of Table 3 cells of one run within tolerance of the paper's row."""
    return sum(within(c, cells.get(c), paper_row[c]) for c in COLUMNS)


def deviation_cost(cells: dict, paper_row: dict) -> float:
    """Summed deviation in units of each cell's tolerance, capped at 10 a cell (a
    missing value counts 10): the tie-breaker of the seed-1 study."""
    cost = 0.0
    for c in COLUMNS:
        value = cells.get(c)
        if value is None:
            cost += 10.0
        else:
            cost += min(abs(value - paper_row[c]) / tolerance(c, paper_row[c]), 10.0)
    return cost


def seed_scores(per_seed: dict, paper: dict | None = None) -> list:
    """Total cells within tolerance per seed.

    Parameters
    ----------
    per_seed : dict
        ``{conf: [cells of seed 0, cells of seed 1, ...]}``, the same seeds (same
        length) for every configuration.
    paper : dict, optional
        ``{conf: row}``; default the paper's Table 3.
    """
    paper = paper or paper_table3()
    lengths = {len(v) for v in per_seed.values()}
    if len(lengths) > 1:
        raise ValueError(f"configurations have different numbers of seeds: {sorted(lengths)}")
    n = lengths.pop() if lengths else 0
    return [sum(cells_within(per_seed[conf][j], paper[conf]) for conf in per_seed)
            for j in range(n)]


def grid(confs=(1, 2, 3, 4, 5)) -> list:
    """``(conf, {x_P0, y_P0, v_belt, v_Pe})`` for every candidate of the study."""
    out = []
    for conf in confs:
        x, y = START[conf]
        for belt in GRID_BELT[conf]:
            for v in GRID_V_PE:
                out.append((conf, {"x_P0": x, "y_P0": y, "v_belt": belt, "v_Pe": v}))
    return out


def score_candidates(candidates: list, seeds: list, diagram: str, choices: dict | None = None,
                     jobs: int = 0, progress: bool = True) -> list:
    """Run every candidate with every seed; returns one row per candidate.

    Each row: ``conf``, ``parameters``, ``within`` (list, one count per seed), ``mean``,
    ``std`` (sample, ddof 1), ``min``, ``max``, ``cost`` (mean summed deviation in
    tolerances), ``cells_within`` (``{column: seeds with that cell inside}``) and
    ``per_seed`` (the cells of every seed).
    """
    from beltsync_assembly_line.paper.ceiling import cell_counts
    paper = paper_table3()
    tasks = []
    for conf, parameters in candidates:
        for s in seeds:
            overrides = {k: str(v) for k, v in parameters.items()}
            overrides.update({k: str(v) for k, v in (choices or {}).items()})
            overrides["seed"] = str(int(s))
            tasks.append((str(diagram), overrides))
    cells = run_many(tasks, jobs=jobs, progress=progress, label="seed study")
    rows, n = [], len(seeds)
    for i, (conf, parameters) in enumerate(candidates):
        mine = cells[i * n:(i + 1) * n]
        counts = [cells_within(c, paper[conf]) for c in mine]
        rows.append({"conf": conf, "parameters": dict(parameters), "within": counts,
                     "mean": float(np.mean(counts)),
                     "std": float(np.std(counts, ddof=1)) if n > 1 else 0.0,
                     "min": int(min(counts)), "max": int(max(counts)),
                     "cost": float(np.mean([deviation_cost(c, paper[conf]) for c in mine])),
                     "cells_within": cell_counts(mine, paper[conf]), "per_seed": mine})
    return rows


def _key(row):
    # most cells on the seed mean; then the better worst seed; then the smaller mean
    # deviation in tolerances
    return (round(row["mean"], 9), row["min"], -row["cost"])


def _best(rows, conf, belt=None):
    pool = [r for r in rows if r["conf"] == conf
            and (belt is None or r["parameters"]["v_belt"] == belt)]
    if not pool:
        raise ValueError(f"no candidate for configuration {conf}"
                         + ("" if belt is None else f" at v_belt = {belt}"))
    return max(pool, key=_key)


def choose(rows: list) -> dict:
    """Table 2 from scored candidates: ``{conf: row}``.

    Each configuration takes its best candidate, by (mean cells within tolerance over
    the seeds, then the worst seed's count, then the smaller mean deviation), among
    those the text allows: configuration 1 at 0.5 m/s (Figure 9), configuration 5 at
    2.5 m/s (Figure 15), and one of configurations 2 and 3 at 1.0 m/s (Figure 14, the
    start point of both at that speed); the other of the two, and configuration 4, at
    any belt speed. Of the two ways to place Figure 14, the one with the larger summed
    mean wins.
    """
    picks = {1: _best(rows, 1, 0.5), 4: _best(rows, 4), 5: _best(rows, 5, 2.5)}
    options = []
    for fixed, free in ((2, 3), (3, 2)):
        pair = {fixed: _best(rows, fixed, 1.0), free: _best(rows, free)}
        key = (round(sum(p["mean"] for p in pair.values()), 9),
               -sum(p["cost"] for p in pair.values()))
        options.append((key, fixed, pair))
    # ties: configuration 2 at 1.0 m/s (the order of the list), as Table 2 had it
    options.sort(key=lambda item: item[0], reverse=True)
    picks.update(options[0][2])
    return dict(sorted(picks.items()))


def selection_study(diagram: str, seeds: list, check_seeds: list | None = None,
                    current: dict | None = None, jobs: int = 0, progress: bool = True,
                    confs=(1, 2, 3, 4, 5), choices: dict | None = None) -> dict:
    """Score the whole grid on `seeds`, choose Table 2, and check the choice.

    Parameters
    ----------
    diagram : str
        The engagement diagram.
    seeds : list of int
        Seeds the candidates are scored (and chosen) on.
    check_seeds : list of int, optional
        Other seeds on which the chosen and the `current` Table 2 are rerun, to see
        whether the choice holds beyond the seeds it was made on.
    current : dict, optional
        ``{conf: parameters}`` of the Table 2 in use, scored alongside.
    jobs : int
        Worker processes (0: all cores).
    progress : bool
        Report progress on stderr.
    confs : tuple of int
        The configurations of the grid.
    choices : dict, optional
        ``{name: value string}`` overrides of the diagram applied to every run (a
        modelling choice under which Table 2 is chosen; the `current` Table 2 runs
        under them too).

    Returns
    -------
    dict
        ``seeds``, ``rows`` (every candidate, without per-seed cells), ``chosen``
        and ``current`` (``{conf: row}``), their per-seed totals ``chosen_totals`` and
        ``current_totals``, the same on `check_seeds` (``check``), and ``ceiling``
        (:func:`beltsync_assembly_line.paper.ceiling.grid_ceiling`: each configuration's best
        candidate over the whole grid, cell by cell) with ``variant_ceiling`` (the
        recorded studies of the modelling choices added,
        :func:`beltsync_assembly_line.paper.ceiling.variant_ceiling`).
    """
    from beltsync_assembly_line.paper.ceiling import grid_ceiling, variant_ceiling
    rows = score_candidates(grid(confs), seeds, diagram, choices=choices, jobs=jobs,
                            progress=progress)
    chosen = choose(rows)
    out = {"seeds": list(seeds), "chosen": chosen,
           "chosen_totals": _totals(chosen)}
    ceiling = grid_ceiling(rows, {conf: _best(rows, conf) for conf in confs})
    out["ceiling"] = ceiling
    out["variant_ceiling"] = variant_ceiling(ceiling)
    if current:
        cur = score_candidates(sorted(current.items()), seeds, diagram, choices=choices,
                               jobs=jobs, progress=progress)
        out["current"] = {r["conf"]: r for r in cur}
        out["current_totals"] = _totals(out["current"])
    if check_seeds:
        out["check"] = {"seeds": list(check_seeds)}
        sets = {"chosen": {c: r["parameters"] for c, r in chosen.items()}}
        if current:
            sets["current"] = dict(current)
        for name, table in sets.items():
            checked = score_candidates(sorted(table.items()), check_seeds, diagram,
                                       choices=choices, jobs=jobs, progress=progress)
            out["check"][name] = {r["conf"]: r for r in checked}
            out["check"][name + "_totals"] = _totals(out["check"][name])
    out["rows"] = [{k: v for k, v in r.items() if k != "per_seed"} for r in rows]
    return out


def _totals(picks: dict) -> list:
    counts = [r["within"] for r in picks.values()]
    return [int(sum(c)) for c in zip(*counts)]


def _stats(totals):
    return (f"mean {np.mean(totals):.2f}, sd {np.std(totals, ddof=1):.2f}, "
            f"min {min(totals)}, max {max(totals)}")


def selection_text(study: dict) -> str:
    """The selection study as printed by ``beltsync reproduce --study select``."""
    seeds = study["seeds"]
    lines = [f"Table 2 chosen on the mean over {len(seeds)} seeds "
             f"({seeds[0]}-{seeds[-1]}) of Table 3 cells within tolerance",
             "best v_Pe per configuration and belt speed (mean cells of 10, sd, min-max):"]
    rows = study["rows"]
    for conf in sorted({r["conf"] for r in rows}):
        for belt in sorted({r["parameters"]["v_belt"] for r in rows if r["conf"] == conf}):
            b = _best(rows, conf, belt)
            lines.append(f"  conf {conf} belt {belt:4.2f}: v_Pe {b['parameters']['v_Pe']:4.2f}"
                         f"  {b['mean']:5.2f}  sd {b['std']:4.2f}  {b['min']}-{b['max']}"
                         f"  cost {b['cost']:5.2f}")
    for name in ("current", "chosen"):
        if name not in study:
            continue
        lines.append(f"{name} Table 2:")
        for conf, r in study[name].items():
            p = r["parameters"]
            lines.append(f"  conf {conf}: belt {p['v_belt']} m/s, v_Pe {p['v_Pe']} m/s: "
                         f"{r['mean']:.2f} (sd {r['std']:.2f}, {r['min']}-{r['max']})")
        totals = study[name + "_totals"]
        lines.append(f"  total per seed: {totals}")
        lines.append(f"  total: {_stats(totals)}")
    check = study.get("check")
    if check:
        cs = check["seeds"]
        lines.append(f"on {len(cs)} other seeds ({cs[0]}-{cs[-1]}), not used to choose:")
        for name in ("current", "chosen"):
            if name + "_totals" in check:
                lines.append(f"  {name}: {_stats(check[name + '_totals'])}; per seed "
                             f"{check[name + '_totals']}")
    if "ceiling" in study:
        from beltsync_assembly_line.paper.ceiling import ceiling_text
        lines.append(ceiling_text(study["ceiling"], study.get("variant_ceiling")))
    return "\n".join(lines)


#: The modelling choices of the elbow question (docs/reproduction.md): the feedforward
#: realisations that gave the paper's fast elbow in the sensitivity study, and the
#: backward difference (Simulink's Derivative block). ``{name: overrides}``, where the
#: override ``diagram`` (if any) names a variant diagram relative to the scenario's.
ELBOW_CHOICES = {
    "tau_f_10ms": {"controller.derivative_time_constant": "1e-2"},
    "tau_f_30ms": {"controller.derivative_time_constant": "3e-2"},
    "no_feedforward": {"controller.feedforward": "false"},
    "backward_difference": {"diagram": "variants/backward_difference.yaml"},
}
#: v_Pe grid of the refit (m/s): every second value of GRID_V_PE, to halve the runs.
REFIT_V_PE = GRID_V_PE[::2]


def refit_study(diagram: str, current: dict, seeds: list, choices: dict = ELBOW_CHOICES,
                jobs: int = 0, progress: bool = True) -> dict:
    """Refit v_Pe of every configuration (belt speeds kept) under each set of `choices`.

    A modelling choice that moves some cells can be compensated by another Table 2; this
    gives each choice its own best v_Pe per configuration (on the seed mean) before
    comparing it with the baseline. A choice's ``diagram`` entry runs that variant
    diagram (relative to `diagram`'s folder) instead of `diagram`.

    Returns
    -------
    dict
        ``{name: {"chosen": {conf: row}, "totals": [per seed]}}`` (rows as
        :func:`score_candidates`, with ``per_seed``).
    """
    out = {}
    for name, extra in choices.items():
        overrides = {k: v for k, v in extra.items() if k != "diagram"}
        path = (str(diagram) if "diagram" not in extra
                else str(Path(diagram).parent / extra["diagram"]))
        candidates = []
        for conf, parameters in sorted(current.items()):
            for v in REFIT_V_PE:
                candidates.append((conf, dict(parameters, v_Pe=v)))
        rows = score_candidates(candidates, seeds, path, choices=overrides, jobs=jobs,
                                progress=progress)
        chosen = {conf: _best(rows, conf) for conf in sorted(current)}
        out[name] = {"choices": dict(extra), "chosen": chosen, "totals": _totals(chosen)}
    return out


def refit_text(study: dict) -> str:
    """The refit as printed by ``beltsync reproduce --study elbow``."""
    paper = paper_table3()
    lines = []
    for name, r in study.items():
        totals = r["totals"]
        lines.append(f"{name} ({', '.join(f'{k}={v}' for k, v in r['choices'].items())}), "
                     f"v_Pe refitted per configuration: {_stats(totals)}")
        for conf, row in r["chosen"].items():
            cells = row["per_seed"]
            lost = [c for c in COLUMNS
                    if np.mean([within(c, s[c], paper[conf][c]) for s in cells]) < 0.5]
            w2 = np.mean([s["dtheta2_min_rad_s"] for s in cells])
            lines.append(f"  conf {conf}: v_Pe {row['parameters']['v_Pe']}: {row['mean']:.2f} "
                         f"(sd {row['std']:.2f}); w2min {w2:.2f} (paper "
                         f"{paper[conf]['dtheta2_min_rad_s']:.2f}); outside on most seeds: "
                         + (", ".join(lost) or "none"))
    return "\n".join(lines)


def write_refit_table(study: dict, folder) -> Path:
    """``elbow_refit.csv`` in `folder`: one row per choice and configuration of
    :func:`refit_study` (the refitted v_Pe, its seed mean, spread and range, and the seed
    mean of the joint-2 speed minimum). The package keeps the recorded copy in
    ``beltsync/paper/data`` for the ceiling of the select study."""
    import csv
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "elbow_refit.csv"
    with path.open("w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["choice", "conf", "v_belt", "v_Pe", "seeds", "mean", "sd", "min",
                    "max", "dtheta2_min_mean"])
        for name, r in study.items():
            for conf, row in r["chosen"].items():
                w2 = [s["dtheta2_min_rad_s"] for s in row["per_seed"]
                      if s["dtheta2_min_rad_s"] is not None]
                w.writerow([name, conf, row["parameters"]["v_belt"], row["parameters"]["v_Pe"],
                            len(row["within"]), f"{row['mean']:.3f}", f"{row['std']:.3f}",
                            row["min"], row["max"],
                            f"{np.mean(w2):.4f}" if w2 else ""])
    return path
