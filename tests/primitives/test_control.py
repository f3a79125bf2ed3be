"""Tests of the computed-torque PI controller (paper Section 5, Eqs. 14-20).

Independent references: the gains and torque law typed from the paper, the closed-form
solution of Eq. 18 (e_ddot + D e_dot + W e = 0, underdamped), the matrix exponential of
the forced linear error equation, the transfer function of the linearised controller, and
the eigenvalues of the closed loop linearised by python-control.
"""

import math

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.arm import ARM_MODEL_PARAMS
from beltsync_assembly_line.blocks.arm_model import mass_matrix
from beltsync_assembly_line.blocks.control import ComputedTorquePI, pi_gains

TEN_HERTZ = 2.0 * math.pi * 10.0


# -- the law, typed from the paper -----------------------------------------------------
def torque_by_hand(theta, theta_dot, theta_ddot_d, error, error_integral, p):
    """Eq. 15 with Eqs. 10-13, 19-20 and the M_dot after Eq. 16 written out."""
    (w1, w2), s2, c2 = theta_dot, math.sin(theta[1]), math.cos(theta[1])
    k = p.m2 * p.a1 * p.d2
    m11 = p.m1 * p.d1 ** 2 + p.m2 * (p.a1 ** 2 + p.d2 ** 2 + 2 * p.a1 * p.d2 * c2) + p.Ic1 + p.Ic2
    m12 = p.m2 * p.d2 * (p.d2 + p.a1 * c2) + p.Ic2
    m22 = p.m2 * p.d2 ** 2 + p.Ic2
    M = np.array([[m11, m12], [m12, m22]])
    M_dot = -k * w2 * s2 * np.array([[2.0, 1.0], [1.0, 0.0]])
    coupling = p.b2 * w2 if p.friction == "paper" else 0.0
    H_rates = np.array([p.b1 * w1 + coupling - k * (2 * w1 * w2 + w2 ** 2) * s2,
                        p.b2 * w2 + k * w1 ** 2 * s2])
    D = np.diag([2 * p.zeta_c1 * p.omega_c1, 2 * p.zeta_c2 * p.omega_c2])
    W = np.diag([p.omega_c1 ** 2, p.omega_c2 ** 2])
    return M @ theta_ddot_d + H_rates + (M @ D - M_dot) @ error + M @ W @ error_integral


def random_inputs(rng):
    return (rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2),
            rng.uniform(-0.1, 0.1, 2), rng.uniform(-5, 5, 2))


def test_defaults():
    p = make_block("computed_torque_pi").params
    assert p.omega_c1 == p.omega_c2 == TEN_HERTZ
    # Table 1 prints 62.832 rad/s: 2*pi*10 rounded to 3 decimals (half a unit)
    assert abs(p.omega_c1 - 62.832) <= 0.0005
    assert p.zeta_c1 == p.zeta_c2 == 0.707
    assert p.feedforward is True and p.gain_update_period == 0.0
    arm = make_block("two_link_arm").params
    for name in ("a1", "d1", "d2", "m1", "m2", "Ic1", "Ic2", "b1", "b2", "friction"):
        assert getattr(p, name) == getattr(arm, name), name   # shareable with the arm
    np.testing.assert_array_equal(p.theta0, arm.theta0)


@pytest.mark.parametrize("overrides", [
    {}, {"friction": "physical", "b1": 0.4, "b2": 0.2, "m2": 3.0, "Ic1": 0.4,
         "omega_c2": 2 * math.pi * 7, "zeta_c2": 0.5, "derivative_time_constant": 0.01}])
def test_torque_and_error_follow_eqs_14_15_19_20(overrides):
    rng = np.random.default_rng(1)
    block = make_block("computed_torque_pi", "ctrl", **overrides)
    system = block.system()
    p = block.params
    for _ in range(20):
        theta, theta_dot, cmd, integral, filt = random_inputs(rng)
        x, u = np.concatenate((integral, filt)), np.concatenate((theta, theta_dot, cmd))
        theta_ddot_d = (cmd - filt) / p.derivative_time_constant
        expected = torque_by_hand(theta, theta_dot, theta_ddot_d, cmd - theta_dot, integral, p)
        y = block.output(0.0, x, u)
        # round-off of sums of terms up to ~1e5 N*m (K_i ~ M W ~ 1e5 N*m/rad)
        np.testing.assert_allclose(y[:2], expected, rtol=1e-11, atol=1e-8)
        np.testing.assert_array_equal(y[2:], cmd - theta_dot)
        np.testing.assert_array_equal(block.update(0.0, x, u),
                                      np.concatenate((cmd - theta_dot, theta_ddot_d)))
        np.testing.assert_array_equal(system._rhs(0.0, x, u), block.update(0.0, x, u))
        np.testing.assert_array_equal(system._out(0.0, x, u), y)


