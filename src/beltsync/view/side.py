"""The view's side panel, as HTML: the run (stop reason, message, solver), the
diagram's parameters, the run's metrics, and the check (every wire with its file and
line, the logged signals). Every value is escaped; nothing here runs in the page."""

from __future__ import annotations

import os
from html import escape

import numpy as np

from beltsync.diagram.tree import Subsystem
from beltsync.sim.semantics import TROUBLE_REASONS

__all__ = ["side_panel", "value_text", "shown_file"]


def value_text(value) -> str:
    """A parameter or metric value as short text: numbers to 6 significant digits,
    arrays as lists, None as ``-``."""
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, np.ndarray):
        return value_text(value.tolist())
    if isinstance(value, (list, tuple)):
        inner = ", ".join(value_text(v) for v in value[:12])
        return f"[{inner}{', ...' if len(value) > 12 else ''}]"
    return str(value)


def _rows(pairs) -> str:
    return "".join(f"<tr><th>{escape(str(k))}</th><td>{escape(value_text(v))}</td></tr>"
                   for k, v in pairs)


def _metric_rows(metrics: dict, prefix: str = "") -> list:
    out = []
    for key, value in metrics.items():
        if isinstance(value, dict):
            out += _metric_rows(value, f"{prefix}{key}.")
        else:
            out.append((prefix + key, value))
    return out


def _check_lines(model: Subsystem, prefix: str = "") -> list:
    """(file:line, text) of every wire, level by level; composites' wires name their
    own file."""
    out = []
    for name, exposed in model.inputs.items():
        targets = ", ".join(f"{prefix}{n}.{p}" for n, p, _, _ in exposed.targets)
        out.append((_where(model.file, exposed.line),
                    f"input {prefix}{name}[{exposed.port.size}] -> {targets}"))
    for c in model.connections:
        out.append((_where(model.file, c.line),
                    f"{prefix}{c.text().replace(' -> ', ' -> ' + prefix)}"))
    for name, exposed in model.outputs.items():
        out.append((_where(model.file, exposed.line),
                    f"output {prefix}{name}[{exposed.port.size}] <- {prefix}"
                    f"{exposed.node}.{exposed.node_port}"))
    for name, node in model.nodes.items():
        if node.is_composite:
            out += _check_lines(node.model, f"{prefix}{name}.")
    return out


def shown_file(file: str) -> str:
    """`file` as the page shows it: relative to the working folder when it is inside
    it (as the diagram was named), else as given; a page carries no absolute paths of
    the machine that wrote it unless the files lie outside that folder."""
    try:
        relative = os.path.relpath(os.path.abspath(file), os.getcwd())
    except ValueError:                 # another drive (Windows)
        return file
    return file if relative.startswith("..") else relative


def _where(file: str, line) -> str:
    return f"{shown_file(file)}:{line or '-'}"


def side_panel(model: Subsystem, raw, metrics: dict, check_messages=()) -> str:
    """The side panel's HTML.

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        The diagram.
    raw : beltsync.sim.results.Run
        Its run.
    metrics : dict
        :func:`beltsync.analysis.summary.run_metrics` of the run.
    check_messages : sequence of str
        One-line messages of the check (``FILE:LINE: ...``) shown above the wires.
    """
    trouble = raw.stop_reason in TROUBLE_REASONS
    solver = model.solver
    parts = ['<section class="run"><h2>Run</h2>',
             f'<p class="stop {"trouble" if trouble else "ok"}" id="stop-message">'
             f'{escape(raw.message)}</p><table>',
             _rows([("stop reason", raw.stop_reason), ("stop time (s)", raw.stop_time),
                    ("solver", raw.solver), ("step (s)", raw.step),
                    ("points", raw.time.size), ("seed", raw.seed), ("engine", raw.engine)]
                   + ([("rtol", solver.rtol), ("atol", solver.atol)]
                      if solver is not None and raw.solver not in
                      ("ode1", "ode2", "ode3", "ode4", "ode5") else [])),
             "</table></section>"]
    parts += ['<section class="params"><h2>Parameters</h2><table>',
              _rows(sorted(model.params.items())) or "<tr><td>none</td></tr>",
              "</table></section>"]
    parts += ['<section class="metrics"><h2>Metrics</h2><table>',
              _rows(_metric_rows(metrics)), "</table></section>"]
    parts.append('<section class="check"><h2>Check</h2>')
    if check_messages:
        parts.append('<ul class="messages">' + "".join(
            f"<li>{escape(m)}</li>" for m in check_messages) + "</ul>")
    parts.append(f"<p>{escape(model.spec.kind)} {escape(model.name)}: "
                 f"{len(model.log)} logged signals</p><table class='log'>")
    parts.append("".join(
        f"<tr><th><button type='button' class='plot-log' data-log='{escape(label)}' "
        f"title='plot {escape(label)}'>{escape(label)}</button></th>"
        f"<td>{escape(path.text)}</td></tr>" for label, path in model.log.items()))
    wires = _check_lines(model)
    parts.append(f"</table><details><summary>{len(wires)} wires, each with its file and "
                 f"line</summary><table class='wires'>")
    parts.append("".join(f"<tr><th class='where'>{escape(where)}</th>"
                         f"<td>{escape(text)}</td></tr>" for where, text in wires))
    parts.append("</table></details></section>")
    return "".join(parts)
