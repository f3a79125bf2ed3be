"""The resolved model: the data :func:`beltsync.diagram.resolve.load_model` returns.

A :class:`Subsystem` is a tree: its :class:`Node` objects are primitives (a
:class:`~beltsync.primitives.base.Block`) or composites (a nested :class:`Subsystem`),
joined by checked :class:`Connection` objects. Every class here is plain data; the
module also holds the one formatter of element ranges, :func:`signal_spec`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from beltsync.diagram.spec import BlockSpec, ModelSpec
from beltsync.primitives.base import Block

__all__ = ["Port", "Node", "Connection", "ExposedInput", "ExposedOutput", "Subsystem",
           "SignalPath", "Solver", "Stop", "signal_spec"]


def signal_spec(port: str, size: int, start: int, stop: int) -> str:
    """Elements ``[start, stop)`` of a port of `size` elements, spelt as python-control
    and the messages do: ``v`` (a scalar), ``tau[1]`` (one element), ``tau[0:2]``."""
    if size == 1:
        return port
    if stop - start == 1:
        return f"{port}[{start}]"
    return f"{port}[{start}:{stop}]"


@dataclass(frozen=True)
class Port:
    """A resolved port: size, unit and (outputs) the inputs it feeds through from."""

    name: str
    size: int
    unit: str = "-"
    description: str = ""
    feedthrough: frozenset = frozenset()


@dataclass
class Node:
    """A block of a model: a primitive (`block`) or a composite (`model`)."""

    name: str
    spec: BlockSpec
    file: str
    inputs: dict
    outputs: dict
    block: Block | None = None
    model: "Subsystem | None" = None

    @property
    def is_composite(self) -> bool:
        return self.model is not None

    @property
    def type_name(self) -> str:
        return self.spec.type


@dataclass(frozen=True)
class Connection:
    """A checked wire: elements ``[source_start, source_stop)`` of an output drive
    elements ``[target_start, target_stop)`` of an input."""

    source: str
    source_port: str
    source_start: int
    source_stop: int
    target: str
    target_port: str
    target_start: int
    target_stop: int
    line: int | None = None
    source_size: int = 0
    target_size: int = 0

    def text(self) -> str:
        """``source.port[a:b] -> target.port[c:d]``, ranges shown only where they are
        not the whole port."""
        def side(block, port, start, stop, size):
            whole = start == 0 and stop == size
            return f"{block}.{port if whole else signal_spec(port, size, start, stop)}"
        return (side(self.source, self.source_port, self.source_start, self.source_stop,
                     self.source_size) + " -> "
                + side(self.target, self.target_port, self.target_start, self.target_stop,
                       self.target_size))


@dataclass
class ExposedInput:
    """A model input and the ports it feeds."""

    port: Port
    targets: list            # of (node, port, start, stop)
    line: int | None = None


@dataclass
class ExposedOutput:
    """A model output and the port it shows."""

    port: Port
    node: str
    node_port: str
    start: int
    stop: int
    line: int | None = None


@dataclass(frozen=True)
class SignalPath:
    """A primitive's output (or some of its elements), found from a dotted path that
    may name a composite's exposed output."""

    leaf: str            # dotted path of the primitive
    port: str
    start: int
    stop: int
    text: str

    @property
    def size(self) -> int:
        return self.stop - self.start


@dataclass(frozen=True)
class Solver:
    """Evaluated solver settings: `method`, `step` (s), `stop_time` (s), tolerances,
    and whether variable-step runs locate zero crossings."""

    method: str
    step: float
    stop_time: float
    rtol: float
    atol: float
    zero_crossing: bool = True


@dataclass(frozen=True)
class Stop:
    """Evaluated stop condition: ``signal`` below (or above) ``threshold`` once
    ``t >= after``."""

    signal: SignalPath
    threshold: float
    direction: str
    after: float


@dataclass
class Subsystem:
    """A resolved diagram or composite block.

    Read-only by contract: nothing changes a model after :func:`load_model` returns
    it, and nothing is stored on it (the simulator keeps what it builds from a model
    in caches of its own) but its flat graph, :attr:`flat`: the
    :class:`~beltsync.diagram.flatten.FlatModel` of a loaded diagram, computed once by
    :func:`load_model` (None for a composite's model inside it, and for a model made
    otherwise; :func:`~beltsync.diagram.flatten.flatten` returns it when set)."""

    spec: ModelSpec
    params: dict
    nodes: dict
    connections: list
    inputs: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=dict)
    solver: Solver | None = None
    stop: Stop | None = None
    log: dict = field(default_factory=dict)       # label -> SignalPath
    fail_on: tuple = ()                           # SignalPaths of flags (> 0.5 ends a run)
    algebraic_loops: tuple = ()                   # TornLoops (beltsync.diagram.loops)
    # the FlatModel, set by load_model; not an init argument, so that a copy made with
    # dataclasses.replace (other blocks or parameters) computes its own
    flat: object = field(default=None, init=False, repr=False, compare=False)

    def signal(self, path: tuple, port: str, start=None, stop=None, text="") -> SignalPath:
        """The primitive output behind ``path.port`` (through composites' outputs).

        Raises
        ------
        KeyError
            With a message naming what is missing.
        """
        model, prefix = self, ()
        for i, name in enumerate(path[:-1]):
            if model is None or name not in model.nodes:
                raise KeyError(f"no block {'.'.join(path[:i + 1])!r}")
            model = model.nodes[name].model
            prefix += (name,)
            if model is None:
                raise KeyError(f"{'.'.join(prefix)!r} is a primitive, not a composite")
        name = path[-1]
        if name not in model.nodes:
            raise KeyError(f"no block {'.'.join(prefix + (name,))!r}")
        node = model.nodes[name]
        if port not in node.outputs:
            raise KeyError(f"block {'.'.join(prefix + (name,))!r} has no output {port!r} "
                           f"(outputs: {', '.join(node.outputs) or 'none'})")
        size = node.outputs[port].size
        start = 0 if start is None else start
        stop = size if stop is None else stop
        if stop > size:
            raise KeyError(f"{text or port}: the port has {size} elements")
        while node.is_composite:
            exposed = node.model.outputs[port]
            prefix += (name,)
            name, port = exposed.node, exposed.node_port
            start, stop = exposed.start + start, exposed.start + stop
            node = node.model.nodes[name]
        return SignalPath(".".join(prefix + (name,)), port, start, stop,
                          text or ".".join(path + (port,)))

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def file(self) -> str:
        return self.spec.file

    def find(self, path: tuple[str, ...]) -> Node:
        """The node at `path` (``("manipulator", "arm")``)."""
        model, node = self, None
        for i, name in enumerate(path):
            if model is None or name not in model.nodes:
                raise KeyError(".".join(path[:i + 1]))
            node = model.nodes[name]
            model = node.model
        return node

    def leaves(self, prefix: tuple = ()):
        """``(path, Block)`` of every primitive, depth first in file order."""
        for name, node in self.nodes.items():
            if node.is_composite:
                yield from node.model.leaves(prefix + (name,))
            else:
                yield prefix + (name,), node.block
