"""Guidance laws beside the paper's LHG: pure pursuit, proportional navigation and a
soft catch (docs/guidance.md gives the equations and the reasons).

Every law here has the ports of ``lhg_guidance`` (``primitives/guidance.py``) that it
needs, and the same outputs: ``heading_cmd`` (rad, in ``(-pi, pi]``), ``velocity_cmd``
(m/s, 2), ``theta_dot_cmd`` (rad/s, 2: ``J_P^-1 v`` by the same damped inverse as Eq. 28)
and ``no_solution`` (1.0 where the law has no command of its own). Each is a drop-in for
``lhg`` inside a guidance composite (``blocks/guidance_pursuit.yaml``,
``blocks/guidance_pn.yaml``, ``blocks/guidance_soft.yaml``). ``v_P`` below is the tip
speed fed to the law (``tip_speed``: v_Pe during the start-up ramp, then the measured
speed), ``lambda`` the line of sight from tip to slot, ``v_S`` and ``gamma_b`` the slot's
speed and heading.

- ``pursuit_guidance``: pure pursuit, ``v_cmd = v_P [cos lambda, sin lambda]``.
- ``pn_guidance``: proportional navigation, heading rate ``d(gamma)/dt = N
  d(lambda)/dt``. Its state is the lead ``e = gamma - lambda`` with ``de/dt = (N - 1)
  d(lambda)/dt`` (so ``N = 1`` is pure pursuit), and ``v_cmd = v_P [cos gamma, sin
  gamma]``.
- ``soft_catch_guidance``: ``v_cmd = v_S + c r_hat`` with ``r_hat = [cos lambda, sin
  lambda]`` and a closing speed ``c`` that is LHG's at a fixed cruise speed far from the
  slot and follows a braking profile ``u(R)`` near it, so that the tip meets the slot at
  the closing speed ``terminal_speed`` with the slot's velocity.

Pure pursuit and PN always have a heading, but not always one that closes on the slot:
their ``no_solution`` is 1.0 when the commanded velocity does not shorten the range,
``R_dot = v_S cos(gamma_b - lambda) - v_P cos(gamma - lambda) >= 0`` (the slot runs
away from the tip faster than the tip follows), or when ``v_P <= 0``. The soft catch
raises the flag where LHG at its cruise speed has no solution; it then flies LHG's
collision course at the slot's cross speed plus ``min_closing_speed`` (which always
exists).
"""

from __future__ import annotations

import math

from beltsync.errors import ParameterError
from beltsync_assembly_line.blocks.arm import ARM_MODEL_PARAMS
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync_assembly_line.blocks.belt import wrap_angle
from beltsync_assembly_line.blocks.guidance import damped_inverse_solve_tuple

__all__ = ["PursuitGuidance", "PnGuidance", "SoftCatchGuidance", "braking_profile",
           "lhg_closing_speed", "soft_catch_closing_speed"]

_SINGULAR = Parameter("singular_tolerance", 1e-6, "m", "damping mu of the damped "
                      "least-squares inverse of J_P near singular postures", "positive")


def _command_outputs(heading_cmd, speed):
    """The velocity (m/s, a 2-tuple) of `speed` (m/s) along `heading_cmd` (rad)."""
    return speed * math.cos(heading_cmd), speed * math.sin(heading_cmd)


def _write(y, theta, velocity_cmd, p, flag):
    """Write ``[heading_cmd, velocity_cmd (2), theta_dot_cmd (2), no_solution]`` into
    `y`, the heading being the direction of `velocity_cmd` (0 for a zero command)."""
    heading = math.atan2(velocity_cmd[1], velocity_cmd[0] + 0.0)
    theta_dot_cmd = damped_inverse_solve_tuple(theta, velocity_cmd, p,  # Eq. 28
                                          p.singular_tolerance)
    y[0], y[1], y[2] = wrap_angle(heading), velocity_cmd[0], velocity_cmd[1]
    y[3], y[4], y[5] = theta_dot_cmd[0], theta_dot_cmd[1], flag


