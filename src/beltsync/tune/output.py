"""What a tuning study writes: the tuned values (``--set`` lines and a YAML patch), the
before/after table, the history of the search (CSV and a plot), the responses before
and after with the step envelope drawn, and the summary (JSON).

Every file is written atomically (a temporary file moved into place), so an interrupted
or failed write leaves no half-written file.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from beltsync.sim.results import write_atomic

__all__ = ["table_text", "write_outputs", "patch_text", "history_rows", "format_number"]


def format_number(value) -> str:
    """`value` in a table: 6 significant digits; ``-`` for None; ``inf``/``nan`` as is."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-" if value is None else str(value)
    return f"{value:.6g}"


def table_text(outcome) -> str:
    """The before/after table: each parameter, the objective and each constraint's
    slack (>= 0 met), initial and tuned; then the tuned values as ``--set`` lines."""
    spec, a, b = outcome.spec, outcome.initial, outcome.best
    lines = [f"tuning {spec.name}: {outcome.status} after {outcome.evaluations} evaluations "
             f"({outcome.failures} failed), {spec.method}, {len(spec.scenarios)} "
             f"scenario(s) combined by {spec.combine}; {outcome.message}",
             f"  {'':34s} {'initial':>14s} {'tuned':>14s}"]
    for name in a.values:
        lines.append(f"  {name:34s} {format_number(a.values[name]):>14s} "
                     f"{format_number(b.values[name]):>14s}")
    lines.append(f"  {'objective':34s} {format_number(a.objective):>14s} "
                 f"{format_number(b.objective):>14s}")
    for name in b.slacks:
        lines.append(f"  {'slack ' + name:34s} {format_number(a.slacks.get(name)):>14s} "
                     f"{format_number(b.slacks[name]):>14s}")
    lines.append(f"  feasible: {'yes' if b.feasible else 'no'}")
    lines.extend(outcome.set_lines())
    return "\n".join(lines)


def patch_text(outcome) -> str:
    """A YAML patch of the tuned values: the ``set:`` mapping a study or ``--set``
    takes (a diagram parameter's new value under its dotted name)."""
    import yaml
    return yaml.safe_dump({"set": {n: float(v) for n, v in outcome.best.values.items()}},
                          sort_keys=False)


def history_rows(outcome) -> list[list]:
    """The history as rows: a header, then one row per evaluation (index, each
    parameter, objective, merit, feasible, each slack, best objective so far, why it
    failed)."""
    names = outcome.names
    constraints = [c.name for c in outcome.spec.constraints]
    rows = [["evaluation", *names, "objective", "merit", "feasible",
             *[f"slack {c}" for c in constraints], "best_objective", "failure"]]
    from beltsync.tune.search import better
    best = None
    for ev in outcome.history:
        if better(ev, best):
            best = ev
        rows.append([ev.index, *[repr(ev.values[n]) for n in names], repr(ev.objective),
                     repr(ev.merit), int(ev.feasible),
                     *[repr(ev.slacks.get(c, math.nan)) for c in constraints],
                     repr(best.objective), ev.failure or ""])
    return rows


def _history_figure(outcome, path: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from beltsync.analysis.figures import save
    from beltsync.tune.search import better
    index = [ev.index for ev in outcome.history]
    objective = [ev.objective if math.isfinite(ev.objective) else np.nan
                 for ev in outcome.history]
    best, trace = None, []
    for ev in outcome.history:
        if better(ev, best):
            best = ev
        trace.append(best.objective if math.isfinite(best.objective) else np.nan)
    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    feasible = [ev.feasible for ev in outcome.history]
    ax.plot([i for i, f in zip(index, feasible) if f],
            [o for o, f in zip(objective, feasible) if f], ".", ms=3, color="C0",
            label="feasible candidate")
    ax.plot([i for i, f in zip(index, feasible) if not f],
            [o for o, f in zip(objective, feasible) if not f], "x", ms=3, color="C3",
            label="infeasible candidate")
    ax.plot(index, trace, "-", color="k", lw=1.2, label="best so far (feasibility rule)")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    finite = [o for o in objective if np.isfinite(o)]
    if finite and min(finite) > 0 and max(finite) / min(finite) > 100:
        ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, path)


