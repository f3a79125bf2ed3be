"""Tests of the LHG guidance (Eqs. 26-28) and start-up ramp (Section 9) blocks.

References: the collision triangle (intercept time from |r0 + v_S T| = v_P T, a
quadratic that does not use the arcsine law), a solve_ivp integration of a pursuer
steered by the block, forward kinematics Eqs. 2-3 re-implemented here (finite
differences give J_P), numpy's SVD and linear solve, and hand values of the ramp.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.guidance import damped_inverse_solve, lhg_heading

A1 = A2 = 1.25                                   # Table 1
START_THETA = (math.radians(-61.430), math.radians(-147.140))   # docs/paper.md, tip (-0.5, -0.5)


def tip_position(theta, a1=A1, a2=A2):
    """Eqs. 2-3."""
    return np.array([a1 * math.cos(theta[0]) + a2 * math.cos(theta[0] + theta[1]),
                     a1 * math.sin(theta[0]) + a2 * math.sin(theta[0] + theta[1])])


def jacobian_by_differences(theta, h=1e-6):
    """J_P by central differences of Eqs. 2-3."""
    columns = []
    for k in range(2):
        step = np.zeros(2)
        step[k] = h
        columns.append((tip_position(np.add(theta, step)) - tip_position(np.subtract(theta, step)))
                       / (2 * h))
    return np.column_stack(columns)


def guidance_inputs(los, gamma_b, v_S, v_P, theta=START_THETA):
    return np.array([los, gamma_b, v_S, v_P, theta[0], theta[1]], dtype=float)


def intercept_time(r0, v_S, v_P):
    """Smallest positive T with |r0 + v_S T| = v_P T (collision triangle)."""
    a = v_S @ v_S - v_P ** 2
    b = 2.0 * (r0 @ v_S)
    c = r0 @ r0
    # equal speeds: a is round-off (~1e-16 m^2/s^2) and the equation is linear
    roots = np.roots([a, b, c]) if abs(a) > 1e-14 else np.array([-c / b])
    # complex pairs would mean no intercept; round-off leaves |imag| ~ 1e-16 at most
    positive = [root.real for root in np.atleast_1d(roots)
                if abs(root.imag) < 1e-12 and root.real > 0]
    return min(positive)


# -- the collision triangle -------------------------------------------------------------
COLLISION_CASES = [
    # p_P0, p_S0 (m), slot speed (m/s), slot heading (rad), tip speed (m/s)
    ((-0.5, -0.5), (1.5, -0.5), 0.5, math.pi / 2, 1.0),    # configuration 1 at start
    ((0.0, 0.0), (1.0, 1.0), 2.0, -2.0, 1.5),              # faster slot coming closer
    ((0.3, 0.2), (-1.0, -0.8), 0.7, 2.5, 1.2),             # slot down-left, moving away
    ((1.0, 0.5), (0.2, 1.4), 1.0, -0.3, 1.0),              # equal speeds
]


@pytest.mark.parametrize("p_P0, p_S0, v_S, gamma_b, v_P", COLLISION_CASES)
def test_law_keeps_the_line_of_sight_fixed_and_meets_at_the_intercept(p_P0, p_S0, v_S,
                                                                      gamma_b, v_P):
    guidance = make_block("lhg_guidance")
    p_P0, p_S0 = np.array(p_P0), np.array(p_S0)
    v_S_vec = v_S * np.array([math.cos(gamma_b), math.sin(gamma_b)])
    T = intercept_time(p_S0 - p_P0, v_S_vec, v_P)
    intercept = p_S0 + v_S_vec * T

    def slot(t):
        return p_S0 + v_S_vec * t

    def los_angle(t, p_P):
        r = slot(t) - p_P
        return math.atan2(r[1], r[0])

    def rhs(t, p_P):
        y = guidance.output(t, [], guidance_inputs(los_angle(t, p_P), gamma_b, v_S, v_P))
        assert y[5] == 0.0                       # a collision course exists throughout
        return y[1:3]                            # the tip flies the commanded velocity

    end = 0.99 * T                               # the LOS is undefined at the intercept
    solution = solve_ivp(rhs, (0.0, end), p_P0, method="DOP853", rtol=1e-12, atol=1e-12,
                         dense_output=True)
    assert solution.success
    los0 = los_angle(0.0, p_P0)
    for t in np.linspace(0.0, end, 41):
        # position error of the integration <= ~1e-11 m, range >= 0.01 R0 >= 0.01 m:
        # LOS angle error <= 1e-9 rad
        assert los_angle(t, solution.sol(t)) == pytest.approx(los0, abs=1e-9)
    # on the collision triangle the tip flies straight to the intercept point I
    expected = p_P0 + (end / T) * (intercept - p_P0)
    np.testing.assert_allclose(solution.sol(end), expected, atol=1e-10)  # rtol/atol 1e-12
    # the extrapolated straight path reaches I at T (the slot is there at T by definition)
    velocity = guidance.output(0.0, [], guidance_inputs(los0, gamma_b, v_S, v_P))[1:3]
    np.testing.assert_allclose(p_P0 + velocity * T, intercept, atol=1e-12)  # ulps of O(1)


def test_heading_is_the_arcsine_law_and_speed_is_kept():
    guidance = make_block("lhg_guidance")
    for los, gamma_b, v_S, v_P in [(0.3, 1.2, 0.5, 1.0), (-2.9, 0.4, 2.0, 2.5),
                                   (3.0, -3.0, 1.0, 1.0)]:
        y = guidance.output(0.0, [], guidance_inputs(los, gamma_b, v_S, v_P))
        expected = los + math.asin(v_S / v_P * math.sin(gamma_b - los))
        assert math.remainder(y[0] - expected, 2 * math.pi) == pytest.approx(0.0, abs=1e-15 * 8)
        assert -math.pi < y[0] <= math.pi
        assert math.hypot(y[1], y[2]) == pytest.approx(v_P, rel=1e-15 * 4)   # Eq. 27
        assert y[5] == 0.0


# -- no solution ------------------------------------------------------------------------
@pytest.mark.parametrize("gamma_b, side", [(math.pi / 2, 1.0), (-math.pi / 2, -1.0)])
def test_no_solution_sets_the_flag_and_clips_or_pursues(gamma_b, side):
    los, v_S, v_P = 0.4, 2.0, 1.0                # slot twice as fast across the LOS
    u = guidance_inputs(los, los + gamma_b, v_S, v_P)
    clip = make_block("lhg_guidance").output(0.0, [], u)
    pursuit = make_block("lhg_guidance", no_solution="pursuit").output(0.0, [], u)
    assert clip[5] == 1.0 and pursuit[5] == 1.0
    assert clip[0] == pytest.approx(los + side * math.pi / 2, abs=1e-15 * 4)  # ulps
    assert pursuit[0] == pytest.approx(los, abs=0.0)
    for y in (clip, pursuit):
        np.testing.assert_allclose(y[1:3], v_P * np.array([math.cos(y[0]), math.sin(y[0])]),
                                   atol=0.0)
        assert np.all(np.isfinite(y))


def test_clipped_heading_minimises_the_line_of_sight_rate():
    los, gamma_b, v_S, v_P = -1.0, 0.9, 1.7, 0.6
    heading, flag = lhg_heading(los, gamma_b, v_S, v_P, "clip")
    assert flag == 1.0

    def cross_rate(gamma):                        # R * d(lambda)/dt, Eq. 25 differentiated
        return v_S * math.sin(gamma_b - los) - v_P * math.sin(gamma - los)

    best = abs(cross_rate(heading))
    for gamma in np.linspace(-math.pi, math.pi, 7201):
        assert abs(cross_rate(gamma)) >= best - 1e-15      # round-off of O(1) terms


def test_clip_is_continuous_where_the_solution_is_lost():
    los, v_P = 0.2, 1.0
    gamma_b = los + math.pi / 2                  # slot moving straight across the LOS
    at_edge, flag = lhg_heading(los, gamma_b, 1.0, v_P)          # argument exactly 1
    assert flag == 0.0
    assert at_edge == pytest.approx(los + math.pi / 2, abs=1e-15 * 4)
    beyond, flag = lhg_heading(los, gamma_b, 1.0 + 1e-12, v_P)
    assert flag == 1.0 and beyond == pytest.approx(at_edge, abs=1e-15 * 4)
    below, flag = lhg_heading(los, gamma_b, 1.0 - 1e-12, v_P)
    # asin(1 - e) = pi/2 - sqrt(2 e) + O(e^1.5): 1.41e-6 rad below the edge
    assert flag == 0.0 and at_edge - below == pytest.approx(math.sqrt(2e-12), rel=1e-3)


@pytest.mark.parametrize("v_P", [0.0, -0.5])
@pytest.mark.parametrize("choice", ["clip", "pursuit"])
def test_zero_tip_speed_is_no_solution_without_nan(v_P, choice):
    guidance = make_block("lhg_guidance", no_solution=choice)
    for v_S in [0.0, 0.5]:
        y = guidance.output(0.0, [], guidance_inputs(0.7, 1.9, v_S, v_P))
        assert np.all(np.isfinite(y))
        assert y[5] == 1.0
        np.testing.assert_array_equal(y[1:5], [0.0, 0.0, 0.0, 0.0])


# -- joint speed commands (Eq. 28) ------------------------------------------------------
POSTURES = [START_THETA, (math.radians(-90.0), math.radians(-126.870)),
            (0.3, -0.5), (2.0, -2.8), (-1.0, 1.1)]


@pytest.mark.parametrize("theta", POSTURES)
def test_joint_speed_command_gives_the_commanded_tip_velocity(theta):
    guidance = make_block("lhg_guidance")
    y = guidance.output(0.0, [], guidance_inputs(0.3, 1.4, 0.8, 1.7, theta))
    velocity_cmd, theta_dot_cmd = y[1:3], y[3:5]
    J = jacobian_by_differences(theta)
    # central differences of Eqs. 2-3, h = 1e-6: truncation h^2/6 * 2.5 m ~ 4e-13,
    # round-off eps * 2.5 / h ~ 6e-10 per entry, times |theta_dot| <= 10 rad/s here
    np.testing.assert_allclose(J @ theta_dot_cmd, velocity_cmd, atol=1e-8)
    sigma_min = np.linalg.svd(J, compute_uv=False)[-1]
    exact = np.linalg.solve(J, velocity_cmd)
    # damping changes the solution by mu^2 / sigma_min^2 relative (mu = 1e-6 m), and
    # the solve itself by cond(J) * eps; the FD J's own error is 1e-9
    bound = (1e-12 / sigma_min ** 2 + 1e-9 / sigma_min) * np.linalg.norm(exact)
    np.testing.assert_allclose(theta_dot_cmd, exact, atol=bound)


@pytest.mark.parametrize("theta2", [0.0, math.pi, 1e-9, -1e-9, math.pi - 1e-10])
def test_singular_postures_give_finite_bounded_commands(theta2):
    mu = 1e-6
    theta = (0.4, theta2)
    v = np.array([0.6, -0.8])                    # |v| = 1 m/s
    guidance = make_block("lhg_guidance", singular_tolerance=mu)
    heading = math.atan2(v[1], v[0])
    los = heading                                 # slot at rest: the law heads along the LOS
    y = guidance.output(0.0, [], guidance_inputs(los, 0.0, 0.0, 1.0, theta))
    np.testing.assert_allclose(y[1:3], v, atol=1e-15 * 4)
    theta_dot = y[3:5]
    assert np.all(np.isfinite(theta_dot))
    # damped least squares: |theta_dot| <= |v| / (2 mu), a 1e-12 relative margin
    assert np.linalg.norm(theta_dot) <= 1.0 / (2 * mu) * (1 + 1e-12)
    # along the direction J can still move the tip, the velocity is reproduced
    # (to a relative mu^2 / sigma_max^2 ~ 1e-13); across it, nothing more than v has
    J = jacobian_by_differences(theta)
    u_max = np.linalg.svd(J)[0][:, 0]
    achieved = J @ theta_dot
    # FD Jacobian entries err by ~1e-9 and |theta_dot| can reach 5e5 rad/s near the
    # singularity: the realisable part is checked with J's own singular direction
    assert achieved @ u_max == pytest.approx(v @ u_max, abs=1e-9 * np.linalg.norm(theta_dot)
                                             + 1e-12)


def test_damped_solve_at_exact_singularity_drops_only_the_unreachable_part():
    class Arm:
        a1 = A1
        a2 = A2
    theta = (0.4, 0.0)                            # stretched: the tip can only move across
    radial = np.array([math.cos(0.4), math.sin(0.4)])
    across = np.array([-math.sin(0.4), math.cos(0.4)])
    v = 0.3 * radial + 0.5 * across
    theta_dot = damped_inverse_solve(theta, v, Arm, 1e-6)
    J = np.array([[-2.5 * math.sin(0.4), -1.25 * math.sin(0.4)],   # Eq. 5 at theta2 = 0
                  [2.5 * math.cos(0.4), 1.25 * math.cos(0.4)]])
    achieved = J @ theta_dot
    # sigma_max^2 = |J|_F^2 = 7.8 m^2: the across part is kept to 1e-12/7.8 relative
    assert achieved @ across == pytest.approx(0.5, rel=1e-12)
    assert achieved @ radial == pytest.approx(0.0, abs=1e-15 * 4)   # ulps
    # minimum norm: theta_dot lies in the row space of J, along (2, 1)
    assert theta_dot[0] == pytest.approx(2 * theta_dot[1], rel=1e-14)


# -- start-up ramp ----------------------------------------------------------------------
def test_ramp_values_before_at_and_after_ramp_time():
    ramp = make_block("startup_ramp", ramp_time=0.1, v_Pe=1.3)
    u = np.array([0.45, 4.0, -2.0])               # measured tip speed, guidance command
    np.testing.assert_array_equal(ramp.output(-0.01, [], u), [1.3, 0.0, 0.0])
    np.testing.assert_array_equal(ramp.output(0.0, [], u), [1.3, 0.0, 0.0])
    # t / ramp_time in floating point: 1 ulp
    np.testing.assert_allclose(ramp.output(0.025, [], u), [1.3, 1.0, -0.5], rtol=1e-15 * 2)
    np.testing.assert_allclose(ramp.output(0.075, [], u), [1.3, 3.0, -1.5], rtol=1e-15 * 2)
    np.testing.assert_array_equal(ramp.output(0.1, [], u), [0.45, 4.0, -2.0])
    np.testing.assert_array_equal(ramp.output(0.7, [], u), [0.45, 4.0, -2.0])


def test_handover_is_continuous_when_the_tip_reaches_v_Pe():
    ramp = make_block("startup_ramp", ramp_time=0.1, v_Pe=1.3)
    u = np.array([1.3, 4.0, -2.0])
    before = ramp.output(0.1 * (1 - 1e-12), [], u)
    after = ramp.output(0.1, [], u)
    assert before[0] == after[0]
    # the ramp fraction is 1 - 1e-12 just before the handover
    np.testing.assert_allclose(before[1:], after[1:], rtol=2e-12)


def test_ramp_ends_at_the_speeds_that_give_v_Pe():
    v_Pe = 1.3
    guidance = make_block("lhg_guidance")
    ramp = make_block("startup_ramp", v_Pe=v_Pe)
    law_speed = ramp.output(0.0, [], [0.0, 0.0, 0.0])[0]    # arm at rest
    y = guidance.output(0.0, [], guidance_inputs(0.0, math.pi / 2, 0.5, law_speed))
    command = ramp.output(0.1 * (1 - 1e-12), [], [0.0, y[3], y[4]])[1:]
    speed = np.linalg.norm(jacobian_by_differences(START_THETA) @ command)
    # FD Jacobian (1e-9 relative) and the ramp fraction 1 - 1e-12
    assert speed == pytest.approx(v_Pe, rel=1e-8)


# -- feedthrough and python-control -----------------------------------------------------
@pytest.mark.parametrize("block, u", [
    (make_block("lhg_guidance"), guidance_inputs(0.3, 1.4, 0.8, 1.7)),
    (make_block("startup_ramp"), np.array([0.9, 2.0, -1.0])),
])
def test_outputs_do_not_depend_on_inputs_outside_their_feedthrough(block, u):
    for t in [0.05, 0.5]:
        y = block.output(t, [], u)
        for output in block.outputs:
            out = block.output_slice(output.name)
            for signal in block.inputs:
                if signal.name not in output.feedthrough:
                    changed = u.copy()
                    changed[block.input_slice(signal.name)] += 0.37
                    np.testing.assert_array_equal(block.output(t, [], changed)[out], y[out])


def lhg_by_hand(los, gamma_b, v_S, v_P, theta):
    """Eqs. 26-28 written out: the arcsine heading, the velocity along it, and the joint
    speeds that the finite-difference Jacobian maps onto that velocity."""
    heading = los + math.asin(v_S / v_P * math.sin(gamma_b - los))           # Eq. 26
    velocity = np.array([v_P * math.cos(heading), v_P * math.sin(heading)])  # Eq. 27
    speeds = np.linalg.solve(jacobian_by_differences(theta), velocity)       # Eq. 28
    return np.concatenate(([heading], velocity, speeds, [0.0]))


@pytest.mark.parametrize("case", [(0.3, 1.4, 0.8, 1.7), (0.0, math.pi / 2, 3.0, 1.0 + 3.0),
                                  (-1.0, 0.2, 0.5, 1.2)])
def test_guidance_system_gives_eqs_26_to_28(case):
    block = make_block("lhg_guidance", "lhg")
    system = block.system()
    assert system.input_labels == block.labels("inputs")
    assert system.output_labels == ["heading_cmd", "velocity_cmd[0]", "velocity_cmd[1]",
                                    "theta_dot_cmd[0]", "theta_dot_cmd[1]", "no_solution"]
    y = system.output(0.0, np.zeros(0), guidance_inputs(*case))
    # the heading and velocity: a few ulps of O(1) numbers; the joint speeds: the
    # finite-difference Jacobian's error of ~1e-9 (h = 1e-6) times cond(J) ~ 10
    np.testing.assert_allclose(y[:3], lhg_by_hand(*case, START_THETA)[:3], atol=1e-14)
    np.testing.assert_allclose(y[3:], lhg_by_hand(*case, START_THETA)[3:], atol=1e-7)


def test_ramp_system_gives_the_ramped_commands():
    # ramp_time 0.1 s, v_Pe 1.0 m/s (defaults); inputs tip speed 0.9, command (2, -1)
    system = make_block("startup_ramp", "ramp").system()
    u = np.array([0.9, 2.0, -1.0])
    expected = {0.0: (1.0, 0.0, 0.0), 0.04: (1.0, 0.8, -0.4), 0.1: (0.9, 2.0, -1.0),
                0.3: (0.9, 2.0, -1.0)}
    for t, values in expected.items():
        # t / ramp_time times the command: one rounding
        np.testing.assert_allclose(system.output(t, np.zeros(0), u), values, rtol=1e-15,
                                   atol=1e-15)


@pytest.mark.parametrize("type_name, params, name, value", [
    ("lhg_guidance", {"a1": 0.0}, "a1", "0.0"),
    ("lhg_guidance", {"a2": -1.25}, "a2", "-1.25"),
    ("lhg_guidance", {"singular_tolerance": 0.0}, "singular_tolerance", "0.0"),
    ("lhg_guidance", {"no_solution": "bogus"}, "no_solution", "bogus"),
    ("startup_ramp", {"ramp_time": 0.0}, "ramp_time", "0.0"),
    ("startup_ramp", {"ramp_time": -0.1}, "ramp_time", "-0.1"),
    ("startup_ramp", {"v_Pe": 0.0}, "v_Pe", "0.0"),
    ("startup_ramp", {"v_Pe": -1.0}, "v_Pe", "-1.0"),
])
def test_bad_parameters_raise_parameter_error(type_name, params, name, value):
    with pytest.raises(ParameterError) as error:
        make_block(type_name, "under_test", params)
    message = str(error.value)
    assert "under_test" in message and repr(name) in message and value in message
