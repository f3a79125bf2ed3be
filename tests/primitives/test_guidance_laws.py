"""Pure pursuit, proportional navigation and the soft catch against closed-form cases.

Each law is flown on a point tip whose velocity is exactly the law's velocity command
(``dp_P/dt = v_cmd``, RK4), against a stationary slot or a slot on a straight line, and
compared with the engagement's analytic solution (derived in each test). The joint
speed command is checked separately against the tip Jacobian (Eq. 5).
"""

import math

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync_assembly_line.blocks.arm_model import tip_jacobian
from beltsync.primitives.base import make_block
from beltsync_assembly_line.blocks.engagement import engagement
from beltsync_assembly_line.blocks.guidance_laws import braking_profile, lhg_closing_speed

A = 1.25                       # m, link lengths of Table 1
THETA = np.array([0.3, -1.2])  # rad, a posture far from the singularities


def law_inputs(law, p_P, v_P_vec, p_S, v_S, tip_speed):
    """The inputs of `law` (a block) for a tip at p_P and a slot at p_S moving at v_S."""
    range_, los, _, los_rate = engagement(p_P, v_P_vec, p_S, v_S)
    speed_S = math.hypot(*v_S)
    heading_S = math.atan2(v_S[1], v_S[0])
    values = {"los_angle": [los], "los_rate": [los_rate], "slot_heading": [heading_S],
              "slot_speed": [speed_S], "tip_speed": [tip_speed], "range": [range_],
              "theta": THETA}
    return np.concatenate([values[s.name] for s in law.inputs])


def fly(law, p_P0, p_S0, v_S, tip_speed, stop_range, t_end, h=1e-4):
    """Integrate ``dp_P/dt = v_cmd`` (and the law's own states) with RK4 until the range
    falls below `stop_range` or `t_end`; returns times, tip positions, law states and
    the last velocity command."""
    v_S = np.asarray(v_S, float)

    def rates(t, z):
        p_P, x = z[:2], z[2:]
        p_S = p_S0 + v_S * t
        # the tip velocity itself enters only the LOS rate; use the command's own
        # value by a fixed-point pass (the command does not depend on the LOS rate
        # except through PN's state derivative)
        y = law.output(t, x, law_inputs(law, p_P, np.zeros(2), p_S, v_S, tip_speed))
        v_cmd = y[1:3]
        u = law_inputs(law, p_P, v_cmd, p_S, v_S, tip_speed)
        dx = law.update(t, x, u) if law.n_states else np.zeros(0)
        return np.concatenate([v_cmd, dx]), y

    z = np.concatenate([p_P0, law.initial_state()])
    times, path, states = [0.0], [z[:2].copy()], [z[2:].copy()]
    t = 0.0
    while t < t_end:
        if np.hypot(*(p_S0 + v_S * t - z[:2])) < stop_range:
            break
        k1, _ = rates(t, z)
        k2, _ = rates(t + h / 2, z + h / 2 * k1)
        k3, _ = rates(t + h / 2, z + h / 2 * k2)
        k4, _ = rates(t + h, z + h * k3)
        z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
        times.append(t)
        path.append(z[:2].copy())
        states.append(z[2:].copy())
    _, y = rates(t, z)
    return np.array(times), np.array(path), np.array(states), y


@pytest.mark.parametrize("name,params", [("pursuit_guidance", {}),
                                         ("pn_guidance", {"N": 3.0}),
                                         ("soft_catch_guidance", {})])
def test_joint_speed_command_gives_the_velocity_command(name, params):
    law = make_block(name, params={"a1": A, "a2": A, **params})
    u = law_inputs(law, np.array([0.2, -1.0]), np.zeros(2), np.array([1.5, -0.3]),
                   np.array([0.0, 1.0]), 2.0)
    y = law.output(0.0, law.initial_state(), u)
    # J_P theta_dot = v within the damped inverse's 1e-10 relative error at this
    # posture (|sin theta2| = 0.93 > 0.2; beltsync_assembly_line/blocks/guidance.py)
    np.testing.assert_allclose(tip_jacobian(THETA, law.params) @ y[3:5], y[1:3], rtol=1e-9)
    assert y[0] == pytest.approx(math.atan2(y[2], y[1]), abs=1e-12)


