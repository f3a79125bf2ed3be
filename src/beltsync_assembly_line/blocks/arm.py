"""The two-link arm's blocks: ``two_link_arm`` (Eqs. 9-13) and ``tip_kinematics``
(Eqs. 2-4, 23), and the model parameters they share with the controller.

The physics (kinematics, dynamics, Table 1) is in :mod:`beltsync_assembly_line.blocks.arm_model`
(import it from there).
"""

from __future__ import annotations

from types import MappingProxyType

from beltsync_assembly_line.blocks.arm_model import (
    FRICTION_FORMS,
    TABLE_1,
    forward_dynamics_tuple,
    forward_kinematics_tuple,
    friction_coupling,
    inverse_kinematics,
    tip_velocity_tuple,
)
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import hypot

__all__ = [
    "START_TIP_POSITION",
    "START_POSTURE",
    "ARM_MODEL_PARAMS",
    "TwoLinkArm",
    "TipKinematics",
]

#: Tip start point of configurations 1-3 (m), docs/paper.md "Facts that follow from the text".
START_TIP_POSITION = (-0.5, -0.5)


#: Joint angles of the configuration-1 start posture (rad): inverse kinematics of
#: START_TIP_POSITION, elbow up (-61.430 deg, -147.140 deg; docs/paper.md).
START_POSTURE = tuple(float(v) for v in inverse_kinematics(START_TIP_POSITION, TABLE_1))


#: The model parameters, shared by name (and default) with the controller (read-only).
ARM_MODEL_PARAMS = MappingProxyType({
    "a1": Parameter("a1", TABLE_1.a1, "m", "length of link 1, a1 (Table 1)", "positive"),
    "a2": Parameter("a2", TABLE_1.a2, "m", "length of link 2, a2 (Table 1)", "positive"),
    "d1": Parameter("d1", TABLE_1.d1, "m", "joint O to centre of mass C1 of link 1, d1",
                    "positive"),
    "d2": Parameter("d2", TABLE_1.d2, "m", "joint A to centre of mass C2 of link 2, d2",
                    "positive"),
    "m1": Parameter("m1", TABLE_1.m1, "kg", "mass of link 1, m1", "positive"),
    "m2": Parameter("m2", TABLE_1.m2, "kg", "mass of link 2, m2", "positive"),
    "Ic1": Parameter("Ic1", TABLE_1.Ic1, "kg*m^2",
                     "inertia of link 1 about its centre of mass, Ic1", "positive"),
    "Ic2": Parameter("Ic2", TABLE_1.Ic2, "kg*m^2",
                     "inertia of link 2 about its centre of mass, Ic2", "positive"),
    "b1": Parameter("b1", TABLE_1.b1, "N*m*s/rad", "viscous friction of joint 1, b1",
                    "nonnegative"),
    "b2": Parameter("b2", TABLE_1.b2, "N*m*s/rad", "viscous friction of joint 2, b2",
                    "nonnegative"),
    "friction": Parameter("friction", "paper", "-",
                          "friction form: 'paper' (h12 = b2 - ..., Eqs. 11-13) or "
                          "'physical' (b2 acts on theta2 alone)", "choice",
                          choices=FRICTION_FORMS),
    "theta0": Parameter("theta0", START_POSTURE, "rad",
                        "initial joint angles (default: tip at (-0.5, -0.5) m, elbow up)",
                        "real", shape=(2,)),
    "theta_dot0": Parameter("theta_dot0", (0.0, 0.0), "rad/s", "initial joint speeds",
                            "real", shape=(2,)),
})


