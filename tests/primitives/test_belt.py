"""Tests of the belt block (Eqs. 21, 22, 24 with docs/paper.md's corrections).

References: the paper's corner points S0..S3 and angles psi_i (Section 6), Eqs. 21-22 by
time with the paper's t_i (re-implemented here case by case), finite differences of
the block's own position, a polyline measure of the loop, and plane geometry (top and
bottom of the loop, distance from the arc centres).
"""

import math

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.belt import loop_length, slot_state, wrap_angle

# Table 1
L, RHO, D = 2.0, 0.5, 1.5

# Section 6: corner points and belt angles psi_i
Y0 = RHO - L / 2
Y1 = L / 2 - RHO
X0 = X1 = D
X2 = X3 = D + 2 * RHO
PAPER_POINTS = {"S0": (X0, Y0), "S1": (X1, Y1), "S2": (X2, Y1), "S3": (X3, Y0)}
PAPER_PSI = {"S0": math.pi, "S1": math.pi, "S2": 0.0, "S3": 0.0}


def paper_times(v_S):
    """t0..t3 and the lap time from Section 6's formulas (t0 = 0)."""
    t1 = abs(Y1 - Y0) / v_S
    t2 = t1 + math.pi * RHO / v_S
    t3 = t2 + abs(Y1 - Y0) / v_S
    lap = t3 + math.pi * RHO / v_S
    return 0.0, t1, t2, t3, lap


def paper_slot(t, v_S):
    """Eqs. 21, 22 and 24 case by case, in time, with docs/paper.md's corrections.

    Returns position (2,), psi and gamma_b (unwrapped) for 0 <= t < one lap.
    """
    t0, t1, t2, t3, _ = paper_times(v_S)
    if t < t1:
        psi, gamma_b = math.pi, math.pi / 2
        return np.array([X0, Y0 + v_S * (t - t0)]), psi, gamma_b
    if t < t2:
        psi = math.pi - v_S * (t - t1) / RHO
        position = np.array([X1 + RHO * (math.cos(psi) + 1), Y1 + RHO * math.sin(psi)])
        return position, psi, psi - math.pi / 2
    if t < t3:
        psi, gamma_b = 0.0, -math.pi / 2
        return np.array([X2, Y1 - v_S * (t - t2)]), psi, gamma_b
    psi = 2 * math.pi - v_S * (t - t3) / RHO
    position = np.array([X3 + RHO * (math.cos(psi) - 1), Y0 + RHO * math.sin(psi)])
    return position, psi, psi - math.pi / 2


def angle_difference(a, b):
    """a - b as a direction difference, in (-pi, pi]."""
    return math.remainder(a - b, 2 * math.pi)


def junction_arc_lengths():
    """Arc lengths of S0..S3 from the paper's t_i at unit speed."""
    t0, t1, t2, t3, _ = paper_times(1.0)
    return {"S0": t0, "S1": t1, "S2": t2, "S3": t3}


# -- the plain functions ---------------------------------------------------------------
def test_loop_length_is_two_straights_and_a_circle():
    for L_, rho in [(2.0, 0.5), (3.0, 0.2), (1.1, 0.5)]:
        assert loop_length(L_, rho) == pytest.approx(2 * (L_ - 2 * rho) + 2 * math.pi * rho,
                                                     rel=1e-15)  # same sum, re-associated


def test_loop_length_matches_a_polyline_through_the_slot_positions():
    length = loop_length(L, RHO)
    s = np.linspace(0.0, length, 20001)
    points = np.array([slot_state(si, L, RHO, D)[0] for si in s])
    polyline = np.sum(np.hypot(*np.diff(points, axis=0).T))
    # chords of the arcs fall short by (ds/rho)^2/24 relative, ds = 2.6e-4 m: 1.1e-8 of
    # the arc length; 1e-7 of the loop covers it with margin
    assert polyline == pytest.approx(length, rel=1e-7)
    assert polyline < length    # chords are shorter than arcs


def test_wrap_angle_range_and_direction():
    for angle in np.linspace(-7 * math.pi, 7 * math.pi, 1001):
        wrapped = wrap_angle(angle)
        assert -math.pi < wrapped <= math.pi
        # same direction: cos/sin agree to a few ulps of |angle| <= 22 rad
        assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-13)
        assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-13)
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi


def test_corner_points_and_angles_are_the_papers():
    for name, s in junction_arc_lengths().items():
        p_S, _, psi, _ = slot_state(s, L, RHO, D)
        # s is a sum of pi*rho terms: round-off ~1e-15 m; cos/sin of psi near pi: 1e-15
        np.testing.assert_allclose(p_S, PAPER_POINTS[name], atol=1e-12)
        assert angle_difference(psi, PAPER_PSI[name]) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", ["S0", "S1", "S2", "S3"])
