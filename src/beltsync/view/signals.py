"""What each drawn wire carries: the primitive outputs behind it, their size, unit and
sample time, and where a run logged them.

A wire of the drawing starts at a block's output port or, inside a frame, at the
frame's input port. Either way its signal is, element by element, some primitive
block's output (a composite's output is its inside's; a composite's input is whatever
drives it in the level above) or one of the diagram's own inputs. A wire's signal is
*logged* when every one of its elements is an element of a signal the diagram's
``log:`` names; only those can be plotted (a run keeps nothing else).
"""

from __future__ import annotations

from dataclasses import dataclass

from beltsync.diagram.tree import Subsystem, SignalPath, signal_spec

__all__ = ["Piece", "WireSignal", "wire_signal", "composite_paths", "node_at"]


@dataclass(frozen=True)
class Piece:
    """Elements ``[start, stop)`` of a primitive's output (`leaf` its dotted path), or
    of a diagram input (`leaf` ``""``, `port` the input's name)."""

    leaf: str
    port: str
    start: int
    stop: int
    size: int            # elements of the whole port
    unit: str
    sample_time: float | None     # s; None: continuous (or a diagram input); -1
    #                               inherited, inf constant (Simulink's sample times)
    sample_offset: float = 0.0    # s, the first hit

    @property
    def text(self) -> str:
        name = signal_spec(self.port, self.size, self.start, self.stop)
        return f"{self.leaf}.{name}" if self.leaf else f"input {name}"


@dataclass(frozen=True)
class WireSignal:
    """A wire's signal: its pieces in element order, and the logged columns of each
    element (``(label, column)``; None where an element is not logged)."""

    key: str                    # the signal's name: its pieces' texts, joined
    pieces: tuple
    columns: tuple

    @property
    def size(self) -> int:
        return sum(p.stop - p.start for p in self.pieces)

    @property
    def logged(self) -> bool:
        return all(c is not None for c in self.columns)

    @property
    def units(self) -> list:
        return sorted({p.unit for p in self.pieces})

    @property
    def sample_times(self) -> list:
        """The pieces' distinct (sample time, offset), continuous (None) first."""
        return sorted({(p.sample_time, p.sample_offset) for p in self.pieces},
                      key=lambda s: (-2.0, 0.0) if s[0] is None else s)


def node_at(model: Subsystem, path: str):
    """The node at dotted `path` of `model` (KeyError naming the missing part)."""
    parts = path.split(".")
    node = None
    for i, name in enumerate(parts):
        if model is None or name not in model.nodes:
            raise KeyError(f"no block {'.'.join(parts[:i + 1])!r}")
        node = model.nodes[name]
        model = node.model
    return node


def _model_at(model: Subsystem, path: str) -> Subsystem:
    return model if not path else node_at(model, path).model


def composite_paths(model: Subsystem, prefix: str = "") -> list:
    """Dotted paths of every composite in `model`, each before those inside it."""
    out = []
    for name, node in model.nodes.items():
        if node.is_composite:
            path = prefix + name
            out.append(path)
            out += composite_paths(node.model, path + ".")
    return out


def _leaf_piece(root: Subsystem, path: SignalPath) -> Piece:
    node = node_at(root, path.leaf)
    port = node.outputs[path.port]
    block = node.block
    sampled = block is not None and block.n_held and block.sample_period != 0.0
    return Piece(path.leaf, path.port, path.start, path.stop, port.size, port.unit,
                 block.sample_period if sampled else None,
                 block.sample_offset if sampled else 0.0)


def _input_pieces(root: Subsystem, path: str, port: str) -> list:
    """The pieces driving input `port` of the composite at dotted `path` (``""``: the
    diagram, whose inputs drive themselves), in element order."""
    if not path:
        exposed = root.inputs[port]
        return [Piece("", port, 0, exposed.port.size, exposed.port.size,
                      exposed.port.unit, None)]
    parent_path, _, name = path.rpartition(".")
    parent = _model_at(root, parent_path)
    prefix = parent_path + "." if parent_path else ""
    drivers = []                      # (target start, pieces)
    for c in parent.connections:
        if c.target == name and c.target_port == port:
            leaf = root.signal(tuple((prefix + c.source).split(".")), c.source_port,
                               c.source_start, c.source_stop)
            drivers.append((c.target_start, [_leaf_piece(root, leaf)]))
    for input_name, exposed in parent.inputs.items():
        for node, node_port, start, _ in exposed.targets:
            if node == name and node_port == port:
                drivers.append((start, _input_pieces(root, parent_path, input_name)))
    drivers.sort(key=lambda d: d[0])
    return [p for _, pieces in drivers for p in pieces]


def _columns(root: Subsystem, pieces: list) -> tuple:
    """Per element of `pieces`, the logged ``(label, column)`` holding it, or None."""
    out = []
    for p in pieces:
        for k in range(p.start, p.stop):
            found = None
            for label, logged in root.log.items():
                if p.leaf and logged.leaf == p.leaf and logged.port == p.port and \
                        logged.start <= k < logged.stop:
                    found = (label, k - logged.start)
                    break
            out.append(found)
    return tuple(out)


def wire_signal(root: Subsystem, wire: dict) -> WireSignal:
    """The signal a wire of :func:`~beltsync.diagram.drawing.scene.scene` ``(root,
    ...)`` carries.

    Parameters
    ----------
    root : beltsync.diagram.tree.Subsystem
        The diagram the scene was drawn from.
    wire : dict
        One of the scene's ``wires``.
    """
    box, port = wire["source"]
    start, stop = wire["elements"]
    if box == wire["level"]:                      # a frame's input port
        pieces = _input_pieces(root, box, port)
    else:
        leaf = root.signal(tuple(box.split(".")), port, start, stop)
        pieces = [_leaf_piece(root, leaf)]
    key = " + ".join(p.text for p in pieces)
    return WireSignal(key, tuple(pieces), _columns(root, pieces))
