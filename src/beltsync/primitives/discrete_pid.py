"""The discrete PID: parallel form, three integration methods, output limits and
anti-windup; a :class:`~beltsync.primitives.sampled.Sampled` block (see there for the
sample hits and the held-state layout)."""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.discrete import (BACKWARD_EULER, FORWARD_EULER, METHODS,
                                          feeding_through, method_code)
from beltsync.primitives.math import BroadcastParameter, element
from beltsync.primitives.sampled import (SAMPLING_DERIVED, SAMPLING_PARAMS,
                                         SampledElementwise)

__all__ = ["ANTI_WINDUP", "DiscretePID"]

ANTI_WINDUP = ("none", "clamping", "back_calculation")
_CLAMPING, _BACK_CALCULATION = 1, 2


@register
class DiscretePID(SampledElementwise):
    """Discrete PID of each element: kp + ki I(z) + kd / (tf + I(z)), limits, anti-windup.

    I(z) is the method's discrete integrator Ts/(z-1), Ts z/(z-1) or Ts (z+1)/(2 (z-1)).

    At hit k, with e the input and ``e_(-1) = 0``, ``i_(-1) = initial_integral``,
    ``d_(-1) = 0``:

    - integral ``i_k = i_(k-1) + ki Ts * (e_(k-1) | e_k | (e_k + e_(k-1)) / 2)``
      (forward Euler | backward Euler | trapezoidal), plus ``kb Ts (y_(k-1) -
      v_(k-1))`` with back-calculation;
    - filtered derivative (kd s / (tf s + 1) discretised by the same method):
      forward ``d_k = (1 - Ts/tf) d_(k-1) + kd/tf (e_k - e_(k-1))``, backward
      ``d_k = (tf d_(k-1) + kd (e_k - e_(k-1))) / (tf + Ts)``, trapezoidal
      ``d_k = ((2 tf - Ts) d_(k-1) + 2 kd (e_k - e_(k-1))) / (2 tf + Ts)``;
    - ``v_k = kp e_k + i_k + d_k``, ``y_k = clip(v_k, lower, upper)`` if
      ``limit_output`` (else ``y_k = v_k``).

    Anti-windup (with ``limit_output``): ``clamping`` keeps ``i_k = i_(k-1)`` at a hit
    where ``v_k`` is beyond a limit and the integral's increment pushes further out;
    ``back_calculation`` feeds the previous hit's excess ``y - v`` back into the
    integral with gain ``kb``. The output feeds through the error at a hit unless
    ``kp``, ``kd`` are zero and the integral is forward Euler. Unlimited and linear,
    the block is
    ``control.c2d(kp + ki/s + kd s/(tf s + 1), Ts, method)`` (``euler``,
    ``backward_diff``, ``tustin``) started at rest.
    """

    type_name = "discrete_pid"
    inputs = (Signal("u", description="error e (setpoint minus measurement)"),)
    outputs = (Signal("y", description="controller output y_k, held between hits"),)
    held_states = (
        Signal("integral", description="integral term i_k", initial="initial_integral"),
        Signal("filter", description="filtered derivative term d_k"),
        Signal("error", description="error at the previous hit"),
        Signal("excess", description="y - v at the previous hit (back-calculation)"),
        Signal("y_held", description="output y_k"),
    )
    params = (
        BroadcastParameter("kp", 1.0, description="proportional gain", shape=("*",)),
        BroadcastParameter("ki", 0.0, unit="1/s", description="integral gain",
                           shape=("*",)),
        BroadcastParameter("kd", 0.0, unit="s", description="derivative gain",
                           shape=("*",)),
        BroadcastParameter("tf", 0.01, unit="s", description="derivative filter time "
                           "constant (0: a plain difference, not with forward Euler)",
                           domain="nonnegative", shape=("*",)),
        Parameter("method", "forward_euler", description="integration method of the "
                  "integral and the derivative filter", domain="choice", choices=METHODS),
        Parameter("limit_output", False, description="clip the output to [lower, "
                  "upper]", domain="bool"),
        BroadcastParameter("lower", -1.0, description="lower output limit",
                           shape=("*",)),
        BroadcastParameter("upper", 1.0, description="upper output limit",
                           shape=("*",)),
        Parameter("anti_windup", "none", description="anti-windup with limit_output",
                  domain="choice", choices=ANTI_WINDUP),
        BroadcastParameter("kb", 1.0, unit="1/s", description="back-calculation gain",
                           domain="nonnegative", shape=("*",)),
        BroadcastParameter("initial_integral", 0.0, description="integral before the "
                           "first hit", shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow the gains)",
                  domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    derived = SAMPLING_DERIVED + ("method_code", "windup_code")
    uses_period = True
    _VALUES = ("kp", "ki", "kd", "tf", "lower", "upper", "kb", "initial_integral")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.limit_output and np.any(p.lower > p.upper):
            raise ParameterError(f"parameter 'lower' = {p.lower.tolist()!r} exceeds "
                                 f"parameter 'upper' = {p.upper.tolist()!r}")
        if p.anti_windup != "none" and not p.limit_output:
            raise ParameterError(f"parameter 'anti_windup' = {p.anti_windup!r} needs "
                                 "limit_output: true")
        derivative = np.broadcast_to(p.kd, (cls.size(p),)) != 0
        tf = np.broadcast_to(p.tf, derivative.shape)
        ts = float(p.sample_time[0])
        if p.method == "forward_euler" and np.any(derivative & (ts >= 2 * tf)):
            raise ParameterError(f"parameter 'tf' = {np.asarray(p.tf).tolist()!r}: the "
                                 "forward-Euler derivative filter is unstable unless "
                                 f"tf > sample_time / 2 = {ts / 2:g} s")

    @classmethod
    def derive(cls, p) -> dict:
        return {**super().derive(p), "method_code": method_code(p.method),
                "windup_code": ANTI_WINDUP.index(p.anti_windup)}

    @classmethod
    def output_signals(cls, p):
        direct = (np.any(np.asarray(p.kp) != 0) or np.any(np.asarray(p.kd) != 0)
                  or (p.method != "forward_euler" and np.any(np.asarray(p.ki) != 0)))
        return tuple(feeding_through(s, bool(direct)) for s in super().output_signals(p))

    @staticmethod
    def hold(t, x, u, p, xh):
        """[i_k, d_k, e_k, y_k - v_k, y_k] at a hit, shape (5 n,)."""
        n = u.size
        ts = p.period
        for i in range(n):
            e, e_prev = u[i], x[2 * n + i]
            ki, kd, tf = element(p.ki, i), element(p.kd, i), element(p.tf, i)
            if p.method_code == FORWARD_EULER:
                increment = ki * ts * e_prev
                d = 0.0 if kd == 0.0 else (1.0 - ts / tf) * x[n + i] + kd / tf * (e - e_prev)
            elif p.method_code == BACKWARD_EULER:
                increment = ki * ts * e
                d = (tf * x[n + i] + kd * (e - e_prev)) / (tf + ts)
            else:
                increment = ki * ts * 0.5 * (e + e_prev)
                d = ((2.0 * tf - ts) * x[n + i] + 2.0 * kd * (e - e_prev)) / (2.0 * tf + ts)
            if p.windup_code == _BACK_CALCULATION:
                increment += element(p.kb, i) * ts * x[3 * n + i]
            integral = x[i] + increment
            proportional = element(p.kp, i) * e
            v = proportional + integral + d
            out = v
            if p.limit_output:
                lower, upper = element(p.lower, i), element(p.upper, i)
                if p.windup_code == _CLAMPING and ((v > upper and increment > 0.0)
                                                   or (v < lower and increment < 0.0)):
                    integral = x[i]
                    v = proportional + integral + d
                out = lower if v < lower else (upper if v > upper else v)
            xh[i] = integral
            xh[n + i] = d
            xh[2 * n + i] = e
            xh[3 * n + i] = out - v
            xh[4 * n + i] = out
