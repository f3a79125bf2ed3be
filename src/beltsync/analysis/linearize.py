"""Operating point and linearization of a diagram, with the diagram's signal names.

The reference path (:func:`beltsync.diagram.build.build_system`, the nested
python-control interconnect) is linearized about an operating point found with
``control.find_operating_point`` from the diagram's initial state with zero inputs.
Which signals are the inputs and outputs is the diagram's declaration (``inputs:``,
``outputs:``); nothing here knows a block type. A block type may give the system a
linear analysis sees in its place (``analysis_matrices``: a transport delay's Pade
approximation; ``Block.analysis_system``), with states of its own.

A diagram that marks algebraic loops (``algebraic_loops:``) is linearized through the
flat interconnection of :mod:`beltsync.sim.loop_systems` instead (each cluster of loop
groups one system running the Newton solve), with the nested system's signal and state
names (:func:`analysis_system`). ``control.linearize`` takes forward differences of
step ``eps = 1e-6`` through the solve; an error ``delta`` of a solved signal becomes an
error of up to ``2 delta / eps`` in the Jacobian, so the solves are tightened to
:data:`LINEARIZATION_TOLERANCE` (``delta <= 1e-15 (1 + |z|)`` over ``|1 - dF/dz|``):
the loop's part of the error is then at most ``2e-9 (1 + |z|)`` (a linear loop is
solved to round-off in one Newton step, ``~1e-16 |z|``, so its part is ``~2e-10``). A
solve that round-off keeps from reaching it is solved to the loop's own tolerance
instead.
"""

from __future__ import annotations

import contextlib

import warnings

import control as ct
import numpy as np

from beltsync.analysis.jacobians import assembled, exact
from beltsync.analysis.overlay import AnalysisError, input_labels, tracking_output
from beltsync.diagram.build import build_system
from beltsync.diagram.model import signal_spec
from beltsync.diagram.flatten import flatten
from beltsync.diagram.loops import MIN_TOLERANCE
from beltsync.diagram.resolve import Model
from beltsync.primitives.base import signal_labels

__all__ = ["AnalysisError", "initial_state", "input_labels", "tracking_output",
           "operating_point", "linearize_model", "drop_unread_states", "channel_system",
           "analysis_system", "LINEARIZATION_TOLERANCE", "output_elements",
           "is_assembled", "refuse_approximations_in_loops"]

#: The tolerance of the algebraic loops' solves during a linearization (the smallest a
#: diagram may ask for; see the module docstring for the error it bounds).
LINEARIZATION_TOLERANCE = MIN_TOLERANCE

# Relative size (of the largest entry of A and C) below which an entry counts as zero
# when deciding that nothing reads a state. The joint angles at rest give exact zeros;
# a term that is really there, even one seen only through forward differences
# (eps = 1e-6), is many orders larger than 1e-9.
_UNREAD_RTOL = 1e-9



# -- operating point and linearization ------------------------------------------------
def analysis_system(model: Model):
    """The system the analyses evaluate: :func:`build_system` (nested), or for a diagram
    that marks algebraic loops the flat interconnection with the loops solved
    (:func:`beltsync.sim.loop_systems.flat_loop_system`, solves to
    :data:`LINEARIZATION_TOLERANCE`), with the nested system's input, output and state
    names, states in the same order (:func:`initial_state`'s).

    Returns
    -------
    control.InterconnectedSystem or control.NonlinearIOSystem
    """
    if not getattr(model, "algebraic_loops", ()):
        return build_system(model)
    from beltsync.sim.loop_systems import flat_loop_system
    flat = flatten(model)
    refuse_approximations_in_loops(model, flat)
    outputs, output_names = output_elements(model, flat)
    # the nested interconnection's names (python-control's "system_state" at every
    # level), written out: python-control cannot build it for a loop of linear blocks
    states = [f"{leaf.path.replace('.', '_')}_{label}" for leaf in flat.leaves
              for label in leaf.block.labels("states")]
    return flat_loop_system(flat, model.name, outputs=outputs, output_labels=output_names,
                            input_labels=input_labels(model), states=states,
                            tolerance=LINEARIZATION_TOLERANCE).system


def refuse_approximations_in_loops(model: Model, flat) -> None:
    """Raise AnalysisError if a diagram with marked algebraic loops has a block that
    a linear analysis sees through an approximation (a transport delay's Pade form):
    the loops' solve evaluates every block as simulated, so the approximation would
    be silently left out."""
    if not flat.loops:
        return
    for leaf in flat.leaves:
        if leaf.block.type.linearization() == "approximation":
            raise AnalysisError(
                f"block {leaf.path!r} ({leaf.block.type.type_name}) is linearized as an "
                "approximation (its Pade form), which a diagram with marked algebraic "
                "loops cannot use: the loops' solve runs the blocks as simulated",
                file=model.file)


