"""Where everything sits in the flat vectors a simulation works on.

A simulation keeps two vectors:

- the **state** ``x``: every primitive's states, leaf after leaf in the flat model's
  order, each leaf's continuous states first and its held states after them (the same
  order as the flat python-control interconnection's state vector);
- the **signals** ``y``: every primitive's outputs, leaf after leaf (the flat
  interconnection's outputs), followed by the diagram's inputs.

:class:`Layout` computes, once, the offsets, the index arrays that gather each
primitive's input vector from ``y``, the sample periods of held states in steps, and
where logged and stop signals are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beltsync.diagram.flatten import FlatModel, flatten
from beltsync.diagram.resolve import Model, SignalPath
from beltsync.errors import SimulationError

__all__ = ["Layout", "HeldBlock", "make_layout"]


@dataclass(frozen=True)
class HeldBlock:
    """A leaf with held states, updated every `period_steps` steps; `every_step`:
    refreshed at every major step (:meth:`beltsync.primitives.base.Primitive.
    held_every_step`), not at the hits of a sample time."""

    leaf: int
    period_steps: int
    every_step: bool = False


@dataclass
class Layout:
    """Offsets and index arrays of a flat model (see the module docstring)."""

    flat: FlatModel
    step: float
    x_offsets: np.ndarray        # (n_leaves + 1,): leaf i's states are x[o[i]:o[i+1]]
    n_continuous: np.ndarray     # (n_leaves,)
    y_offsets: np.ndarray        # (n_leaves + 1,): leaf i's outputs in y
    input_offsets: dict          # diagram input name -> offset in y
    n_signals: int
    gathers: list                # leaf i's input vector is y[gathers[i]]
    held: list                   # HeldBlock per leaf with held states
    log: dict                    # label -> (index array into y, size)

    @property
    def n_states(self) -> int:
        return int(self.x_offsets[-1])

    @property
    def n_inputs(self) -> int:
        return sum(self.flat.inputs.values())

    def state_slice(self, i: int) -> slice:
        return slice(int(self.x_offsets[i]), int(self.x_offsets[i + 1]))

    def continuous_slice(self, i: int) -> slice:
        start = int(self.x_offsets[i])
        return slice(start, start + int(self.n_continuous[i]))

    def held_slice(self, i: int) -> slice:
        start = int(self.x_offsets[i]) + int(self.n_continuous[i])
        return slice(start, int(self.x_offsets[i + 1]))

    def output_slice(self, i: int, port: str | None = None) -> slice:
        start = int(self.y_offsets[i])
        if port is None:
            return slice(start, int(self.y_offsets[i + 1]))
        local = self.flat.leaves[i].block.output_slice(port)
        return slice(start + local.start, start + local.stop)

    def signal_index(self, signal: SignalPath) -> np.ndarray:
        """Indices into ``y`` of a signal path's elements."""
        i = self.flat.index(signal.leaf)
        port = self.output_slice(i, signal.port)
        return np.arange(port.start + signal.start, port.start + signal.stop)

    def initial_state(self) -> np.ndarray:
        """Every leaf's initial state, shape ``(n_states,)``."""
        parts = [leaf.block.initial_state() for leaf in self.flat.leaves]
        return np.concatenate(parts) if parts else np.zeros(0)

    def hits(self, n: int) -> list:
        """The held blocks with a sample hit at step `n`."""
        return [h for h in self.held if n % h.period_steps == 0]


def make_layout(model: Model, step: float, flat: FlatModel | None = None) -> Layout:
    """The layout of `model` for fixed steps of `step` seconds.

    Raises
    ------
    SimulationError
        If a block's sample time is not a whole number of steps.
    """
    flat = flat or flatten(model)
    leaves = flat.leaves
    sizes_x = [leaf.block.n_states for leaf in leaves]
    sizes_y = [leaf.block.n_outputs for leaf in leaves]
    x_offsets = np.concatenate([[0], np.cumsum(sizes_x, dtype=int)]).astype(int)
    y_offsets = np.concatenate([[0], np.cumsum(sizes_y, dtype=int)]).astype(int)
    input_offsets, offset = {}, int(y_offsets[-1])
    for name, size in flat.inputs.items():
        input_offsets[name] = offset
        offset += size
    gathers = []
    for i, row in enumerate(flat.sources):
        index = [int(y_offsets[s[1]]) + s[2] if s[0] == "out" else input_offsets[s[1]] + s[2]
                 for s in row]
        gathers.append(np.array(index, dtype=np.int64))
    held = []
    for i, leaf in enumerate(leaves):
        if leaf.block.every_step:      # refreshed at every major step: every step
            held.append(HeldBlock(i, 1, every_step=True))
            continue
        period = leaf.block.sample_period
        if leaf.block.n_held == 0 or period == 0.0:
            continue
        steps = period / step
        whole = int(round(steps))
        if whole < 1 or not math.isclose(steps, whole, rel_tol=1e-9, abs_tol=0.0):
            raise SimulationError(f"block {leaf.path!r}: sample time {period:g} s is not a "
                                  f"whole number of steps of {step:g} s", file=model.file)
        held.append(HeldBlock(i, whole))
    layout = Layout(flat, step, x_offsets, np.array([leaf.block.n_continuous
                                                      for leaf in leaves], dtype=int),
                    y_offsets, input_offsets, offset, gathers, held, {})
    for label, signal in model.log.items():
        index = layout.signal_index(signal)
        layout.log[label] = (index, index.size)
    return layout
