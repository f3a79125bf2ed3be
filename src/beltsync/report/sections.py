"""The sections any study can include: setup, diagrams, parameters, signals, metrics
and linear (step) analyses.

Each section function takes the :class:`~beltsync.report.document.Document` and the
:class:`~beltsync.report.compute.Outcome` and adds its headings, paragraphs, tables
and figures. Numbers are formatted by :func:`number` (6 significant digits), so that
a test can format the simulation's own numbers the same way and find them in the PDF.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from beltsync.diagram.drawing.fitting import choose_bands
from beltsync.diagram.resolve import load_model
from beltsync.report.extensions import active, notes
from beltsync.report.plots import diagram_figure, signal_figure, signal_unit
from beltsync.report.study import parameter_value

__all__ = ["number", "value_text", "relative", "front", "diagrams", "composites",
           "parameters", "signals", "metrics", "step", "diagram_models",
           "output_step_info"]



def number(value, digits: int = 6) -> str:
    """`value` with `digits` significant digits; ``-`` for None or NaN."""
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    value = float(value)
    if math.isnan(value):
        return "-"
    return f"{value:.{digits}g}"


def value_text(value, digits: int = 6) -> str:
    """A parameter value for a table: numbers by :func:`number`, arrays as lists."""
    if isinstance(value, str):
        return value
    array = np.asarray(value)
    if array.ndim == 0:
        return number(array.item(), digits)
    if array.ndim == 1:
        return "[" + ", ".join(number(v, digits) for v in array) + "]"
    return "[" + ", ".join(value_text(row, digits) for row in array) + "]"


def relative(path) -> str:
    """`path` relative to the working folder when it is inside it."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


# -- front matter ---------------------------------------------------------------------
def front(doc, outcome, command: str) -> None:
    """Title, date, the study's description and the setup table (enough to rerun)."""
    study = outcome.study
    doc.paragraph(study.title, "title")
    doc.paragraph(f"beltsync report of the study '{study.name}' ({relative(study.file)}), "
                  f"{outcome.started:%Y-%m-%d %H:%M} UTC", "subtitle")
    if study.description:
        doc.paragraph(study.description)
    doc.heading("Setup", 1)
    rows = [["item", "value"],
            ["date", f"{outcome.started:%Y-%m-%d %H:%M:%S} UTC"],
            ["study file", relative(study.file)],
            ["rerun with", command]]
    for name, version in outcome.versions.items():
        rows.append([name, version])
    for run in outcome.runs:
        r = run.result
        rows.append([f"run '{run.entry.name}'",
                     f"{relative(run.entry.diagram)}; solver {r.solver}, step "
                     f"{number(r.step)} s, stop time {number(run.entry.model.solver.stop_time)}"
                     f" s; seed {r.seed if r.seed is not None else 'none'}; {r.engine} engine"
                     + (f"; set {_overrides_text(run.entry.overrides)}"
                        if run.entry.overrides else "")])
    for s in outcome.steps:
        solver = s.entry.model.solver
        rows.append([f"linear analysis '{s.entry.name}'",
                     f"{relative(s.entry.diagram)}; nonlinear overlay: solver "
                     f"{solver.method}, step {number(solver.step)} s, {s.entry.engine} engine"
                     + (f"; set {_overrides_text(s.entry.overrides)}"
                        if s.entry.overrides else "")])
    for extension, spec in active(study):
        if extension.setup_rows is not None:
            rows += extension.setup_rows(spec, outcome)
    doc.table(rows, "What was run, with which software, and how to run it again.",
              col_widths=[0.22, 0.78], align=["left", "left"])


def _overrides_text(overrides: dict) -> str:
    return ", ".join(f"{k} = {value_text(v)}" for k, v in overrides.items())