def output_elements(model: Model, flat) -> tuple[list, list]:
    """``(leaf, element of its output vector)`` of every element of the diagram's
    outputs, and their labels."""
    outputs, output_names = [], []
    for name, exposed in model.outputs.items():
        signal = model.signal((exposed.node,), exposed.node_port, exposed.start,
                              exposed.stop, name)
        i = flat.index(signal.leaf)
        base = flat.leaves[i].block.output_slice(signal.port).start
        outputs += [(i, base + k) for k in range(signal.start, signal.stop)]
        output_names += signal_labels(name, exposed.port.size)
    return outputs, output_names


def _system(model: Model, system):
    """`system`, or :func:`analysis_system` if none is given or it is the nested
    interconnection of a diagram with marked loops (which cannot evaluate them)."""
    from beltsync.sim.loop_systems import SolvedLoopsSystem
    if system is None or (getattr(model, "algebraic_loops", ())
                          and not isinstance(system, SolvedLoopsSystem)):
        return analysis_system(model)
    return system


def initial_state(model: Model, approximated: bool | None = None) -> np.ndarray:
    """The diagram's initial state in the state order of :func:`analysis_system`.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    approximated : bool, optional
        Whether blocks that a linear analysis sees through an approximation (a
        transport delay's Pade approximation, ``Block.analysis_system``) count with
        its states; by default they do unless the diagram marks algebraic loops (whose
        flat system keeps every block's own states).

    Returns
    -------
    ndarray, shape (n_states,)
        Each block's ``[continuous, held]`` initial values, blocks in file order,
        composites expanded in place (as ``control.interconnect`` orders them).
    """
    if approximated is None:
        approximated = not getattr(model, "algebraic_loops", ())
    parts = []
    for node in model.nodes.values():
        if node.is_composite:
            parts.append(initial_state(node.model, approximated))
        elif approximated:
            parts.append(node.block.analysis_initial_state())
        else:
            parts.append(node.block.initial_state())
    return np.concatenate(parts) if parts else np.zeros(0)


@contextlib.contextmanager
def evaluable(model: Model):
    """python-control's "algebraic loop detected" (its iteration over feedthrough blocks
    starts from zero inputs; a block not finite there, ``1/u`` or ``log u``, leaves a
    NaN that never settles; or a marked algebraic loop whose solve fails, named) as
    one :class:`AnalysisError` line naming the file."""
    try:
        yield
    except RuntimeError as error:
        from beltsync.sim.loop_systems import LoopSolveFailed
        if isinstance(error, LoopSolveFailed):
            raise AnalysisError(f"the linearization cannot evaluate the diagram: {error}",
                                file=model.file) from None
        if "algebraic loop" not in str(error):
            raise
        raise AnalysisError("python-control cannot evaluate this diagram for the "
                            "linearization: its iteration over the feedthrough blocks "
                            "starts from zero inputs, where a block is not finite (or "
                            "the state is not)", file=model.file) from None


def operating_point(model: Model, system=None) -> dict:
    """The equilibrium with zero inputs nearest the diagram's initial state.

    ``control.find_operating_point`` solves ``f(x, 0) = 0`` starting from the initial
    state (inputs held at zero). For the joint-speed loop it confirms the start posture
    at rest: angles ``theta0``, zero speeds, zero error integrals and filter states.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    system : control.InterconnectedSystem, optional
        :func:`analysis_system`, if already built.

    Returns
    -------
    dict
        ``states``, ``inputs``, ``outputs`` (lists of float), ``state_labels``,
        ``input_labels``, ``output_labels``, ``residual`` (max |dx/dt| there, in the
        states' units per second) and ``shift`` (max |x_eq - x_initial|).

    Raises
    ------
    AnalysisError
        If no equilibrium is found.
    """
    system = _system(model, system)
    with evaluable(model):
        return _operating_point(model, system)


def _operating_point(model: Model, system) -> dict:
    x0 = initial_state(model)
    u0 = np.zeros(system.ninputs)
    if system.nstates == 0:
        x_eq, u_eq = x0, u0                     # nothing to solve for
    else:
        with warnings.catch_warnings():         # scipy's root finder's progress notes
            warnings.simplefilter("ignore")
            point = ct.find_operating_point(system, x0, u0, return_result=True)
        if point.states is None or not point.result.success:
            raise AnalysisError(f"no equilibrium with zero inputs near the initial state: "
                                f"{point.result.message}", file=model.file)
        x_eq = np.asarray(point.states, dtype=float)
        u_eq = np.asarray(point.inputs, dtype=float)
    residual = np.asarray(system._rhs(0.0, x_eq, u_eq), dtype=float)
    outputs = np.asarray(system._out(0.0, x_eq, u_eq), dtype=float)
    return {"states": x_eq.tolist(), "inputs": u_eq.tolist(), "outputs": outputs.tolist(),
            "state_labels": list(system.state_labels),
            "input_labels": list(system.input_labels),
            "output_labels": list(system.output_labels),
            "residual": float(np.max(np.abs(residual))) if residual.size else 0.0,
            "shift": float(np.max(np.abs(x_eq - x0))) if x0.size else 0.0}


