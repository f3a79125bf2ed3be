"""The sampled-block base: what every discrete block shares (Simulink's sample times).

A sampled block (unit delay, discrete transfer function and state space, discrete
integrator, discrete PID, backward difference, zero-order hold) changes only at its
sample hits ``t_k = offset + k Ts``, k = 0, 1, ...; between hits its outputs hold.

Its ``sample_time`` is written as Simulink writes it:

``Ts``
    a positive number (s): hits at ``k Ts``;
``[Ts, offset]``
    hits at ``offset + k Ts``, ``0 <= offset < Ts`` (the separate ``offset``
    parameter says the same; give the offset one way only);
``-1``
    inherited: the block samples when the sampled blocks that drive it do (found
    through the blocks without states between them; see ``docs/diagrams.md``);
``inf``
    constant: one hit, at t = 0, then the outputs hold for the whole run.

Blocks whose equations use Ts (the integrator, the PID, the difference) need a
period of their own (``uses_period``): -1 and inf are refused for them.

The skeleton (:class:`Sampled`):

- the simulator calls ``hold`` at the block's hits only, and nowhere else (which hits
  a step has is the simulator's: :func:`beltsync.sim.layout.make_layout`), so a
  block's ``hold`` is its difference equation alone;
- the held states end with the *output memory*: the outputs' values at the latest hit,
  which :meth:`Sampled.output` reads (every output, in declaration order, from the
  last ``n_outputs`` held elements);
- ``hold`` writes the new held states from the state before the hit and the inputs
  at the hit. An output's ``feedthrough`` lists the inputs its value *at a hit*
  depends on (a zero-order hold's ``y`` feeds through ``u``, a unit delay's does
  not): that is what the data order of the hits (:mod:`beltsync.sim.semantics`,
  rule 1) and the algebraic-loop check use.

Held state layout of a block whose difference equation is ``x_(k+1) = f(x_k, u_k)``,
``y_k = g(x_k, u_k)``: ``[next, y]``: at hit k, ``x_k`` is the stored ``next``,
``y_k = g(x_k, u_k)`` is stored for the output and ``next`` becomes ``f(x_k, u_k)``.
"""

from __future__ import annotations

import math
from typing import ClassVar

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive
from beltsync.primitives.math import Elementwise

__all__ = ["SAMPLING_PARAMS", "SAMPLING_DERIVED", "INHERITED", "sampling", "Sampled",
           "SampledElementwise", "sample_time_kind", "shift_in"]

#: The sample time written -1: inherited from the driving sampled blocks.
INHERITED = -1.0

SAMPLING_PARAMS = (
    Parameter("sample_time", None, "s", "Ts, or [Ts, offset], -1 (inherited) or inf "
              "(constant); no default: a modelling choice", "sample_time"),
    Parameter("offset", 0.0, "s", "time of the first hit, 0 <= offset < Ts",
              "nonnegative"),
)
#: Derived sampling values: the period Ts (s; -1 inherited, inf constant) and the
#: time of the first hit (s).
SAMPLING_DERIVED = ("period", "first_hit")


def shift_in(x, u, xh):
    """The held memory of a delay by one hit (unit_delay, first_order_hold) or one major
    step (memory): ``xh = [u, x[0:n]]`` with ``n = u.size``, the newest value first and
    the previous newest after it; `x`, `xh` of shape (2 n,), `u` of shape (n,)."""
    n = u.size
    for i in range(n):
        xh[n + i] = x[i]
        xh[i] = u[i]


def sample_time_kind(period: float) -> str:
    """``"periodic"``, ``"inherited"`` (-1) or ``"constant"`` (inf) for a period."""
    if period == INHERITED:
        return "inherited"
    if math.isinf(period):
        return "constant"
    return "periodic"


def sampling(p, uses_period: bool = False) -> dict:
    """The derived ``period`` and ``first_hit`` of parameters `p` (``sample_time``,
    a pair ``[Ts, offset]`` after coercion, and ``offset``).

    Raises
    ------
    ParameterError
        If the offset is given twice, is not in ``[0, Ts)``, or Ts is -1 or inf for a
        block whose equations use it (`uses_period`).
    """
    period, offset = float(p.sample_time[0]), float(p.sample_time[1])
    if float(p.offset) != 0.0:
        if offset != 0.0:
            raise ParameterError(f"parameter 'offset' = {float(p.offset)!r}: the offset "
                                 f"is already the second element of parameter "
                                 f"'sample_time' = {p.sample_time.tolist()!r}; give it once")
        offset = float(p.offset)
    kind = sample_time_kind(period)
    if kind != "periodic" and offset != 0.0:
        raise ParameterError(f"parameter 'offset' = {offset!r}: a {kind} sample time "
                             "has no offset")
    if kind == "periodic" and offset >= period:
        raise ParameterError(f"parameter 'offset' = {offset!r} must be in [0, Ts) with "
                             f"Ts = {period!r} (parameter 'sample_time')")
    if uses_period and kind != "periodic":
        raise ParameterError(f"parameter 'sample_time' = {period:g} ({kind}): this "
                             "block's equations use its sample time Ts, so it needs a "
                             "positive period of its own")
    return {"period": period, "first_hit": offset}


class Sampled(Primitive):
    """Base of sampled block types: the sampling parameters' derived values, the
    hits (the simulator calls ``hold`` at them only) and the output read from the
    output memory at the end of the held states (module docstring).

    Subclasses list ``*SAMPLING_PARAMS`` last in ``params``, extend ``derived``
    after ``SAMPLING_DERIVED`` (and :meth:`derive` with ``super().derive(p)``), and
    write ``hold``.

    Attributes
    ----------
    uses_period : bool
        Whether the block's equations use Ts (then -1 and inf are refused).
    """

    sample_time = "period"
    sample_offset = "first_hit"
    derived = SAMPLING_DERIVED
    uses_period: ClassVar[bool] = False

    @classmethod
    def derive(cls, p) -> dict:
        return sampling(p, cls.uses_period)

    @classmethod
    def describe(cls) -> dict:
        """:meth:`Primitive.describe`, naming the parameter users write
        (``sample_time``) rather than the derived period."""
        return {**super().describe(), "sample_time": "sample_time"}

    @staticmethod
    def output(t, x, u, p, y):
        """y = the output memory (the last ``y.size`` held states), shape (n_outputs,)."""
        start = x.size - y.size
        for i in range(y.size):
            y[i] = x[start + i]


class SampledElementwise(Sampled, Elementwise):
    """:class:`Sampled` acting element by element (sizes as
    :class:`~beltsync.primitives.math.Elementwise`)."""

