"""Ways of evaluating a flat model: signals, derivatives and sample-hit updates.

Every engine answers the same three questions about the flat model of
:mod:`beltsync.sim.layout`:

``signals(t, x, u) -> y``
    all primitive outputs followed by the diagram inputs, shape ``(n_signals,)``;
``derivatives(t, x, u) -> dx``
    shape ``(n_states,)``; held states have zero derivative;
``hold(t, x, u, leaves) -> x``
    the state with the held states of `leaves` replaced at a sample hit.

:class:`ReferenceEngine` asks python-control (the flat interconnection of
:func:`beltsync.diagram.build.build_flat_system`) for outputs and derivatives: slow,
but python-control is the ground truth. :class:`PythonEngine` calls the blocks' own
functions once per evaluation group in feedthrough order; it runs any block written in
Python. The compiled engine lives in :mod:`beltsync.sim.compiled`.
"""

from __future__ import annotations

import numpy as np

from beltsync.diagram.build import build_flat_system
from beltsync.sim.layout import Layout

__all__ = ["ReferenceEngine", "PythonEngine", "ARITHMETIC_ERRORS"]

# What a block function raises under ``np.errstate(all="raise")`` or from ``math``.
ARITHMETIC_ERRORS = (FloatingPointError, ZeroDivisionError, OverflowError)


def _named(error: Exception, path: str, function: str) -> Exception:
    """`error` again, its message naming the block it came from (once)."""
    text = str(error)
    if text.startswith("block "):
        return error
    return type(error)(f"block {path!r} ({function}): {text}")


class PythonEngine:
    """The flat model evaluated block by block with the blocks' pure functions."""

    name = "python"

    def __init__(self, layout: Layout):
        self.layout = layout
        leaves = layout.flat.leaves
        self._steps = []
        for i, ports in layout.flat.order:
            block = leaves[i].block
            slices = [(block.output_slice(p), layout.output_slice(i, p)) for p in ports]
            self._steps.append((block.type.output, block.params, layout.state_slice(i),
                                layout.gathers[i], slices, leaves[i].path, block.n_outputs))
        self._updates = [(leaves[i].block.type.update, leaves[i].block.params,
                          layout.state_slice(i), layout.continuous_slice(i),
                          layout.gathers[i], leaves[i].path)
                         for i in range(len(leaves)) if leaves[i].block.n_continuous]
        self._n_out = int(layout.y_offsets[-1])

    def signals(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        y = np.zeros(self.layout.n_signals)
        y[self._n_out:] = u
        for output, params, xs, gather, slices, path, n_outputs in self._steps:
            out = np.full(n_outputs, np.nan)
            try:
                output(t, x[xs], y[gather], params, out)
            except ARITHMETIC_ERRORS as error:
                raise _named(error, path, "output") from None
            for local, where in slices:
                y[where] = out[local]
        return y

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        y = self.signals(t, x, u)
        dx = np.zeros(x.size)
        for update, params, xs, cs, gather, path in self._updates:
            try:
                update(t, x[xs], y[gather], params, dx[cs])
            except ARITHMETIC_ERRORS as error:
                raise _named(error, path, "update") from None
        return dx

    def hold(self, t: float, x: np.ndarray, u: np.ndarray, leaves: list) -> np.ndarray:
        y = self.signals(t, x, u)
        x = x.copy()
        layout = self.layout
        for i in leaves:
            block = layout.flat.leaves[i].block
            xs = layout.state_slice(i)
            held = np.full(block.n_held, np.nan)
            block.type.hold(t, x[xs], y[layout.gathers[i]], block.params, held)
            x[layout.held_slice(i)] = held
        return x


class ReferenceEngine(PythonEngine):
    """The flat python-control interconnection: python-control computes every output
    and derivative; only the sample-hit updates use the blocks' ``hold`` functions."""

    name = "reference"

    def __init__(self, layout: Layout, model):
        super().__init__(layout)
        self.system = build_flat_system(model, flat=layout.flat)

    def signals(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        try:
            out = np.asarray(self.system.output(t, x, u), dtype=float).reshape(-1)
        except ARITHMETIC_ERRORS:
            super().signals(t, x, u)     # the same functions: raises naming the block
            raise
        return np.concatenate([out, np.asarray(u, dtype=float).reshape(-1)])

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        try:
            return np.asarray(self.system.dynamics(t, x, u), dtype=float).reshape(-1)
        except ARITHMETIC_ERRORS:
            super().derivatives(t, x, u)
            raise