# -- blocks -------------------------------------------------------------------------
@register
class TwoLinkArm(Primitive):
    """Planar two-link arm: M(theta) theta_ddot + H(theta_dot, theta) theta_dot = T + T_dist.

    Horizontal plane, no gravity (Section 4). The disturbance torque ``tau_dist`` (the
    paper's +-10 N*m "nonlinear friction") adds to the control torque ``tau``.
    """

    type_name = "two_link_arm"
    equations = "Eqs. 9-13"
    inputs = (
        Signal("tau", 2, "N*m", "joint control torques T (Eq. 9)"),
        Signal("tau_dist", 2, "N*m", "additive joint disturbance torques"),
    )
    outputs = (
        Signal("theta", 2, "rad", "joint angles theta1, theta2 (relative)"),
        Signal("theta_dot", 2, "rad/s", "joint speeds"),
        Signal("theta_ddot", 2, "rad/s^2", "joint accelerations, M^-1 (T + T_dist - H theta_dot)",
               feedthrough=("tau", "tau_dist")),
    )
    states = (
        Signal("theta", 2, "rad", "joint angles", initial="theta0"),
        Signal("theta_dot", 2, "rad/s", "joint speeds", initial="theta_dot0"),
    )
    params = tuple(ARM_MODEL_PARAMS[name] for name in (
        "a1", "a2", "d1", "d2", "m1", "m2", "Ic1", "Ic2", "b1", "b2", "friction",
        "theta0", "theta_dot0"))
    derived = ("friction_coupling",)     # the friction form as a number (Eq. 11's h12)

    @classmethod
    def derive(cls, p) -> dict:
        return {"friction_coupling": friction_coupling(p.friction)}

    @staticmethod
    def update(t, x, u, p, dx):
        theta, theta_dot = x[0:2], x[2:4]
        torque = (u[0] + u[2], u[1] + u[3])                                   # T + T_dist
        theta_ddot = forward_dynamics_tuple(theta, theta_dot, torque, p)      # Eq. 9
        dx[0], dx[1] = theta_dot[0], theta_dot[1]
        dx[2], dx[3] = theta_ddot[0], theta_ddot[1]

    @staticmethod
    def output(t, x, u, p, y):
        theta, theta_dot = x[0:2], x[2:4]
        torque = (u[0] + u[2], u[1] + u[3])                                   # T + T_dist
        theta_ddot = forward_dynamics_tuple(theta, theta_dot, torque, p)      # Eq. 9
        y[0], y[1], y[2], y[3] = theta[0], theta[1], theta_dot[0], theta_dot[1]
        y[4], y[5] = theta_ddot[0], theta_ddot[1]

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`update` and :meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: they index and slice only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(update=cls.update, output=cls.output)


@register
class TipKinematics(Primitive):
    """Tip point P of the arm: position (Eqs. 2-3), velocity (Eq. 4) and speed (Eq. 23)."""

    type_name = "tip_kinematics"
    equations = "Eqs. 2-4, 23"
    inputs = (
        Signal("theta", 2, "rad", "joint angles"),
        Signal("theta_dot", 2, "rad/s", "joint speeds"),
    )
    outputs = (
        Signal("position", 2, "m", "tip position p_P = [x_P, y_P] (Eqs. 2-3)",
               feedthrough=("theta",)),
        Signal("velocity", 2, "m/s", "tip velocity v_P = J_P theta_dot (Eq. 4)",
               feedthrough=("theta", "theta_dot")),
        Signal("speed", 1, "m/s", "tip speed v_P = |v_P| (Eq. 23)",
               feedthrough=("theta", "theta_dot")),
    )
    params = (ARM_MODEL_PARAMS["a1"], ARM_MODEL_PARAMS["a2"])

    @staticmethod
    def output(t, x, u, p, y):
        theta, theta_dot = u[0:2], u[2:4]
        p_P = forward_kinematics_tuple(theta, p)                              # Eqs. 2-3
        v_P = tip_velocity_tuple(theta, theta_dot, p)                         # Eq. 4
        y[0], y[1], y[2], y[3] = p_P[0], p_P[1], v_P[0], v_P[1]
        y[4] = hypot(v_P[0], v_P[1])                                          # Eq. 23

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: it indexes and slices only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(output=cls.output)
