"""A capture map's rows: a sweep's rows read as engagements under guidance laws.

The runs of a capture study are sweeps (``beltsync sweep``, :mod:`beltsync.sweep`): one
runner for every run. A sweep row of the engagement with the metrics ``table3`` and
``engagement`` (``diagram`` the law's name) becomes a capture row (:data:`ROW_FIELDS`)
by :func:`capture_row`: the law, the start point and speeds, ``outcome`` (``catch`` or
why the run missed, :mod:`beltsync.analysis.engagement_metrics`; ``unreachable`` for a
start point outside the arm's reach, whose run the diagram refuses; ``error`` for a run
that failed otherwise) and the metrics.
"""

from __future__ import annotations

import math

__all__ = ["ROW_FIELDS", "capture_row", "reachable", "configuration_rows",
           "configuration_text"]

#: The columns of a row, in order.
ROW_FIELDS = ("law", "x_P0", "y_P0", "v_belt", "v_Pe", "seed", "outcome", "stop_reason",
              "engagement_time_s", "miss_distance_m", "impact_speed_m_s",
              "peak_torque1_N_m", "peak_torque2_N_m", "max_joint_speed_rad_s", "energy_J",
              "path_length_m", "within_joint_speed_limit", "joint_limit_time_s",
              "no_solution_time_s", "vP_max_m_s", "message")

#: Link lengths of the paper's arm (Table 1), m: the workspace is the disc of radius
#: a1 + a2 around the base (its inner radius |a1 - a2| is 0).
_A1 = _A2 = 1.25


def reachable(x: float, y: float, margin: float = 1e-9) -> bool:
    """Whether the arm's tip can start at (x, y) (m): ``|a1 - a2| <= r <= a1 + a2``,
    less `margin` (m) so that the elbow angle's arccosine stays defined."""
    r = math.hypot(x, y)
    return abs(_A1 - _A2) + margin <= r <= _A1 + _A2 - margin


def capture_row(row: dict, parameters: dict | None = None) -> dict:
    """The capture row of a sweep row (a dict of the sweep's table).

    Parameters
    ----------
    row : dict
        A row of a sweep over the engagement with the metrics ``table3`` and
        ``engagement``; ``diagram`` names the law.
    parameters : dict, optional
        Values of ``x_P0``, ``y_P0``, ``v_belt``, ``v_Pe`` the sweep does not vary (its
        ``set:`` or the diagram's own), used where the row has none.
    """
    out = {field: row.get(field) for field in ROW_FIELDS}
    for name, value in (parameters or {}).items():
        if out.get(name) is None:
            out[name] = value
    out["law"] = row.get("diagram") or "lhg"
    if row.get("stop_reason") == "error":
        gone = not reachable(out["x_P0"], out["y_P0"])
        out["outcome"] = "unreachable" if gone else "error"
        if gone:
            out["message"] = "start point outside the arm's reach"
    elif out["outcome"] is None:
        out["outcome"] = "error"
    return out


def configuration_rows(spec, configurations, laws) -> list:
    """The paper's configurations under each law, through the sweep runner
    (:func:`beltsync.sweep.runner.run_chunk`, in this process): one capture row per
    configuration and law, with ``conf`` added.

    Parameters
    ----------
    spec : SweepSpec
        A capture map's sweep: its diagrams (one per law) and metrics.
    configurations : Scenarios
        The configurations (``diagrams/scenarios.yaml``) and their seed.
    laws : sequence of str
        Names of diagrams of `spec`.
    """
    from beltsync.sweep.cases import Case
    from beltsync.sweep.runner import run_chunk
    cases, confs = [], []
    for conf in configurations.configurations:
        for law in laws:
            values = {k: float(conf.parameters[k]) for k in ("x_P0", "y_P0", "v_belt", "v_Pe")}
            cases.append(Case(len(cases), values, configurations.seed, law))
            confs.append(conf.conf)
    rows = [capture_row(row) for row in run_chunk(spec, cases)] if cases else []
    for row, conf in zip(rows, confs):
        row["conf"] = conf
    return rows


def configuration_text(rows) -> str:
    """The rows of :func:`configuration_rows` as a fixed-width table (what ``python -m
    beltsync_assembly_line.capture STUDY --configurations`` prints): per configuration and law the
    outcome, engagement time T (s), impact speed ``|v_P - v_S|`` (m/s), peak torque of
    each joint (N m), actuator energy (J), largest joint speed (rad/s), largest tip
    speed fed to the law (m/s) and time a commanded joint speed sat at its limit (s);
    ``-`` where a miss has no value."""
    columns = (("conf", "conf", "d", 4), ("law", "law", "s", -8),
               ("outcome", "outcome", "s", -11), ("T_s", "engagement_time_s", ".4f", 7),
               ("dv_m_s", "impact_speed_m_s", ".4g", 7),
               ("tau1_Nm", "peak_torque1_N_m", ".0f", 8),
               ("tau2_Nm", "peak_torque2_N_m", ".0f", 8), ("energy_J", "energy_J", ".0f", 8),
               ("dth_max", "max_joint_speed_rad_s", ".2f", 7),
               ("vP_max", "vP_max_m_s", ".2f", 6),
               ("t_lim_s", "joint_limit_time_s", ".4f", 7))

    def cell(value, fmt, width):
        text = "-" if value is None or value != value else format(value, fmt)
        return text.ljust(-width) if width < 0 else text.rjust(width)
    lines = [" ".join(cell(title, "s", width) for title, _, _, width in columns)]
    for row in rows:
        lines.append(" ".join(cell(row.get(key), fmt, width)
                              for _, key, fmt, width in columns))
    return "\n".join(lines)
