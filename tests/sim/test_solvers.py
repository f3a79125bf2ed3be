"""Tests of beltsync.sim.solvers and beltsync.sim.tableaus.

Reference values are analytic: exp(sin t) solves y' = y cos t, t^p solves y' = p t^(p-1),
ln 2 is where y' = -y from 1 crosses 1/2, 1/(1 - t) (y' = y^2) blows up at t = 1, the
linear system is checked against its matrix-exponential solution, and the order
conditions are the rooted-tree values 1/gamma (Hairer, Norsett & Wanner I, II.2, Table 2.2).
Tableau coefficients are also compared with scipy's RK23/RK45, an independent copy.
"""

from fractions import Fraction
import math

import control as ct
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from beltsync.errors import SimulationError
from beltsync.sim import (
    SOLVERS, TABLEAUS, dense_output, fixed_step_method, get_solver, integrate_fixed,
    is_fixed_step, rk_step, solve,
)
from beltsync.sim.tableaus import BogackiShampine, DormandPrince

EPS = np.finfo(float).eps
FIXED = list(TABLEAUS)


def cosine_growth(t, y):
    """y' = y cos t; solution exp(sin t) for y(0) = 1."""
    return y * np.cos(t)


def cosine_growth_exact(t):
    return np.exp(np.sin(t))


def log_log_slope(steps, errors):
    """Least-squares slope of log(error) against log(step)."""
    return np.polyfit(np.log(steps), np.log(errors), 1)[0]


# ---------------------------------------------------------------------------------------
# Order conditions: every rooted tree up to order 5 as (order, value(b, A, c), 1/gamma).
# For the value computed with |b|, |A|, |c| the same expressions bound the round-off.

ORDER_CONDITIONS = [
    (1, lambda b, A, c: b.sum(), 1),
    (2, lambda b, A, c: b @ c, 1 / 2),
    (3, lambda b, A, c: b @ c**2, 1 / 3),
    (3, lambda b, A, c: b @ A @ c, 1 / 6),
    (4, lambda b, A, c: b @ c**3, 1 / 4),
    (4, lambda b, A, c: b @ (c * (A @ c)), 1 / 8),
    (4, lambda b, A, c: b @ A @ c**2, 1 / 12),
    (4, lambda b, A, c: b @ A @ A @ c, 1 / 24),
    (5, lambda b, A, c: b @ c**4, 1 / 5),
    (5, lambda b, A, c: b @ (c**2 * (A @ c)), 1 / 10),
    (5, lambda b, A, c: b @ (c * (A @ c**2)), 1 / 15),
    (5, lambda b, A, c: b @ (c * (A @ A @ c)), 1 / 30),
    (5, lambda b, A, c: b @ (A @ c) ** 2, 1 / 20),
    (5, lambda b, A, c: b @ A @ c**3, 1 / 20),
    (5, lambda b, A, c: b @ A @ (c * (A @ c)), 1 / 40),
    (5, lambda b, A, c: b @ A @ A @ c**2, 1 / 60),
    (5, lambda b, A, c: b @ A @ A @ A @ c, 1 / 120),
]


def order_condition_residuals(b, A, c, order):
    """(residual, round-off bound) of every condition of exactly `order`."""
    rows = []
    for tree_order, value, expected in ORDER_CONDITIONS:
        if tree_order == order:
            scale = value(np.abs(b), np.abs(A), np.abs(c))
            # Each condition is <= 5 nested dot products over <= 7 stages of rounded
            # coefficients: |error| <= (5 * 7 + 5) u * scale < 64 eps * scale.
            rows.append((value(b, A, c) - expected, 64 * EPS * max(scale, 1.0)))
    return rows


@pytest.mark.parametrize("name", FIXED)
def test_tableau_shapes_and_consistency(name):
    tableau = TABLEAUS[name]
    n = tableau.n_stages
    assert tableau.A.shape == (n, n) and tableau.B.shape == (n,) and tableau.C.shape == (n,)
    assert not tableau.A.flags.writeable
    # Strictly lower triangular: explicit method (exact zeros, no tolerance needed).
    assert np.all(np.triu(tableau.A) == 0.0)
    # Row sums of A are C: sums of <= 6 rationals, rounding <= 6 u * max|A| ~ 1e-14.
    np.testing.assert_allclose(tableau.A.sum(axis=1), tableau.C, rtol=0, atol=32 * EPS * 12)
    # sum(B) == 1: <= 7 terms of size <= 1, rounding <= 7 u.
    assert abs(tableau.B.sum() - 1.0) <= 8 * EPS


