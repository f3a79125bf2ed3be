"""The unit step figures of a linearized loop: the paper's Figures 7 and 8.

One figure per input (commanded joint speed): the top panel shows the stepped joint,
the bottom panel the other joints, each with its own scale so that the cross-coupling
(zero at rest, to round-off) is seen. Commanded values are dashed and actual values
solid, as the paper describes them (Section 9: "the discrete and continuous lines show
the desired ... and actual values"); the nonlinear simulation of a small step, scaled to
a unit step, is overlaid as markers. PNG at 200 dpi, written atomically.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from beltsync.analysis.figures import save  # noqa: E402
from beltsync.figtext import literal  # noqa: E402

__all__ = ["step_figures", "figure_name", "PAPER_FIGURES"]

#: The paper's figure number of the step in each commanded joint speed.
PAPER_FIGURES = {"theta_dot_cmd[0]": 7, "theta_dot_cmd[1]": 8}


def figure_name(input_label: str) -> str:
    """File name of the figure of a step in `input_label`: ``figure7_step.png`` for
    the paper's inputs, ``step_<label>.png`` otherwise."""
    if input_label in PAPER_FIGURES:
        return f"figure{PAPER_FIGURES[input_label]}_step.png"
    return "step_" + re.sub(r"[^A-Za-z0-9_]+", "", input_label.replace("[", "_")) + ".png"


def _joint_name(label: str) -> str:
    match = re.search(r"\[(\d+)\]$", label)
    return f"joint {int(match.group(1)) + 1}" if match else literal(label)


def step_figures(report: dict, out_dir: str | Path, prefix: str = "") -> list[Path]:
    """Write one step-response figure per input of `report`.

    Parameters
    ----------
    report : dict
        From :func:`beltsync.analysis.linear.step_analysis` (with its ``series``).
    out_dir : str or Path
        Folder for the PNG files (created if missing).
    prefix : str
        Prepended to every file name.

    Returns
    -------
    list of Path
        The files written, in input order.
    """
    out_dir = Path(out_dir)
    series = report["series"]
    time, linear = series["time"], series["linear"]
    nonlinear = series.get("nonlinear")
    units = {k: literal(v, 24) for k, v in report["units"].items()}   # user text
    inputs, outputs = report["inputs"], report["outputs"]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    files = []
    for j, label in enumerate(inputs):
        others = [i for i in range(len(outputs)) if i != j]
        fig, axes = plt.subplots(2 if others else 1, 1, sharex=True, figsize=(7.0, 6.0),
                                 squeeze=False)
        for ax, rows in zip(axes[:, 0], ([j], others)):
            for i in rows:
                colour = colours[i % len(colours)]
                name = _joint_name(outputs[i])
                command = np.full_like(time, 1.0 if i == j else 0.0)
                ax.plot(time, command, "--", color=colour, lw=1.2,
                        label=f"commanded {name}")
                ax.plot(time, linear[i, j], "-", color=colour, lw=1.6,
                        label=f"actual {name} (linear)")
                if nonlinear is not None:
                    t_nl = series["nonlinear_time"]
                    every = max(1, len(t_nl) // 60)
                    ax.plot(t_nl[::every], nonlinear[i, j, ::every], "o", color=colour,
                            ms=3.5, mfc="none",
                            label=f"actual {name} (nonlinear, "
                                  f"{report['nonlinear']['step']:g} {units['input']} "
                                  "step, scaled)")
            ax.set_ylabel(f"joint speed ({units['output']})")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, loc="best")
        axes[0, 0].set_title(_title(report, label, j))
        if others:
            # Round-off-sized coupling would autoscale to noise: show at least 5 % of
            # the unit step, so "decoupled" reads as a flat line at zero.
            peak = float(np.max(np.abs(linear[others, j])))
            if nonlinear is not None:
                peak = max(peak, float(np.max(np.abs(nonlinear[others, j]))))
            half = max(1.1 * peak, 0.05)
            axes[1, 0].set_ylim(-half, half)
            axes[1, 0].set_title(f"cross-coupling: largest {peak:.2g} {units['output']} "
                                 f"per {units['input']} of command", fontsize=9)
        axes[-1, 0].set_xlabel(f"time ({units['time']})")
        fig.tight_layout()
        files.append(save(fig, out_dir / f"{prefix}{figure_name(label)}"))
    return files


def _title(report: dict, label: str, j: int) -> str:
    number = PAPER_FIGURES.get(label)
    head = f"Figure {number}: " if number else ""
    metrics = report["step"][j][j]
    rise = metrics["rise_time"]
    over = metrics["overshoot"]
    tail = ""
    if rise is not None and over is not None:
        tail = f" (rise {rise * 1e3:.3g} ms, overshoot {over:.3g} %)"
    variant = ""
    controllers = [s for s in report.get("settings", []) if "feedforward" in s]
    if len(controllers) == 1:
        c = controllers[0]
        variant = ("\nfeedforward M s/(tau_f s + 1) on, tau_f = "
                   f"{c['derivative_time_constant'] * 1e3:g} ms" if c["feedforward"]
                   else "\nno feedforward (PI on the speed error only)")
    return (f"{head}unit step in {_joint_name(label)}'s commanded speed "
            f"{literal(label)}{tail}{variant}")
