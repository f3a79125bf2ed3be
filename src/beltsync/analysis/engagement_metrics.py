"""What an engagement costs and how it ends: the metrics a designer needs beyond Table 3.

From the logged signals of one engagement run (labels of ``diagrams/engagement.yaml``):

- ``impact_speed_m_s``: ``|v_P - v_S|`` at the catch (tip velocity ``tip_velocity``,
  slot velocity ``slot_velocity``, both true), None for a miss;
- ``peak_torque_N_m``: ``max |tau_i|`` per joint of the actuator torque (``tau_applied``,
  the torque after the optional ``torque_limit``; ``tau`` where that is not logged);
- ``peak_joint_speed_rad_s``: ``max |theta_dot_i|`` per joint (true speeds), and
  ``max_joint_speed_rad_s`` the larger of the two;
- ``energy_J``: actuator energy ``int |tau . theta_dot| dt`` (trapezoidal rule on the
  logged samples, as are all integrals here);
- ``path_length_m``: length of the true tip path, the sum of ``|p_P(t_k+1) - p_P(t_k)|``;
- ``within_joint_speed_limit``: whether ``max |theta_dot_i| <= max_joint_speed``;
- ``joint_limit_time_s``: time during which a commanded joint speed sat at the limit
  (``|theta_dot_cmd_i| >= max_joint_speed`` up to round-off);
- ``no_solution_time_s``: time during which the law's ``no_solution`` flag was up;
- ``outcome``: ``catch``, or why the run missed (:func:`miss_reason`).

All are over the engagement: t = 0 to the catch, or the whole run for a miss.
"""

from __future__ import annotations

import numpy as np

from beltsync.sim.results import Run

__all__ = ["DESIGN_SIGNALS", "OUTCOMES", "design_metrics", "miss_reason"]

#: Log labels :func:`design_metrics` needs (``tau_applied`` is used when present).
DESIGN_SIGNALS = ("theta_dot", "tau", "tip_position", "tip_velocity", "slot_velocity",
                  "theta_dot_cmd", "no_solution")

#: The outcomes of an engagement: a catch, or why it missed.
OUTCOMES = ("catch", "no_solution", "joint_limit", "time_out", "error")

# A commanded joint speed counts as at the limit within this relative margin: the
# saturation block outputs the limit itself, so only round-off separates the two.
_AT_LIMIT = 1e-9


def _columns(result: Run, label: str) -> np.ndarray:
    """A logged signal as an array of shape ``(n, size)``."""
    values = np.asarray(result.signals[label], float)
    return values.reshape(values.shape[0], -1)


def _time_where(time: np.ndarray, on: np.ndarray) -> float:
    """Total time (s) of the samples where `on`, each sample standing for the interval
    to the next one."""
    if time.size < 2:
        return 0.0
    widths = np.diff(time)
    return float(np.sum(widths[on[:-1]]))


def miss_reason(result: Run, no_solution_time: float, joint_limit_time: float,
                after: float = 0.1) -> str:
    """Why an engagement that did not catch missed.

    ``error`` when the run ended on anything but its stop time (a non-finite value, a
    failure flag, an exception); otherwise ``no_solution`` when the law's flag was up
    for at least half of the time after `after` (the start-up ramp, s), ``joint_limit``
    when a commanded joint speed sat at the limit for at least half of it, and
    ``time_out`` when neither constraint dominated (the law simply did not get there in
    time).
    """
    if result.stop_reason != "stop_time":
        return "error"
    span = max(float(result.time[-1]) - after, 1e-12)
    if no_solution_time >= 0.5 * span:
        return "no_solution"
    if joint_limit_time >= 0.5 * span:
        return "joint_limit"
    return "time_out"


def design_metrics(result: Run, max_joint_speed: float = 20.0,
                   ramp_time: float = 0.1) -> dict:
    """The metrics listed in the module docstring, from one engagement run.

    Parameters
    ----------
    result : Run
        A run logging :data:`DESIGN_SIGNALS`.
    max_joint_speed : float
        The joint speed limit (rad/s; the paper's motors: 20).
    ramp_time : float
        Duration of the start-up ramp (s), left out when judging why a run missed.

    Returns
    -------
    dict
        Plain floats, bools, strings and lists (JSON-ready); None where undefined.
    """
    time = np.asarray(result.time, float)
    caught = result.stop_reason == "condition"
    theta_dot = _columns(result, "theta_dot")
    tau = _columns(result, "tau_applied" if "tau_applied" in result.signals else "tau")
    power = np.abs(np.sum(tau * theta_dot, axis=1))                 # W
    energy = float(np.trapezoid(power, time)) if time.size > 1 else 0.0
    position = _columns(result, "tip_position")
    path = float(np.sum(np.hypot(*np.diff(position, axis=0).T))) if time.size > 1 else 0.0
    relative = _columns(result, "tip_velocity") - _columns(result, "slot_velocity")
    peak_speed = np.max(np.abs(theta_dot), axis=0)
    command = np.abs(_columns(result, "theta_dot_cmd"))
    at_limit = np.any(command >= max_joint_speed * (1.0 - _AT_LIMIT), axis=1)
    flagged = _columns(result, "no_solution")[:, 0] > 0.5
    limit_time = _time_where(time, at_limit)
    flag_time = _time_where(time, flagged)
    finite = bool(np.all(np.isfinite(relative[-1])))
    return {
        "outcome": "catch" if caught else miss_reason(result, flag_time, limit_time,
                                                      ramp_time),
        "impact_speed_m_s": float(np.hypot(*relative[-1])) if caught and finite else None,
        "peak_torque_N_m": [float(v) for v in np.max(np.abs(tau), axis=0)],
        "peak_joint_speed_rad_s": [float(v) for v in peak_speed],
        "max_joint_speed_rad_s": float(np.max(peak_speed)),
        "energy_J": energy,
        "path_length_m": path,
        "within_joint_speed_limit": bool(np.max(peak_speed) <= max_joint_speed),
        "joint_limit_time_s": limit_time,
        "no_solution_time_s": flag_time,
    }
