"""Blocks that act at every major step: memory (Simulink's Memory) and merge (Simulink's
Merge).

A *major step* is where the simulator accepts a solution and takes the sample hits:
every solver step of a fixed-step run (``t_n = n h``); on a variable-step run, every
point of the logging grid (``step``) when the diagram has no zero crossings
(:mod:`beltsync.sim.variable`), and with them also every accepted solver step and
every located crossing (:mod:`beltsync.sim.crossings`).
Both blocks keep held states refreshed at every major step
(:meth:`~beltsync.primitives.base.Primitive.held_every_step`), so between two major
steps, through the stages of a Runge-Kutta step (ODE5's six), they see no minor-step
values: what they remember is the input *at major steps*.

memory
    ``y`` over the step from ``t_n`` to ``t_(n+1)`` is ``u(t_(n-1))``, the input at the
    previous major step; ``y = initial`` over the first step. It has no feedthrough
    (``y`` at ``t_n`` does not depend on ``u(t_n)``), so it breaks an algebraic loop,
    as Simulink's Memory does. On a fixed-step run it is a unit delay of one solver
    step (``h``), and so on a variable-step run of a diagram without zero crossings
    (one grid step); with crossings the delay is the previous accepted step, which
    the solver chooses, so the results depend on its tolerances (as in Simulink). Held states: ``next`` (``u`` at the latest major
    step) and ``y_held``.
merge
    ``y`` is the input computed most recently. An input counts as computed at a major
    step when its value there differs from its value at the previous major step (from
    ``initial`` at the first): the blocks of an enabled or triggered subsystem that does
    not run hold their outputs (:mod:`beltsync.primitives.conditional`), and a sampled
    block holds its output between its hits, so an input that changes is one that was
    computed. When several change at the same major step the highest-numbered wins
    (Simulink: the one its sorted order computes last). Between major steps ``y`` is
    the chosen input's current value (feedthrough), and ``initial`` until an input
    changes. What this cannot see: an input recomputed to exactly the value it held
    (a subsystem re-enabled whose first output equals its held one) is not counted
    as computed, and the merge stays with the input it had. Held states: ``active``
    (the chosen input's number, 0 for ``initial``) and ``last`` (every input at the
    latest major step).

Linearization: a linear analysis sees held states as constants, so a memory's output
is a constant there (the loop through it is open, a delay of one step dropped), and a
merge is the exact selection ``y = u_active`` of the input chosen at the operating
point (its Jacobian).
"""

from __future__ import annotations

import numpy as np

from beltsync.errors import ParameterError
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.primitives.math import (BroadcastParameter, Elementwise, broadcast_size,
                                      element)
from beltsync.primitives.sampled import shift_in

__all__ = ["Memory", "Merge"]


@register
class Memory(Elementwise):
    """The input at the previous major step: y = u(t_(n-1)), y = initial at the first.

    A unit delay of one major step (one solver step on a fixed-step run): no
    feedthrough, so it breaks algebraic loops.
    """

    type_name = "memory"
    inputs = (Signal("u", description="signal to remember"),)
    outputs = (Signal("y", description="u at the previous major step (initial at the "
                      "first)"),)
    held_states = (
        Signal("next", description="u at the latest major step", initial="initial"),
        Signal("y_held", description="the output over this step", initial="initial"),
    )
    params = (
        BroadcastParameter("initial", 0.0, description="output over the first step "
                           "(unit of u)", shape=("*",)),
        Parameter("size", 1, description="number of elements (or follow 'initial')",
                  domain="positive_integer"),
    )
    _VALUES = ("initial",)

    @classmethod
    def held_every_step(cls, p) -> bool:
        return True

    @staticmethod
    def hold(t, x, u, p, xh):
        """[next, y_held] = [u(t_n), next] at the major step t_n, shape (2 n,)."""
        shift_in(x, u, xh)

    @staticmethod
    def output(t, x, u, p, y):
        """y = y_held, shape (n,)."""
        n = y.size
        for i in range(n):
            y[i] = x[n + i]

    @classmethod
    def jacobian(cls, t, x, u, p):
        """No path from u to y (held states are constants in a linear analysis)."""
        n = u.size
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0)), np.zeros((n, n))


@register
class Merge(Primitive):
    """The most recently computed input: y = u_j for the input that changed last.

    Inputs ``u1 .. u<inputs>`` of ``size`` elements each; for the outputs of enabled
    and triggered subsystems and of sampled blocks (module docstring).
    """

    type_name = "merge"
    inputs = (Signal("u", "n", description="candidate", count="inputs"),)
    outputs = (Signal("y", "n", description="the input computed most recently (initial "
                      "before any)", feedthrough=("u",)),)
    held_states = (
        Signal("active", 1, description="number of the chosen input, 0: initial"),
        Signal("last", "stored", description="every input at the latest major step"),
    )
    params = (
        Parameter("inputs", 2, description="number of inputs", domain="positive_integer"),
        BroadcastParameter("initial", 0.0, description="output before any input is "
                           "computed (unit of the inputs)", shape=("*",)),
        Parameter("size", 1, description="number of elements of each input (or follow "
                  "'initial')", domain="positive_integer"),
    )
    derived = ("n", "stored")       # elements of each input; of all inputs together

    @classmethod
    def check(cls, p) -> None:
        broadcast_size(p, ("initial",))
        if p.inputs < 2:
            raise ParameterError(f"parameter 'inputs' = {p.inputs}: a merge needs at "
                                 "least 2 inputs")

    @classmethod
    def derive(cls, p) -> dict:
        n = broadcast_size(p, ("initial",))
        return {"n": n, "stored": n * p.inputs}

    @classmethod
    def initial_held(cls, p) -> np.ndarray:
        """active 0; last = initial for every input."""
        return np.concatenate([[0.0], np.tile(np.broadcast_to(p.initial, (p.n,)),
                                              p.inputs)])

    @classmethod
    def held_every_step(cls, p) -> bool:
        return True

    @staticmethod
    def hold(t, x, u, p, xh):
        """[active, last] at a major step, shape (1 + inputs n,): the highest-numbered
        input whose value differs from its value at the previous major step becomes
        the active one."""
        n = p.n
        active = x[0]
        for j in range(p.inputs):
            changed = False
            for i in range(n):
                value = u[j * n + i]
                if value != x[1 + j * n + i]:
                    changed = True
                xh[1 + j * n + i] = value
            if changed:
                active = j + 1.0
        xh[0] = active

    @staticmethod
    def output(t, x, u, p, y):
        """y = u_active (initial while active is 0), shape (n,)."""
        n = y.size
        active = int(x[0])
        for i in range(n):
            y[i] = element(p.initial, i) if active == 0 else u[(active - 1) * n + i]

    @classmethod
    def jacobian(cls, t, x, u, p):
        """The selection of the active input: D = [0 .. I .. 0] (zeros before any)."""
        n, active = p.n, int(x[0])
        D = np.zeros((n, n * p.inputs))
        if active:
            D[:, (active - 1) * n:active * n] = np.eye(n)
        return np.zeros((0, 0)), np.zeros((0, n * p.inputs)), np.zeros((n, 0)), D