def test_feedforward_off_drops_only_the_m_theta_ddot_term():
    rng = np.random.default_rng(2)
    with_ff = make_block("computed_torque_pi")
    without = make_block("computed_torque_pi", feedforward=False)
    p = with_ff.params
    for _ in range(10):
        theta, theta_dot, cmd, integral, filt = random_inputs(rng)
        x, u = np.concatenate((integral, filt)), np.concatenate((theta, theta_dot, cmd))
        difference = with_ff.output(0.0, x, u)[:2] - without.output(0.0, x, u)[:2]
        term = mass_matrix(theta, p) @ (cmd - filt) / p.derivative_time_constant
        # round-off relative to torques of ~1e5 N*m
        np.testing.assert_allclose(difference, term, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("feedforward", [True, False])
def test_linearised_controller_has_the_transfer_function_of_eq_15(feedforward):
    """At rest (theta_dot = 0, so M_dot = 0): tau(s) = [M s/(tau_f s + 1) + M D + M W / s]
    theta_dot_cmd(s), the filtered derivative and the PI part of Eqs. 15, 19, 20."""
    block = make_block("computed_torque_pi", feedforward=feedforward, omega_c2=30.0,
                       zeta_c2=0.9, derivative_time_constant=2e-3)
    p = block.params
    theta = np.array([0.4, -2.0])
    u0 = np.concatenate((theta, np.zeros(4)))
    linear = ct.linearize(block.system(), np.zeros(4), u0)
    M = mass_matrix(theta, p)
    D = np.diag([2 * p.zeta_c1 * p.omega_c1, 2 * p.zeta_c2 * p.omega_c2])
    W = np.diag([p.omega_c1 ** 2, p.omega_c2 ** 2])
    tau_f = p.derivative_time_constant
    for omega in (1.0, 62.8, 1e3, 1e4):
        s = 1j * omega
        expected = M @ D + M @ W / s
        if feedforward:
            expected = expected + M * s / (tau_f * s + 1)
        response = linear(s)[0:2, 4:6]
        # the controller is linear in (int e, z, theta_dot_cmd) at fixed theta: the forward
        # difference (step 1e-6) is exact up to round-off ~ eps * |tau| / 1e-6 ~ 1e-5 N*m
        # against gains >= ~10: 1e-6 relative leaves room
        np.testing.assert_allclose(response, expected, rtol=1e-6, atol=1e-6)


# -- closed loop on the exact arm --------------------------------------------------------
def closed_loop_rhs(arm, ctrl, command):
    """Arm + controller as plain functions; y = [arm states, controller states]."""
    n_arm = arm.n_states

    def rhs(t, y):
        x_arm, x_ctrl = y[:n_arm], y[n_arm:]
        u_ctrl = np.concatenate((x_arm[:4], command(t)))
        tau = ctrl.output(t, x_ctrl, u_ctrl)[:2]
        return np.concatenate((arm.update(t, x_arm, np.concatenate((tau, np.zeros(2)))),
                               ctrl.update(t, x_ctrl, u_ctrl)))
    return rhs


def simulate_errors(arm, ctrl, command, t_end=0.15):
    times = np.linspace(0.0, t_end, 76)
    y0 = np.concatenate((arm.initial_state(), ctrl.initial_state()))
    solution = solve_ivp(closed_loop_rhs(arm, ctrl, command), (0.0, t_end), y0,
                         method="DOP853", rtol=1e-11, atol=1e-12, t_eval=times)
    assert solution.success
    errors = np.array([command(t) - y[2:4] for t, y in zip(solution.t, solution.y.T)])
    return times, errors, solution.y


def eq_18_solution(times, e0, omega_c, zeta_c):
    """Underdamped e_ddot + 2 zeta w e_dot + w^2 e = 0 with e(0) = e0 and, from
    M e_dot + K_p e + K_i int(e) = 0 at int(e)(0) = 0, e_dot(0) = -2 zeta w e0."""
    omega_d = omega_c * math.sqrt(1.0 - zeta_c ** 2)
    return e0 * np.exp(-zeta_c * omega_c * times) * (
        np.cos(omega_d * times) - zeta_c * omega_c / omega_d * np.sin(omega_d * times))


# Model variants: Table 1; heavy friction with the physical form in both arm and controller.
ARM_VARIANTS = [{}, {"friction": "physical", "b1": 0.5, "b2": 0.5, "m2": 4.0, "Ic2": 0.3}]


@pytest.mark.parametrize("model", ARM_VARIANTS)
@pytest.mark.parametrize("feedforward", [False, True])
def test_speed_error_follows_eq_18_for_a_joint_1_step(model, feedforward):
    """theta2 at rest throughout, so M_dot = 0 and Eq. 18 holds exactly."""
    command_value = np.array([3.0, 0.0])
    arm = make_block("two_link_arm", theta_dot0=[0.5, 0.0], **model)
    # with feedforward the filter starts at rest on the constant command: theta_ddot_d = 0
    ctrl = make_block("computed_torque_pi", feedforward=feedforward, omega_c2=40.0,
                      command_filter0=command_value, **model)
    times, errors, states = simulate_errors(arm, ctrl, lambda t: command_value)
    p = ctrl.params
    expected = eq_18_solution(times, 2.5, p.omega_c1, p.zeta_c1)
    # solver rtol 1e-11 on states of O(1-10): ~1e-10 rad/s; 1e-8 is 4e-9 of e(0) = 2.5
    np.testing.assert_allclose(errors[:, 0], expected, rtol=0, atol=1e-8)
    np.testing.assert_allclose(errors[:, 1], 0.0, rtol=0, atol=1e-8)
    assert np.ptp(states[1]) < 1e-9   # theta2 never moves (solver round-off)
    assert abs(errors[-1, 0]) < 1e-2 * 2.5   # and the error has decayed (6.7 time constants)


@pytest.mark.parametrize("model", ARM_VARIANTS)
def test_speed_error_with_filtered_feedforward_on_a_ramp(model):
    """A ramp command c + r t on joint 1, filter at rest on c: the filter gives
    theta_ddot_d = r (1 - exp(-t/tau_f)), so Eq. 9 + Eq. 15 leave
    e_ddot + D e_dot + W e = (d/dt) r exp(-t/tau_f) per joint, i.e. in eps = int(e):
    eps_ddot + D eps_dot + W eps = r exp(-t/tau_f), solved by a matrix exponential."""
    c, r = 3.0, 40.0
    arm = make_block("two_link_arm", theta_dot0=[0.5, 0.0], **model)
    ctrl = make_block("computed_torque_pi", derivative_time_constant=0.01,
                      command_filter0=[c, 0.0], **model)
    p = ctrl.params
    times, errors, _ = simulate_errors(arm, ctrl, lambda t: np.array([c + r * t, 0.0]))
    tau_f, w, z = p.derivative_time_constant, p.omega_c1, p.zeta_c1
    A = np.array([[0.0, 1.0, 0.0], [-w ** 2, -2 * z * w, 1.0], [0.0, 0.0, -1.0 / tau_f]])
    X0 = np.array([0.0, c - 0.5, r])   # [int(e), e, forcing]
    expected = np.array([(expm(A * t) @ X0)[1] for t in times])
    # as in the step test; the forcing term peaks at r = 40 rad/s^2
    np.testing.assert_allclose(errors[:, 0], expected, rtol=0, atol=1e-8)
    np.testing.assert_allclose(errors[:, 1], 0.0, rtol=0, atol=1e-8)
    # the filter's lag is visible: without it the error would decay like the step case
    assert np.max(np.abs(expected - eq_18_solution(times, c - 0.5, w, z))) > 0.1


def test_eq_18_deviation_is_second_order_when_both_joints_move():
    """With theta2 moving, M_dot != 0 and the exact law is
    e_dot + (D - M^-1 M_dot) e + W int(e) = 0: Eq. 18 is off by a term ~ theta2_dot * e,
    of second order in the speeds. Halving the error amplitude must quarter the deviation."""
    deviations = []
    for amplitude in (0.05, 0.1):
        command_value = amplitude * np.array([1.0, -1.0])
        arm = make_block("two_link_arm")
        ctrl = make_block("computed_torque_pi", omega_c2=40.0, zeta_c2=0.9,
                          command_filter0=command_value)
        p = ctrl.params
        times, errors, _ = simulate_errors(arm, ctrl, lambda t: command_value)
        expected = np.column_stack((
            eq_18_solution(times, amplitude, p.omega_c1, p.zeta_c1),
            eq_18_solution(times, -amplitude, p.omega_c2, p.zeta_c2)))
        deviation = np.max(np.abs(errors - expected))
        # small against the error itself (Eq. 18 is a good model) ...
        assert deviation < 1e-2 * amplitude
        # ... and far above the solver's ~1e-11 rad/s, so the ratio below is meaningful
        assert deviation > 1e-8
        deviations.append(deviation)
    # quadratic: ratio 4 up to the next order, a relative O(amplitude * |M^-1 M_dot| / D)
    # ~ 1e-3 here; 2 % leaves room, while a first-order deviation would give 2
    assert deviations[1] / deviations[0] == pytest.approx(4.0, rel=0.02)


def closed_loop_system(**ctrl_params):
    arm = make_block("two_link_arm", "arm").system()
    ctrl = make_block("computed_torque_pi", "ctrl", **ctrl_params).system()
    return ct.interconnect(
        [arm, ctrl], inputs=["theta_dot_cmd[0]", "theta_dot_cmd[1]", "tau_dist[0]",
                             "tau_dist[1]"],
        outputs=["error[0]", "error[1]"], ignore_outputs=["theta_ddot[0]", "theta_ddot[1]"])


def test_interconnect_equals_plain_closed_loop():
    rng = np.random.default_rng(3)
    arm, ctrl = make_block("two_link_arm", "arm"), make_block("computed_torque_pi", "ctrl")
    loop = closed_loop_system()
    for _ in range(5):
        y, cmd = rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 2)
        plain = closed_loop_rhs(arm, ctrl, lambda t: cmd)(0.0, y)
        np.testing.assert_allclose(loop._rhs(0.0, y, np.concatenate((cmd, np.zeros(2)))), plain,
                                   rtol=1e-14, atol=1e-9)   # same arithmetic, round-off


