"""Engagement metrics: the columns of the paper's Table 3, from logged signals.

A run is an *engagement* when it logs, under these labels, ``theta`` (rad, 2),
``theta_dot`` (rad/s, 2), ``tip_speed`` (m/s) and ``range`` (m, the true tip-to-slot
distance). All metrics are taken over the engagement only: from t = 0 to the catch (the
stop time of a run that ended on its stop condition) or to the end of the run.

A run that also logs :data:`beltsync.analysis.engagement_metrics.DESIGN_SIGNALS` (as
``diagrams/engagement.yaml`` does) gets the designer's metrics of that module too: impact
speed, peak torques and joint speeds, actuator energy, tip path length, the joint speed
limit, and why a miss missed.

Joint angles are reported two ways (docs/paper.md, Table 3's configuration 5):
*unwrapped* (continuous, as integrated) and *wrapped* to (-180, 180] degrees.
"""

from __future__ import annotations

import numpy as np

from beltsync.analysis.engagement_metrics import DESIGN_SIGNALS, design_metrics
from beltsync.sim.results import Run

__all__ = ["ENGAGEMENT_SIGNALS", "COLUMNS", "UNITS", "is_engagement", "engagement_metrics",
           "wrap_degrees"]

ENGAGEMENT_SIGNALS = ("theta", "theta_dot", "tip_speed", "range")

#: The ten columns of an engagement's table (the paper's Table 3), and their units.
COLUMNS = ("engagement_time_s", "vP_max_m_s", "theta1_min_deg", "theta1_max_deg",
           "theta2_min_deg", "theta2_max_deg", "dtheta1_min_rad_s", "dtheta1_max_rad_s",
           "dtheta2_min_rad_s", "dtheta2_max_rad_s")

UNITS = {"engagement_time_s": "s", "vP_max_m_s": "m/s", "theta1_min_deg": "deg",
         "theta1_max_deg": "deg", "theta2_min_deg": "deg", "theta2_max_deg": "deg",
         "dtheta1_min_rad_s": "rad/s", "dtheta1_max_rad_s": "rad/s",
         "dtheta2_min_rad_s": "rad/s", "dtheta2_max_rad_s": "rad/s"}


def is_engagement(result: Run) -> bool:
    """Whether `result` logs the signals engagement metrics need."""
    return all(label in result.signals for label in ENGAGEMENT_SIGNALS)


def wrap_degrees(angle_deg: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-180, 180] degrees."""
    wrapped = np.mod(angle_deg + 180.0, 360.0) - 180.0
    return np.where(wrapped == -180.0, 180.0, wrapped)


def engagement_metrics(result: Run, wrapped: bool = False) -> dict:
    """Table 3's columns and more, from one run.

    Parameters
    ----------
    result : Run
        A run that logs :data:`ENGAGEMENT_SIGNALS`.
    wrapped : bool
        Report joint angles wrapped to (-180, 180] instead of unwrapped.

    Returns
    -------
    dict
        ``caught`` (bool), ``engagement_time_s`` (the catch time, or None), ``miss_distance_m``
        (the smallest range reached), the ten Table 3 columns (angles in degrees, speeds
        in rad/s; for a miss, over the whole run), ``angle_convention``, and where the
        run logs them the metrics of
        :func:`beltsync.analysis.engagement_metrics.design_metrics` (joint speed limit
        20 rad/s).
    """
    caught = result.stop_reason == "condition"
    theta = np.degrees(np.asarray(result.signals["theta"]))
    if wrapped:
        theta = wrap_degrees(theta)
    speed = np.asarray(result.signals["theta_dot"])
    tip_speed = np.asarray(result.signals["tip_speed"])
    metrics = {
        "caught": bool(caught),
        "engagement_time_s": float(result.stop_time) if caught else None,
        "miss_distance_m": float(np.min(result.signals["range"])),
        "vP_max_m_s": float(np.max(tip_speed)),
        "theta1_min_deg": float(theta[:, 0].min()), "theta1_max_deg": float(theta[:, 0].max()),
        "theta2_min_deg": float(theta[:, 1].min()), "theta2_max_deg": float(theta[:, 1].max()),
        "dtheta1_min_rad_s": float(speed[:, 0].min()),
        "dtheta1_max_rad_s": float(speed[:, 0].max()),
        "dtheta2_min_rad_s": float(speed[:, 1].min()),
        "dtheta2_max_rad_s": float(speed[:, 1].max()),
        "angle_convention": "wrapped to (-180, 180] deg" if wrapped else "unwrapped",
    }
    if all(label in result.signals for label in DESIGN_SIGNALS):
        metrics.update(design_metrics(result))
    return metrics
