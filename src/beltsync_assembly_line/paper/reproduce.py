"""`beltsync reproduce`: the paper's five engagements, Table 3 side by side, Figures 9-15.

Each configuration of the scenario file (the reconstructed Table 2) is run exactly as
the paper did: ODE5 at 1e-4 s, torque disturbance and sensor noise on, the scenario's
fixed seed, stopping at the catch. Table 3's cells are computed from the logged signals
over the engagement (t = 0 to the catch), joint angles wrapped to (-180, 180] degrees
(the convention that matches configuration 5's theta1 maximum of 180; for the other
configurations no joint passes +-180 degrees, so wrapped and unwrapped agree). The
unwrapped values are reported too. Then every configuration is rerun with `seeds`
other noise realisations, and each cell's mean and standard deviation over them is
reported, so that differences due to noise can be told from the others.
"""

from __future__ import annotations

import os
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from beltsync_assembly_line.paper.scenarios import Scenarios, load_scenarios
from beltsync.analysis.engagement import COLUMNS, UNITS
from beltsync_assembly_line.paper.table3 import SHORT_NAMES, compare, paper_table3, score

__all__ = ["run_configuration", "reproduce", "table_text", "FIGURES"]

#: The paper's engagement figures: number -> (what, caption).
FIGURES = {
    9: ("geometry", "Engagement geometry"),
    10: ("speed", "Tip speed"),
    11: ("angles", "Joint angles"),
    12: ("speeds", "Joint speeds"),
    13: ("accelerations", "Joint accelerations"),
    14: ("geometry", "Engagement geometry"),
    15: ("geometry", "Engagement geometry"),
}


def run_configuration(args) -> dict:
    """Run one configuration with one seed; returns its metrics (and the result if
    asked). `args` is ``(diagram path, overrides, keep_result)``."""
    from beltsync.analysis.engagement import engagement_metrics
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    diagram, overrides, keep = args
    with warnings.catch_warnings():   # here only: numba's and python-control's notes
        warnings.simplefilter("ignore")
        model = load_model(diagram, overrides)
        result = simulate(model)
    wrapped = engagement_metrics(result, wrapped=True)
    unwrapped = engagement_metrics(result)
    out = {"stop_reason": result.stop_reason, "stop_time": result.stop_time,
           "message": result.message, "wrapped": wrapped, "unwrapped": unwrapped,
           "seed": result.seed}
    if keep:
        out["result"] = result
        belt = None
        for _, block in model.leaves():
            if block.type.type_name == "belt":
                belt = {"L": block.params.L, "rho": block.params.rho, "d": block.params.d}
                break
        out["belt"] = belt
    return out


def _cells(metrics: dict) -> dict:
    return {c: metrics[c] for c in COLUMNS}


def reproduce(scenarios: Scenarios | str | Path | None = None, seeds: int = 20,
              out: Path | None = None, jobs: int = 0, progress: bool = True) -> dict:
    """Run the scenarios; returns the JSON-ready report (and writes figures into `out`).

    Returns
    -------
    dict
        ``configurations`` (one per configuration: ``conf``, ``stop_reason``,
        ``parameters``, ``ours``, ``paper``, ``deviation``, ``within``, ``unwrapped``,
        ``noise``, ``per_seed``: the cells of each of the other seeds, in the order of
        ``seeds``, keyed like ``ours``), ``score`` (``within``, ``cells``, ``share``;
        the scenario's seed), ``score_over_seeds`` (``within``: the score of each other
        seed, and its ``mean``, ``std``, ``min``, ``max``), ``seed``, ``seeds``,
        ``angle_convention``, ``figures``.
    """
    if not isinstance(scenarios, Scenarios):
        scenarios = load_scenarios(scenarios)
    paper = paper_table3()
    confs = scenarios.configurations
    for c in confs:
        if c.conf not in paper:
            from beltsync.errors import DiagramError
            raise DiagramError(f"configuration {c.conf} is not in the paper's Table 3",
                               file=scenarios.file, line=c.line, field="conf")
    noise_seeds = [scenarios.seed + 1 + k for k in range(seeds)]
    tasks = [(str(scenarios.diagram), c.overrides(scenarios.seed), True) for c in confs]
    tasks += [(str(scenarios.diagram), c.overrides(s), False)
              for c in confs for s in noise_seeds]
    results = []
    with ProcessPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        for i, r in enumerate(pool.map(run_configuration, tasks)):
            results.append(r)
            if progress:
                sys.stderr.write(f"\r  reproduce: {i + 1}/{len(tasks)} engagements")
                sys.stderr.flush()
    if progress:
        sys.stderr.write("\n")
    primary, rest = results[:len(confs)], results[len(confs):]
    rows, comparisons = [], {}
    for k, (c, r) in enumerate(zip(confs, primary)):
        ours = _cells(r["wrapped"])
        comparison = compare(ours, paper[c.conf])
        comparisons[c.conf] = comparison
        noise_runs = rest[k * seeds:(k + 1) * seeds]
        noise = {}
        for column in COLUMNS:
            values = [n["wrapped"][column] for n in noise_runs if n["wrapped"][column] is not None]
            noise[column] = {"mean": float(np.mean(values)) if values else None,
                             "std": float(np.std(values, ddof=1)) if len(values) > 1 else None,
                             "n": len(values)}
        rows.append({
            "conf": c.conf, "stop_reason": r["stop_reason"], "stop_time": r["stop_time"],
            "caught": r["wrapped"]["caught"],
            "parameters": dict(c.parameters), "reconstructed": list(c.reconstructed),
            "evidence": c.evidence, "figures": list(c.figures),
            "ours": ours, "paper": dict(paper[c.conf]),
            "deviation": {col: comparison[col]["deviation"] for col in COLUMNS},
            "within": {col: comparison[col]["within"] for col in COLUMNS},
            "unwrapped": _cells(r["unwrapped"]),
            "miss_distance_m": r["wrapped"]["miss_distance_m"],
            "noise": noise,
            # the cells of every other seed (report["seeds"][j]), keyed like "ours"
            "per_seed": [_cells(n["wrapped"]) for n in noise_runs],
            "catches_over_seeds": sum(1 for n in noise_runs if n["wrapped"]["caught"]),
        })
    # the agreement score of each other seed: how much of the score is luck of the noise
    per_seed = []
    for j in range(seeds):
        runs = {c.conf: compare(_cells(rest[k * seeds + j]["wrapped"]), paper[c.conf])
                for k, c in enumerate(confs)}
        per_seed.append(score(runs)["within"])
    report = {"scenarios": scenarios.name, "diagram": str(scenarios.diagram),
              "seed": scenarios.seed, "seeds": noise_seeds,
              "angle_convention": "wrapped to (-180, 180] deg",
              "solver": "ode5", "step": 1e-4,
              "configurations": rows, "score": score(comparisons),
              "score_over_seeds": {"within": per_seed,
                                   "mean": float(np.mean(per_seed)) if per_seed else None,
                                   "std": (float(np.std(per_seed, ddof=1))
                                           if len(per_seed) > 1 else None),
                                   "min": min(per_seed) if per_seed else None,
                                   "max": max(per_seed) if per_seed else None},
              "figures": {}}
    if out is not None:
        report["figures"] = write_figures(confs, primary, Path(out))
    return report


