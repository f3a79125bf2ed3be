"""The seed-mean score and the sensitivity study in the paper report's Table 3 section.

The score over seeds comes from the report's own run (``score_over_seeds`` of
:func:`beltsync_assembly_line.paper.reproduce.reproduce`); the sensitivity table from the study's
recorded output (``beltsync/paper/data/sensitivity_*.csv``, written by ``beltsync
reproduce --study sensitivity --out DIR``), since rerunning it takes minutes.
:func:`study_marks` says which modelling choices the studies examined, for the
modelling-choices table.
"""

from __future__ import annotations

__all__ = ["seed_score", "sensitivity_table", "ceiling_table", "study_marks", "MARKS",
           "TEXT_MARKS"]

#: Which sensitivity variants examined a modelling choice, by the choice's block
#: parameter (or, for a choice given as text, its name).
MARKS = {
    "catch_tolerance": ("catch_5mm", "catch_2cm", "catch_5cm"),
    "controller.pi.derivative_time_constant": ("tau_f_0.1ms", "backward_difference",
                                               "tau_f_1ms", "tau_f_10ms", "tau_f_30ms",
                                               "no_feedforward"),
    "manipulator.arm.friction": ("friction_physical",),
    "controller.pi.friction": ("friction_physical",),
    "controller.pi.gain_update_period": ("gains_1ms", "gains_10ms"),
    "manipulator.disturbance_sample_time": ("disturbance_0.1ms", "disturbance_10ms"),
    "manipulator.noise_sample_time": ("noise_1ms",),
    "joint speed measurement": ("speed_noise_1e-3", "speed_noise_1e-2", "speed_noise_1e-1"),
    "guidance.lhg.no_solution": ("pursuit",),
    "guidance.startup.ramp_time": ("startup_law_speed", "startup_joint_vector",
                                   "startup_tip_heading"),
    "guidance.limit.upper": ("tip_limit_25", "tip_limit_25_only", "no_limit",
                             "limit_before_ramp"),
}

_ELBOW = ("dtheta2_min_rad_s", (1, 2, 3, 4))


def seed_score(doc, report: dict) -> None:
    """One paragraph: the score of the scenario's seed and over the other seeds."""
    over = report.get("score_over_seeds") or {}
    score = report["score"]
    if not over.get("within"):
        doc.paragraph(f"Seed {report['seed']}: {score['within']} of {score['cells']} "
                      "cells; no other seeds were run.")
        return
    seeds = report["seeds"]
    spread = f", standard deviation {over['std']:.2f}" if over.get("std") is not None else ""
    doc.paragraph(
        f"Score over seeds: seed {report['seed']} gives {score['within']} of "
        f"{score['cells']} cells; the {len(seeds)} other seeds ({seeds[0]} to {seeds[-1]}) "
        f"give {over['mean']:.2f} on average{spread}, from {over['min']} to {over['max']} "
        f"(per seed: {' '.join(str(n) for n in over['within'])}). Table 2 was chosen on "
        "this mean, not on one seed (beltsync reproduce --study select; "
        "docs/reproduction.md). The cells of every seed are in reproduce --json "
        "(configurations[i].per_seed[j]).")


