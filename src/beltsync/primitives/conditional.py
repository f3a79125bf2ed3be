"""Conditionally executed blocks: the primitives of an enabled or triggered subsystem.

A composite block that declares ``enable:`` and/or ``trigger:`` (docs/diagrams.md,
"Enabled and triggered subsystems") has each of its primitive blocks wrapped by
:func:`gated`: the same block, with the subsystem's ``enable`` and ``trigger`` signals
as extra inputs and held states of its own, refreshed at every major step (every step
of a fixed-step run; every located zero crossing and accepted step of a variable-step
run):

``y_last``
    the outputs held while the block does not run;
``offset``
    the continuous states are ``x - offset`` for the wrapped block (so that re-enabling
    can reset them without a jump of the simulator's state);
``enabled``, ``last_trigger``, ``started``
    whether the latest major step ran the block, the trigger at it, and whether there
    was one.

At a major step, from the signals at its start: ``enable > 0`` enables; a trigger edge
(``rising``: from negative to zero or positive, or from zero to positive; ``falling``
the mirror; ``either``) fires. An enabled subsystem runs while enabled: its blocks'
states integrate and their sample hits are taken at their own times; on becoming
enabled again with ``states: reset`` the states go back to their initial values; on
becoming disabled the outputs are held at their values there (``outputs: held``) or
set to zero (``outputs: reset``), and the continuous states stop (held). A triggered
subsystem runs once per edge (while enabled, if it has both): its blocks take their
``hold`` at the edge (whatever their own sample times) and their outputs are computed
there and held until the next edge. Its blocks may not have continuous states (as
Simulink's triggered subsystems).

Linearization: the modes are those of the operating point's held states (before the
first major step, the ``enable`` input decides): a disabled subsystem contributes its
held outputs, a constant (zero derivative).
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Block, Primitive, Signal, call_into
from beltsync.primitives.integrator import RESET_KINDS, edge_seen

__all__ = ["Gated", "GateParams", "gated", "EDGES", "GATE_PORTS"]

#: The trigger's edges (codes as the integrator's resets: 1, 2, 3).
EDGES = ("rising", "falling", "either")

#: The extra inputs a wrapped block takes.
GATE_PORTS = ("enable", "trigger")


class GateParams:
    """The wrapped block's parameters (``inner``, its type ``kind``) and the gate's
    settings and sizes; any other attribute is the wrapped block's parameter."""

    def __init__(self, inner, **fields):
        self.inner = inner
        self.__dict__.update(fields)

    def __getattr__(self, name):
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


class Gated(Primitive):
    """A primitive of an enabled or triggered subsystem (module docstring)."""

    type_name = "conditional"
    crossing_text = "the wrapped block's, the enable input and the trigger input at 0"
    #: generated code cannot compile it (its parameters hold a block type): the fast
    #: path runs such a diagram on the python engine
    compilable = False

    @classmethod
    def held_every_step(cls, p) -> bool:
        return True

    @classmethod
    def crossing_count(cls, p) -> int:
        return p.n_crossings + int(p.enable) + int(p.trigger)

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """The wrapped block's held values, y_last 0, offset minus the wrapped block's
        initial continuous state (the simulator's continuous state starts at zero),
        enabled 0, last_trigger 0, started 0."""
        return np.concatenate([p.initial_held, np.zeros(p.n_out), -p.initial_continuous,
                               np.zeros(3)])

    @staticmethod
    def update(t, x, u, p, dx):
        if p.trigger or not _running(x, u, p):
            dx[:] = 0.0
            return
        dx[:] = np.nan
        p.kind.update(t, _inner_state(x, p), u[:p.n_in], p.inner, dx)

    @staticmethod
    def output(t, x, u, p, y):
        if p.trigger or not _running(x, u, p):
            held = p.nc + p.nh
            y[:] = x[held:held + p.n_out]
            return
        p.kind.output(t, _inner_state(x, p), u[:p.n_in], p.inner, y)

    @staticmethod
    def hold(t, x, u, p, xh):
        """[wrapped held (nh), y_last (n_out), offset (nc), enabled, last_trigger,
        started] at a major step."""
        nc, nh, n_out = p.nc, p.nh, p.n_out
        gate = nc + nh + n_out + nc           # where `enabled` is in x
        started = x[gate + 2] > 0.5
        was = x[gate] > 0.5 if started else False
        now = u[p.n_in] > 0.0 if p.enable else True
        fired = True
        xh[:] = x[nc:]
        if p.trigger:
            level = u[p.n_in + int(p.enable)]
            last = x[gate + 1] if started else level
            fired = edge_seen(p.edge, last, level)
            xh[nh + n_out + nc + 1] = level
        inner = _inner_state(x, p)
        ui = u[:p.n_in]
        if p.enable and now and not was and started and p.reset_states:
            xh[nh + n_out:nh + n_out + nc] = x[:nc] - p.initial_continuous
            inner[:nc] = p.initial_continuous
            inner[nc:] = p.initial_held
            xh[:nh] = p.initial_held
        if now and fired:
            if nh and (p.trigger or _hit(t, p)):
                held = call_into(p.kind.hold, p.inner, t, inner, ui, nh)
                inner[nc:] = held
                xh[:nh] = held
            xh[nh:nh + n_out] = call_into(p.kind.output, p.inner, t, inner, ui, n_out)
        elif p.enable and was and not now and not p.trigger:
            xh[nh:nh + n_out] = (0.0 if p.reset_outputs else
                                 call_into(p.kind.output, p.inner, t, inner, ui, n_out))
        xh[nh + n_out + nc] = 1.0 if now else 0.0
        xh[nh + n_out + nc + 2] = 1.0

    @staticmethod
    def crossings(t, x, u, p, z):
        """The wrapped block's crossings, then enable, then trigger."""
        m = p.n_crossings
        if m:
            p.kind.crossings(t, _inner_state(x, p), u[:p.n_in], p.inner, z[:m])
        if p.enable:
            z[m] = u[p.n_in]
            m += 1
        if p.trigger:
            z[m] = u[p.n_in + int(p.enable)]


