"""python-control systems of diagrams whose algebraic loops are solved: the flat
interconnection of the reference engine and of the linearization.

python-control's interconnection evaluates feedthrough by passes over its subsystems
until two passes give identical inputs; around an algebraic loop that never happens
("algebraic loop detected"). Here every *cluster* (the loop groups of
:attr:`~beltsync.diagram.flatten.FlatModel.loops` that share a block, with every block
that has an output on one of them) becomes one ``control.nlsys``
(:class:`LoopCluster`):

- its **states** are its blocks' states, in leaf order;
- its **inputs** are the signals its blocks read from outside it (one per element);
- its **outputs** are every output of its blocks, in leaf order, so a block with
  outputs before, inside and after a loop belongs to the cluster whole;
- its **output function** evaluates its blocks in the flat model's order, each loop
  group by the Newton solve of :mod:`beltsync.sim.loops` (:class:`PythonLoop`, the
  same steps as the python and compiled engines), the outputs after a loop from the
  solution. Each call starts cold, from ``z = 0``: python-control's passes stop only
  when a pass repeats the previous one exactly, which a solve that starts from the last
  solution would not do (its result moves with the start by up to the tolerance); a
  solve from the same start at the same inputs gives the same bits.
- its **update function** gives its blocks' derivatives at the signals of the solve
  (the last solve is kept for the same ``(t, x, u)``, which python-control's
  ``_rhs`` passes right after the output pass).

The blocks are evaluated through their own python-control systems (``Block.system``:
``StateSpace`` for linear blocks), as everywhere else in the interconnection; an
arithmetic failure of a block gives NaN there, as on the python engine, so a Newton
trial point where a block is not finite ends that solve as a non-finite residual.
A solve that fails leaves its record in :attr:`LoopCluster.failure` (the loop memory's
header of :mod:`beltsync.sim.loops`) and zeros in the loop's signals: python-control's
next pass multiplies every output into every input, so a NaN would make every input
NaN for good, while a pass at inputs not yet settled (zero at the first pass) may well
fail where the settled ones do not. A failure at the last pass raises
:class:`LoopSolveFailed` (a ``RuntimeError`` naming the loop): the reference engine
then evaluates the diagram with the python engine's functions, which record the
failure and end the run ``failed``; the linearization reports it in one line.

:func:`flat_loop_system` interconnects the clusters with the other blocks and wraps
the interconnection in a ``control.nlsys`` whose state vector is in the flat model's
leaf order (that of :class:`~beltsync.sim.layout.Layout` and of
:func:`beltsync.analysis.linearize.initial_state`); python-control orders the states by
subsystem.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control as ct
import numpy as np

from beltsync.diagram.build import build_interconnection, flat_inputs
from beltsync.diagram.flatten import FlatModel
from beltsync.diagram.loops import LoopGroup
from beltsync.sim.layout import Layout
from beltsync.sim.loops import (HEADER, PythonLoop, call_block, failure_message,
                                group_offsets, memory_size)

__all__ = ["LoopCluster", "LoopSystem", "LoopSolveFailed", "SolvedLoopsSystem",
           "clusters_of", "flat_loop_system"]


def clusters_of(flat: FlatModel) -> list:
    """The loop groups of `flat` in clusters: groups that share a block go together.

    Returns
    -------
    list of list of LoopGroup
        In the order of their first group.
    """
    clusters: list = []
    for group in flat.loops:
        leaves = {i for i, _ in group.members}
        joined = [c for c in clusters if c[1] & leaves]
        for c in joined:
            clusters.remove(c)
        groups = sorted([g for c in joined for g in c[0]] + [group], key=lambda g: g.index)
        clusters.append((groups, leaves.union(*(c[1] for c in joined))))
    clusters.sort(key=lambda c: c[0][0].index)
    return [groups for groups, _ in clusters]


def _local_layout(flat: FlatModel) -> Layout:
    """The offsets and gathers of :class:`Layout` for `flat` (no sample hits, no log):
    what the cluster evaluation indexes its scratch vectors with."""
    leaves = flat.leaves
    x_offsets = np.concatenate([[0], np.cumsum([leaf.block.n_states for leaf in leaves],
                                               dtype=int)]).astype(int)
    y_offsets = np.concatenate([[0], np.cumsum([leaf.block.n_outputs for leaf in leaves],
                                               dtype=int)]).astype(int)
    input_offsets, offset = {}, int(y_offsets[-1])
    for name, size in flat.inputs.items():
        input_offsets[name] = offset
        offset += size
    gathers = [np.array([int(y_offsets[s[1]]) + s[2] if s[0] == "out"
                         else input_offsets[s[1]] + s[2] for s in row], dtype=np.int64)
               for row in flat.sources]
    return Layout(flat, 0.0, x_offsets,
                  np.array([leaf.block.n_continuous for leaf in leaves], dtype=int),
                  y_offsets, input_offsets, offset, gathers, [], {})


def _output_of(system):
    """A block output function (``output(t, xs, inputs, params, out)``) evaluating the
    python-control `system`."""
    def output(t, xs, inputs, params, out):
        out[:] = np.asarray(system._out(t, xs, inputs), dtype=float).reshape(-1)
    return output


class LoopCluster:
    """One cluster of loop groups as a python-control system (module docstring).

    Parameters
    ----------
    layout : Layout
        Of the flat model the cluster is part of (its sources may differ from the
        diagram's: a loop broken at a signal for its margins).
    groups : list of LoopGroup
        The cluster's groups (:func:`clusters_of`).
    name : str
        The system's name.
    tolerance : float, optional
        Solve every group to ``min(tolerance, group's)``; a solve that cannot reach it
        (round-off) is solved again to the group's own tolerance (counted in
        :attr:`relaxed`). Default: each group's own tolerance.
    """

    def __init__(self, layout: Layout, groups: list, name: str, tolerance=None):
        flat = self.flat = layout.flat
        self.layout, self.groups, self.name = layout, groups, name
        self.leaves = sorted({i for g in groups for i, _ in g.members})
        members = set(self.leaves)
        self.systems = {i: flat.leaves[i].block.system() for i in self.leaves}
        self._call = call_block
        self._functions = {i: _output_of(self.systems[i]) for i in self.leaves}
        offsets = group_offsets(flat)
        self._memory_size = memory_size(flat)
        numbers = {g.index for g in groups}
        self._plan = []
        for entry in flat.order:
            if isinstance(entry, LoopGroup):
                if entry.index in numbers:
                    self._plan.append(self._loops(layout, entry, offsets[entry.index][0],
                                                  tolerance))
                continue
            i, ports = entry
            if i in members:
                block = flat.leaves[i].block
                self._plan.append((i, [(block.output_slice(p), layout.output_slice(i, p))
                                       for p in ports]))
        self.x_index = np.array([k for i in self.leaves
                                 for k in range(*layout.state_slice(i).indices(
                                     layout.n_states))], dtype=np.int64)
        read, self.input_sources = [], []
        for i in self.leaves:
            for k, source in enumerate(flat.sources[i]):
                index = int(layout.gathers[i][k])
                if (source[0] == "in" or source[1] not in members) and index not in read:
                    read.append(index)
                    self.input_sources.append(source)
        self.input_index = np.array(read, dtype=np.int64)
        self.outputs = [(i, m) for i in self.leaves
                        for m in range(flat.leaves[i].block.n_outputs)]
        self.output_index = np.array([int(layout.y_offsets[i]) + m
                                      for i, m in self.outputs], dtype=np.int64)
        #: the failure record (HEADER floats of :mod:`beltsync.sim.loops`) of the last
        #: evaluation, None if every solve converged
        self.failure = None
        #: solves that fell back from `tolerance` to the group's own
        self.relaxed = 0
        self._last = None

    def _loops(self, layout, group, offset, tolerance) -> list:
        solve = lambda g: PythonLoop(layout, g, offset, self._call,  # noqa: E731
                                     self._functions)
        if tolerance is None or tolerance >= group.tolerance:
            return [solve(group)]
        return [solve(dataclasses.replace(group, tolerance=tolerance)), solve(group)]

    def system(self) -> ct.NonlinearIOSystem:
        """The cluster as a ``control.nlsys`` (inputs ``u0 ..``, outputs ``y0 ..``)."""
        states = [f"{self.flat.leaves[i].path}/{label}" for i in self.leaves
                  for label in self.flat.leaves[i].block.labels("states")]
        return ct.nlsys(self._update if states else None, self._output,
                        inputs=[f"u{k}" for k in range(self.input_index.size)],
                        outputs=[f"y{k}" for k in range(self.output_index.size)],
                        states=states or None, name=self.name)

    def evaluate(self, t: float, xg: np.ndarray, ug: np.ndarray) -> np.ndarray:
        """Every signal of the layout the cluster computes, at its states `xg` and
        inputs `ug` (scratch elsewhere)."""
        layout = self.layout
        x = np.zeros(layout.n_states)
        x[self.x_index] = xg
        y = np.zeros(layout.n_signals)
        y[self.input_index] = ug
        memory = np.zeros(self._memory_size)          # a cold start, every call
        self.failure = None
        with np.errstate(all="ignore"):
            for step in self._plan:
                if isinstance(step, list):
                    self._solve(step, t, x, y, memory)
                    continue
                i, slices = step
                block = self.flat.leaves[i].block
                out = np.full(block.n_outputs, np.nan)
                self._call(self._functions[i], t, x[layout.state_slice(i)],
                           y[layout.gathers[i]], block.params, out)
                for local, where in slices:
                    y[where] = out[local]
        self._last = (t, xg.copy(), ug.copy(), x, y)
        return y

    def _solve(self, loops, t, x, y, memory) -> None:
        loops[0].solve(t, x, y, memory)
        if memory[0] != 0.0 and len(loops) > 1 and self.failure is None:
            memory[:] = 0.0
            self.relaxed += 1
            loops[1].solve(t, x, y, memory)
        if memory[0] != 0.0:
            if self.failure is None:
                self.failure = memory[:HEADER].copy()
            # a finite stand-in: python-control's next pass multiplies every output
            # into every input (a NaN anywhere would make them all NaN for good)
            for where in loops[0].outputs:
                y[where] = 0.0

    def _output(self, t, xg, ug, params=None):
        xg, ug = np.asarray(xg, dtype=float).reshape(-1), np.asarray(ug, float).reshape(-1)
        return self.evaluate(t, xg, ug)[self.output_index]

    def _update(self, t, xg, ug, params=None):
        xg, ug = np.asarray(xg, dtype=float).reshape(-1), np.asarray(ug, float).reshape(-1)
        last = self._last
        if not (last is not None and last[0] == t and np.array_equal(last[1], xg)
                and np.array_equal(last[2], ug)):
            self.evaluate(t, xg, ug)
        x, y = self._last[3], self._last[4]
        layout = self.layout
        parts = [np.asarray(self.systems[i]._rhs(t, x[layout.state_slice(i)],
                                                 y[layout.gathers[i]]),
                            dtype=float).reshape(-1)
                 for i in self.leaves if self.flat.leaves[i].block.n_states]
        return np.concatenate(parts)


class LoopSolveFailed(RuntimeError):
    """A solve of python-control's last pass failed: the one line of
    :func:`beltsync.sim.loops.failure_message` (``algebraic loop torn at ...``)."""


class SolvedLoopsSystem(ct.NonlinearIOSystem):
    """The ``control.nlsys`` of :func:`flat_loop_system` (states in leaf order), with
    its `clusters`; an evaluation whose last pass has a failed solve raises
    :class:`LoopSolveFailed`."""

    def __init__(self, updfcn, outfcn, clusters, **kwargs):
        super().__init__(updfcn, outfcn, **kwargs)
        self.clusters = clusters


@dataclass
class LoopSystem:
    """:func:`flat_loop_system`'s result: `system` (the ``control.nlsys``, states in
    leaf order), `clusters` (the :class:`LoopCluster` in it) and `inner` (the
    interconnection, states ordered by subsystem: ``inner x = x[order]``)."""

    system: ct.NonlinearIOSystem
    clusters: list
    inner: ct.InterconnectedSystem
    order: np.ndarray

    def failures(self) -> list:
        """The failure records of the clusters' last evaluations."""
        return [c.failure for c in self.clusters if c.failure is not None]


