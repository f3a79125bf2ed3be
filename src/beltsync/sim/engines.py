"""Ways of evaluating a flat model uncompiled: signals, derivatives and sample hits.

Every engine answers the same questions about the flat model of
:mod:`beltsync.sim.layout`:

``signals(t, x, u) -> y``
    all primitive outputs followed by the diagram inputs, shape ``(n_signals,)``;
``derivatives(t, x, u) -> dx``
    shape ``(n_states,)``; held states have zero derivative;
``hold(t, x, u, leaves) -> x``
    the state with the held states of `leaves` replaced at a sample hit;

and :meth:`PythonEngine.loop_functions` gives the in-place functions the step loop
(:mod:`beltsync.sim.steploop`) calls.

A block function that fails on arithmetic (``ZeroDivisionError``, ``OverflowError``,
``FloatingPointError``, a math domain error) leaves NaN in what it was computing, as
compiled code (numba's numpy error model) gives NaN or Inf: the step loop then ends the
run as ``nonfinite`` naming the block, the same on every engine. Numpy's own warnings
are silenced where the engines call blocks (:func:`quiet`): the run's stop reason says
what went wrong.

:class:`beltsync.sim.reference.ReferenceEngine` asks python-control (the flat
interconnection of :func:`beltsync.diagram.build.build_flat_system`) for outputs and
derivatives: slow, but python-control is the ground truth (it lives in its own module,
so that a run on the other engines does not import python-control). :class:`PythonEngine` calls the blocks' own
functions once per evaluation group in feedthrough order (a marked algebraic loop by
Newton's method, :mod:`beltsync.sim.loops`); it runs any block written in Python.
python-control cannot solve an algebraic loop itself: for a diagram that marks loops,
the reference engine's interconnection has each cluster of loop groups as one system
that runs the same Newton solve, from a cold start at every evaluation
(:mod:`beltsync.sim.loop_systems`). The compiled engine lives in
:mod:`beltsync.sim.compiled`.
"""

from __future__ import annotations

import numpy as np

from beltsync.diagram.loops import LoopGroup
from beltsync.sim.layout import Layout
from beltsync.sim.loops import ARITHMETIC_ERRORS, PythonLoop, group_offsets, memory_size
from beltsync.sim.loops import arithmetic_failure as _arithmetic
from beltsync.sim.loops import call_block as _call
from beltsync.sim.semantics import take_hits

__all__ = ["PythonEngine", "quiet"]

