"""Tests of the two-link arm's kinematics, dynamics and blocks (paper Sections 3-4).

Independent references: the complex-number form of Eq. 1, central finite differences,
the kinetic energy of the two rigid links written from first principles, Eqs. 12-13 typed
from the paper, energy balance along tight solve_ivp (DOP853) solutions, and the joint
angles printed in docs/paper.md / Table 3.
"""

import math
from collections import namedtuple

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from beltsync.errors import ParameterError
from beltsync.primitives import make_block
from beltsync_assembly_line.blocks.arm_model import (
    TABLE_1,
    UnreachablePointError,
    coriolis_friction_matrix,
    forward_dynamics,
    forward_kinematics,
    friction_matrix,
    inverse_dynamics,
    inverse_kinematics,
    kinetic_energy,
    mass_matrix,
    mass_matrix_derivative,
    mass_matrix_determinant,
    tip_jacobian,
    tip_jacobian_derivative,
    tip_velocity,
)

Arm = namedtuple("Arm", "a1 a2 d1 d2 m1 m2 Ic1 Ic2 b1 b2 friction friction_coupling")
# the share of b2 in h12 (Eq. 11) for each friction form, written out by hand
COUPLING = {"paper": 1.0, "physical": 0.0}


def random_arm(rng, friction="paper", b=None):
    """Arm parameters drawn far from Table 1 (Ic1 != Ic2, a1 != a2, d_i != a_i / 2)."""
    a1, a2 = rng.uniform(0.3, 2.0, 2)
    return Arm(a1=a1, a2=a2, d1=rng.uniform(0.1, 1.0) * a1, d2=rng.uniform(0.1, 1.0) * a2,
               m1=rng.uniform(0.5, 20.0), m2=rng.uniform(0.5, 20.0),
               Ic1=rng.uniform(0.01, 3.0), Ic2=rng.uniform(0.01, 3.0),
               b1=rng.uniform(0.0, 1.0) if b is None else b,
               b2=rng.uniform(0.0, 1.0) if b is None else b, friction=friction,
               friction_coupling=COUPLING[friction])


def trajectory(t):
    """A smooth joint trajectory theta(t) (rad) with its rate (rad/s)."""
    theta = np.array([0.3 + 1.7 * t + 0.4 * math.sin(3.0 * t), -2.0 + 0.9 * math.cos(2.0 * t)])
    theta_dot = np.array([1.7 + 1.2 * math.cos(3.0 * t), -1.8 * math.sin(2.0 * t)])
    return theta, theta_dot


def central_difference(f, t, h):
    return (f(t + h) - f(t - h)) / (2.0 * h)


# -- Table 1 defaults ----------------------------------------------------------------
def test_defaults_are_table_1():
    p = make_block("two_link_arm").params
    # values typed from the paper's Table 1
    expected = dict(a1=1.25, a2=1.25, d1=0.625, d2=0.625, m1=10.0, m2=10.0,
                    Ic1=1.302, Ic2=1.302, b1=0.001, b2=0.001)
    for name, value in expected.items():
        assert getattr(p, name) == value, name
    assert p.friction == "paper"
    np.testing.assert_array_equal(p.theta_dot0, [0.0, 0.0])
    # default start posture: configuration 1 (docs/paper.md), printed to 3 decimals (half a
    # unit of the last printed digit is the rounding the print allows)
    assert np.all(np.abs(np.degrees(p.theta0) - [-61.430, -147.140]) <= 0.0005)


# -- kinematics ----------------------------------------------------------------------
def test_forward_kinematics_equals_complex_form_of_eq_1():
    rng = np.random.default_rng(1)
    for _ in range(50):
        p = random_arm(rng)
        theta = rng.uniform(-4.0, 4.0, 2)
        r_P = p.a1 * np.exp(1j * theta[0]) + p.a2 * np.exp(1j * (theta[0] + theta[1]))
        # two round-off-level evaluations of the same trig sums (|r_P| <= 4 m)
        np.testing.assert_allclose(forward_kinematics(theta, p), [r_P.real, r_P.imag],
                                   rtol=0, atol=1e-14)


