"""How many Table 3 cells choosing Table 2 can reach: the ceiling, recomputable.

The seed-mean score of a whole Table 2 is the sum of its configurations' means (the same
seeds serve every configuration, :mod:`beltsync_assembly_line.paper.seeds`). So the best that any
Table 2 of the grid can score on the seed mean is the sum, over the configurations, of
each configuration's best candidate: the grid's **ceiling**. It is exact, not a bound:
no Table 2 of the grid does better, and the one made of the best candidates (if the
figure captions allowed it) reaches it.

Per cell, :func:`grid_ceiling` counts on how many seeds the best candidate has the cell
inside, and on how many seeds the best candidate *for that cell alone* does. A cell
that no candidate of the grid brings inside on any seed is **systematic**: no Table 2
can give it. A cell the best candidate has on some seeds but not all is
**noise-limited** (a coin flip over seeds). A cell that the best candidate never has
but some other candidate does is **traded** (another v_Pe gets it, and loses more
elsewhere).

:func:`variant_ceiling` adds the modelling choices that were studied, from the recorded
studies of the package (``beltsync/paper/data``): per configuration, the best seed mean
of any variant of the sensitivity study (the current Table 2 under another choice),
any refit of the elbow study (v_Pe chosen again under the choice) and any value of the
feedforward filter (Table 2 chosen again under it). Summed over the configurations, this
is an upper bound even for a model that could make a different choice in each
configuration.
"""

from __future__ import annotations

import csv
from importlib import resources

from beltsync.analysis.engagement import COLUMNS
from beltsync_assembly_line.paper.table3 import SHORT_NAMES

__all__ = ["cell_counts", "grid_ceiling", "recorded_configuration_scores",
           "variant_ceiling", "ceiling_text", "write_ceiling", "recorded_ceiling", "TARGET",
           "read_data_csv"]

#: The issue's target: cells within tolerance on the seed mean, of 50.
TARGET = 45.0


def cell_counts(cells_of_seeds: list, paper_row: dict) -> dict:
    """``{column: number of seeds with the cell within tolerance}``."""
    from beltsync_assembly_line.paper.table3 import within
    return {c: int(sum(within(c, cells.get(c), paper_row[c]) for cells in cells_of_seeds))
            for c in COLUMNS}


def _kind(best: int, anyone: int, n: int) -> str:
    if best == n:
        return "every seed"
    if anyone == 0:
        return "systematic"
    if best == 0:
        return "traded"
    return "noise-limited"


def grid_ceiling(rows: list, best: dict) -> dict:
    """The ceiling of the grid, per configuration and cell.

    Parameters
    ----------
    rows : list of dict
        Scored candidates (:func:`beltsync_assembly_line.paper.seeds.score_candidates`), each with
        ``cells_within`` (``{column: seeds inside}``) and ``within`` (one count per seed).
    best : dict
        ``{conf: row}``: each configuration's best candidate over the whole grid, by the
        study's rule.

    Returns
    -------
    dict
        ``{"confs": {conf: {...}}, "total": float}``; per configuration ``parameters``,
        ``mean``, ``min``, ``max`` of its best candidate, ``seeds`` (n), ``cells``
        (``{column: {"best": seeds inside for the best candidate, "any": the most seeds
        any candidate has it inside, "kind": "every seed" | "noise-limited" | "traded"
        | "systematic", "with": the best candidate that has the cell inside on at least
        half the seeds, ``{"mean", "v_belt", "v_Pe"}``, or None}}``: what the cell costs)
        and ``bound``: the sum over cells of ``any / n``, an upper bound on the mean of
        every candidate (each cell at its own best candidate).
    """
    out = {}
    for conf, top in sorted(best.items()):
        mine = [r for r in rows if r["conf"] == conf]
        n = len(top["within"])
        cells = {}
        for c in COLUMNS:
            anyone = max(r["cells_within"][c] for r in mine)
            k = top["cells_within"][c]
            holding = [r for r in mine if 2 * r["cells_within"][c] >= n]
            top_with = max(holding, key=_order) if holding else None
            cells[c] = {"best": k, "any": anyone, "kind": _kind(k, anyone, n),
                        "with": None if top_with is None else {
                            "mean": top_with["mean"],
                            "v_belt": top_with["parameters"]["v_belt"],
                            "v_Pe": top_with["parameters"]["v_Pe"]}}
        out[conf] = {"parameters": dict(top["parameters"]), "mean": top["mean"],
                     "min": top["min"], "max": top["max"], "seeds": n, "cells": cells,
                     "bound": sum(cell["any"] for cell in cells.values()) / n}
    return {"confs": out, "total": float(sum(v["mean"] for v in out.values()))}