@pytest.mark.parametrize("name", FIXED)
def test_order_conditions_hold_to_the_order_and_not_beyond(name):
    tableau = TABLEAUS[name]
    for order in range(1, tableau.order + 1):
        for residual, bound in order_condition_residuals(tableau.B, tableau.A, tableau.C,
                                                         order):
            assert abs(residual) <= bound, (order, residual)
    if tableau.order < 5:
        beyond = order_condition_residuals(tableau.B, tableau.A, tableau.C,
                                           tableau.order + 1)
        # An order-(p+1) condition fails by a rational of order 1/gamma >= 1/120.
        assert max(abs(residual) for residual, _ in beyond) > 1e-3


@pytest.mark.parametrize("tableau", [BogackiShampine, DormandPrince])
def test_fsal_and_embedded_error_weights(tableau):
    assert tableau.fsal
    assert np.array_equal(tableau.A[-1], tableau.B) and tableau.C[-1] == 1.0
    assert tableau.B[-1] == 0.0
    # sum(E) == 0 (both weight sets sum to 1): <= 7 terms of size < 0.1, rounding ~1e-17.
    assert abs(tableau.E.sum()) <= 8 * EPS
    embedded = tableau.B + tableau.E
    for order in range(1, tableau.error_estimator_order + 1):
        for residual, bound in order_condition_residuals(embedded, tableau.A, tableau.C,
                                                         order):
            assert abs(residual) <= bound
    beyond = order_condition_residuals(embedded, tableau.A, tableau.C, tableau.order)
    # The embedded method is of lower order: some order-p condition fails by >> round-off.
    assert max(abs(residual) for residual, _ in beyond) > 1e-4


def test_tableaus_match_scipy():
    # scipy keeps the FSAL stage outside A, B, C; the same rational literals give the
    # same doubles, so equality is exact.
    rk45, rk23 = scipy.integrate.RK45, scipy.integrate.RK23
    assert np.array_equal(DormandPrince.A[:6, :5], rk45.A)
    assert np.array_equal(DormandPrince.B[:6], rk45.B)
    assert np.array_equal(DormandPrince.C[:6], rk45.C)
    assert np.array_equal(DormandPrince.E, rk45.E)
    assert np.array_equal(DormandPrince.P, rk45.P)
    assert np.array_equal(BogackiShampine.A[:3, :3], rk23.A)
    assert np.array_equal(BogackiShampine.B[:3], rk23.B)
    assert np.array_equal(BogackiShampine.E, rk23.E)


@pytest.mark.parametrize("theta", [0.1, 0.3, 0.5, 0.8, 1.0])
def test_dormand_prince_continuous_extension_is_fourth_order(theta):
    # Weights b_i(theta) = sum_j P[i, j] theta^(j+1) satisfy the order conditions with
    # right-hand sides theta^k / gamma up to k = 4 (Hairer I, II.6, Eq. 6.11).
    weights = DormandPrince.P @ theta ** np.arange(1, 5)
    A, C = DormandPrince.A, DormandPrince.C
    for tree_order, value, expected in ORDER_CONDITIONS:
        if tree_order <= 4:
            scale = value(np.abs(weights), np.abs(A), np.abs(C))
            # P entries are ~10: 64 eps of the absolute-value scale as above.
            assert abs(value(weights, A, C) - expected * theta**tree_order) <= \
                64 * EPS * max(scale, 1.0)
    if theta == 1.0:
        # At theta = 1 the extension reduces to B: sums of four entries up to ~20 each.
        np.testing.assert_allclose(weights, DormandPrince.B, rtol=0, atol=64 * EPS * 20)


# ---------------------------------------------------------------------------------------
# The step function