# -- diagrams -------------------------------------------------------------------------
def diagram_models(outcome) -> list:
    """``(model, what, label)`` of every distinct diagram the study runs: the study
    extensions' first (:attr:`~beltsync.report.extensions.StudyExtension.diagrams`: the
    paper's engagement diagram), then the runs', with the first run's overrides; `what`
    opens the figure's caption, `label` is the figure's own label (or None)."""
    study = outcome.study
    out, seen = [], set()
    for extension, spec in active(study):
        for path, what, label in (extension.diagrams(spec) if extension.diagrams
                                  else ()):
            path = Path(path).resolve()
            if path not in seen:
                out.append((load_model(path), what, label))
                seen.add(path)
    for entry in study.runs:
        path = Path(entry.diagram).resolve()
        if path not in seen:
            seen.add(path)
            out.append((entry.model, "", None))
    return out


def diagrams(doc, outcome) -> None:
    """Each diagram as a block diagram, on a landscape page."""
    models = diagram_models(outcome)
    doc.heading("Block diagram" + ("s" if len(models) > 1 else ""), 1, page="landscape")
    for k, (model, what, label) in enumerate(models):
        path = diagram_figure(model, outcome.scratch / f"diagram{k}.png")
        inside = (" (their insides follow)" if outcome.study.includes("composites")
                  else "")
        parts = ("composite blocks are single boxes" + inside + "; "
                 if any(True for _ in _composite_nodes(model)) else "")
        doc.figure(path, f"Block diagram of '{model.name}' ({what}drawn from "
                         f"{relative(model.file)}): each box is a block, its input ports on "
                         "the left and output ports on the right; black arrows are forward "
                         f"wires, red arrows feedback wires; {parts}the diagram's inputs and "
                         "outputs are ports on its frame. "
                         + " ".join(model.spec.description.split())
                         + f" Interactive, with a run's signals on its wires: beltsync "
                           f"view {relative(model.file)} (docs/view.md).",
                   page="landscape",
                   label=label,
                   # a page of its own; the first shares it with the heading
                   max_height_fraction=0.78 if k == 0 else 0.85)
        if any(True for _ in _composite_nodes(model)):
            _expanded(doc, outcome, model, k)


def _expanded(doc, outcome, model, k: int) -> None:
    """`model` with its composites drawn inside, on a landscape page: in bands where
    that prints it larger there (beltsync draw --page with the page's figure area)."""
    area = doc.figure_area("landscape", _EXPANDED_HEIGHT)
    bands = choose_bands(model, True, page=area).get("", 1)
    path = diagram_figure(model, outcome.scratch / f"diagram{k}-expanded.png", expand=True,
                          bands=bands)
    how = (f"drawn in {bands} bands, the wires between bands running in the corridors "
           "between them and, for feedback, in the left margin; " if bands > 1 else "")
    larger = ("; each composite's inside is drawn larger under 'Composite blocks'"
              if outcome.study.includes("composites") else "")
    doc.figure(path, f"'{model.name}' with every composite block drawn inside its dashed "
                     f"frame ({how}beltsync draw {relative(model.file)} --expand --bands "
                     f"{bands}): an "
                     f"overview of how the composites' blocks connect{larger}.",
               page="landscape", max_height_fraction=_EXPANDED_HEIGHT)


#: Of a landscape page's height, what the expanded diagram may take (the rest: caption).
_EXPANDED_HEIGHT = 0.85




def composites(doc, outcome) -> None:
    """The inside of every composite block the diagrams use, once per block type."""
    seen = set()
    k = 0
    models = diagram_models(outcome)
    if any(True for m, _, _ in models for _ in _composite_nodes(m)):
        doc.heading("Composite blocks", 1)      # portrait: two wide figures a page
    for model, _, _ in models:
        for name, node in _composite_nodes(model):
            if node.type_name in seen:
                continue
            seen.add(node.type_name)
            k += 1
            path = diagram_figure(node.model, outcome.scratch / f"composite{k}.png")
            doc.figure(path, f"Inside the composite block '{node.type_name}' "
                             f"({relative(node.model.file)}), used as '{name}' in "
                             f"'{model.name}': its primitive blocks and wires; the composite's "
                             "own inputs and outputs are ports on the frame. "
                             + " ".join(node.model.spec.description.split()),
                       max_height_fraction=0.40)                     # two to a page


