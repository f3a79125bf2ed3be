"""A diagram's run settings: solver, stop condition, logged signals and flags,
evaluated and checked at load so that ``beltsync check`` refuses what a run would.
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.diagram.limits import MAX_STEPS, SEED_LIMIT, over
from beltsync.diagram.tree import Subsystem, SignalPath, Solver, Stop
from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.spec import PortRef
from beltsync.errors import BeltsyncError, DiagramError, brief
from beltsync.numerics import get_solver

__all__ = ["resolve_run_settings", "check_seed", "steps_of", "number_field", "STEP_TOLERANCE"]

#: A sample time is a whole number of steps if it is within this fraction of one
#: (relative): the rule of the simulator's layout, so that check and simulate agree.
STEP_TOLERANCE = 1e-9


def number_field(raw, scope, file, line, field_name, *, positive=False, nonnegative=False):
    """`raw` evaluated as one real, finite number (not a boolean), checked."""
    value = evaluate_raw(raw, scope, file=file, line=line, field=field_name, words=False)
    if (isinstance(value, (str, bool, np.bool_, complex)) or getattr(value, "ndim", 0) != 0
            or np.iscomplexobj(value)):
        raise DiagramError(f"expected a number, got {brief(raw)}", file=file, line=line,
                           field=field_name)
    value = float(value)
    if not math.isfinite(value):
        raise DiagramError(f"expected a finite number, got {brief(raw)}", file=file,
                           line=line, field=field_name)
    if positive and value <= 0:
        raise DiagramError(f"must be positive, got {brief(raw)}", file=file, line=line,
                           field=field_name)
    if nonnegative and value < 0:
        raise DiagramError(f"must be non-negative, got {brief(raw)}", file=file, line=line,
                           field=field_name)
    return value


def check_seed(value, *, file: str, line: int | None, field: str):
    """`value` (an evaluated seed) as a float holding a whole number in
    ``[0, SEED_LIMIT)``; DiagramError otherwise."""
    if (isinstance(value, (str, bool, np.bool_, complex)) or getattr(value, "ndim", 0) != 0
            or np.iscomplexobj(value)):
        raise DiagramError(f"expected a whole number 0 <= seed < 2**53, got "
                           f"{brief(value)}", file=file, line=line, field=field)
    number = float(value)
    if not math.isfinite(number) or number != math.floor(number) or number < 0:
        raise DiagramError(f"expected a whole number 0 <= seed < 2**53, got {number:g}",
                           file=file, line=line, field=field)
    if number >= SEED_LIMIT:
        raise over("seed", number, SEED_LIMIT, file=file, line=line, field=field)
    return number


def steps_of(stop_time: float, step: float) -> float:
    """The number of steps of a run, ``stop_time / step`` (a float: may be huge)."""
    return stop_time / step


def _signal_path(model: Subsystem, ref: PortRef, field_name: str) -> SignalPath:
    try:
        return model.signal(ref.path, ref.port, ref.start, ref.stop, str(ref))
    except KeyError as error:
        raise DiagramError(f"{ref}: {error.args[0]}", file=model.file, line=ref.line,
                           field=field_name) from None


def resolve_run_settings(model: Subsystem) -> None:
    """Evaluate and check the diagram's solver, stop condition and logged signals."""
    spec, scope, file = model.spec, model.params, model.file
    solver_spec = spec.solver
    lines = solver_spec.lines
    try:
        method, _ = get_solver(solver_spec.method)
    except BeltsyncError as error:
        raise DiagramError(error.message, file=file, line=lines.get("method"),
                           field="solver.method") from None
    step = number_field(solver_spec.step, scope, file, lines.get("step"), "solver.step",
                   positive=True)
    stop_time = number_field(solver_spec.stop_time, scope, file, lines.get("stop_time"),
                        "solver.stop_time", positive=True)
    rtol = number_field(solver_spec.rtol, scope, file, lines.get("rtol"), "solver.rtol",
                   positive=True)
    atol = number_field(solver_spec.atol, scope, file, lines.get("atol"), "solver.atol",
                   positive=True)
    if steps_of(stop_time, step) > MAX_STEPS:
        raise DiagramError(f"a run of {stop_time:g} s in steps of {step:g} s takes "
                           f"{steps_of(stop_time, step):.3g} steps, over the limit of "
                           f"{MAX_STEPS:.0e}", file=file, line=lines.get("stop_time")
                           or lines.get("step"), field="solver.stop_time")
    zero_crossing = _on_off(solver_spec.zero_crossing, file, lines.get("zero_crossing"),
                            "solver.zero_crossing")
    model.solver = Solver(method, step, stop_time, rtol, atol, zero_crossing)
    _check_sample_times(model, step, lines.get("step"))
    if spec.stop is not None:
        stop = spec.stop
        signal = _signal_path(model, stop.signal, "stop.signal")
        if signal.size != 1:
            raise DiagramError(f"{stop.signal}: the stop condition watches one element; "
                               f"this signal has {signal.size} (select one, as "
                               f"{stop.signal}[0])", file=file, line=stop.signal.line,
                               field="stop.signal")
        threshold = number_field(getattr(stop, "threshold"), scope, file,
                            stop.lines.get(stop.direction), f"stop.{stop.direction}")
        after = number_field(stop.after, scope, file, stop.lines.get("after"), "stop.after",
                        nonnegative=True)
        model.stop = Stop(signal, threshold, stop.direction, after)
    for label, ref in spec.log.items():
        model.log[label] = _signal_path(model, ref, f"log.{label}")
    flags = []
    for i, ref in enumerate(spec.fail_on):
        signal = _signal_path(model, ref, f"fail_on[{i}]")
        if signal.size != 1:
            raise DiagramError(f"{ref}: a flag is one element; this signal has "
                               f"{signal.size} (list each element, as {ref}[0])",
                               file=file, line=ref.line, field=f"fail_on[{i}]")
        flags.append(signal)
    model.fail_on = tuple(flags)


