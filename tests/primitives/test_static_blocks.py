"""The static blocks of round 2 (friction, polynomial, vectors, logic, rounding,
angle wrap, bias, dynamic saturation), the limited integrator, memory, merge and the
gain's multiplications, against numpy's definitions, an analytic clipped integral and
hand-stepped tables, in one diagram on every engine (one compile; the rest of memory
and merge is in test_major_steps.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block

from block_runs import assert_engines_agree, load_text, run_engines


def value(block, *inputs, x=None):
    u = np.concatenate([np.atleast_1d(np.asarray(i, float)) for i in inputs])
    return block.output(0.0, block.initial_state() if x is None else x, u)


def test_coulomb_viscous_friction_table():
    block = make_block("coulomb_viscous_friction", offset=2.0, gain=0.5, size=3)
    # sign(u) (2 + 0.5 |u|): hand-computed
    assert value(block, [-4.0, 0.0, 3.0]).tolist() == [-4.0, 0.0, 3.5]


def test_polynomial_is_polyval_and_its_derivative():
    coefficients = [0.5, -2.0, 0.0, 3.0]
    block = make_block("polynomial", coefficients=coefficients, size=3)
    u = np.array([-1.5, 0.2, 2.0])
    np.testing.assert_allclose(value(block, u), np.polyval(coefficients, u), rtol=1e-15)
    slope = block.type.derivative(block.params, u)
    step = 1e-6
    numeric = (value(block, u + step) - value(block, u - step)) / (2 * step)
    # central differences of a cubic: error step^2 * |c0| ~ 5e-13, plus round-off
    # ~1e-16 / step = 1e-10
    np.testing.assert_allclose(slope, numeric, rtol=0, atol=1e-8)


def test_selector_picks_and_its_matrix():
    block = make_block("selector", indices=[2, 0, 2], input_size=3)
    assert value(block, [10.0, 20.0, 30.0]).tolist() == [30.0, 10.0, 30.0]
    D = block.type.linear_matrices(block.params)[3]
    assert D.tolist() == [[0, 0, 1], [1, 0, 0], [0, 0, 1]]
    with pytest.raises(ParameterError, match="index 3 is outside 0 .. 2"):
        make_block("selector", indices=[3], input_size=3)


def test_logical_operator_truth_table():
    rows = [(a, b) for a in (0.0, 1.0) for b in (0.0, 2.5)]
    expected = {"and": [0, 0, 0, 1], "or": [0, 1, 1, 1], "xor": [0, 1, 1, 0],
                "nand": [1, 1, 1, 0], "nor": [1, 0, 0, 0]}
    for operator, column in expected.items():
        block = make_block("logical_operator", operator=operator)
        assert [value(block, a, b)[0] for a, b in rows] == column, operator
    negation = make_block("logical_operator", operator="not", inputs=1)
    assert [value(negation, a)[0] for a in (0.0, -3.0)] == [1.0, 0.0]


@pytest.mark.parametrize("function, expected", [
    ("floor", [-3.0, -2.0, 2.0, 2.0]), ("ceil", [-2.0, -2.0, 3.0, 3.0]),
    ("round", [-3.0, -2.0, 3.0, 2.0]), ("fix", [-2.0, -2.0, 2.0, 2.0])])
def test_rounding_table(function, expected):
    block = make_block("rounding_function", function=function, size=4)
    # -2.5 and 2.5 round away from zero (MATLAB's round)
    assert value(block, [-2.5, -2.0, 2.5, 2.4]).tolist() == expected


def test_saturation_dynamic_takes_max_then_min():
    block = make_block("saturation_dynamic")
    assert value(block, 1.0, 3.0, -1.0)[0] == 1.0          # above the upper limit
    assert value(block, 1.0, -3.0, -1.0)[0] == -1.0
    assert value(block, -1.0, 0.0, 1.0)[0] == -1.0          # lower > upper: the upper


STATIC = """
diagram: static
blocks:
  wave: {type: sine_wave, amplitude: 3.0, frequency: 2.0}
  cosine: {type: sine_wave, frequency: 2.0, phase: 1.5707963267948966}
  vector: {type: sine_wave, frequency: [1.0, 2.0, 3.0], phase: [0.0, 0.5, 1.0]}
  ramp3: {type: ramp, slope: [1.0, -2.0, 0.5], initial: [0.1, 0.2, 0.3]}
  fast: {type: ramp, slope: 10.0, initial: -4.0}
  friction: {type: coulomb_viscous_friction, offset: 0.8, gain: 0.3}
  poly: {type: polynomial, coefficients: [0.5, -1.0, 2.0]}
  dot: {type: dot_product, size: 3}
  pick: {type: selector, indices: [2, 0, 2], input_size: 3}
  polar: {type: cartesian_to_polar}
  back: {type: polar_to_cartesian}
  greater: {type: relational_operator, operator: ">"}
  over_one: {type: compare_to_constant, operator: ">=", constant: 1.0}
  inside: {type: interval_test, lower: -1.0, upper: 2.0}
  either: {type: logical_operator, operator: xor}
  rounded: {type: rounding_function, function: round}
  wrapped: {type: angle_wrap}
  biased: {type: bias, bias: 0.7}
  upper: {type: bias, bias: 1.0}
  lower: {type: constant, value: -1.0}
  limited: {type: saturation_dynamic}
  integral: {type: limited_integrator, lower: -0.5, upper: 1.0}
  now: {type: clock}
  one: {type: constant, value: 1.0}
  remembered: {type: memory, initial: -1.0}
  remembered_integral: {type: integrator}
  loop: {type: sum, signs: "++"}
  half: {type: gain, K: 0.5}
  delayed: {type: memory, initial: 4.0}
  up: {type: ramp, slope: 1.0, initial: 1.0}
  down: {type: ramp, slope: -1.0, initial: -1.0}
  even: {type: zero_order_hold, sample_time: 0.2}
  odd: {type: zero_order_hold, sample_time: [0.2, 0.1]}
  latest: {type: merge}
  pair: {type: mux, sizes: [1, 1]}
  row: {type: gain, K: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], multiply: row}
  each: {type: gain, K: [2.0, -3.0], multiply: element}
