"""Delays: transport_delay (a fixed delay, linearized as a Pade approximation) and
variable_transport_delay (the delay an input).

Both keep a buffer of the input sampled at the hits ``t_k = offset + k Ts`` of their
``sample_time`` Ts (held states: sample k of element i in slot ``k mod N``, N the
buffer's length), and give ``y(t) = u(t - delay)`` interpolated linearly between the
two samples around ``t - delay`` (the input before the first hit: ``initial_output``).
With Ts the solver's step and a delay a whole number of steps, the value at every step
is a sample itself: exact on the grid; in between (a solver's stages, another delay)
it is the linear interpolation, of error at most ``Ts^2 / 8 max|u''|``.

A delay must be at least Ts (the interpolation then never needs the sample of the
present hit, so the output does not feed through the input), and the buffer,
``ceil(max delay / Ts) + 2`` samples per element, within ``buffer_limit``.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register, sample_index
from beltsync.primitives.math import BroadcastParameter, element
from beltsync.primitives.sampled import SAMPLING_DERIVED, SAMPLING_PARAMS, SampledElementwise

__all__ = ["buffer_length", "delayed_into", "TransportDelay", "VariableTransportDelay"]

_BUFFER_LIMIT = Parameter("buffer_limit", 100000, description="largest number of "
                          "buffered samples per element", domain="positive_integer")
_INITIAL = BroadcastParameter("initial_output", 0.0, description="output while t - delay "
                              "is before the first hit (unit of u)", shape=("*",))
_SIZE = Parameter("size", 1, description="number of elements (or follow "
                  "initial_output)", domain="positive_integer")


def buffer_length(longest: float, period: float) -> int:
    """Samples per element a buffer needs for delays up to `longest` (s) at hits every
    `period` (s): ``ceil(longest / period) + 2``."""
    return int(math.ceil(longest / period - 1e-9)) + 2


def _check_buffer(p, longest: float, name: str) -> None:
    if longest < p.period * (1.0 - 1e-9):
        raise ParameterError(f"parameter {name!r} = {longest!r} s is shorter than the "
                             f"sample time {p.period!r} s; give a delay of at least one "
                             "sample time")
    n = buffer_length(longest, p.period)
    if n > p.buffer_limit:
        raise ParameterError(f"parameter {name!r} = {longest!r} s needs a buffer of {n} "
                             f"samples (delay / sample time + 2), over parameter "
                             f"'buffer_limit' = {p.buffer_limit}")


def delayed_into(t, delay, x, p, y, start) -> None:
    """``y[i] = u_i(t - delay)`` from the buffer `x` (slots ``[start + i N, ...)``), for
    every element i (see the module docstring)."""
    s = t - delay - p.first_hit
    n_slots = p.slots
    if s < 0.0:
        for i in range(y.size):
            y[i] = element(p.initial_output, i)
        return
    j = sample_index(s, p.period)
    f = (s - j * p.period) / p.period
    if f < 1e-9:
        f = 0.0
    here = j % n_slots
    after = (j + 1) % n_slots
    for i in range(y.size):
        base = start + i * n_slots
        value = x[base + here]
        if f > 0.0:
            value = value + f * (x[base + after] - value)
        y[i] = value


def _store(t, x, u, p, xh) -> None:
    """Sample of the hit at `t` into its slot; every other slot kept."""
    for j in range(xh.size):
        xh[j] = x[j]
    k = sample_index(t - p.first_hit, p.period)
    slot = k % p.slots
    for i in range(u.size):
        xh[i * p.slots + slot] = u[i]


class _Buffered(SampledElementwise):
    """The buffer both delays share: its length (derived ``slots``) and its hits."""

    uses_period = True

    @classmethod
    def held_signals(cls, p):
        return (Signal("buffer", cls.size(p) * p.slots, description="samples of u, "
                       "slot k mod N per element"),)

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        return np.zeros(cls.size(p) * p.slots)

    @staticmethod
    def hold(t, x, u, p, xh):
        """The hit's sample into the buffer, shape (n N,)."""
        _store(t, x, u, p, xh)


