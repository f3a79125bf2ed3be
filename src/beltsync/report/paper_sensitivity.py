"""The seed-mean score and the sensitivity study in the paper report's Table 3 section.

The score over seeds comes from the report's own run (``score_over_seeds`` of
:func:`beltsync.paper.reproduce.reproduce`); the sensitivity table from the study's
recorded output (``beltsync/paper/data/sensitivity_*.csv``, written by ``beltsync
reproduce --study sensitivity --out DIR``), since rerunning it takes minutes.
:func:`study_marks` says which modelling choices the studies examined, for the
modelling-choices table.
"""

from __future__ import annotations

__all__ = ["seed_score", "sensitivity_table", "study_marks", "MARKS"]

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
    from beltsync.paper.sensitivity import recorded_tables
    from beltsync.paper.table3 import paper_table3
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


def _short(text, decimals: int = 2) -> str:
    try:
        return f"{float(text):.{decimals}f}"
    except (TypeError, ValueError):
        return "-"


def study_marks(key: str) -> str:
    """Text for the modelling-choices table: which variants of the sensitivity study
    examined the choice named `key` (its parameter or its name), with their scores;
    empty if none did."""
    from beltsync.paper.sensitivity import recorded_tables
    variants = MARKS.get(key)
    if not variants:
        return ""
    recorded = recorded_tables()
    scores = {r["variant"]: r for r in recorded.get("scores", [])}
    base = scores.get("baseline")
    parts = [f"{v} {float(scores[v]['mean']):.2f}" for v in variants if v in scores]
    if not parts:
        return ""
    head = (f" [Examined by the sensitivity study (score over {base['seeds']} seeds, "
            f"baseline {float(base['mean']):.2f}): " if base else
            " [Examined by the sensitivity study: ")
    return head + ", ".join(parts) + ".]"