def _inner_state(x, p) -> np.ndarray:
    """The wrapped block's state: continuous (x - offset), then held."""
    inner = np.array(x[:p.nc + p.nh], dtype=float)
    start = p.nc + p.nh + p.n_out
    inner[:p.nc] -= x[start:start + p.nc]
    return inner


def _running(x, u, p) -> bool:
    """Whether an enabled subsystem runs between major steps: the latest major step's
    choice, or before the first the enable input itself."""
    gate = p.nc + p.nh + p.n_out + p.nc
    if x[gate + 2] > 0.5:
        return x[gate] > 0.5
    return (u[p.n_in] > 0.0) if p.enable else True


def _hit(t: float, p) -> bool:
    """Whether `t` is one of the wrapped block's own sample hits (every major step for
    a block refreshed at every major step, or one without a sample time)."""
    if p.every or not p.period > 0 or not np.isfinite(p.period):
        return True
    k = (t - p.offset) / p.period
    return k > -1e-9 and abs(k - round(k)) <= 1e-9


def gated(block: Block, enable: bool, trigger: bool, *, states: str = "held",
          outputs: str = "held", edge: str = "rising") -> Block:
    """`block` as a primitive of a subsystem with an enable and/or a trigger input
    (module docstring).

    Raises
    ------
    ParameterError
        If the block already has an input called ``enable`` or ``trigger``, or a
        triggered subsystem's block has continuous states.
    """
    taken = {s.name for s in block.inputs} & set(GATE_PORTS)
    if taken:
        raise ParameterError(f"block {block.name!r} has an input {sorted(taken)[0]!r}, "
                             "the name of the subsystem's own port")
    if trigger and block.n_continuous:
        raise ParameterError(f"block {block.name!r} ({block.type.type_name}) has "
                             "continuous states: a triggered subsystem runs only at its "
                             "trigger's edges, so its blocks may not")
    initial = block.initial_state()
    n_out, nc, nh = block.n_outputs, block.n_continuous, block.n_held
    p = GateParams(block.params, kind=block.type, nc=nc, nh=nh, n_out=n_out,
                   n_in=block.n_inputs, n_crossings=block.n_crossings,
                   enable=enable, trigger=trigger, reset_states=states == "reset",
                   reset_outputs=outputs == "reset", edge=RESET_KINDS.index(edge),
                   every=block.every_step, period=block.sample_period,
                   offset=float(getattr(block, "sample_offset", 0.0) or 0.0),
                   initial_continuous=initial[:nc], initial_held=initial[nc:])
    extra = []
    if enable:
        extra.append(Signal("enable", 1, description="the subsystem runs while > 0"))
    if trigger:
        extra.append(Signal("trigger", 1, description=f"the subsystem runs once per "
                            f"{edge} edge"))
    held = (tuple(block.held_states)
            + (Signal("y_last", n_out, description="outputs held while not running"),)
            + ((Signal("offset", nc, description="x minus the wrapped block's state"),)
               if nc else ())
            + (Signal("gate", 3, description="enabled, last trigger, started"),))
    states = tuple(Signal(s.name, s.size, s.unit, s.description) for s in block.states)
    outputs = tuple(block.outputs)
    return Block(name=block.name, type=Gated, params=p,
                 inputs=tuple(block.inputs) + tuple(extra), outputs=outputs,
                 states=states, held_states=held)