@pytest.mark.parametrize("joint_2", [(TEN_HERTZ, 0.707), (2 * math.pi * 7, 0.5)])
def test_closed_loop_poles_at_rest(joint_2):
    omega_c2, zeta_c2 = joint_2
    loop = closed_loop_system(omega_c2=omega_c2, zeta_c2=zeta_c2)
    x0 = np.concatenate((make_block("two_link_arm").initial_state(), np.zeros(4)))
    eigenvalues = np.linalg.eigvals(ct.linearize(loop, x0, np.zeros(4)).A)
    design = []
    for omega_c, zeta_c in ((TEN_HERTZ, 0.707), joint_2):
        design += [omega_c * (-zeta_c + sign * 1j * math.sqrt(1 - zeta_c ** 2))
                   for sign in (1, -1)]
    for pole in design:
        # forward-difference linearisation (step 1e-6) of terms quadratic in theta_dot at
        # rest errs by ~1e-6 * m2 a1 d2 / M ~ 1e-6 1/s on A, so the (semisimple) poles move
        # by ~1e-8 relative; 0.1 % still catches any wrong gain (a missing M or factor 2)
        assert np.min(np.abs(eigenvalues - pole)) <= 1e-3 * abs(pole)
    # the rest: the command filter at -1/tau_f twice and the joint angles' integrators at 0
    distance = np.array([min(abs(v - q) for q in design) for v in eigenvalues])
    others = eigenvalues[np.argsort(distance)[len(design):]]
    # same finite-difference error, relative to 1000 1/s (and absolute at 0)
    np.testing.assert_allclose(np.sort(others.real), [-1000, -1000, 0, 0], atol=1e-3)
    np.testing.assert_allclose(others.imag, 0.0, atol=1e-3)


