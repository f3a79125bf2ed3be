"""Tests of the backward difference (Simulink's Derivative block) and of the
controller's ``derivative: input``, against hand-computed sequences, scipy's lfilter,
the exact and the filtered derivative of a sine, and on every engine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.arm_model import mass_matrix

from block_runs import assert_engines_agree, load_text, run_engines

# differences of numbers of order 1 divided by steps of 1e-3 to 0.1: round-off of
# 1e-16 grows to ~1e-13
DIFFERENCE_TOL = 1e-12


def drive(block, inputs, sample_time):
    """Outputs y_k at the hits ``k sample_time`` for the input rows u_k (hold, then
    output: the simulator's order)."""
    x = block.initial_state()
    out = []
    for k, u in enumerate(np.atleast_2d(np.asarray(inputs, float).T).T):
        x = x.copy()
        x[block.n_continuous:] = block.hold(k * sample_time, x, u)
        out.append(block.output(k * sample_time, x, u))
    return np.array(out)


def test_backward_difference_by_hand():
    block = make_block("backward_difference", initial=[1.0, 0.0], sample_time=0.5)
    y = drive(block, [[1.0, 10.0], [3.0, 14.0], [2.0, 20.0]], 0.5)
    # (1 - 1)/0.5, (10 - 0)/0.5; (3 - 1)/0.5, (14 - 10)/0.5; (2 - 3)/0.5, (20 - 14)/0.5
    # (0.5 is exact in binary: the quotients are exact)
    assert y.tolist() == [[0.0, 20.0], [4.0, 8.0], [-2.0, 12.0]]


def test_backward_difference_is_lfilter_of_one_minus_z_inverse():
    rng = np.random.default_rng(5)
    u = rng.uniform(-1.0, 1.0, 50)
    block = make_block("backward_difference", sample_time=0.01)
    expected = signal.lfilter([1.0 / 0.01, -1.0 / 0.01], [1.0], u)   # u_(-1) = 0
    np.testing.assert_allclose(drive(block, u, 0.01)[:, 0], expected, rtol=0,
                               atol=DIFFERENCE_TOL)


def test_backward_difference_holds_between_hits():
    block = make_block("backward_difference", sample_time=0.2, offset=0.1)
    x = np.array([4.0, 3.0])                                    # [previous, y]
    # at a hit (the simulator calls hold at the hits only): (9 - 4) / 0.2
    assert block.hold(0.3, x, [9.0]).tolist() == [9.0, pytest.approx(25.0)]
    # between hits the output is the memory, whatever the input now; at a hit it
    # feeds through u (sim.semantics, rule 1)
    assert block.output(0.35, x, [100.0]).tolist() == [3.0]
    assert block.feedthrough_pairs() == [("y", "u")]


@pytest.mark.parametrize("params", [{"sample_time": 0.0}, {"sample_time": -1e-3},
                                    {"sample_time": 0.1, "offset": 0.1}])
def test_backward_difference_refuses_bad_sampling(params):
    with pytest.raises(ParameterError):
        make_block("backward_difference", **params)


# -- the controller's derivative input -------------------------------------------------
def test_controller_derivative_input_is_the_m_theta_ddot_d_term():
    block = make_block("computed_torque_pi", derivative="input")
    without = make_block("computed_torque_pi", feedforward=False)
    assert [s.name for s in block.inputs] == ["theta", "theta_dot", "theta_dot_cmd",
                                              "theta_ddot_d"]
    assert ("tau", "theta_ddot_d") in block.feedthrough_pairs()
    rng = np.random.default_rng(8)
    for _ in range(10):
        theta, theta_dot, cmd = rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
        integral, filt, accel = rng.uniform(-0.1, 0.1, 2), rng.uniform(-5, 5, 2), rng.uniform(-50, 50, 2)
        x = np.concatenate((integral, filt))
        u = np.concatenate((theta, theta_dot, cmd))
        difference = (block.output(0.0, x, np.concatenate((u, accel)))[:2]
                      - without.output(0.0, x, u)[:2])
        # round-off relative to torques of ~1e5 N*m (K_i ~ M W)
        np.testing.assert_allclose(difference, mass_matrix(theta, block.params) @ accel,
                                   rtol=1e-9, atol=1e-6)


def test_controller_refuses_an_unknown_derivative():
    with pytest.raises(ParameterError, match="derivative"):
        make_block("computed_torque_pi", derivative="backward")


# -- in a diagram, on every engine -----------------------------------------------------
STEP = 1e-3
OMEGA = (3.0, -2.0)                      # rad/s of the two commanded sines
TAU_F = 1e-3                             # s, the filtered derivative compared
LOOP = f"""
diagram: backward_difference_loop
blocks:
  clock: {{type: clock}}
  both: {{type: mux, sizes: [1, 1]}}
  frequency: {{type: gain, K: [[{OMEGA[0]}, 0], [0, {OMEGA[1]}]]}}
  command: {{type: math_function, function: sin, size: 2}}
  difference: {{type: backward_difference, size: 2, sample_time: {STEP}}}
  filtered: {{type: transfer_function, num: [1, 0], den: [{TAU_F}, 1]}}
  first: {{type: demux, sizes: [1, 1]}}
  controller: {{type: computed_torque_pi, derivative: input}}
  arm: {{type: two_link_arm}}
  zero: {{type: constant, value: [0, 0]}}
wires:
  - clock.y -> both.u1
  - clock.y -> both.u2
  - both.y -> frequency.u
  - frequency.y -> command.u
  - command.y -> difference.u
  - command.y -> first.u
  - first.y1 -> filtered.u
  - command.y -> controller.theta_dot_cmd
  - difference.y -> controller.theta_ddot_d
  - arm.theta -> controller.theta
  - arm.theta_dot -> controller.theta_dot
  - controller.tau -> arm.tau
  - zero.y -> arm.tau_dist
solver: {{method: ode5, step: {STEP}, stop_time: 0.2}}
log: [command.y, difference.y, filtered.y, controller.tau, controller.error, arm.theta_dot]
"""


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("differences"), LOOP))


