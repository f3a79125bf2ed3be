"""The nonlinear overlay of a step analysis (``beltsync step``): which output answers the
inputs, and the diagram's runs from rest with each input element stepped in turn.

Nothing here needs python-control, so that the runs can start before the linear
analysis has imported it: :class:`StepRuns` runs them in a second process (forked) while
this one imports python-control and linearizes, on a machine with a core to spare
(:func:`_spare_core`), and otherwise here when they are asked for. The runs are the same either way (the same
function on the same model: the same numbers to the last digit);
:func:`beltsync.analysis.linear.nonlinear_steps` scales them.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import sys

import numpy as np

from beltsync.diagram.tree import Subsystem, signal_spec
from beltsync.errors import BeltsyncError

__all__ = ["AnalysisError", "input_labels", "tracking_output", "step_runs", "StepRuns"]


class AnalysisError(BeltsyncError):
    """The diagram cannot be analysed as asked (no inputs, no equilibrium, ...)."""


def input_labels(model: Subsystem) -> list[str]:
    """Labels of the diagram's input elements (``theta_dot_cmd[0]``, ...), in order."""
    return [signal_spec(name, p.port.size, k, k + 1)
            for name, p in model.inputs.items() for k in range(p.port.size)]


def tracking_output(model: Subsystem, output: str | None = None) -> str:
    """The diagram output whose elements answer the inputs one to one.

    Parameters
    ----------
    model : Subsystem
        A resolved diagram with ``inputs:`` and ``outputs:``.
    output : str, optional
        An output port name; default: the first output with as many elements as the
        diagram has input elements (``theta_dot`` for the joint-speed loop).

    Raises
    ------
    AnalysisError
        If the diagram has no inputs or outputs, `output` is not one of them, or its
        size differs from the number of input elements.
    """
    where = model.file
    n_inputs = len(input_labels(model))
    if n_inputs == 0 or not model.outputs:
        raise AnalysisError("a step analysis needs the diagram's inputs: and outputs: "
                            f"(this one has {n_inputs} input elements and "
                            f"{len(model.outputs)} outputs)", file=where, field="inputs")
    if output is None:
        for name, exposed in model.outputs.items():
            if exposed.port.size == n_inputs:
                return name
        raise AnalysisError(f"no output has {n_inputs} elements to pair with the inputs "
                            f"(outputs: {', '.join(model.outputs)})", file=where,
                            field="outputs")
    if output not in model.outputs:
        raise AnalysisError(f"--output {output!r}: no such output (outputs: "
                            f"{', '.join(model.outputs)})", file=where, field="outputs")
    size = model.outputs[output].port.size
    if size != n_inputs:
        raise AnalysisError(f"--output {output!r} has {size} elements, the inputs "
                            f"{n_inputs}", file=where, field="outputs")
    return output


def _with_logged(model: Subsystem, output: str) -> Subsystem:
    """`model` logging its `output` port under the label ``output`` (a shallow copy)."""
    exposed = model.outputs[output]
    path = model.signal((exposed.node,), exposed.node_port, exposed.start, exposed.stop,
                        text=output)
    return dataclasses.replace(model, log={output: path})


def step_runs(model: Subsystem, output: str, step_size: float, stop_time: float,
              engine: str = "python") -> list[tuple]:
    """The diagram's runs with each input element in turn stepped from zero to
    `step_size` at t = 0 (the others zero), from its initial state, with its solver,
    logging `output`.

    Returns
    -------
    list of (time, values, stop_reason, message)
        Per input element: the times (s, shape (n,)), `output` at them (shape (n, ...)),
        how the run ended and its message.
    """
    from beltsync.sim.run import simulate
    logged = _with_logged(model, output)
    n_inputs = len(input_labels(model))
    runs = []
    for j in range(n_inputs):
        u = np.zeros(n_inputs)
        u[j] = step_size
        result = simulate(logged, engine=engine, inputs=u, stop_time=stop_time)
        runs.append((np.asarray(result.time), np.asarray(result[output], dtype=float),
                     result.stop_reason, result.message))
    return runs


def _spare_core() -> bool:
    """Whether a second process can run beside this one: a fork (Linux), more than one
    core this process may use, and one of them idle (the load average of the last
    minute, this process included, below their number less one). On a busy machine
    the second process would only queue behind other work: the runs are then made
    here, one after the other."""
    if sys.platform != "linux" or "fork" not in multiprocessing.get_all_start_methods():
        return False
    cores = len(os.sched_getaffinity(0))
    return cores > 1 and os.getloadavg()[0] <= cores - 1


def _child(connection, model, output, step_size, stop_time, engine) -> None:
    try:
        connection.send(("runs", step_runs(model, output, step_size, stop_time, engine)))
    except BaseException:            # noqa: BLE001 - the parent runs them again itself
        connection.send(("failed", None))
    finally:
        connection.close()


class StepRuns:
    """:func:`step_runs`, started now in a second process where a core is spare and the
    engine is ``python`` (the others may compile or import python-control: they run
    here), collected by :meth:`result`.

    Parameters
    ----------
    model, output, step_size, stop_time, engine
        As :func:`step_runs`.
    """

    def __init__(self, model: Subsystem, output: str, step_size: float, stop_time: float,
                 engine: str = "python"):
        self._arguments = (model, output, step_size, stop_time, engine)
        self._process = self._connection = None
        if engine == "python" and _spare_core():
            sys.stdout.flush()       # nothing buffered is written twice by the child
            sys.stderr.flush()
            context = multiprocessing.get_context("fork")
            self._connection, theirs = context.Pipe(duplex=False)
            self._process = context.Process(target=_child, args=(theirs, *self._arguments),
                                            daemon=True)
            self._process.start()
            theirs.close()

    def result(self) -> list[tuple]:
        """The runs (:func:`step_runs`): the second process's, or run here if there is
        none or it failed."""
        kind, runs = "failed", None
        if self._process is not None:
            try:
                kind, runs = self._connection.recv()
            except (EOFError, OSError):
                pass
            self.close()
        return runs if kind == "runs" else step_runs(*self._arguments)

    def close(self) -> None:
        """Stop the second process if it still runs (the analysis ended early)."""
        if self._process is not None:
            if self._process.is_alive():
                self._process.terminate()
            self._process.join()
            self._connection.close()
            self._process = None