def write_figures(confs, primary, out: Path) -> dict:
    """Figures 9-15 into `out` (``figureN_KIND.png``); returns {figure number: file}."""
    import shutil
    import tempfile
    from beltsync.analysis.figures import engagement_figures
    out.mkdir(parents=True, exist_ok=True)
    files = {}
    for c, r in zip(confs, primary):
        if not c.figures:
            continue
        title = (f"configuration {c.conf}: start ({c.parameters.get('x_P0')}, "
                 f"{c.parameters.get('y_P0')}) m, belt {c.parameters.get('v_belt')} m/s")
        with tempfile.TemporaryDirectory(dir=out) as scratch:
            written = engagement_figures(r["result"], Path(scratch), title=title,
                                         belt=r.get("belt"))
            by_kind = {Path(f).stem: f for f in written}
            for number in c.figures:
                kind = FIGURES.get(int(number), (None,))[0]
                if kind in by_kind:
                    target = out / f"figure{int(number)}_{kind}.png"
                    shutil.copyfile(by_kind[kind], target)
                    files[int(number)] = str(target)
    return files


def _format(value, column) -> str:
    if value is None:
        return "-"
    return f"{value:.3f}"


def table_text(report: dict) -> str:
    """Table 3, ours beside the paper's, with deviations; '*' marks a cell outside
    tolerance."""
    short = {**SHORT_NAMES, "engagement_time_s": "T (s)"}
    head = f"{'conf':>4s} {'':6s}" + "".join(f"{short[c]:>9s}" for c in COLUMNS)
    lines = ["Table 3: ours (seed %d, angles %s) beside the paper's; * = outside tolerance"
             % (report["seed"], report["angle_convention"]), head]
    for row in report["configurations"]:
        lines.append(f"{row['conf']:>4d} {'ours':6s}" + "".join(
            f"{_format(row['ours'][c], c):>8s}{'*' if not row['within'][c] else ' '}"
            for c in COLUMNS))
        lines.append(f"{'':>4s} {'paper':6s}" + "".join(
            f"{_format(row['paper'][c], c):>8s} " for c in COLUMNS))
        lines.append(f"{'':>4s} {'dev':6s}" + "".join(
            f"{_format(row['deviation'][c], c):>8s} " for c in COLUMNS))
        lines.append(f"{'':>4s} {'noise':6s}" + "".join(
            f"{('+-' + format(row['noise'][c]['std'], '.3f')) if row['noise'][c]['std'] is not None else '-':>8s} "
            for c in COLUMNS))
    s = report["score"]
    lines.append(f"agreement: {s['within']}/{s['cells']} cells within tolerance "
                 f"({100 * s['share']:.0f} %); tolerances: time and speed 20 %, angles "
                 f"5 deg, joint speeds 2 rad/s")
    over = report.get("score_over_seeds") or {}
    if over.get("within"):
        seeds = report.get("seeds") or []
        span = f" ({seeds[0]}-{seeds[-1]})" if seeds else ""
        spread = f", sd {over['std']:.2f}" if over.get("std") is not None else ""
        lines.append(f"over {len(over['within'])} other seeds{span}: {over['mean']:.2f} "
                     f"cells within tolerance on average{spread} (from {over['min']} to "
                     f"{over['max']}); per seed: "
                     + " ".join(str(n) for n in over["within"]))
    units = ", ".join(f"{short[c]} in {UNITS[c]}" for c in COLUMNS)
    lines.append(f"units: {units}")
    return "\n".join(lines)