def test_loop_engines_agree(loop):
    assert_engines_agree(loop)       # the fast-path criterion, 1e-9


def test_loop_difference_is_the_hand_computed_sequence(loop):
    result = loop["compiled"]
    t = result.time
    w = np.array(OMEGA)
    # on [t_k, t_(k+1)): (sin(w t_k) - sin(w t_(k-1))) / h, u_(-1) = 0 (sin 0 = 0 too)
    k = np.floor(t / STEP + 1e-9)
    expected = (np.sin(np.outer(k * STEP, w)) - np.sin(np.outer(np.maximum(k - 1, 0) * STEP, w))) / STEP
    np.testing.assert_allclose(result["difference.y"], expected, rtol=0, atol=1e-9)


def test_loop_difference_and_filtered_derivative_share_their_limit(loop):
    """Both tend to the exact derivative w cos(w t): the held difference lags by at most
    1.5 h (half a step of the difference, one step of holding), the filter by tau_f
    once its transient exp(-t/tau_f) has gone; so each is within w^2 (lag) of
    w cos(w t) and of the other within w^2 (1.5 h + tau_f)."""
    result = loop["compiled"]
    t = result.time
    late = t > 20 * TAU_F                # exp(-20): the filter's transient is gone
    w = OMEGA[0]
    exact = w * np.cos(w * t[late])
    difference = result["difference.y"][late, 0]
    filtered = result["filtered.y"][late].ravel()
    # lag bounds (first order in the lag) plus 1e-6 for the second-order terms
    assert np.max(np.abs(difference - exact)) <= w ** 2 * 1.5 * STEP + 1e-6
    assert np.max(np.abs(filtered - exact)) <= w ** 2 * TAU_F + 1e-6
    assert np.max(np.abs(difference - filtered)) <= w ** 2 * (1.5 * STEP + TAU_F) + 1e-6
    # at the hits the difference is the derivative half a step back, times
    # sin(w h/2) / (w h/2) = 1 - (w h)^2/24 + ...: a lag of exactly h/2, not 0
    hits = np.isclose(t[late] / STEP, np.round(t[late] / STEP), rtol=0, atol=1e-6)
    assert hits.sum() > 100
    half_back = w * np.cos(w * (t[late][hits] - STEP / 2))
    np.testing.assert_allclose(difference[hits], half_back, rtol=0,
                               atol=w * (w * STEP) ** 2 / 24 + 1e-9)
    assert np.max(np.abs(difference[hits] - exact[hits])) > 0.5 * w ** 2 * STEP / 2


def test_loop_tracks_the_command(loop):
    """The first step has no previous sample (theta_ddot_d = 0 while the command
    accelerates at w_i), so the speed error of joint i grows as e_dot = w_i - D e:
    e(h) = w_i h (1 - zeta w_c h) to first order in D h = 2 zeta w_c h = 0.089. Later
    the feedforward lags by h/2, w_i^2 h/2 <= 4.5e-3 rad/s^2, which the loop turns into
    an error of about that over D = 88.8 1/s, 5e-5 rad/s."""
    result = loop["compiled"]
    t, error = result.time, result["controller.error"]
    zeta_w = 0.707 * 2 * math.pi * 10
    # the next terms, (D h)^2/6 and W h^2/6, are ~1.3e-3 and ~0.7e-3 of the value
    np.testing.assert_allclose(error[1], np.array(OMEGA) * STEP * (1 - zeta_w * STEP),
                               rtol=3e-3)
    assert np.max(np.abs(error[t > 0.1])) < 1e-4