def test_pursuit_of_a_stationary_slot_is_a_straight_line():
    law = make_block("pursuit_guidance", params={"a1": A, "a2": A})
    p_P0, p_S = np.array([-0.5, -0.5]), np.array([1.5, 0.5])
    times, path, _, _ = fly(law, p_P0, p_S, [0.0, 0.0], 2.0, 1e-3, 2.0)
    # arrival after (R0 - 1e-3) / v; RK4 steps of 1e-4 s resolve it to one step
    assert times[-1] == pytest.approx((math.hypot(2.0, 1.0) - 1e-3) / 2.0, abs=2e-4)
    # every point on the segment from start to slot: cross product with it is zero
    d = (p_S - p_P0) / np.linalg.norm(p_S - p_P0)
    offsets = (path - p_P0) @ np.array([-d[1], d[0]])
    assert np.max(np.abs(offsets)) < 1e-12      # round-off of 1e4 additions of ~1e-4 m


def test_pursuit_of_a_slot_on_a_line_follows_the_pursuit_curve():
    """The classical pursuit curve: slot from the origin along +y at v_S, tip from
    (x0, 0) at v_P = v_S / k, k < 1. With x the tip's abscissa,
    y(x) = x0/2 [(x/x0)^(1+k)/(1+k) - (x/x0)^(1-k)/(1-k)] + x0 k/(1 - k^2), and the
    capture comes at t = x0 / (v_P (1 - k^2)) at (0, x0 k / (1 - k^2))."""
    law = make_block("pursuit_guidance", params={"a1": A, "a2": A})
    x0, v_S, v_P = 1.0, 0.5, 2.0
    k = v_S / v_P
    times, path, _, _ = fly(law, np.array([x0, 0.0]), np.zeros(2), [0.0, v_S], v_P,
                            1e-4, 2.0)
    x = path[:, 0]
    ok = x > 0.02                       # the closed form's slope is singular at x = 0
    curve = (x0 / 2 * ((x[ok] / x0) ** (1 + k) / (1 + k) - (x[ok] / x0) ** (1 - k) / (1 - k))
             + x0 * k / (1 - k ** 2))
    # RK4 at 1e-4 s: global error ~1e-12 m away from the end point
    np.testing.assert_allclose(path[ok, 1], curve, atol=1e-9)
    # the last 1e-4 m of range take about 1e-4 / (v_P - v_S) s
    assert times[-1] == pytest.approx(x0 / (v_P * (1 - k ** 2)), abs=2e-4)


def test_pursuit_flags_a_slot_running_away():
    law = make_block("pursuit_guidance", params={"a1": A, "a2": A})
    # slot 1 m ahead on +x, running away at 3 m/s from a tip at 2 m/s: no closing
    u = law_inputs(law, np.zeros(2), np.zeros(2), np.array([1.0, 0.0]),
                   np.array([3.0, 0.0]), 2.0)
    assert law.output(0.0, [], u)[5] == 1.0
    u = law_inputs(law, np.zeros(2), np.zeros(2), np.array([1.0, 0.0]),
                   np.array([1.0, 0.0]), 2.0)
    assert law.output(0.0, [], u)[5] == 0.0
    u = law_inputs(law, np.zeros(2), np.zeros(2), np.array([1.0, 0.0]),
                   np.zeros(2), 0.0)
    y = law.output(0.0, [], u)
    assert y[5] == 1.0 and np.all(y[1:5] == 0.0)


@pytest.mark.parametrize("N", [2.0, 3.0, 4.0])
def test_pn_against_a_stationary_slot_keeps_sin_lead_times_range_power(N):
    """Stationary slot, tip speed v, lead e = gamma - lambda: R_dot = -v cos e and
    R lambda_dot = -v sin e, so de/dR = (N - 1) tan(e) / R and
    sin e = sin e0 (R / R0)^(N - 1)."""
    e0 = 0.6
    law = make_block("pn_guidance", params={"a1": A, "a2": A, "N": N, "initial_lead": e0})
    p_S = np.array([1.5, 0.0])
    times, path, states, _ = fly(law, np.zeros(2), p_S, [0.0, 0.0], 2.0, 0.05, 3.0)
    R = np.hypot(*(p_S - path).T)
    np.testing.assert_allclose(np.sin(states[:, 0]), math.sin(e0) * (R / 1.5) ** (N - 1),
                               atol=1e-8)    # RK4 at 1e-4 s, R >= 0.05 m


