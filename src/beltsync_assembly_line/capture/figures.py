"""Capture-region maps: one figure per map group and belt speed, one panel per law and
v_Pe, over the arm's workspace with the belt drawn.

Each panel colours the grid cells by outcome (catch, or why the run missed), draws
contours of the engagement time (s, solid, labelled) and of the impact speed
``|v_P - v_S|`` (m/s, dashed, labelled) over the catch region, the workspace's edge
(radius a1 + a2), the belt, the slot's start S0 and the paper's start points.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from beltsync.analysis.figures import belt_outline, plt, save
from beltsync_assembly_line.capture.laws import LAW_TITLES

__all__ = ["OUTCOME_COLOURS", "PAPER_START_POINTS", "capture_maps", "map_panel"]

#: outcome -> (colour, legend label)
OUTCOME_COLOURS = {
    "catch": ("#b7e4b0", "catch"),
    "no_solution": ("#f4b183", "miss: no solution"),
    "joint_limit": ("#e06666", "miss: joint limit"),
    "time_out": ("#bdbdbd", "miss: time out"),
    "error": ("#333333", "run failed"),
    "unreachable": ("#ffffff", "out of reach"),
}

#: The paper's five configurations' start points (m): (label, x, y).
PAPER_START_POINTS = (("1-3", -0.5, -0.5), ("4-5", -1.0, -0.5))


def _grid(rows, study, law, v_belt, v_Pe, field):
    xs, ys = study.xs, study.ys
    values = np.full((ys.size, xs.size), np.nan)
    index = {(round(x, 9), round(y, 9)): (j, i) for i, x in enumerate(xs)
             for j, y in enumerate(ys)}
    for r in rows:
        if r["law"] == law and r["v_belt"] == v_belt and r["v_Pe"] == v_Pe:
            at = index.get((round(r["x_P0"], 9), round(r["y_P0"], 9)))
            if at is not None:
                value = r[field]
                if field == "outcome":
                    value = list(OUTCOME_COLOURS).index(value)
                values[at] = np.nan if value is None else value
    return xs, ys, values


def map_panel(ax, rows, study, law, v_belt, v_Pe) -> None:
    """One map: outcome cells, contours of time and impact speed, belt and points."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    xs, ys, outcome = _grid(rows, study, law, v_belt, v_Pe, "outcome")
    colours = ListedColormap([c for c, _ in OUTCOME_COLOURS.values()])
    norm = BoundaryNorm(np.arange(len(OUTCOME_COLOURS) + 1) - 0.5, len(OUTCOME_COLOURS))
    x0, x1, y0, y1 = study.grid[:4]
    ax.imshow(outcome, origin="lower", extent=(x0, x1, y0, y1), cmap=colours, norm=norm,
              interpolation="nearest")
    caught = outcome == 0
    for field, style, colour in (("engagement_time_s", "solid", "k"),
                                 ("impact_speed_m_s", "dashed", "#1f4e9c")):
        _, _, values = _grid(rows, study, law, v_belt, v_Pe, field)
        values = np.where(caught, values, np.nan)
        if np.sum(np.isfinite(values)) >= 4 and np.nanmax(values) > np.nanmin(values):
            levels = np.unique(np.round(np.quantile(values[np.isfinite(values)],
                                                    [0.1, 0.3, 0.5, 0.7, 0.9]), 2))
            if levels.size >= 1:
                lines = ax.contour(xs, ys, np.ma.masked_invalid(values), levels=levels,
                                   colors=colour, linestyles=style, linewidths=0.7)
                ax.clabel(lines, fontsize=5, fmt="%g")
    angle = np.linspace(0, 2 * math.pi, 300)
    ax.plot(2.5 * np.cos(angle), 2.5 * np.sin(angle), color="0.4", lw=0.6)
    belt = belt_outline()
    ax.plot(belt[0], belt[1], color="#7030a0", lw=1.2)
    ax.plot([1.5], [-0.5], marker="s", color="#7030a0", ms=3)
    for label, x, y in PAPER_START_POINTS:
        ax.plot([x], [y], marker="*", color="k", ms=6, mfc="yellow", mew=0.5)
        ax.annotate(label, (x, y), xytext=(3, 3), textcoords="offset points", fontsize=6)
    ax.plot([0], [0], marker="o", color="k", ms=3)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    share = np.sum(caught) / max(np.sum(np.isfinite(outcome)
                                        & (outcome != len(OUTCOME_COLOURS) - 1)), 1)
    ax.set_title(f"{LAW_TITLES.get(law, law)}, v_Pe {v_Pe:g} m/s: {100 * share:.1f} % catch",
                 fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_xlabel("x_P0 (m)", fontsize=6)
    ax.set_ylabel("y_P0 (m)", fontsize=6)


def capture_maps(rows, study, folder: Path) -> list:
    """Write ``map_<group>_v<belt speed>.png`` for every map group and belt speed;
    returns the files."""
    from matplotlib.patches import Patch
    files = []
    for g, (laws, belts, engagement_speeds) in enumerate(study.maps):
        panels = [(law, v_Pe) for law in laws for v_Pe in engagement_speeds]
        for v_belt in belts:
            columns = min(len(panels), 4)
            rows_n = math.ceil(len(panels) / columns)
            fig, axes = plt.subplots(rows_n, columns, figsize=(2.6 * columns,
                                                               2.8 * rows_n + 0.5),
                                     squeeze=False)
            for ax, (law, v_Pe) in zip(axes.flat, panels):
                map_panel(ax, rows, study, law, v_belt, v_Pe)
            for ax in list(axes.flat)[len(panels):]:
                ax.set_visible(False)
            handles = [Patch(facecolor=c, edgecolor="0.5", label=label)
                       for c, label in OUTCOME_COLOURS.values()]
            fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=6,
                       frameon=False)
            fig.suptitle(f"Capture regions, belt speed {v_belt:g} m/s (contours: "
                         f"engagement time in s, solid; impact speed in m/s, dashed; "
                         f"stars: the paper's start points)", fontsize=7)
            fig.tight_layout(rect=(0, 0.05, 1, 0.95))
            name = f"map_{g + 1}_v{v_belt:g}".replace(".", "p") + ".png"
            files.append(save(fig, Path(folder) / name))
    return files
