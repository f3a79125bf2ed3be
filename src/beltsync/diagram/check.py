"""The connection table that ``beltsync check`` prints."""

from __future__ import annotations

from beltsync.diagram.flatten import flatten
from beltsync.diagram.loops import LoopGroup
from beltsync.diagram.tree import Subsystem

__all__ = ["connection_table"]


def connection_table(model: Subsystem) -> str:
    """A readable summary of a resolved model: blocks, wires (per level), inputs,
    outputs, and the flat evaluation order. Also runs the algebraic-loop check."""
    flat = flatten(model)
    lines = [f"{model.spec.kind} {model.name} ({model.file}): "
             f"{len(flat.leaves)} primitive blocks, "
             f"{sum(leaf.block.n_states for leaf in flat.leaves)} states"]
    _level(model, "", lines)
    lines.append("")
    lines.append("evaluation order (outputs, feedthrough respected):")
    for entry in flat.order:
        if isinstance(entry, LoopGroup):
            lines.append(f"  {entry.describe()}, solved (tolerance "
                         f"{entry.tolerance:g}, at most {entry.max_iterations} iterations):")
            lines += [f"    {flat.leaves[i].path}: {', '.join(ports)}"
                      for i, ports in entry.members]
        else:
            i, ports = entry
            lines.append(f"  {flat.leaves[i].path}: {', '.join(ports)}")
    return "\n".join(lines)


def _level(model: Subsystem, prefix: str, lines: list) -> None:
    lines.append("")
    title = prefix.rstrip(".") or model.name
    lines.append(f"[{title}] blocks:")
    for name, node in model.nodes.items():
        kind = "composite" if node.is_composite else "primitive"
        ins = ", ".join(f"{p.name}[{p.size}]" for p in node.inputs.values()) or "-"
        outs = ", ".join(f"{p.name}[{p.size}]" for p in node.outputs.values()) or "-"
        lines.append(f"  {prefix}{name:<20s} {node.type_name} ({kind})  in: {ins}  out: {outs}")
    if model.inputs:
        lines.append(f"[{title}] inputs:")
        for name, exposed in model.inputs.items():
            targets = ", ".join(f"{prefix}{n}.{p}" for n, p, _, _ in exposed.targets)
            lines.append(f"  {name}[{exposed.port.size}] -> {targets}")
    lines.append(f"[{title}] wires:")
    for c in model.connections:
        lines.append(f"  {prefix}{c.text().replace(' -> ', ' -> ' + prefix)}"
                     f"   (line {c.line})")
    if model.outputs:
        lines.append(f"[{title}] outputs:")
        for name, exposed in model.outputs.items():
            lines.append(f"  {name}[{exposed.port.size}] <- {prefix}{exposed.node}."
                         f"{exposed.node_port}")
    for name, node in model.nodes.items():
        if node.is_composite:
            _level(node.model, f"{prefix}{name}.", lines)
