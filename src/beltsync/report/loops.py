"""The report's 'bode' section: loops of the study's linear analyses in frequency.

For each ``step:`` entry with a ``break:`` point, the loop transfer function L there
(:func:`beltsync.analysis.frequency.loop_analysis`): its margins, crossovers and the
-3 dB bandwidth of the loop closed at the break point, T = L / (1 + L), in a table, and
its Bode plot. In the paper's study a paragraph sets them beside the paper's claim: the
joint-speed loops of Section 5 have the bandwidth omega_c of Table 1 (10 Hz) with
damping zeta_c (Eq. 18).
"""

from __future__ import annotations

import math

from beltsync.report.paper_report import paper_table1
from beltsync.report.sections import number, relative

__all__ = ["bode", "paper_claim"]


def _hz(value) -> str:
    """``"X rad/s (Y Hz)"``, or ``-``."""
    if value is None:
        return "-"
    return f"{number(value, 5)} rad/s ({number(value / (2 * math.pi), 4)} Hz)"


def paper_claim() -> tuple[float, float]:
    """``(omega_c (rad/s), zeta_c)`` of joint 1 as the paper's Table 1 prints them."""
    rows = {row["symbol"]: float(row["value"]) for row in paper_table1()}
    return rows["wc1"], rows["zc1"]


def _claim_paragraph(doc, loop) -> None:
    m = loop.analysis["margins"]
    omega_c, zeta_c = paper_claim()
    text = (f"Section 5 gives each joint-speed loop the bandwidth omega_c = "
            f"{number(omega_c, 5)} rad/s ({number(omega_c / (2 * math.pi), 3)} Hz) and "
            f"damping zeta_c = {number(zeta_c, 3)} (Table 1; Eq. 18 places the error's "
            f"poles at omega_c (-zeta_c +- j sqrt(1 - zeta_c^2))). Broken at "
            f"{loop.entry.break_at} and linearized at configuration 1's start posture at "
            f"rest, the loop is L = (2 zeta_c omega_c s + omega_c^2) / s^2: ")
    if m["gain_crossover"] is not None:
        text += (f"its gain crosses 0 dB at {_hz(m['gain_crossover'])} with a phase "
                 f"margin of {number(m['phase_margin'], 4)} deg")
    if m["phase_crossover"] is None:
        text += "; its phase never reaches -180 deg (the gain margin is infinite)"
    else:
        text += (f"; its gain margin is {number(m['gain_margin_db'], 4)} dB at "
                 f"{_hz(m['phase_crossover'])}")
    bandwidth = m["closed_loop_bandwidth"]
    if bandwidth is not None:
        text += (f". Closed at the break point, T = L / (1 + L) falls 3 dB below its DC "
                 f"gain at {_hz(bandwidth)}, {number(bandwidth / omega_c, 3)} times "
                 "omega_c: the paper's bandwidth is the natural frequency of the error "
                 "dynamics of Eq. 18, which the loop's gain crossover and -3 dB "
                 "bandwidth both exceed, as a PI loop with zeta_c near 0.7 does.")
    else:
        text += "."
    doc.paragraph(text)


def bode(doc, outcome) -> None:
    """Each broken loop: margins table, Bode figure (and, in the paper's study, the
    comparison with the paper's bandwidth claim)."""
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
        if outcome.study.paper is not None:
            _claim_paragraph(doc, loop)
        rows = [["quantity", "value"],
                ["gain crossover (|L| = 1)", _hz(m["gain_crossover"])],
                ["phase margin", "infinite" if m["gain_crossover"] is None
                 else f"{number(m['phase_margin'], 5)} deg"],
                ["phase crossover (arg L = -180 deg)", _hz(m["phase_crossover"])],
                ["gain margin", "infinite" if m["phase_crossover"] is None
                 else f"{number(m['gain_margin'], 5)} ({number(m['gain_margin_db'], 4)} dB)"],
                ["stability margin (least |1 + L|)", number(m["stability_margin"], 4)],
                ["-3 dB bandwidth of T = L / (1 + L)", _hz(m["closed_loop_bandwidth"])],
                ["closed loop stable", number(m["closed_loop_stable"])]]
        doc.table(rows, f"Margins of the loop of '{entry.name}' broken at "
                        f"{entry.break_at} (python-control's stability_margins and "
                        "bandwidth).", col_widths=[0.45, 0.55], align=["left", "left"])
        doc.figure(loop.figure, f"Bode plot of L at {entry.break_at}, '{entry.name}': "
                                "magnitude (dB) and phase (deg) against frequency "
                                "(rad/s); dashed: the gain crossover, with the phase "
                                "margin.", max_height_fraction=0.5)
