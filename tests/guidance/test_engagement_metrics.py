"""The designer's engagement metrics against signals whose answers are known in closed
form, and on a real engagement (simulate --json carries them)."""

import math

import numpy as np
import pytest

from beltsync.analysis.engagement import engagement_metrics
from beltsync.analysis.engagement_metrics import design_metrics
from beltsync.sim.results import Run

H = 1e-3        # s, the synthetic runs' sample step


def synthetic(stop_reason="condition", t_end=1.0, flag=None, command=None):
    """A made-up engagement: the tip on a quarter circle of radius 1 m at constant
    angular rate, constant joint torques (3, -2) N m, joint speeds (t, 2t) rad/s, a slot
    moving at (0, 1) m/s."""
    t = np.arange(0.0, t_end + H / 2, H)
    rate = (math.pi / 2) / t_end
    position = np.column_stack([np.cos(rate * t), np.sin(rate * t)])
    velocity = rate * np.column_stack([-np.sin(rate * t), np.cos(rate * t)])
    signals = {
        "theta": np.zeros((t.size, 2)),
        "theta_dot": np.column_stack([t, 2 * t]),
        "tip_speed": np.full(t.size, rate),
        "range": np.linspace(1.0, 0.01, t.size),
        "tau": np.tile([3.0, -2.0], (t.size, 1)),
        "tip_position": position,
        "tip_velocity": velocity,
        "slot_velocity": np.tile([0.0, 1.0], (t.size, 1)),
        "theta_dot_cmd": (np.zeros((t.size, 2)) if command is None else command(t)),
        "no_solution": np.zeros(t.size) if flag is None else flag(t),
    }
    return Run(t, signals, stop_reason, float(t[-1]), "made up", "ode5", H)


def test_energy_path_and_impact_speed_of_a_known_run():
    m = design_metrics(synthetic())
    # |tau . theta_dot| = |3 t - 4 t| = t: int_0^1 t dt = 1/2 (trapezoid exact for t)
    assert m["energy_J"] == pytest.approx(0.5, rel=1e-12)
    # quarter circle of radius 1: pi/2; chords of 1e-3 rad fall short by ~R dphi^2 / 24
    assert m["path_length_m"] == pytest.approx(math.pi / 2, rel=1e-6)
    # at t = 1 the tip moves at (pi/2) (-1, 0), the slot at (0, 1)
    assert m["impact_speed_m_s"] == pytest.approx(math.hypot(math.pi / 2, 1.0), rel=1e-12)
    assert m["peak_torque_N_m"] == [3.0, 2.0]
    assert m["peak_joint_speed_rad_s"] == pytest.approx([1.0, 2.0])
    assert m["within_joint_speed_limit"] and m["outcome"] == "catch"
    assert not design_metrics(synthetic(), max_joint_speed=1.5)["within_joint_speed_limit"]


def test_the_applied_torque_is_preferred_to_the_controller_s():
    run = synthetic()
    run.signals["tau_applied"] = np.tile([1.0, 1.0], (run.time.size, 1))
    m = design_metrics(run)
    assert m["peak_torque_N_m"] == [1.0, 1.0]
    assert m["energy_J"] == pytest.approx(1.5, rel=1e-12)   # int_0^1 (t + 2 t) dt


def test_why_a_miss_missed():
    # flag up from t = 1.5 s on: 0.5 s of the 1.9 s after the ramp, less than half
    late = synthetic("stop_time", 2.0, flag=lambda t: (t >= 1.5).astype(float))
    assert design_metrics(late)["outcome"] == "time_out"
    assert design_metrics(late)["no_solution_time_s"] == pytest.approx(0.5, abs=2 * H)
    early = synthetic("stop_time", 2.0, flag=lambda t: (t >= 0.5).astype(float))
    assert design_metrics(early)["outcome"] == "no_solution"
    saturated = synthetic("stop_time", 2.0,
                          command=lambda t: np.column_stack([np.full(t.size, 20.0),
                                                             np.zeros(t.size)]))
    m = design_metrics(saturated)
    assert m["outcome"] == "joint_limit" and m["joint_limit_time_s"] == pytest.approx(2.0)
    assert design_metrics(synthetic("nonfinite"))["outcome"] == "error"
    assert design_metrics(late)["impact_speed_m_s"] is None


def test_simulate_json_metrics_of_the_paper_s_configuration_1():
    import beltsync
    result = beltsync.load("engagement").simulate(stop_time=0.05)   # the start-up only
    m = result.metrics
    # independent: energy from the logged arrays by the rectangle rule over 500 steps
    power = np.abs(np.sum(result["tau"] * result["theta_dot"], axis=1))
    assert m["energy_J"] == pytest.approx(np.sum(power[:-1] * np.diff(result.time)),
                                          rel=0.02)   # trapezoid vs rectangle, 500 steps
    assert m["outcome"] == "time_out" and m["impact_speed_m_s"] is None
    assert set(engagement_metrics(result)) >= {"energy_J", "peak_torque_N_m", "outcome"}
