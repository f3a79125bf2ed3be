"""The first-order hold: a sampled input extrapolated linearly between hits.

Sampling follows :mod:`beltsync.primitives.discrete` (``sample_time``, ``offset``,
hits ``t_k = offset + k Ts``; inputs at a hit are the signals just before it).
"""

from __future__ import annotations

from beltsync.primitives.base import Parameter, Signal, register, sample_index
from beltsync.primitives.discrete import SAMPLING_PARAMS, Sampled, is_hit, keep_held

__all__ = ["FirstOrderHold"]


@register
class FirstOrderHold(Sampled):
    """First-order hold (Simulink's): y(t) = u_k + (u_k - u_(k-1)) (t - t_k) / Ts for
    t_k <= t < t_(k+1), extrapolating the last two samples; u_(-1) = 0, and y = 0
    before the first hit.

    Linearized: its held samples are constants to python-control (as every held
    state), so the hold does not appear in a continuous linearization.
    """

    type_name = "first_order_hold"
    inputs = (Signal("u", description="signal to sample"),)
    outputs = (Signal("y", description="the last two samples extrapolated"),)
    held_states = (Signal("sample", description="u_k, the latest sample"),
                   Signal("previous", description="u_(k-1), the sample before"))
    params = (
        Parameter("size", 1, description="number of elements", domain="positive_integer"),
        *SAMPLING_PARAMS,
    )

    @staticmethod
    def hold(t, x, u, p, xh):
        """[u_k, u_(k-1)] at a hit, shape (2 n,)."""
        if not is_hit(t, p):
            keep_held(x, 0, xh)
            return
        n = u.size
        for i in range(n):
            xh[n + i] = x[i]
            xh[i] = u[i]

    @staticmethod
    def output(t, x, u, p, y):
        """The extrapolation at `t`, shape (n,)."""
        n = y.size
        if t < p.offset:
            for i in range(n):
                y[i] = 0.0
            return
        k = sample_index(t - p.offset, p.sample_time)
        fraction = (t - p.offset - k * p.sample_time) / p.sample_time
        for i in range(n):
            y[i] = x[i] + (x[i] - x[n + i]) * fraction
