"""Linear homing guidance (Section 8, Eqs. 26-28) and the start-up ramp (Section 9).

``lhg_guidance`` turns the line of sight into joint speed commands:

- heading command ``gamma_m^c = lambda + asin[(v_S / v_P) sin(gamma_b - lambda)]``
  (Eq. 26), reported wrapped to ``(-pi, pi]``;
- tip velocity command ``v_P [cos gamma_m^c, sin gamma_m^c]`` (Eq. 27);
- joint speed command ``theta_dot = J_P^-1 v`` (Eq. 28), with J_P of Eq. 5.

**No solution.** The arcsine has no solution when the slot's speed across the line of
sight, ``|v_S sin(gamma_b - lambda)|``, exceeds the tip speed ``v_P``: no heading keeps
the tip on a collision triangle. The ``no_solution`` output is then 1.0 and the
``no_solution`` parameter says what to command:

- ``"clip"`` (default): clip the arcsine argument to [-1, 1], i.e. head perpendicular
  to the line of sight, on the side the slot is moving to. Among all headings this one
  gives the tip the largest velocity across the line of sight, so it minimises the
  line-of-sight rate ``|v_S sin(gamma_b - lambda) - v_P sin(gamma_m - lambda)| / R``: it
  is the realisable direction closest to a collision course, and the command is
  continuous where the solution is lost (the law itself gives ``lambda +- pi/2`` at
  argument +-1).
- ``"pursuit"``: head along the line of sight (pure pursuit).

``v_P <= 0`` also counts as no solution (the law divides by ``v_P``); the velocity
command is then zero whatever the heading.

**Singularity.** ``det J_P = a1 a2 sin(theta2)`` vanishes with the arm stretched or
folded (theta2 = 0 or pi). The block inverts J_P by damped least squares with damping
``mu = singular_tolerance`` (m)::

    theta_dot = (J^T J + mu^2 I)^-1 J^T v = (det J adj J + mu^2 J^T) v
                                            / (det J^2 + mu^2 |J|_F^2 + mu^4)

which is finite for every posture (``|theta_dot| <= |v| / (2 mu)``) and continuous in
theta. Writing sigma for J's singular values, it reproduces each component of v along
J's output singular vectors scaled by ``sigma^2 / (sigma^2 + mu^2)``, so the relative
tip velocity error ``|J theta_dot - v| / |v|`` is at most ``mu^2 / sigma_min^2``. For the
paper's arm ``sigma_min >= |det J| / |J|_F >= 0.55 |sin theta2|`` m; with the default
``mu = 1e-6`` m the error is below 1e-10 whenever ``|sin theta2| > 0.2`` (theta2 more
than 12 deg from 0 or pi), i.e. Eq. 28 up to round-off. At the singularity itself the
unrealisable component of v is dropped.

``startup_ramp`` is the start-up of Section 9 (docs/paper.md): while ``t < ramp_time`` the
guidance law is fed the initial engagement speed ``v_Pe`` instead of the measured tip
speed (Eq. 27 would otherwise command zero speed from rest: the algebraic loop the paper
mentions) and its joint speed commands are ramped by ``t / ramp_time``; afterwards the
law gets the measured tip speed and its commands pass unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync_assembly_line.blocks.arm import ARM_MODEL_PARAMS
from beltsync_assembly_line.blocks.arm_model import tip_jacobian_tuple
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync_assembly_line.blocks.belt import wrap_angle

__all__ = ["LhgGuidance", "StartupRamp", "lhg_heading", "damped_inverse_solve",
           "damped_inverse_solve_tuple"]


def lhg_heading(los_angle, slot_heading, slot_speed, tip_speed, no_solution="clip"):
    """Heading command of the linear homing guidance law (Eq. 26).

    Parameters
    ----------
    los_angle : float
        Line-of-sight angle lambda (rad).
    slot_heading : float
        Slot heading gamma_b (rad).
    slot_speed : float
        Slot speed v_S (m/s).
    tip_speed : float
        Tip speed v_P used by the law (m/s).
    no_solution : {"clip", "pursuit"}
        What to command when the arcsine has no solution (see the module docstring).

    Returns
    -------
    heading_cmd : float
        gamma_m^c (rad), in ``(-pi, pi]``.
    flag : float
        1.0 when ``v_P <= 0`` or ``|v_S sin(gamma_b - lambda)| > v_P``, else 0.0.
    """
    cross_speed = slot_speed * math.sin(slot_heading - los_angle)  # m/s across the LOS
    if tip_speed > 0.0 and abs(cross_speed) <= tip_speed:
        return wrap_angle(los_angle + math.asin(cross_speed / tip_speed)), 0.0  # Eq. 26
    if no_solution == "pursuit":
        return wrap_angle(los_angle), 1.0
    # clip: asin of the argument clipped to [-1, 1]; sign 0 (v_P = 0, no cross speed)
    # means the argument is 0/0, taken as 0: head along the line of sight
    side = math.copysign(1.0, cross_speed) if cross_speed != 0.0 else 0.0
    return wrap_angle(los_angle + side * 0.5 * math.pi), 1.0


def damped_inverse_solve(theta, velocity, p, damping):
    """Joint speeds giving the tip `velocity`, ``J_P^-1 v`` (Eq. 28), damped near
    singular postures.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles [theta1, theta2] (rad).
    velocity : array_like, shape (2,)
        Tip velocity v (m/s).
    p : parameters with fields a1, a2 (m)
        Link lengths, as for :func:`beltsync_assembly_line.blocks.arm_model.tip_jacobian`.
    damping : float
        Damping mu (m), positive: ``(J^T J + mu^2 I)^-1 J^T v``.

    Returns
    -------
    ndarray, shape (2,)
        Joint speeds (rad/s); ``J^-1 v`` up to a relative ``mu^2 / sigma_min^2``.
    """
    return np.array(damped_inverse_solve_tuple(theta, velocity, p, damping))


def damped_inverse_solve_tuple(theta, velocity, p, damping):
    """:func:`damped_inverse_solve` as a tuple, allocation-free when compiled (see
    :mod:`beltsync_assembly_line.blocks.arm_model`)."""
    (j00, j01), (j10, j11) = tip_jacobian_tuple(theta, p)  # Eq. 5
    det = p.a1 * p.a2 * math.sin(theta[1])             # det J_P, exact form
    mu2 = damping * damping
    frobenius2 = j00 ** 2 + j01 ** 2 + j10 ** 2 + j11 ** 2
    v_x, v_y = velocity[0], velocity[1]
    # det * adj(J) v + mu^2 J^T v, adj(J) = [[J11, -J01], [-J10, J00]]
    num_1 = det * (j11 * v_x - j01 * v_y) + mu2 * (j00 * v_x + j10 * v_y)
    num_2 = det * (-j10 * v_x + j00 * v_y) + mu2 * (j01 * v_x + j11 * v_y)
    denominator = det * det + mu2 * frobenius2 + mu2 * mu2
    return (num_1 / denominator, num_2 / denominator)


@register
class LhgGuidance(Primitive):
    """Linear homing guidance: heading, tip velocity and joint speed commands."""

    type_name = "lhg_guidance"
    equations = "Eqs. 26-28"
    inputs = (
        Signal("los_angle", 1, "rad", "line-of-sight angle lambda (Eq. 25)"),
        Signal("slot_heading", 1, "rad", "slot heading gamma_b (Eq. 24)"),
        Signal("slot_speed", 1, "m/s", "slot speed v_S"),
        Signal("tip_speed", 1, "m/s", "tip speed v_P used by the law (Eqs. 26-27)"),
        Signal("theta", 2, "rad", "measured joint angles (theta1, theta2)"),
    )
    _law_inputs = ("los_angle", "slot_heading", "slot_speed", "tip_speed")
    outputs = (
        Signal("heading_cmd", 1, "rad", "heading command gamma_m^c (Eq. 26), in (-pi, pi]",
               feedthrough=_law_inputs),
        Signal("velocity_cmd", 2, "m/s", "tip velocity command (Eq. 27)",
               feedthrough=_law_inputs),
        Signal("theta_dot_cmd", 2, "rad/s", "joint speed command (Eq. 28)",
               feedthrough=_law_inputs + ("theta",)),
        Signal("no_solution", 1, "-", "1.0 when Eq. 26 has no solution, else 0.0",
               feedthrough=_law_inputs),
    )
    params = (
        ARM_MODEL_PARAMS["a1"],
        ARM_MODEL_PARAMS["a2"],
        Parameter("no_solution", "clip", "-", "command when Eq. 26 has no solution: "
                  "clip (perpendicular to the LOS) or pursuit (along the LOS)",
                  "choice", choices=("clip", "pursuit")),
        Parameter("singular_tolerance", 1e-6, "m", "damping mu of the damped "
                  "least-squares inverse of J_P near singular postures", "positive"),
    )

    @staticmethod
    def output(t, x, u, p, y):
        """``[heading_cmd, velocity_cmd (2), theta_dot_cmd (2), no_solution]``."""
        tip_speed = u[3]
        heading_cmd, flag = lhg_heading(u[0], u[1], u[2], tip_speed, p.no_solution)
        speed = tip_speed if tip_speed > 0.0 else 0.0
        velocity_cmd = (speed * math.cos(heading_cmd),                  # Eq. 27
                        speed * math.sin(heading_cmd))
        theta_dot_cmd = damped_inverse_solve_tuple(u[4:6], velocity_cmd, p,  # Eq. 28
                                              p.singular_tolerance)
        y[0], y[1], y[2] = heading_cmd, velocity_cmd[0], velocity_cmd[1]
        y[3], y[4], y[5] = theta_dot_cmd[0], theta_dot_cmd[1], flag

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: it indexes and slices only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(output=cls.output)


@register
class StartupRamp(Primitive):
    """Start-up: ramp the joint speed commands up to the initial engagement speed.

    For ``0 <= t < ramp_time`` the guidance law is fed ``law_speed = v_Pe`` and the joint
    speed commands are ``(t / ramp_time) * guidance_cmd``, so at ``ramp_time`` they are
    the speeds that give the tip the speed v_Pe along the LHG heading; from
    ``ramp_time`` on the law gets the measured tip speed and its commands pass
    unchanged. Before t = 0 the commands are zero (the arm is at rest). The paper does
    not give v_Pe (Table 2 is lost); the default 1.0 m/s is a placeholder to be
    reconstructed.
    """

    type_name = "startup_ramp"
    equations = "Section 9"
    inputs = (
        Signal("tip_speed", 1, "m/s", "measured tip speed v_P (Eq. 23)"),
        Signal("guidance_cmd", 2, "rad/s", "theta_dot_cmd from lhg_guidance"),
    )
    outputs = (
        Signal("law_speed", 1, "m/s", "v_P fed to the guidance law: v_Pe during the ramp",
               feedthrough=("tip_speed",)),
        Signal("theta_dot_cmd", 2, "rad/s", "ramped joint speed command",
               feedthrough=("guidance_cmd",)),
    )
    params = (
        Parameter("ramp_time", 0.1, "s", "duration of the start-up ramp", "positive"),
        Parameter("v_Pe", 1.0, "m/s", "initial engagement speed v_Pe (not given by the "
                  "paper; to be reconstructed)", "positive"),
    )

    @staticmethod
    def output(t, x, u, p, y):
        """``[law_speed, theta_dot_cmd (2)]`` at time `t` (s)."""
        if t >= p.ramp_time:
            y[0], y[1], y[2] = u[0], u[1], u[2]
        else:
            fraction = t / p.ramp_time if t > 0.0 else 0.0
            y[0], y[1], y[2] = p.v_Pe, fraction * u[1], fraction * u[2]

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: it indexes and slices only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(output=cls.output)