def _as_slice(index: np.ndarray):
    """`index` (a leaf's gather of its inputs from the signals) as a slice where it is
    a contiguous run, so that ``y[index]`` is a view, not a copy (the same values: a
    block never writes its inputs); else `index` itself."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


def quiet():
    """The numpy error state of block evaluation: overflow, division by zero and
    invalid operations give Inf or NaN without a warning (as compiled code does)."""
    return np.errstate(all="ignore")


class PythonEngine:
    """The flat model evaluated block by block with the blocks' pure functions.

    Parameters
    ----------
    layout : Layout
        The flat model's layout.
    inputs : callable, optional
        ``u(t)``, the diagram inputs over time; if given, it replaces the ``u`` the
        loop functions are called with.
    """

    name = "python"

    def __init__(self, layout: Layout, inputs=None):
        self.layout = layout
        self.inputs = inputs
        leaves = layout.flat.leaves
        self._steps, self._plan = [], []
        offsets = iter(group_offsets(layout.flat))
        for entry in layout.flat.order:
            if isinstance(entry, LoopGroup):
                self._plan.append(PythonLoop(layout, entry, next(offsets)[0], _call))
                continue
            i, ports = entry
            block = leaves[i].block
            slices = [(block.output_slice(p), layout.output_slice(i, p)) for p in ports]
            # one output buffer per evaluation, filled with NaN before each call (what
            # a block leaves unwritten shows as NaN), copied into y right after
            self._steps.append((block.type.output, block.params, layout.state_slice(i),
                                _as_slice(layout.gathers[i]), slices,
                                np.empty(block.n_outputs)))
            self._plan.append(self._steps[-1])
        #: the loop memory of :mod:`beltsync.sim.loops` (failure record, last
        #: solutions); None without loops
        self.loop_memory = (np.zeros(memory_size(layout.flat)) if layout.flat.loops
                            else None)
        self._updates = [(leaves[i].block.type.update, leaves[i].block.params,
                          layout.state_slice(i), layout.continuous_slice(i),
                          _as_slice(layout.gathers[i]))
                         for i in range(len(leaves)) if leaves[i].block.n_continuous]
        self._n_out = int(layout.y_offsets[-1])

    # -- arrays in, arrays out ---------------------------------------------------------

    def signals(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        y = np.zeros(self.layout.n_signals)
        with quiet():
            self._signals_into(t, np.asarray(x, dtype=float), u, y)
        return y

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        dx = np.zeros(x.size)
        with quiet():
            y = self.signals(t, x, u)
            self._updates_into(t, x, y, dx)
        return dx

    def hold(self, t: float, x: np.ndarray, u: np.ndarray, leaves: list) -> np.ndarray:
        """The state after the sample hits of `leaves` (in data order) at `t`: the
        rule of :func:`beltsync.sim.semantics.take_hits`, on this engine's signals."""
        with quiet():
            return take_hits(t, x, u, leaves, self.signals, self._hold_block,
                             self._reads_signals)

    # -- in place: what the step loop calls -------------------------------------------

    def reset_loops(self) -> None:
        """Forget the loops' last solutions and failure (a run starts afresh)."""
        if self.loop_memory is not None:
            self.loop_memory[:] = 0.0

    def _signals_into(self, t, x, u, y) -> None:
        if self.loop_memory is not None:
            self._signals_with_loops_into(t, x, u, y)
            return
        y[self._n_out:] = u
        for output, params, xs, gather, slices, out in self._steps:
            out.fill(np.nan)
            try:
                output(t, x[xs], y[gather], params, out)
            except ARITHMETIC_ERRORS as error:
                if not _arithmetic(error):
                    raise
                out[:] = np.nan
            for local, where in slices:
                y[where] = out[local]

    def _signals_with_loops_into(self, t, x, u, y) -> None:
        """:meth:`_signals_into` for a diagram with loop groups, each solved in its
        place of the order."""
        y[self._n_out:] = u
        for step in self._plan:
            if isinstance(step, PythonLoop):
                step.solve(t, x, y, self.loop_memory)
                continue
            output, params, xs, gather, slices, out = step
            out.fill(np.nan)
            _call(output, t, x[xs], y[gather], params, out)
            for local, where in slices:
                y[where] = out[local]

    def _updates_into(self, t, x, y, dx) -> None:
        dx[:] = 0.0
        for update, params, xs, cs, gather in self._updates:
            try:
                update(t, x[xs], y[gather], params, dx[cs])
            except ARITHMETIC_ERRORS as error:
                if not _arithmetic(error):
                    raise
                dx[cs] = np.nan

    def _reads_signals(self, i: int) -> bool:
        return self.layout.flat.leaves[i].block.n_inputs > 0

    def _hold_block(self, i: int, t: float, x, y, x_new) -> None:
        """Leaf `i`'s ``hold`` from its state in `x` and its inputs in `y` (None for a
        leaf without inputs) into its held states in `x_new`."""
        layout = self.layout
        block = layout.flat.leaves[i].block
        held = np.full(block.n_held, np.nan)
        u = y[layout.gathers[i]] if y is not None else np.zeros(0)
        try:
            block.type.hold(t, x[layout.state_slice(i)], u, block.params, held)
        except ARITHMETIC_ERRORS as error:
            if not _arithmetic(error):
                raise
            held[:] = np.nan
        x_new[layout.held_slice(i)] = held

    def _u(self, t, u):
        return u if self.inputs is None else self.inputs(t)

    def loop_functions(self) -> dict:
        """The model's functions of :mod:`beltsync.sim.steploop`, for ``bind``."""
        layout = self.layout

        def hold_into(n, t, x, u, P, y, w, xh):
            hits = [h.leaf for h in layout.hits(n)]
            if not hits:
                return False
            x[:] = self.hold(t, x, self._u(t, u), hits)
            return True

        def updates_into(t, x, u, P, y, w, dx):
            self._updates_into(t, x, y, dx)

        return {"hold_into": hold_into, "signals_into": self.signals_into,
                "stage_signals_into": self.signals_into, "updates_into": updates_into,
                "stop_signal_into": self.signals_into}

    def signals_into(self, t, x, u, P, y, w) -> None:
        """Every signal at ``(t, x)`` into `y` (the step loop's call shape)."""
        self._signals_into(t, x, self._u(t, u), y)
