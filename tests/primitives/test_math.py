"""Tests of the maths blocks: saturation, gain, sum, product, derivative, integrator."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import beltsync.primitives.math as bmath
from beltsync.errors import ParameterError
from beltsync.primitives import make_block

# solve_ivp settings for the pure functions. DOP853 at rtol 1e-11 keeps the global
# error of these smooth, non-stiff (|eigenvalue| * T <= 20) problems near 1e-10.
SOLVER = dict(method="DOP853", rtol=1e-11, atol=1e-13)
# Analytic comparisons: 1e-8 is 100x the expected integration error.
SIMULATION_TOLERANCE = 1e-8
# Two evaluation orders of the same few-term sums differ by a few ulps.
ROUND_OFF = 1e-12


def simulate(block, inputs, timepts):
    """Outputs of `block` driven by ``inputs(t)``, from its initial state, via the
    pure functions and solve_ivp; shape (len(timepts), n_outputs)."""
    solution = solve_ivp(lambda t, x: block.update(t, x, inputs(t)),
                         (timepts[0], timepts[-1]), block.initial_state(),
                         t_eval=timepts, **SOLVER)
    assert solution.success
    return np.array([block.output(t, x, inputs(t))
                     for t, x in zip(solution.t, solution.y.T)])


def assert_system_matches(block, seed=0):
    """python-control's system gives the pure functions' derivatives and outputs."""
    rng = np.random.default_rng(seed)
    system = block.system()
    for t in (0.0, 0.37):
        x = rng.normal(size=block.n_states)
        u = rng.normal(size=block.n_inputs)
        np.testing.assert_allclose(system.dynamics(t, x, u), block.update(t, x, u),
                                   rtol=ROUND_OFF, atol=ROUND_OFF)
        np.testing.assert_allclose(system.output(t, x, u), block.output(t, x, u),
                                   rtol=ROUND_OFF, atol=ROUND_OFF)


def frequency_response(block, s):
    """C (sI - A)^-1 B + D of the block's linear_matrices at complex frequency `s`."""
    A, B, C, D = block.type.linear_matrices(block.params)
    n = A.shape[0]
    return C @ np.linalg.solve(s * np.eye(n) - A, B) + D if n else np.array(D, complex)


FREQUENCIES = [0.3j, 1.0 + 2.0j, -0.5 + 10.0j, 100.0j]


# -- the module name -------------------------------------------------------------------
def test_module_does_not_shadow_standard_math():
    assert bmath.__name__ == "beltsync.primitives.math"
    assert sys.modules["math"] is math and math.sqrt(4.0) == 2.0
    assert not hasattr(math, "Saturation")


# -- broadcast parameters --------------------------------------------------------------
def test_broadcast_parameter_accepts_number_or_list():
    param = bmath.BroadcastParameter("initial", 0.0, shape=("*",))
    assert param.coerce(2, "b").ndim == 0
    assert param.coerce([1, 2], "b").tolist() == [1.0, 2.0]
    with pytest.raises(ParameterError, match=r"block 'b'.*'initial'.*number or a list"):
        param.coerce([[1.0]], "b")
    with pytest.raises(ParameterError, match=r"block 'b'.*'initial'.*empty"):
        param.coerce([], "b")
    assert param.describe()["broadcast"] is True


# -- saturation ------------------------------------------------------------------------
def test_saturation_clips_per_element():
    block = make_block("saturation", params={"lower": [-1.0, 0.0, 2.0], "upper": 3.0})
    assert block.n_inputs == block.n_outputs == 3
    assert block.feedthrough_pairs() == [("y", "u")]
    assert block.output(0.0, [], [-5.0, 1.5, 2.0]).tolist() == [-1.0, 1.5, 2.0]
    assert block.output(0.0, [], [0.0, -0.5, 7.0]).tolist() == [0.0, 0.0, 3.0]


def test_saturation_system_matches():
    block = make_block("saturation", params={"size": 2})
    system = block.system()
    for u in ([-3.0, 0.2], [0.5, 0.6]):
        assert np.array_equal(system.output(0.0, [], u), block.output(0.0, [], u))


def test_saturation_bad_limits():
    with pytest.raises(ParameterError, match=r"block 'sat'.*'lower'.*exceeds.*'upper'"):
        make_block("saturation", "sat", {"lower": 1.0, "upper": 0.0})


# -- gain --------------------------------------------------------------------------------
def test_scalar_gain():
    block = make_block("gain", params={"K": -2.0, "size": 3})
    assert block.output(0.0, [], [1.0, 0.5, -4.0]).tolist() == [-2.0, -1.0, 8.0]
    assert_system_matches(block)


def test_matrix_gain():
    K = [[1.0, 2.0, 3.0], [-4.0, 0.0, 0.5]]
    block = make_block("gain", params={"K": K})
    assert (block.n_inputs, block.n_outputs) == (3, 2)
    # Integer-valued products and sums: exact.
    assert block.output(0.0, [], [1.0, 2.0, 4.0]).tolist() == [17.0, -2.0]
    assert_system_matches(block)


def test_zero_gain_declares_no_feedthrough():
    assert make_block("gain", params={"K": 0.0}).feedthrough_pairs() == []
    assert make_block("gain", params={"K": 2.0}).feedthrough_pairs() == [("y", "u")]


def test_gain_size_must_match_columns():
    with pytest.raises(ParameterError, match=r"block 'g'.*'size' = 2.*3 columns.*'K'"):
        make_block("gain", "g", {"K": [[1, 2, 3]], "size": 2})


