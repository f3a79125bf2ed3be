"""The elbow's fold in the paper report's Table 3 section: the joint-2 speed minima of
configurations 1-4, explained and not reproduced (:mod:`beltsync_assembly_line.paper.fold`).

The numbers of the paragraph and the figure come from
:func:`beltsync_assembly_line.paper.fold.fold_study` run by the report (the scenarios' seed), so they
are those of ``beltsync reproduce --study fold`` for the same scenarios.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from beltsync.analysis.figures import save  # noqa: E402
from beltsync_assembly_line.report.outcomes import fold_run

__all__ = ["fold_figure", "fold_section"]


def fold_figure(study: dict, path: Path) -> Path:
    """Left: the elbow speed against the tip's radial speed over each configuration's
    fold (t = 0 to the smallest theta2; model, lines), with the model's minimum (dots)
    and the paper's minimum at the radial speed it implies through the same lever
    (open squares; the bar: the lever's range over the fold). Right: the tip's radial
    speed against time over the fold (lines) and the speed each paper minimum implies
    (dashed). PNG at `path`; returned."""
    fig, (ax, right) = plt.subplots(1, 2, figsize=(7.4, 3.3),
                                    gridspec_kw={"width_ratios": [1.15, 1.0]})
    lowest = 0.0
    for k, row in enumerate(study["configurations"]):
        colour = f"C{k}"
        p = row["profile"]
        ax.plot(p["r_dot"], p["theta2_dot"], color=colour, lw=1.4)
        ax.plot([row["r_dot"]], [row["theta2_dot"]], "o", color=colour, ms=5)
        implied = row["implied_r_dot"]             # m/s, [lever max, lever min] products
        middle = row["paper_theta2_dot_min"] * row["lever"]
        ax.errorbar([middle], [row["paper_theta2_dot_min"]],
                    xerr=[[middle - min(implied)], [max(implied) - middle]],
                    fmt="s", mfc="none", color=colour, ms=6, capsize=3)
        ax.plot([0.0, middle], [0.0, row["paper_theta2_dot_min"]], ":", color=colour,
                lw=0.9)
        lowest = min(lowest, min(implied))
        right.plot(p["time"], p["r_dot"], color=colour, lw=1.4,
                   label=f"configuration {row['conf']}")
        right.axhline(middle, color=colour, ls="--", lw=1.0)
    ax.set_xlim(lowest * 1.08, 0.6)
    for axis in (ax, right):
        axis.axhline(0.0, color="0.6", lw=0.6)
        axis.grid(alpha=0.3)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("tip's radial speed dr/dt (m/s)")
    ax.set_ylabel("elbow speed dθ2/dt (rad/s)")
    right.set_ylim(lowest * 1.08, 1.0)
    right.set_xlabel("time (s), over the fold")
    right.set_ylabel("dr/dt (m/s): model (solid), paper implied (dashed)", fontsize=8)
    right.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return save(fig, Path(path))


def _span(values, digits: int = 1) -> str:
    lo, hi = min(values), max(values)
    joint = " to " if lo < 0 else "-"
    return f"{lo:.{digits}f}{joint}{hi:.{digits}f}"


def fold_section(doc, outcome) -> None:
    """The subsection of Table 3's page on the four cells explained, not reproduced."""
    study = fold_run(outcome)
    if not study or not study["configurations"]:
        return
    rows = study["configurations"]
    confs = ", ".join(str(r["conf"]) for r in rows)
    doc.heading("The joint-2 speed minima: explained, not reproduced", 2)
    ours = [-r["r_dot"] for r in rows]
    needed = [-sum(r["implied_r_dot"]) / 2 for r in rows]
    levers = [v for r in rows for v in r["lever_range"]]
    depth = [abs(r["theta2_min_deg"] - r["paper_theta2_min_deg"]) for r in rows]
    radii = [100 * abs(r["r_min"] - r["paper_r_min"]) for r in rows]
    tip_end = [r["tip_speed_fold_end"] for r in rows]
    tip_max = [r["tip_speed_max"] for r in rows]
    match = [r["estimator_match"] for r in rows]
    est_max = [max(m["theta1_dot_max"], m["theta2_dot_max"]) for m in match]
    lag_fold = [s["fold_theta2_dot"] for r in rows for s in r["lag"].values()]
    error = max(r["identity_error_fold"] for r in rows)
    ratio = [n / o for n, o in zip(needed, ours)]
    doc.paragraph(
        f"The amber cells of Table 3 (the joint-2 speed minima of configurations {confs}) "
        "have a cause the model explains but does not remove. The tip's distance r from "
        "the base depends on the elbow angle alone (r² = a1² + a2² + 2 a1 a2 cos θ2), so "
        "dθ2/dt = (dr/dt) / (a1 a2 |sin θ2| / r): the elbow folds exactly as fast as the "
        "tip moves toward the base, over a lever of "
        f"{_span(levers, 2)} m during the fold (on the logged runs to "
        f"{error:.1e} rad/s). The model's tip moves inward at {_span(ours)} m/s at its "
        "minimum; the paper's minima need "
        f"{_span(needed)} m/s, while its fold reaches the same depth (the θ2 minima "
        f"within {max(depth):.1f} deg, the smallest radius within {max(radii):.1f} cm). "
        f"Our tip is slow through the fold ({_span(tip_end)} m/s at its end) and "
        f"accelerates after it (to {_span(tip_max)} m/s). Speeds estimated from the noisy "
        "angles with a filtered derivative reach the paper's minima only with a filter "
        f"of {_span([1e3 * m['tau'] for m in match], 2)} ms, which lifts the joint speed "
        f"maxima to {_span(est_max)} rad/s against the paper's joint-2 maxima of "
        f"{_span([r['paper_theta2_dot_max'] for r in rows], 2)}; a slower "
        "feedforward deepens the minimum only at the end of the engagement, where the "
        f"elbow swings back (in the fold it stays at {_span(lag_fold)} rad/s). The "
        "figure shows the model's fold beside the speed each paper minimum implies "
        "(beltsync reproduce --study fold prints every number; docs/reproduction.md, "
        "\"Why the elbow is slow\").")
    path = fold_figure(study, outcome.scratch / "fold.png")
    doc.figure(path, "Left: elbow speed dθ2/dt (rad/s) against the tip's radial speed "
                     "dr/dt (m/s, negative toward the base) over the fold (t = 0 to the "
                     f"smallest θ2), configurations {confs}, seed {study['seed']}: the "
                     "model (lines; dots at its minimum) and the paper's Table 3 minimum "
                     "at the radial speed it implies through the model's lever (open "
                     "squares; bars: the lever's range over the fold); both lie on the "
                     "line the identity draws through the origin. Right: the model's "
                     "dr/dt against time (s) over the fold, and the radial speed each "
                     "paper minimum implies (dashed): the paper's tip must move toward "
                     f"the base {_span(ratio)} times faster.", max_height_fraction=0.36)