def test_jacobian_equals_central_differences():
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(50):
        p = random_arm(rng)
        theta = rng.uniform(-4.0, 4.0, 2)
        numeric = np.column_stack([
            (forward_kinematics(theta + h * e, p) - forward_kinematics(theta - h * e, p))
            / (2 * h) for e in np.eye(2)])
        # truncation h^2/6 * |f'''| <= 1e-12 * 4 m; round-off eps * |f| / h ~ 2e-16 * 4 / 1e-6
        # ~ 1e-9 m/rad: 1e-8 leaves a factor 10
        np.testing.assert_allclose(tip_jacobian(theta, p), numeric, rtol=0, atol=1e-8)


def test_tip_velocity_is_jacobian_times_rates():
    p = TABLE_1
    h = 1e-6
    for t in np.linspace(0.0, 3.0, 7):
        theta, theta_dot = trajectory(t)
        numeric = central_difference(lambda s: forward_kinematics(trajectory(s)[0], p), t, h)
        # |p_P| <= 2.5 m and |d/dt| <= ~10: truncation h^2/6 * |d^3 p_P/dt^3| ~ 1e-12 * 50,
        # round-off ~ 2e-16 * 2.5 / 1e-6 ~ 5e-10 m/s; 1e-8 leaves a factor 20
        np.testing.assert_allclose(tip_velocity(theta, theta_dot, p), numeric, atol=1e-8)


def test_jacobian_derivative_equals_derivative_along_a_trajectory():
    rng = np.random.default_rng(3)
    h = 1e-5
    for _ in range(5):
        p = random_arm(rng)
        for t in np.linspace(0.0, 3.0, 7):
            theta, theta_dot = trajectory(t)
            numeric = central_difference(lambda s: tip_jacobian(trajectory(s)[0], p), t, h)
            # d/dt J(theta(t)) by the chain rule, as central differences in t: truncation
            # h^2/6 * |d^3 J/dt^3| ~ 1.7e-11 * (4 m * 3^3 rad/s^3) ~ 2e-9; round-off
            # 2e-16 * 4 / 1e-5 ~ 1e-10; 1e-7 leaves a factor ~50
            np.testing.assert_allclose(tip_jacobian_derivative(theta, theta_dot, p), numeric,
                                       rtol=0, atol=1e-7)


@pytest.mark.parametrize("branch", ["up", "down"])
@pytest.mark.parametrize("lengths", [(1.25, 1.25), (1.25, 0.8), (0.6, 1.4)])
def test_forward_of_inverse_kinematics_is_identity_on_the_annulus(branch, lengths):
    p = Arm(*lengths, 0.5, 0.5, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, "paper", 1.0)
    inner, outer = abs(p.a1 - p.a2), p.a1 + p.a2
    for r in np.linspace(inner, outer, 13):
        for angle in np.linspace(-math.pi, math.pi, 25):
            p_P = np.array([r * math.cos(angle), r * math.sin(angle)])
            theta = inverse_kinematics(p_P, p, branch=branch)
            # round-off of a few operations on lengths <= 2.5 m; on the boundary circles the
            # sqrt(1 - cos^2) amplifies round-off in theta2 to ~1e-8 rad, but there the tip is
            # stationary in theta2, so the position error stays ~1e-15 m: 1e-12 m is ample
            np.testing.assert_allclose(forward_kinematics(theta, p), p_P, rtol=0, atol=1e-12)
            if branch == "up":
                assert -math.pi <= theta[1] <= 0.0
            else:
                assert 0.0 <= theta[1] <= math.pi
            assert -math.pi < theta[0] <= math.pi


@pytest.mark.parametrize("p_P, printed_degrees", [
    ((-0.5, -0.5), (-61.430, -147.140)),   # docs/paper.md / Table 3, configurations 1-3
    ((-1.0, -0.5), (-90.000, -126.870)),   # docs/paper.md / Table 3, configurations 4-5
])
def test_start_postures_of_table_3(p_P, printed_degrees):
    theta = inverse_kinematics(p_P, TABLE_1, branch="up")
    # printed to 3 decimals: the exact value lies within half a unit of the last digit
    assert np.all(np.abs(np.degrees(theta) - printed_degrees) <= 0.0005)