def test_position_and_heading_are_continuous_at_the_corners(name):
    s = junction_arc_lengths()[name]
    before = s - 1e-9 if s > 0 else loop_length(L, RHO) - 1e-9   # S0: end of the lap
    after = s + 1e-9
    p_before, t_before, psi_before, heading_before = slot_state(before, L, RHO, D)
    p_after, t_after, psi_after, heading_after = slot_state(after, L, RHO, D)
    # the slot moves 2e-9 m between the two arc lengths; round-off of s ~ 1e-15 m
    assert np.linalg.norm(p_after - p_before) == pytest.approx(2e-9, abs=1e-14)
    # the heading turns by at most 2e-9 m / rho = 4e-9 rad across a corner
    assert abs(angle_difference(heading_after, heading_before)) <= 4e-9 + 1e-14
    assert abs(angle_difference(psi_after, psi_before)) <= 4e-9 + 1e-14
    np.testing.assert_allclose(t_after, t_before, atol=4e-9 + 1e-14)   # same reason


def test_block_follows_equations_21_22_24_over_a_lap():
    v_S = 0.5
    belt = make_block("belt", speed=v_S)
    _, _, _, _, lap = paper_times(v_S)
    for t in np.linspace(0.0, lap, 517, endpoint=False):
        y = belt.output(t, [], [])
        position, psi, gamma_b = paper_slot(t, v_S)
        # both are sums/cos/sin of O(1) numbers from the same t: a few ulps, 1e-13
        np.testing.assert_allclose(y[0:2], position, atol=1e-13)
        assert y[6] == pytest.approx(psi, abs=1e-13)
        assert angle_difference(y[5], gamma_b) == pytest.approx(0.0, abs=1e-13)
        assert -math.pi < y[5] <= math.pi


def test_arc_points_are_rho_from_their_centres():
    length = loop_length(L, RHO)
    upper_centre, lower_centre = np.array([D + RHO, Y1]), np.array([D + RHO, Y0])
    straight = L - 2 * RHO
    for s in np.linspace(straight, straight + math.pi * RHO, 101):
        p_S = slot_state(s, L, RHO, D)[0]
        assert np.linalg.norm(p_S - upper_centre) == pytest.approx(RHO, abs=1e-15 * 4)
    for s in np.linspace(2 * straight + math.pi * RHO, length, 101):
        p_S = slot_state(s, L, RHO, D)[0]
        # 4 ulps of rho: cos/sin and one addition each
        assert np.linalg.norm(p_S - lower_centre) == pytest.approx(RHO, abs=1e-15 * 4)


def test_speed_and_heading_from_finite_differences_over_two_laps():
    speed, start = 0.8, 0.3
    belt = make_block("belt", speed=speed, start=start)
    lap = loop_length(L, RHO) / speed
    corners = np.array(list(junction_arc_lengths().values()))
    h = 1e-5
    checked = 0
    for t in np.linspace(0.0, 2 * lap + 0.5, 3001):
        s = (start + speed * t) % loop_length(L, RHO)
        # central differences across a corner see the curvature jump (error ~ v^2 h/4rho)
        if np.min(np.abs(s - corners)) < 3 * speed * h or s > loop_length(L, RHO) - 3 * speed * h:
            continue
        y = belt.output(t, [], [])
        v_fd = (belt.output(t + h, [], [])[0:2] - belt.output(t - h, [], [])[0:2]) / (2 * h)
        # truncation h^2 v^3 / (6 rho^2) = 3e-11 m/s; round-off eps*|p|/h + eps*t/h
        # ~ 2e-10 m/s; 1e-8 m/s leaves margin
        assert np.linalg.norm(v_fd) == pytest.approx(speed, abs=1e-8)
        np.testing.assert_allclose(y[2:4], v_fd, atol=1e-8)
        assert y[4] == speed
        # heading error = velocity error across the motion / speed: 1e-8 / 0.8
        heading_fd = math.atan2(v_fd[1], v_fd[0])
        assert angle_difference(y[5], heading_fd) == pytest.approx(0.0, abs=2e-8)
        checked += 1
    assert checked > 2900


