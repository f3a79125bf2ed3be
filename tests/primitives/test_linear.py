"""Tests of the linear blocks: transfer_function, state_space, pid."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync.primitives.linear import controllable_canonical

# solve_ivp settings for the pure functions. DOP853 at rtol 1e-11 keeps the global
# error of these smooth problems (|eigenvalue| * T <= 30) near 1e-10.
SOLVER = dict(method="DOP853", rtol=1e-11, atol=1e-13)
# Comparisons with analytic or matrix-exponential responses of O(1) size: 1e-8 is
# 100x the expected integration error.
SIMULATION_TOLERANCE = 1e-8
# Same few-term sums evaluated in another order (or one 3x3 solve): a few ulps.
ROUND_OFF = 1e-12
FREQUENCIES = [0.3j, 1.0 + 2.0j, -0.5 + 10.0j, 100.0j]


def simulate(block, inputs, timepts):
    """Outputs of `block` driven by ``inputs(t)``, from its initial state, via the
    pure functions and solve_ivp; shape (len(timepts), n_outputs)."""
    solution = solve_ivp(lambda t, x: block.update(t, x, inputs(t)),
                         (timepts[0], timepts[-1]), block.initial_state(),
                         t_eval=timepts, **SOLVER)
    assert solution.success
    return np.array([block.output(t, x, inputs(t))
                     for t, x in zip(solution.t, solution.y.T)])


def frequency_response(block, s):
    """C (sI - A)^-1 B + D of the block's linear_matrices at complex frequency `s`."""
    A, B, C, D = block.type.linear_matrices(block.params)
    n = A.shape[0]
    return C @ np.linalg.solve(s * np.eye(n) - A, B) + D if n else np.array(D, complex)


def assert_pure_functions_are_the_matrices(block, seed=1):
    """update/output equal A x + B u, C x + D u, and python-control's system agrees."""
    A, B, C, D = block.type.linear_matrices(block.params)
    system = block.system()
    rng = np.random.default_rng(seed)
    for t in (0.0, 1.3):
        x = rng.normal(size=block.n_states)
        u = rng.normal(size=block.n_inputs)
        for got in (block.update(t, x, u), system.dynamics(t, x, u)):
            np.testing.assert_allclose(got, A @ x + B @ u, rtol=ROUND_OFF, atol=ROUND_OFF)
        for got in (block.output(t, x, u), system.output(t, x, u)):
            np.testing.assert_allclose(got, C @ x + D @ u, rtol=ROUND_OFF, atol=ROUND_OFF)


# -- transfer function -----------------------------------------------------------------
TF_CASES = [
    ([1.0], [1.0, 3.0, 2.0]),                     # strictly proper
    ([2.0, 1.0, 5.0], [1.0, 2.0, 5.0]),           # biproper: feedthrough 2
    ([0.0, 0.0, 3.0, 1.0], [2.0, 4.0, 6.0]),      # leading zeros; den not monic
    ([0.5, 0.0, 1.0, 2.0], [1.0, 6.0, 11.0, 6.0]),
]


@pytest.mark.parametrize("num, den", TF_CASES)
def test_transfer_function_frequency_response(num, den):
    block = make_block("transfer_function", params={"num": num, "den": den})
    for s in FREQUENCIES:
        exact = np.polyval(num, s) / np.polyval(den, s)
        # A 3x3 complex solve against Horner evaluation: round-off of a few ulps
        # times the condition of (sI - A), below 1e3 at these frequencies.
        assert abs(frequency_response(block, s)[0, 0] - exact) < 1e-10 * max(1, abs(exact))


@pytest.mark.parametrize("num, den", TF_CASES)
def test_transfer_function_realisation_is_tf2ss(num, den):
    # Deterministic states: control.tf2ss builds the same controllable canonical form.
    reference = ct.tf2ss(num, den)
    for mine, theirs in zip(controllable_canonical(num, den),
                            (reference.A, reference.B, reference.C, reference.D)):
        np.testing.assert_allclose(mine, theirs, rtol=ROUND_OFF, atol=ROUND_OFF)


@pytest.mark.parametrize("num, den", TF_CASES)
def test_transfer_function_pure_functions_match_matrices(num, den):
    block = make_block("transfer_function", params={"num": num, "den": den})
    assert_pure_functions_are_the_matrices(block)


