"""Tests of beltsync.numerics.tableaus: the Butcher tableaus of ode1..ode5.

The order conditions are the rooted-tree values 1/gamma (Hairer, Norsett & Wanner I,
II.2, Table 2.2); tableau coefficients are also compared with scipy's RK23/RK45, an
independent copy.
"""

import numpy as np
import pytest
import scipy.integrate

from beltsync.numerics import TABLEAUS
from beltsync.numerics.tableaus import BogackiShampine, DormandPrince

EPS = np.finfo(float).eps
FIXED = list(TABLEAUS)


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