def test_pn_on_a_collision_course_flies_straight_to_the_intercept():
    """Slot from (1.5, -0.5) along +y at 1 m/s, tip from the origin at 2 m/s with the
    collision-course lead asin((v_S/v_P) sin(gamma_b - lambda)) (Eq. 26): the line of
    sight does not turn, the lead stays, and the tip meets the slot where
    |p_S0 + v_S t| = v_P t."""
    p_S0, v_S, v_P = np.array([1.5, -0.5]), np.array([0.0, 1.0]), 2.0
    los = math.atan2(p_S0[1], p_S0[0])
    e0 = math.asin((1.0 / v_P) * math.sin(math.pi / 2 - los))
    law = make_block("pn_guidance", params={"a1": A, "a2": A, "N": 3.0, "initial_lead": e0})
    times, path, states, _ = fly(law, np.zeros(2), p_S0, v_S, v_P, 1e-3, 2.0)
    # v_P^2 t^2 = (1.5)^2 + (-0.5 + t)^2  ->  3 t^2 + t - 2.5 = 0; the last 1e-3 m of
    # range at the closing speed of about 1.1 m/s take 9e-4 s, plus a step
    t_hit = (-1 + math.sqrt(1 + 30)) / 6
    assert times[-1] == pytest.approx(t_hit, abs=1.2e-3)
    # the lead stays to the RK4 round-off; the last step, a few mm from the slot where
    # the LOS rate is ill-conditioned, is left out
    np.testing.assert_allclose(states[:-1, 0], e0, atol=1e-9)
    np.testing.assert_allclose(path[-1], p_S0 + v_S * times[-1], atol=1e-3)  # the stop range


def test_pn_with_n_one_is_pure_pursuit():
    pn = make_block("pn_guidance", params={"a1": A, "a2": A, "N": 1.0})
    pursuit = make_block("pursuit_guidance", params={"a1": A, "a2": A})
    a = fly(pn, np.array([1.0, 0.0]), np.zeros(2), [0.0, 0.5], 2.0, 1e-3, 2.0)
    b = fly(pursuit, np.array([1.0, 0.0]), np.zeros(2), [0.0, 0.5], 2.0, 1e-3, 2.0)
    np.testing.assert_allclose(a[1], b[1], atol=1e-12)   # same arithmetic up to round-off


SOFT = {"a1": A, "a2": A, "cruise_speed": 2.0, "terminal_speed": 0.02,
        "terminal_gain": 20.0, "deceleration": 10.0, "catch_range": 0.01,
        "min_closing_speed": 1.0}


def soft_params():
    return make_block("soft_catch_guidance", params=SOFT).params


def test_braking_profile_is_continuous_with_its_slope_and_ends_at_the_terminal_speed():
    p = soft_params()
    assert braking_profile(0.01, p) == pytest.approx(0.02, abs=1e-15)
    # joint of the two parts: u_b = a / k = 0.5 m/s at R_b = 0.01 + (0.5 - 0.02) / 20
    r_b = 0.01 + 0.48 / 20
    for r in (r_b - 1e-9, r_b + 1e-9):
        assert braking_profile(r, p) == pytest.approx(0.5, abs=1e-7)
    # slope k on both sides of the joint (central differences, h = 1e-7 m)
    for r in (r_b - 1e-5, r_b + 1e-5):
        slope = (braking_profile(r + 1e-7, p) - braking_profile(r - 1e-7, p)) / 2e-7
        assert slope == pytest.approx(20.0, rel=1e-3)   # curvature a^2/u^3 over 1e-5 m
    # far out: constant deceleration, u^2 = u_b^2 + 2 a (R - R_b)
    assert braking_profile(1.0, p) == pytest.approx(math.sqrt(0.25 + 20 * (1 - r_b)))


