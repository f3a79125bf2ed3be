"""Sensitivity of Table 3 to the modelling choices the paper leaves open.

Each variant changes one choice of the baseline (``diagrams/engagement.yaml`` as the
scenario file runs it): by ``--set`` overrides, or by one of the variant diagrams of
``diagrams/variants/`` where the choice is a different wiring (start-up forms, a limit on
the tip speed, noise on the joint speeds). Every variant runs the scenario file's five
configurations with the same noise seeds; each Table 3 cell is summarised by its mean
and standard deviation over the seeds, and the score by the mean, spread and range over
the seeds of the cells within tolerance.

:func:`extreme_phases` says when each Table 3 extreme of a run occurs: in the start-up
(``t < ramp_time``), the final approach (the last :data:`FINAL_APPROACH` seconds before
the catch) or the cruise between.

``beltsync reproduce --study sensitivity`` runs :func:`sensitivity_study` and prints
:func:`sensitivity_text`; docs/reproduction.md records its output.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from beltsync_assembly_line.paper.scenarios import Scenarios
from beltsync_assembly_line.paper.seeds import cells_within, noise_seeds, run_many
from beltsync.analysis.engagement import COLUMNS
from beltsync_assembly_line.paper.table3 import SHORT_NAMES, paper_table3, within

__all__ = ["VARIANTS", "FINAL_APPROACH", "variant_tasks", "summarise", "extreme_phases",
           "sensitivity_study", "sensitivity_text"]

#: Length (s) of the "final approach" before the catch: at the tip's 25-30 m/s, the
#: last 1.2-1.5 m of the range.
FINAL_APPROACH = 0.05

#: ``(key, group, what it changes, diagram relative to the scenario's, overrides)``.
#: Overrides apply to the baseline's names; inlined diagrams name the limit
#: ``max_joint_speed`` at the top level.
VARIANTS = (
    ("baseline", "-", "the diagram as the scenarios run it", None, {}),
    ("startup_law_speed", "start-up", "speed fed to the law ramped, v_Pe t/T; commands "
     "unscaled", "variants/startup_law_speed.yaml", {}),
    ("startup_joint_vector", "start-up", "fixed joint-speed vector (the command of "
     "t = 0) ramped", "variants/startup_joint_vector.yaml", {}),
    ("startup_tip_heading", "start-up", "tip speed ramped along the heading of t = 0",
     "variants/startup_tip_heading.yaml", {}),
    ("tau_f_0.1ms", "feedforward", "tau_f = 0.1 ms (one step: the bandwidth of a "
     "backward difference)", None, {"controller.derivative_time_constant": "1e-4"}),
    ("backward_difference", "feedforward", "backward difference of the command over the "
     "last step (Simulink's Derivative block)", "variants/backward_difference.yaml", {}),
    ("tau_f_1ms", "feedforward", "tau_f = 1 ms (the model's value before the "
     "feedforward study)", None, {"controller.derivative_time_constant": "1e-3"}),
    ("tau_f_10ms", "feedforward", "tau_f = 10 ms", None,
     {"controller.derivative_time_constant": "1e-2"}),
    ("tau_f_30ms", "feedforward", "tau_f = 30 ms", None,
     {"controller.derivative_time_constant": "3e-2"}),
    ("no_feedforward", "feedforward", "no feedforward term M theta_ddot_d", None,
     {"controller.feedforward": "false"}),
    ("tip_limit_25", "speed limit", "tip speed in the law limited to 25 m/s, joint "
     "limit kept", "variants/tip_speed_limit.yaml", {}),
    ("tip_limit_25_only", "speed limit", "tip speed limited to 25 m/s, no joint limit",
     "variants/tip_speed_limit.yaml", {"max_joint_speed": "1e6"}),
    ("no_limit", "speed limit", "no speed limit at all", None,
     {"guidance.max_joint_speed": "1e6"}),
    ("limit_before_ramp", "speed limit", "joint speed limit before the start-up ramp",
     "variants/limit_before_ramp.yaml", {}),
    ("speed_noise_1e-3", "sensor noise", "joint speeds measured with +-1e-3 rad/s noise",
     "variants/speed_noise.yaml", {}),
    ("speed_noise_1e-2", "sensor noise", "joint speeds measured with +-1e-2 rad/s noise",
     "variants/speed_noise.yaml", {"speed_noise": "1e-2"}),
    ("speed_noise_1e-1", "sensor noise", "joint speeds measured with +-0.1 rad/s noise",
     "variants/speed_noise.yaml", {"speed_noise": "0.1"}),
    ("disturbance_0.1ms", "sample times", "torque disturbance sampled every 0.1 ms",
     None, {"manipulator.disturbance_sample_time": "1e-4"}),
    ("disturbance_10ms", "sample times", "torque disturbance sampled every 10 ms",
     None, {"manipulator.disturbance_sample_time": "1e-2"}),
    ("noise_1ms", "sample times", "angle noise sampled every 1 ms", None,
     {"manipulator.noise_sample_time": "1e-3"}),
    ("gains_1ms", "gain update", "gains updated every 1 ms", None,
     {"controller.gain_update_period": "1e-3"}),
    ("gains_10ms", "gain update", "gains updated every 10 ms", None,
     {"controller.gain_update_period": "1e-2"}),
    ("friction_physical", "friction", "b2 acts on theta2 alone (arm and controller)",
     None, {"manipulator.friction": "physical", "controller.friction": "physical"}),
    ("catch_5mm", "catch", "catch at a range of 5 mm", None, {"catch_tolerance": "0.005"}),
    ("catch_2cm", "catch", "catch at a range of 2 cm", None, {"catch_tolerance": "0.02"}),
    ("catch_5cm", "catch", "catch at a range of 5 cm", None, {"catch_tolerance": "0.05"}),
    ("pursuit", "catch", "pure pursuit where Eq. 26 has no solution", None,
     {"guidance.no_solution": "pursuit"}),
)


def variant_tasks(scenarios: Scenarios, variant: tuple, seeds: list) -> list:
    """``(diagram, overrides)`` of every configuration and seed (configuration-major)."""
    _, _, _, diagram, overrides = variant
    path = scenarios.diagram if diagram is None else scenarios.diagram.parent / diagram
    tasks = []
    for c in scenarios.configurations:
        for s in seeds:
            o = c.overrides(s)
            o.update(overrides)
            tasks.append((str(path), o))
    return tasks


def summarise(per_seed: dict, paper: dict | None = None) -> dict:
    """Mean and spread of every cell and of the score.

    Parameters
    ----------
    per_seed : dict
        ``{conf: [cells of each seed]}``, the same seeds for every configuration.
    paper : dict, optional
        ``{conf: row}``; default the paper's Table 3.

    Returns
    -------
    dict
        ``cells``: ``{conf: {column: {mean, std, within}}}`` (``within``: the share
        of seeds within tolerance; a missing value counts as outside), and ``totals``
        (per seed), ``mean``, ``std``, ``min``, ``max`` of the score.
    """
    paper = paper or paper_table3()
    cells = {}
    for conf, runs in per_seed.items():
        cells[conf] = {}
        for column in COLUMNS:
            values = [r[column] for r in runs if r[column] is not None]
            inside = [within(column, r[column], paper[conf][column]) for r in runs]
            cells[conf][column] = {
                "mean": float(np.mean(values)) if values else None,
                "std": float(np.std(values, ddof=1)) if len(values) > 1 else None,
                "within": float(np.mean(inside)) if inside else 0.0}
    n = len(next(iter(per_seed.values()))) if per_seed else 0
    totals = [sum(cells_within(per_seed[conf][j], paper[conf]) for conf in per_seed)
              for j in range(n)]
    return {"cells": cells, "totals": totals,
            "mean": float(np.mean(totals)) if totals else None,
            "std": float(np.std(totals, ddof=1)) if len(totals) > 1 else None,
            "min": min(totals) if totals else None, "max": max(totals) if totals else None}


def extreme_phases(result, ramp_time: float = 0.1, final: float = FINAL_APPROACH) -> dict:
    """When each Table 3 extreme of `result` occurs.

    Returns
    -------
    dict
        ``{column: {"t": time (s), "phase": "start-up" | "cruise" | "final approach"}}``
        for the nine extremes (angles wrapped to (-180, 180] as in the table; the first
        time the extreme is reached).
    """
    from beltsync.analysis.engagement import wrap_degrees
    t = np.asarray(result.time)
    end = float(t[-1])
    theta = wrap_degrees(np.degrees(np.asarray(result.signals["theta"])))
    speed = np.asarray(result.signals["theta_dot"])
    series = {"vP_max_m_s": (np.asarray(result.signals["tip_speed"]).ravel(), np.argmax),
              "theta1_min_deg": (theta[:, 0], np.argmin),
              "theta1_max_deg": (theta[:, 0], np.argmax),
              "theta2_min_deg": (theta[:, 1], np.argmin),
              "theta2_max_deg": (theta[:, 1], np.argmax),
              "dtheta1_min_rad_s": (speed[:, 0], np.argmin),
              "dtheta1_max_rad_s": (speed[:, 0], np.argmax),
              "dtheta2_min_rad_s": (speed[:, 1], np.argmin),
              "dtheta2_max_rad_s": (speed[:, 1], np.argmax)}
    out = {}
    for column, (values, pick) in series.items():
        when = float(t[int(pick(values))])
        phase = ("start-up" if when < ramp_time else
                 "final approach" if when > end - final else "cruise")
        out[column] = {"t": when, "phase": phase}
    return out


def _phases_of(scenarios: Scenarios) -> dict:
    from beltsync_assembly_line.paper.reproduce import run_configuration
    out = {}
    for c in scenarios.configurations:
        r = run_configuration((str(scenarios.diagram), c.overrides(scenarios.seed), True))
        out[c.conf] = {"end": float(r["stop_time"]), **extreme_phases(r["result"])}
    return out


def sensitivity_study(scenarios: Scenarios, seeds: int = 20, variants=VARIANTS,
                      jobs: int = 0, progress: bool = True) -> dict:
    """Run every variant on the scenario's configurations with `seeds` noise seeds.

    Returns
    -------
    dict
        ``seeds``, ``variants`` (``{key: {group, what, ...summarise()}}``) and
        ``phases`` (:func:`extreme_phases` of the baseline, seed of the scenarios).
    """
    chosen = noise_seeds(scenarios.seed, seeds)
    confs = [c.conf for c in scenarios.configurations]
    tasks = []
    for v in variants:
        tasks += variant_tasks(scenarios, v, chosen)
    cells = run_many(tasks, jobs=jobs, progress=progress, label="sensitivity")
    out, per, n = {}, len(confs) * len(chosen), len(chosen)
    for i, v in enumerate(variants):
        mine = cells[i * per:(i + 1) * per]
        per_seed = {conf: mine[k * n:(k + 1) * n] for k, conf in enumerate(confs)}
        out[v[0]] = {"group": v[1], "what": v[2], "diagram": v[3] or "engagement",
                     "overrides": dict(v[4]), **summarise(per_seed)}
    return {"seeds": chosen, "variants": out, "phases": _phases_of(scenarios)}


def sensitivity_text(study: dict) -> str:
    """The study as printed: per variant the score over the seeds, the joint-2 speed
    minima of configurations 1-4 and configuration 5's theta1 minimum (seed means), and
    the cells whose share of seeds within tolerance moved by 0.5 or more from the
    baseline's."""
    seeds = study["seeds"]
    paper = paper_table3()
    base = study["variants"]["baseline"]
    lines = [f"Sensitivity over {len(seeds)} seeds ({seeds[0]}-{seeds[-1]}): score "
             f"mean (sd) [min-max]; seed means of w2min conf 1-4 (paper "
             + ", ".join(f"{paper[c]['dtheta2_min_rad_s']:.2f}" for c in (1, 2, 3, 4))
             + f") and th1min conf 5 (paper {paper[5]['theta1_min_deg']:.1f})"]
    for key, v in study["variants"].items():
        w2 = " ".join(f"{v['cells'][c]['dtheta2_min_rad_s']['mean']:6.2f}"
                      if v['cells'][c]['dtheta2_min_rad_s']['mean'] is not None else "     -"
                      for c in (1, 2, 3, 4))
        th = v["cells"][5]["theta1_min_deg"]["mean"]
        lines.append(f"{key:22s} {v['mean']:5.2f} ({v['std']:4.2f}) [{v['min']}-{v['max']}]"
                     f"  w2min {w2}  th1min5 {th if th is None else format(th, '7.1f')}")
        moved = []
        for conf, row in v["cells"].items():
            for column, cell in row.items():
                delta = cell["within"] - base["cells"][conf][column]["within"]
                if abs(delta) >= 0.5:
                    mean = cell["mean"]
                    moved.append(f"{conf}:{SHORT_NAMES[column]} "
                                 f"{'+' if delta > 0 else '-'}"
                                 f"({'-' if mean is None else format(mean, '.3g')})")
        if moved and key != "baseline":
            lines.append(f"{'':22s} cells gained(+)/lost(-), seed mean: " + ", ".join(moved))
    lines.append(f"When each extreme occurs (baseline, seed of the scenarios; start-up "
                 f"t < 0.1 s, final approach: the last {FINAL_APPROACH} s):")
    for conf, phases in study["phases"].items():
        parts = [f"{SHORT_NAMES[c]} {p['t']:.3f} {p['phase']}" for c, p in phases.items()
                 if c != "end"]
        lines.append(f"  conf {conf} (catch {phases['end']:.3f} s): " + "; ".join(parts))
    return "\n".join(lines)