def test_the_slot_keeps_going_round():
    speed = 0.5
    belt = make_block("belt", speed=speed)
    lap = loop_length(L, RHO) / speed
    straight = L - 2 * RHO
    top_time = (straight + math.pi * RHO / 2) / speed       # top of the upper arc
    bottom_time = (2 * straight + 1.5 * math.pi * RHO) / speed
    # s ~ 70 m: its ulp (1.4e-14 m) times a few operations; 1e-12 m / rad
    y = belt.output(7 * lap + top_time, [], [])
    np.testing.assert_allclose(y[0:2], [D + RHO, L / 2], atol=1e-12)
    assert y[5] == pytest.approx(0.0, abs=1e-12)
    y = belt.output(12 * lap + bottom_time, [], [])
    np.testing.assert_allclose(y[0:2], [D + RHO, -L / 2], atol=1e-12)
    assert abs(angle_difference(y[5], math.pi)) <= 1e-12
    for t in [1.3, 4.9, 8.8]:
        # the same point one and many laps later; round-off of s grows with t: 1e-12
        np.testing.assert_allclose(belt.output(t + lap, [], []), belt.output(t, [], []),
                                   atol=1e-12)
        np.testing.assert_allclose(belt.output(t + 25 * lap, [], []), belt.output(t, [], []),
                                   atol=1e-12)


def test_start_is_the_arc_length_at_time_zero():
    straight = L - 2 * RHO
    belt = make_block("belt", start=straight + math.pi * RHO / 2)   # top of the loop
    y = belt.output(0.0, [], [])
    np.testing.assert_allclose(y[0:2], [D + RHO, L / 2], atol=1e-15 * 4)  # a few ulps
    np.testing.assert_allclose(y[2:4], [0.5, 0.0], atol=1e-15 * 4)        # moving +x


def test_other_geometry_parameters_move_the_corners():
    L_, rho, d = 3.0, 0.25, 0.7
    length = loop_length(L_, rho)
    straight = L_ - 2 * rho
    corners = {0.0: (d, rho - L_ / 2), straight: (d, L_ / 2 - rho),
               straight + math.pi * rho: (d + 2 * rho, L_ / 2 - rho),
               2 * straight + math.pi * rho: (d + 2 * rho, rho - L_ / 2),
               length: (d, rho - L_ / 2)}
    for s, point in corners.items():
        # sums of pi*rho terms, round-off ~1e-15 m
        np.testing.assert_allclose(slot_state(s, L_, rho, d)[0], point, atol=1e-12)


# -- python-control ---------------------------------------------------------------------
def test_control_system_gives_hand_computed_slot_states():
    # defaults L = 2, rho = 0.5, d = 1.5: straights of L - 2 rho = 1 m; the slot starts
    # 0.4 m up the left straight and moves at 1.3 m/s (clockwise: up the left side)
    belt = make_block("belt", "conveyor", speed=1.3, start=0.4)
    system = belt.system()
    assert system.ninputs == 0 and system.nstates == 0
    assert system.output_labels == ["position[0]", "position[1]", "velocity[0]",
                                    "velocity[1]", "speed", "heading", "psi"]
    quarter = math.pi * 0.5 / 2               # a quarter of the upper turn's arc, m
    cases = {
        # s = 0.4 m: left straight x = d, y = rho - L/2 + s, moving up (psi = pi)
        0.0: (1.5, -0.1, 0.0, 1.3, 1.3, math.pi / 2, math.pi),
        # s = 0.79 m, still on the left straight
        0.3: (1.5, 0.29, 0.0, 1.3, 1.3, math.pi / 2, math.pi),
        # s = 1 + quarter: top of the upper turn, centre (d + rho, L/2 - rho), moving +x
        (1.0 + quarter - 0.4) / 1.3: (2.0, 1.0, 1.3, 0.0, 1.3, 0.0, math.pi / 2),
        # s = 1 + 2 quarter + 0.25: right straight x = d + 2 rho, moving down (psi = 0)
        (1.0 + 2 * quarter + 0.25 - 0.4) / 1.3: (2.5, 0.25, 0.0, -1.3, 1.3,
                                                 -math.pi / 2, 0.0),
    }
    for t, expected in cases.items():
        # sums of pi*rho terms and divisions by the speed: round-off of ~1e-15 m
        np.testing.assert_allclose(system.output(t, np.zeros(0), np.zeros(0)), expected,
                                   atol=1e-12)
        assert system.dynamics(t, np.zeros(0), np.zeros(0)).size == 0


# -- parameters -------------------------------------------------------------------------
@pytest.mark.parametrize("params, name, value", [
    ({"rho": 0.0}, "rho", "0.0"),
    ({"rho": -0.5}, "rho", "-0.5"),
    ({"L": 0.0}, "L", "0.0"),
    ({"L": 1.0}, "L", "1.0"),            # L == 2 rho: straights of zero length
    ({"L": 0.8}, "L", "0.8"),            # L < 2 rho
    ({"speed": -0.5}, "speed", "-0.5"),
    ({"start": -0.1}, "start", "-0.1"),
    ({"d": -1.5}, "d", "-1.5"),
])
def test_bad_parameters_raise_parameter_error(params, name, value):
    with pytest.raises(ParameterError) as error:
        make_block("belt", "conveyor", params)
    message = str(error.value)
    assert "conveyor" in message and repr(name) in message and value in message