@pytest.mark.parametrize("name", FIXED)
def test_rk_step_counts_calls_and_reuses_k0(name):
    tableau = TABLEAUS[name]
    calls = []

    def fun(t, y):
        calls.append(t)
        return cosine_growth(t, y)

    y = np.array([1.2, -0.4])
    fresh, stages = rk_step(fun, 0.3, y, 0.1, tableau)
    assert len(calls) == tableau.n_stages and stages.shape == (tableau.n_stages, 2)
    calls.clear()
    reused, _ = rk_step(fun, 0.3, y, 0.1, tableau, k0=cosine_growth(0.3, y))
    assert len(calls) == tableau.n_stages - 1
    assert np.array_equal(fresh, reused)  # same arithmetic, bit for bit
    if tableau.fsal:
        # The last stage is f(t + h, y_new): same call, same bits.
        assert np.array_equal(stages[-1], cosine_growth(0.3 + 0.1, fresh))


@pytest.mark.parametrize("name, steps_per_second", [
    # Step ranges: in the asymptotic range (successive error ratios within 3% of 2^p)
    # and with the smallest error >= 1e-12, far above the ~1e-15 round-off of 50 steps.
    ("ode1", [20, 40, 80, 160]),
    ("ode2", [20, 40, 80, 160]),
    ("ode3", [20, 40, 80, 160]),
    ("ode4", [10, 20, 40, 80]),
    ("ode5", [6, 12, 24, 48]),
])
def test_global_error_order(name, steps_per_second):
    steps = 1.0 / np.array(steps_per_second)
    errors = [abs(integrate_fixed(cosine_growth, (0.0, 1.0), [1.0], step, name)
                  .stop_state[0] - cosine_growth_exact(1.0)) for step in steps]
    # The slope converges to the order like h; over these ranges it is within 0.15.
    assert abs(log_log_slope(steps, errors) - TABLEAUS[name].order) < 0.2


@pytest.mark.parametrize("name", FIXED)
def test_polynomial_of_the_order_is_exact(name):
    order = TABLEAUS[name].order

    def power(degree):
        return lambda t, y: np.array([degree * t ** (degree - 1)])

    exact = integrate_fixed(power(order), (0.0, 1.0), [0.0], 0.1, name)
    # 10 steps, each adding ~n_stages terms below 1 with rounding u: < 1e-14 in all.
    assert abs(exact.stop_state[0] - 1.0) < 1e-14
    inexact = integrate_fixed(power(order + 1), (0.0, 1.0), [0.0], 0.1, name)
    # Degree p + 1 is not integrated exactly: quadrature error ~ h^p / (p + 1)! >= 1e-9.
    assert abs(inexact.stop_state[0] - 1.0) > 1e-9


# ---------------------------------------------------------------------------------------
# Dense output


@pytest.mark.parametrize("name", FIXED)
def test_dense_output_matches_the_step_ends(name):
    tableau = TABLEAUS[name]
    y = np.array([1.3, 0.2])
    y_new, stages = rk_step(cosine_growth, 0.3, y, 0.2, tableau)
    sol = dense_output(tableau, 0.3, y, 0.2, stages, y_new, cosine_growth(0.5, y_new))
    # theta = 0 gives y exactly (every other term is multiplied by 0).
    assert np.array_equal(sol(0.3), y)
    # theta = 1: Hermite is exact; Dormand-Prince sums stages.T @ P @ 1, which equals
    # B only to round-off: h * |stages| * 64 eps * 20 < 1e-13.
    np.testing.assert_allclose(sol(0.5), y_new, rtol=0, atol=1e-13)
    assert sol(np.array([0.3, 0.4, 0.5])).shape == (2, 3)


@pytest.mark.parametrize("name", FIXED)
def test_dense_output_is_continuous_across_steps(name):
    solver = fixed_step_method(name, 0.1)(cosine_growth, 0.0, np.array([1.0]), 1.0)
    previous = None
    while solver.status == "running":
        solver.step()
        sol = solver.dense_output()
        if previous is not None:
            # Both interpolants at the shared node: the same value up to the theta = 1
            # round-off of the test above.
            assert abs(previous(solver.t_old)[0] - sol(solver.t_old)[0]) < 1e-13
        previous = sol


