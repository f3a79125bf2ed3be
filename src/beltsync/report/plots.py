"""Figures made for the report: block diagrams, and logged signals of several runs
overlaid.

Block diagrams are drawn by :func:`beltsync.diagram.draw.draw_model` at their natural
size (text in points, readable when the figure is printed at that size or larger) and
rendered at 300 dpi, so the report can place them up to 1.5 times larger and still
print at 200 dpi or finer.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from beltsync.analysis.figures import save  # noqa: E402
from beltsync.diagram.draw import draw_model  # noqa: E402
from beltsync.figtext import literal  # noqa: E402

__all__ = ["diagram_figure", "signal_figure", "signal_unit", "DIAGRAM_DPI"]

#: Resolution of rendered block diagrams (px per inch of the figure's natural size).
DIAGRAM_DPI = 300


def diagram_figure(model, path: Path, expand: bool = False, bands: int | None = None) -> Path:
    """Draw `model` (collapsed: composites as single boxes, or `expand`-ed: each inside
    its frame; its own inputs and outputs as ports on the frame; in `bands` bands, or
    as :func:`beltsync.diagram.draw.draw_model` decides) to the PNG file `path` at
    :data:`DIAGRAM_DPI`; returns it."""
    draw_model(model, Path(path), dpi=DIAGRAM_DPI, expand=expand, bands=bands)
    return Path(path)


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
    runs : list of (name, Run)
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
