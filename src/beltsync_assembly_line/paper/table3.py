"""The paper's Table 3, and the agreement of a reproduction with it.

Tolerances of the agreement score (issue "Reproduce the paper"): engagement time and
maximum tip speed within 20 % of the paper's value, joint angles within 5 degrees, joint
speeds within 2 rad/s.
"""

from __future__ import annotations

import csv
from importlib import resources

from beltsync.analysis.engagement import COLUMNS

__all__ = ["SHORT_NAMES", "paper_table3", "tolerance", "within", "compare", "score"]

#: Short column names of the text tables (T = engagement time, w = joint speed).
SHORT_NAMES = {"engagement_time_s": "T", "vP_max_m_s": "vPmax", "theta1_min_deg": "th1min",
               "theta1_max_deg": "th1max", "theta2_min_deg": "th2min",
               "theta2_max_deg": "th2max", "dtheta1_min_rad_s": "w1min",
               "dtheta1_max_rad_s": "w1max", "dtheta2_min_rad_s": "w2min",
               "dtheta2_max_rad_s": "w2max"}


def paper_table3() -> dict:
    """``{conf: {column: value}}`` from the paper's Table 3 (package copy)."""
    text = resources.files("beltsync_assembly_line.paper").joinpath("data/table3.csv").read_text()
    rows = csv.DictReader(text.splitlines())
    return {int(row["conf"]): {c: float(row[c]) for c in COLUMNS} for row in rows}


def tolerance(column: str, paper_value: float) -> float:
    """The allowed absolute deviation of a cell (see the module docstring)."""
    if column in ("engagement_time_s", "vP_max_m_s"):
        return 0.2 * abs(paper_value)
    if column.endswith("_deg"):
        return 5.0
    return 2.0


def within(column: str, ours: float | None, paper_value: float) -> bool:
    """Whether our value is within the cell's tolerance (a missing value is not)."""
    return ours is not None and abs(ours - paper_value) <= tolerance(column, paper_value)


def compare(ours: dict, paper_row: dict) -> dict:
    """Deviation (ours - paper) and within-tolerance flag of every column."""
    out = {}
    for column in COLUMNS:
        value = ours.get(column)
        out[column] = {"deviation": None if value is None else value - paper_row[column],
                       "within": within(column, value, paper_row[column]),
                       "tolerance": tolerance(column, paper_row[column])}
    return out


def score(comparisons: dict) -> dict:
    """``{"within": n, "cells": N, "share": n / N}`` over ``{conf: compare(...)}``."""
    flags = [cell["within"] for row in comparisons.values() for cell in row.values()]
    return {"within": sum(flags), "cells": len(flags),
            "share": sum(flags) / len(flags) if flags else 0.0}