def test_down_branch_mirrors_the_elbow():
    theta_up = inverse_kinematics((-0.5, -0.5), TABLE_1, branch="up")
    theta_down = inverse_kinematics((-0.5, -0.5), TABLE_1, branch="down")
    # the mirror posture has the opposite relative elbow angle (round-off only)
    assert theta_down[1] == pytest.approx(-theta_up[1], abs=1e-12)
    assert theta_down[0] != pytest.approx(theta_up[0], abs=1e-3)


@pytest.mark.parametrize("p_P", [(3.0, 0.0), (0.0, -2.5000001), (0.1, 0.2)])
def test_unreachable_point_raises_naming_it_and_the_annulus(p_P):
    p = Arm(1.25, 0.8, 0.5, 0.4, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, "paper", 1.0)
    if math.hypot(*p_P) > 2.05:
        p = Arm(1.25, 1.25, 0.5, 0.4, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, "paper", 1.0)
    with pytest.raises(UnreachablePointError) as info:
        inverse_kinematics(p_P, p)
    message = str(info.value)
    assert f"({p_P[0]:g}, {p_P[1]:g})" in message
    assert "|a1 - a2|" in message and "a1 + a2" in message
    assert f"{abs(p.a1 - p.a2):g}" in message and f"{p.a1 + p.a2:g}" in message
    assert isinstance(info.value, ParameterError) and isinstance(info.value, ValueError)


def test_unknown_branch_raises():
    with pytest.raises(ValueError, match="branch"):
        inverse_kinematics((1.0, 0.0), TABLE_1, branch="left")


# -- mass matrix ---------------------------------------------------------------------
def kinetic_energy_first_principles(theta, theta_dot, p):
    """KE of two rigid links from the velocities of C1, C2 and the link rotation rates."""
    t1, t12 = theta[0], theta[0] + theta[1]
    w1, w12 = theta_dot[0], theta_dot[0] + theta_dot[1]
    v_C1 = p.d1 * w1 * np.array([-math.sin(t1), math.cos(t1)])
    v_C2 = (p.a1 * w1 * np.array([-math.sin(t1), math.cos(t1)])
            + p.d2 * w12 * np.array([-math.sin(t12), math.cos(t12)]))
    return 0.5 * (p.m1 * v_C1 @ v_C1 + p.Ic1 * w1 ** 2 + p.m2 * v_C2 @ v_C2 + p.Ic2 * w12 ** 2)


def test_mass_matrix_equals_kinetic_energy_of_the_links():
    rng = np.random.default_rng(4)
    for _ in range(30):
        p = random_arm(rng)
        theta = rng.uniform(-4.0, 4.0, 2)
        e1, e2 = np.eye(2)
        ke = lambda rates: kinetic_energy_first_principles(theta, rates, p)  # noqa: E731
        # polarisation of the quadratic form 0.5 theta_dot^T M theta_dot
        expected = np.array([[2 * ke(e1), ke(e1 + e2) - ke(e1) - ke(e2)],
                             [ke(e1 + e2) - ke(e1) - ke(e2), 2 * ke(e2)]])
        # round-off on entries up to ~200 kg*m^2 (a few eps relative)
        np.testing.assert_allclose(mass_matrix(theta, p), expected, rtol=1e-12, atol=1e-12)
        rates = rng.uniform(-5.0, 5.0, 2)
        assert kinetic_energy(theta, rates, p) == pytest.approx(
            kinetic_energy_first_principles(theta, rates, p), rel=1e-12)  # round-off


def test_mass_matrix_symmetric_positive_definite_with_det_of_eq_17():
    rng = np.random.default_rng(5)
    arms = [TABLE_1] + [random_arm(rng) for _ in range(20)]
    for p in arms:
        for theta2 in np.linspace(-math.pi, math.pi, 37):
            theta = np.array([rng.uniform(-3, 3), theta2])
            M = mass_matrix(theta, p)
            assert M[0, 1] == M[1, 0]
            assert np.all(np.linalg.eigvalsh(M) > 0)
            # det of a 2x2 with entries <= ~200: round-off of the products, a few eps
            assert mass_matrix_determinant(theta, p) == pytest.approx(np.linalg.det(M),
                                                                      rel=1e-10)


