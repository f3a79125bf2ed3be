"""A diagram's run settings: solver, stop condition, logged signals and flags,
evaluated and checked at load so that ``beltsync check`` refuses what a run would.
"""

from __future__ import annotations

from beltsync.diagram.model import Model, SignalPath, Solver, Stop
from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.spec import PortRef
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.numerics import get_solver

__all__ = ["resolve_run_settings"]


def _number(raw, scope, file, line, field_name, *, positive=False, nonnegative=False):
    value = evaluate_raw(raw, scope, file=file, line=line, field=field_name, words=False)
    if isinstance(value, str) or getattr(value, "ndim", 0) != 0:
        raise DiagramError(f"expected a number, got {raw!r}", file=file, line=line,
                           field=field_name)
    value = float(value)
    if not value == value or value in (float("inf"), float("-inf")):
        raise DiagramError(f"expected a finite number, got {raw!r}", file=file, line=line,
                           field=field_name)
    if positive and value <= 0:
        raise DiagramError(f"must be positive, got {raw!r}", file=file, line=line,
                           field=field_name)
    if nonnegative and value < 0:
        raise DiagramError(f"must be non-negative, got {raw!r}", file=file, line=line,
                           field=field_name)
    return value


def _signal_path(model: Model, ref: PortRef, field_name: str) -> SignalPath:
    try:
        return model.signal(ref.path, ref.port, ref.start, ref.stop, str(ref))
    except KeyError as error:
        raise DiagramError(f"{ref}: {error.args[0]}", file=model.file, line=ref.line,
                           field=field_name) from None


def resolve_run_settings(model: Model) -> None:
    """Evaluate and check the diagram's solver, stop condition and logged signals."""
    spec, scope, file = model.spec, model.params, model.file
    solver_spec = spec.solver
    lines = solver_spec.lines
    try:
        method, _ = get_solver(solver_spec.method)
    except BeltsyncError as error:
        raise DiagramError(error.message, file=file, line=lines.get("method"),
                           field="solver.method") from None
    step = _number(solver_spec.step, scope, file, lines.get("step"), "solver.step",
                   positive=True)
    stop_time = _number(solver_spec.stop_time, scope, file, lines.get("stop_time"),
                        "solver.stop_time", positive=True)
    rtol = _number(solver_spec.rtol, scope, file, lines.get("rtol"), "solver.rtol",
                   positive=True)
    atol = _number(solver_spec.atol, scope, file, lines.get("atol"), "solver.atol",
                   positive=True)
    model.solver = Solver(method, step, stop_time, rtol, atol)
    if spec.stop is not None:
        stop = spec.stop
        signal = _signal_path(model, stop.signal, "stop.signal")
        if signal.size != 1:
            raise DiagramError(f"{stop.signal}: the stop condition watches one element; "
                               f"this signal has {signal.size} (select one, as "
                               f"{stop.signal}[0])", file=file, line=stop.signal.line,
                               field="stop.signal")
        threshold = _number(getattr(stop, "threshold"), scope, file,
                            stop.lines.get(stop.direction), f"stop.{stop.direction}")
        after = _number(stop.after, scope, file, stop.lines.get("after"), "stop.after",
                        nonnegative=True)
        model.stop = Stop(signal, threshold, stop.direction, after)
    for label, ref in spec.log.items():
        model.log[label] = _signal_path(model, ref, f"log.{label}")
    model.fail_on = tuple(_signal_path(model, ref, f"fail_on[{i}]")
                          for i, ref in enumerate(spec.fail_on))