# -- sum and product ---------------------------------------------------------------------
def test_sum_signs():
    block = make_block("sum", params={"signs": "+-+", "size": 2})
    assert [s.name for s in block.inputs] == ["u1", "u2", "u3"]
    assert sorted(block.feedthrough_pairs()) == [("y", "u1"), ("y", "u2"), ("y", "u3")]
    u = [1.0, 2.0, 10.0, 20.0, 100.0, 200.0]
    assert block.output(0.0, [], u).tolist() == [91.0, 182.0]
    assert_system_matches(block)


@pytest.mark.parametrize("signs", ["", "+*", "+ -"])
def test_sum_bad_signs(signs):
    with pytest.raises(ParameterError, match=r"block 's'.*parameter 'signs'"):
        make_block("sum", "s", {"signs": signs})


def test_product_ops():
    block = make_block("product", params={"ops": "**/", "size": 2})
    u = [2.0, 3.0, 4.0, 5.0, 8.0, 0.5]
    assert block.output(0.0, [], u).tolist() == [1.0, 30.0]
    leading_divide = make_block("product", params={"ops": "/*"})
    assert leading_divide.output(0.0, [], [4.0, 3.0]).tolist() == [0.75]
    system = block.system()
    assert np.array_equal(system.output(0.0, [], u), block.output(0.0, [], u))


def test_product_division_by_zero_follows_numpy():
    block = make_block("product", params={"ops": "*/", "size": 4})
    # values as numpy's x / 0 (signed zero included), and never an exception, even
    # where numpy would raise: the compiled path cannot raise either
    with np.errstate(all="raise"):
        y = block.output(0.0, [], [1.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, -0.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = np.array([1.0, -1.0, 0.0, 1.0]) / np.array([0.0, 0.0, 0.0, -0.0])
    assert y[0] == np.inf and y[1] == -np.inf and np.isnan(y[2]) and y[3] == -np.inf
    np.testing.assert_array_equal(y, expected)


def test_product_bad_ops():
    with pytest.raises(ParameterError, match=r"block 'p'.*parameter 'ops'"):
        make_block("product", "p", {"ops": "*+"})


# -- derivative --------------------------------------------------------------------------
def test_derivative_frequency_response():
    tau = 0.05
    block = make_block("derivative", params={"time_constant": tau})
    for s in FREQUENCIES:
        # Solving a 1x1 system vs one division: a few ulps.
        assert abs(frequency_response(block, s)[0, 0] - s / (tau * s + 1)) \
            < ROUND_OFF * abs(s / (tau * s + 1))


def test_derivative_ramp_and_step_responses():
    tau = 0.2
    block = make_block("derivative", params={"time_constant": [tau, tau]})
    timepts = np.linspace(0.0, 2.0, 21)
    # u = (t, 1): y = (1 - exp(-t/tau), exp(-t/tau)/tau) from zero initial state.
    y = simulate(block, lambda t: np.array([t, 1.0]), timepts)
    np.testing.assert_allclose(y[:, 0], 1 - np.exp(-timepts / tau),
                               rtol=0, atol=SIMULATION_TOLERANCE)
    # The step's response starts at 1/tau = 5: the same relative accuracy.
    np.testing.assert_allclose(y[:, 1], np.exp(-timepts / tau) / tau,
                               rtol=0, atol=SIMULATION_TOLERANCE / tau)


def test_derivative_initial_removes_the_kick():
    block = make_block("derivative", params={"time_constant": 0.1, "initial": 3.0})
    timepts = np.linspace(0.0, 1.0, 11)
    # u = 3 + 2 t with filter state 3 at t = 0: y = 2 (1 - exp(-t/tau)), y(0) = 0.
    y = simulate(block, lambda t: np.array([3.0 + 2.0 * t]), timepts)
    np.testing.assert_allclose(y[:, 0], 2 * (1 - np.exp(-timepts / 0.1)),
                               rtol=0, atol=SIMULATION_TOLERANCE)


def test_derivative_system_matches():
    assert_system_matches(make_block("derivative", params={"time_constant": [0.1, 0.3]}))


@pytest.mark.parametrize("params", [{"time_constant": 0.0}, {"time_constant": -1.0},
                                    {"time_constant": [0.1, -0.1]}, {}])
def test_derivative_bad_time_constant(params):
    with pytest.raises(ParameterError, match=r"block 'd'.*parameter 'time_constant'"):
        make_block("derivative", "d", params)


# -- integrator --------------------------------------------------------------------------
def test_integrator_ramp_response():
    block = make_block("integrator", params={"initial": [1.0, -2.0]})
    assert block.feedthrough_pairs() == []
    timepts = np.linspace(0.0, 3.0, 16)
    # u = (t, -3): y = (1 + t^2/2, -2 - 3 t).
    y = simulate(block, lambda t: np.array([t, -3.0]), timepts)
    np.testing.assert_allclose(y, np.column_stack([1 + timepts**2 / 2, -2 - 3 * timepts]),
                               rtol=0, atol=SIMULATION_TOLERANCE)


def test_integrator_frequency_response_and_system():
    block = make_block("integrator", params={"size": 2})
    for s in FREQUENCIES:
        np.testing.assert_allclose(frequency_response(block, s), np.eye(2) / s,
                                   rtol=ROUND_OFF)
    assert_system_matches(block)


def test_integrator_initial_length_must_match_size():
    with pytest.raises(ParameterError, match=r"block 'i'.*'size' = 2.*'initial' gives 3"):
        make_block("integrator", "i", {"initial": [0, 0, 0], "size": 2})
