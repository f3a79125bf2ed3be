"""Limits from signals and limited integration: saturation_dynamic, limited_integrator.

Corners (a limit reached) are evaluated at every solver stage without zero-crossing
detection (see :mod:`beltsync.primitives.nonlinear`).
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter, Elementwise, element

__all__ = ["SaturationDynamic", "LimitedIntegrator"]

_SIZE = Parameter("size", 1, description="number of elements of each signal (or follow "
                  "the value parameters)", domain="positive_integer")


@register
class SaturationDynamic(Elementwise):
    """Saturation with limits from inputs: y = min(max(u, lower), upper) (Simulink's
    Saturation Dynamic); where lower > upper the output is upper (max first, then
    min, as Simulink's).

    Jacobian: dy/du = 1 strictly inside the limits, dy/d(lower) = 1 below, dy/d(upper)
    = 1 above, else 0.
    """

    type_name = "saturation_dynamic"
    inputs = (Signal("upper", description="upper limit (unit of u)"),
              Signal("u", description="signal to limit"),
              Signal("lower", description="lower limit (unit of u)"))
    outputs = (Signal("y", description="u within [lower, upper]",
                      feedthrough=("upper", "u", "lower")),)
    params = (_SIZE,)

    @staticmethod
    def output(t, x, u, p, y):
        """min(max(u, lower), upper), shape (n,)."""
        n = y.size
        for i in range(n):
            upper, v, lower = u[i], u[n + i], u[2 * n + i]
            v = lower if v < lower else v
            y[i] = upper if v > upper else v


@register
class LimitedIntegrator(Elementwise):
    """Integrator with limits on its state (Simulink's integrator with "Limit output"):
    dx/dt = u, except 0 where x is at a limit and u drives it further out; y = x
    clipped to [lower, upper].

    A state started or pushed outside (by the solver's overshoot within a step) is
    seen through the clip, and integrates back from where it is as soon as u points
    inwards. Linearized: inside the limits it is 1/s; at a limit the derivative is
    zero for inputs that push outwards (python-control's differences see the side
    they step to).
    """

    type_name = "limited_integrator"
    inputs = (Signal("u", description="integrand"),)
    outputs = (Signal("y", description="the integral, within the limits"),)
    states = (Signal("x", description="the integral", initial="initial"),)
    params = (
        BroadcastParameter("lower", -1.0, description="lower limit (unit of u times s)",
                           shape=("*",)),
        BroadcastParameter("upper", 1.0, description="upper limit (unit of u times s)",
                           shape=("*",)),
        BroadcastParameter("initial", 0.0, description="x at t = 0, within the limits",
                           shape=("*",)),
        _SIZE,
    )
    _VALUES = ("lower", "upper", "initial")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if np.any(p.lower > p.upper):
            raise ParameterError(f"parameter 'lower' = {p.lower.tolist()!r} exceeds "
                                 f"parameter 'upper' = {p.upper.tolist()!r}")
        if np.any(p.initial < p.lower) or np.any(p.initial > p.upper):
            raise ParameterError(f"parameter 'initial' = {p.initial.tolist()!r} is "
                                 "outside [lower, upper]")

    @staticmethod
    def update(t, x, u, p, dx):
        """dx/dt = u, or 0 at a limit pushed outwards; shape (n,)."""
        for i in range(dx.size):
            v = u[i]
            if (x[i] >= element(p.upper, i) and v > 0.0) or \
                    (x[i] <= element(p.lower, i) and v < 0.0):
                dx[i] = 0.0
            else:
                dx[i] = v

    @staticmethod
    def output(t, x, u, p, y):
        """y = clip(x, lower, upper), shape (n,)."""
        for i in range(y.size):
            lower, upper, v = element(p.lower, i), element(p.upper, i), x[i]
            y[i] = lower if v < lower else (upper if v > upper else v)