# -- gain updates at instants -----------------------------------------------------------
def test_continuous_gains_have_no_held_states():
    block = make_block("computed_torque_pi")
    assert block.n_held == 0 and block.sample_period == 0.0 and block.n_states == 4
    assert block.hold(0.0, np.zeros(4), np.ones(6)).size == 0


def test_held_states_change_only_at_hold():
    rng = np.random.default_rng(4)
    block = make_block("computed_torque_pi", "ctrl", gain_update_period=0.01)
    system = block.system()
    assert block.n_held == 4 and block.sample_period == 0.01
    assert block.labels("states")[4:] == ["theta_held[0]", "theta_held[1]",
                                          "theta_dot_held[0]", "theta_dot_held[1]"]
    p = block.params
    # before the first hit: the arm's start posture at rest
    np.testing.assert_array_equal(block.initial_state()[4:],
                                  np.concatenate((p.theta0, [0.0, 0.0])))
    for _ in range(10):
        x, u = rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 6)
        np.testing.assert_array_equal(block.update(0.0, x, u)[4:], 0.0)
        np.testing.assert_array_equal(system._rhs(0.0, x, u), block.update(0.0, x, u))
        np.testing.assert_array_equal(system._out(0.0, x, u), block.output(0.0, x, u))
        np.testing.assert_array_equal(block.hold(0.0, x, u), u[:4])

    # integrated between hits (any ODE solver): the held values stay exactly put
    def rhs(t, x):
        u = np.array([math.sin(t), -1.0, 2.0 * t, 0.5, 1.0, -t])
        return block.update(t, x, u)
    x0 = np.concatenate((np.zeros(4), [0.3, -2.0, 1.5, -0.5]))
    solution = solve_ivp(rhs, (0.0, 0.01), x0, method="DOP853")
    np.testing.assert_array_equal(solution.y[4:, -1], x0[4:])
    assert np.any(solution.y[:4, -1] != 0.0)


