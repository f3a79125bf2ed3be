"""Source blocks: constant, step, ramp, clock, uniform noise, and the zero-order hold.

Sources have no inputs (except ``zero_order_hold``). Value parameters are a number or a
list of numbers; the output's element count is the broadcast of ``size`` and their
lengths (see :mod:`beltsync.primitives.math`).

Noise is sample-and-hold and *counter-based*: the value of sample ``k`` of element
``i`` is a pure function of ``(seed, i, k)`` (:func:`uniform_unit`), computed by the
held state's ``hold`` at the sample hit ``t = k * sample_time``. Nothing is drawn when a
kernel is called, so the same model with the same seed gives the same noise whatever
the solver, the order of calls or the number of trial evaluations.
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register, sample_index
from beltsync.primitives.math import BroadcastParameter, Elementwise, element, sized
from beltsync.primitives.sampled import SAMPLING_PARAMS, SampledElementwise

__all__ = [
    "mix64", "uniform_unit", "uniform_unit_into", "uniform_element", "Constant", "Step", "Ramp", "Clock", "UniformNoise",
    "ZeroOrderHold",
]

_SIZE = Parameter("size", 1, description="number of output elements (or follow the "
                  "value parameters)", domain="positive_integer")


def _value(name: str, default: float, description: str) -> BroadcastParameter:
    return BroadcastParameter(name, default, description=description, shape=("*",))


# -- deterministic signals -----------------------------------------------------------
@register
class Constant(Primitive):
    """Constant output: y = value (one element per element of ``value``)."""

    type_name = "constant"
    outputs = (Signal("y", description="the constant value"),)
    params = (_value("value", 1.0, "output value: a number or a list"),)

    @classmethod
    def output_signals(cls, p):
        return (sized(cls.outputs[0], int(np.size(p.value))),)

    @staticmethod
    def output(t, x, u, p, y):
        """y = value, shape (n,)."""
        for i in range(y.size):
            y[i] = element(p.value, i)


@register
class Step(Elementwise):
    """Step: y = initial for t < step_time, y = final for t >= step_time (Simulink)."""

    type_name = "step"
    outputs = (Signal("y", description="initial before step_time, final from it on"),)
    params = (
        Parameter("step_time", 1.0, unit="s", description="time of the step"),
        _value("initial", 0.0, "value before step_time"),
        _value("final", 1.0, "value from step_time on"),
        _SIZE,
    )
    _VALUES = ("initial", "final")

    @staticmethod
    def output(t, x, u, p, y):
        """The step's value at time `t` (s), shape (n,)."""
        for i in range(y.size):
            y[i] = element(p.final, i) if t >= p.step_time else element(p.initial, i)

    @classmethod
    def python_kernels(cls, p) -> dict:
        """:meth:`output` in Python floats (:mod:`beltsync.primitives.floats`)."""
        from beltsync.primitives.floats import values
        n = cls.size(p)
        step_time, initial, final = float(p.step_time), values(p.initial, n), values(p.final, n)

        def output(t, x, u, p, y):
            y[:] = final if t >= step_time else initial
        return {"output": output}

    crossing_text = "t at step_time"

    @classmethod
    def crossing_count(cls, p) -> int:
        return 1

    @staticmethod
    def crossings(t, x, u, p, z):
        """t - step_time."""
        z[0] = t - p.step_time

    @staticmethod
    def mode_output(t, x, u, p, s, y):
        """final from the crossing of step_time on (its sign `s`), else initial."""
        for i in range(y.size):
            y[i] = element(p.final, i) if s[0] >= 0 else element(p.initial, i)


@register
class Ramp(Elementwise):
    """Ramp: y = initial + slope * max(0, t - start_time)."""

    type_name = "ramp"
    outputs = (Signal("y", description="initial, then rising at slope from start_time"),)
    params = (
        _value("slope", 1.0, "rate of change after start_time (unit of y per s)"),
        Parameter("start_time", 0.0, unit="s", description="time the ramp starts"),
        _value("initial", 0.0, "value up to start_time"),
        _SIZE,
    )
    _VALUES = ("slope", "initial")

    @staticmethod
    def output(t, x, u, p, y):
        """The ramp's value at time `t` (s), shape (n,)."""
        elapsed = t - p.start_time if t > p.start_time else 0.0
        for i in range(y.size):
            y[i] = element(p.initial, i) + element(p.slope, i) * elapsed


@register
class Clock(Primitive):
    """Simulation time: y = t."""

    type_name = "clock"
    outputs = (Signal("y", unit="s", description="time t"),)

    @staticmethod
    def output(t, x, u, p, y):
        """y = t (s), shape (1,)."""
        y[0] = t