def _not_closing(heading, los, slot_heading, slot_speed, tip_speed):
    """1.0 when a tip at `tip_speed` (m/s) along `heading` (rad) does not shorten the
    range to the slot, ``v_S cos(gamma_b - lambda) >= v_P cos(gamma - lambda)``, or
    when ``v_P <= 0``; else 0.0."""
    if tip_speed <= 0.0:
        return 1.0
    receding = slot_speed * math.cos(slot_heading - los)        # m/s, slot away from P
    closing = tip_speed * math.cos(heading - los)               # m/s, tip towards S
    return 1.0 if receding >= closing else 0.0


def _outputs(law_inputs, theta_input="theta"):
    """The output declarations shared by every law."""
    return (
        Signal("heading_cmd", 1, "rad", "commanded tip heading, in (-pi, pi]",
               feedthrough=law_inputs),
        Signal("velocity_cmd", 2, "m/s", "commanded tip velocity", feedthrough=law_inputs),
        Signal("theta_dot_cmd", 2, "rad/s", "joint speed command J_P^-1 v_cmd (Eq. 28)",
               feedthrough=law_inputs + (theta_input,)),
        Signal("no_solution", 1, "-", "1.0 when the law has no command of its own",
               feedthrough=law_inputs),
    )


@register
class PursuitGuidance(Primitive):
    """Pure pursuit: the tip's velocity along the line of sight."""

    type_name = "pursuit_guidance"
    equations = ""
    inputs = (
        Signal("los_angle", 1, "rad", "line-of-sight angle lambda (Eq. 25)"),
        Signal("slot_heading", 1, "rad", "slot heading gamma_b (Eq. 24)"),
        Signal("slot_speed", 1, "m/s", "slot speed v_S"),
        Signal("tip_speed", 1, "m/s", "tip speed v_P used by the law"),
        Signal("theta", 2, "rad", "measured joint angles (theta1, theta2)"),
    )
    outputs = _outputs(("los_angle", "slot_heading", "slot_speed", "tip_speed"))
    params = (ARM_MODEL_PARAMS["a1"], ARM_MODEL_PARAMS["a2"], _SINGULAR)

    @staticmethod
    def output(t, x, u, p, y):
        """``[heading_cmd, velocity_cmd (2), theta_dot_cmd (2), no_solution]``."""
        los, tip_speed = u[0], u[3]
        speed = tip_speed if tip_speed > 0.0 else 0.0
        velocity_cmd = _command_outputs(los, speed)
        flag = _not_closing(los, los, u[1], u[2], tip_speed)
        _write(y, u[4:6], velocity_cmd, p, flag)
        y[0] = wrap_angle(los)        # the line of sight, also when the speed is zero


@register
class PnGuidance(Primitive):
    """Proportional navigation: heading rate N times the line-of-sight rate."""

    type_name = "pn_guidance"
    equations = ""
    inputs = (
        Signal("los_angle", 1, "rad", "line-of-sight angle lambda (Eq. 25)"),
        Signal("los_rate", 1, "rad/s", "line-of-sight rate d(lambda)/dt"),
        Signal("slot_heading", 1, "rad", "slot heading gamma_b (Eq. 24)"),
        Signal("slot_speed", 1, "m/s", "slot speed v_S"),
        Signal("tip_speed", 1, "m/s", "tip speed v_P used by the law"),
        Signal("theta", 2, "rad", "measured joint angles (theta1, theta2)"),
    )
    outputs = _outputs(("los_angle", "slot_heading", "slot_speed", "tip_speed"))
    states = (Signal("lead", 1, "rad", "lead e = gamma - lambda of the commanded heading",
                     initial="initial_lead"),)
    params = (
        ARM_MODEL_PARAMS["a1"], ARM_MODEL_PARAMS["a2"],
        Parameter("N", 3.0, "-", "navigation constant: d(gamma)/dt = N d(lambda)/dt",
                  "positive"),
        Parameter("initial_lead", 0.0, "rad", "lead e at t = 0 (0: start along the line "
                  "of sight)"),
        _SINGULAR,
    )

    @staticmethod
    def update(t, x, u, p, dx):
        """``de/dt = (N - 1) d(lambda)/dt``: the heading turns N times as fast as the
        line of sight."""
        dx[0] = (p.N - 1.0) * u[1]

    @staticmethod
    def output(t, x, u, p, y):
        """``[heading_cmd, velocity_cmd (2), theta_dot_cmd (2), no_solution]``."""
        los, tip_speed = u[0], u[4]
        speed = tip_speed if tip_speed > 0.0 else 0.0
        heading = los + x[0]
        velocity_cmd = _command_outputs(heading, speed)
        flag = _not_closing(heading, los, u[2], u[3], tip_speed)
        _write(y, u[5:7], velocity_cmd, p, flag)
        y[0] = wrap_angle(heading)