def _composite_nodes(model, prefix=()):
    for name, node in model.nodes.items():
        if node.is_composite:
            yield ".".join(prefix + (name,)), node
            yield from _composite_nodes(node.model, prefix + (name,))


# -- runs -----------------------------------------------------------------------------
def parameters(doc, outcome) -> None:
    """The diagram parameters of every run side by side; overridden values in bold."""
    doc.heading("Parameters", 1)
    runs = outcome.runs
    by_diagram: dict = {}
    for run in runs:
        by_diagram.setdefault(Path(run.entry.diagram).resolve(), []).append(run)
    for path, group in by_diagram.items():
        names = [n for n in group[0].entry.model.params]
        for run in group:
            names += [k for k in run.entry.overrides if k not in names]
        rows = [["parameter"] + [run.entry.name for run in group]]
        bold = []
        for r, name in enumerate(names, start=1):
            row = [name]
            for c, run in enumerate(group, start=1):
                try:
                    value, unit = parameter_value(run.entry.model, name)
                except KeyError:
                    value, unit = "-", ""
                row.append(value_text(value) + (f" {unit}" if unit else ""))
                if name in run.entry.overrides:
                    bold.append((c, r))
            rows.append(row)
        n = len(group)
        doc.table(rows, f"Parameters of {relative(path)} in each run, as evaluated (diagram "
                        "parameters in the diagram's own units, see the file's comments; "
                        "block parameters with their declared unit). Values a run sets are "
                        "in bold.", col_widths=[0.3] + [0.7 / n] * n)


def signals(doc, outcome) -> None:
    """One figure per logged signal, all runs that log it overlaid."""
    doc.heading("Logged signals", 1)
    labels = []
    for run in outcome.runs:
        labels += [label for label in run.result.signals if label not in labels]
    for k, label in enumerate(labels):
        having = [run for run in outcome.runs if label in run.result.signals]
        unit = signal_unit(having[0].entry.model, label, outcome.study.units)
        source = having[0].entry.model.log.get(label)
        path = signal_figure([(r.entry.name, r.result) for r in having], label, unit,
                             outcome.scratch / f"signal{k}.png")
        names = ", ".join(f"'{r.entry.name}'" for r in having)
        doc.figure(path, f"Logged signal '{label}'"
                         + (f" ({source.text})" if source is not None else "")
                         + f" in {unit if unit else 'the units of the diagram (none declared)'}"
                         f" against time in s, runs {names}.", max_height_fraction=0.4)


def metrics(doc, outcome) -> None:
    """How each run ended, and the final, minimum and maximum of each logged signal
    (or, for an engagement, Table 3's columns): the numbers of ``beltsync simulate
    --json``."""
    from beltsync.analysis.engagement import COLUMNS, UNITS
    doc.heading("Results", 1)
    rows = [["run", "ended", "at (s)", "points", "seed", "engine", "wall time (s)"]]
    for run in outcome.runs:
        r = run.result
        rows.append([run.entry.name, r.stop_reason, number(r.stop_time), str(r.time.size),
                     str(r.seed) if r.seed is not None else "-", r.engine,
                     f"{run.seconds:.2f}"])
    doc.table(rows, "How each run ended: the stop reason (stop_time, condition, flag, "
                    "nonfinite or error), when (s), the number of logged points, the seed, "
                    "the engine and the wall-clock time (s) it took.",
              col_widths=[0.2, 0.16, 0.14, 0.1, 0.1, 0.14, 0.16],
              align=["left", "left", "right", "right", "right", "left", "right"])
    for run in outcome.runs:
        if run.result.stop_reason not in ("stop_time", "condition"):
            doc.paragraph(f"Run '{run.entry.name}': {run.result.message}")
    plain = [run for run in outcome.runs if "vP_max_m_s" not in run.metrics]
    engagements = [run for run in outcome.runs if "vP_max_m_s" in run.metrics]
    if plain:
        rows = [["signal", "run", "final", "minimum", "maximum"]]
        lines = []
        labels = []
        for run in plain:
            labels += [k for k in run.metrics if k not in labels]
        for label in labels:
            lines.append(len(rows))
            for run in plain:
                if label not in run.metrics:
                    continue
                m = run.metrics[label]
                unit = signal_unit(run.entry.model, label.split("[")[0], outcome.study.units)
                rows.append([f"{label}" + (f" ({unit})" if unit else ""), run.entry.name,
                             number(m["final"]), number(m["min"]), number(m["max"])])
        doc.table(rows, "Final, minimum and maximum value of every logged signal element "
                        "in each run (units as in the signal column; none where the diagram "
                        "declares none), over the whole run.",
                  col_widths=[0.3, 0.22, 0.16, 0.16, 0.16], row_lines=lines[1:],
                  align=["left", "left", "right", "right", "right"])
        _step_info_table(doc, outcome, plain)
    if engagements:
        rows = [["run"] + [c for c in COLUMNS]]
        for run in engagements:
            rows.append([run.entry.name] + [number(run.metrics[c], 5) for c in COLUMNS])
        doc.table(rows, "Engagement metrics (the paper's Table 3 columns, joint angles "
                        "unwrapped): " + ", ".join(f"{c} in {UNITS[c]}" for c in COLUMNS)
                  + ".", font_size=6.2)


