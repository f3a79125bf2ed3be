"""The first-order hold: a sampled input extrapolated linearly between hits.

Sampling follows :mod:`beltsync.primitives.sampled` (``sample_time``, ``offset``,
hits ``t_k = offset + k Ts``); its equation uses Ts, so the sample time is a period of
its own (not inherited or constant).
"""

from __future__ import annotations

from beltsync.primitives.base import Parameter, Signal, register, sample_index
from beltsync.primitives.sampled import SAMPLING_PARAMS, SampledElementwise, shift_in

__all__ = ["FirstOrderHold"]


@register
class FirstOrderHold(SampledElementwise):
    """First-order hold (Simulink's): y(t) = u_k + (u_k - u_(k-1)) (t - t_k) / Ts for
    t_k <= t < t_(k+1), extrapolating the last two samples; u_(-1) = 0, and y = 0
    before the first hit.

    The output at a hit is u_k: it feeds through the input at a hit, as the
    zero-order hold's. Linearized: its held samples are constants to python-control (as every held
    state), so the hold does not appear in a continuous linearization.
    """

    type_name = "first_order_hold"
    inputs = (Signal("u", description="signal to sample"),)
    outputs = (Signal("y", description="the last two samples extrapolated",
                      feedthrough=("u",)),)
    held_states = (Signal("sample", description="u_k, the latest sample"),
                   Signal("previous", description="u_(k-1), the sample before"))
    params = (
        Parameter("size", 1, description="number of elements", domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    uses_period = True

    @staticmethod
    def hold(t, x, u, p, xh):
        """[u_k, u_(k-1)] at a hit, shape (2 n,)."""
        shift_in(x, u, xh)

    @staticmethod
    def output(t, x, u, p, y):
        """The extrapolation at `t`, shape (n,)."""
        n = y.size
        if t < p.first_hit:
            for i in range(n):
                y[i] = 0.0
            return
        k = sample_index(t - p.first_hit, p.period)
        fraction = (t - p.first_hit - k * p.period) / p.period
        for i in range(n):
            y[i] = x[i] + (x[i] - x[n + i]) * fraction
