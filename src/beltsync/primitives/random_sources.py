"""Gaussian noise sources: random_number and band_limited_white_noise.

Both are sample-and-hold and counter-based like ``uniform_noise``
(:mod:`beltsync.primitives.sources`): sample ``k`` of element ``i`` is a pure function
of ``(seed, i, k)``, computed at the hit ``t_k = k * sample_time`` by the held state's
``hold``, so one seed gives the same numbers on every engine and solver (compiled, the
logarithm, square root and cosine are numba's, which may differ from the C library's
in the last bit).

The standard normal number is the Box-Muller transform of two uniform numbers of the
same stream: ``z = sqrt(-2 ln(1 - a)) cos(2 pi b)`` with ``a = uniform(seed, 2 i, k)``
and ``b = uniform(seed, 2 i + 1, k)`` (``1 - a`` is in (0, 1], so the logarithm is
finite). Streams of different seeds are independent for practical purposes, and so
are the elements of one block.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Signal, register, sample_index
from beltsync.primitives.math import BroadcastParameter, Elementwise, element
from beltsync.primitives.sources import SEED_LIMIT, uniform_element

__all__ = ["standard_normal", "RandomNumber", "BandLimitedWhiteNoise"]


def standard_normal(seed: int, i: int, k: int) -> float:
    """Sample `k` of element `i` of the standard normal stream `seed` (Box-Muller of
    uniform elements ``2 i`` and ``2 i + 1``; see the module docstring)."""
    a = uniform_element(seed, 2 * i, k)
    b = uniform_element(seed, 2 * i + 1, k)
    return math.sqrt(-2.0 * math.log(1.0 - a)) * math.cos(2.0 * math.pi * b)


_SEED = Parameter("seed", 0, description="stream number, 0 <= seed < 2**53",
                  domain="integer")
_SIZE = Parameter("size", 1, description="number of output elements (or follow the "
                  "value parameters)", domain="positive_integer")


class _GaussianSource(Elementwise):
    """Base of the Gaussian sources: the held sample, its hit, and sample 0 before it."""

    outputs = (Signal("y", description="the held noise sample"),)
    held_states = (Signal("value", description="noise sample of the latest hit"),)
    sample_time = "sample_time"

    @classmethod
    def check(cls, p) -> None:
        super().check(p)
        if not 0 <= p.seed < SEED_LIMIT:
            raise ParameterError(f"parameter 'seed' = {p.seed!r} must be in [0, 2**53)")

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """Sample 0, shape (n,)."""
        value = np.zeros(cls.size(p))
        cls.hold(0.0, np.zeros(0), np.zeros(0), p, value)
        return value

    @staticmethod
    def output(t, x, u, p, y):
        """y = value, shape (n,)."""
        for i in range(y.size):
            y[i] = x[i]


@register
class RandomNumber(_GaussianSource):
    """Gaussian random numbers held between hits: mean + sqrt(variance) z, z standard
    normal, a new sample at each hit k * sample_time (Simulink's Random Number).

    Linearized: no inputs; the held value is a constant to python-control.
    """

    type_name = "random_number"
    params = (
        BroadcastParameter("mean", 0.0, description="mean (unit of y)", shape=("*",)),
        BroadcastParameter("variance", 1.0, description="variance (unit of y squared)",
                           domain="nonnegative", shape=("*",)),
        _SEED,
        Parameter("sample_time", None, unit="s", description="period of the samples "
                  "(no default: a modelling choice)", domain="positive"),
        _SIZE,
    )
    _VALUES = ("mean", "variance")

    @staticmethod
    def hold(t, x, u, p, xh):
        """The sample of the hit at or before `t` (s), shape (n,)."""
        k = max(sample_index(t, p.sample_time), 0)
        for i in range(xh.size):
            xh[i] = element(p.mean, i) + math.sqrt(element(p.variance, i)) * \
                standard_normal(p.seed, i, k)


@register
class BandLimitedWhiteNoise(_GaussianSource):
    """Band-limited white noise (Simulink's): Gaussian samples of variance
    noise_power / sample_time, held between hits k * sample_time.

    Held over the sample time, the samples approximate white noise whose power
    spectral density has the height ``noise_power`` (variance times sample time, as
    Simulink defines it) for frequencies well below 1 / sample_time; pick sample_time
    about 1/100 of the fastest time constant of what the noise drives.
    """

    type_name = "band_limited_white_noise"
    params = (
        BroadcastParameter("noise_power", 0.1, description="height of the power "
                           "spectral density (unit of y squared times s)",
                           domain="nonnegative", shape=("*",)),
        Parameter("sample_time", 0.1, unit="s", description="correlation time of the "
                  "noise", domain="positive"),
        _SEED,
        _SIZE,
    )
    _VALUES = ("noise_power",)

    @staticmethod
    def hold(t, x, u, p, xh):
        """The sample of the hit at or before `t` (s), shape (n,)."""
        k = max(sample_index(t, p.sample_time), 0)
        for i in range(xh.size):
            xh[i] = math.sqrt(element(p.noise_power, i) / p.sample_time) * \
                standard_normal(p.seed, i, k)