def output_step_info(run) -> dict:
    """``{label: control.step_info(...)}`` of every logged signal of `run` that is also
    one of its diagram's outputs (one element), with the final logged value taken as
    the steady state."""
    import control as ct
    out = {}
    for label in run.result.signals:
        values = np.asarray(run.result[label])
        if label in run.entry.model.outputs and values.ndim == 1:
            out[label] = ct.step_info(values, run.result.time)
    return out


def _step_info_table(doc, outcome, runs) -> None:
    rows = [["output", "run", "rise 10-90 % (s)", "settling 2 % (s)", "overshoot (%)",
             "peak", "peak at (s)", "final"]]
    for run in runs:
        for label, info in output_step_info(run).items():
            unit = signal_unit(run.entry.model, label, outcome.study.units)
            rows.append([label + (f" ({unit})" if unit else ""), run.entry.name,
                         number(info["RiseTime"]), number(info["SettlingTime"]),
                         number(info["Overshoot"]), number(info["Peak"]),
                         number(info["PeakTime"]), number(info["SteadyStateValue"])])
    if len(rows) > 1:
        doc.table(rows, "Step metrics of the diagram outputs (control.step_info on the "
                        "logged response, the final value taken as steady state): 10-90 % "
                        "rise time and 2 % settling time in s, overshoot in % of the final "
                        "value, the peak of |output| (output units) and when it occurs (s).",
                  col_widths=[0.17, 0.17, 0.11, 0.11, 0.11, 0.11, 0.11, 0.11],
                  align=["left", "left"] + ["right"] * 6)