def test_held_gains_use_held_values_and_keep_computed_torque_terms_continuous():
    rng = np.random.default_rng(5)
    held = make_block("computed_torque_pi", gain_update_period=0.02, b1=0.3)
    continuous = make_block("computed_torque_pi", b1=0.3)
    p = held.params
    for _ in range(10):
        theta, theta_dot, cmd, integral, filt = random_inputs(rng)
        u = np.concatenate((theta, theta_dot, cmd))
        x_c = np.concatenate((integral, filt))
        # held values equal to the measured ones: the continuous law (bitwise)
        x_h = np.concatenate((x_c, theta, theta_dot))
        np.testing.assert_array_equal(held.output(0.0, x_h, u), continuous.output(0.0, x_c, u))
        # other held values: only K_p e + K_i int(e) changes, by the gains' difference
        theta_h, theta_dot_h = rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
        x_h = np.concatenate((x_c, theta_h, theta_dot_h))
        error = cmd - theta_dot
        K_p, K_i = pi_gains(theta, theta_dot, p)
        K_p_h, K_i_h = pi_gains(theta_h, theta_dot_h, p)
        expected = (continuous.output(0.0, x_c, u)[:2]
                    + (K_p_h - K_p) @ error + (K_i_h - K_i) @ integral)
        # round-off relative to torques of ~1e5 N*m
        np.testing.assert_allclose(held.output(0.0, x_h, u)[:2], expected, rtol=1e-10,
                                   atol=1e-6)
        # with no error and no integral the held values do not matter at all: M theta_ddot_d
        # and H theta_dot use the measured theta, theta_dot
        u0 = np.concatenate((theta, cmd, cmd))   # theta_dot == theta_dot_cmd: e = 0
        x0 = np.concatenate((np.zeros(2), filt, theta_h, theta_dot_h))
        np.testing.assert_array_equal(held.output(0.0, x0, u0),
                                      continuous.output(0.0, x0[:4], u0))


# -- parameters ----------------------------------------------------------------------
@pytest.mark.parametrize("name, value", [
    ("omega_c1", 0.0), ("omega_c2", -62.8), ("zeta_c1", 0.0), ("zeta_c2", -0.7),
    ("derivative_time_constant", 0.0), ("gain_update_period", -0.01), ("m2", 0.0),
    ("Ic1", -1.0), ("d2", 0.0), ("a1", -1.25), ("b2", -0.001)])
def test_bad_parameters_raise_naming_block_parameter_and_value(name, value):
    with pytest.raises(ParameterError) as info:
        make_block("computed_torque_pi", "pi_ctrl", **{name: value})
    message = str(info.value)
    assert "'pi_ctrl'" in message and f"'{name}'" in message and f"{value}" in message


def test_bad_choice_and_flag_raise():
    with pytest.raises(ParameterError, match="'friction'"):
        make_block("computed_torque_pi", friction="viscous")
    with pytest.raises(ParameterError, match="'feedforward'"):
        make_block("computed_torque_pi", feedforward="yes")


def test_shared_parameter_declarations_are_the_arms():
    declared = {par.name: par for par in ComputedTorquePI.params}
    for name in ("a1", "d1", "d2", "m1", "m2", "Ic1", "Ic2", "b1", "b2", "friction",
                 "theta0", "theta_dot0"):
        assert declared[name] is ARM_MODEL_PARAMS[name]
