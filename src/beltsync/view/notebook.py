"""What a notebook shows of a model and of a run (Jupyter's ``_repr_svg_`` and
``_repr_html_``): the drawn diagram as SVG, and the run's summary with a plot of its
logged signals. Both are static (no script), so they show in any notebook viewer;
the interactive page is :func:`beltsync.view.page.view_page`, which
:func:`iframe_html` wraps for a notebook cell."""

from __future__ import annotations

import io
from html import escape

import numpy as np

from beltsync.diagram.draw import layout_data
from beltsync.diagram.drawing.svg import scene_svg
from beltsync.diagram.tree import Subsystem
from beltsync.view.side import value_text

__all__ = ["diagram_svg", "result_html", "iframe_html", "PLOTTED_SIGNALS"]

#: The most logged signals a run's summary plots (one panel each).
PLOTTED_SIGNALS = 6


def diagram_svg(model: Subsystem, expand: bool = False) -> str:
    """The diagram drawn as SVG (the layout of ``beltsync draw``)."""
    return scene_svg(layout_data(model, expand))


def _plot_svg(raw, labels: list) -> str:
    """The logged signals `labels` against time, one panel each, as SVG text."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.0, 1.5 * len(labels) + 0.6))
    axes = fig.subplots(len(labels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, label in zip(axes, labels):
        values = np.asarray(raw.signals[label], dtype=float)
        columns = values[:, None] if values.ndim == 1 else values
        for k in range(columns.shape[1]):
            name = label if columns.shape[1] == 1 else f"{label}[{k}]"
            ax.plot(raw.time, columns[:, k], lw=1.1, label=name.replace("$", r"\$"))
        ax.set_ylabel(label.replace("$", r"\$"), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        if columns.shape[1] > 1:
            ax.legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("t (s)", fontsize=8)
    fig.tight_layout()
    out = io.StringIO()
    fig.savefig(out, format="svg", metadata={"Date": None})
    text = out.getvalue()
    return text[text.index("<svg"):]


def result_html(raw, name: str, metrics: dict) -> str:
    """A run's summary as HTML: the message, solver and step, the metrics, and a plot
    of the first :data:`PLOTTED_SIGNALS` logged signals."""
    rows = [("stop reason", raw.stop_reason), ("solver", raw.solver),
            ("step (s)", raw.step), ("points", raw.time.size), ("seed", raw.seed),
            ("engine", raw.engine)]
    flat = []
    for key, value in metrics.items():
        if isinstance(value, dict):
            flat += [(f"{key}.{k}", v) for k, v in value.items()]
        else:
            flat.append((key, value))

    def table(pairs):
        return "".join(f"<tr><th style='text-align:left;padding-right:1em'>"
                       f"{escape(str(k))}</th><td style='font-family:monospace'>"
                       f"{escape(value_text(v))}</td></tr>" for k, v in pairs)
    labels = list(raw.signals)[:PLOTTED_SIGNALS]
    plot = _plot_svg(raw, labels) if labels and raw.time.size else ""
    more = len(raw.signals) - len(labels)
    note = (f"<p>{more} more logged signals: "
            f"{escape(', '.join(list(raw.signals)[PLOTTED_SIGNALS:]))}</p>" if more > 0
            else "")
    return (f"<div class='beltsync-result'><p><strong>{escape(name)}</strong>: "
            f"{escape(raw.message)}</p><table>{table(rows)}</table>"
            f"<details><summary>metrics</summary><table>{table(flat)}</table></details>"
            f"{plot}{note}</div>")


def iframe_html(page: str, height: int = 900) -> str:
    """`page` (a whole HTML page) in an ``<iframe srcdoc>``, for a notebook cell: its
    script and style stay inside the frame."""
    return (f'<iframe srcdoc="{escape(page, quote=True)}" style="width:100%;'
            f'height:{int(height)}px;border:1px solid #ddd" '
            f'sandbox="allow-scripts allow-modals"></iframe>')
