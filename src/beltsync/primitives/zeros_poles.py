"""Linear blocks given by zeros, poles and gain, and the element-wise discrete filter.

``zero_pole`` (continuous) and ``discrete_zero_pole`` are ``transfer_function`` and
``discrete_transfer_function`` with their polynomials computed once from the roots:
``num = gain * prod(s - z_i)``, ``den = prod(s - p_j)`` (numpy's ``poly``). A root
list is a list of numbers (real roots) or of rows ``[re, im]``: a row with ``im != 0``
stands for the conjugate pair ``re +- j im`` (so the polynomials are real), a row with
``im == 0`` for one real root.

``discrete_filter`` is Simulink's Discrete Filter: numerator and denominator in
ascending powers of z^-1, one filter per element of a vector signal (``size``); the
default denominator ``[1]`` makes it an FIR filter (a moving average with
``num: [0.25, 0.25, 0.25, 0.25]``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.discrete import DiscreteTransferFunction, feeding_through
from beltsync.primitives.sampled import (SAMPLING_DERIVED, SAMPLING_PARAMS,
                                         SampledElementwise, sampling)
from beltsync.primitives.linear import TransferFunction, controllable_canonical
from beltsync.primitives.math import BroadcastParameter, sized

__all__ = ["RootsParameter", "roots_of", "ZeroPole", "DiscreteZeroPole",
           "DiscreteFilter"]


@dataclasses.dataclass(frozen=True)
class RootsParameter(Parameter):
    """Roots: a list of numbers (real roots) or of rows ``[re, im]`` (a conjugate pair
    for ``im != 0``); an empty list is no roots."""

    def _check_shape(self, array: np.ndarray, where: str) -> None:
        if array.ndim == 1 or (array.ndim == 2 and array.shape[1] == 2):
            return
        raise ParameterError(f"{where}: expected a list of numbers or of rows [re, im], "
                             f"got shape {array.shape}")


def roots_of(value) -> np.ndarray:
    """The complex roots a :class:`RootsParameter` value stands for."""
    value = np.asarray(value, dtype=float)
    if value.ndim == 1:
        return value.astype(complex)
    roots = []
    for re, im in value:
        roots += [complex(re, im), complex(re, -im)] if im != 0 else [complex(re, 0.0)]
    return np.array(roots, dtype=complex)


def _polynomial(roots) -> np.ndarray:
    """prod(s - r) for the roots `roots`, highest power first, real."""
    return np.real(np.poly(roots)) if len(roots) else np.array([1.0])


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _zpk(p) -> tuple:
    """``(num, den)`` of parameters `p` (zeros, poles, gain), highest power first;
    ParameterError if there are more zeros than poles (improper)."""
    zeros, poles = roots_of(p.zeros), roots_of(p.poles)
    if zeros.size > poles.size:
        raise ParameterError(f"{zeros.size} zeros and {poles.size} poles: the system is "
                             "improper (give at most as many zeros as poles)")
    return p.gain * _polynomial(zeros), _polynomial(poles)


_ROOT_PARAMS = (
    RootsParameter("zeros", (), description="zeros: numbers, or rows [re, im] for "
                   "conjugate pairs", shape=("*",)),
    RootsParameter("poles", (-1.0,), description="poles: numbers, or rows [re, im] for "
                   "conjugate pairs", shape=("*",)),
    Parameter("gain", 1.0, description="gain k of k prod(s - z) / prod(s - p)"),
)


@register
class ZeroPole(TransferFunction):
    """Zero-pole-gain transfer function: Y(s) = gain prod(s - z_i) / prod(s - p_j) U(s).

    Realised as ``transfer_function`` of the expanded polynomials (controllable
    canonical form); the default is 1 / (s + 1).
    """

    type_name = "zero_pole"
    params = _ROOT_PARAMS + (
        BroadcastParameter("initial", 0.0, description="x at t = 0", shape=("*",)),)
    derived = ("num", "den") + TransferFunction.derived

    @classmethod
    def check(cls, p) -> None:
        _zpk(p)

    @classmethod
    def derive(cls, p) -> dict:
        num, den = _zpk(p)
        with_polynomials = p._replace(num=_frozen(num), den=_frozen(den))
        TransferFunction.check(with_polynomials)
        return {"num": with_polynomials.num, "den": with_polynomials.den,
                **TransferFunction.derive(with_polynomials)}

    @classmethod
    def linear_matrices(cls, p):
        return controllable_canonical(p.num, p.den)


@register
class DiscreteZeroPole(DiscreteTransferFunction):
    """Discrete zero-pole-gain: Y(z) = gain prod(z - z_i) / prod(z - p_j) U(z), held
    between hits.

    With n poles and m <= n zeros, the same in powers of z^-1 is
    ``z^-(n-m) gain prod(1 - z_i z^-1) / prod(1 - p_j z^-1)``, realised as
    ``discrete_transfer_function`` (transposed direct form II); starts at rest.
    """

    type_name = "discrete_zero_pole"
    params = _ROOT_PARAMS + SAMPLING_PARAMS
    derived = SAMPLING_DERIVED + ("b", "a")

    @classmethod
    def check(cls, p) -> None:
        _zpk(p)

    @classmethod
    def derive(cls, p) -> dict:
        num, den = _zpk(p)
        b = np.zeros(den.size)
        b[den.size - num.size:] = num      # z^-(n - m) times the numerator
        return {**sampling(p), "b": _frozen(b / den[0]), "a": _frozen(den / den[0])}

    @classmethod
    def output_signals(cls, p):
        return (feeding_through(cls.outputs[0], p.b[0] != 0.0),)

    @classmethod
    def held_signals(cls, p):
        order = p.b.size - 1
        w = (sized(cls.held_states[0], order),) if order else ()
        return w + (cls.held_states[1],)


@register
class DiscreteFilter(SampledElementwise):
    """Discrete filter of each element, in powers of z^-1 (Simulink's Discrete Filter):
    Y(z) = (b0 + b1 z^-1 + ...) / (a0 + a1 z^-1 + ...) U(z); FIR with ``den: [1]``.

    Per element the difference equation of ``scipy.signal.lfilter``, transposed direct
    form II, starting at rest; the output holds y_k between hits and feeds through the
    input at a hit when ``b0 != 0``.
    """

    type_name = "discrete_filter"
    inputs = (Signal("u", description="input"),)
    outputs = (Signal("y", description="filtered y_k, held between hits"),)
    held_states = (Signal("y_held", description="output y_k"),)
    params = (
        Parameter("num", (0.5, 0.5), description="numerator b0, b1, ... (ascending "
                  "powers of z^-1)", shape=("*",)),
        Parameter("den", (1.0,), description="denominator a0, a1, ... (ascending powers "
                  "of z^-1), a0 != 0; [1]: FIR", shape=("*",)),
        Parameter("size", 1, description="number of elements, each filtered alike",
                  domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    derived = SAMPLING_DERIVED + ("b", "a", "order")

    @classmethod
    def check(cls, p) -> None:
        DiscreteTransferFunction.check(p)

    @classmethod
    def derive(cls, p) -> dict:
        n = max(p.num.size, p.den.size)
        b, a = np.zeros(n), np.zeros(n)
        b[:p.num.size], a[:p.den.size] = p.num, p.den
        return {**sampling(p), "b": _frozen(b / p.den[0]), "a": _frozen(a / p.den[0]),
                "order": n - 1}

    @classmethod
    def output_signals(cls, p):
        return (feeding_through(sized(cls.outputs[0], p.size), p.num[0] != 0.0),)

    @classmethod
    def held_signals(cls, p):
        w = (Signal("w", p.order * p.size, description="transposed direct form II "
                    "states, order per element"),) if p.order else ()
        return w + (sized(cls.held_states[0], p.size),)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[w (order per element), y_k] after hit k, shape ((order + 1) n,)."""
        n, order = u.size, p.order
        for i in range(n):
            base = i * order
            w0 = x[base] if order else 0.0
            yk = p.b[0] * u[i] + w0
            for j in range(order):
                later = x[base + j + 1] if j + 1 < order else 0.0
                xh[base + j] = p.b[j + 1] * u[i] - p.a[j + 1] * yk + later
            xh[order * n + i] = yk
