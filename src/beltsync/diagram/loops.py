"""Algebraic loops marked to be solved: ``algebraic_loops:`` of a diagram.

A diagram may tear a feedthrough loop at named signals instead of having it refused::

    algebraic_loops:
      - signal: sum1.y            # or a list: [a.y, b.y]; paths may reach into composites
        tolerance: 1e-12          # optional (default DEFAULT_TOLERANCE)
        max_iterations: 50        # optional (default DEFAULT_MAX_ITERATIONS)

This module checks the entries (:func:`resolve_loops`, at load) and finds, on the flat
port graph of :mod:`beltsync.diagram.flatten`, the loops they solve
(:func:`loop_groups`): each strongly connected set of outputs that feed through to one
another is one :class:`LoopGroup`, evaluated as a whole by the simulator (Newton on the
torn signals, :mod:`beltsync.sim.loops`). A loop no entry tears is refused as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from beltsync.diagram.settings import number_field
from beltsync.errors import DiagramError, brief

__all__ = ["TornLoop", "LoopGroup", "resolve_loops", "loop_groups", "strong_components",
           "DEFAULT_TOLERANCE", "DEFAULT_MAX_ITERATIONS", "MAX_LOOP_ITERATIONS",
           "MIN_TOLERANCE", "MAX_TORN_ELEMENTS"]

#: Default tolerance of a loop's solve, relative and absolute: converged when every
#: torn element's residual is at most ``tolerance * (1 + |z|)``.
DEFAULT_TOLERANCE = 1e-12
#: Default limit of Newton iterations per solve.
DEFAULT_MAX_ITERATIONS = 50
#: The largest ``max_iterations`` accepted.
MAX_LOOP_ITERATIONS = 10_000
#: The smallest tolerance accepted (a residual computed in double precision is not
#: reliably smaller; 4.5 times the machine epsilon 2.2e-16).
MIN_TOLERANCE = 1e-15
#: Torn elements of one loop at most (its Jacobian is this squared).
MAX_TORN_ELEMENTS = 100


@dataclass(frozen=True)
class TornLoop:
    """A checked ``algebraic_loops`` entry: `signals` (SignalPaths of whole primitive
    output ports), `tolerance`, `max_iterations`, its `index` in the list and where it
    was written."""

    signals: tuple
    tolerance: float
    max_iterations: int
    index: int
    file: str
    line: int | None
    signal_lines: tuple


@dataclass(frozen=True)
class LoopGroup:
    """A loop solved as one: an entry of :attr:`FlatModel.order`.

    Attributes
    ----------
    index : int
        The group's number (0, 1, ... in evaluation order).
    members : tuple
        ``(leaf index, output port names)`` in an order valid once the torn signals
        are given (their consumers read the guess).
    torn : tuple
        ``(leaf index, output port)`` of each torn signal, in the entry's order.
    tolerance : float
    max_iterations : int
    entry : int
        Index of the ``algebraic_loops`` entry.
    text : str
        The torn signals as written (``sum1.y``).
    blocks : tuple
        Dotted paths of the blocks on the loop, sorted.
    """

    index: int
    members: tuple
    torn: tuple
    tolerance: float
    max_iterations: int
    entry: int
    text: str
    blocks: tuple

    @property
    def nodes(self) -> frozenset:
        return frozenset((i, p) for i, ports in self.members for p in ports)

    def describe(self) -> str:
        """``algebraic loop torn at sum1.y (blocks g, sum1)``."""
        return f"algebraic loop torn at {self.text} (blocks {', '.join(self.blocks)})"


def resolve_loops(model) -> tuple:
    """The diagram's ``algebraic_loops`` entries checked: numbers in range, every
    signal a whole output port of a block (through composites).

    Raises
    ------
    DiagramError
        ``FILE:LINE: algebraic_loops[i].FIELD: ...``.
    """
    out = []
    file, scope = model.file, model.params
    for entry in model.spec.algebraic_loops:
        where = f"algebraic_loops[{entry.index}]"
        tolerance, max_iterations = DEFAULT_TOLERANCE, DEFAULT_MAX_ITERATIONS
        if entry.tolerance is not None:
            line = entry.lines.get("tolerance", entry.line)
            tolerance = number_field(entry.tolerance, scope, file, line,
                                     f"{where}.tolerance")
            if not MIN_TOLERANCE <= tolerance < 1:
                raise DiagramError(f"expected a tolerance with {MIN_TOLERANCE:g} <= "
                                   f"tolerance < 1, got {brief(entry.tolerance)}",
                                   file=file, line=line, field=f"{where}.tolerance")
        if entry.max_iterations is not None:
            line = entry.lines.get("max_iterations", entry.line)
            value = number_field(entry.max_iterations, scope, file, line,
                                 f"{where}.max_iterations")
            if value != math.floor(value) or not 1 <= value <= MAX_LOOP_ITERATIONS:
                raise DiagramError(f"expected a whole number of iterations from 1 to "
                                   f"{MAX_LOOP_ITERATIONS:,}, got "
                                   f"{brief(entry.max_iterations)}", file=file, line=line,
                                   field=f"{where}.max_iterations")
            max_iterations = int(value)
        signals, lines = [], []
        for k, ref in enumerate(entry.signals):
            field_name = (f"{where}.signal" if len(entry.signals) == 1
                          else f"{where}.signal[{k}]")
            if ref.start is not None:
                raise DiagramError(f"{ref}: a loop is torn at a whole port; write "
                                   f"{'.'.join(ref.path + (ref.port,))}", file=file,
                                   line=ref.line, field=field_name)
            try:
                signal = model.signal(ref.path, ref.port, None, None, str(ref))
            except KeyError as error:
                raise DiagramError(f"{ref}: {error.args[0]}", file=file, line=ref.line,
                                   field=field_name) from None
            if any(s.leaf == signal.leaf and s.port == signal.port for s in signals):
                raise DiagramError(f"{ref}: listed twice", file=file, line=ref.line,
                                   field=field_name)
            signals.append(signal)
            lines.append(ref.line)
        out.append(TornLoop(tuple(signals), tolerance, max_iterations, entry.index, file,
                            entry.line, tuple(lines)))
    return tuple(out)


def strong_components(nodes, successors) -> list:
    """Tarjan's strongly connected components of the graph ``node -> successors(node)``,
    iteratively; a list of sets."""
    index, low, on_stack, stack, components = {}, {}, set(), [], []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(successors(root)))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(successors(child))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.add(member)
                        if member == node:
                            break
                    components.append(component)
    return components


def loop_groups(leaves: list, depends: dict, loops: tuple) -> tuple:
    """The loops the entries `loops` (TornLoops) solve, on the port graph `depends` of
    :func:`beltsync.diagram.flatten.flatten`.

    Returns
    -------
    components : list of (set, TornLoop, list)
        Each loop's output nodes ``(leaf, port)``, its entry, and its torn nodes.
    torn_depends : dict
        `depends` with the edges from the torn signals removed (acyclic unless a loop
        is left unmarked, which the caller refuses).

    Raises
    ------
    DiagramError
        For a marked signal on no loop, or two entries tearing one loop.
    """
    index = {leaf.path: i for i, leaf in enumerate(leaves)}
    owner = {}
    for loop in loops:
        for k, signal in enumerate(loop.signals):
            node = (index[signal.leaf], signal.port)
            owner[node] = (loop, k)
    components = strong_components(
        list(depends), lambda n: sorted(((j, q) for j, q, _ in depends[n]), key=str))
    cyclic = [c for c in components
              if len(c) > 1 or any((j, q) == n for n in c for j, q, _ in depends[n])]
    in_cycle = {n: c_i for c_i, c in enumerate(cyclic) for n in c}
    for node, (loop, k) in owner.items():
        if node not in in_cycle:
            field_name = (f"algebraic_loops[{loop.index}].signal" if len(loop.signals) == 1
                          else f"algebraic_loops[{loop.index}].signal[{k}]")
            raise DiagramError(f"{loop.signals[k].text} is on no algebraic loop (no path "
                               "of feedthrough leads from it back to itself); remove it",
                               file=loop.file, line=loop.signal_lines[k], field=field_name)
    found = []
    for component in cyclic:
        torn = [n for n in sorted(component, key=str) if n in owner]
        if not torn:
            continue
        entries = sorted({owner[n][0].index for n in torn})
        if len(entries) > 1:
            loop = owner[torn[-1]][0]
            raise DiagramError(f"algebraic_loops[{entries[0]}] and [{entries[1]}] tear the "
                               "same loop; list its signals in one entry", file=loop.file,
                               line=loop.line, field=f"algebraic_loops[{entries[1]}]")
        loop = owner[torn[0]][0]
        # the entry's order of signals
        torn.sort(key=lambda n: owner[n][1])
        found.append((component, loop, torn))
    cut = set(owner)
    torn_depends = {node: {d for d in deps if (d[0], d[1]) not in cut}
                    for node, deps in depends.items()}
    return found, torn_depends
