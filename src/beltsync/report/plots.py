"""Figures made for the report: block diagrams at page scale, and logged signals of
several runs overlaid.

`beltsync draw` makes diagrams for the screen (1.6 inch per layout unit, ~40 inch
wide). On paper the layout is scaled to fit the page, the fonts keep a fixed size in
points (readable at print size), the title is left to the caption, and the PNG is
rendered at 300 dpi, so it prints at 200 dpi or finer.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from beltsync.analysis.figures import save  # noqa: E402
from beltsync.figtext import literal  # noqa: E402

__all__ = ["diagram_figure", "signal_figure", "signal_unit", "DIAGRAM_DPI"]

#: Resolution of rendered block diagrams (px per inch of the placed figure).
DIAGRAM_DPI = 300
# Inches per layout unit at most (a small diagram is not blown up beyond this), and
# the factor applied to draw.py's font sizes (6 to 8.5 pt -> 4.8 to 6.8 pt).
_MAX_SCALE = 0.42
_FONT_SCALE = 0.8


def diagram_figure(model, path: Path, width_in: float, height_in: float) -> Path:
    """Draw `model` (collapsed: composites as single boxes) to fit `width_in` x
    `height_in` inches; writes a PNG at :data:`DIAGRAM_DPI` and returns its path."""
    from beltsync.diagram.draw import draw_model
    fig = draw_model(model)
    ax = fig.axes[0]
    ax.set_title("")
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    scale = min(_MAX_SCALE, width_in / (x1 - x0), height_in / (y1 - y0))
    fig.set_size_inches((x1 - x0) * scale, (y1 - y0) * scale)
    ax.set_position([0, 0, 1, 1])
    for text in ax.texts:
        text.set_fontsize(text.get_fontsize() * _FONT_SCALE)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DIAGRAM_DPI)
    plt.close(fig)
    return path


def signal_unit(model, label: str, units: dict | None = None) -> str:
    """The unit of logged signal `label`: from `units` (the study's), else as the
    block producing it declares (``""`` when it declares none, ``"-"``)."""
    if units and label in units:
        return units[label]
    source = model.log.get(label)
    if source is None:
        return ""
    for path, block in model.leaves():
        if ".".join(path) == source.leaf:
            for signal in block.outputs:
                if signal.name == source.port:
                    return "" if signal.unit in ("-", "") else signal.unit
    return ""


def signal_figure(runs: list, label: str, unit: str, path: Path) -> Path:
    """One logged signal of several runs against time; one line per run and element.

    Parameters
    ----------
    runs : list of (name, SimulationResult)
        The runs that log `label`.
    label : str
        The logged signal.
    unit : str
        Its unit, for the axis label (``""``: none declared).
    path : Path
        Where the figure is written (PNG); returned.
    """
    fig, ax = plt.subplots(figsize=(6.6, 3.1))
    for name, result in runs:
        values = np.asarray(result[label])
        name = literal(name, 40)            # user text: drawn as written, shortened
        if values.ndim == 1:
            ax.plot(result.time, values, lw=1.3, label=name)
        else:
            for k in range(values.shape[1]):
                ax.plot(result.time, values[:, k], lw=1.3, label=f"{name} [{k}]")
    ax.set_xlabel("time (s)")
    shown, unit = literal(label), literal(unit, 24)
    ax.set_ylabel(f"{shown} ({unit})" if unit else f"{shown} (no unit declared)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return save(fig, Path(path))
