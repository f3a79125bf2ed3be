"""The backward difference: Simulink's Derivative block as a sampled block.

Simulink's Derivative block outputs ``(u(t_n) - u(t_(n-1))) / (t_n - t_(n-1))`` over the
solver's last step. With a fixed step ``h`` that is the backward difference
``y_k = (u_k - u_(k-1)) / Ts`` of the samples ``u_k = u(t_k)``, ``t_k = offset + k Ts``,
with ``Ts = h``, held from ``t_k`` until the next hit: the discrete transfer function
``(1 - z^-1) / Ts``, the limit of the filtered derivative ``s / (tau_f s + 1)`` for
slow inputs (its gain at frequency w is ``2 sin(w Ts / 2) / Ts``, against ``w`` for the
exact derivative). A :class:`~beltsync.primitives.sampled.Sampled` block: the output
feeds through the input at a hit and holds between hits.
"""

from __future__ import annotations

from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.math import BroadcastParameter
from beltsync.primitives.sampled import SAMPLING_PARAMS, SampledElementwise

__all__ = ["BackwardDifference"]


@register
class BackwardDifference(SampledElementwise):
    """Backward difference of each element: ``y_k = (u_k - u_(k-1)) / sample_time``.

    ``u_(-1)`` is the parameter ``initial`` (set it to the input's first sample to start
    at ``y_0 = 0``, as Simulink's block starts). Held state layout ``[previous, y]``:
    at hit k, ``y = (u_k - previous) / Ts`` and ``previous = u_k``.
    """

    type_name = "backward_difference"
    inputs = (Signal("u", description="signal to differentiate"),)
    outputs = (Signal("y", description="(u_k - u_(k-1)) / sample_time, held between hits "
                      "(unit of u per s)", feedthrough=("u",)),)
    held_states = (
        Signal("previous", description="u_(k-1), the sample of the last hit",
               initial="initial"),
        Signal("y_held", description="output y_k (unit of u per s)"),
    )
    params = (
        BroadcastParameter("initial", 0.0, description="the sample u_(-1) before the first "
                           "hit (unit of u)", shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow 'initial')",
                  domain="positive_integer"),
        *SAMPLING_PARAMS,
    )
    uses_period = True
    _VALUES = ("initial",)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[previous, y_k] = [u_k, (u_k - previous) / Ts] at a hit, shape (2 n,)."""
        n = u.size
        for i in range(n):
            xh[n + i] = (u[i] - x[i]) / p.period
            xh[i] = u[i]