def sensitivity_table(doc) -> None:
    """The recorded sensitivity study: one row per variant."""
    from beltsync_assembly_line.paper.sensitivity import recorded_tables
    from beltsync_assembly_line.paper.table3 import paper_table3
    recorded = recorded_tables()
    doc.heading("Sensitivity to the open modelling choices", 2)
    if not recorded:
        doc.paragraph("No recorded sensitivity study in this installation "
                      "(beltsync reproduce --study sensitivity runs it).")
        return
    seeds = recorded["scores"][0]["seeds"]
    paper = paper_table3()
    column, confs = _ELBOW
    doc.paragraph(
        f"Each variant changes one choice of the engagement and runs Table 2 with {seeds} "
        "noise seeds (recorded output of beltsync reproduce --study sensitivity, with the "
        "Table 2 in use when it was recorded; docs/reproduction.md says which and has "
        "every cell). Score: cells within tolerance, mean "
        "(standard deviation) and range over the seeds. Then the seed means of the "
        "joint-2 speed minima of configurations 1-4 (the paper's "
        + ", ".join(f"{paper[c][column]:.2f}" for c in confs)
        + f" rad/s) and of configuration 5's θ1 minimum (the paper's "
        f"{paper[5]['theta1_min_deg']:.1f} deg).", "lead")
    rows = [["variant", "what changes", "score", "range"]
            + [f"dθ2/dt min {c}" for c in confs] + ["θ1 min 5"]]
    for r in recorded["scores"]:
        key = r["variant"]
        cells = [recorded["cells"].get((key, c, column), {}).get("mean") or "-"
                 for c in confs]
        th = recorded["cells"].get((key, 5, "theta1_min_deg"), {}).get("mean") or "-"
        rows.append([key, r["what"], f"{float(r['mean']):.2f} ({float(r['sd']):.2f})",
                     f"{r['min']}-{r['max']}"]
                    + [_short(v) for v in cells] + [_short(th, 1)])
    doc.table(rows, "Sensitivity of Table 3 to the modelling choices the paper leaves "
                    "open: score over the noise seeds, and the seed means of the cells "
                    "of the elbow question (rad/s; deg for θ1).",
              col_widths=[0.15, 0.33, 0.09, 0.06, 0.075, 0.075, 0.075, 0.075, 0.07],
              align=["left", "left"] + ["right"] * 7, font_size=6.4)


def ceiling_table(doc) -> None:
    """The recorded ceiling of the select study: what choosing Table 2 can reach."""
    from beltsync_assembly_line.paper.ceiling import TARGET, recorded_ceiling
    from beltsync.analysis.engagement import COLUMNS
    from beltsync_assembly_line.paper.table3 import SHORT_NAMES
    ceiling = recorded_ceiling()
    doc.heading("What choosing Table 2 can reach", 2)
    if not ceiling:
        doc.paragraph("No recorded ceiling in this installation (beltsync reproduce "
                      "--study select --out DIR writes it).")
        return
    n = next(iter(ceiling.values()))["seeds"]
    total = sum(c["mean"] for c in ceiling.values())
    choices = [c["choices_mean"] for c in ceiling.values()]
    over = (f" With any of the recorded modelling choices in each configuration the "
            f"best seed means add up to {sum(choices):.2f}."
            if all(v is not None for v in choices) else "")
    doc.paragraph(
        f"The seed-mean score of a Table 2 is the sum of its configurations' means over "
        f"the same {n} seeds, so the best any Table 2 of the grid can score is the sum of "
        f"each configuration's best candidate: {total:.2f} of 50, against the target of "
        f"{TARGET:.0f}.{over} Each cell: on how many of the {n} seeds the best candidate "
        "has it inside, and in brackets the most seeds any candidate of the grid has it "
        "(recorded output of beltsync reproduce --study select). ! marks a systematic "
        "cell (no candidate on any seed), ~ a noise-limited one (inside on some seeds), "
        "> a traded one (only other candidates have it). For each cell the best "
        "candidate misses on most seeds, the last column gives the best seed mean of a "
        "candidate that has it on half of them or more: what the cell costs.", "lead")
    marks = {"every seed": "", "noise-limited": " ~", "traded": " >", "systematic": " !"}
    rows = [["conf", "best candidate", "mean"] + [SHORT_NAMES[c] for c in COLUMNS]
            + ["any choice", "missed cells: best mean with them"]]
    for conf, c in sorted(ceiling.items()):
        cells = []
        for column in COLUMNS:
            cell = c["cells"][column]
            cells.append(f"{cell['best']}{marks[cell['kind']]}"
                         + (f" [{cell['any']}]" if cell["any"] != cell["best"] else ""))
        missed = []
        for column in COLUMNS:
            cell = c["cells"][column]
            if 2 * cell["best"] < n:
                w = cell["with"]
                missed.append(f"{SHORT_NAMES[column]} "
                              + ("none" if w is None else
                                 f"{w['mean']:.2f} (belt {w['v_belt']:g}, v_Pe "
                                 f"{w['v_Pe']:g})"))
        rows.append([str(conf), f"belt {c['v_belt']:g}, v_Pe {c['v_Pe']:g}",
                     f"{c['mean']:.2f}"] + cells
                    + ["-" if c["choices_mean"] is None else
                       f"{c['choices_mean']:.2f} ({c['choices_source']})",
                       "; ".join(missed) or "-"])
    doc.table(rows, f"The ceiling of Table 2: each configuration's best candidate over "
                    f"the grid, the seeds (of {n}) with each cell inside, and the best seed "
                    "mean under any recorded modelling choice (with its source).",
              col_widths=[0.045, 0.085, 0.05] + [0.043] * 10 + [0.13, 0.235],
              align=["center", "left", "right"] + ["right"] * 10 + ["left", "left"],
              font_size=5.8)


