"""The sections of the paper's study: Tables 1-3, Figures 9-15, the modelling choices.

Table 1 is read from the engagement diagram (the values the simulation used, beside
the paper's); Table 2 from the scenario file (with the evidence for each value);
Table 3 and Figures 9-15 from :func:`beltsync_assembly_line.paper.reproduce.reproduce`, so that the
report's numbers are those of ``beltsync reproduce --json`` for the same seeds. Table 3
numbers are formatted with :func:`table3_number` (3 decimals, as ``beltsync
reproduce`` prints them).
"""

from __future__ import annotations

import csv
import math
from importlib import resources
from pathlib import Path

from beltsync_assembly_line.paper.explanations import EXPLAINED_NOT_REPRODUCED, explain
from beltsync.analysis.engagement import COLUMNS, UNITS
from beltsync_assembly_line.paper.table3 import tolerance
from beltsync_assembly_line.report.paper_sensitivity import (ceiling_table, seed_score, sensitivity_table,
                                              study_marks)
from beltsync.report.sections import number, relative, value_text
from beltsync.report.study import parameter_value
from beltsync_assembly_line.report.outcomes import paper_run, paper_spec

__all__ = ["TABLE1_PATHS", "COLUMN_TITLES", "table3_number", "table1", "table2", "table3",
           "figures", "choices", "paper_table1"]

#: Where each symbol of the paper's Table 1 is used in diagrams/engagement.yaml.
TABLE1_PATHS = {
    "a1": "manipulator.arm.a1", "a2": "manipulator.arm.a2",
    "d1": "manipulator.arm.d1", "d2": "manipulator.arm.d2",
    "m1": "manipulator.arm.m1", "m2": "manipulator.arm.m2",
    "Ic1": "manipulator.arm.Ic1", "Ic2": "manipulator.arm.Ic2",
    "b1": "manipulator.arm.b1", "b2": "manipulator.arm.b2",
    "wc1": "controller.pi.omega_c1", "wc2": "controller.pi.omega_c2",
    "zc1": "controller.pi.zeta_c1", "zc2": "controller.pi.zeta_c2",
    "L": "belt.belt.L", "rho": "belt.belt.rho", "d": "belt.belt.d",
}

#: Column titles of Table 3, with units.
COLUMN_TITLES = {
    "engagement_time_s": "T (s)", "vP_max_m_s": "vP max (m/s)",
    "theta1_min_deg": "θ1 min (deg)", "theta1_max_deg": "θ1 max (deg)",
    "theta2_min_deg": "θ2 min (deg)", "theta2_max_deg": "θ2 max (deg)",
    "dtheta1_min_rad_s": "dθ1/dt min (rad/s)", "dtheta1_max_rad_s": "dθ1/dt max (rad/s)",
    "dtheta2_min_rad_s": "dθ2/dt min (rad/s)", "dtheta2_max_rad_s": "dθ2/dt max (rad/s)",
}

_WIDTHS = [0.045, 0.105] + [0.085] * 10
_ALIGN = ["center", "left"] + ["right"] * 10
_UNITS = {"x_P0": "m", "y_P0": "m", "v_belt": "m/s", "v_Pe": "m/s"}


def table3_number(value) -> str:
    """A Table 3 number as the report (and ``beltsync reproduce``) prints it."""
    return "-" if value is None else f"{value:.3f}"


def paper_table1() -> list[dict]:
    """The rows of the paper's Table 1 (package copy): parameter, symbol, value, unit."""
    text = resources.files("beltsync_assembly_line.paper").joinpath("data/table1.csv").read_text()
    return list(csv.DictReader(text.splitlines()))


def _paper_model(outcome):
    from beltsync.diagram.resolve import load_model
    return load_model(paper_spec(outcome.study).scenarios.diagram)


# -- Table 1 --------------------------------------------------------------------------
def table1(doc, outcome) -> None:
    """Table 1 as used: each value read from the diagram, beside the paper's."""
    model = _paper_model(outcome)
    doc.heading("Table 1: the model's parameters as used", 1)
    doc.paragraph(f"Each value is read from the resolved diagram "
                  f"{relative(model.file)} (configuration 1), not retyped. 'Also in' lists "
                  "the other blocks that hold a parameter of the same name (they must "
                  "agree: the controller and the guidance carry their own copies of the "
                  "arm's values).", "lead")
    rows = [["parameter", "symbol", "paper", "used", "unit", "block.parameter",
             "also in (same value)"]]
    highlight = []
    for r, item in enumerate(paper_table1(), start=1):
        symbol = item["symbol"]
        path = TABLE1_PATHS.get(symbol)
        paper_value = float(item["value"])
        if path is None:
            rows.append([item["parameter"], symbol, item["value"], "not used", item["unit"],
                         "-", "-"])
            highlight.append((3, r))
            continue
        value, unit = parameter_value(model, path)
        others = _same_name(model, path)
        rows.append([item["parameter"], symbol, item["value"], number(value, 6),
                     unit or item["unit"], path, others])
        if not math.isclose(float(value), paper_value, rel_tol=1e-4):
            highlight.append((3, r))
    doc.table(rows, "The paper's Table 1 beside the values the simulation used, in SI "
                    "units (the unit column); a red cell differs from the paper by more "
                    "than 0.01 %. The loop bandwidths are used as 2π·10 rad/s exactly "
                    "(the paper prints 62.832).",
              col_widths=[0.23, 0.08, 0.08, 0.09, 0.1, 0.2, 0.22],
              align=["left", "left", "right", "right", "left", "left", "left"],
              highlight=highlight, label="Table 1")