def _on_off(raw, file, line, field_name) -> bool:
    """``on``/``off`` (YAML may read them, and ``true``/``false``, as booleans)."""
    if isinstance(raw, (bool, np.bool_)):
        return bool(raw)
    if isinstance(raw, str) and raw.strip().lower() in ("on", "off"):
        return raw.strip().lower() == "on"
    raise DiagramError(f"expected on or off, got {brief(raw)}", file=file, line=line,
                       field=field_name)


def _whole_steps(value: float, step: float, *, at_least_one: bool) -> bool:
    """Whether `value` (s) is a whole number of steps (within STEP_TOLERANCE); zero
    counts unless `at_least_one`."""
    if value == 0.0:
        return not at_least_one
    steps = value / step
    whole = round(steps)
    return whole >= 1 and math.isclose(steps, whole, rel_tol=STEP_TOLERANCE, abs_tol=0.0)


def _written(raw) -> str:
    """``"EXPRESSION = "`` for a parameter written as an expression, else ``""``."""
    if not isinstance(raw, str):
        return ""
    try:
        float(raw)
        return ""
    except ValueError:
        return f"{raw.strip()} = "


def _check_sample_times(model: Subsystem, step: float, step_line: int | None) -> None:
    """Every block with held states samples at a whole number (>= 1) of steps, its
    first hit (the offset) at a whole number (>= 0) of them; -1 (inherited) and inf
    (constant) sample times take no grid of their own."""
    where = f"solver.step, line {step_line}" if step_line else "solver.step"
    for path, block in model.leaves():
        period = block.sample_period
        if block.n_held == 0 or period == 0.0 or period == -1.0 or math.isinf(period):
            continue
        offset = block.sample_offset
        if _whole_steps(period, step, at_least_one=True) and _whole_steps(
                offset, step, at_least_one=False):
            continue
        node = model.find(path)
        names = {par.name for par in block.type.params}
        key = block.type.sample_time if block.type.sample_time in names else "sample_time"
        if _whole_steps(period, step, at_least_one=True):
            what = f"offset {offset:g} s"
            if "offset" in names and float(getattr(block.params, "offset", 0.0)) != 0.0:
                key = "offset"
        else:
            what = f"{_written(node.spec.params.get(key))}{period:g} s"
        message = (f"{what} is not a whole number of solver steps of {step:g} s "
                   f"({where}); a sample time and its offset must be multiples of the "
                   "step")
        raise DiagramError(message, file=node.file,
                           line=node.spec.param_lines.get(key, node.spec.line),
                           field=f"blocks.{'.'.join(path)}.{key}")
