"""The planar two-link arm's model: kinematics (paper Section 3) and dynamics (Section 4).

The blocks that use it are in :mod:`beltsync_assembly_line.blocks.arm`.

Notation (world frame F0 of the paper throughout): ``theta = [theta1, theta2]`` are the
relative joint angles (rad), ``theta_dot``/``theta_ddot`` their rates; ``p_P`` is the
position of the tip point P (m), ``v_P`` its velocity vector (m/s) and ``speed_P = |v_P|``
the paper's scalar v_P (Eq. 23).

Every physics function takes its arguments explicitly and the model parameters last as
``p``, any object with the fields it reads (``p.a1``): the ``two_link_arm`` block's
parameters, the controller's (same names) or :data:`TABLE_1`. The fields are

================= ============================================== ==========
a1, a2            link lengths                                   m
d1, d2            joint O to C1, joint A to C2 (centres of mass) m
m1, m2            link masses                                    kg
Ic1, Ic2          link inertias about their centres of mass      kg*m^2
b1, b2            joint viscous friction                         N*m*s/rad
friction          ``"paper"`` (Eqs. 11-13 as printed) or         -
                  ``"physical"``
friction_coupling the share of b2 in h12 (Eq. 11): 1.0 for       -
                  ``"paper"``, 0.0 for ``"physical"``
                  (:func:`friction_coupling`; the blocks derive
                  it from ``friction``)
================= ============================================== ==========

The functions use ``math`` on scalars and build small numpy arrays, so that numba can
compile them. Compiled, every new array is a heap allocation that costs more than the
arithmetic, so each function the block kernels need has an allocation-free twin of the
same name ending in ``_tuple`` (``mass_matrix_tuple``): same arguments (vectors may be
arrays or tuples), but it returns tuples, vectors as ``(v1, v2)`` and 2x2 matrices as
rows ``((a11, a12), (a21, a22))``. The public function wraps its twin's result in an
array, so both give the same numbers.

Friction (docs/paper.md): the paper's h12 = b2 - m2 a1 d2 theta2_dot sin(theta2) puts joint 2's
friction b2*theta2_dot into joint 1's equation (Eq. 12). With relative joint angles the
friction torque of joint 2 acts on theta2 alone; ``friction="physical"`` gives that
(h12 = -m2 a1 d2 theta2_dot sin(theta2)). Either way ``H theta_dot = B theta_dot +
c(theta, theta_dot)`` with the friction matrix ``B`` of :func:`friction_matrix` and a
Coriolis/centrifugal part that does no work, so ``d(KE)/dt = theta_dot . (T - B theta_dot)``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from beltsync.errors import ParameterError

__all__ = [
    "ArmParameters",
    "TABLE_1",
    "FRICTION_FORMS",
    "friction_coupling",
    "UnreachablePointError",
    "forward_kinematics",
    "tip_jacobian",
    "tip_velocity",
    "tip_jacobian_derivative",
    "inverse_kinematics",
    "mass_matrix",
    "mass_matrix_derivative",
    "mass_matrix_determinant",
    "friction_matrix",
    "coriolis_friction_matrix",
    "inverse_dynamics",
    "forward_dynamics",
    "kinetic_energy",
    "mat_vec",
    "forward_kinematics_tuple",
    "tip_jacobian_tuple",
    "tip_velocity_tuple",
    "mass_matrix_tuple",
    "mass_matrix_derivative_tuple",
    "inverse_dynamics_tuple",
    "forward_dynamics_tuple",
]

ArmParameters = namedtuple("ArmParameters",
                           "a1 a2 d1 d2 m1 m2 Ic1 Ic2 b1 b2 friction friction_coupling")
ArmParameters.__doc__ = "Arm model parameters (SI units), fields as in the module docstring."

#: The friction forms of the ``friction`` parameter (module docstring).
FRICTION_FORMS = ("paper", "physical")


def friction_coupling(friction: str) -> float:
    """The share of joint 2's friction b2 in h12 (Eq. 11) for a friction form.

    Parameters
    ----------
    friction : {"paper", "physical"}

    Returns
    -------
    float
        1.0 for ``"paper"`` (h12 = b2 - ..., as printed), 0.0 for ``"physical"``.

    Raises
    ------
    ValueError
        For any other text.
    """
    if friction not in FRICTION_FORMS:
        raise ValueError(f"friction form must be one of {', '.join(FRICTION_FORMS)}, "
                         f"got {friction!r}")
    return 1.0 if friction == "paper" else 0.0


#: The paper's Table 1 (arm rows), with the paper's friction form.
TABLE_1 = ArmParameters(a1=1.25, a2=1.25, d1=0.625, d2=0.625, m1=10.0, m2=10.0,
                        Ic1=1.302, Ic2=1.302, b1=0.001, b2=0.001, friction="paper",
                        friction_coupling=friction_coupling("paper"))

class UnreachablePointError(ParameterError, ValueError):
    """A tip point outside the arm's reachable annulus |a1 - a2| <= r <= a1 + a2."""