def eq_17_as_printed(theta2, p):
    return (p.Ic1 * (p.m1 * p.d1 ** 2 + p.m2 * p.d2 ** 2 + p.Ic2)
            + p.m2 * p.a1 ** 2 * (p.m2 * p.d2 ** 2 * math.sin(theta2) ** 2 + p.Ic2)
            + p.m1 * p.m2 * p.d1 ** 2 * p.d2 ** 2)


def test_eq_17_as_printed_holds_for_table_1_and_fails_for_unequal_inertias():
    for theta2 in np.linspace(-math.pi, math.pi, 37):
        theta = np.array([0.0, theta2])
        # Table 1 has Ic1 == Ic2, where the printed form is right (round-off only)
        assert mass_matrix_determinant(theta, TABLE_1) == pytest.approx(
            eq_17_as_printed(theta2, TABLE_1), rel=1e-12)
    p = TABLE_1._replace(Ic1=0.5, Ic2=2.0)
    theta = np.array([0.0, -1.0])
    # the misprint Ic1*m1*d1^2 for Ic2*m1*d1^2 shows as (Ic1 - Ic2) m1 d1^2 = -5.86 (kg m^2)^2
    assert eq_17_as_printed(-1.0, p) - np.linalg.det(mass_matrix(theta, p)) == pytest.approx(
        (p.Ic1 - p.Ic2) * p.m1 * p.d1 ** 2, rel=1e-9)


def test_mass_matrix_derivative_along_a_trajectory():
    rng = np.random.default_rng(6)
    h = 1e-5
    for _ in range(5):
        p = random_arm(rng)
        for t in np.linspace(0.0, 3.0, 7):
            theta, theta_dot = trajectory(t)
            numeric = central_difference(lambda s: mass_matrix(trajectory(s)[0], p), t, h)
            # |M| <= ~200 kg m^2: round-off 2e-16 * 200 / 1e-5 ~ 4e-9; truncation
            # h^2/6 * |d^3 M/dt^3| ~ 1.7e-11 * (m2 a1 d2 <= 80) * 3^3 ~ 4e-8; 1e-6 leaves ~20
            np.testing.assert_allclose(mass_matrix_derivative(theta, theta_dot, p), numeric,
                                       rtol=0, atol=1e-6)


# -- equations of motion ---------------------------------------------------------------
def eqs_12_13(theta, theta_dot, theta_ddot, p, friction):
    """Eqs. 12-13 typed from the paper; "physical" moves b2*theta2_dot out of T1."""
    (_, t2), (w1, w2), (a1_, a2_) = theta, theta_dot, theta_ddot
    k = p.m2 * p.a1 * p.d2
    c2, s2 = math.cos(t2), math.sin(t2)
    T1 = ((p.m1 * p.d1 ** 2 + p.m2 * (p.a1 ** 2 + p.d2 ** 2 + 2 * p.a1 * p.d2 * c2)
           + p.Ic1 + p.Ic2) * a1_
          + (p.m2 * p.d2 * (p.d2 + p.a1 * c2) + p.Ic2) * a2_
          + p.b1 * w1 + (p.b2 * w2 if friction == "paper" else 0.0)
          - k * (2 * w1 * w2 + w2 ** 2) * s2)
    T2 = ((p.m2 * p.d2 * (p.d2 + p.a1 * c2) + p.Ic2) * a1_ + (p.m2 * p.d2 ** 2 + p.Ic2) * a2_
          + p.b2 * w2 + k * w1 ** 2 * s2)
    return np.array([T1, T2])


