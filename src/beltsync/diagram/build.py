"""Resolved models as python-control interconnections.

Two shapes of the same model:

- :func:`build_system` nests: each composite becomes a ``control.interconnect`` of its
  blocks, with the composite's port names, used as one subsystem of its parent, as a
  Simulink subsystem. This is the shape for inspection, operating points and
  linearization.
- :func:`build_flat_system` interconnects every primitive at one level (subsystems named
  by their dotted paths with ``/``), so that any signal anywhere can be an output:
  the reference path of the simulator logs signals from it.

Signals keep the diagram's names: ``tau[0]``, ``tau[1]`` for a vector ``tau`` and just
``v`` for a scalar.
"""

from __future__ import annotations

import warnings

import control as ct

from beltsync.diagram.flatten import FlatModel, flatten
from beltsync.diagram.model import Model, signal_spec
from beltsync.primitives.base import signal_labels

__all__ = ["build_system", "build_flat_system", "signal_spec", "build_interconnection"]


def build_system(model: Model, name: str | None = None) -> ct.InterconnectedSystem:
    """The model as nested python-control interconnections.

    Parameters
    ----------
    model : Model
        A resolved diagram or composite.
    name : str, optional
        Name of the system (default: the model's name).

    Returns
    -------
    control.InterconnectedSystem
        Inputs and outputs are the model's ``inputs:`` and ``outputs:``, states are
        named by python-control from the subsystems' names.
    """
    systems = []
    for node_name, node in model.nodes.items():
        if node.is_composite:
            systems.append(build_system(node.model, name=node_name))
        else:
            systems.append(node.block.analysis_system())
    connections = []
    for c in model.connections:
        target = model.nodes[c.target]
        source = model.nodes[c.source]
        connections.append([
            (c.target, signal_spec(c.target_port, target.inputs[c.target_port].size,
                                   c.target_start, c.target_stop)),
            (c.source, signal_spec(c.source_port, source.outputs[c.source_port].size,
                                   c.source_start, c.source_stop)),
        ])
    inplist, input_labels = [], []
    for input_name, exposed in model.inputs.items():
        # One inplist entry per element: python-control reads a list of targets as a
        # single input feeding all of them, so a vector input that fans out to several
        # ports is given element by element.
        for m in range(exposed.port.size):
            targets = []
            for node_name, port, start, stop in exposed.targets:
                size = model.nodes[node_name].inputs[port].size
                targets.append((node_name, signal_spec(port, size, start + m,
                                                       start + m + 1)))
            inplist.append(targets if len(targets) > 1 else targets[0])
        input_labels += signal_labels(input_name, exposed.port.size)
    outlist, output_labels = [], []
    for output_name, exposed in model.outputs.items():
        size = model.nodes[exposed.node].outputs[exposed.node_port].size
        outlist.append((exposed.node, signal_spec(exposed.node_port, size, exposed.start,
                                                  exposed.stop)))
        output_labels += signal_labels(output_name, exposed.port.size)
    return build_interconnection(systems, connections, inplist, outlist, input_labels,
                         output_labels, name or model.name)


