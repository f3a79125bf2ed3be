"""Enabled and triggered subsystems: a composite with ``enable:`` and/or ``trigger:``.

Its primitive blocks are wrapped (:func:`beltsync.primitives.conditional.gated`) and
given the composite's ``enable`` and ``trigger`` inputs (one element each), which the
composite exposes as ports of its own; everything downstream (flattening, the
python-control systems, every engine) sees ordinary blocks and wires.
"""

from __future__ import annotations

from beltsync.diagram.tree import ExposedInput, Subsystem, Node, Port
from beltsync.diagram.spec import ModelSpec
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.primitives.conditional import GATE_PORTS, gated

__all__ = ["gate_nodes", "expose_gates"]


def gate_nodes(spec: ModelSpec, nodes: dict) -> dict:
    """`nodes` of the conditional composite `spec` with every primitive wrapped.

    Raises
    ------
    DiagramError
        For a composite inside it (not supported), or a block the wrapper refuses.
    """
    enable, trigger = spec.conditions.get("enable"), spec.conditions.get("trigger")
    taken = set(spec.inputs) & {name for name in GATE_PORTS if spec.conditions.get(name)}
    if taken:
        name = sorted(taken)[0]
        raise DiagramError(f"input {name!r} is the port '{name}:' declares; give this "
                           "input another name", file=spec.file,
                           line=spec.conditions[name]["line"], field=f"inputs.{name}")
    out = {}
    for name, node in nodes.items():
        where = f"blocks.{name}"
        if node.is_composite:
            raise DiagramError("an enabled or triggered subsystem holds primitive blocks "
                               f"only; {name!r} is a composite ({node.type_name})",
                               file=spec.file, line=node.spec.line, field=where)
        try:
            block = gated(node.block, enable is not None, trigger is not None,
                          states=(enable or {}).get("states", "held"),
                          outputs=(enable or {}).get("outputs", "held"),
                          edge=(trigger or {}).get("edge", "rising"))
        except BeltsyncError as error:
            raise DiagramError(error.message, file=spec.file, line=node.spec.line,
                               field=where) from None
        inputs = {s.name: Port(s.name, s.size, s.unit, s.description)
                  for s in block.inputs}
        out[name] = Node(node.name, node.spec, node.file, inputs, node.outputs,
                         block=block)
    return out


def expose_gates(model: Subsystem) -> None:
    """Add the composite's ``enable`` and ``trigger`` inputs (one element), each
    feeding that port of every block inside."""
    for name in GATE_PORTS:
        settings = model.spec.conditions.get(name)
        if settings is None:
            continue
        targets = [(node, name, 0, 1) for node in model.nodes]
        description = ("the subsystem runs while > 0" if name == "enable" else
                       f"the subsystem runs once per {settings['edge']} edge")
        model.inputs[name] = ExposedInput(Port(name, 1, "-", description), targets,
                                          settings["line"])