@pytest.mark.parametrize("name, order", [
    # Local error of the interpolant in a step from the exact state: cubic Hermite is
    # O(h^4) with exact end data, and y_new carries the step's O(h^(p+1)) local error,
    # so min(p + 1, 4); Dormand-Prince's continuous extension is 4th order, O(h^5).
    ("ode1", 2), ("ode2", 3), ("ode3", 4), ("ode4", 4), ("ode5", 5),
])
def test_dense_output_error_order(name, order):
    tableau = TABLEAUS[name]
    t0, thetas = 0.3, np.linspace(0.05, 0.95, 19)
    steps = np.array([0.1, 0.05, 0.025, 0.0125])
    errors = []
    for h in steps:
        y = np.array([cosine_growth_exact(t0)])
        y_new, stages = rk_step(cosine_growth, t0, y, h, tableau)
        sol = dense_output(tableau, t0, y, h, stages, y_new, cosine_growth(t0 + h, y_new))
        times = t0 + thetas * h
        errors.append(np.max(np.abs(sol(times)[0] - cosine_growth_exact(times))))
    # Smallest error ~2e-13 (ode5) >> 1e-16 round-off; the fit is within 0.1 here.
    assert abs(log_log_slope(steps, errors) - order) < 0.2


# ---------------------------------------------------------------------------------------
# The fixed-step driver


def decay(t, y):
    return -y


def below_half(t, y):
    return y[0] - 0.5


def test_stop_event_found_at_ln2():
    result = integrate_fixed(decay, (0.0, 5.0), [1.0], 1e-3, "ode5", event=below_half)
    assert result.reason == "event"
    # ode5 at h = 1e-3: global error ~h^5 = 1e-15 and interpolation error ~h^5; brentq
    # to 1e-14. 1e-12 leaves a margin (the brief asks for 1e-9).
    assert abs(result.stop_time - math.log(2)) < 1e-12
    assert result.times[-1] == result.stop_time
    assert abs(result.stop_state[0] - 0.5) < 1e-12  # same error budget, |y'| = 0.5
    assert np.all(result.times[:-1] < result.stop_time)


def test_stop_event_with_hermite_interpolation():
    result = integrate_fixed(decay, (0.0, 5.0), [1.0], 1e-3, "ode4", event=below_half)
    # ode4 global error ~h^4/120 ~ 1e-14; Hermite local error ~h^4/384 ~ 3e-15.
    assert abs(result.stop_time - math.log(2)) < 1e-11


def test_event_exactly_on_a_node_and_at_the_start():
    on_node = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.25, "ode1",
                              event=lambda t, y: 0.5 - t)
    # 0.25 and 0.5 are binary fractions, the event is exactly 0 at the node t = 0.5.
    assert on_node.stop_time == 0.5 and list(on_node.times) == [0.0, 0.25, 0.5]
    at_start = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.25, "ode1",
                               event=lambda t, y: y[0] - 2.0)
    assert at_start.reason == "event" and at_start.stop_time == 0.0
    assert at_start.n_steps == 0


def test_blow_up_ends_cleanly():
    step = 1e-3
    with np.errstate(over="ignore", invalid="ignore"):
        result = integrate_fixed(lambda t, y: y**2, (0.0, 2.0), [1.0], step, "ode5")
    assert result.reason == "nonfinite"
    assert np.all(np.isfinite(result.states)) and np.isfinite(result.stop_state).all()
    # y = 1/(1 - t) is tracked while h*y << 1 (until ~1 - h); once h*y > 1 each step
    # multiplies y by ~(h*y)^32 and overflows 1e308 in a few steps.
    assert 1 - 3 * step <= result.stop_time <= 1 + 10 * step
    assert f"t = {result.stop_time:.10g} s" in result.message
    assert result.times[-1] == result.stop_time


def test_overflow_error_ends_cleanly():
    # y' = e^y from 0: y = -ln(1 - t); math.exp raises OverflowError once y > 709.
    result = integrate_fixed(lambda t, y: [math.exp(y[0])], (0.0, 2.0), [0.0], 1e-3)
    assert result.reason == "nonfinite" and "OverflowError" in result.message
    assert np.all(np.isfinite(result.states))
    assert 0.99 < result.stop_time < 1.01  # as above: the blow-up is at t = 1


def test_times_use_an_integer_step_counter():
    t0, step, n_steps = 0.3, 1e-4, 100_000
    result = integrate_fixed(lambda t, y: np.zeros(1), (t0, t0 + 10.0), [0.0], step,
                             "ode1")
    assert result.n_steps == n_steps and result.reason == "stop_time"
    expected = [t0 + n * step for n in range(n_steps)]
    assert result.times[:-1].tolist() == expected  # bit for bit
    assert result.times[-1] == t0 + 10.0  # the last step ends on the stop time
    # Against exact rational arithmetic on the same doubles: two roundings, so within
    # one ulp of t (2 ulp of 10.3 is 3.6e-15). A summed float clock drifts well past it.
    exact_end = Fraction(t0) + (n_steps - 1) * Fraction(step)
    ulp = math.ulp(float(exact_end))
    assert abs(Fraction(result.times[-2]) - exact_end) <= ulp
    summed = t0
    for _ in range(n_steps - 1):
        summed += step
    assert abs(Fraction(summed) - exact_end) > 10 * ulp  # the test can tell the two apart


