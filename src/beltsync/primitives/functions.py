"""Static functions of signals: abs, sign, min/max, and the math-function block.

All act element by element and have direct feedthrough. Outside a function's domain
the result is what numpy gives (NaN for sqrt(-1) and log(-1), -inf for log(0), inf on
overflow), never an exception, in compiled and Python code alike: a run then ends
with a non-finite value naming the block. Corners (abs and sign at 0, min and max where
the inputs cross) are evaluated at every solver stage of a fixed-step solver, without
their zero crossings located (the variable-step solvers locate them,
:mod:`beltsync.sim.crossings`; see :mod:`beltsync.primitives.nonlinear`).
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import Elementwise, divide, hypot, sized

__all__ = ["UNARY", "BINARY", "apply_function", "Abs", "Sign", "MinMax", "MathFunction"]

_SIZE = Parameter("size", 1, description="number of elements of each signal",
                  domain="positive_integer")

#: The math block's functions of one input, in the order of their derived codes.
UNARY = ("sqrt", "exp", "log", "log10", "sin", "cos", "tan", "asin", "acos", "atan",
         "sinh", "cosh", "tanh", "square", "reciprocal")
#: ... and of two inputs (u1, u2), codes following UNARY's.
BINARY = ("atan2", "pow", "hypot")

_EXP_LIMIT = 709.782712893384       # log of the largest double: exp overflows above
_HYPERBOLIC_LIMIT = 710.4758600739439   # sinh, cosh overflow above (log(2 max))


def apply_function(code: int, a: float, b: float) -> float:
    """Function number `code` (UNARY then BINARY) of `a` (and `b`), numpy's values
    outside the domain."""
    if code == 0:                                       # sqrt
        return math.sqrt(a) if a >= 0.0 else np.nan
    if code == 1:                                       # exp
        return np.inf if a > _EXP_LIMIT else math.exp(a)
    if code == 2 or code == 3:                          # log, log10
        if a > 0.0:
            return math.log(a) if code == 2 else math.log10(a)
        return -np.inf if a == 0.0 else np.nan
    if code == 4:
        return math.sin(a) if math.isfinite(a) else np.nan
    if code == 5:
        return math.cos(a) if math.isfinite(a) else np.nan
    if code == 6:
        return math.tan(a) if math.isfinite(a) else np.nan
    if code == 7 or code == 8:                          # asin, acos
        if -1.0 <= a <= 1.0:
            return math.asin(a) if code == 7 else math.acos(a)
        return np.nan
    if code == 9:
        return math.atan(a)
    if code == 10 or code == 11:                        # sinh, cosh
        if abs(a) > _HYPERBOLIC_LIMIT:
            return (np.inf if a > 0.0 else -np.inf) if code == 10 else np.inf
        return math.sinh(a) if code == 10 else math.cosh(a)
    if code == 12:
        return math.tanh(a)
    if code == 13:                                      # square
        return a * a
    if code == 14:                                      # reciprocal
        return divide(1.0, a)
    if code == 15:
        return math.atan2(a, b)
    if code == 16:                                      # pow: a ** b
        if a == 0.0 and b < 0.0:
            return np.inf
        if a < 0.0 and b != math.floor(b):
            return np.nan
        magnitude = abs(a)
        if magnitude != 0.0 and b * math.log(magnitude) > _EXP_LIMIT:
            odd = a < 0.0 and b % 2.0 == 1.0
            return -np.inf if odd else np.inf
        return math.pow(a, b)
    return hypot(a, b)


@register
class Abs(Elementwise):
    """Absolute value: y = |u|."""

    type_name = "abs"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="|u|", feedthrough=("u",)),)
    params = (_SIZE,)

    @staticmethod
    def output(t, x, u, p, y):
        """y = |u|, shape (n,)."""
        for i in range(y.size):
            y[i] = abs(u[i])

    crossing_text = "u at 0"

    @classmethod
    def crossing_count(cls, p) -> int:
        return cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u."""
        for i in range(u.size):
            z[i] = u[i]

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """u or -u as the sign `s` says."""
        for i in range(u.size):
            y[i] = -u[i] if s[i] < 0 else u[i]


@register
class Sign(Elementwise):
    """Sign: y = 1 for u > 0, -1 for u < 0, 0 for u = 0 (NaN stays NaN)."""

    type_name = "sign"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="sign of u", feedthrough=("u",)),)
    params = (_SIZE,)

    @staticmethod
    def output(t, x, u, p, y):
        """y = sign(u), shape (n,)."""
        for i in range(y.size):
            v = u[i]
            y[i] = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else (0.0 if v == 0.0 else v))

    crossing_text = "u at 0"

    @classmethod
    def crossing_count(cls, p) -> int:
        return cls.size(p)

    @staticmethod
    def crossings(t, x, u, p, z):
        """u."""
        for i in range(u.size):
            z[i] = u[i]

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """The sign `s` (a NaN input stays NaN)."""
        for i in range(u.size):
            y[i] = s[i] if u[i] == u[i] else u[i]