def _short(text, decimals: int = 2) -> str:
    try:
        return f"{float(text):.{decimals}f}"
    except (TypeError, ValueError):
        return "-"


def study_marks(key: str) -> str:
    """Text for the modelling-choices table: which of the recorded studies examined or
    made the choice named `key` (its parameter or its name), with their scores; empty if
    none did. Sources: the sensitivity study (:data:`MARKS`), the feedforward study
    (Table 2 chosen again under each tau_f, scored on held-out seeds), the elbow study
    (v_Pe refitted under each feedforward choice) and :data:`TEXT_MARKS`."""
    from beltsync_assembly_line.paper.sensitivity import recorded_tables
    parts = []
    variants = MARKS.get(key)
    if variants:
        recorded = recorded_tables()
        scores = {r["variant"]: r for r in recorded.get("scores", [])}
        base = scores.get("baseline")
        found = [f"{v} {float(scores[v]['mean']):.2f}" for v in variants if v in scores]
        if found:
            head = (f"[Examined by the sensitivity study (score over {base['seeds']} "
                    f"seeds, baseline {float(base['mean']):.2f}): " if base else
                    "[Examined by the sensitivity study: ")
            parts.append(head + ", ".join(found) + ".]")
    if key == _TAU_F:
        parts += _feedforward_marks()
    if key in TEXT_MARKS:
        parts.append(TEXT_MARKS[key])
    return (" " + " ".join(parts)) if parts else ""


_TAU_F = "controller.pi.derivative_time_constant"

#: Choices made or examined by the studies behind Table 2 that no recorded table
#: scores, by the name the modelling-choices table gives them.
TEXT_MARKS = {
    "joint angle convention of Table 3": (
        "[Examined for configuration 5's θ1 cells: wrapped to (-180, 180], unwrapped "
        "and [0, 360) (docs/reproduction.md, \"The elbow question\"); only the wrapped "
        "angle meets its maximum of 180 deg.]"),
    "noise realisation": (
        "[Chosen by the seed-mean study: Table 2 is chosen on the mean over the other "
        "seeds (beltsync reproduce --study select), not on seed 1, and checked on seeds "
        "that played no part in the choice.]"),
}


def _feedforward_marks() -> list:
    from beltsync_assembly_line.paper.ceiling import read_data_csv
    out = []
    rows = read_data_csv("feedforward_select.csv")
    if rows:
        held = {}
        for r in rows:
            held[r["tau_f_ms"]] = float(r["held_out_mean"])
        out.append(f"[Chosen by the feedforward study (beltsync reproduce --study "
                   f"feedforward): Table 2 chosen again under each tau_f on "
                   f"{rows[0]['seeds']} seeds, then scored on as many held-out seeds: "
                   + ", ".join(f"{k} ms {v:.2f}" for k, v in held.items()) + ".]")
    refits = read_data_csv("elbow_refit.csv")
    if refits:
        totals = {}
        for r in refits:
            totals[r["choice"]] = totals.get(r["choice"], 0.0) + float(r["mean"])
        out.append("[Elbow study, v_Pe refitted under each choice (beltsync reproduce "
                   "--study elbow): " + ", ".join(f"{k} {v:.2f}" for k, v in totals.items())
                   + ".]")
    return out