# -- counter-based uniform numbers ---------------------------------------------------
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)   # 2**64 / golden ratio: splitmix64's increment
_MIX_1 = np.uint64(0xBF58476D1CE4E5B9)    # splitmix64's finaliser (Steele, Lea, Flood 2014)
_MIX_2 = np.uint64(0x94D049BB133111EB)
_SHIFT_1, _SHIFT_2, _SHIFT_3 = np.uint64(30), np.uint64(27), np.uint64(31)
_MANTISSA_SHIFT = np.uint64(11)           # keep the top 53 bits: a double's precision
_UNIT = 1.0 / 9007199254740992.0          # 2**-53
SEED_LIMIT = 2 ** 53                      # seeds pass through float parameters exactly below it


def mix64(z: np.ndarray) -> np.ndarray:
    """splitmix64's finaliser, element by element: a bijection of uint64 with
    avalanche (every input bit flips each output bit with probability about 1/2).

    Parameters
    ----------
    z : ndarray of uint64, shape (n,)
        Arrays only: numpy wraps array arithmetic modulo 2**64 silently, as numba does.

    Returns
    -------
    ndarray of uint64, shape (n,)
    """
    z = (z ^ (z >> _SHIFT_1)) * _MIX_1
    z = (z ^ (z >> _SHIFT_2)) * _MIX_2
    return z ^ (z >> _SHIFT_3)


def uniform_unit(seed: int, n: int, k: int) -> np.ndarray:
    """Sample `k` of elements ``0..n-1`` of the uniform stream `seed`, in [0, 1).

    The key is hashed in three rounds, ``h = mix64(mix64(mix64(seed + G) + (i + 1) G)
    + (k + 1) G)`` with G splitmix64's golden increment; for a fixed seed and element
    each round is a bijection of k, so no two samples of one element share a hash. The
    top 53 bits give a double ``m * 2**-53``, m in [0, 2**53).

    Parameters
    ----------
    seed : int
        Stream, ``0 <= seed < 2**53``.
    n : int
        Number of elements.
    k : int
        Sample index, ``k >= 0``.

    Returns
    -------
    ndarray of float, shape (n,)
        Values in [0, 1).
    """
    h = mix64(np.full(n, seed, dtype=np.uint64) + _GOLDEN)
    h = mix64(h + (np.arange(n, dtype=np.uint64) + np.uint64(1)) * _GOLDEN)
    h = mix64(h + np.full(n, k + 1, dtype=np.uint64) * _GOLDEN)
    return (h >> _MANTISSA_SHIFT).astype(np.float64) * _UNIT


def uniform_unit_into(seed: int, k: int, out: np.ndarray) -> None:
    """Write sample `k` of elements ``0..n-1`` of stream `seed` into `out` (shape (n,)):
    the values of :func:`uniform_unit`.

    Compiled with numba this runs :func:`numba_overloads`' implementation instead, the
    same rounds on uint64 scalars, which allocates nothing (numpy warns on scalar
    uint64 overflow, so the Python form works on arrays).
    """
    out[:] = uniform_unit(seed, out.size, k)


_MASK = (1 << 64) - 1


def _mix_int(z: int) -> int:
    """:func:`mix64` on a Python int (exact: Python ints do not wrap, so mask)."""
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def uniform_element(seed: int, i: int, k: int) -> float:
    """Sample `k` of element `i` of the uniform stream `seed`, in [0, 1): the value
    ``uniform_unit(seed, n, k)[i]`` for any n > i, one number at a time (for kernels
    that need several numbers per element, as the Gaussian sources). Compiled, numba's
    implementation from :func:`numba_overloads` (uint64 scalars) runs instead."""
    golden = 0x9E3779B97F4A7C15
    h = _mix_int((int(seed) + golden) & _MASK)
    h = _mix_int((h + (int(i) + 1) * golden) & _MASK)
    h = _mix_int((h + (int(k) + 1) * golden) & _MASK)
    return float(h >> 11) * _UNIT