@pytest.mark.parametrize("friction", ["paper", "physical"])
def test_inverse_dynamics_equals_eqs_12_13(friction):
    rng = np.random.default_rng(7)
    for _ in range(50):
        p = random_arm(rng, friction=friction)
        theta, rates, accel = (rng.uniform(-5, 5, 2) for _ in range(3))
        expected = eqs_12_13(theta, rates, accel, p, friction)
        M, H = mass_matrix(theta, p), coriolis_friction_matrix(theta, rates, p)
        # round-off of sums of terms up to ~1e4 N*m
        np.testing.assert_allclose(M @ accel + H @ rates, expected, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(inverse_dynamics(theta, rates, accel, p), expected,
                                   rtol=1e-12, atol=1e-10)
        # forward dynamics inverts it; M's condition number is < 1e4 here, so the solve
        # loses at most ~4 digits of the 16
        np.testing.assert_allclose(forward_dynamics(theta, rates, expected, p), accel,
                                   rtol=1e-9, atol=1e-9)


def energy_rate_numeric(theta, theta_dot, theta_ddot, p, h=1e-6):
    """d(KE)/dt = dKE/dtheta . theta_dot + dKE/dtheta_dot . theta_ddot (central diffs)."""
    ke = kinetic_energy_first_principles
    rate = 0.0
    for i, e in enumerate(np.eye(2)):
        rate += (ke(theta + h * e, theta_dot, p) - ke(theta - h * e, theta_dot, p)) / (2 * h) \
            * theta_dot[i]
        rate += (ke(theta, theta_dot + h * e, p) - ke(theta, theta_dot - h * e, p)) / (2 * h) \
            * theta_ddot[i]
    return rate


def friction_by_hand(p):
    """The friction matrix the paper's H implies (docs/paper.md), or the physical diag(b1, b2)."""
    if p.friction == "paper":
        return np.array([[p.b1, p.b2], [0.0, p.b2]])
    return np.diag([p.b1, p.b2])


@pytest.mark.parametrize("friction", ["paper", "physical"])
def test_power_balance_pointwise(friction):
    rng = np.random.default_rng(8)
    for _ in range(40):
        p = random_arm(rng, friction=friction, b=0.5)
        theta, rates, torque = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2), rng.uniform(-9, 9, 2)
        accel = forward_dynamics(theta, rates, torque, p)
        expected = rates @ (torque - friction_by_hand(p) @ rates)
        # central differences h=1e-6 of KE (<= ~1e3 J): round-off 2e-16 * 1e3 / 1e-6 ~ 2e-7 W
        # per term times rates <= 3 and accelerations <= ~1e2; truncation ~1e-12 * KE''' is
        # negligible: 1e-4 W against powers of ~10-100 W
        assert energy_rate_numeric(theta, rates, accel, p) == pytest.approx(expected, abs=1e-4)
    np.testing.assert_array_equal(friction_matrix(p), friction_by_hand(p))


def test_paper_friction_differs_from_physical():
    p = TABLE_1._replace(b1=0.5, b2=0.5)
    rates = np.array([1.0, 2.0])
    theta = np.array([0.2, -1.0])
    paper = forward_dynamics(theta, rates, np.zeros(2), p)
    physical = forward_dynamics(theta, rates, np.zeros(2), p._replace(friction="physical", friction_coupling=0.0))
    # the b2*theta2_dot = 1 N*m term in T1 changes the accelerations by O(0.1) rad/s^2
    assert np.max(np.abs(paper - physical)) > 1e-2


def arm_rhs(block, torque):
    def rhs(t, y):
        u = np.concatenate((torque(t), np.zeros(2)))
        return block.update(t, y, u)
    return rhs


def test_kinetic_energy_conserved_without_friction_and_torque():
    block = make_block("two_link_arm", b1=0.0, b2=0.0, theta_dot0=[3.0, -5.0])
    p = block.params
    solution = solve_ivp(arm_rhs(block, lambda t: np.zeros(2)), (0.0, 2.0),
                         block.initial_state(), method="DOP853", rtol=1e-12, atol=1e-12)
    assert solution.success
    energies = [kinetic_energy(y[:2], y[2:], p) for y in solution.y.T]
    ke0 = kinetic_energy(p.theta0, p.theta_dot0, p)
    # rtol 1e-12 per step over ~160 steps (theta2 turns ~2 revolutions): drift of order
    # 1e-12 to 1e-10 relative; 1e-9 is far below the ~1e-3 relative loss that Table 1's
    # friction (0.001 N*m*s/rad) would cause over these 2 s
    np.testing.assert_allclose(energies, ke0, rtol=1e-9)
    # and the motion is not trivial: theta2 sweeps through more than a radian
    assert np.ptp(solution.y[1]) > 1.0


