"""A resolved model seen as one flat graph of primitive blocks.

Composites disappear: every input element of every primitive is traced, through
composite boundaries, to the primitive output element (or the diagram input element)
that drives it. On that graph, port by port, this module finds algebraic loops and the
order in which outputs can be computed. It serves the algebraic-loop check, the flat
python-control interconnection and the compiled fast path.

A loop the diagram marks to be solved (``algebraic_loops:``,
:mod:`beltsync.diagram.loops`) is one entry of the order, a
:class:`~beltsync.diagram.loops.LoopGroup`, which the simulator evaluates as a whole.
"""

from __future__ import annotations

from dataclasses import dataclass

from beltsync.diagram.loops import MAX_TORN_ELEMENTS, LoopGroup, loop_groups
from beltsync.diagram.tree import Subsystem
from beltsync.errors import DiagramError
from beltsync.primitives.base import Block

__all__ = ["Leaf", "FlatModel", "flatten"]


@dataclass(frozen=True)
class Leaf:
    """A primitive block of the flat model, with its dotted path."""

    path: str
    block: Block
    file: str
    line: int | None


@dataclass
class FlatModel:
    """The flat graph.

    Attributes
    ----------
    leaves : list of Leaf
        Every primitive, in file order (depth first).
    sources : list of list of tuple
        ``sources[i][k]`` drives element k of leaf i's input vector:
        ``("out", j, m)`` (element m of leaf j's output vector) or
        ``("in", name, m)`` (element m of the diagram input `name`).
    order : list
        ``(leaf index, output port names)`` in an order where every output is computed
        after the outputs it feeds through from; a loop marked to be solved is one
        :class:`~beltsync.diagram.loops.LoopGroup` entry instead (evaluated as a whole,
        after everything it reads from outside and before everything that reads it).
    inputs : dict
        Diagram input sizes by name.
    depends : dict
        ``(leaf index, output port) -> {(leaf, port, via input), ...}``: the outputs it
        feeds through from.
    """

    leaves: list
    sources: list
    order: list
    inputs: dict
    depends: dict

    def cone(self, targets) -> set:
        """Every ``(leaf, output port)`` needed to compute the outputs `targets`."""
        needed, stack = set(), list(targets)
        while stack:
            node = stack.pop()
            if node in needed:
                continue
            needed.add(node)
            stack.extend((j, q) for j, q, _ in self.depends[node])
        return needed

    @property
    def loops(self) -> list:
        """The :class:`~beltsync.diagram.loops.LoopGroup` entries of :attr:`order`."""
        return [entry for entry in self.order if isinstance(entry, LoopGroup)]

    def steps(self):
        """``(leaf index, output port names)`` of :attr:`order` with every loop group's
        members in its place: each output once, in an order of evaluation."""
        for entry in self.order:
            if isinstance(entry, LoopGroup):
                yield from entry.members
            else:
                yield entry

    def index(self, path: str) -> int:
        """Index of the leaf at dotted `path`."""
        for i, leaf in enumerate(self.leaves):
            if leaf.path == path:
                return i
        raise KeyError(path)


class _Context:
    def __init__(self, model: Subsystem, prefix: tuple, parent: "_Context | None",
                 node_name: str | None):
        self.model, self.prefix, self.parent, self.node_name = model, prefix, parent, node_name
        self.drivers = {}
        for c in model.connections:
            for k in range(c.target_start, c.target_stop):
                self.drivers[(c.target, c.target_port, k)] = (
                    "wire", c.source, c.source_port, c.source_start + k - c.target_start)
        for name, exposed in model.inputs.items():
            for node, port, start, stop in exposed.targets:
                for k in range(start, stop):
                    self.drivers[(node, port, k)] = ("input", name, k - start)
        self.children = {}

    def child(self, name: str) -> "_Context":
        if name not in self.children:
            self.children[name] = _Context(self.model.nodes[name].model,
                                           self.prefix + (name,), self, name)
        return self.children[name]