def test_transfer_function_feedthrough_only_with_nonzero_d():
    strictly_proper = make_block("transfer_function", params={"num": [0, 1], "den": [1, 1]})
    biproper = make_block("transfer_function", params={"num": [2, 1], "den": [1, 1]})
    assert strictly_proper.feedthrough_pairs() == []
    assert biproper.feedthrough_pairs() == [("y", "u")]


def test_transfer_function_step_response_analytic():
    block = make_block("transfer_function", params={"num": [1.0], "den": [1.0, 3.0, 2.0]})
    timepts = np.linspace(0.0, 5.0, 26)
    # 1/((s+1)(s+2)) step: 1/2 - exp(-t) + exp(-2t)/2 (partial fractions).
    y = simulate(block, lambda t: np.array([1.0]), timepts)[:, 0]
    np.testing.assert_allclose(y, 0.5 - np.exp(-timepts) + np.exp(-2 * timepts) / 2,
                               rtol=0, atol=SIMULATION_TOLERANCE)


@pytest.mark.parametrize("num, den", TF_CASES[1:])
def test_transfer_function_ramp_matches_forced_response(num, den):
    block = make_block("transfer_function", params={"num": num, "den": den})
    timepts = np.linspace(0.0, 4.0, 41)
    # forced_response discretises exactly for inputs linear between timepts (a ramp).
    reference = ct.forced_response(ct.tf(num, den), timepts, inputs=timepts).outputs
    y = simulate(block, lambda t: np.array([t]), timepts)[:, 0]
    np.testing.assert_allclose(y, reference, rtol=0, atol=SIMULATION_TOLERANCE)


def test_transfer_function_initial_state():
    block = make_block("transfer_function", params={"num": [1.0], "den": [1.0, 1.0],
                                                    "initial": [2.0]})
    timepts = np.linspace(0.0, 3.0, 13)
    # 1/(s+1), x(0) = 2, u = 0: y = 2 exp(-t).
    y = simulate(block, lambda t: np.array([0.0]), timepts)[:, 0]
    np.testing.assert_allclose(y, 2 * np.exp(-timepts), rtol=0, atol=SIMULATION_TOLERANCE)


def test_transfer_function_static_gain():
    block = make_block("transfer_function", params={"num": [3.0], "den": [2.0]})
    assert block.n_states == 0
    assert block.output(0.0, [], [4.0]).tolist() == [6.0]


@pytest.mark.parametrize("params, name, what", [
    ({"num": [1, 0, 0], "den": [1, 1]}, "num", "improper"),
    ({"num": [1], "den": [0, 1, 1]}, "den", "leading"),
    ({"num": [1], "den": [0]}, "den", "leading"),
    ({"num": [1], "den": [1, 2, 1], "initial": [1, 2, 3]}, "initial", "2 states"),
    ({"nums": [1]}, "nums", "unknown"),
])
def test_transfer_function_bad_parameters(params, name, what):
    with pytest.raises(ParameterError, match=rf"block 'G'.*'{name}'.*{what}|"
                                            rf"block 'G'.*{what}.*'{name}'"):
        make_block("transfer_function", "G", params)


# -- state space ---------------------------------------------------------------------
MIMO = dict(A=[[0.0, 1.0], [-4.0, -1.0]], B=[[0.0, 1.0], [1.0, 0.5]],
            C=[[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]],
            D=[[0.0, 0.0], [0.0, 0.0], [0.5, 0.0]])


def test_state_space_sizes_and_feedthrough():
    block = make_block("state_space", params=MIMO)
    assert (block.n_inputs, block.n_outputs, block.n_states) == (2, 3, 2)
    assert block.feedthrough_pairs() == [("y", "u")]
    no_d = make_block("state_space", params=dict(MIMO, D=0.0))
    assert no_d.feedthrough_pairs() == []


def test_state_space_pure_functions_match_matrices():
    assert_pure_functions_are_the_matrices(make_block("state_space", params=MIMO))


def test_state_space_step_response_by_matrix_exponential():
    x0 = np.array([0.5, -1.0])
    block = make_block("state_space", params=dict(MIMO, initial=x0))
    A, B, C, D = (np.array(MIMO[k]) for k in "ABCD")
    u0 = np.array([1.0, -2.0])
    timepts = np.linspace(0.0, 6.0, 31)
    # Constant input: x(t) = e^{At} x0 + A^-1 (e^{At} - I) B u0 (A invertible).
    expected = np.array([C @ (expm(A * t) @ x0
                              + np.linalg.solve(A, (expm(A * t) - np.eye(2)) @ B @ u0))
                         + D @ u0 for t in timepts])
    y = simulate(block, lambda t: u0, timepts)
    np.testing.assert_allclose(y, expected, rtol=0, atol=SIMULATION_TOLERANCE)


