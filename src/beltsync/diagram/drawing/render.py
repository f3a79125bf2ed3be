"""Drawing a scene (:func:`beltsync.diagram.drawing.scene.scene`) with matplotlib.

The figure is exactly the scene's size (1 pt of the scene = 1 pt of the figure) and
draws nothing the scene does not hold, so the layout JSON describes the picture. All
text is drawn literally (no mathtext).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # drawing never needs a screen
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Rectangle  # noqa: E402

from beltsync.diagram.drawing.scene import COLORS, FONTS  # noqa: E402

__all__ = ["render"]

_BLOCK_FACE, _BLOCK_EDGE = "#eef3fb", "#1f3b73"
_WIRE, _FEEDBACK = "#333333", "#b0413e"


def render(drawing: dict):
    """A matplotlib figure of `drawing` (its size in inches is the scene's / 72)."""
    width, height = drawing["width"], drawing["height"]
    fig = plt.figure(figsize=(width / 72.0, height / 72.0))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.axis("off")
    depth = {}
    for b in drawing["boxes"]:
        depth[b["key"]] = 0 if b["parent"] is None else depth[b["parent"]] + 1
        if b["kind"] == "frame":
            root = b["parent"] is None
            ax.add_patch(Rectangle((b["x0"], b["y0"]), b["x1"] - b["x0"], b["y1"] - b["y0"],
                                   fill=not root, fc="#f7f7f4", ec="0.45", lw=0.8,
                                   ls="-" if root else "--", zorder=depth[b["key"]]))
        else:
            ax.add_patch(Rectangle((b["x0"], b["y0"]), b["x1"] - b["x0"], b["y1"] - b["y0"],
                                   fc=_BLOCK_FACE, ec=_BLOCK_EDGE, lw=1.0, zorder=20))
    for w in drawing["wires"]:
        color = _FEEDBACK if w["feedback"] else _WIRE
        xs, ys = zip(*w["points"])
        ax.plot(xs[:-1], ys[:-1], color=color, lw=0.8, solid_joinstyle="miter", zorder=30)
        ax.add_patch(FancyArrowPatch(w["points"][-2], w["points"][-1], arrowstyle="-|>",
                                     mutation_scale=7, color=color, lw=0.8, shrinkA=0,
                                     shrinkB=0, zorder=31))
    for t in drawing["texts"]:
        size, weight, style = FONTS[t["role"]]
        ax.text(t["x0"], t["y0"], t["text"], ha="left", va="bottom", fontsize=size,
                fontweight=weight, fontstyle=style, color=COLORS[t["role"]],
                parse_math=False, zorder=40)
    return fig
