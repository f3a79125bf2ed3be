"""Tests of the engagement geometry block (Section 7, Eq. 25 with atan2).

References: 3-4-5 right triangles in the four quadrants (angles from math.atan of the
side ratio, not atan2), finite differences of the block's range and line-of-sight
angle along straight-line motions, and the closest approach of two straight-line
motions (t* = -r0 . w / |w|^2, where the range rate must vanish).
"""

import math

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.engagement import engagement

ATAN_4_3 = math.atan(4.0 / 3.0)
TIP = np.array([1.0, 2.0])


def inputs(p_P, v_P, p_S, v_S):
    return np.concatenate([p_P, v_P, p_S, v_S]).astype(float)


@pytest.mark.parametrize("offset, los", [
    ((3.0, 4.0), ATAN_4_3),                   # quadrant I
    ((-3.0, 4.0), math.pi - ATAN_4_3),        # quadrant II
    ((-3.0, -4.0), -math.pi + ATAN_4_3),      # quadrant III
    ((3.0, -4.0), -ATAN_4_3),                 # quadrant IV
    ((5.0, 0.0), 0.0),
    ((0.0, 5.0), math.pi / 2),
    ((-5.0, 0.0), math.pi),                   # (-pi, pi]: the negative x axis is +pi
    ((0.0, -5.0), -math.pi / 2),
])
def test_range_and_los_angle_in_all_quadrants(offset, los):
    block = make_block("engagement_geometry")
    y = block.output(0.0, [], inputs(TIP, [0, 0], TIP + offset, [0, 0]))
    assert y[0] == pytest.approx(5.0, rel=1e-15 * 2)   # hypot: correctly rounded-ish
    # atan vs atan2 and pi - x: a couple of ulps of pi (4.4e-16 each)
    assert y[1] == pytest.approx(los, abs=2e-15)


STRAIGHT_LINES = [
    # p_P0, v_P, p_S0, v_S (m, m/s): tip chasing a slot, crossing paths, head-on
    ((-0.5, -0.5), (1.0, 0.3), (1.5, -0.5), (0.0, 0.5)),
    ((0.2, 1.0), (-0.4, -1.2), (-1.0, 0.4), (0.9, 0.1)),
    ((0.0, 0.0), (2.0, 0.0), (3.0, 0.5), (-1.0, 0.0)),
    ((1.0, -2.0), (0.0, 0.0), (-1.0, -1.5), (0.3, -0.8)),
]


@pytest.mark.parametrize("p_P0, v_P, p_S0, v_S", STRAIGHT_LINES)
def test_rates_match_finite_differences_along_straight_lines(p_P0, v_P, p_S0, v_S):
    block = make_block("engagement_geometry")
    p_P0, v_P, p_S0, v_S = map(np.asarray, (p_P0, v_P, p_S0, v_S))

    def at(t):
        return block.output(t, [], inputs(p_P0 + v_P * t, v_P, p_S0 + v_S * t, v_S))

    h = 1e-5
    for t in [0.0, 0.3, 0.55]:
        y, ahead, behind = at(t), at(t + h), at(t - h)
        assert y[0] > 0.3     # well away from zero range in these cases
        los_step = math.remainder(ahead[1] - behind[1], 2 * math.pi)
        # truncation h^2/6 * |R'''| <= h^2/6 * 3|w|^3/R^2 ~ 1e-9 for |w| <= 3 m/s,
        # R >= 0.3 m; round-off eps*R/h ~ 1e-10: 1e-8 leaves margin
        assert y[2] == pytest.approx((ahead[0] - behind[0]) / (2 * h), abs=1e-8)
        # same bounds for lambda (|lambda'''| ~ |w|^3 / R^3), scaled by 1/R: 1e-7
        assert y[3] == pytest.approx(los_step / (2 * h), abs=1e-7)


def test_range_rate_vanishes_at_the_closest_approach():
    p_P0, v_P = np.array([0.0, 0.0]), np.array([1.0, 0.2])
    p_S0, v_S = np.array([2.0, 1.0]), np.array([-0.5, 0.4])
    r0, w = p_S0 - p_P0, v_S - v_P
    t_closest = -(r0 @ w) / (w @ w)
    block = make_block("engagement_geometry")
    y = block.output(0.0, [], inputs(p_P0 + v_P * t_closest, v_P,
                                     p_S0 + v_S * t_closest, v_S))
    # r . w cancels to round-off of O(1) products, ~1e-16; divided by R ~ 0.5
    assert y[2] == pytest.approx(0.0, abs=1e-14)
    miss = abs(r0[0] * w[1] - r0[1] * w[0]) / math.hypot(*w)   # miss distance
    assert y[0] == pytest.approx(miss, rel=1e-14)              # few ulps of O(1) terms
    # at closest approach |lambda_dot| = |w| / R_min
    assert abs(y[3]) == pytest.approx(math.hypot(*w) / miss, rel=1e-14)