def braking_profile(range_, p):
    """The soft catch's largest closing speed at range `range_` (m), ``u(R)`` (m/s).

    Linear near the slot, ``u = u_f + k max(R - R_c, 0)`` up to the range ``R_b`` where
    it reaches ``u_b = a / k``; beyond, constant deceleration ``a``: ``u = sqrt(u_b^2 +
    2 a (R - R_b))``. The two join with equal value and slope (``du/dR = a/u = k`` at
    ``u_b``). ``p`` has ``terminal_speed`` u_f (m/s), ``terminal_gain`` k (1/s),
    ``deceleration`` a (m/s^2) and ``catch_range`` R_c (m).
    """
    k = p.terminal_gain
    joint_speed = p.deceleration / k                                # u_b
    joint_range = p.catch_range + (joint_speed - p.terminal_speed) / k   # R_b
    if range_ <= joint_range:
        excess = range_ - p.catch_range
        return p.terminal_speed + k * (excess if excess > 0.0 else 0.0)
    return math.sqrt(joint_speed * joint_speed
                     + 2.0 * p.deceleration * (range_ - joint_range))


def lhg_closing_speed(los_angle, slot_heading, slot_speed, cruise_speed):
    """Closing speed of LHG at the tip speed `cruise_speed` (m/s), and its flag.

    On LHG's collision triangle the tip's and slot's speeds across the line of sight are
    equal (Eq. 26), so the tip's velocity is ``v_S + c r_hat`` with ``c = sqrt(v^2 -
    q^2) - v_S cos(gamma_b - lambda)``, ``q = v_S sin(gamma_b - lambda)`` the slot's
    speed across the line of sight and v the tip speed. Where ``|q| > v`` (Eq. 26 has no
    solution) the square root is taken as 0, which keeps c continuous, and the flag is
    1.0.

    Returns
    -------
    closing : float
        c (m/s); negative when the slot runs away along the line of sight.
    flag : float
        1.0 where Eq. 26 has no solution at this speed, else 0.0.
    """
    cross = slot_speed * math.sin(slot_heading - los_angle)
    along = slot_speed * math.cos(slot_heading - los_angle)
    room = cruise_speed * cruise_speed - cross * cross
    if room >= 0.0 and cruise_speed > 0.0:
        return math.sqrt(room) - along, 0.0
    return -along, 1.0


def soft_catch_closing_speed(far_closing, range_, p):
    """Closing speed c (m/s) of the soft catch: ``max(min(c_far, u(R)), min(u(R),
    c_min))``, with ``c_min = min_closing_speed`` and u the :func:`braking_profile`:
    the far phase's closing speed where that is below the profile, never above the
    profile, and at least ``min(u(R), c_min)`` so that the tip keeps closing."""
    profile = braking_profile(range_, p)
    floor = profile if profile < p.min_closing_speed else p.min_closing_speed
    c = far_closing if far_closing < profile else profile
    return c if c > floor else floor