@register
class MinMax(Primitive):
    """Smallest or largest: y = min(u1, u2, ...) element by element, or of u's elements.

    With ``inputs: 1`` the output is the min (or max) of the elements of ``u`` (one
    element); with more, input ``u<j>`` and ``y`` have ``size`` elements and ``y[i]`` is
    the min (or max) over the inputs. A NaN input gives NaN.
    """

    type_name = "min_max"
    outputs = (Signal("y", description="min or max"),)
    params = (
        Parameter("function", "min", description="min or max", domain="choice",
                  choices=("min", "max")),
        Parameter("inputs", 2, description="number of inputs (1: over the elements)",
                  domain="positive_integer"),
        _SIZE,
    )
    derived = ("sign",)     # +1.0 for max, -1.0 for min: max of sign * value

    @classmethod
    def derive(cls, p) -> dict:
        return {"sign": 1.0 if p.function == "max" else -1.0}

    @classmethod
    def input_signals(cls, p):
        if p.inputs == 1:
            return (Signal("u", p.size, description="elements to reduce"),)
        return tuple(Signal(f"u{j + 1}", p.size, description=f"input {j + 1}")
                     for j in range(p.inputs))

    @classmethod
    def output_signals(cls, p):
        names = tuple(s.name for s in cls.input_signals(p))
        return (sized(cls.outputs[0], 1 if p.inputs == 1 else p.size, feedthrough=names),)

    @staticmethod
    def output(t, x, u, p, y):
        """min/max over inputs (shape (size,)) or over u's elements (shape (1,))."""
        n = y.size
        count = u.size // n
        for i in range(n):
            best = u[i]
            for j in range(1, count):
                v = u[j * n + i]
                if v != v or best != best:
                    best = np.nan
                elif p.sign * v > p.sign * best:
                    best = v
            y[i] = best

    crossing_text = "each pair of the compared values at equality"

    @classmethod
    def crossing_count(cls, p) -> int:
        count = p.size if p.inputs == 1 else p.inputs
        n = 1 if p.inputs == 1 else p.size
        return n * count * (count - 1) // 2

    @staticmethod
    def crossings(t, x, u, p, z):
        """u_j - u_k for each pair j < k of compared values, element after element."""
        n = 1 if p.inputs == 1 else u.size // p.inputs
        count = u.size // n
        m = 0
        for i in range(n):
            for j in range(count):
                for k in range(j + 1, count):
                    z[m] = u[j * n + i] - u[k * n + i]
                    m += 1

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """The value that the pairs' signs `s` say wins (NaN stays NaN)."""
        n = y.size
        count = u.size // n
        m0 = 0
        pairs = count * (count - 1) // 2
        for i in range(n):
            winner = 0
            for j in range(count):
                wins = True
                m = m0
                for a in range(count):
                    for b in range(a + 1, count):
                        if a == j and p.sign * s[m] < 0:
                            wins = False
                        if b == j and p.sign * s[m] > 0:
                            wins = False
                        m += 1
                if wins:
                    winner = j
                    break
            best = u[winner * n + i]
            for j in range(count):
                if u[j * n + i] != u[j * n + i]:
                    best = np.nan
            y[i] = best
            m0 += pairs


@register
class MathFunction(Elementwise):
    """Math function of each element, chosen by ``function``: y = f(u) or f(u1, u2).

    One input ``u``: sqrt, exp, log, log10, sin, cos, tan, asin, acos, atan, sinh,
    cosh, tanh, square (u^2), reciprocal (1/u). Two inputs ``u1``, ``u2``: atan2
    (atan2(u1, u2), the angle of the point (u2, u1)), pow (u1^u2), hypot. Angles in
    rad. Outside the domain: NaN or +-inf as numpy gives (module docstring).
    """

    type_name = "math_function"
    outputs = (Signal("y", description="f(u)"),)
    params = (
        Parameter("function", "sqrt", description="the function", domain="choice",
                  choices=UNARY + BINARY),
        _SIZE,
    )
    derived = ("code",)     # the function's index in UNARY + BINARY

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": (UNARY + BINARY).index(p.function)}

    @classmethod
    def input_signals(cls, p):
        if p.function in BINARY:
            return (Signal("u1", p.size, description="first argument"),
                    Signal("u2", p.size, description="second argument"))
        return (Signal("u", p.size, description="argument"),)

    @classmethod
    def output_signals(cls, p):
        names = tuple(s.name for s in cls.input_signals(p))
        return (sized(cls.outputs[0], p.size, feedthrough=names),)

    @staticmethod
    def output(t, x, u, p, y):
        """y = f(u) or f(u1, u2), shape (size,)."""
        n = y.size
        binary = u.size > n
        for i in range(n):
            second = u[n + i] if binary else 0.0
            y[i] = apply_function(p.code, u[i], second)