def test_last_step_is_shortened_to_the_stop_time():
    result = integrate_fixed(decay, (0.0, 0.105), [1.0], 0.01, "ode4")
    assert result.times[-1] == 0.105 and len(result.times) == 12
    # The shortened step: 0.005 up to the round-off of 0.1 + 0.005.
    assert abs(np.diff(result.times)[-1] - 0.005) < 1e-15


@pytest.mark.parametrize("name, evaluations_per_step", [
    ("ode1", 1), ("ode2", 2), ("ode3", 3), ("ode4", 4), ("ode5", 6),
])
def test_function_evaluations_per_step(name, evaluations_per_step):
    # FSAL (ode3, ode5) and k0 reuse: one fewer than n_stages for FSAL tableaus, and
    # the first stage is never recomputed; plus one call at the start.
    result = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.01, name)
    assert result.n_steps == 100
    assert result.nfev == 1 + evaluations_per_step * 100


def test_record_keeps_every_nth_step_and_the_end():
    result = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.01, "ode5", record=30)
    assert result.times.tolist() == [0.0 + n * 0.01 for n in (0, 30, 60, 90)] + [1.0]
    assert result.states.shape == (1, 5)
    full = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.01, "ode5")
    assert np.array_equal(result.states, full.states[:, [0, 30, 60, 90, 100]])


# ---------------------------------------------------------------------------------------
# Adapters


def test_solve_ivp_adapter_gives_the_fixed_step_answer():
    method = fixed_step_method("ode5", 1e-2)
    sol = scipy.integrate.solve_ivp(cosine_growth, (0.0, 1.0), [1.0], method=method)
    fixed = integrate_fixed(cosine_growth, (0.0, 1.0), [1.0], 1e-2, "ode5")
    assert sol.success
    assert np.array_equal(sol.t, fixed.times) and np.array_equal(sol.y, fixed.states)
    # Between nodes, through the dense output: ode5 at h = 1e-2 is accurate to ~1e-13.
    t_eval = np.linspace(0.0, 1.0, 37)
    dense = scipy.integrate.solve_ivp(cosine_growth, (0.0, 1.0), [1.0], method=method,
                                      t_eval=t_eval)
    np.testing.assert_allclose(dense.y[0], cosine_growth_exact(t_eval), rtol=0, atol=1e-11)


def test_solve_ivp_adapter_warns_about_tolerances():
    with pytest.warns(UserWarning, match="fixed-step"):
        scipy.integrate.solve_ivp(decay, (0.0, 0.1), [1.0],
                                  method=fixed_step_method("ode4", 1e-2), rtol=1e-9)