def linearize_model(model: Model, point: dict | None = None, system=None) -> ct.StateSpace:
    """The diagram linearized about `point`, with the diagram's signal names.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    point : dict, optional
        From :func:`operating_point` (found if not given).
    system : optional
        :func:`analysis_system`, if already built.

    Returns
    -------
    control.StateSpace
        Inputs, outputs and states named as in the interconnect (``theta_dot_cmd[0]``,
        ``theta_dot[0]``, ``arm_theta[0]``).
    """
    system = _system(model, system)
    if system.ninputs == 0 and system.nstates:
        # python-control's StateSpace (0.10) refuses states without inputs (B of
        # shape (n, 0) fails its shape check)
        raise AnalysisError("a linearization needs at least one input (python-control "
                            "cannot hold states without inputs): declare the diagram's "
                            "inputs:", file=model.file, field="inputs")
    point = operating_point(model, system) if point is None else point
    linear = _assembled(model, system, point)
    if linear is None:
        with evaluable(model):
            linear = ct.linearize(system, np.array(point["states"]),
                                  np.array(point["inputs"]), copy_names=True,
                                  name=f"{model.name}_linear")
    if not all(np.isfinite(m).all() for m in (linear.A, linear.B, linear.C, linear.D)):
        raise AnalysisError("the linearization is not finite (a value overflows near the "
                            "operating point)", file=model.file)
    return linear


def _assembled(model: Model, system, point: dict):
    """The linearization from the blocks' own linear models
    (:func:`beltsync.analysis.jacobians.assembled`), named as ``control.linearize``
    names it, or None where a block has none, a loop is marked, or the flat graph
    does not line up with `system`."""
    if getattr(model, "algebraic_loops", ()):
        return None
    flat = flatten(model)
    outputs, _ = output_elements(model, flat)
    if sum(flat.inputs.values()) != system.ninputs or len(outputs) != system.noutputs:
        return None
    with np.errstate(all="ignore"):
        matrices = assembled(flat, point["states"], point["inputs"], outputs)
    if matrices is None or matrices[0].shape[0] != system.nstates:
        return None
    return ct.ss(*matrices, inputs=list(system.input_labels),
                 outputs=list(system.output_labels), states=list(system.state_labels),
                 name=f"{model.name}_linear")


def is_assembled(model: Model) -> bool:
    """Whether :func:`linearize_model` assembles `model`'s linearization from its
    blocks' exact linear models (no marked loop, every block ``linear``,
    ``jacobian``, ``approximation`` or a source:
    :func:`beltsync.analysis.jacobians.exact`) rather than taking differences."""
    if getattr(model, "algebraic_loops", ()):
        return False
    return all(exact(leaf.block) for leaf in flatten(model).leaves)


def drop_unread_states(sys: ct.StateSpace) -> tuple[ct.StateSpace, list[str]]:
    """Remove the states that neither another state nor an output reads.

    Such a state (a joint angle of the arm at rest: only its own derivative, the
    joint speed, involves it) contributes a pole of its own that no input-output map
    sees; removing it is exact. Without it the DC gain and step metrics are defined
    (a pole at zero would make ``-C A^-1 B`` singular). Repeated until none is left.

    Returns
    -------
    reduced : control.StateSpace
    dropped : list of str
        Labels of the removed states.
    """
    A, B, C, D = (np.array(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    labels = list(sys.state_labels)
    dropped = []
    while A.shape[0]:
        scale = max(np.max(np.abs(A)), np.max(np.abs(C)) if C.size else 0.0, 1.0)
        off = np.abs(A - np.diag(np.diag(A)))
        read = (np.max(off, axis=0) > _UNREAD_RTOL * scale)
        if C.size:
            read |= np.max(np.abs(C), axis=0) > _UNREAD_RTOL * scale
        if read.all():
            break
        keep = np.flatnonzero(read)
        dropped += [labels[i] for i in np.flatnonzero(~read)]
        A, B, C = A[np.ix_(keep, keep)], B[keep, :], C[:, keep]
        labels = [labels[i] for i in keep]
    reduced = ct.ss(A, B, C, D, inputs=list(sys.input_labels),
                    outputs=list(sys.output_labels), states=labels or None,
                    name=f"{sys.name}_reduced")
    return reduced, dropped


def channel_system(linear: ct.StateSpace, output: str, size: int
                   ) -> tuple[ct.StateSpace, list[str]]:
    """All inputs to the `size` elements of `output`, states nothing reads removed.

    Returns
    -------
    channels : control.StateSpace
        Square (size x size) when the inputs pair with the output's elements.
    dropped : list of str
        States removed by :func:`drop_unread_states`.
    """
    names = [signal_spec(output, size, k, k + 1) for k in range(size)]
    picked = linear[names, :]
    # indexing renames the states x[i]; keep the interconnect's names
    picked = ct.ss(picked.A, picked.B, picked.C, picked.D, inputs=linear.input_labels,
                   outputs=names, states=linear.state_labels, name=linear.name)
    return drop_unread_states(picked)