def _order(row):
    # the study's order of candidates (beltsync_assembly_line.paper.seeds): mean, worst seed, cost
    return (round(row["mean"], 9), row["min"], -row.get("cost", 0.0))


def read_data_csv(name: str) -> list:
    """The rows (dicts by column) of the CSV file `name` in the packaged
    ``beltsync/paper/data``; no rows if there is no such file."""
    base = resources.files("beltsync_assembly_line.paper").joinpath("data")
    try:
        return list(csv.DictReader(base.joinpath(name).read_text().splitlines()))
    except FileNotFoundError:
        return []


def recorded_configuration_scores() -> dict:
    """The seed mean of every configuration under every studied choice, as recorded.

    Returns
    -------
    dict
        ``{source: {conf: mean cells within tolerance}}``, sources named
        ``sensitivity:VARIANT`` (the sum over cells of the share of seeds within),
        ``elbow:CHOICE`` (v_Pe refitted) and ``feedforward:TAU`` (Table 2 chosen again);
        empty where the package holds no record.
    """
    out = {}
    for r in read_data_csv("sensitivity_cells.csv"):
        key = f"sensitivity:{r['variant']}"
        out.setdefault(key, {})
        conf = int(r["conf"])
        out[key][conf] = out[key].get(conf, 0.0) + float(r["within_share"])
    for r in read_data_csv("elbow_refit.csv"):
        out.setdefault(f"elbow:{r['choice']}", {})[int(r["conf"])] = float(r["mean"])
    for r in read_data_csv("feedforward_select.csv"):
        out.setdefault(f"feedforward:{r['tau_f_ms']}ms", {})[int(r["conf"])] = float(r["mean"])
    return out


def variant_ceiling(grid: dict, recorded: dict | None = None) -> dict:
    """Per configuration, the best seed mean over the grid and the recorded choices.

    Returns
    -------
    dict
        ``{"confs": {conf: {"mean": best, "source": where}}, "total": sum,
        "sources": number of recorded choices}``; ``source`` ``"grid"`` is the grid's
        best candidate under the model's own choices.
    """
    recorded = recorded_configuration_scores() if recorded is None else recorded
    confs = {}
    for conf, g in grid["confs"].items():
        best = {"mean": g["mean"], "source": "grid"}
        for source, scores in sorted(recorded.items()):
            if conf in scores and scores[conf] > best["mean"] + 1e-9:
                best = {"mean": scores[conf], "source": source}
        confs[conf] = best
    return {"confs": confs, "total": float(sum(v["mean"] for v in confs.values())),
            "sources": len(recorded)}