def mat_vec(A, v):
    """``A @ v`` for a 2x2 matrix `A` given as rows (tuples); a tuple (v1, v2)."""
    return (A[0][0] * v[0] + A[0][1] * v[1], A[1][0] * v[0] + A[1][1] * v[1])


def _solve(A, b):
    """``A^-1 b`` for a 2x2 matrix `A` given as rows, by Cramer's rule; a tuple."""
    det = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    return ((A[1][1] * b[0] - A[0][1] * b[1]) / det,
            (A[0][0] * b[1] - A[1][0] * b[0]) / det)


# -- kinematics (Section 3) ---------------------------------------------------------
def forward_kinematics(theta, p) -> np.ndarray:
    """Position of the tip point P, Eqs. 1-3.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles [theta1, theta2] (rad); theta2 is relative to link 1.
    p : parameters with fields a1, a2 (m)

    Returns
    -------
    p_P : ndarray, shape (2,)
        [x_P, y_P] (m) in F0.
    """
    return np.array(forward_kinematics_tuple(theta, p))


def forward_kinematics_tuple(theta, p):
    """:func:`forward_kinematics` as a tuple (x_P, y_P)."""
    theta1, theta12 = theta[0], theta[0] + theta[1]
    return (p.a1 * math.cos(theta1) + p.a2 * math.cos(theta12),    # Eq. 2
            p.a1 * math.sin(theta1) + p.a2 * math.sin(theta12))    # Eq. 3


def tip_jacobian(theta, p) -> np.ndarray:
    """Tip Jacobian J_P = d p_P / d theta, Eq. 5.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    p : parameters with fields a1, a2 (m)

    Returns
    -------
    J_P : ndarray, shape (2, 2)
        In m/rad; ``v_P = J_P @ theta_dot`` (Eq. 4).
    """
    return np.array(tip_jacobian_tuple(theta, p))


def tip_jacobian_tuple(theta, p):
    """:func:`tip_jacobian` as rows (tuples)."""
    theta1, theta12 = theta[0], theta[0] + theta[1]
    s1, c1 = math.sin(theta1), math.cos(theta1)
    s12, c12 = math.sin(theta12), math.cos(theta12)
    return ((-p.a1 * s1 - p.a2 * s12, -p.a2 * s12),
            (p.a1 * c1 + p.a2 * c12, p.a2 * c12))


def tip_velocity(theta, theta_dot, p) -> np.ndarray:
    """Velocity vector of the tip point, v_P = J_P theta_dot (Eq. 4).

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    theta_dot : array_like, shape (2,)
        Joint speeds (rad/s).
    p : parameters with fields a1, a2 (m)

    Returns
    -------
    v_P : ndarray, shape (2,)
        Tip velocity (m/s) in F0.
    """
    return np.array(tip_velocity_tuple(theta, theta_dot, p))


def tip_velocity_tuple(theta, theta_dot, p):
    """:func:`tip_velocity` as a tuple (v_x, v_y)."""
    return mat_vec(tip_jacobian_tuple(theta, p), theta_dot)             # Eq. 4


