"""What the hand-fused kernels share: the seeded noise of the sampled sources
(splitmix64, as :mod:`beltsync.primitives.sources` and ``random_sources`` draw it) and
the sample index of a time, in scalar numba code.

Used by the examples' kernels (:mod:`beltsync.bench.fused_examples`) and by the
paper's engagement kernel (:mod:`beltsync_assembly_line.bench.fused_engagement`).
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from beltsync.sim.numba_support import OWN_KERNELS, heal_cache

__all__ = ["GOLDEN", "S11", "UNIT", "mix", "sample_index"]

# splitmix64 constants of beltsync.primitives.sources
#: splitmix64's increment (the golden ratio times 2**64).
GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX_1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX_2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
UNIT = 1.0 / 9007199254740992.0      # 2**-53


@njit(cache=True)
def mix(z):
    """splitmix64's finalizer: the 64-bit word `z` (np.uint64) mixed into another."""
    z = (z ^ (z >> _S30)) * _MIX_1
    z = (z ^ (z >> _S27)) * _MIX_2
    return z ^ (z >> _S31)


@njit(cache=True)
def sample_index(t, period):
    """The index k >= 0 of the sample period (s) holding time `t` (s), as the sampled
    sources count them (a tolerance of 1e-9 periods against round-off at the hits)."""
    k = int(math.floor(t / period + 1e-9))
    return k if k > 0 else 0


heal_cache(sys.modules[__name__], OWN_KERNELS)   # a stale cache entry is compiled again