def write_tables(study: dict, folder) -> list:
    """The study as two CSV files in `folder`: ``sensitivity_scores.csv`` (one row per
    variant: key, group, what, score mean, sd, min, max over the seeds) and
    ``sensitivity_cells.csv`` (variant, conf, column, seed mean, sd, share of seeds
    within tolerance). Returns the paths. The package keeps the recorded copies in
    ``beltsync/paper/data`` for the report."""
    import csv
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    scores, cells = folder / "sensitivity_scores.csv", folder / "sensitivity_cells.csv"
    with scores.open("w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["variant", "group", "what", "seeds", "mean", "sd", "min", "max"])
        n = len(study["seeds"])
        for key, v in study["variants"].items():
            w.writerow([key, v["group"], v["what"], n, f"{v['mean']:.3f}", f"{v['std']:.3f}",
                        v["min"], v["max"]])
    with cells.open("w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["variant", "conf", "column", "mean", "sd", "within_share"])
        for key, v in study["variants"].items():
            for conf, row in v["cells"].items():
                for column, cell in row.items():
                    w.writerow([key, conf, column,
                                "" if cell["mean"] is None else f"{cell['mean']:.4f}",
                                "" if cell["std"] is None else f"{cell['std']:.4f}",
                                f"{cell['within']:.3f}"])
    return [scores, cells]


def recorded_tables() -> dict:
    """The recorded study (``beltsync/paper/data/sensitivity_*.csv``):
    ``{"scores": [row dicts], "cells": {(variant, conf, column): row dict}}``, or an
    empty dict when the package holds no record."""
    import csv
    from importlib import resources
    base = resources.files("beltsync_assembly_line.paper").joinpath("data")
    try:
        scores = list(csv.DictReader(base.joinpath("sensitivity_scores.csv")
                                     .read_text().splitlines()))
        cells = list(csv.DictReader(base.joinpath("sensitivity_cells.csv")
                                    .read_text().splitlines()))
    except FileNotFoundError:
        return {}
    return {"scores": scores,
            "cells": {(r["variant"], int(r["conf"]), r["column"]): r for r in cells}}
