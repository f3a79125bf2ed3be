"""What `beltsync simulate` prints: the run's facts and metrics, as text or JSON."""

from __future__ import annotations

import numpy as np

from beltsync.analysis.engagement import engagement_metrics, is_engagement
from beltsync.sim.results import Run

__all__ = ["run_metrics", "summary_text"]


def run_metrics(result: Run) -> dict:
    """Engagement metrics (Table 3's columns, both angle conventions) for an engagement;
    otherwise the final value of every logged signal element and the minimum and
    maximum of its finite values (None if it has none)."""
    if is_engagement(result):
        metrics = engagement_metrics(result)
        wrapped = engagement_metrics(result, wrapped=True)
        metrics["wrapped"] = {k: wrapped[k] for k in
                              ("theta1_min_deg", "theta1_max_deg", "theta2_min_deg",
                               "theta2_max_deg")}
        return metrics
    out = {}
    for label, values in result.signals.items():
        columns = values[:, None] if values.ndim == 1 else values
        for k in range(columns.shape[1]):
            name = label if values.ndim == 1 else f"{label}[{k}]"
            column = columns[:, k]
            finite = column[np.isfinite(column)]
            out[name] = {"final": float(column[-1]),
                         "min": float(finite.min()) if finite.size else None,
                         "max": float(finite.max()) if finite.size else None}
    return out


def _design_lines(metrics: dict) -> list:
    """The designer's metrics of an engagement, as lines of text."""
    impact = metrics["impact_speed_m_s"]
    torque = metrics["peak_torque_N_m"]
    return [
        f"  outcome: {metrics['outcome']}; impact speed |v_P - v_S|: "
        + ("-" if impact is None else f"{impact:.4g} m/s"),
        f"  peak torque: {torque[0]:.4g}, {torque[1]:.4g} N*m; actuator energy "
        f"{metrics['energy_J']:.4g} J; tip path {metrics['path_length_m']:.4g} m",
        f"  peak joint speed {metrics['max_joint_speed_rad_s']:.3f} rad/s "
        f"({'within' if metrics['within_joint_speed_limit'] else 'above'} the limit); "
        f"command at the limit {metrics['joint_limit_time_s']:.4g} s",
    ]


def summary_text(result: Run, name: str) -> str:
    """A readable summary of one run."""
    lines = [f"{name}: {result.message}",
             f"  solver {result.solver}, step {result.step:g} s, {result.time.size} points, "
             f"seed {result.seed}, {result.engine} path"]
    events = getattr(result, "events", 0)
    if events:
        lines.append(f"  {events} zero crossing{'s' if events != 1 else ''} located, the "
                     f"first at t = {result.event_times[0]:.10g} s ({result.event_blocks[0]})")
    metrics = run_metrics(result)
    if is_engagement(result):
        if metrics["caught"]:
            lines.append(f"  CATCH at t = {metrics['engagement_time_s']:.4f} s")
        else:
            lines.append(f"  MISS: closest approach {metrics['miss_distance_m']:.4g} m")
        lines.append(f"  miss distance (smallest range): {metrics['miss_distance_m']:.4g} m")
        lines.append(f"  maximum tip speed: {metrics['vP_max_m_s']:.3f} m/s")
        w = metrics["wrapped"]
        lines.append(f"  theta1: {metrics['theta1_min_deg']:.3f} .. {metrics['theta1_max_deg']:.3f} deg "
                     f"(wrapped: {w['theta1_min_deg']:.3f} .. {w['theta1_max_deg']:.3f})")
        lines.append(f"  theta2: {metrics['theta2_min_deg']:.3f} .. {metrics['theta2_max_deg']:.3f} deg "
                     f"(wrapped: {w['theta2_min_deg']:.3f} .. {w['theta2_max_deg']:.3f})")
        lines.append(f"  theta1_dot: {metrics['dtheta1_min_rad_s']:.3f} .. "
                     f"{metrics['dtheta1_max_rad_s']:.3f} rad/s")
        lines.append(f"  theta2_dot: {metrics['dtheta2_min_rad_s']:.3f} .. "
                     f"{metrics['dtheta2_max_rad_s']:.3f} rad/s")
        if "energy_J" in metrics:
            lines.extend(_design_lines(metrics))
    else:
        for label, m in metrics.items():
            low = "-" if m["min"] is None else f"{m['min']:.6g}"
            high = "-" if m["max"] is None else f"{m['max']:.6g}"
            lines.append(f"  {label}: final {m['final']:.6g}, min {low}, max {high}")
    return "\n".join(lines)