def test_input_output_response_adapter_matches_matrix_exponential():
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    B = np.array([[0.0], [1.0]])
    system = ct.ss(A, B, np.eye(2), np.zeros((2, 1)))
    timepts = np.linspace(0.0, 2.0, 201)
    initial_state = np.array([1.0, 0.0])
    response = ct.input_output_response(
        system, timepts, np.ones_like(timepts), initial_state,
        solve_ivp_method=fixed_step_method("ode4", 1e-3))
    # Unit step input: x(t) = e^(At) x0 + A^-1 (e^(At) - I) B.
    exact = np.array([
        scipy.linalg.expm(A * t) @ initial_state
        + np.linalg.solve(A, (scipy.linalg.expm(A * t) - np.eye(2)) @ B[:, 0])
        for t in timepts]).T
    # RK4 global error ~ t |lambda|^5 h^4 / 120 ~ 5e-13 at h = 1e-3 (|lambda| = 2).
    np.testing.assert_allclose(response.states, exact, rtol=0, atol=1e-11)
    fixed = integrate_fixed(lambda t, x: A @ x + B[:, 0], (0.0, 2.0), initial_state,
                            1e-3, "ode4")
    # timepts are nodes up to round-off; Hermite evaluated within 1e-13 of a node moves
    # by <= 1e-13 * |x'| ~ 1e-13.
    np.testing.assert_allclose(response.states, fixed.states[:, ::10], rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------
# One interface, variable-step solvers, registry and errors


@pytest.mark.parametrize("name", ["RK45", "DOP853", "LSODA"])
def test_variable_step_solvers(name):
    result = solve(cosine_growth, (0.0, 2.0), [1.0], name, rtol=1e-10, atol=1e-12,
                   step=0.1)
    assert result.reason == "stop_time" and result.method == name
    assert result.times[-1] == 2.0
    # Tolerance-controlled global error is not bounded by rtol; for this smooth,
    # non-stiff, unit-size problem it stays within 1000 * rtol.
    np.testing.assert_allclose(result.states[0], cosine_growth_exact(result.times),
                               rtol=1e-7)
    assert np.all(np.diff(result.times) <= 0.1 + 1e-12)  # step is the max step


def test_variable_step_event_and_failure():
    result = solve(decay, (0.0, 5.0), [1.0], "rk45", rtol=1e-10, atol=1e-12,
                   event=below_half)
    # RK45's dense output and global error are both ~rtol-sized.
    assert result.reason == "event" and abs(result.stop_time - math.log(2)) < 1e-8
    with np.errstate(over="ignore", invalid="ignore"):
        failed = solve(lambda t, y: y**2, (0.0, 2.0), [1.0], "RK45")
    assert failed.reason == "failed" and np.all(np.isfinite(failed.states))


def test_solve_delegates_fixed_names():
    by_solve = solve(decay, (0.0, 1.0), [1.0], "ODE5", step=0.01)
    direct = integrate_fixed(decay, (0.0, 1.0), [1.0], 0.01, "ode5")
    assert by_solve.method == "ode5" and np.array_equal(by_solve.states, direct.states)


def test_registry():
    assert set(SOLVERS) == {"ode1", "ode2", "ode3", "ode4", "ode5", "RK45", "DOP853",
                            "LSODA"}
    assert get_solver("Ode5") == ("ode5", DormandPrince)
    assert is_fixed_step("ode3") and not is_fixed_step("LSODA")


@pytest.mark.parametrize("name, suggestion", [
    ("ode45", "RK45"), ("rk54", "RK45"), ("ode6", None), ("dop835", "DOP853"),
])
def test_unknown_solver_suggests_the_closest(name, suggestion):
    with pytest.raises(SimulationError) as error:
        get_solver(name)
    text = str(error.value)
    assert repr(name) in text and "expected one of" in text
    if suggestion is not None:
        assert f"did you mean {suggestion!r}" in text
    else:
        assert "did you mean 'ode" in text


def test_unknown_solver_without_a_close_name():
    with pytest.raises(SimulationError) as error:
        solve(decay, (0.0, 1.0), [1.0], "euler-maruyama", step=0.1)
    assert "did you mean" not in str(error.value) and "ode5" in str(error.value)


@pytest.mark.parametrize("step", [0.0, -1e-4, math.nan, math.inf, "fast", True, None])
def test_bad_step_is_rejected(step):
    with pytest.raises(SimulationError) as error:
        solve(decay, (0.0, 1.0), [1.0], "ode5", step=step)
    assert "step" in str(error.value)
    if step is not None:
        assert repr(step) in str(error.value)


@pytest.mark.parametrize("arguments, field", [
    (dict(t_span=(1.0, 0.0)), "t_span"),
    (dict(t_span=(0.0, math.inf)), "t_span"),
    (dict(y0=[math.nan]), "initial_state"),
    (dict(y0=[[1.0, 2.0]]), "initial_state"),
    (dict(record=0), "record"),
    (dict(record=1.5), "record"),
])
def test_bad_arguments_are_rejected(arguments, field):
    call = dict(t_span=(0.0, 1.0), y0=[1.0], record=1) | arguments
    with pytest.raises(SimulationError) as error:
        integrate_fixed(decay, call["t_span"], call["y0"], 0.1, "ode4",
                        record=call["record"])
    assert error.value.field == field and field in str(error.value)


def test_fixed_step_method_rejects_variable_step_solvers():
    with pytest.raises(SimulationError, match="variable steps"):
        fixed_step_method("RK45", 1e-3)