wires:
  - wave.y -> friction.u
  - wave.y -> poly.u
  - vector.y -> dot.u1
  - ramp3.y -> dot.u2
  - vector.y -> pick.u
  - wave.y -> polar.x
  - cosine.y -> polar.y
  - polar.radius -> back.radius
  - polar.angle -> back.angle
  - wave.y -> greater.u1
  - cosine.y -> greater.u2
  - wave.y -> over_one.u
  - wave.y -> inside.u
  - greater.y -> either.u1
  - over_one.y -> either.u2
  - wave.y -> rounded.u
  - fast.y -> wrapped.u
  - wave.y -> biased.u
  - cosine.y -> upper.u
  - upper.y -> limited.upper
  - wave.y -> limited.u
  - lower.y -> limited.lower
  - wave.y -> integral.u
  - now.y -> remembered.u
  - remembered.y -> remembered_integral.u
  - one.y -> loop.u1
  - half.y -> loop.u2
  - loop.y -> delayed.u
  - delayed.y -> half.u
  - up.y -> even.u
  - down.y -> odd.u
  - even.y -> latest.u1
  - odd.y -> latest.u2
  - up.y -> pair.u1
  - down.y -> pair.u2
  - pair.y -> row.u
  - pair.y -> each.u
solver: {method: ode5, step: 0.001, stop_time: 2.0}
log: [wave.y, cosine.y, vector.y, ramp3.y, fast.y, friction.y, poly.y, dot.y, pick.y,
      polar.radius, polar.angle, back.x, back.y, greater.y, over_one.y, inside.y,
      either.y, rounded.y, wrapped.y, biased.y, limited.y, integral.y,
      remembered.y, remembered_integral.y, loop.y, latest.y, pair.y, row.y, each.y]