def tip_jacobian_derivative(theta, theta_dot, p) -> np.ndarray:
    """Time derivative of the tip Jacobian, Eq. 8.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    theta_dot : array_like, shape (2,)
        Joint speeds (rad/s).
    p : parameters with fields a1, a2 (m)

    Returns
    -------
    J_P_dot : ndarray, shape (2, 2)
        In m/(rad*s); tip acceleration is ``J_P theta_ddot + J_P_dot theta_dot`` (Eq. 7).
    """
    theta1, theta12 = theta[0], theta[0] + theta[1]
    rate1, rate12 = theta_dot[0], theta_dot[0] + theta_dot[1]
    s1, c1 = math.sin(theta1), math.cos(theta1)
    s12, c12 = math.sin(theta12), math.cos(theta12)
    return np.array((
        (-p.a1 * rate1 * c1 - p.a2 * rate12 * c12, -p.a2 * rate12 * c12),
        (-p.a1 * rate1 * s1 - p.a2 * rate12 * s12, -p.a2 * rate12 * s12)))


def inverse_kinematics(p_P, p, branch: str = "up") -> np.ndarray:
    """Joint angles that put the tip at `p_P` (inverse of Eqs. 2-3).

    Parameters
    ----------
    p_P : array_like, shape (2,)
        Tip position [x_P, y_P] (m).
    p : parameters with fields a1, a2 (m)
    branch : {"up", "down"}
        ``"up"`` is the paper's "elbow-up" posture, theta2 in [-pi, 0] (docs/paper.md: the
        angles of Table 3 are negative for link 2); ``"down"`` is the mirror posture,
        theta2 in [0, pi].

    Returns
    -------
    theta : ndarray, shape (2,)
        [theta1, theta2] (rad), theta1 wrapped to (-pi, pi]. At the centre of an arm with
        a1 == a2 every theta1 reaches the point; theta1 is then atan2(y_P, x_P) with
        x_P = y_P = 0, i.e. 0.

    Raises
    ------
    UnreachablePointError
        If the distance r of `p_P` from the base O is outside the reachable annulus
        |a1 - a2| <= r <= a1 + a2 (a ParameterError and a ValueError).
    ValueError
        For an unknown `branch`.
    """
    if branch not in ("up", "down"):
        raise ValueError(f"inverse_kinematics: branch must be 'up' or 'down', got {branch!r}")
    x_P, y_P = float(p_P[0]), float(p_P[1])
    a1, a2 = float(p.a1), float(p.a2)
    r = math.hypot(x_P, y_P)
    inner, outer = abs(a1 - a2), a1 + a2
    slack = 1e-12 * outer   # round-off on the boundary circles still counts as reachable
    if not (inner - slack <= r <= outer + slack):
        raise UnreachablePointError(
            f"tip point ({x_P:g}, {y_P:g}) m is out of reach: its distance r = {r:g} m "
            f"from the base is outside the reachable annulus |a1 - a2| = {inner:g} m "
            f"<= r <= a1 + a2 = {outer:g} m")
    cos2 = (r * r - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    cos2 = min(1.0, max(-1.0, cos2))
    sin2 = math.sqrt(1.0 - cos2 * cos2)
    theta2 = math.atan2(-sin2 if branch == "up" else sin2, cos2)
    theta1 = math.atan2(y_P, x_P) - math.atan2(a2 * math.sin(theta2),
                                               a1 + a2 * math.cos(theta2))
    theta1 = math.remainder(theta1, 2.0 * math.pi)
    if theta1 <= -math.pi:
        theta1 += 2.0 * math.pi
    return np.array([theta1, theta2])


# -- dynamics (Section 4) -----------------------------------------------------------
def mass_matrix(theta, p) -> np.ndarray:
    """Inertia matrix M(theta), Eq. 10.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad); only theta2 enters.
    p : parameters with fields a1, d1, d2 (m), m1, m2 (kg), Ic1, Ic2 (kg*m^2)

    Returns
    -------
    M : ndarray, shape (2, 2)
        Symmetric positive definite, kg*m^2.
    """
    return np.array(mass_matrix_tuple(theta, p))


def mass_matrix_tuple(theta, p):
    """:func:`mass_matrix` as rows (tuples)."""
    c2 = math.cos(theta[1])
    m22 = p.m2 * p.d2 ** 2 + p.Ic2
    m12 = p.m2 * p.d2 * (p.d2 + p.a1 * c2) + p.Ic2
    m11 = (p.m1 * p.d1 ** 2 + p.m2 * (p.a1 ** 2 + p.d2 ** 2 + 2.0 * p.a1 * p.d2 * c2)
           + p.Ic1 + p.Ic2)
    return ((m11, m12), (m12, m22))                                      # Eq. 10


def mass_matrix_derivative(theta, theta_dot, p) -> np.ndarray:
    """Time derivative of M, the expression after Eq. 16.

    ``M_dot = -m2 a1 d2 theta2_dot sin(theta2) [[2, 1], [1, 0]]``.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    theta_dot : array_like, shape (2,)
        Joint speeds (rad/s).
    p : parameters with fields a1, d2 (m), m2 (kg)

    Returns
    -------
    M_dot : ndarray, shape (2, 2)
        kg*m^2/s.
    """
    return np.array(mass_matrix_derivative_tuple(theta, theta_dot, p))


def mass_matrix_derivative_tuple(theta, theta_dot, p):
    """:func:`mass_matrix_derivative` as rows (tuples)."""
    rate = -p.m2 * p.a1 * p.d2 * theta_dot[1] * math.sin(theta[1])
    return ((2.0 * rate, rate), (rate, 0.0))


def mass_matrix_determinant(theta, p) -> float:
    """det M(theta), Eq. 17 with its misprint corrected.

    Expanding m11 m22 - m12^2 of Eq. 10 gives
    ``Ic1 (m2 d2^2 + Ic2) + Ic2 m1 d1^2 + m2 a1^2 (m2 d2^2 sin^2 theta2 + Ic2)
    + m1 m2 d1^2 d2^2``; the paper prints ``Ic1 (m1 d1^2 + m2 d2^2 + Ic2)``, i.e.
    ``Ic1 m1 d1^2`` for ``Ic2 m1 d1^2``, which agrees only when Ic1 == Ic2 (as in Table 1).
    Positive whenever the masses and inertias are.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    p : parameters with fields a1, d1, d2 (m), m1, m2 (kg), Ic1, Ic2 (kg*m^2)

    Returns
    -------
    float
        (kg*m^2)^2.
    """
    s2 = math.sin(theta[1])
    j2 = p.m2 * p.d2 ** 2 + p.Ic2
    return (p.Ic1 * j2 + p.Ic2 * p.m1 * p.d1 ** 2
            + p.m2 * p.a1 ** 2 * (p.m2 * p.d2 ** 2 * s2 * s2 + p.Ic2)
            + p.m1 * p.m2 * p.d1 ** 2 * p.d2 ** 2)


def friction_matrix(p) -> np.ndarray:
    """Viscous friction part B of H (``H = B + Coriolis part``), N*m*s/rad.

    ``[[b1, b2], [0, b2]]`` for the paper's Eq. 11 (``p.friction_coupling == 1``,
    friction ``"paper"``), ``diag(b1, b2)`` for ``"physical"`` (coupling 0).

    Parameters
    ----------
    p : parameters with fields b1, b2 (N*m*s/rad), friction_coupling (-)

    Returns
    -------
    B : ndarray, shape (2, 2)
    """
    return np.array(((p.b1, _friction_coupling(p)), (0.0, p.b2)))


def _friction_coupling(p):
    """Element (1, 2) of the friction matrix B: ``friction_coupling * b2`` (b2 for
    ``"paper"``, 0 for ``"physical"``).

    A number derived once from the text (:func:`friction_coupling`), not the text
    compared at every call: compiled with numba, ``p.friction == "paper"`` costs
    0.1-0.3 us per call, more than the rest of the arm's dynamics.
    """
    return p.friction_coupling * p.b2


def coriolis_friction_matrix(theta, theta_dot, p) -> np.ndarray:
    """Compound friction and Coriolis matrix H(theta_dot, theta), Eq. 11.

    ``h11 = b1 - 2 m2 a1 d2 theta2_dot sin(theta2)``,
    ``h12 = b2 - m2 a1 d2 theta2_dot sin(theta2)`` (``"physical"``: without b2),
    ``h21 = m2 a1 d2 theta1_dot sin(theta2)``, ``h22 = b2``.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad).
    theta_dot : array_like, shape (2,)
        Joint speeds (rad/s).
    p : parameters with fields a1, d2, m2, b1, b2, friction_coupling

    Returns
    -------
    H : ndarray, shape (2, 2)
        N*m*s/rad; the joint torques it accounts for are ``H @ theta_dot``.
    """
    return np.array(_coriolis_friction_matrix(theta, theta_dot, p))


def _coriolis_friction_matrix(theta, theta_dot, p):
    """:func:`coriolis_friction_matrix` as rows (tuples)."""
    k = p.m2 * p.a1 * p.d2 * math.sin(theta[1])
    return ((p.b1 - 2.0 * k * theta_dot[1], _friction_coupling(p) - k * theta_dot[1]),  # Eq. 11
            (k * theta_dot[0], p.b2))


def inverse_dynamics(theta, theta_dot, theta_ddot, p) -> np.ndarray:
    """Joint torques T = M theta_ddot + H theta_dot that give `theta_ddot`, Eq. 9.

    Parameters
    ----------
    theta, theta_dot, theta_ddot : array_like, shape (2,)
        Joint angles (rad), speeds (rad/s) and accelerations (rad/s^2).
    p : arm parameters

    Returns
    -------
    T : ndarray, shape (2,)
        N*m.
    """
    return np.array(inverse_dynamics_tuple(theta, theta_dot, theta_ddot, p))


def inverse_dynamics_tuple(theta, theta_dot, theta_ddot, p):
    """:func:`inverse_dynamics` as a tuple (T1, T2)."""
    inertial = mat_vec(mass_matrix_tuple(theta, p), theta_ddot)
    damping = mat_vec(_coriolis_friction_matrix(theta, theta_dot, p), theta_dot)
    return (inertial[0] + damping[0], inertial[1] + damping[1])          # Eq. 9


def forward_dynamics(theta, theta_dot, torque, p) -> np.ndarray:
    """Joint accelerations theta_ddot = M^-1 (T - H theta_dot), Eq. 9 solved.

    Parameters
    ----------
    theta, theta_dot : array_like, shape (2,)
        Joint angles (rad) and speeds (rad/s).
    torque : array_like, shape (2,)
        Total joint torque (N*m): control torque T plus any disturbance T_dist.
    p : arm parameters

    Returns
    -------
    theta_ddot : ndarray, shape (2,)
        rad/s^2. M is inverted in closed form (its determinant never vanishes, Eq. 17).
    """
    return np.array(forward_dynamics_tuple(theta, theta_dot, torque, p))


def forward_dynamics_tuple(theta, theta_dot, torque, p):
    """:func:`forward_dynamics` as a tuple (theta1_ddot, theta2_ddot)."""
    damping = mat_vec(_coriolis_friction_matrix(theta, theta_dot, p), theta_dot)
    rhs = (torque[0] - damping[0], torque[1] - damping[1])
    return _solve(mass_matrix_tuple(theta, p), rhs)                      # Eq. 9 solved


def kinetic_energy(theta, theta_dot, p) -> float:
    """Kinetic energy of the arm, 0.5 theta_dot^T M theta_dot (J).

    Parameters
    ----------
    theta, theta_dot : array_like, shape (2,)
        Joint angles (rad) and speeds (rad/s).
    p : arm parameters

    Returns
    -------
    float
        J.
    """
    momentum = mat_vec(mass_matrix_tuple(theta, p), theta_dot)
    return 0.5 * (theta_dot[0] * momentum[0] + theta_dot[1] * momentum[1])