@pytest.mark.parametrize("friction", ["paper", "physical"])
def test_energy_balance_with_torque_and_friction_integrated(friction):
    block = make_block("two_link_arm", b1=0.5, b2=0.5, friction=friction,
                       theta_dot0=[1.0, -2.0])
    p = block.params
    B = friction_by_hand(p)

    def torque(t):
        return np.array([20.0 * math.sin(3.0 * t), -10.0 + 15.0 * math.cos(5.0 * t)])

    arm = arm_rhs(block, torque)

    def rhs(t, y):
        x = y[:4]
        rates = x[2:]
        motor = rates @ torque(t)
        friction_power = rates @ B @ rates
        return np.concatenate((arm(t, x), [motor, friction_power]))

    y0 = np.concatenate((block.initial_state(), [0.0, 0.0]))
    solution = solve_ivp(rhs, (0.0, 2.0), y0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert solution.success
    work_motor, work_friction = solution.y[4], solution.y[5]
    ke = np.array([kinetic_energy(y[:2], y[2:4], p) for y in solution.y.T])
    ke0 = ke[0]
    # the friction term is visible: it takes out more than 1 J (vs a 1e-8 J tolerance)
    assert work_friction[-1] > 1.0
    # tight reference: rtol 1e-12 on energies and work of ~10-100 J, ~10^2 steps: ~1e-10 J;
    # 1e-7 J is 1e-7 of the friction work, so a wrong friction matrix (off by b2*w1*w2) fails
    np.testing.assert_allclose(ke - ke0, work_motor - work_friction, rtol=0, atol=1e-7)


# -- blocks ------------------------------------------------------------------------------
def test_two_link_arm_block_matches_plain_functions_and_its_system():
    rng = np.random.default_rng(9)
    block = make_block("two_link_arm", "arm", b1=0.2, b2=0.3, m2=4.0, Ic1=0.7)
    system = block.system()
    p = block.params
    for _ in range(10):
        x, u = rng.uniform(-3, 3, 4), rng.uniform(-20, 20, 4)
        accel = forward_dynamics(x[:2], x[2:], u[:2] + u[2:], p)
        np.testing.assert_array_equal(block.update(0.0, x, u), np.concatenate((x[2:], accel)))
        np.testing.assert_array_equal(block.output(0.0, x, u),
                                      np.concatenate((x[:2], x[2:], accel)))
        np.testing.assert_array_equal(system._rhs(0.0, x, u), block.update(0.0, x, u))
        np.testing.assert_array_equal(system._out(0.0, x, u), block.output(0.0, x, u))
        # tau_dist adds to tau (same torque sum, so the same accelerations up to round-off)
        shifted = np.concatenate((u[:2] + u[2:], np.zeros(2)))
        np.testing.assert_allclose(block.update(0.0, x, shifted), block.update(0.0, x, u),
                                   rtol=1e-12, atol=1e-12)
    assert system.input_labels == ["tau[0]", "tau[1]", "tau_dist[0]", "tau_dist[1]"]
    assert system.state_labels == ["theta[0]", "theta[1]", "theta_dot[0]", "theta_dot[1]"]


@pytest.mark.parametrize("type_name", ["two_link_arm", "tip_kinematics"])
def test_outputs_depend_only_on_declared_feedthrough(type_name):
    rng = np.random.default_rng(10)
    block = make_block(type_name)
    x = rng.uniform(-2, 2, block.n_states)
    u = rng.uniform(-2, 2, block.n_inputs)
    y = block.output(0.0, x, u)
    for signal in block.inputs:
        bumped = u.copy()
        bumped[block.input_slice(signal.name)] += 0.3
        changed = block.output(0.0, x, bumped) != y
        for out in block.outputs:
            depends = bool(np.any(changed[block.output_slice(out.name)]))
            assert depends == (signal.name in out.feedthrough), (out.name, signal.name)


def test_tip_kinematics_block():
    block = make_block("tip_kinematics", "tip", a1=1.1, a2=0.7)
    system = block.system()
    p = block.params
    h = 1e-6
    for t in np.linspace(0.0, 3.0, 7):
        theta, theta_dot = trajectory(t)
        u = np.concatenate((theta, theta_dot))
        y = block.output(t, np.zeros(0), u)
        np.testing.assert_array_equal(y[:2], forward_kinematics(theta, p))
        velocity = central_difference(lambda s: forward_kinematics(trajectory(s)[0], p), t, h)
        # as in test_tip_velocity_is_jacobian_times_rates
        np.testing.assert_allclose(y[2:4], velocity, atol=1e-8)
        assert y[4] == pytest.approx(np.linalg.norm(velocity), abs=1e-8)
        np.testing.assert_array_equal(system._out(t, np.zeros(0), u), y)
    assert block.n_states == 0
    assert system.output_labels == ["position[0]", "position[1]", "velocity[0]",
                                    "velocity[1]", "speed"]


@pytest.mark.parametrize("name", ["a1", "a2", "d1", "d2", "m1", "m2", "Ic1", "Ic2"])
@pytest.mark.parametrize("value", [0.0, -1.5])
def test_non_positive_geometry_and_inertia_raise(name, value):
    type_name = "tip_kinematics" if name in ("a1", "a2") else "two_link_arm"
    for kind in {type_name, "two_link_arm"}:
        with pytest.raises(ParameterError) as info:
            make_block(kind, "robot", **{name: value})
        message = str(info.value)
        assert "'robot'" in message and f"'{name}'" in message and f"{value}" in message


@pytest.mark.parametrize("name", ["b1", "b2"])
def test_negative_friction_raises_and_zero_is_allowed(name):
    make_block("two_link_arm", **{name: 0.0})
    with pytest.raises(ParameterError, match=f"'arm'.*'{name}'.*-0.1"):
        make_block("two_link_arm", "arm", **{name: -0.1})


def test_bad_friction_choice_and_posture_shape_raise():
    with pytest.raises(ParameterError, match="'friction'.*'coulomb'"):
        make_block("two_link_arm", "arm", friction="coulomb")
    with pytest.raises(ParameterError, match="'theta0'"):
        make_block("two_link_arm", "arm", theta0=[0.1, 0.2, 0.3])


@pytest.mark.parametrize("friction, coupling", [("paper", 1.0), ("physical", 0.0)])
def test_friction_form_is_a_derived_coefficient_on_every_engine(friction, coupling):
    pytest.importorskip("numba")
    from beltsync.sim.numba_support import kernel, prepare
    # at theta2 = 0 (sin theta2 = 0) the Coriolis terms vanish and M is constant, so
    # joint 1's torque balance is M11 a1 + M12 a2 = T1 - b1 w1 - coupling * b2 w2 (Eq. 12)
    block = make_block("two_link_arm", b1=0.5, b2=0.25, friction=friction)
    assert block.params.friction_coupling == coupling
    x = np.array([0.3, 0.0, 0.7, -2.0])                       # theta, theta_dot
    u = np.array([1.5, -0.5, 0.0, 0.0])                       # tau, no disturbance
    p = block.params
    m11 = p.m1 * p.d1 ** 2 + p.m2 * (p.a1 + p.d2) ** 2 + p.Ic1 + p.Ic2
    m12 = p.m2 * p.d2 * (p.d2 + p.a1) + p.Ic2
    m22 = p.m2 * p.d2 ** 2 + p.Ic2
    rhs = np.array([1.5 - 0.5 * 0.7 - coupling * 0.25 * -2.0, -0.5 - 0.25 * -2.0])
    expected = np.linalg.solve([[m11, m12], [m12, m22]], rhs)
    python = block.update(0.0, x, u)[2:]
    prepare([block.type])
    compiled = np.full(4, np.nan)
    kernel(block.type.update)(0.0, x, u, block.params, compiled)
    # a 2x2 solve of O(10) entries: a few ulps; the compiled kernel runs the same
    # operations (an ulp of libm against numba's math at most)
    np.testing.assert_allclose(python, expected, rtol=1e-12)
    np.testing.assert_allclose(compiled[2:], python, rtol=1e-14)
