"""Discrete-time blocks: unit delay, discrete transfer function and state space,
discrete integrator (the discrete PID is in :mod:`beltsync.primitives.discrete_pid`).

Sample hits
-----------
Each block has a ``sample_time`` Ts (s) and an ``offset`` (s, ``0 <= offset < Ts``):
its hits are ``t_k = offset + k Ts``, k = 0, 1, ... Every signal of the block is a
difference equation in the samples ``u_k = u(t_k)``; the output holds ``y_k`` from
``t_k`` until the next hit (no direct feedthrough: the output is a held state). All
signals before the first hit are zero (the integral starts at ``initial``), so a
block started at rest gives ``control.forced_response`` of the same discrete system.

The simulator calls ``hold`` at every multiple of the derived ``hit_period`` (Ts, or
Ts / q when ``offset / Ts = r / q``); ``hold`` computes at the block's own hits and
keeps the held values unchanged at the others. Both Ts and ``hit_period`` must be whole
numbers of the solver's step (the layout refuses them otherwise). Several rates may
share a diagram: each block keeps its own.

Inputs at a hit are the signals at ``t_k`` as they are just before the hit (the
simulator's rule for every held state, also the zero-order hold's): exact for inputs
computed from continuous states. A discrete block fed by another sampled block with a
hit at the same instant sees that block's previous sample (one sample more delay than
Simulink, which computes outputs in sorted order before the updates).

Held state layout. A block whose difference equation is ``x_(k+1) = f(x_k, u_k)``,
``y_k = g(x_k, u_k)`` keeps ``[next, y]``: at hit k, ``x_k`` is the stored ``next``,
``y_k = g(x_k, u_k)`` is stored for the output and ``next`` becomes ``f(x_k, u_k)``.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register, sample_index
from beltsync.primitives.linear import StateSpace
from beltsync.primitives.math import BroadcastParameter, Elementwise, element, sized

__all__ = ["sampling", "is_hit", "keep_held", "Sampled", "method_code", "UnitDelay",
           "DiscreteTransferFunction", "DiscreteStateSpace", "DiscreteIntegrator",
           "METHODS", "FORWARD_EULER", "BACKWARD_EULER", "TRAPEZOIDAL",
           "SAMPLING_PARAMS", "SAMPLING_DERIVED"]

#: Largest denominator q of offset / sample_time = r / q (offsets are simple fractions).
_MAX_PHASES = 1000

#: Integration methods of the discrete PID and integrator, as their derived codes.
METHODS = ("forward_euler", "backward_euler", "trapezoidal")
FORWARD_EULER, BACKWARD_EULER, TRAPEZOIDAL = 0, 1, 2

SAMPLING_PARAMS = (
    Parameter("sample_time", None, "s", "period Ts of the block's sample hits (no "
              "default: a modelling choice)", "positive"),
    Parameter("offset", 0.0, "s", "time of the first hit, 0 <= offset < sample_time",
              "nonnegative"),
)
#: Derived sampling values: the period of the simulator's calls of ``hold``, the calls
#: per hit, and the call index of the first hit.
SAMPLING_DERIVED = ("hit_period", "ratio", "phase")


def sampling(p) -> dict:
    """The derived sampling values of parameters `p` (``sample_time``, ``offset``).

    Returns
    -------
    dict
        ``hit_period`` (s): ``sample_time / q``, where ``offset / sample_time = r / q``
        in lowest terms (q = 1 without offset); ``ratio`` = q; ``phase`` = r.

    Raises
    ------
    ParameterError
        If ``offset >= sample_time``, or ``offset / sample_time`` is not a fraction
        r / q with q <= 1000.
    """
    ts, offset = float(p.sample_time), float(p.offset)
    if offset >= ts:
        raise ParameterError(f"parameter 'offset' = {offset!r} must be less than "
                             f"parameter 'sample_time' = {ts!r}")
    if offset == 0.0:
        return {"hit_period": ts, "ratio": 1, "phase": 0}
    fraction = Fraction(offset / ts).limit_denominator(_MAX_PHASES)
    if abs(float(fraction) - offset / ts) > 1e-9:
        raise ParameterError(f"parameter 'offset' = {offset!r} is not a simple fraction "
                             f"r/q (q <= {_MAX_PHASES}) of sample_time = {ts!r}")
    return {"hit_period": ts / fraction.denominator, "ratio": fraction.denominator,
            "phase": fraction.numerator}


def is_hit(t, p) -> bool:
    """Whether time `t` (s), a multiple of ``p.hit_period``, is one of the block's hits
    ``offset + k sample_time``, k >= 0."""
    m = sample_index(t, p.hit_period)
    return m >= p.phase and (m - p.phase) % p.ratio == 0


def keep_held(x, start, xh) -> None:
    """Not a hit: every held value stays (``x[start:]`` are the held states)."""
    for j in range(xh.size):
        xh[j] = x[start + j]


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


class Sampled(Elementwise):
    """Base of element-by-element sampled blocks: the sampling derived values."""

    sample_time = "hit_period"
    derived = SAMPLING_DERIVED

    @classmethod
    def derive(cls, p) -> dict:
        return sampling(p)


def method_code(method: str) -> int:
    """The derived code of an integration method (its index in METHODS)."""
    return METHODS.index(method)


# -- unit delay ----------------------------------------------------------------------
@register
class UnitDelay(Sampled):
    """Delay each element by one sample: y_k = u_(k-1), y_0 = initial (z^-1)."""

    type_name = "unit_delay"
    inputs = (Signal("u", description="signal to delay"),)
    outputs = (Signal("y", description="u at the previous hit (initial at the first)"),)
    held_states = (
        Signal("y_held", description="output y_k", initial="initial"),
        Signal("next", description="u_k, the output of the next hit", initial="initial"),
    )
    params = (
        BroadcastParameter("initial", 0.0, description="output before and at the first "
                           "hit (unit of u)", shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow 'initial')",
                  domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    _VALUES = ("initial",)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[y_k, next] = [next, u_k] at a hit, shape (2 n,)."""
        if not is_hit(t, p):
            keep_held(x, 0, xh)
            return
        n = u.size
        for i in range(n):
            xh[i] = x[n + i]
            xh[n + i] = u[i]

    @staticmethod
    def output(t, x, u, p, y):
        """y = y_k, shape (n,)."""
        for i in range(y.size):
            y[i] = x[i]