def test_zero_range_gives_defined_values():
    block = make_block("engagement_geometry")
    y = block.output(0.0, [], inputs([1.0, 2.0], [0.3, 0.4], [1.0, 2.0], [-1.0, 0.5]))
    np.testing.assert_array_equal(y, [0.0, 0.0, 0.0, 0.0])
    # signed zeros must not turn atan2(-0, -0) into -pi
    y = block.output(0.0, [], inputs([0.0, 0.0], [0.0, 0.0], [-0.0, -0.0], [1.0, 0.0]))
    np.testing.assert_array_equal(y, [0.0, 0.0, 0.0, 0.0])


def test_ranges_below_zero_range_report_zero_rates():
    block = make_block("engagement_geometry")            # zero_range = 1e-12 m
    y = block.output(0.0, [], inputs([0.0, 0.0], [0.0, 0.0], [1e-13, 0.0], [0.0, 1.0]))
    assert y[0] == 1e-13 and y[1] == 0.0
    assert y[2] == 0.0 and y[3] == 0.0


def test_tiny_ranges_above_zero_range_stay_finite():
    block = make_block("engagement_geometry", zero_range=0.0)
    y = block.output(0.0, [], inputs([0.0, 0.0], [0.0, 0.0], [1e-200, 0.0], [0.0, 1.0]))
    assert np.all(np.isfinite(y))
    # lambda_dot = |w| / R exactly in this geometry; (cross/R)/R rounds twice
    assert y[3] == pytest.approx(1e200, rel=1e-15)
    assert y[2] == 0.0


HAND_CASES = [
    # slot at (3, 4) moving (-4, 3) across the line of sight, tip at rest at O:
    # range 5, lambda = atan2(4, 3), r . v / |r| = 0, (r x v) / |r|^2 = 25 / 25
    ((0.0, 0.0, 0.0, 0.0, 3.0, 4.0, -4.0, 3.0), (5.0, math.atan2(4.0, 3.0), 0.0, 1.0)),
    # tip at (1, 2) moving away (+x) from a slot at rest at (0, 2): range 1, lambda =
    # pi, the range opens at 1 m/s, the line of sight does not turn
    ((1.0, 2.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0), (1.0, math.pi, 1.0, 0.0)),
    # tip moving (1, 1) towards a slot at rest at (2, 2) from O: closing at sqrt(2) m/s
    ((0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 0.0, 0.0),
     (math.sqrt(8.0), math.pi / 4, -math.sqrt(2.0), 0.0)),
]


@pytest.mark.parametrize("u, expected", HAND_CASES)
def test_plain_function_gives_hand_computed_geometry(u, expected):
    """The plain function (which the block's output calls) on the hand-worked cases."""
    got = engagement(u[0:2], u[2:4], u[4:6], u[6:8], 1e-12)
    # a hypot, an atan2 and a few products of O(1) numbers: a few ulps
    np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-14)


def test_outputs_do_not_depend_on_inputs_outside_their_feedthrough():
    block = make_block("engagement_geometry")
    u = inputs(*STRAIGHT_LINES[1])
    y = block.output(0.0, [], u)
    for output in block.outputs:
        out = block.output_slice(output.name)
        for signal in block.inputs:
            if signal.name in output.feedthrough:
                continue
            changed = u.copy()
            changed[block.input_slice(signal.name)] += 0.37
            np.testing.assert_array_equal(block.output(0.0, [], changed)[out], y[out])


@pytest.mark.parametrize("u, expected", HAND_CASES)
def test_control_system_gives_hand_computed_geometry(u, expected):
    block = make_block("engagement_geometry", "geometry")
    system = block.system()
    assert system.input_labels == ["tip_position[0]", "tip_position[1]", "tip_velocity[0]",
                                   "tip_velocity[1]", "slot_position[0]",
                                   "slot_position[1]", "slot_velocity[0]",
                                   "slot_velocity[1]"]
    assert system.output_labels == ["range", "los_angle", "range_rate", "los_rate"]
    # a hypot, an atan2 and a few products of O(1) numbers: a few ulps
    np.testing.assert_allclose(system.output(0.0, np.zeros(0), np.array(u)), expected,
                               rtol=1e-14, atol=1e-14)


def test_negative_zero_range_is_rejected():
    with pytest.raises(ParameterError) as error:
        make_block("engagement_geometry", "geometry", zero_range=-1e-3)
    message = str(error.value)
    assert "geometry" in message and "'zero_range'" in message and "-0.001" in message