@register
class TransportDelay(_Buffered):
    """Transport delay: y(t) = u(t - delay), initial_output before (Simulink's).

    Linearized as the Pade approximation of order ``pade_order`` of e^(-delay s)
    (``control.pade``), per element.
    """

    type_name = "transport_delay"
    inputs = (Signal("u", description="signal to delay"),)
    outputs = (Signal("y", description="u(t - delay)"),)
    params = (
        Parameter("delay", None, unit="s", description="the delay (>= sample_time)",
                  domain="nonnegative"),
        _INITIAL,
        Parameter("pade_order", 3, description="order of the Pade approximation a "
                  "linearization uses", domain="positive_integer"),
        _BUFFER_LIMIT,
        _SIZE,
        *SAMPLING_PARAMS,
    )
    derived = SAMPLING_DERIVED + ("slots",)
    _VALUES = ("initial_output",)

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if p.pade_order > 10:
            raise ParameterError(f"parameter 'pade_order' = {p.pade_order}: at most 10 "
                                 "(higher orders are ill-conditioned)")

    @classmethod
    def derive(cls, p) -> dict:
        values = super().derive(p)
        _check_buffer(p._replace(**values, slots=None), p.delay, "delay")
        return {**values, "slots": buffer_length(p.delay, values["period"])}

    @classmethod
    def analysis_matrices(cls, p):
        """``(A, B, C, D)`` of the Pade approximation of every element's delay (block
        diagonal), for linearization."""
        import control as ct
        num, den = ct.pade(p.delay, p.pade_order)
        A1, B1, C1, D1 = (np.atleast_2d(m) for m in ct.ssdata(ct.ss(ct.tf(num, den))))
        n = cls.size(p)
        eye = np.eye(n)
        return np.kron(eye, A1), np.kron(eye, B1), np.kron(eye, C1), np.kron(eye, D1)

    @staticmethod
    def output(t, x, u, p, y):
        """u(t - delay), shape (n,)."""
        delayed_into(t, p.delay, x, p, y, 0)


@register
class VariableTransportDelay(_Buffered):
    """Variable transport delay: y(t) = u(t - d(t)) with the delay d an input, kept in
    [sample_time, max_delay] (Simulink's Variable Transport Delay).

    Linearized by forward differences: the buffer is constant to python-control, so
    only the delay's input is seen (for a fixed delay's dynamics use
    transport_delay's Pade approximation).
    """

    type_name = "variable_transport_delay"
    inputs = (Signal("u", description="signal to delay"),
              Signal("delay", unit="s", description="the delay d(t)"))
    outputs = (Signal("y", description="u(t - d(t))", feedthrough=("delay",)),)
    params = (
        Parameter("max_delay", None, unit="s", description="largest delay (sets the "
                  "buffer)", domain="positive"),
        _INITIAL,
        _BUFFER_LIMIT,
        _SIZE,
        *SAMPLING_PARAMS,
    )
    derived = SAMPLING_DERIVED + ("slots",)
    _VALUES = ("initial_output",)

    @classmethod
    def input_signals(cls, p):
        n = cls.size(p)
        return (Signal("u", n, description="signal to delay"),
                Signal("delay", n, unit="s", description="the delay d(t)"))

    @classmethod
    def derive(cls, p) -> dict:
        values = super().derive(p)
        _check_buffer(p._replace(**values, slots=None), p.max_delay, "max_delay")
        return {**values, "slots": buffer_length(p.max_delay, values["period"])}

    @staticmethod
    def hold(t, x, u, p, xh):
        """The hit's sample of u into the buffer, shape (n N,)."""
        n = xh.size // p.slots
        _store(t, x, u[:n], p, xh)

    @staticmethod
    def output(t, x, u, p, y):
        """u(t - d) per element, d clipped to [sample_time, max_delay], shape (n,)."""
        n = y.size
        for i in range(n):
            d = u[n + i]
            d = p.period if not d >= p.period else (p.max_delay if d > p.max_delay else d)
            s = t - d - p.first_hit
            if s < 0.0:
                y[i] = element(p.initial_output, i)
                continue
            j = sample_index(s, p.period)
            f = (s - j * p.period) / p.period
            base = i * p.slots
            value = x[base + j % p.slots]
            if f > 1e-9:
                value = value + f * (x[base + (j + 1) % p.slots] - value)
            y[i] = value
