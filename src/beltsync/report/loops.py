"""The report's 'bode' section: loops of the study's linear analyses in frequency.

For each ``step:`` entry with a ``break:`` point, the loop transfer function L there
(:func:`beltsync.analysis.frequency.loop_analysis`): its margins, crossovers and the
-3 dB bandwidth of the loop closed at the break point, T = L / (1 + L), in a table, and
its Bode plot. A study extension may add a paragraph after each loop's heading (place
``"bode"``, :func:`beltsync.report.extensions.notes`): in the paper's study, the paper's
claim of the loops' bandwidth.
"""

from __future__ import annotations

import math

from beltsync.report.extensions import notes
from beltsync.report.sections import number, relative

__all__ = ["bode", "hz"]


def hz(value) -> str:
    """``"X rad/s (Y Hz)"``, or ``-``."""
    if value is None:
        return "-"
    return f"{number(value, 5)} rad/s ({number(value / (2 * math.pi), 4)} Hz)"


def bode(doc, outcome) -> None:
    """Each broken loop: margins table, Bode figure (and a study extension's paragraph:
    in the paper's study, the comparison with the paper's bandwidth claim)."""
    doc.heading("Loops in frequency: margins and bandwidth", 1)
    for loop in outcome.loops:
        a, m = loop.analysis, loop.analysis["margins"]
        entry = loop.entry
        doc.heading(f"{entry.name}: broken at {entry.break_at}", 2)
        doc.paragraph(f"Diagram {relative(entry.diagram)}: the loop transfer function "
                      f"L = -loop_out / loop_in with every input that "
                      f"{entry.break_at} drove ({', '.join(a['cut'])}) fed instead by "
                      "loop_in, linearized at the closed loop's equilibrium with zero "
                      f"inputs (largest |dx/dt| there {number(a['residual'], 3)}).", "lead")
        if a["sampled_blocks"]:
            doc.paragraph("Held (sampled) states are constants in this linearization: "
                          + ", ".join(a["sampled_blocks"]) + ".")
        notes("bode", doc, outcome, loop)
        rows = [["quantity", "value"],
                ["gain crossover (|L| = 1)", hz(m["gain_crossover"])],
                ["phase margin", "infinite" if m["gain_crossover"] is None
                 else f"{number(m['phase_margin'], 5)} deg"],
                ["phase crossover (arg L = -180 deg)", hz(m["phase_crossover"])],
                ["gain margin", "infinite" if m["phase_crossover"] is None
                 else f"{number(m['gain_margin'], 5)} ({number(m['gain_margin_db'], 4)} dB)"],
                ["stability margin (least |1 + L|)", number(m["stability_margin"], 4)],
                ["-3 dB bandwidth of T = L / (1 + L)", hz(m["closed_loop_bandwidth"])],
                ["closed loop stable", number(m["closed_loop_stable"])]]
        doc.table(rows, f"Margins of the loop of '{entry.name}' broken at "
                        f"{entry.break_at} (python-control's stability_margins and "
                        "bandwidth).", col_widths=[0.45, 0.55], align=["left", "left"])
        doc.figure(loop.figure, f"Bode plot of L at {entry.break_at}, '{entry.name}': "
                                "magnitude (dB) and phase (deg) against frequency "
                                "(rad/s); dashed: the gain crossover, with the phase "
                                "margin.", max_height_fraction=0.5)
