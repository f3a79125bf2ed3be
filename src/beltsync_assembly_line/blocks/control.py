"""The computed-torque PI joint-speed controller of the paper's Section 5 (Eqs. 14-20).

``T = M theta_ddot_d + H theta_dot + K_p e + K_i int(e) dt``  (Eq. 15), with the joint
speed error ``e = theta_dot_d - theta_dot`` (Eq. 14) and the gains
``K_p = M D - M_dot``, ``K_i = M W`` (Eqs. 19-20), ``D = diag(2 zeta_ci omega_ci)``,
``W = diag(omega_ci^2)`` (Eq. 18). M, M_dot and H come from :mod:`beltsync_assembly_line.blocks.arm`
with the controller's own copy of the model parameters (same names and defaults as the
``two_link_arm`` block, so a diagram can share them; "assumed to be accurately
calculated", Section 5).

Error dynamics. Eq. 9 with Eq. 15 gives ``M e_dot + K_p e + K_i int(e) = 0`` exactly.
The paper differentiates this with the gains held constant (they "are updated at certain
instants") and gets ``e_ddot + D e_dot + W e = 0`` (Eq. 18) at each update. With gains
that follow theta continuously the exact law is
``e_dot + (D - M^-1 M_dot) e + W int(e) = 0``: Eq. 18 holds exactly while M_dot = 0
(theta2 at rest) and otherwise up to a term of second order in the speeds and errors.
(K_p = M D alone would make it exact in continuous time; the block follows the paper.)
"""

from __future__ import annotations

import math

import numpy as np

from beltsync_assembly_line.blocks.arm import ARM_MODEL_PARAMS
from beltsync_assembly_line.blocks.arm_model import (
    inverse_dynamics_tuple,
    mass_matrix_tuple,
    mass_matrix_derivative_tuple,
    mat_vec,
    friction_coupling,
)
from beltsync.primitives.base import Parameter, Primitive, Signal, register

__all__ = ["bandwidth_matrices", "pi_gains", "DEFAULT_DERIVATIVE_TIME_CONSTANT",
           "DERIVATIVES", "FILTERED", "INPUT", "ComputedTorquePI"]

#: Default time constant tau_f (s) of the filtered derivative s / (tau_f s + 1) that
#: realises theta_ddot_d; see :class:`ComputedTorquePI`.
DEFAULT_DERIVATIVE_TIME_CONSTANT = 1e-3

#: Where theta_ddot_d comes from (parameter ``derivative``), as its derived code: the
#: block's own filtered derivative, or the input ``theta_ddot_d`` (another block's
#: realisation, e.g. ``backward_difference``: Simulink's Derivative block).
DERIVATIVES = ("filtered", "input")
FILTERED, INPUT = 0, 1


def bandwidth_matrices(p):
    """Error-dynamics matrices D and W of Eq. 18.

    Parameters
    ----------
    p : parameters with fields omega_c1, omega_c2 (rad/s), zeta_c1, zeta_c2 (-)

    Returns
    -------
    D : ndarray, shape (2, 2)
        ``diag(2 zeta_c1 omega_c1, 2 zeta_c2 omega_c2)``, 1/s.
    W : ndarray, shape (2, 2)
        ``diag(omega_c1^2, omega_c2^2)``, 1/s^2.
    """
    D, W = _bandwidth_matrices(p)
    return np.array(D), np.array(W)


def _bandwidth_matrices(p):
    """:func:`bandwidth_matrices` as rows (tuples), allocation-free when compiled
    (see :mod:`beltsync_assembly_line.blocks.arm`)."""
    D = ((2.0 * p.zeta_c1 * p.omega_c1, 0.0), (0.0, 2.0 * p.zeta_c2 * p.omega_c2))
    W = ((p.omega_c1 ** 2, 0.0), (0.0, p.omega_c2 ** 2))
    return D, W


def pi_gains(theta, theta_dot, p):
    """Proportional and integral gain matrices, Eqs. 19-20.

    Parameters
    ----------
    theta : array_like, shape (2,)
        Joint angles (rad) the gains are computed at.
    theta_dot : array_like, shape (2,)
        Joint speeds (rad/s) the gains are computed at (they enter through M_dot).
    p : controller parameters (arm model fields and omega_c1, omega_c2, zeta_c1, zeta_c2)

    Returns
    -------
    K_p : ndarray, shape (2, 2)
        ``M D - M_dot`` (Eq. 19), N*m*s/rad.
    K_i : ndarray, shape (2, 2)
        ``M W`` (Eq. 20), N*m/rad.
    """
    K_p, K_i = _pi_gains(theta, theta_dot, p)
    return np.array(K_p), np.array(K_i)