def numba_overloads() -> set:
    """Register numba's implementation of :func:`uniform_unit_into`; returns the names
    of the functions so implemented (``beltsync.sim.compiled`` calls this before
    compiling, and compiles the other functions of the module as they are)."""
    from numba.extending import overload, register_jitable

    @register_jitable
    def mix(z):
        z = (z ^ (z >> _SHIFT_1)) * _MIX_1
        z = (z ^ (z >> _SHIFT_2)) * _MIX_2
        return z ^ (z >> _SHIFT_3)

    @overload(uniform_unit_into)
    def _uniform_unit_into(seed, k, out):
        def implementation(seed, k, out):
            first = mix(np.uint64(seed) + _GOLDEN)
            step = np.uint64(k + 1) * _GOLDEN
            for i in range(out.size):
                h = mix(mix(first + np.uint64(i + 1) * _GOLDEN) + step)
                out[i] = np.float64(h >> _MANTISSA_SHIFT) * _UNIT
        return implementation

    @overload(uniform_element)
    def _uniform_element(seed, i, k):
        def implementation(seed, i, k):
            h = mix(np.uint64(seed) + _GOLDEN)
            h = mix(h + np.uint64(i + 1) * _GOLDEN)
            h = mix(h + np.uint64(k + 1) * _GOLDEN)
            return np.float64(h >> _MANTISSA_SHIFT) * _UNIT
        return implementation
    return {"uniform_unit_into", "uniform_element", "_mix_int"}


@register
class UniformNoise(Elementwise):
    """Sample-and-hold uniform noise in [low, high), independent per element.

    At the sample hit ``t_k = k * sample_time`` the held state ``value`` becomes
    ``low + (high - low) * uniform_unit(seed, n, k)`` and the output holds it until the
    next hit; ``hold(t, ...)`` uses k = sample_index(t, sample_time), so a call between
    hits gives the latest hit's value. Before any hit (and for t < 0) the value is sample
    0. Elements are separate streams, and one seed gives one realisation: use different
    seeds for independent noise sources. The paper's disturbances (Section 9) are of
    this kind: +-10 N*m on the joint torques, +-1e-3 rad on the angle sensors.
    """

    type_name = "uniform_noise"
    outputs = (Signal("y", description="the held noise sample"),)
    held_states = (Signal("value", description="noise sample of the latest hit"),)
    sample_time = "sample_time"
    params = (
        _value("low", -1.0, "lower end of the range (Simulink's default -1)"),
        _value("high", 1.0, "upper end of the range (Simulink's default 1)"),
        _SIZE,
        Parameter("seed", 0, description="stream number, 0 <= seed < 2**53",
                  domain="integer"),
        Parameter("sample_time", None, unit="s", description="period of the samples "
                  "(no default: it is a modelling choice)", domain="positive"),
    )
    _VALUES = ("low", "high")

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if np.any(p.low > p.high):
            raise ParameterError(f"parameter 'low' = {p.low.tolist()!r} exceeds "
                                 f"parameter 'high' = {p.high.tolist()!r}")
        if not 0 <= p.seed < SEED_LIMIT:
            raise ParameterError(f"parameter 'seed' = {p.seed!r} must be in [0, 2**53)")


    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """Sample 0, shape (n,)."""
        value = np.zeros(cls.size(p))
        cls.hold(0.0, np.zeros(0), np.zeros(0), p, value)
        return value

    @staticmethod
    def hold(t, x, u, p, xh):
        """The sample of the hit at or before time `t` (s), shape (n,)."""
        k = max(sample_index(t, p.sample_time), 0)
        uniform_unit_into(p.seed, k, xh)
        for i in range(xh.size):
            low = element(p.low, i)
            xh[i] = low + (element(p.high, i) - low) * xh[i]

    @staticmethod
    def output(t, x, u, p, y):
        """y = value, shape (n,)."""
        for i in range(y.size):
            y[i] = x[i]


@register
class ZeroOrderHold(SampledElementwise):
    """Sample the input at the hits ``t_k = offset + k Ts`` and hold it.

    ``y = initial`` until the first hit, then ``y(t) = u(t_k)`` for ``t_k <= t <
    t_(k+1)``. The output feeds through the input at a hit (Simulink's Zero-Order
    Hold has direct feedthrough): a block downstream sampled at the same instant
    sees ``u(t_k)`` at once (:mod:`beltsync.sim.semantics`, rule 1).
    """

    type_name = "zero_order_hold"
    inputs = (Signal("u", description="signal to sample"),)
    outputs = (Signal("y", description="u at the latest sample hit", feedthrough=("u",)),)
    held_states = (Signal("value", description="u at the latest sample hit",
                          initial="initial"),)
    params = (
        _value("initial", 0.0, "output before the first sample hit (unit of u)"),
        _SIZE,
        *SAMPLING_PARAMS,
    )

    _VALUES = ("initial",)

    @staticmethod
    def hold(t, x, u, p, xh):
        """New held value: the input now, shape (n,)."""
        for i in range(xh.size):
            xh[i] = u[i]