def _responses_figure(outcome, path: Path) -> Path | None:
    """The signals the study measures, first scenario, before (dashed) and after
    (solid), with each step envelope drawn: the overshoot ceiling, the 2 % band from
    the settling bound on, and the 90 % level by the rise bound."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from beltsync.analysis.figures import save
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    spec = outcome.spec
    signals = []
    for item in [*spec.objective, *spec.constraints]:
        if (item.kind in ("integral", "step", "signal", "final", "peak")
                and item.signal not in signals):
            signals.append(item.signal)
    if not signals:
        return None
    scenario = spec.scenarios[0]
    runs = {}
    for label, ev in (("initial", outcome.initial), ("tuned", outcome.best)):
        case = {**spec.overrides, **scenario.overrides,
                **{n: repr(v) for n, v in ev.values.items()}}
        if scenario.seed is not None:
            case["seed"] = str(scenario.seed)
        runs[label] = simulate(load_model(spec.diagram, case), engine=spec.engine,
                               step=spec.step, stop_time=spec.stop_time)
    fig, axes = plt.subplots(len(signals), 1, figsize=(6.4, 2.4 * len(signals)),
                             squeeze=False)
    for ax, signal in zip(axes[:, 0], signals):
        for label, style in (("initial", "--"), ("tuned", "-")):
            r = runs[label]
            y = np.asarray(r[signal], dtype=float).reshape(len(r.time), -1)
            for k in range(y.shape[1]):
                name = signal if y.shape[1] == 1 else f"{signal}[{k}]"
                ax.plot(r.time, y[:, k], style, lw=1.3, label=f"{name}, {label}")
        end = float(runs["tuned"].time[-1])
        for c in spec.constraints:
            if c.signal != signal:
                continue
            r0 = c.reference
            if c.kind == "step" and c.what == "overshoot":
                ax.axhline(r0 * (1 + c.upper / 100), color="C3", lw=0.9, ls=":",
                           label=f"overshoot {c.upper:g} %")
            elif c.kind == "step" and c.what == "settling_time":
                for side in (1.02, 0.98):
                    ax.plot([c.upper, end], [r0 * side] * 2, color="C2", lw=0.9, ls=":")
            elif c.kind == "step" and c.what == "rise_time":
                ax.plot([c.upper, end], [0.9 * r0] * 2, color="C4", lw=0.9, ls=":")
            elif c.kind == "signal":
                for bound in (c.lower, c.upper):
                    if bound is not None:
                        ax.axhline(bound, color="C3", lw=0.9, ls=":")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(signal)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, path)


def write_outputs(outcome, folder) -> dict:
    """Write every output of `outcome` into `folder` (created); returns ``{kind:
    path}``: ``set`` (tuned.set), ``patch`` (tuned.yaml), ``history`` (history.csv),
    ``history_figure``, ``responses`` (PNG, when the study measures logged signals),
    ``summary`` (tune.json), ``table`` (tune.txt)."""
    folder = Path(folder)
    out = {}
    out["set"] = write_atomic(folder / "tuned.set",
                              lambda h: h.write("\n".join(outcome.set_lines()) + "\n"),
                              text=True)
    out["patch"] = write_atomic(folder / "tuned.yaml", lambda h: h.write(patch_text(outcome)),
                                text=True)
    buffer = io.StringIO()
    csv.writer(buffer).writerows(history_rows(outcome))
    out["history"] = write_atomic(folder / "history.csv",
                                  lambda h: h.write(buffer.getvalue()), text=True)
    out["summary"] = write_atomic(folder / "tune.json", lambda h: json.dump(
        outcome.summary(), h, indent=1, allow_nan=False), text=True)
    out["table"] = write_atomic(folder / "tune.txt",
                                lambda h: h.write(table_text(outcome) + "\n"), text=True)
    out["history_figure"] = _history_figure(outcome, folder / "history.png")
    responses = _responses_figure(outcome, folder / "responses.png")
    if responses is not None:
        out["responses"] = responses
    return out
