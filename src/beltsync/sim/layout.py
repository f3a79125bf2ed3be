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
from beltsync.diagram.tree import SignalPath, Subsystem
from beltsync.errors import SimulationError

__all__ = ["Layout", "HeldBlock", "make_layout", "hit_order", "held_blocks", "inherited_from"]


@dataclass(frozen=True)
class HeldBlock:
    """A leaf with held states: its hits are the steps ``n = offset_steps + k *
    period_steps``, k = 0, 1, ...; ``period_steps == 0`` is a constant sample time
    (one hit, at step ``offset_steps`` = 0). `every_step`: refreshed at every major
    step (:meth:`beltsync.primitives.base.Primitive.held_every_step`; hits at every
    step), not at the hits of a sample time."""

    leaf: int
    period_steps: int
    offset_steps: int = 0
    every_step: bool = False

    def hit(self, n: int) -> bool:
        """Whether step `n` is one of the block's hits."""
        if n < self.offset_steps:
            return False
        if self.period_steps == 0:
            return n == self.offset_steps
        return (n - self.offset_steps) % self.period_steps == 0

    def condition(self) -> str:
        """:meth:`hit` as the text of a Python expression in ``n``."""
        if self.period_steps == 0:
            return f"n == {self.offset_steps}"
        if self.offset_steps == 0:
            return f"n % {self.period_steps} == 0"
        return (f"n >= {self.offset_steps} and (n - {self.offset_steps}) % "
                f"{self.period_steps} == 0")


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
    held: list                   # HeldBlock per leaf with held states, in data order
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
        """The held blocks with a sample hit at step `n`, in the diagram's data order
        (:func:`hit_order`)."""
        return [h for h in self.held if h.hit(n)]


def hit_order(flat: FlatModel) -> list:
    """The leaves with held states in the diagram's data order: each where its first
    output comes in :meth:`FlatModel.steps` (the evaluation order ``beltsync check``
    prints), then those without outputs in file order. At a step with hits, the hits
    are taken in this order (:mod:`beltsync.sim.semantics`, rule 1), so a sampled
    block with feedthrough sees what the sampled blocks upstream computed at this hit.
    """
    order = list(dict.fromkeys(i for i, _ in flat.steps()))
    order += [i for i in range(len(flat.leaves)) if i not in order]
    return [i for i in order if flat.leaves[i].block.n_held]


def _whole(value: float, step: float) -> int | None:
    """`value` (s) as a whole number of steps, or None if it is not one."""
    steps = value / step
    whole = int(round(steps))
    if whole < 0 or not math.isclose(steps, whole, rel_tol=1e-9, abs_tol=1e-12):
        return None
    return whole


def held_blocks(flat: FlatModel, step: float, file: str | None = None) -> list:
    """A :class:`HeldBlock` per leaf with held states and a sample time, in data order
    (:func:`hit_order`), its hits in steps of `step` seconds.

    A sample time of -1 (inherited) takes the hits of the sampled blocks that drive
    the block, found upstream through blocks without states (:func:`inherited_from`);
    inf (constant) is one hit, at t = 0.

    Raises
    ------
    SimulationError
        If a period or offset is not a whole number of steps, or an inherited sample
        time has no sampled block driving it, or drivers with different hits.
    """
    own, inherited = {}, []
    for i in hit_order(flat):
        block = flat.leaves[i].block
        if block.every_step:         # refreshed at every major step: every step
            own[i] = HeldBlock(i, 1, 0, every_step=True)
            continue
        period = block.sample_period
        if period == 0.0:
            continue
        if period == -1.0:
            inherited.append(i)
            continue
        if math.isinf(period):
            own[i] = HeldBlock(i, 0, 0)
            continue
        steps, offset = _whole(period, step), _whole(block.sample_offset, step)
        if not steps or offset is None:
            raise SimulationError(f"block {flat.leaves[i].path!r}: sample time "
                                  f"{period:g} s (offset {block.sample_offset:g} s) is not "
                                  f"a whole number of steps of {step:g} s", file=file)
        own[i] = HeldBlock(i, steps, offset)
    for _ in range(len(inherited)):              # chains of inherited blocks
        for i in [i for i in inherited if i not in own]:
            drivers = inherited_from(flat, i)
            if all(j in own for j in drivers) and drivers:
                timings = {(own[j].period_steps, own[j].offset_steps) for j in drivers}
                if len(timings) > 1:
                    leaf = flat.leaves[i]
                    raise SimulationError(
                        f"block {leaf.path!r}: sample_time -1 (inherited), but the "
                        "sampled blocks driving it sample at different times ("
                        + ", ".join(flat.leaves[j].path for j in sorted(drivers))
                        + "): give it a sample time of its own", file=leaf.file,
                        line=leaf.line, field=f"blocks.{leaf.path}.sample_time")
                period, offset = timings.pop()
                own[i] = HeldBlock(i, period, offset)
    for i in inherited:
        if i not in own:
            leaf = flat.leaves[i]
            raise SimulationError(f"block {leaf.path!r}: sample_time -1 (inherited), but no "
                                  "sampled block drives it (through blocks without "
                                  "states): give it a sample time of its own",
                                  file=leaf.file, line=leaf.line,
                                  field=f"blocks.{leaf.path}.sample_time")
    return [own[i] for i in hit_order(flat) if i in own]


def inherited_from(flat: FlatModel, i: int) -> set:
    """The leaves with a sample time that leaf `i` inherits its hits from: the leaves
    with held states reached upstream from its inputs through leaves without states
    (a leaf with continuous states, or a diagram input, ends a path without a
    driver)."""
    found, seen = set(), set()
    stack = [s[1] for s in flat.sources[i] if s[0] == "out"]
    while stack:
        j = stack.pop()
        if j in seen:
            continue
        seen.add(j)
        block = flat.leaves[j].block
        if block.n_held and block.sample_period != 0.0:
            found.add(j)
        elif block.n_states == 0:
            stack.extend(s[1] for s in flat.sources[j] if s[0] == "out")
    return found


def make_layout(model: Subsystem, step: float, flat: FlatModel | None = None) -> Layout:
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
    held = held_blocks(flat, step, model.file)
    layout = Layout(flat, step, x_offsets, np.array([leaf.block.n_continuous
                                                      for leaf in leaves], dtype=int),
                    y_offsets, input_offsets, offset, gathers, held, {})
    for label, signal in model.log.items():
        index = layout.signal_index(signal)
        layout.log[label] = (index, index.size)
    return layout