# -- linear analysis ------------------------------------------------------------------
def step(doc, outcome) -> None:
    """Each linear analysis: operating point, poles, step metrics, bandwidth, coupling,
    the nonlinear check, and one step-response figure per input."""
    doc.heading("Linear analysis and unit step responses", 1)
    notes("step", doc, outcome)
    for s in outcome.steps:
        a = s.analysis
        units = a["units"]
        doc.heading(s.entry.name, 2)
        point = a["operating_point"]
        text = (f"Diagram {relative(s.entry.diagram)}"
                + (f" with {_overrides_text(s.entry.overrides)}" if s.entry.overrides else "")
                + f": inputs {', '.join(a['inputs'])} ({units['input']}), outputs "
                f"{', '.join(a['outputs'])} ({units['output']}). Operating point: the "
                f"equilibrium with zero inputs (largest |dx/dt| there {number(point['residual'], 3)}"
                f", {number(point['shift'], 3)} from the initial state).")
        for c in (e for e in a.get("settings", []) if "feedforward" in e):
            text += (f" {c['path']}: feedforward {'on' if c['feedforward'] else 'off'}, "
                     f"derivative filter {number(c['derivative_time_constant'] * 1e3)} ms.")
        doc.paragraph(text, "lead")
        rows = [["pole real (1/s)", "imaginary (rad/s)", "natural frequency (rad/s)",
                 "damping", "states"]]
        for p in a["poles"]:
            rows.append([number(p["real"], 5), number(p["imag"], 5), number(p["wn"], 5),
                         number(p["zeta"], 4), ", ".join(p["states"])])
        doc.table(rows, f"Poles of the linearization of '{s.entry.name}': real part (1/s), "
                        "imaginary part (rad/s), natural frequency (rad/s), damping ratio "
                        "(-), and the states they belong to.",
                  col_widths=[0.14, 0.15, 0.16, 0.1, 0.45],
                  align=["right", "right", "right", "right", "left"])
        rows = [["input -> output", "rise 10-90 % (ms)", "overshoot (%)",
                 "settling 2 % (ms)", "peak", "peak at (ms)", "DC gain"]]
        for row in a["step"]:
            for m in row:
                rows.append([f"{m['input']} -> {m['output']}", _ms(m["rise_time"]),
                             number(m["overshoot"], 4), _ms(m["settling_time"]),
                             number(m["peak"], 5), _ms(m["peak_time"]),
                             number(m["steady_state"], 5)])
        doc.table(rows, f"Unit step metrics of '{s.entry.name}' (step of 1 {units['input']}"
                        f" at t = 0; outputs in {units['output']}; times in ms). '-': not "
                        "defined for a channel with no steady state (cross-coupling).",
                  col_widths=[0.28, 0.12, 0.12, 0.12, 0.12, 0.12, 0.12])
        rows = [["quantity", "value"]]
        for label, bw in zip(a["inputs"], a["bandwidth"]):
            rows.append([f"-3 dB bandwidth of {label}",
                         f"{number(bw, 5)} rad/s ({number(bw / (2 * math.pi), 4)} Hz)"
                         if bw else "-"])
        c = a["coupling"]
        rows.append(["largest cross-coupling, step response",
                     f"{number(c['step_peak'], 3)} {units['output']} per {units['input']}"
                     + (f" ({c['input']} -> {c['output']})" if "input" in c else "")])
        rows.append(["largest cross-coupling, DC gain", number(c["dc_gain"], 3)])
        if "nonlinear" in a:
            nl = a["nonlinear"]
            rows.append([f"nonlinear {number(nl['step'])} {units['input']} steps, scaled",
                         f"largest deviation from the linear response "
                         f"{number(nl['max_deviation'], 3)} of the step ({nl['engine']} "
                         "engine)"])
        doc.table(rows, f"Bandwidth (rad/s and Hz), coupling between channels and the "
                        f"nonlinear check of '{s.entry.name}'.", col_widths=[0.4, 0.6],
                  align=["left", "left"])
        for k, (label, path) in enumerate(zip(a["inputs"], s.figures)):
            number_in_paper = (s.entry.figures[k] if k < len(s.entry.figures) else None)
            paper = (" (as the paper plots it)" if number_in_paper else "")
            overlay = (f"; markers: the nonlinear simulation of a "
                       f"{number(a['nonlinear']['step'])} {units['input']} step, scaled to "
                       "a unit step" if "nonlinear" in a else "")
            doc.figure(path, f"Unit step (1 {units['input']}) in {label}{paper}, "
                             f"'{s.entry.name}': commanded (dashed) and actual (solid, "
                             f"linearized loop) {', '.join(a['outputs'])} in {units['output']} "
                             f"against time in {units['time']}; top: the stepped channel, "
                             f"bottom: the others (cross-coupling){overlay}.",
                       max_height_fraction=0.55,
                       label=f"Figure {number_in_paper}" if number_in_paper else None)


def _ms(seconds) -> str:
    return "-" if seconds is None else number(seconds * 1e3, 4)