def test_state_space_matches_forced_response():
    block = make_block("state_space", params=MIMO)
    timepts = np.linspace(0.0, 5.0, 51)
    inputs = np.vstack([timepts, 1.0 - 0.2 * timepts])
    reference = ct.forced_response(block.system(), timepts, inputs=inputs).outputs
    # forced_response is exact for inputs linear between timepts (these are).
    y = simulate(block, lambda t: np.array([t, 1.0 - 0.2 * t]), timepts)
    np.testing.assert_allclose(y.T, reference, rtol=0, atol=SIMULATION_TOLERANCE)


@pytest.mark.parametrize("change, name", [
    ({"A": [[0.0, 1.0, 2.0], [1.0, 0.0, 0.0]]}, "A"),
    ({"B": [[1.0, 0.0]]}, "B"),
    ({"C": [[1.0, 0.0, 0.0]]}, "C"),
    ({"D": [[0.0, 0.0]]}, "D"),
    ({"initial": [1.0, 2.0, 3.0]}, "initial"),
    ({"A": None}, "A"),
])
def test_state_space_bad_shapes(change, name):
    params = {k: v for k, v in dict(MIMO, **change).items() if v is not None}
    with pytest.raises(ParameterError, match=rf"block 'plant'.*parameter '{name}'"):
        make_block("state_space", "plant", params)


# -- PID ---------------------------------------------------------------------------------
def test_pid_frequency_response():
    kp, ki, kd, tf = 2.0, 3.0, 0.4, 0.02
    block = make_block("pid", params={"kp": kp, "ki": ki, "kd": kd, "tf": tf})
    for s in FREQUENCIES:
        exact = kp + ki / s + kd * s / (tf * s + 1)
        # 2x2 diagonal solve vs direct evaluation: a few ulps of the largest term.
        assert abs(frequency_response(block, s)[0, 0] - exact) < ROUND_OFF * (abs(exact) + kd / tf)


def test_pid_step_response_analytic():
    kp, ki, kd, tf = 2.0, 3.0, 0.4, 0.1
    block = make_block("pid", params={"kp": kp, "ki": ki, "kd": kd, "tf": tf})
    timepts = np.linspace(0.0, 2.0, 21)
    # Unit step error: y = kp + ki t + (kd/tf) exp(-t/tf).
    y = simulate(block, lambda t: np.array([1.0]), timepts)[:, 0]
    np.testing.assert_allclose(y, kp + ki * timepts + kd / tf * np.exp(-timepts / tf),
                               rtol=0, atol=SIMULATION_TOLERANCE)


def test_pid_vector_gains_and_initial_states():
    block = make_block("pid", params={"kp": [1.0, 0.0], "ki": 2.0, "kd": [0.0, 0.5],
                                      "tf": 0.05, "initial_integral": [1.0, -1.0],
                                      "initial_filter": 3.0})
    assert block.n_inputs == block.n_outputs == 2 and block.n_states == 4
    timepts = np.linspace(0.0, 1.0, 11)
    # u = (0, 3): element 0: y = 2 * 1; element 1: integral -1 + 3t, filter at 3
    # (no kick): y = 2 (-1 + 3 t).
    y = simulate(block, lambda t: np.array([0.0, 3.0]), timepts)
    np.testing.assert_allclose(y, np.column_stack([np.full(11, 2.0), 2 * (-1 + 3 * timepts)]),
                               rtol=0, atol=SIMULATION_TOLERANCE)
    assert_pure_functions_are_the_matrices(block)


def test_pid_feedthrough():
    assert make_block("pid", params={"kp": 1.0}).feedthrough_pairs() == [("y", "u")]
    assert make_block("pid", params={"kp": 0.0, "ki": 1.0}).feedthrough_pairs() == []


@pytest.mark.parametrize("params, name", [
    ({"tf": 0.0}, "tf"), ({"tf": -0.01}, "tf"),
    ({"kp": [1.0, 2.0], "ki": [1.0, 2.0, 3.0]}, "kp|ki"),
    ({"kd": "big"}, "kd"),
])
def test_pid_bad_parameters(params, name):
    with pytest.raises(ParameterError, match=rf"block 'C'.*parameter '({name})'"):
        make_block("pid", "C", params)
