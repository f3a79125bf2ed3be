"""Tests of beltsync.numerics.rk: one Runge-Kutta step and its dense output.

Reference values are analytic: exp(sin t) solves y' = y cos t from 1. The simulator's
loop, which does the same arithmetic element by element, is tested through whole runs
in tests/sim (convergence orders, polynomial exactness, the crossing).
"""

import numpy as np
import pytest

from beltsync.numerics import TABLEAUS, dense_output, rk_step

FIXED = list(TABLEAUS)


def cosine_growth(t, y):
    """y' = y cos t; solution exp(sin t) for y(0) = 1."""
    return y * np.cos(t)


def cosine_growth_exact(t):
    return np.exp(np.sin(t))


def log_log_slope(steps, errors):
    """Least-squares slope of log(error) against log(step)."""
    return np.polyfit(np.log(steps), np.log(errors), 1)[0]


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
def test_global_error_order_of_repeated_steps(name, steps_per_second):
    tableau = TABLEAUS[name]
    errors = []
    for n in steps_per_second:
        y = np.array([1.0])
        for i in range(n):              # t = i / n: an integer counter
            y, _ = rk_step(cosine_growth, i / n, y, 1.0 / n, tableau)
        errors.append(abs(y[0] - cosine_growth_exact(1.0)))
    # The slope converges to the order like h; over these ranges it is within 0.15.
    assert abs(log_log_slope(1.0 / np.array(steps_per_second), errors) - tableau.order) < 0.2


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
    tableau = TABLEAUS[name]
    y, previous = np.array([1.0]), None
    for i in range(10):
        t, h = i * 0.1, 0.1
        y_new, stages = rk_step(cosine_growth, t, y, h, tableau)
        sol = dense_output(tableau, t, y, h, stages, y_new, cosine_growth(t + h, y_new))
        if previous is not None:
            # Both interpolants at the shared node: the same value up to the theta = 1
            # round-off of the test above.
            assert abs(previous(t)[0] - sol(t)[0]) < 1e-13
        previous, y = sol, y_new


def test_hermite_without_the_end_derivative_is_refused():
    tableau = TABLEAUS["ode4"]          # not FSAL: its last stage is not f(t + h, y_new)
    y_new, stages = rk_step(cosine_growth, 0.0, np.array([1.0]), 0.1, tableau)
    with pytest.raises(ValueError, match="f_new"):
        dense_output(tableau, 0.0, np.array([1.0]), 0.1, stages, y_new)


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