def test_soft_catch_of_a_stationary_slot_takes_the_profile_time():
    """Stationary slot 1.5 m away: LHG's closing speed at 2 m/s is 2 m/s, so the tip
    closes at min(2, u(R)): T = (R0 - R_1) / 2 + (u(R_1) - u_b) / a
    + ln(u_b / u_f) / k from R_0 to the catch range, with u(R_1) = 2."""
    law = make_block("soft_catch_guidance", params=SOFT)
    times, _, _, y = fly(law, np.zeros(2), np.array([1.5, 0.0]), [0.0, 0.0], 0.0,
                         0.01, 3.0, h=1e-4)
    r_b = 0.01 + 0.48 / 20
    r_1 = r_b + (4.0 - 0.25) / 20               # where sqrt(u_b^2 + 2 a (R - R_b)) = 2
    expected = (1.5 - r_1) / 2.0 + (2.0 - 0.5) / 10.0 + math.log(0.5 / 0.02) / 20.0
    assert times[-1] == pytest.approx(expected, abs=2e-4)      # one step of 1e-4 s
    assert np.hypot(*y[1:3]) == pytest.approx(0.02, abs=1e-4)  # u within a step of R_c


def test_soft_catch_of_a_slot_on_a_line_matches_its_velocity_on_a_fixed_line_of_sight():
    law = make_block("soft_catch_guidance", params=SOFT)
    p_S0, v_S = np.array([1.5, -0.5]), np.array([0.0, 1.0])
    times, path, _, y = fly(law, np.array([-0.5, -0.5]), p_S0, v_S, 0.0, 0.01, 3.0)
    slot = p_S0 + v_S * times[:, None]
    los = np.arctan2(*(slot - path).T[::-1])
    np.testing.assert_allclose(los, los[0], atol=1e-9)   # parallel navigation, RK4 error
    # at the catch the relative velocity is the terminal closing speed along the LOS
    assert np.hypot(*(y[1:3] - v_S)) == pytest.approx(0.02, abs=1e-4)


def test_soft_catch_far_phase_is_lhg_at_the_cruise_speed():
    soft = make_block("soft_catch_guidance", params=SOFT)
    lhg = make_block("lhg_guidance", params={"a1": A, "a2": A})
    p_P, p_S, v_S = np.zeros(2), np.array([1.5, -0.5]), np.array([0.0, 1.0])
    y_soft = soft.output(0.0, [], law_inputs(soft, p_P, np.zeros(2), p_S, v_S, 0.0))
    y_lhg = lhg.output(0.0, [], law_inputs(lhg, p_P, np.zeros(2), p_S, v_S, 2.0))
    # far from the slot (1.58 m: profile 5.6 m/s > LHG's closing) both command LHG's
    # velocity at 2 m/s; round-off of two ways of writing it
    np.testing.assert_allclose(y_soft[1:3], y_lhg[1:3], atol=1e-12)
    assert y_soft[5] == y_lhg[3 + 2] == 0.0


def test_soft_catch_flags_no_collision_triangle_and_flies_faster():
    soft = make_block("soft_catch_guidance", params={**SOFT, "cruise_speed": 0.5})
    # slot 1 m ahead crossing the LOS at 2 m/s, faster than the 0.5 m/s cruise: Eq. 26
    # fails at the cruise speed
    u = law_inputs(soft, np.zeros(2), np.zeros(2), np.array([1.0, 0.0]),
                   np.array([0.0, 2.0]), 0.0)
    y = soft.output(0.0, [], u)
    assert y[5] == 1.0
    closing, flag = lhg_closing_speed(0.0, math.pi / 2, 2.0, 0.5)
    assert flag == 1.0 and closing == pytest.approx(0.0, abs=1e-15)
    # instead LHG's triangle at |q| + c_min = 3 m/s: closing sqrt(3^2 - 2^2) (the
    # braking profile allows 4.4 m/s at 1 m), the slot's 2 m/s across the LOS matched
    np.testing.assert_allclose(y[1:3], [math.sqrt(5.0), 2.0], atol=1e-12)
    assert y[6] == pytest.approx(math.sqrt(5.0), abs=1e-12)


def test_soft_catch_refuses_a_profile_without_a_linear_part():
    with pytest.raises(ParameterError, match="must exceed terminal_speed"):
        make_block("soft_catch_guidance", params={**SOFT, "deceleration": 0.2})