def flatten(model: Subsystem) -> FlatModel:
    """Flatten `model` and check it for algebraic loops.

    A loaded diagram's flat graph is computed once, when it is loaded, and kept as
    ``model.flat``: this returns it (the same object) when set.

    Raises
    ------
    DiagramError
        If outputs depend on themselves through feedthrough, naming every block and port
        on the loop.
    """
    if getattr(model, "flat", None) is not None:
        return model.flat
    leaves, contexts = [], []
    root = _Context(model, (), None, None)

    def collect(ctx: _Context):
        for name, node in ctx.model.nodes.items():
            if node.is_composite:
                collect(ctx.child(name))
            else:
                leaves.append(Leaf(".".join(ctx.prefix + (name,)), node.block, node.file,
                                   node.spec.line))
                contexts.append((ctx, name))
    collect(root)
    index = {leaf.path: i for i, leaf in enumerate(leaves)}

    def output_source(ctx: _Context, node_name: str, port: str, k: int):
        node = ctx.model.nodes[node_name]
        if not node.is_composite:
            i = index[".".join(ctx.prefix + (node_name,))]
            return ("out", i, node.block.output_slice(port).start + k)
        exposed = node.model.outputs[port]
        return output_source(ctx.child(node_name), exposed.node, exposed.node_port,
                             exposed.start + k)

    def input_source(ctx: _Context, node_name: str, port: str, k: int):
        kind, *rest = ctx.drivers[(node_name, port, k)]
        if kind == "wire":
            source, source_port, m = rest
            return output_source(ctx, source, source_port, m)
        name, m = rest
        if ctx.parent is None:
            return ("in", name, m)
        return input_source(ctx.parent, ctx.node_name, name, m)

    sources = []
    for (ctx, name), leaf in zip(contexts, leaves):
        row = []
        for signal in leaf.block.inputs:
            for k in range(signal.size):
                row.append(input_source(ctx, name, signal.name, k))
        sources.append(row)
    inputs = {name: exposed.port.size for name, exposed in model.inputs.items()}
    order, depends = _output_order(leaves, sources, getattr(model, "algebraic_loops", ()))
    return FlatModel(leaves, sources, order, inputs, depends)


def port_of(block: Block, k: int, outputs: bool) -> str:
    """Name of the output (or input) port holding element `k` of `block`'s vector."""
    signals = block.outputs if outputs else block.inputs
    start = 0
    for s in signals:
        if start <= k < start + s.size:
            return s.name
        start += s.size
    raise IndexError(k)


def _output_order(leaves: list, sources: list, loops: tuple = ()) -> tuple:
    """Evaluation order of output ports and their dependencies; raise on an algebraic
    loop that `loops` (TornLoops) leave unbroken."""
    # Port graph: ("o", i, port) -> ("i", j, port) by wires, ("i", i, p) -> ("o", i, q)
    # by feedthrough. Only output nodes are ordered; input nodes are pass-through.
    depends: dict = {}
    for i, leaf in enumerate(leaves):
        feeders: dict = {}
        for k, source in enumerate(sources[i]):
            if source[0] == "out":
                port = port_of(leaf.block, k, outputs=False)
                feeders.setdefault(port, set()).add(
                    (source[1], port_of(leaves[source[1]].block, source[2], outputs=True)))
        for signal in leaf.block.outputs:
            deps = set()
            for inp in signal.feedthrough:
                deps |= {(j, q, inp) for j, q in feeders.get(inp, ())}
            depends[(i, signal.name)] = deps
    if not loops:
        _check_acyclic(leaves, depends)
        return _group(depends), depends
    found, torn_depends = loop_groups(leaves, depends, loops)
    _check_acyclic(leaves, torn_depends)
    return _group(depends, found, torn_depends, leaves), depends


def _check_acyclic(leaves: list, depends: dict) -> None:
    """Raise the loop error, naming every block and port, if `depends` has a cycle."""
    order, state = [], {}

    def visit(start):
        # iterative depth-first search, to keep deep diagrams off the recursion limit;
        # trail holds (output node, input of the previous node's block it feeds through)
        stack = [(start, iter(sorted(depends[start], key=str)))]
        state[start] = "open"
        trail = [(start, None)]
        while stack:
            node, children = stack[-1]
            for j, q, via in children:
                child = (j, q)
                if state.get(child) == "open":
                    at = [n for n, _ in trail].index(child)
                    raise _loop_error(leaves, trail[at:] + [(child, via)])
                if child not in state:
                    state[child] = "open"
                    trail.append((child, via))
                    stack.append((child, iter(sorted(depends[child], key=str))))
                    break
            else:
                stack.pop()
                trail.pop()
                state[node] = "done"
                order.append(node)
    for key in depends:
        if key not in state:
            visit(key)


