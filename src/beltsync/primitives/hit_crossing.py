"""Hit crossing (Simulink's): where a signal crosses an offset.

Each element keeps, as held states refreshed at every major step (every step of a
fixed-step run; every located crossing and every solver step of a variable-step run,
:mod:`beltsync.sim.crossings`), the side of the offset the input was on (+1, 0, -1)
and whether that major step saw a crossing in the chosen direction. On a variable-step
solver the crossing is located (to :func:`beltsync.sim.crossings.tolerance`), so the
major step is at its time: ``Run.event_times`` and ``event_blocks`` say
when. On a fixed-step solver it is the first step start past the crossing.
"""

from __future__ import annotations

from beltsync.primitives.base import Parameter, Signal, register
from beltsync.primitives.integrator import edge_seen
from beltsync.primitives.math import BroadcastParameter, Elementwise, element, sized

__all__ = ["HitCrossing", "DIRECTIONS"]

#: The ``direction`` choices, in the order of their codes (those of the integrator's
#: resets: 1 rising, 2 falling, 3 either).
DIRECTIONS = ("rising", "falling", "either")


@register
class HitCrossing(Elementwise):
    """Hit crossing: y = 1 from the major step that sees u cross offset to the next.

    ``direction``: ``rising`` (u - offset from negative to zero or positive, or from
    zero to positive), ``falling`` (the mirror) or ``either``.
    """

    type_name = "hit_crossing"
    inputs = (Signal("u", description="watched signal"),)
    outputs = (Signal("y", description="1 at the major step of a crossing, else 0"),)
    params = (
        BroadcastParameter("offset", 0.0, description="the level crossed (unit of u)",
                           shape=("*",)),
        Parameter("direction", "either", description="rising, falling or either",
                  domain="choice", choices=DIRECTIONS),
        Parameter("size", 1, description="number of elements of each signal (or follow "
                  "offset)", domain="positive_integer"),
    )
    derived = ("code",)
    crossing_text = "u at offset"
    _VALUES = ("offset",)

    @classmethod
    def derive(cls, p) -> dict:
        return {"code": DIRECTIONS.index(p.direction) + 1}

    @classmethod
    def held_signals(cls, p):
        n = cls.size(p)
        return (Signal("side", n, description="sign of u - offset at the latest major "
                       "step"),
                Signal("hit", n, description="1 if that major step saw a crossing"),
                Signal("started", 1, description="1 after the first major step"))

    @classmethod
    def held_every_step(cls, p) -> bool:
        return True

    @classmethod
    def crossing_count(cls, p) -> int:
        return cls.size(p)

    @classmethod
    def output_signals(cls, p):
        return (sized(cls.outputs[0], cls.size(p)),)

    @staticmethod
    def output(t, x, u, p, y):
        """The held hit flags, shape (n,)."""
        n = u.size
        for i in range(n):
            y[i] = x[n + i]

    @staticmethod
    def hold(t, x, u, p, xh):
        """side (n), hit (n), started (1)."""
        n = u.size
        started = x[2 * n] > 0.5
        for i in range(n):
            v = u[i] - element(p.offset, i)
            side = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
            last = x[i] if started else side
            xh[i] = side
            xh[n + i] = 1.0 if edge_seen(p.code, last, side) else 0.0
        xh[2 * n] = 1.0

    @staticmethod
    def crossings(t, x, u, p, z):
        """u - offset."""
        for i in range(u.size):
            z[i] = u[i] - element(p.offset, i)