def flat_loop_system(flat: FlatModel, name: str, *, sources=None, inputs=None,
                     outputs=None, output_labels=None, input_labels=None, states=None,
                     tolerance=None) -> LoopSystem:
    """Every primitive of `flat` interconnected at one level, each cluster of its loop
    groups one :class:`LoopCluster`.

    Parameters
    ----------
    flat : FlatModel
        With loop groups.
    name : str
        The system's name.
    sources : list, optional
        In place of ``flat.sources`` (``("in", name, m)`` for an input of `inputs`).
    inputs : dict, optional
        ``name -> size`` in place of ``flat.inputs``.
    outputs : list of (int, int), optional
        ``(leaf index, element of its output vector)`` of each output element;
        default every output of every leaf, leaf after leaf.
    output_labels, input_labels, states : list of str, optional
        Labels (default: ``path/port`` with ``/`` for dots, the inputs as
        ``name[m]``, and python-control's state names).
    tolerance : float, optional
        Of the solves (:class:`LoopCluster`).
    """
    flat = dataclasses.replace(flat, sources=flat.sources if sources is None else sources,
                               inputs=flat.inputs if inputs is None else inputs)
    layout = _local_layout(flat)
    names = [leaf.path.replace(".", "/") for leaf in flat.leaves]
    clusters = [LoopCluster(layout, groups, f"algebraic loop {n}", tolerance)
                for n, groups in enumerate(clusters_of(flat))]
    owner, position = {}, {}
    for c in clusters:
        for p, (i, m) in enumerate(c.outputs):
            owner[i] = c
            position[(i, m)] = p
    systems, order, placed = [], [], set()
    for i, leaf in enumerate(flat.leaves):
        c = owner.get(i)
        if c is None:
            systems.append(leaf.block.system(name=names[i]))
            order += range(*layout.state_slice(i).indices(layout.n_states))
        elif id(c) not in placed:
            placed.add(id(c))
            systems.append(c.system())
            order += c.x_index.tolist()

    def source_spec(i, m):
        if i in owner:
            return (owner[i].name, f"y{position[(i, m)]}")
        return (names[i], flat.leaves[i].block.labels("outputs")[m])

    connections, fed = [], {}

    def wire(target, source):
        if source[0] == "out":
            connections.append([target, source_spec(source[1], source[2])])
        else:
            fed.setdefault((source[1], source[2]), []).append(target)
    for i, leaf in enumerate(flat.leaves):
        if i not in owner:
            labels = leaf.block.labels("inputs")
            for k, source in enumerate(flat.sources[i]):
                wire((names[i], labels[k]), source)
    for c in clusters:
        for p, source in enumerate(c.input_sources):
            wire((c.name, f"u{p}"), source)
    inplist, labels_in = flat_inputs(flat, fed)
    if outputs is None:
        outputs = [(i, m) for i, leaf in enumerate(flat.leaves)
                   for m in range(leaf.block.n_outputs)]
        output_labels = output_labels or [
            f"{names[i]}/{flat.leaves[i].block.labels('outputs')[m]}" for i, m in outputs]
    inner = build_interconnection(systems, connections, inplist,
                          [source_spec(i, m) for i, m in outputs], labels_in,
                          output_labels, f"{name}_inner")
    order = np.array(order, dtype=np.int64)
    n = order.size
    if states is None:
        states = [""] * n
        for j, k in enumerate(order):
            states[k] = inner.state_labels[j]

    def solved(value):
        for c in clusters:
            if c.failure is not None:
                raise LoopSolveFailed(failure_message(flat, c.failure))
        return value

    def update(t, x, u, params=None):
        dx = np.empty(n)
        dx[order] = inner._rhs(t, np.asarray(x, dtype=float)[order], u)
        return solved(dx)

    def output(t, x, u, params=None):
        return solved(inner._out(t, np.asarray(x, dtype=float)[order], u))

    system = SolvedLoopsSystem(update if n else None, output, clusters,
                               inputs=input_labels or labels_in,
                               outputs=list(inner.output_labels),
                               states=list(states) or None, name=name)
    return LoopSystem(system, clusters, inner, order)