def ceiling_text(grid: dict, variants: dict | None = None) -> str:
    """The ceiling as ``beltsync reproduce --study select`` prints it."""
    any_conf = next(iter(grid["confs"].values()), None)
    n = any_conf["seeds"] if any_conf else 0
    lines = [f"ceiling: each configuration's best candidate over the whole grid "
             f"(seeds of {n} with each cell inside; in brackets the most seeds any "
             f"candidate has it; ! systematic: no candidate on any seed, ~ noise-limited, "
             f"> traded: only other candidates have it)"]
    marks = {"every seed": " ", "noise-limited": "~", "traded": ">", "systematic": "!"}
    for conf, g in grid["confs"].items():
        p = g["parameters"]
        cells = " ".join(f"{SHORT_NAMES[c]} {cell['best']}{marks[cell['kind']]}"
                         + (f"[{cell['any']}]" if cell["any"] != cell["best"] else "")
                         for c, cell in g["cells"].items())
        lines.append(f"  conf {conf}: {g['mean']:.2f} (belt {p['v_belt']}, v_Pe "
                     f"{p['v_Pe']}; {g['min']}-{g['max']}); cell by cell at most "
                     f"{g['bound']:.2f}: {cells}")
        missed = []
        for c, cell in g["cells"].items():
            if 2 * cell["best"] >= n:
                continue
            w = cell["with"]
            missed.append(f"{SHORT_NAMES[c]} " + ("no candidate" if w is None else
                          f"{w['mean']:.2f} (belt {w['v_belt']}, v_Pe {w['v_Pe']})"))
        if missed:
            lines.append("      missed on most seeds; the best candidate that has it on "
                         "half of them or more: " + "; ".join(missed))
    systematic = [f"{conf}:{SHORT_NAMES[c]}" for conf, g in grid["confs"].items()
                  for c, cell in g["cells"].items() if cell["kind"] == "systematic"]
    bound = sum(g["bound"] for g in grid["confs"].values())
    lines.append(f"  grid ceiling {grid['total']:.2f} of 50 on the seed mean (target "
                 f"{TARGET:.0f}); cell by cell at most {bound:.2f}; systematic cells: "
                 + (", ".join(systematic) or "none"))
    if variants is not None:
        if variants["sources"] == 0:
            lines.append("  no recorded studies of the modelling choices in this "
                         "installation")
        else:
            parts = [f"{v['mean']:.2f} ({v['source']})" for v in variants["confs"].values()]
            lines.append(f"  with the {variants['sources']} recorded modelling choices "
                         f"(any choice in each configuration): " + ", ".join(parts)
                         + f"; total {variants['total']:.2f}"
                         + (" < " if variants["total"] < TARGET else " >= ")
                         + f"{TARGET:.0f}")
    return "\n".join(lines)


def write_ceiling(study: dict, folder):
    """``select_ceiling.csv`` in `folder`: the grid ceiling of a select study, one row
    per configuration and cell (the best candidate's belt speed, v_Pe and seed mean, the
    seeds with the cell inside for it and for any candidate, the cell's kind), and
    per configuration the best seed mean over the recorded modelling choices with its
    source. The package keeps the recorded copy in ``beltsync/paper/data`` for the
    report. Returns the path."""
    from pathlib import Path
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "select_ceiling.csv"
    variants = (study.get("variant_ceiling") or {}).get("confs", {})
    with path.open("w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["conf", "v_belt", "v_Pe", "seeds", "mean", "column", "best", "any",
                    "kind", "with_mean", "with_v_belt", "with_v_Pe", "choices_mean",
                    "choices_source"])
        for conf, g in study["ceiling"]["confs"].items():
            v = variants.get(conf, {})
            for column, cell in g["cells"].items():
                holder = cell.get("with") or {}
                w.writerow([conf, g["parameters"]["v_belt"], g["parameters"]["v_Pe"],
                            g["seeds"], f"{g['mean']:.3f}", column, cell["best"],
                            cell["any"], cell["kind"],
                            f"{holder['mean']:.3f}" if holder else "",
                            holder.get("v_belt", ""), holder.get("v_Pe", ""),
                            "" if "mean" not in v else f"{v['mean']:.3f}",
                            v.get("source", "")])
    return path


def recorded_ceiling() -> dict:
    """The recorded grid ceiling (``select_ceiling.csv``): ``{conf: {"v_belt", "v_Pe",
    "seeds", "mean", "choices_mean", "choices_source", "cells": {column: {"best",
    "any", "kind", "with"}}}}``; empty when the package holds no record."""
    out = {}
    for r in read_data_csv("select_ceiling.csv"):
        conf = int(r["conf"])
        entry = out.setdefault(conf, {
            "v_belt": float(r["v_belt"]), "v_Pe": float(r["v_Pe"]),
            "seeds": int(r["seeds"]), "mean": float(r["mean"]),
            "choices_mean": float(r["choices_mean"]) if r["choices_mean"] else None,
            "choices_source": r["choices_source"], "cells": {}})
        entry["cells"][r["column"]] = {
            "best": int(r["best"]), "any": int(r["any"]), "kind": r["kind"],
            "with": None if not r["with_mean"] else {
                "mean": float(r["with_mean"]), "v_belt": float(r["with_v_belt"]),
                "v_Pe": float(r["with_v_Pe"])}}
    return out
