"""Figures of a run: the paper's engagement set (Figures 9-13), or one per signal.

Every figure is written to a temporary file and moved into place when complete.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from beltsync.figtext import literal  # noqa: E402
from beltsync.sim.results import Run, write_atomic  # noqa: E402

__all__ = ["belt_outline", "engagement_figures", "signal_figures", "save"]


def save(fig, path: Path) -> Path:
    """Save `fig` atomically and close it."""
    path = Path(path)
    write_atomic(path, lambda handle: fig.savefig(handle, format=path.suffix[1:], dpi=200,
                                                  bbox_inches="tight"))
    plt.close(fig)
    return path


def belt_outline(L: float = 2.0, rho: float = 0.5, d: float = 1.5, n: int = 200):
    """The belt's centre line (m): two straights and two half circles, shape (2, m)."""
    top = np.linspace(math.pi, 0.0, n)
    bottom = np.linspace(2 * math.pi, math.pi, n)
    xc, y_top, y_bottom = d + rho, L / 2 - rho, rho - L / 2
    x = np.concatenate([[d], xc + rho * np.cos(top), [d + 2 * rho],
                        xc + rho * np.cos(bottom)])
    y = np.concatenate([[y_bottom], y_top + rho * np.sin(top), [y_top],
                        y_bottom + rho * np.sin(bottom)])
    return np.vstack([x, y])


def engagement_figures(result: Run, folder: Path, prefix: str = "",
                       title: str = "", belt: dict | None = None) -> list[Path]:
    """The paper's Figures 9-13 for one engagement: geometry (belt, slot path, tip path),
    tip speed, joint angles, joint speeds, joint accelerations. Returns the files."""
    folder = Path(folder)
    t = result.time
    files = []
    suffix = f" ({literal(title)})" if title else ""
    fig, ax = plt.subplots(figsize=(6, 5))
    outline = belt_outline(**(belt or {}))
    ax.plot(outline[0], outline[1], color="0.6", lw=6, alpha=0.35, label="belt")
    if "slot_position" in result.signals:
        slot = result.signals["slot_position"]
        ax.plot(slot[:, 0], slot[:, 1], color="#b0413e", lw=1.5, label="slot S")
    tip = result.signals["tip_position"]
    ax.plot(tip[:, 0], tip[:, 1], color="#1f3b73", lw=1.5, label="tip P")
    ax.plot([0], [0], "ko", ms=4)
    ax.annotate("O", (0, 0), textcoords="offset points", xytext=(4, 4))
    ax.plot(tip[0, 0], tip[0, 1], "o", color="#1f3b73", ms=4)
    ax.plot(tip[-1, 0], tip[-1, 1], "x", color="k", ms=7, label="end")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Engagement geometry" + suffix)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    files.append(save(fig, folder / f"{prefix}geometry.png"))
    panels = [("tip_speed", "Tip speed v_P (m/s)", None, "speed"),
              ("theta", "Joint angles (deg)", np.degrees, "angles"),
              ("theta_dot", "Joint speeds (rad/s)", None, "speeds"),
              ("theta_ddot", "Joint accelerations (rad/s^2)", None, "accelerations")]
    for label, ylabel, transform, name in panels:
        if label not in result.signals:
            continue
        values = result.signals[label]
        values = transform(values) if transform else values
        fig, ax = plt.subplots(figsize=(6, 3.6))
        if values.ndim == 1:
            ax.plot(t, values, lw=1.2)
        else:
            for k in range(values.shape[1]):
                ax.plot(t, values[:, k], lw=1.2, label=f"joint {k + 1}")
            ax.legend(fontsize=8)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(ylabel.split(" (")[0] + suffix)
        ax.grid(alpha=0.3)
        files.append(save(fig, folder / f"{prefix}{name}.png"))
    return files


def signal_figures(result: Run, folder: Path) -> list[Path]:
    """One figure per logged signal (all its elements against time)."""
    files = []
    for label, values in result.signals.items():
        shown = literal(label)             # user text: drawn as written, shortened
        fig, ax = plt.subplots(figsize=(6, 3.4))
        if values.ndim == 1:
            ax.plot(result.time, values, lw=1.2, label=shown)
        else:
            for k in range(values.shape[1]):
                ax.plot(result.time, values[:, k], lw=1.2, label=f"{shown}[{k}]")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(shown)
        ax.set_title(shown)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        safe = "".join(c if c.isalnum() or c in "_-" else "_" for c in label)
        files.append(save(fig, Path(folder) / f"{safe}.png"))
    return files
