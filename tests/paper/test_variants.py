"""The variant diagrams of the sensitivity study do what their descriptions say.

Each runs 30 ms of configuration 1's start-up on the python engine (no compile) and is
checked against the start-up form it claims, computed independently from the logged
signals.
"""

from pathlib import Path

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync_assembly_line.paper.sensitivity import VARIANTS
from beltsync.sim.run import simulate

DIAGRAMS = Path(__file__).resolve().parents[2] / "diagrams"
RAMP = 0.1        # s, the start-up of Section 9
V_PE = 4.25       # m/s, configuration 1 (diagrams/engagement.yaml's default)
A = 1.25          # m, link lengths


def _run(name, **overrides):
    model = load_model(DIAGRAMS / "variants" / name, {k: str(v) for k, v in overrides.items()})
    return simulate(model, engine="python", stop_time=0.03)


def _jacobian(theta):
    t1, t12 = theta[0], theta[0] + theta[1]
    return np.array([[-A * np.sin(t1) - A * np.sin(t12), -A * np.sin(t12)],
                     [A * np.cos(t1) + A * np.cos(t12), A * np.cos(t12)]])   # Eq. 5


def test_every_variant_diagram_loads():
    for key, _, _, diagram, overrides in VARIANTS:
        if diagram is not None:
            load_model(DIAGRAMS / diagram, overrides)


def test_joint_vector_start_up_ramps_the_command_of_t0():
    r = _run("startup_joint_vector.yaml")
    t, cmd = r.time, r["theta_dot_cmd"]
    first = cmd[1] / (t[1] / RAMP)        # the held command of t = 0
    inside = (t > 0) & (t < RAMP)
    # exactly (t / T) times one fixed vector: round-off only
    np.testing.assert_allclose(cmd[inside], np.outer(t[inside] / RAMP, first),
                               rtol=1e-9, atol=1e-12)


def test_tip_heading_start_up_keeps_the_direction_and_ramps_the_speed():
    r = _run("startup_tip_heading.yaml")
    t, cmd, theta = r.time, r["theta_dot_cmd"], r["theta"]
    k = np.nonzero((t > 0.005) & (t < RAMP))[0]
    # the tip velocity the command asks for, with the true posture (the block uses the
    # measured one: +-1e-3 rad of noise, hence the tolerances)
    v = np.array([_jacobian(theta[i]) @ cmd[i] for i in k])
    speed = np.hypot(v[:, 0], v[:, 1])
    np.testing.assert_allclose(speed, V_PE * t[k] / RAMP, rtol=5e-3)
    heading = np.arctan2(v[:, 1], v[:, 0])
    assert np.ptp(heading) < 5e-3     # rad: one direction throughout


def test_law_speed_start_up_commands_a_tip_speed_ramp():
    r = _run("startup_law_speed.yaml")
    t, cmd, theta = r.time, r["theta_dot_cmd"], r["theta"]
    k = np.nonzero((t > 0.005) & (t < RAMP))[0]
    v = np.array([_jacobian(theta[i]) @ cmd[i] for i in k])
    # Eq. 27 with v_P = v_Pe t/T: the commanded tip speed is the ramp itself. The law
    # inverts the Jacobian at the measured angles (sensor noise +-1e-3 rad), this test at
    # the true ones: up to 8e-4 relative (1e-12 with the noise off, measured); 5e-3 leaves
    # room
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]), V_PE * t[k] / RAMP, rtol=5e-3)


def test_tip_speed_limit_caps_the_law_speed():
    # with the limit below v_Pe the start-up commands only max_tip_speed * t/T (the
    # tolerance as in the test above: the Jacobian at measured against true angles)
    r = _run("tip_speed_limit.yaml", max_tip_speed=1.0)
    t, cmd, theta = r.time, r["theta_dot_cmd"], r["theta"]
    k = np.nonzero((t > 0.005) & (t < RAMP))[0]
    v = np.array([_jacobian(theta[i]) @ cmd[i] for i in k])
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]), 1.0 * t[k] / RAMP, rtol=5e-3)


@pytest.mark.parametrize("amplitude", [0.0, 0.5])
def test_speed_noise_reaches_the_controller(amplitude):
    r = _run("speed_noise.yaml", speed_noise=amplitude)
    base = simulate(load_model(DIAGRAMS / "engagement.yaml"), engine="python",
                    stop_time=0.03)
    # 1e-12 rad/s: the same run to round-off, far below what 0.5 rad/s of noise moves
    same = np.allclose(r["theta_dot"], base["theta_dot"], rtol=0, atol=1e-12)
    # zero noise: the baseline exactly; 0.5 rad/s of noise moves the arm
    assert same == (amplitude == 0.0)


def test_limit_before_ramp_scales_the_clipped_command():
    # a limit of 1 rad/s below the law's commands: during the ramp every command is at
    # most t/T (the clipped command scaled), and the larger one is exactly t/T
    r = _run("limit_before_ramp.yaml", max_joint_speed=1.0)
    t, cmd = r.time, r["theta_dot_cmd"]
    k = (t > 0.005) & (t < RAMP)
    largest = np.max(np.abs(cmd[k]), axis=1)
    np.testing.assert_allclose(largest, t[k] / RAMP, rtol=1e-12)   # round-off only


def test_limit_before_ramp_is_the_baseline_while_the_limit_is_idle():
    # the start-up commands stay far below 20 rad/s: the order of limit and ramp
    # cannot matter there, so the runs are the same to round-off
    r = _run("limit_before_ramp.yaml")
    base = simulate(load_model(DIAGRAMS / "engagement.yaml"), engine="python",
                    stop_time=0.03)
    np.testing.assert_allclose(r["theta_dot"], base["theta_dot"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["tau"], base["tau"], rtol=1e-12, atol=1e-9)


def test_backward_difference_variant_feeds_the_controller_the_difference():
    model = load_model(DIAGRAMS / "variants" / "backward_difference.yaml")
    blocks = {path: block for path, block in model.leaves()}
    controller, difference = blocks[("controller",)], blocks[("command_derivative",)]
    assert controller.type.type_name == "computed_torque_pi"
    assert controller.params.derivative == "input" and controller.params.feedforward
    assert difference.type.type_name == "backward_difference"
    assert difference.sample_period == model.solver.step             # one solver step
    # the same controller values as blocks/controller.yaml's composite
    base = {path: block for path, block in load_model(DIAGRAMS / "engagement.yaml").leaves()}
    reference = base[("controller", "pi")].params
    for name in ("a1", "d1", "d2", "m1", "m2", "Ic1", "Ic2", "b1", "b2", "omega_c1",
                 "omega_c2", "zeta_c1", "zeta_c2", "gain_update_period"):
        assert getattr(controller.params, name) == getattr(reference, name), name
    np.testing.assert_array_equal(controller.params.theta0, reference.theta0)
    # and it changes the torques
    r = _run("backward_difference.yaml")
    other = simulate(load_model(DIAGRAMS / "engagement.yaml"), engine="python",
                     stop_time=0.03)
    assert not np.allclose(r["tau"], other["tau"], rtol=0, atol=1e-6)