def _same_name(model, path: str) -> str:
    """Other leaves of `model` with a parameter named like the end of `path`, and
    whether each holds the same value."""
    *block, name = path.split(".")
    value, _ = parameter_value(model, path)
    out = []
    for leaf, b in model.leaves():
        dotted = ".".join(leaf)
        if dotted == ".".join(block) or name not in {p.name for p in b.type.params}:
            continue
        other = getattr(b.params, name)
        same = math.isclose(float(other), float(value), rel_tol=1e-12)
        out.append(dotted + ("" if same else f" (differs: {number(other)})"))
    return ", ".join(out) if out else "-"


# -- Table 2 --------------------------------------------------------------------------
def table2(doc, outcome) -> None:
    """The reconstructed Table 2, with the evidence for each value."""
    scenarios = paper_spec(outcome.study).scenarios
    doc.heading("Table 2: the engagement configurations, reconstructed", 1)
    doc.paragraph(" ".join(scenarios.description.split()), "lead")
    names = []
    for c in scenarios.configurations:
        names += [n for n in c.parameters if n not in names]
    header = ["conf"] + [f"{n} ({_UNITS[n]})" if n in _UNITS else n for n in names] + \
        ["paper figures", "evidence"]
    rows = [header]
    bold = []
    for r, c in enumerate(scenarios.configurations, start=1):
        row = [str(c.conf)]
        for k, n in enumerate(names, start=1):
            row.append(value_text(c.parameters[n]) if n in c.parameters else "-")
            if n in c.reconstructed:
                bold.append((k, r))
        row.append(", ".join(str(f) for f in c.figures) or "-")
        row.append(" ".join(c.evidence.split()))
        rows.append(row)
    n = len(names)
    doc.table(rows, f"The configurations of {relative(scenarios.file)}: initial tip "
                    "position (x_P0, y_P0), belt speed v_belt and initial engagement speed "
                    "v_Pe, the paper's figures each is drawn in, and where each value comes "
                    "from. Values in bold are reconstructed (not given by the paper).",
              col_widths=[0.05] + [0.075] * n + [0.08, 0.87 - 0.075 * n],
              align=["center"] + ["right"] * n + ["center", "left"], bold=bold,
              label="Table 2")


