"""Discrete-time blocks: unit delay, discrete transfer function and state space,
discrete integrator (the discrete PID is in :mod:`beltsync.primitives.discrete_pid`).

Every block here is a :class:`~beltsync.primitives.sampled.Sampled` block: its hits are
``t_k = offset + k Ts`` (``sample_time`` as Simulink writes it: Ts, ``[Ts, offset]``,
-1 inherited, inf constant), its ``hold`` is its difference equation in the samples
``u_k = u(t_k)``, and its output holds ``y_k`` from ``t_k`` until the next hit. At a
hit the blocks take their hits in the diagram's data order (outputs first, then the
updates: :mod:`beltsync.sim.semantics`), so a block whose output feeds through its
input (a transfer function with ``b0 != 0``, a state space with ``D != 0``, a
backward-Euler or trapezoidal integrator) sees the sample its upstream sampled blocks
computed at this same hit, as Simulink does. All signals before the first hit are
zero (the integral starts at ``initial``), so a block started at rest gives
``control.forced_response`` of the same discrete system.

Both Ts and the offset must be whole numbers of the solver's step (the diagram's
check refuses them otherwise). Several rates may share a diagram: each block keeps
its own.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.linear import StateSpace
from beltsync.primitives.math import BroadcastParameter, element, sized
from beltsync.primitives.sampled import (SAMPLING_DERIVED, SAMPLING_PARAMS, Sampled,
                                         SampledElementwise, shift_in)

__all__ = ["method_code", "UnitDelay", "DiscreteTransferFunction", "DiscreteStateSpace",
           "DiscreteIntegrator", "METHODS", "FORWARD_EULER", "BACKWARD_EULER",
           "TRAPEZOIDAL", "feeding_through"]

#: Integration methods of the discrete PID and integrator, as their derived codes.
METHODS = ("forward_euler", "backward_euler", "trapezoidal")
FORWARD_EULER, BACKWARD_EULER, TRAPEZOIDAL = 0, 1, 2


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def method_code(method: str) -> int:
    """The derived code of an integration method (its index in METHODS)."""
    return METHODS.index(method)


def feeding_through(signal: Signal, direct: bool) -> Signal:
    """`signal` declaring feedthrough from ``u`` at a hit if `direct`, else none."""
    return dataclasses.replace(signal, feedthrough=("u",) if direct else ())


# -- unit delay ----------------------------------------------------------------------
@register
class UnitDelay(SampledElementwise):
    """Delay each element by one sample: y_k = u_(k-1), y_0 = initial (z^-1)."""

    type_name = "unit_delay"
    inputs = (Signal("u", description="signal to delay"),)
    outputs = (Signal("y", description="u at the previous hit (initial at the first)"),)
    held_states = (
        Signal("next", description="u_k, the output of the next hit", initial="initial"),
        Signal("y_held", description="output y_k", initial="initial"),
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
        """[next, y_k] = [u_k, next] at a hit, shape (2 n,)."""
        shift_in(x, u, xh)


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
class DiscreteTransferFunction(Sampled):
    """Discrete transfer function: Y(z) = (b0 + b1 z^-1 + ...) / (a0 + a1 z^-1 + ...) U(z).

    Difference equation ``a0 y_k = sum_j b_j u_(k-j) - sum_(j>=1) a_j y_(k-j)``,
    realised in transposed direct form II (as ``scipy.signal.lfilter``): with N + 1
    the longer polynomial's length and both over a0, ``y_k = b0 u_k + w_0``,
    ``w_j <- b_(j+1) u_k - a_(j+1) y_k + w_(j+1)`` (w_N = 0). Starts at rest. The
    output feeds through the input at a hit when ``b0 != 0``.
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
        return {**super().derive(p), "b": _frozen(b), "a": _frozen(a)}

    @classmethod
    def output_signals(cls, p):
        return (feeding_through(cls.outputs[0], p.num[0] != 0.0),)

    @classmethod
    def held_signals(cls, p):
        order = max(p.num.size, p.den.size) - 1
        w = (sized(cls.held_states[0], order),) if order else ()
        return w + (cls.held_states[1],)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[w, y_k] after hit k, shape (N + 1,)."""
        order = p.b.size - 1
        w0 = x[0] if order else 0.0
        yk = p.b[0] * u[0] + w0
        for j in range(order):
            later = x[j + 1] if j + 1 < order else 0.0
            xh[j] = p.b[j + 1] * u[0] - p.a[j + 1] * yk + later
        xh[order] = yk


# -- discrete state space ------------------------------------------------------------
@register
class DiscreteStateSpace(Sampled):
    """Discrete state space: x_(k+1) = A x_k + B u_k, y_k = C x_k + D u_k.

    ``x_0 = initial``; before the first hit the output is ``C x_0``. Shapes as for
    ``state_space`` (u has the columns of B, y the rows of C). The output feeds
    through the input at a hit when ``D != 0``.
    """

    type_name = "discrete_state_space"
    inputs = (Signal("u", "n_in", description="input u_k"),)
    outputs = (Signal("y", "n_out", description="output y_k, held between hits",
                      feedthrough=("u",), direct_if="direct"),)
    held_states = (
        Signal("next", "n_states", description="the state x_(k+1) of the next hit",
               initial="initial"),
        Signal("y_held", "n_out", description="output y_k"),
    )
    params = StateSpace.params + SAMPLING_PARAMS
    derived = SAMPLING_DERIVED + StateSpace.derived

    @classmethod
    def check(cls, p) -> None:
        StateSpace.check(p)

    @classmethod
    def derive(cls, p) -> dict:
        return {**super().derive(p), **StateSpace.derive(p)}

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """[x_0, C x_0], shape (n + rows of C,)."""
        x0 = np.broadcast_to(np.asarray(p.initial, float), (p.A.shape[0],))
        return np.concatenate([x0, p.C @ x0])

    @staticmethod
    def hold(t, x, u, p, xh):
        """[x_(k+1), y_k] at a hit, shape (n + rows of C,)."""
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


# -- discrete integrator -------------------------------------------------------------
@register
class DiscreteIntegrator(SampledElementwise):
    """Discrete integrator of each element, y_k = y_(k-1) + K Ts * (increment).

    Increments: forward Euler ``u_(k-1)``, backward Euler ``u_k``, trapezoidal
    ``(u_k + u_(k-1)) / 2``; with ``y_(-1) = initial`` and ``u_(-1) = 0``, that is
    ``control.c2d(K/s, Ts, method)`` (``euler``, ``backward_diff``, ``tustin``) started
    at rest, plus ``initial``. The output feeds through the input at a hit with
    backward Euler and trapezoidal.
    """

    type_name = "discrete_integrator"
    inputs = (Signal("u", description="integrand"),)
    outputs = (Signal("y", description="integral y_k, held between hits"),)
    held_states = (
        Signal("u_previous", description="the input at the previous hit"),
        Signal("y_held", description="integral y_k", initial="initial"),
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
    uses_period = True
    _VALUES = ("K", "initial")

    @classmethod
    def derive(cls, p) -> dict:
        return {**super().derive(p), "method_code": method_code(p.method)}

    @classmethod
    def output_signals(cls, p):
        return tuple(feeding_through(s, p.method != "forward_euler")
                     for s in super().output_signals(p))

    @staticmethod
    def hold(t, x, u, p, xh):
        """[u_k, y_k] at a hit, shape (2 n,)."""
        n = u.size
        for i in range(n):
            if p.method_code == FORWARD_EULER:
                increment = x[i]
            elif p.method_code == BACKWARD_EULER:
                increment = u[i]
            else:
                increment = 0.5 * (u[i] + x[i])
            xh[n + i] = x[n + i] + element(p.K, i) * p.period * increment
            xh[i] = u[i]