"""


@pytest.fixture(scope="module")
def static_runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("static"), STATIC))


def test_static_blocks_agree_on_every_engine(static_runs):
    assert_engines_agree(static_runs)


def test_static_blocks_are_their_definitions(static_runs):
    r = static_runs["compiled"]
    w, c, v, ramp = r["wave.y"].ravel(), r["cosine.y"].ravel(), r["vector.y"], r["ramp3.y"]
    exact = dict(atol=1e-12, rtol=0)       # the same functions: round-off
    np.testing.assert_allclose(r["friction.y"].ravel(), np.sign(w) * (0.8 + 0.3 * np.abs(w)),
                               **exact)
    np.testing.assert_allclose(r["poly.y"].ravel(), np.polyval([0.5, -1.0, 2.0], w), **exact)
    np.testing.assert_allclose(r["dot.y"].ravel(), np.sum(v * ramp, axis=1), **exact)
    np.testing.assert_array_equal(r["pick.y"], v[:, [2, 0, 2]])
    np.testing.assert_allclose(r["polar.radius"].ravel(), np.hypot(w, c), **exact)
    np.testing.assert_allclose(r["polar.angle"].ravel(), np.arctan2(c, w), **exact)
    np.testing.assert_allclose(r["back.x"].ravel(), w, **exact)
    np.testing.assert_allclose(r["back.y"].ravel(), c, **exact)
    greater, over = (w > c).astype(float), (w >= 1.0).astype(float)
    np.testing.assert_array_equal(r["greater.y"].ravel(), greater)
    np.testing.assert_array_equal(r["over_one.y"].ravel(), over)
    np.testing.assert_array_equal(r["inside.y"].ravel(), ((w >= -1) & (w <= 2)) * 1.0)
    np.testing.assert_array_equal(r["either.y"].ravel(), np.logical_xor(greater, over) * 1.0)
    np.testing.assert_array_equal(r["rounded.y"].ravel(), np.sign(w) * np.floor(np.abs(w) + 0.5))
    fast = r["fast.y"].ravel()
    np.testing.assert_allclose(r["wrapped.y"].ravel(), np.mod(fast + np.pi, 2 * np.pi) - np.pi,
                               atol=1e-12, rtol=0)
    np.testing.assert_allclose(r["biased.y"].ravel(), w + 0.7, **exact)
    np.testing.assert_allclose(r["limited.y"].ravel(), np.minimum(np.maximum(w, -1.0), c + 1.0),
                               **exact)


def clipped_integral(t):
    """The integral of 3 sin(2 t) from 0 held in [-0.5, 1]: 1.5 (1 - cos 2t) until it
    reaches 1 (cos 2t = 1/3), held there while the integrand is positive (t < pi/2),
    then 1 - 1.5 (1 + cos 2t) down to -0.5 (at 2t = 3 pi / 2), held while negative."""
    t1 = math.acos(1.0 / 3.0) / 2.0
    t3 = 3.0 * math.pi / 4.0
    free = 1.5 * (1.0 - np.cos(2.0 * t))
    falling = 1.0 - 1.5 * (1.0 + np.cos(2.0 * t))
    return np.where(t < t1, free, np.where(t < math.pi / 2, 1.0,
                                           np.where(t < t3, falling, -0.5)))


def test_limited_integrator_is_the_clipped_integral(static_runs):
    r = static_runs["compiled"]
    # the limit is reached inside a step: the state overshoots it by at most one
    # step's integral, h * max|u| = 1e-3 * 3, and leaves it that much late; 4e-3 covers
    # it (smooth stretches are integrated to round-off by ode5 at h = 1e-3)
    np.testing.assert_allclose(r["integral.y"].ravel(), clipped_integral(r.time), rtol=0,
                               atol=4e-3)
    assert r["integral.y"].max() == 1.0 and r["integral.y"].min() >= -0.5


H = 0.001       # the diagram's solver step (s)


def test_memory_is_the_previous_major_step(static_runs):
    r = static_runs["compiled"]
    n = np.arange(r.time.size)
    # hand-stepped: y_n = t_(n-1) = (n - 1) h, y_0 = initial = -1
    held = np.where(n == 0, -1.0, (n - 1) * H)
    np.testing.assert_allclose(r["remembered.y"].ravel(), held, rtol=0,
                               atol=1e-12)     # (n - 1) * h against n * h - h
    # ODE5's six stages see the memory's output held over the step (the input of the
    # previous major step, not the stages' times), so the integral is the sum of the
    # held values times h; 1e-10: 2000 steps' round-off on values up to 2
    expected = np.concatenate([[0.0], np.cumsum(held[:-1]) * H])
    np.testing.assert_allclose(r["remembered_integral.y"].ravel(), expected, rtol=0,
                               atol=1e-10)
    # the memory breaks the loop y = 1 + y_prev / 2: y_n = 1 + y_(n-1) / 2 with the
    # memory's initial 4 standing for y_(-1): y_n = 2 + (3 - 2) / 2^n
    np.testing.assert_allclose(r["loop.y"].ravel(), 2.0 + np.ldexp(1.0, -n), rtol=0,
                               atol=1e-14)


def test_merge_is_the_latest_sampled_input(static_runs):
    r = static_runs["compiled"]
    n = np.arange(r.time.size)
    # `even` samples 1 + t at 0, 0.2, ...; `odd` samples -(1 + t) at 0.1, 0.3, ...:
    # the merge follows whichever took the latest hit, k = n // 100 (hand-stepped)
    k = n // 100
    expected = np.where(k % 2 == 0, 1.0, -1.0) * (1.0 + k * 0.1)
    np.testing.assert_allclose(r["latest.y"].ravel(), expected, rtol=0, atol=1e-12)


def test_gain_multiplications_are_numpys(static_runs):
    r = static_runs["compiled"]
    K = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    exact = dict(rtol=0, atol=1e-12)       # sums of three products: round-off
    np.testing.assert_allclose(r["row.y"], r["pair.y"] @ K, **exact)        # u K
    np.testing.assert_allclose(r["each.y"], r["pair.y"] * [2.0, -3.0], **exact)