# -- Table 3 --------------------------------------------------------------------------
def table3(doc, outcome) -> None:
    """Table 3, ours beside the paper's, the score, explanations, the noise spread."""
    report = paper_run(outcome)
    doc.heading("Table 3: results, ours beside the paper's", 1)
    score = report["score"]
    time_tol = tolerance("engagement_time_s", 1.0)
    doc.paragraph(
        f"Each configuration of Table 2 is run with seed {report['seed']} "
        f"({report['solver']}, step {number(report['step'])} s, torque disturbance and "
        "sensor noise on, stopping at the catch); the cells are taken over the engagement "
        f"(t = 0 to the catch), joint angles {report['angle_convention']}. A cell is within "
        f"tolerance when engagement time and maximum tip speed are within "
        f"{100 * time_tol:.0f} % of the paper's value, joint angles within "
        f"{tolerance('theta1_min_deg', 0.0):g} deg and joint speeds within "
        f"{tolerance('dtheta1_min_rad_s', 0.0):g} rad/s. "
        f"Agreement score: {score['within']} of {score['cells']} cells within tolerance "
        f"({100 * score['share']:.0f} %).", "lead")
    seed_score(doc, report)
    n_seeds = len(report["seeds"])
    rows = [["conf", ""] + [COLUMN_TITLES[c] for c in COLUMNS]]
    highlight, lines, bold, marked = [], [], [], []
    for row in report["configurations"]:
        lines.append(len(rows))
        start = len(rows)
        rows.append([str(row["conf"]), "ours"] + [table3_number(row["ours"][c])
                                                  for c in COLUMNS])
        rows.append(["", "paper"] + [table3_number(row["paper"][c]) for c in COLUMNS])
        rows.append(["", "ours - paper"] + [table3_number(row["deviation"][c])
                                            for c in COLUMNS])
        for k, c in enumerate(COLUMNS, start=2):
            if not row["within"][c]:
                cells = [(k, start), (k, start + 2)]
                if (row["conf"], c) in EXPLAINED_NOT_REPRODUCED:
                    marked += cells
                else:
                    highlight += cells
                bold.append((k, start))
    doc.table(rows, f"The paper's Table 3 reproduced: ours (seed {report['seed']}) beside "
                    "the paper's, "
                    "and the deviation, in the units of each column (s, m/s, deg, rad/s). "
                    "Red cells are outside tolerance; amber cells are outside tolerance "
                    "and explained, not reproduced (the joint-2 speed minima: see below).",
              col_widths=_WIDTHS, highlight=highlight, bold=bold, marked=marked,
              row_lines=lines[1:], font_size=6.6, align=_ALIGN, label="Table 3")
    outside = [(row, c) for row in report["configurations"] for c in COLUMNS
               if not row["within"][c]]
    doc.heading("Cells outside tolerance", 2)
    if not outside:
        doc.paragraph("Every cell is within tolerance.")
    items = []
    for row, c in outside:
        items.append(f"<b>Configuration {row['conf']}, {COLUMN_TITLES[c]}</b>: ours "
                     f"{table3_number(row['ours'][c])}, the paper's "
                     f"{table3_number(row['paper'][c])}, deviation "
                     f"{table3_number(row['deviation'][c])} {UNITS[c]} (tolerance "
                     f"{table3_number(tolerance(c, row['paper'][c]))} {UNITS[c]}). "
                     + _escape(explain(row["conf"], c, row)))
    if items:
        doc.bullets(items, markup=True)
    from beltsync_assembly_line.report.paper_fold import fold_section
    fold_section(doc, outcome)
    _noise_table(doc, report, n_seeds)
    _facts_table(doc, report, n_seeds)
    sensitivity_table(doc)
    ceiling_table(doc)


def _escape(text: str) -> str:
    from beltsync.report.document import escape
    return escape(text)


def _noise_table(doc, report, n_seeds: int) -> None:
    doc.heading("Noise spread over seeds", 2)
    if n_seeds == 0:
        doc.paragraph("No other noise realisations were run (--seeds 0).")
        return
    seeds = report["seeds"]
    doc.paragraph(f"Every configuration is run again with {n_seeds} other noise "
                  f"realisations (seeds {seeds[0]} to {seeds[-1]}); the mean and standard "
                  "deviation of each cell over them tell the differences due to noise from "
                  "the others.", "lead")
    rows = [["conf", ""] + [COLUMN_TITLES[c] for c in COLUMNS]]
    lines = []
    for row in report["configurations"]:
        lines.append(len(rows))
        noise = row["noise"]
        rows.append([str(row["conf"]), "mean"] + [table3_number(noise[c]["mean"])
                                                  for c in COLUMNS])
        rows.append(["", "std"] + [table3_number(noise[c]["std"]) for c in COLUMNS])
        rows.append(["", "runs"] + [str(noise[c]["n"]) for c in COLUMNS])
    doc.table(rows, f"Mean and standard deviation of each Table 3 cell over {n_seeds} "
                    "noise seeds, in the units of each column (s, m/s, deg, rad/s); 'runs' "
                    "counts the seeds that gave the cell (a miss has no engagement time).",
              col_widths=_WIDTHS, row_lines=lines[1:], font_size=6.6, align=_ALIGN)


def _facts_table(doc, report, n_seeds: int) -> None:
    rows = [["conf", "ended", "catch at (s)", "closest approach (m)",
             f"catches in {n_seeds} seeds", "θ1 min, unwrapped (deg)",
             "θ1 max, unwrapped (deg)", "θ2 min, unwrapped (deg)", "θ2 max, unwrapped (deg)"]]
    for row in report["configurations"]:
        u = row["unwrapped"]
        rows.append([str(row["conf"]), row["stop_reason"], table3_number(row["stop_time"]),
                     number(row["miss_distance_m"], 3), str(row["catches_over_seeds"]),
                     table3_number(u["theta1_min_deg"]), table3_number(u["theta1_max_deg"]),
                     table3_number(u["theta2_min_deg"]), table3_number(u["theta2_max_deg"])])
    doc.table(rows, "How each engagement ended (condition: the catch), when (s), the "
                    "closest approach of tip and slot (m), how many of the noise seeds also "
                    "caught, and the joint angles unwrapped (deg; Table 3 above uses them "
                    "wrapped).", col_widths=[0.05, 0.1, 0.1, 0.12, 0.11, 0.13, 0.13, 0.13,
                                               0.13],
              align=["center", "left"] + ["right"] * 7)