def _pi_gains(theta, theta_dot, p):
    """:func:`pi_gains` as rows (tuples), allocation-free when compiled."""
    D, W = _bandwidth_matrices(p)
    M = mass_matrix_tuple(theta, p)
    M_dot = mass_matrix_derivative_tuple(theta, theta_dot, p)
    # D and W are diagonal: M D scales the columns of M
    K_p = ((M[0][0] * D[0][0] - M_dot[0][0], M[0][1] * D[1][1] - M_dot[0][1]),   # Eq. 19
           (M[1][0] * D[0][0] - M_dot[1][0], M[1][1] * D[1][1] - M_dot[1][1]))
    K_i = ((M[0][0] * W[0][0], M[0][1] * W[1][1]),                               # Eq. 20
           (M[1][0] * W[0][0], M[1][1] * W[1][1]))
    return K_p, K_i


def _controller_params():
    shared = tuple(ARM_MODEL_PARAMS[name] for name in (
        "a1", "d1", "d2", "m1", "m2", "Ic1", "Ic2", "b1", "b2", "friction"))
    ten_hertz = 2.0 * math.pi * 10.0   # Table 1 prints 62.832 rad/s (= 10 Hz)
    own = (
        Parameter("omega_c1", ten_hertz, "rad/s", "bandwidth of joint 1's speed loop, "
                  "omega_c1 (Eq. 18)", "positive"),
        Parameter("omega_c2", ten_hertz, "rad/s", "bandwidth of joint 2's speed loop, "
                  "omega_c2 (Eq. 18)", "positive"),
        Parameter("zeta_c1", 0.707, "-", "damping of joint 1's speed loop, zeta_c1 (Eq. 18)",
                  "positive"),
        Parameter("zeta_c2", 0.707, "-", "damping of joint 2's speed loop, zeta_c2 (Eq. 18)",
                  "positive"),
        Parameter("derivative_time_constant", DEFAULT_DERIVATIVE_TIME_CONSTANT, "s",
                  "time constant tau_f of the filtered derivative s/(tau_f s + 1) giving "
                  "theta_ddot_d", "positive"),
        Parameter("feedforward", True, "-", "include the feedforward term M theta_ddot_d "
                  "of Eq. 15", "bool"),
        Parameter("derivative", "filtered", "-", "theta_ddot_d from the block's filtered "
                  "derivative ('filtered') or from the input theta_ddot_d ('input')",
                  "choice", choices=DERIVATIVES),
        Parameter("gain_update_period", 0.0, "s", "period at which M, M_dot and the gains "
                  "are recomputed from sampled theta, theta_dot; 0 = continuously",
                  "nonnegative"),
        ARM_MODEL_PARAMS["theta0"],
        ARM_MODEL_PARAMS["theta_dot0"],
        Parameter("command_filter0", (0.0, 0.0), "rad/s", "initial state of the command "
                  "filter (set it to the initial command to start the filter at rest)",
                  "real", shape=(2,)),
    )
    return shared + own


#: The extra input of ``derivative: input``.
_THETA_DDOT_D = Signal("theta_ddot_d", 2, "rad/s^2", "desired joint accelerations "
                       "theta_ddot_d of Eq. 15, from another block")