def build_flat_system(model: Model, outputs: dict | None = None,
                      flat: FlatModel | None = None,
                      analysis: bool = False) -> ct.InterconnectedSystem:
    """Every primitive of `model` interconnected at one level.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    outputs : dict, optional
        ``{label: (leaf path, port)}``: the signals to make outputs, each labelled
        ``label`` (``label[k]`` for vectors; python-control allows no ``.`` in a label).
        Default: every output of every primitive, labelled ``path/port`` with the
        path's dots as ``/``.
    flat : FlatModel, optional
        The flattened model, if already computed.
    analysis : bool
        Each primitive as a linear analysis sees it (``Block.analysis_system``: a
        transport delay's Pade approximation) rather than as simulated.

    Returns
    -------
    control.InterconnectedSystem
        Inputs: the diagram's inputs. Subsystems are named by their dotted paths with
        ``/`` in place of ``.``.
    """
    flat = flat or flatten(model)
    names = [leaf.path.replace(".", "/") for leaf in flat.leaves]
    systems = [(leaf.block.analysis_system(name) if analysis else leaf.block.system(name))
               for leaf, name in zip(flat.leaves, names)]
    connections, inputs_fed = [], {}
    for i, leaf in enumerate(flat.leaves):
        labels = leaf.block.labels("inputs")
        for k, source in enumerate(flat.sources[i]):
            if source[0] == "out":
                src_leaf = flat.leaves[source[1]]
                connections.append([(names[i], labels[k]),
                                    (names[source[1]],
                                     src_leaf.block.labels("outputs")[source[2]])])
            else:
                _, input_name, m = source
                inputs_fed.setdefault((input_name, m), []).append((names[i], labels[k]))
    inplist, input_labels = flat_inputs(flat, inputs_fed)
    if outputs is None:
        outputs = {f"{leaf.path}/{s.name}".replace(".", "/"): (leaf.path, s.name)
                   for leaf in flat.leaves for s in leaf.block.outputs}
    outlist, output_labels = [], []
    for label, (path, port) in outputs.items():
        i = flat.index(path)
        block = flat.leaves[i].block
        size = block.outputs[[s.name for s in block.outputs].index(port)].size
        outlist.append((names[i], signal_spec(port, size, 0, size)))
        output_labels += signal_labels(label, size)
    return build_interconnection(systems, connections, inplist, outlist, input_labels,
                         output_labels, model.name)


def flat_inputs(flat: FlatModel, fed: dict) -> tuple[list, list]:
    """The ``inplist`` and input labels of a flat interconnection: one entry per element
    of every diagram input (``signal_spec`` names, ``u[0]``), listing the
    ``(subsystem, input label)`` pairs it feeds, from `fed`: ``(input name, element) ->
    [pair, ...]``."""
    inplist, labels = [], []
    for input_name, size in flat.inputs.items():
        for m in range(size):
            targets = fed.get((input_name, m), [])
            inplist.append(targets if len(targets) != 1 else targets[0])
            labels.append(signal_spec(input_name, size, m, m + 1))
    return inplist, labels


def build_interconnection(systems, connections, inplist, outlist, input_labels,
                          output_labels, name):
    """``control.interconnect`` of `systems` as a block diagram wants it: unused outputs
    allowed (no warning), no connections given as none (not python-control's
    single-connection shorthand), empty label lists as python-control's defaults.

    Parameters are those of :func:`control.interconnect` (`connections`, `inplist`,
    `outlist`; `input_labels` and `output_labels` its ``inputs`` and ``outputs``).
    """
    if not input_labels and all(isinstance(s, ct.StateSpace) for s in systems) \
            and any(s.nstates for s in systems):
        # python-control (0.10) makes an interconnection of linear systems a linear one
        # by linearizing it at once, and a StateSpace with states but no inputs fails
        # its shape check (B is (n, 0)): with one subsystem given as a nonlinear
        # system of the same equations the interconnection stays a nonlinear one
        first = next(i for i, s in enumerate(systems) if s.nstates)
        systems = list(systems)
        systems[first] = ct.nlsys(systems[first], name=systems[first].name,
                                  inputs=systems[first].input_labels,
                                  outputs=systems[first].output_labels,
                                  states=systems[first].state_labels)
    with warnings.catch_warnings():
        # python-control warns about outputs of subsystems that nothing reads; in a
        # block diagram that is normal (a logged-only signal, an unused flag).
        warnings.filterwarnings("ignore", message=".*[Uu]nused.*")
        # An empty list would be read by python-control as one empty connection (its
        # single-connection shorthand tests all() of the items); False means "none".
        return ct.interconnect(systems, connections=connections or False, inplist=inplist,
                               outlist=outlist, inputs=input_labels or None,
                               outputs=output_labels or None, name=name,
                               check_unused=False)