# -- Figures 9-15 ---------------------------------------------------------------------
def figures(doc, outcome) -> None:
    """The paper's Figures 9-15 from our engagements."""
    from beltsync_assembly_line.paper.reproduce import FIGURES
    report = paper_run(outcome)
    doc.heading("Figures 9-15: the engagements", 1)
    by_number = {}
    for row in report["configurations"]:
        for n in row["figures"]:
            by_number[int(n)] = row
    for n in sorted(report["figures"]):
        row = by_number.get(int(n))
        if row is None:
            continue
        kind = FIGURES[int(n)][0]
        doc.figure(Path(report["figures"][n]), _caption(int(n), kind, row, report),
                   max_height_fraction=0.5 if kind == "geometry" else 0.36,
                   label=f"Figure {int(n)}")


def _caption(n: int, kind: str, row: dict, report: dict) -> str:
    p = row["parameters"]
    end = (f"the catch at {table3_number(row['stop_time'])} s" if row["caught"]
           else f"the end of the run at {table3_number(row['stop_time'])} s (no catch)")
    where = (f"configuration {row['conf']}: tip from ({value_text(p.get('x_P0'))}, "
             f"{value_text(p.get('y_P0'))}) m, belt {value_text(p.get('v_belt'))} m/s, "
             f"v_Pe {value_text(p.get('v_Pe'))} m/s, seed {report['seed']}")
    what = {
        "geometry": "Engagement geometry: the belt's centre line (grey band), the slot's "
                    "path S (red) and the tip's path P (blue) in the world frame F0, x and y "
                    f"in m, from t = 0 (dot) to {end} (cross)",
        "speed": f"Tip speed v_P in m/s against time in s, from t = 0 to {end}",
        "angles": "Joint angles θ1 and θ2 in deg (unwrapped) against time in s, from "
                  f"t = 0 to {end}",
        "speeds": f"Joint speeds dθ1/dt and dθ2/dt in rad/s against time in s, to {end}",
        "accelerations": "Joint accelerations d²θ1/dt² and d²θ2/dt² in rad/s² against "
                         f"time in s, to {end}",
    }[kind]
    return f"{what}; {where}."


# -- modelling choices ----------------------------------------------------------------
def choices(doc, outcome) -> None:
    """Every modelling choice the paper leaves open, and what was chosen."""
    from beltsync.diagram.resolve import load_model
    study = outcome.study
    doc.heading("Modelling choices the paper leaves open", 1)
    doc.paragraph("What the paper does not fix, and what this reproduction chose. Values "
                  "named by a block parameter are read from the diagram the report ran.",
                  "lead")
    rows = [["choice", "chosen", "why"]]
    if paper_spec(study) is not None:
        scenarios = paper_spec(study).scenarios
        for c in scenarios.configurations:
            if c.reconstructed:
                chosen = ", ".join(f"{n} = {value_text(c.parameters[n])}"
                                   + (f" {_UNITS[n]}" if n in _UNITS else "")
                                   for n in c.reconstructed)
                rows.append([f"Table 2, configuration {c.conf}", chosen,
                             " ".join(c.evidence.split())])
        if paper_run(outcome) is not None:
            rows.append(["noise realisation", f"seed {paper_run(outcome)['seed']} for Table 3 "
                         f"and Figures 9-15; {len(paper_run(outcome)['seeds'])} more for the "
                         "spread", "The paper's random sequences are unknown; the spread "
                         "over seeds shows what the choice changes."
                         + study_marks("noise realisation")])
            rows.append(["joint angle convention of Table 3",
                         paper_run(outcome)["angle_convention"],
                         "Matches configuration 5's theta1 maximum of 180 deg "
                         "(docs/reproduction.md); the unwrapped values are reported too."
                         + study_marks("joint angle convention of Table 3")])
    models = {}
    for choice in study.choices:
        if choice.param is not None:
            key = choice.diagram or (paper_spec(study).scenarios.diagram if paper_spec(study)
                                     else study.runs[0].diagram)
            if key not in models:
                models[key] = load_model(key)
            value, unit = parameter_value(models[key], choice.param)
            unit = choice.unit or ("" if unit == "-" else unit)
            chosen = f"{value_text(value)}{(' ' + unit) if unit else ''} ({choice.param})"
        else:
            chosen = choice.value
        rows.append([choice.choice, chosen,
                     choice.why + study_marks(choice.param or choice.choice)])
    doc.table(rows, "Modelling choices: what the paper leaves open, the value or form "
                    "chosen (with its unit and, where it is a parameter, the block parameter "
                    "it was read from), and the reason.", col_widths=[0.19, 0.34, 0.47],
              align=["left", "left", "left"], font_size=7)