def _group(depends: dict, found: list = (), torn_depends: dict | None = None,
           leaves: list | None = None) -> list:
    """An evaluation order from acyclic dependencies, each block evaluated as few times
    as possible: whole blocks when all their outputs are ready, else a loop group
    (`found`, from :func:`~beltsync.diagram.loops.loop_groups`) whose outside inputs
    are ready, else the ready part of a block."""
    in_loop = {node for component, _, _ in found for node in component}
    remaining = {}
    for (i, port) in depends:
        if (i, port) not in in_loop:
            remaining.setdefault(i, []).append(port)
    done: set = set()
    pending = list(found)

    def ready(i, port):
        return all((j, q) in done for j, q, _ in depends[(i, port)])

    grouped = []
    while remaining or pending:
        whole = next((i for i in sorted(remaining)
                      if all(ready(i, port) for port in remaining[i])), None)
        loop = None if whole is not None else next(
            (entry for entry in pending
             if all((j, q) in done or (j, q) in entry[0]
                    for n in entry[0] for j, q, _ in depends[n])), None)
        if whole is not None:
            ports = remaining.pop(whole)
        elif loop is not None:
            pending.remove(loop)
            grouped.append(_loop_group(len([g for g in grouped
                                            if isinstance(g, LoopGroup)]),
                                       loop, torn_depends, leaves))
            done.update(loop[0])
            continue
        else:
            whole = next(i for i in sorted(remaining)
                         if any(ready(i, port) for port in remaining[i]))
            ports = [port for port in remaining[whole] if ready(whole, port)]
            remaining[whole] = [p for p in remaining[whole] if p not in ports]
        done.update((whole, port) for port in ports)
        grouped.append((whole, tuple(ports)))
    return grouped


def _loop_group(number: int, found: tuple, torn_depends: dict, leaves: list) -> LoopGroup:
    """The :class:`LoopGroup` of a loop `found` (its nodes, TornLoop and torn nodes):
    its members ordered by the dependencies that remain once it is torn."""
    component, loop, torn = found
    inside = {node: torn_depends[node] for node in component}
    members = _group({node: {d for d in deps if (d[0], d[1]) in component}
                      for node, deps in inside.items()})
    size = sum(leaves[i].block.output_slice(port).stop
               - leaves[i].block.output_slice(port).start for i, port in torn)
    if size > MAX_TORN_ELEMENTS:
        raise DiagramError(f"the loop is torn at {size} elements, over the limit of "
                           f"{MAX_TORN_ELEMENTS}", file=loop.file, line=loop.line,
                           field=f"algebraic_loops[{loop.index}]")
    paths = {(leaves[i].path, port) for i, port in torn}
    text = ", ".join(s.text for s in loop.signals if (s.leaf, s.port) in paths)
    return LoopGroup(number, tuple(members), tuple(torn), loop.tolerance,
                     loop.max_iterations, loop.index, text,
                     tuple(sorted({leaves[i].path for i, _ in component})))


def _loop_error(leaves: list, cycle: list) -> DiagramError:
    """`cycle`: ``[(node, via), ...]`` with ``cycle[m + 1]`` feeding ``cycle[m]`` through
    input ``cycle[m + 1].via``; the first and last nodes are the same."""
    parts = []
    for m in range(len(cycle) - 1, 0, -1):
        (j, q), via = cycle[m]
        (i, _), _ = cycle[m - 1]
        parts.append(f"{leaves[j].path}.{q} -> {leaves[i].path}.{via}")
    (i, q), _ = cycle[0]
    text = " -> ".join(parts + [f"{leaves[i].path}.{q}"])
    blocks = sorted({leaves[n[0]].path for n, _ in cycle})
    first = leaves[i]
    sampled = sorted({leaves[n[0]].path for n, _ in cycle if leaves[n[0]].block.n_held})
    remedy = ("a block that has state, such as a filter or an integrator"
              if not sampled else
              f"a unit_delay (the sampled blocks {', '.join(sampled)} feed through at "
              "their hits) or a block that has state")
    return DiagramError(f"algebraic loop through {', '.join(blocks)}: {text} (each input "
                        f"on it feeds straight through to the next output; break it with "
                        f"{remedy})",
                        file=first.file, line=first.line,
                        field=f"blocks.{first.path.split('.')[-1]}")
