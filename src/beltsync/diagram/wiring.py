"""Wires, exposed inputs and outputs of one model level, checked element by element:
ports exist and point the right way, sizes agree, each input element is driven exactly
once; and which exposed inputs feed each exposed output straight through.
"""

from __future__ import annotations

import difflib

from beltsync.diagram.tree import Connection, ExposedInput, ExposedOutput, Subsystem, Port
from beltsync.diagram.spec import PortRef
from beltsync.errors import DiagramError

__all__ = ["resolve_wires", "resolve_inputs", "resolve_outputs", "check_coverage"]


def _port(model: Subsystem, ref: PortRef, direction: str, field_name: str) -> tuple:
    """``(node, Port, start, stop)`` for `ref`, checked."""
    spec = model.spec
    if ref.block not in model.nodes:
        close = difflib.get_close_matches(ref.block, list(model.nodes), n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise DiagramError(f"{ref}: no block {ref.block!r}{hint}", file=spec.file,
                           line=ref.line, field=field_name)
    node = model.nodes[ref.block]
    ports = node.outputs if direction == "output" else node.inputs
    other = node.inputs if direction == "output" else node.outputs
    if ref.port not in ports:
        if ref.port in other:
            what = "an input" if direction == "output" else "an output"
            raise DiagramError(f"{ref}: {ref.port!r} is {what} of {ref.block!r}; expected "
                               f"{'an output' if direction == 'output' else 'an input'} "
                               f"({', '.join(ports) or 'none'})",
                               file=spec.file, line=ref.line, field=field_name)
        close = difflib.get_close_matches(ref.port, list(ports), n=1, cutoff=0.5)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise DiagramError(f"{ref}: block {ref.block!r} ({node.type_name}) has no {direction} "
                           f"{ref.port!r}{hint} ({direction}s: {', '.join(ports) or 'none'})",
                           file=spec.file, line=ref.line, field=field_name)
    port = ports[ref.port]
    start = 0 if ref.start is None else ref.start
    stop = port.size if ref.stop is None else ref.stop
    if stop > port.size:
        raise DiagramError(f"{ref}: {ref.block}.{ref.port} has {port.size} element"
                           f"{'s' if port.size != 1 else ''} (indices 0 to {port.size - 1})",
                           file=spec.file, line=ref.line, field=field_name)
    return node, port, start, stop


def resolve_wires(model: Subsystem) -> None:
    for i, wire in enumerate(model.spec.wires):
        where = f"wires[{i}]"
        src, src_port, s0, s1 = _port(model, wire.source, "output", where)
        dst, dst_port, t0, t1 = _port(model, wire.target, "input", where)
        if s1 - s0 != t1 - t0:
            raise DiagramError(f"{wire.source} -> {wire.target}: sizes differ ({s1 - s0} "
                               f"element{'s' if s1 - s0 != 1 else ''} to {t1 - t0})",
                               file=model.file, line=wire.line, field=where)
        model.connections.append(Connection(src.name, src_port.name, s0, s1, dst.name,
                                            dst_port.name, t0, t1, wire.line,
                                            src_port.size, dst_port.size))


def resolve_inputs(model: Subsystem) -> None:
    for name, refs in model.spec.inputs.items():
        targets, size, unit = [], None, "-"
        for ref in refs:
            node, port, start, stop = _port(model, ref, "input", f"inputs.{name}")
            if size is not None and stop - start != size:
                raise DiagramError(f"input {name!r} feeds ports of different sizes "
                                   f"({size} and {stop - start})", file=model.file,
                                   line=ref.line, field=f"inputs.{name}")
            size, unit = stop - start, port.unit
            targets.append((node.name, port.name, start, stop))
        model.inputs[name] = ExposedInput(Port(name, size, unit), targets, refs[0].line)


def resolve_outputs(model: Subsystem) -> None:
    for name, ref in model.spec.outputs.items():
        node, port, start, stop = _port(model, ref, "output", f"outputs.{name}")
        model.outputs[name] = ExposedOutput(Port(name, stop - start, port.unit,
                                                 port.description),
                                            node.name, port.name, start, stop, ref.line)
    feedthrough = _composite_feedthrough(model)
    for name, exposed in model.outputs.items():
        exposed.port = Port(name, exposed.port.size, exposed.port.unit,
                            exposed.port.description, frozenset(feedthrough[name]))


def _composite_feedthrough(model: Subsystem) -> dict:
    """For each exposed output, the exposed inputs with a direct path to it."""
    drivers: dict = {}
    for c in model.connections:
        drivers.setdefault((c.target, c.target_port), set()).add((c.source, c.source_port))
    fed_by_input: dict = {}
    for name, exposed in model.inputs.items():
        for node, port, _, _ in exposed.targets:
            fed_by_input.setdefault((node, port), set()).add(name)
    out = {}
    for name, exposed in model.outputs.items():
        found, seen = set(), set()
        stack = [(exposed.node, exposed.node_port)]
        while stack:
            node_name, out_port = stack.pop()
            if (node_name, out_port) in seen:
                continue
            seen.add((node_name, out_port))
            node = model.nodes[node_name]
            for in_port in node.outputs[out_port].feedthrough:
                found |= fed_by_input.get((node_name, in_port), set())
                stack.extend(drivers.get((node_name, in_port), ()))
        out[name] = found
    return out


def check_coverage(model: Subsystem) -> None:
    driven: dict = {}
    for c in model.connections:
        for k in range(c.target_start, c.target_stop):
            driven.setdefault((c.target, c.target_port, k), []).append(
                (c.line, f"{c.source}.{c.source_port}"))
    for name, exposed in model.inputs.items():
        for node, port, start, stop in exposed.targets:
            for k in range(start, stop):
                driven.setdefault((node, port, k), []).append((exposed.line,
                                                               f"input {name!r}"))
    for node in model.nodes.values():
        for port in node.inputs.values():
            for k in range(port.size):
                label = f"{node.name}.{port.name}" + (f"[{k}]" if port.size > 1 else "")
                sources = driven.get((node.name, port.name, k), [])
                if len(sources) > 1:
                    (line1, src1), (line2, src2) = sources[0], sources[1]
                    raise DiagramError(f"{label} is wired twice: from {src1} (line {line1}) "
                                       f"and from {src2}", file=model.file, line=line2,
                                       field="wires")
                if not sources:
                    raise DiagramError(f"{label} is not wired (every input needs a source; "
                                       f"expose it under 'inputs:' or wire it)",
                                       file=model.file, line=node.spec.line,
                                       field=f"blocks.{node.name}")