# -- discrete transfer function ------------------------------------------------------
def _z_polynomials(num, den):
    """``(b, a)``: num and den in ascending powers of z^-1, padded to one length
    N + 1 and divided by ``den[0]``."""
    n = max(len(num), len(den))
    b, a = np.zeros(n), np.zeros(n)
    b[:len(num)] = num
    a[:len(den)] = den
    return b / den[0], a / den[0]


@register
class DiscreteTransferFunction(Primitive):
    """Discrete transfer function: Y(z) = (b0 + b1 z^-1 + ...) / (a0 + a1 z^-1 + ...) U(z).

    Difference equation ``a0 y_k = sum_j b_j u_(k-j) - sum_(j>=1) a_j y_(k-j)``,
    realised in transposed direct form II (as ``scipy.signal.lfilter``): with N + 1
    the longer polynomial's length and both over a0, ``y_k = b0 u_k + w_0``,
    ``w_j <- b_(j+1) u_k - a_(j+1) y_k + w_(j+1)`` (w_N = 0). Starts at rest.
    """

    type_name = "discrete_transfer_function"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="output y_k, held between hits"),)
    held_states = (
        Signal("w", description="transposed direct form II states"),
        Signal("y_held", description="output y_k"),
    )
    params = (
        Parameter("num", (1.0,), description="numerator b0, b1, ... (ascending powers "
                  "of z^-1)", shape=("*",)),
        Parameter("den", (1.0, -0.5), description="denominator a0, a1, ... (ascending "
                  "powers of z^-1), a0 != 0", shape=("*",)),
        *SAMPLING_PARAMS,
    )
    sample_time = "hit_period"
    derived = SAMPLING_DERIVED + ("b", "a")

    @classmethod
    def check(cls, p) -> None:
        if p.den.size == 0 or p.den[0] == 0:
            raise ParameterError(f"parameter 'den' = {p.den.tolist()!r}: the first "
                                 "coefficient a0 must be non-zero")
        if p.num.size == 0:
            raise ParameterError("parameter 'num' is empty: give at least b0")

    @classmethod
    def derive(cls, p) -> dict:
        b, a = _z_polynomials(p.num, p.den)
        return {**sampling(p), "b": _frozen(b), "a": _frozen(a)}

    @classmethod
    def held_signals(cls, p):
        order = max(p.num.size, p.den.size) - 1
        w = (sized(cls.held_states[0], order),) if order else ()
        return w + (cls.held_states[1],)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[w, y_k] after hit k, shape (N + 1,)."""
        if not is_hit(t, p):
            keep_held(x, 0, xh)
            return
        order = p.b.size - 1
        w0 = x[0] if order else 0.0
        yk = p.b[0] * u[0] + w0
        for j in range(order):
            later = x[j + 1] if j + 1 < order else 0.0
            xh[j] = p.b[j + 1] * u[0] - p.a[j + 1] * yk + later
        xh[order] = yk

    @staticmethod
    def output(t, x, u, p, y):
        """y = y_k, shape (1,)."""
        y[0] = x[p.b.size - 1]


# -- discrete state space ------------------------------------------------------------
@register
class DiscreteStateSpace(Primitive):
    """Discrete state space: x_(k+1) = A x_k + B u_k, y_k = C x_k + D u_k.

    ``x_0 = initial``; before the first hit the output is ``C x_0``. Shapes as for
    ``state_space`` (u has the columns of B, y the rows of C).
    """

    type_name = "discrete_state_space"
    inputs = (Signal("u", description="input u_k"),)
    outputs = (Signal("y", description="output y_k, held between hits"),)
    held_states = (
        Signal("next", description="the state x_(k+1) of the next hit", initial="initial"),
        Signal("y_held", description="output y_k"),
    )
    params = StateSpace.params + SAMPLING_PARAMS
    sample_time = "hit_period"
    derived = SAMPLING_DERIVED + ("D_full",)

    @classmethod
    def check(cls, p) -> None:
        StateSpace.check(p)

    @classmethod
    def derive(cls, p) -> dict:
        return {**sampling(p), **StateSpace.derive(p)}

    @classmethod
    def input_signals(cls, p):
        return (sized(cls.inputs[0], p.B.shape[1]),)

    @classmethod
    def output_signals(cls, p):
        return (sized(cls.outputs[0], p.C.shape[0]),)

    @classmethod
    def held_signals(cls, p):
        return (sized(cls.held_states[0], p.A.shape[0]),
                sized(cls.held_states[1], p.C.shape[0]))

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """[x_0, C x_0], shape (n + rows of C,)."""
        x0 = np.broadcast_to(np.asarray(p.initial, float), (p.A.shape[0],))
        return np.concatenate([x0, p.C @ x0])

    @staticmethod
    def hold(t, x, u, p, xh):
        """[x_(k+1), y_k] at a hit, shape (n + rows of C,)."""
        if not is_hit(t, p):
            keep_held(x, 0, xh)
            return
        n, rows = p.A.shape[0], p.C.shape[0]
        for r in range(rows):
            acc = 0.0
            for c in range(n):
                acc += p.C[r, c] * x[c]
            for c in range(u.size):
                acc += p.D_full[r, c] * u[c]
            xh[n + r] = acc
        for r in range(n):
            acc = 0.0
            for c in range(n):
                acc += p.A[r, c] * x[c]
            for c in range(u.size):
                acc += p.B[r, c] * u[c]
            xh[r] = acc

    @staticmethod
    def output(t, x, u, p, y):
        """y = y_k, shape (rows of C,)."""
        n = p.A.shape[0]
        for r in range(y.size):
            y[r] = x[n + r]


# -- discrete integrator -------------------------------------------------------------
@register
class DiscreteIntegrator(Sampled):
    """Discrete integrator of each element, y_k = y_(k-1) + K Ts * (increment).

    Increments: forward Euler ``u_(k-1)``, backward Euler ``u_k``, trapezoidal
    ``(u_k + u_(k-1)) / 2``; with ``y_(-1) = initial`` and ``u_(-1) = 0``, that is
    ``control.c2d(K/s, Ts, method)`` (``euler``, ``backward_diff``, ``tustin``) started
    at rest, plus ``initial``.
    """

    type_name = "discrete_integrator"
    inputs = (Signal("u", description="integrand"),)
    outputs = (Signal("y", description="integral y_k, held between hits"),)
    held_states = (
        Signal("y_held", description="integral y_k", initial="initial"),
        Signal("u_previous", description="the input at the previous hit"),
    )
    params = (
        BroadcastParameter("K", 1.0, description="gain", shape=("*",)),
        Parameter("method", "forward_euler", description="integration method",
                  domain="choice", choices=METHODS),
        BroadcastParameter("initial", 0.0, description="y before the first hit (unit of "
                           "u times s)", shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow K, initial)",
                  domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    derived = SAMPLING_DERIVED + ("method_code",)
    _VALUES = ("K", "initial")

    @classmethod
    def derive(cls, p) -> dict:
        return {**sampling(p), "method_code": method_code(p.method)}

    @staticmethod
    def hold(t, x, u, p, xh):
        """[y_k, u_k] at a hit, shape (2 n,)."""
        if not is_hit(t, p):
            keep_held(x, 0, xh)
            return
        n = u.size
        for i in range(n):
            if p.method_code == FORWARD_EULER:
                increment = x[n + i]
            elif p.method_code == BACKWARD_EULER:
                increment = u[i]
            else:
                increment = 0.5 * (u[i] + x[n + i])
            xh[i] = x[i] + element(p.K, i) * p.sample_time * increment
            xh[n + i] = u[i]

    @staticmethod
    def output(t, x, u, p, y):
        """y = y_k, shape (n,)."""
        for i in range(y.size):
            y[i] = x[i]
