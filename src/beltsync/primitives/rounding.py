"""Rounding and angle wrapping, element by element.

Both are piecewise: rounding is piecewise constant (Jacobian zero where it exists),
wrapping has slope 1 between its jumps; python-control's differences give these away
from the jumps (see :mod:`beltsync.analysis.linearize`).
"""

from __future__ import annotations

import math

from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import Elementwise

__all__ = ["ROUNDING", "RoundingFunction", "AngleWrap"]

#: The rounding functions, in the order of their derived codes.
ROUNDING = ("floor", "ceil", "round", "fix")

_SIZE = Parameter("size", 1, description="number of elements", domain="positive_integer")


@register
class RoundingFunction(Elementwise):
    """Rounding: floor, ceil, round (halves away from zero, as Simulink and MATLAB) or
    fix (towards zero), each element."""

    type_name = "rounding_function"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="u rounded", feedthrough=("u",)),)
    params = (Parameter("function", "floor", description="floor, ceil, round or fix",
                        domain="choice", choices=ROUNDING), _SIZE)
    derived = ("code",)

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": ROUNDING.index(p.function)}

    @staticmethod
    def output(t, x, u, p, y):
        """u rounded, shape (n,); NaN and infinities pass through."""
        for i in range(y.size):
            v = u[i]
            if not math.isfinite(v):
                y[i] = v
            elif p.code == 0:
                y[i] = math.floor(v)
            elif p.code == 1:
                y[i] = math.ceil(v)
            elif p.code == 2:
                y[i] = math.floor(v + 0.5) if v >= 0.0 else -math.floor(-v + 0.5)
            else:
                y[i] = math.floor(v) if v >= 0.0 else -math.floor(-v)


@register
class AngleWrap(Elementwise):
    """Wrap an angle into [-pi, pi): y = u - 2 pi floor((u + pi) / (2 pi))."""

    type_name = "angle_wrap"
    inputs = (Signal("u", unit="rad", description="angle"),)
    outputs = (Signal("y", unit="rad", description="the same angle in [-pi, pi)",
                      feedthrough=("u",)),)
    params = (_SIZE,)

    @staticmethod
    def output(t, x, u, p, y):
        """Wrapped angles, shape (n,)."""
        for i in range(y.size):
            v = u[i]
            y[i] = v - 2.0 * math.pi * math.floor((v + math.pi) / (2.0 * math.pi))