@register
class ComputedTorquePI(Primitive):
    """Computed-torque PI control of the joint speeds, Eqs. 14-20.

    Outputs ``tau = M theta_ddot_d + H theta_dot + K_p e + K_i int(e)`` and the error ``e``.

    Feedforward (docs/paper.md on Eq. 15). theta_ddot_d is the filtered derivative
    ``s / (tau_f s + 1)`` of ``theta_dot_cmd``: the state ``command_filter`` z follows
    ``z_dot = (theta_dot_cmd - z) / tau_f`` and ``theta_ddot_d = (theta_dot_cmd - z) /
    tau_f``. (With ``derivative: input`` theta_ddot_d is the input of that name instead,
    realised by another block, e.g. ``backward_difference``; the filter state is then
    unused.) The default ``tau_f = 1e-3 s`` puts the filter pole at 1000 rad/s: 16 times
    the 10 Hz loop bandwidth (62.8 rad/s), so at the bandwidth the derivative lags by
    only atan(0.063) = 3.6 deg and follows a ramp within ~1 ms; and 10 ODE5 steps of 1e-4 s
    per time constant (h/tau_f = 0.1, far inside Dormand-Prince's stability region and
    resolved accurately), while the filter caps the derivative's gain at 1/tau_f = 1000 1/s
    against the angle-sensor noise that reaches the commands through the guidance law.

    Gain updates ("updated at certain instants", Section 5). With
    ``gain_update_period > 0`` the block has held states ``theta_held``,
    ``theta_dot_held`` that the simulator samples from the measured inputs at each hit
    (``hold``); M, M_dot and hence K_p and K_i are computed from them. The computed-torque
    terms M theta_ddot_d and H theta_dot stay continuous (they use the measured theta,
    theta_dot). Before the first hit the held values are the ``theta0``, ``theta_dot0``
    parameters (the arm's start posture at rest by default; share them with the arm).
    """

    type_name = "computed_torque_pi"
    equations = "Eqs. 14-20"
    sample_time = "gain_update_period"
    inputs = (
        Signal("theta", 2, "rad", "measured joint angles"),
        Signal("theta_dot", 2, "rad/s", "measured joint speeds"),
        Signal("theta_dot_cmd", 2, "rad/s", "commanded joint speeds theta_dot_d (Eq. 28)"),
    )
    outputs = (
        Signal("tau", 2, "N*m", "joint torques T (Eq. 15)",
               feedthrough=("theta", "theta_dot", "theta_dot_cmd")),
        Signal("error", 2, "rad/s", "joint speed error e = theta_dot_d - theta_dot (Eq. 14)",
               feedthrough=("theta_dot", "theta_dot_cmd")),
    )
    states = (
        Signal("error_integral", 2, "rad", "integral of the speed error, int(e) dt (Eq. 15)"),
        Signal("command_filter", 2, "rad/s", "low-passed command z of the filtered "
               "derivative", initial="command_filter0"),
    )
    held_states = (
        Signal("theta_held", 2, "rad", "joint angles at the last gain update",
               initial="theta0"),
        Signal("theta_dot_held", 2, "rad/s", "joint speeds at the last gain update",
               initial="theta_dot0"),
    )
    params = _controller_params()
    # the friction form as a number (Eq. 11's h12); where theta_ddot_d comes from
    derived = ("friction_coupling", "derivative_code")
    # the two closed loops of the paper's Figures 7-8 and of the engagement
    analysis_params = ("feedforward", "derivative_time_constant")

    @classmethod
    def derive(cls, p) -> dict:
        return {"friction_coupling": friction_coupling(p.friction),
                "derivative_code": DERIVATIVES.index(p.derivative)}

    @classmethod
    def input_signals(cls, p):
        if p.derivative == "input":
            return cls.inputs + (_THETA_DDOT_D,)
        return cls.inputs

    @classmethod
    def output_signals(cls, p):
        if p.derivative == "input":
            tau, error = cls.outputs
            return (Signal(tau.name, tau.size, tau.unit, tau.description,
                           feedthrough=tau.feedthrough + (_THETA_DDOT_D.name,)), error)
        return cls.outputs

    @classmethod
    def held_signals(cls, p):
        return cls.held_states if p.gain_update_period > 0 else ()

    # The kernels work on tuples of the two joints' values (see the arm module: no
    # temporary arrays when compiled); x = [error_integral, command_filter, held states].
    @staticmethod
    def update(t, x, u, p, dx):
        theta_dot, theta_dot_cmd = u[2:4], u[4:6]
        command_filter = x[2:4]
        tau_f = p.derivative_time_constant
        dx[0] = theta_dot_cmd[0] - theta_dot[0]                                  # Eq. 14
        dx[1] = theta_dot_cmd[1] - theta_dot[1]
        dx[2] = (theta_dot_cmd[0] - command_filter[0]) / tau_f
        dx[3] = (theta_dot_cmd[1] - command_filter[1]) / tau_f

    @staticmethod
    def output(t, x, u, p, y):
        theta, theta_dot, theta_dot_cmd = u[0:2], u[2:4], u[4:6]
        error_integral, command_filter = x[0:2], x[2:4]
        error = (theta_dot_cmd[0] - theta_dot[0], theta_dot_cmd[1] - theta_dot[1])  # Eq. 14
        if p.feedforward and p.derivative_code == INPUT:
            theta_ddot_d = (u[6], u[7])
        elif p.feedforward:
            tau_f = p.derivative_time_constant
            theta_ddot_d = ((theta_dot_cmd[0] - command_filter[0]) / tau_f,
                            (theta_dot_cmd[1] - command_filter[1]) / tau_f)
        else:
            theta_ddot_d = (0.0, 0.0)
        if p.gain_update_period > 0:
            K_p, K_i = _pi_gains(x[4:6], x[6:8], p)                              # Eqs. 19-20
        else:
            K_p, K_i = _pi_gains(theta, theta_dot, p)
        computed = inverse_dynamics_tuple(theta, theta_dot, theta_ddot_d, p)     # Eq. 15
        proportional = mat_vec(K_p, error)
        integral = mat_vec(K_i, error_integral)
        y[0] = computed[0] + proportional[0] + integral[0]
        y[1] = computed[1] + proportional[1] + integral[1]
        y[2], y[3] = error[0], error[1]

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`update` and :meth:`output` on lists of Python floats
        (:func:`beltsync.primitives.floats.on_lists`: they index and slice only)."""
        from beltsync.primitives.floats import on_lists
        return on_lists(update=cls.update, output=cls.output)

    @staticmethod
    def hold(t, x, u, p, xh):
        for i in range(xh.size):                      # [theta, theta_dot] now (or none)
            xh[i] = u[i]