@register
class SoftCatchGuidance(Primitive):
    """Soft catch: LHG's collision course at the cruise speed, braking near the slot.

    ``v_cmd = v_S + c r_hat`` (m/s), ``r_hat = [cos lambda, sin lambda]``, with the
    closing speed c of :func:`soft_catch_closing_speed` and ``c_far`` LHG's closing
    speed at ``max(cruise_speed, |q| + c_min)`` (:func:`lhg_closing_speed`), q the
    slot's speed across the line of sight: a speed at which Eq. 26 always has a
    solution. The flag is 1.0 where it has none at ``cruise_speed`` itself. The speeds
    across the line of sight always match, so the line of sight does not turn (parallel
    navigation, as LHG), and the relative velocity at range R is ``-c r_hat``:
    ``|v_P - v_S| = u_f`` at ``R = catch_range``.
    """

    type_name = "soft_catch_guidance"
    equations = "Eq. 26 (far phase)"
    inputs = (
        Signal("los_angle", 1, "rad", "line-of-sight angle lambda (Eq. 25)"),
        Signal("slot_heading", 1, "rad", "slot heading gamma_b (Eq. 24)"),
        Signal("slot_speed", 1, "m/s", "slot speed v_S"),
        Signal("range", 1, "m", "range R from tip to slot"),
        Signal("theta", 2, "rad", "measured joint angles (theta1, theta2)"),
    )
    _law_inputs = ("los_angle", "slot_heading", "slot_speed", "range")
    outputs = _outputs(_law_inputs) + (
        Signal("closing_speed", 1, "m/s", "commanded closing speed c",
               feedthrough=_law_inputs),
    )
    params = (
        ARM_MODEL_PARAMS["a1"], ARM_MODEL_PARAMS["a2"],
        Parameter("cruise_speed", 1.0, "m/s", "tip speed of the far phase's LHG "
                  "collision course", "positive"),
        Parameter("terminal_speed", 0.02, "m/s", "closing speed u_f at the catch range",
                  "positive"),
        Parameter("terminal_gain", 20.0, "1/s", "slope k of the linear part of the "
                  "braking profile", "positive"),
        Parameter("deceleration", 10.0, "m/s^2", "deceleration a of the braking profile",
                  "positive"),
        Parameter("catch_range", 0.01, "m", "range R_c at which the closing speed is u_f",
                  "nonnegative"),
        Parameter("min_closing_speed", 1.0, "m/s", "closing speed c_min kept at least "
                  "(where the profile allows)", "nonnegative"),
        _SINGULAR,
    )

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.deceleration / p.terminal_gain <= p.terminal_speed:
            raise ParameterError(f"deceleration / terminal_gain = "
                                 f"{p.deceleration / p.terminal_gain:g} m/s must exceed "
                                 f"terminal_speed = {p.terminal_speed:g} m/s")

    @staticmethod
    def output(t, x, u, p, y):
        """``[heading_cmd, velocity_cmd (2), theta_dot_cmd (2), no_solution,
        closing_speed]``."""
        los, slot_heading, slot_speed, range_ = u[0], u[1], u[2], u[3]
        # the flag: LHG at the cruise speed has no collision triangle. The far phase
        # flies LHG's triangle at max(cruise_speed, |q| + c_min), q the slot's speed
        # across the line of sight: it always exists, and is continuous in the state
        _, flag = lhg_closing_speed(los, slot_heading, slot_speed, p.cruise_speed)
        cross = abs(slot_speed * math.sin(slot_heading - los))
        cruise = max(p.cruise_speed, cross + p.min_closing_speed)
        far, _ = lhg_closing_speed(los, slot_heading, slot_speed, cruise)
        closing = soft_catch_closing_speed(far, range_, p)
        velocity_cmd = (slot_speed * math.cos(slot_heading) + closing * math.cos(los),
                        slot_speed * math.sin(slot_heading) + closing * math.sin(los))
        _write(y, u[4:6], velocity_cmd, p, flag)
        y[6] = closing
