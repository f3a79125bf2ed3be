"""Running a diagram: Simulink's fixed-step semantics on any engine.

One major step from ``t_n = n * step`` (``n`` an integer counter, never a summed time):

1. at a sample hit of a block with held states (``n`` a multiple of its period in
   steps), its ``hold`` function gives the new held values, from the signals at
   ``t_n``; held values then stay fixed for the whole step;
2. the signals at ``t_n`` are logged; a NaN or Inf, or a raised ``fail_on`` flag, ends
   the run here;
3. the solver takes the step (all stages see the same held values);
4. the stop condition, if any, is evaluated at the step's end; if it holds (and
   ``t >= after``) the crossing is located inside the step on the solver's dense output
   (to 1e-14 s) and the run ends there, with the signals there logged last.

The stop time ends the run with its signals logged; if it is a whole number of steps
it is a step start like any other, so its sample hits are taken first (a shorter run is
then exactly the beginning of a longer one).

Variable-step solvers (``RK45``, ``DOP853``, ``LSODA``) integrate between sample hits
(segments of the greatest common divisor of the sample periods) with scipy and log on
the same grid of ``step`` seconds; non-finite values, flags and the stop condition are
checked on that grid as above, and the condition's crossing is located by scipy.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from beltsync.diagram.model import Model
from beltsync.errors import SimulationError
from beltsync.sim.engines import PythonEngine, ReferenceEngine
from beltsync.sim.layout import Layout, make_layout
from beltsync.sim.results import SimulationResult
from beltsync.sim.solvers import (EVENT_XTOL, dense_output, get_solver, is_fixed_step,
                                  rk_step)

__all__ = ["simulate", "run_engine", "StopRule"]

MAX_STEPS = 10 ** 8   # a longer log would not fit in memory (8 bytes per value and step)


class StopRule:
    """The diagram's stop condition as ``value(y) <= 0`` (holds) with arming time."""

    def __init__(self, model: Model, layout: Layout):
        stop = model.stop
        self.active = stop is not None
        if self.active:
            self.index = int(layout.signal_index(stop.signal)[0])
            self.sign = 1.0 if stop.direction == "below" else -1.0
            self.threshold = stop.threshold
            self.after = stop.after
            self.text = (f"{stop.signal.text} {'<' if stop.direction == 'below' else '>'}"
                         f" {stop.threshold:g}")

    def value(self, y: np.ndarray) -> float:
        """Negative or zero when the condition holds."""
        return self.sign * (y[self.index] - self.threshold)


def simulate(model: Model, *, engine: str = "compiled", inputs=None,
             solver: str | None = None, step: float | None = None,
             stop_time: float | None = None, progress=None) -> SimulationResult:
    """Run `model` (a resolved diagram).

    Parameters
    ----------
    model : Model
        From :func:`beltsync.diagram.resolve.load_model`.
    engine : {"compiled", "python", "reference"}
        ``compiled``: the fast path (falls back to ``python`` for blocks numba cannot
        compile); ``python``: the blocks' functions, uncompiled; ``reference``: the
        python-control interconnection.
    inputs : array_like or callable, optional
        The diagram inputs: a vector held for the whole run, or ``u(t)`` (python and
        reference engines). Default zeros.
    solver, step, stop_time : optional
        Override the diagram's solver settings.
    progress : callable, optional
        Called with one line of text for the user when something slow starts: the
        compiled engine compiling a diagram structure it has not seen (once; later
        runs load it from the cache).

    Returns
    -------
    SimulationResult
    """
    settings = model.solver
    method, _ = get_solver(solver or settings.method)
    step = float(step if step is not None else settings.step)
    stop_time = float(stop_time if stop_time is not None else settings.stop_time)
    if not step > 0 or not math.isfinite(step):
        raise SimulationError(f"the step must be positive, got {step!r}")
    if not stop_time > 0 or not math.isfinite(stop_time):
        raise SimulationError(f"the stop time must be positive, got {stop_time!r}")
    if stop_time / step > MAX_STEPS:
        raise SimulationError(f"a run of {stop_time:g} s in steps of {step:g} s would take "
                              f"{stop_time / step:.3g} steps; at most {MAX_STEPS:.0e} are "
                              "allowed (the log keeps every step)")
    layout = _cached(model, ("layout", step), lambda: make_layout(model, step))
    if engine == "compiled":
        from beltsync.sim.compiled import compiled_engine
        runner = (_cached(model, ("compiled", step, method),
                          lambda: compiled_engine(model, layout, method, notify=progress))
                  if is_fixed_step(method) and not callable(inputs) else None)
        if runner is not None:
            return runner.run(method, step, stop_time, _input_vector(inputs, layout))
        engine = "python"
    if engine == "python":
        chosen = PythonEngine(layout)
    elif engine == "reference":
        chosen = ReferenceEngine(layout, model)
    else:
        raise SimulationError(f"unknown engine {engine!r}; expected compiled, python or "
                              "reference")
    return run_engine(model, layout, chosen, method, step, stop_time, inputs)


#: Attribute of a model's ``__dict__`` under which :func:`_cached` keeps what simulations
#: build from it (interim: the simulator's own caches replace it).
SIMULATION_CACHE = "_simulation_cache"


class _Cache(dict):
    """A model's simulation cache; a pickled or copied model gets an empty one."""

    def __reduce__(self):
        return (_Cache, ())


def _cached(model: Model, key, make):
    """``make()``, kept on `model` under `key`: the flat layout and the compiled runner
    of a model are built once however often it is simulated (Monte Carlo, the bench).
    A model is not changed after :func:`beltsync.diagram.resolve.load_model` (a copy
    or ``dataclasses.replace`` is a new model, with a cache of its own; pickling
    leaves the cache out)."""
    cache = model.__dict__.setdefault(SIMULATION_CACHE, _Cache())
    if key not in cache:
        cache[key] = make()
    return cache[key]


def _input_vector(inputs, layout: Layout) -> np.ndarray:
    n = layout.n_inputs
    if inputs is None:
        return np.zeros(n)
    vector = np.asarray(inputs, dtype=float).reshape(-1)
    if vector.size != n:
        raise SimulationError(f"the diagram has {n} input elements, got {vector.size}")
    return vector


def step_count(stop_time: float, step: float) -> tuple[int, bool]:
    """``(n_last, final_hit)``: the run's last step index ``n_last`` (its time is the
    stop time), and whether the stop time is on the step grid, ``n_last * step`` (to
    1e-9 of a step), so that it is a sample hit like any other step start."""
    ratio = stop_time / step
    n_last = max(1, int(math.ceil(ratio - 1e-9)))
    return n_last, abs(ratio - n_last) <= 1e-9


def run_engine(model: Model, layout: Layout, engine, method: str, step: float,
               stop_time: float, inputs=None) -> SimulationResult:
    """Run with an engine from :mod:`beltsync.sim.engines` (see the module docstring)."""
    u_of = inputs if callable(inputs) else (lambda t, v=_input_vector(inputs, layout): v)
    if not is_fixed_step(method):
        return _run_variable(model, layout, engine, method, step, stop_time, u_of)
    _, tableau = get_solver(method)
    rule = StopRule(model, layout)
    flags = [(int(layout.signal_index(f)[0]), f.text) for f in model.fail_on]
    n_last, final_hit = step_count(stop_time, step)
    n_hold = n_last + 1 if final_hit else n_last   # steps whose start is a sample hit
    x = layout.initial_state()
    times, rows = [], []
    k0 = None
    reason, message, t_end = "stop_time", f"reached the stop time t = {stop_time:.10g} s", stop_time
    fun = lambda t, state: engine.derivatives(t, state, u_of(t))  # noqa: E731
    with np.errstate(all="raise"):
        for n in range(n_last + 1):
            t = min(n * step, stop_time)
            try:
                hits = [h.leaf for h in layout.hits(n)] if n < n_hold else []
                if hits:
                    x = engine.hold(t, x, u_of(t), hits)
                    k0 = None
                y = engine.signals(t, x, u_of(t))
            except (FloatingPointError, ZeroDivisionError, OverflowError) as error:
                reason, t_end = "error", t
                message = f"arithmetic error at t = {t:.10g} s: {error}"
                break
            times.append(t)
            rows.append(y)
            trouble = _trouble(layout, x, y, t)
            if trouble:
                reason, message, t_end = "nonfinite", trouble, t
                break
            raised = [text for index, text in flags if y[index] > 0.5]
            if raised:
                reason, t_end = "flag", t
                message = f"{raised[0]} was raised at t = {t:.10g} s"
                break
            if rule.active and t >= rule.after and rule.value(y) <= 0:
                reason, t_end = "condition", t
                message = f"{rule.text} at t = {t:.10g} s"
                break
            if n == n_last:
                break
            h = min(step, stop_time - t) if n + 1 == n_last else step
            try:
                x_new, stages = rk_step(fun, t, x, h, tableau, k0)
                k0 = stages[-1] if tableau.fsal else None
                if rule.active and t + h >= rule.after:
                    y_new = engine.signals(t + h, x_new, u_of(t + h))
                    if np.all(np.isfinite(y_new)) and rule.value(y_new) <= 0:
                        t_end, x_end, y_end = _locate(rule, engine, tableau, t, x, h,
                                                      stages, x_new, u_of)
                        times.append(t_end)
                        rows.append(y_end)
                        x = x_end
                        reason = "condition"
                        message = f"{rule.text} at t = {t_end:.10g} s"
                        break
            except (FloatingPointError, ZeroDivisionError, OverflowError) as error:
                reason, t_end = "error", t
                message = f"arithmetic error in the step from t = {t:.10g} s: {error}"
                break
            x = x_new
    return _result(model, layout, times, rows, reason, t_end, message, method, step, x,
                   engine.name)


def _trouble(layout: Layout, x: np.ndarray, y: np.ndarray, t: float) -> str:
    """A message naming the block and values if `x` or `y` is not finite, else ''."""
    if np.all(np.isfinite(x)) and np.all(np.isfinite(y)):
        return ""
    for i, leaf in enumerate(layout.flat.leaves):
        xs, ys = x[layout.state_slice(i)], y[layout.output_slice(i)]
        if not np.all(np.isfinite(xs)):
            return (f"non-finite state in block {leaf.path!r} at t = {t:.10g} s: "
                    f"{np.array2string(xs, precision=6)}")
        if not np.all(np.isfinite(ys)):
            inputs = y[layout.gathers[i]]
            return (f"non-finite output of block {leaf.path!r} at t = {t:.10g} s: "
                    f"{np.array2string(ys, precision=6)} (inputs "
                    f"{np.array2string(inputs, precision=6)})")
    return f"non-finite value at t = {t:.10g} s"


def _locate(rule: StopRule, engine, tableau, t, x, h, stages, x_new, u_of):
    """Crossing time of the stop condition inside the step ``[t, t + h]``."""
    f_new = None if tableau.fsal else engine.derivatives(t + h, x_new, u_of(t + h))
    sol = dense_output(tableau, t, x, h, stages, x_new, f_new)
    start = max(t, rule.after)

    def g(time):
        return rule.value(engine.signals(time, sol(time), u_of(time)))

    if start >= t + h or g(start) <= 0:
        time = start if start < t + h else t + h
    else:
        time = brentq(g, start, t + h, xtol=EVENT_XTOL, rtol=4 * np.finfo(float).eps)
    state = x_new if time == t + h else sol(time)
    return time, state, engine.signals(time, state, u_of(time))


def _run_variable(model, layout, engine, method, step, stop_time, u_of):
    """Variable-step run: scipy between sample hits, logged every `step` seconds."""
    rule = StopRule(model, layout)
    periods = [h.period_steps for h in layout.held]
    segment = math.gcd(*periods) if periods else None   # every hit starts a segment
    n_last, final_hit = step_count(stop_time, step)
    x = layout.initial_state()
    times, rows = [], []
    reason, message, t_end = "stop_time", f"reached the stop time t = {stop_time:.10g} s", stop_time
    settings = model.solver
    flags = [(int(layout.signal_index(f)[0]), f.text) for f in model.fail_on]

    def check(t, state, y):
        """(reason, message) if the row at `t` ends the run (as in the fixed-step
        loop: non-finite values, a raised flag), else None."""
        trouble = _trouble(layout, state, y, t)
        if trouble:
            return "nonfinite", trouble
        raised = [text for index, text in flags if y[index] > 0.5]
        if raised:
            return "flag", f"{raised[0]} was raised at t = {t:.10g} s"
        return None

    n = 0
    ended = False
    while n < n_last:
        t0 = n * step
        hits = [h.leaf for h in layout.hits(n)]
        if hits:
            x = engine.hold(t0, x, u_of(t0), hits)
        y0 = engine.signals(t0, x, u_of(t0))
        if times and times[-1] == t0:
            rows[-1] = y0           # the segment's first row shows the new held values
        else:
            times.append(t0)
            rows.append(y0)
        verdict = check(t0, x, y0)
        if verdict is None and rule.active and t0 >= rule.after and rule.value(y0) <= 0:
            verdict = "condition", f"{rule.text} at t = {t0:.10g} s"
        if verdict is not None:
            (reason, message), t_end, ended = verdict, t0, True
            break
        n_next = min(n_last, n + segment) if segment else n_last
        t1 = min(n_next * step, stop_time)
        grid = [min(k * step, stop_time) for k in range(n, n_next + 1)]
        fun = lambda t, state: engine.derivatives(t, state, u_of(t))  # noqa: E731
        events = None
        if rule.active:
            def event(t, state):
                if t < rule.after:
                    return 1.0
                return rule.value(engine.signals(t, state, u_of(t)))
            event.terminal = True
            event.direction = -1
            events = event
        sol = solve_ivp(fun, (t0, t1), x, method=method, t_eval=grid, rtol=settings.rtol,
                        atol=settings.atol, events=events, dense_output=True)
        for k, t in enumerate(sol.t):
            if times and t <= times[-1]:
                continue
            times.append(float(t))
            rows.append(engine.signals(t, sol.y[:, k], u_of(t)))
            verdict = check(float(t), sol.y[:, k], rows[-1])
            if verdict is not None:
                (reason, message), t_end, ended = verdict, float(t), True
                x = sol.y[:, k]
                break
        if ended:
            break
        if sol.status == -1:
            reason, message, t_end = "error", sol.message, float(sol.t[-1] if sol.t.size else t0)
            break
        if sol.status == 1 and sol.t_events[0].size:
            t_hit = float(sol.t_events[0][0])
            x = sol.sol(t_hit)
            times.append(t_hit)
            rows.append(engine.signals(t_hit, x, u_of(t_hit)))
            reason, t_end = "condition", t_hit
            message = f"{rule.text} at t = {t_hit:.10g} s"
            break
        x = sol.y[:, -1]
        n = n_next
    else:
        hits = [h.leaf for h in layout.hits(n_last)] if final_hit else []
        if hits and rows:
            # the stop time is a sample hit: its row shows the new held values
            x = engine.hold(times[-1], x, u_of(times[-1]), hits)
            rows[-1] = engine.signals(times[-1], x, u_of(times[-1]))
            t = times[-1]
            verdict = check(t, x, rows[-1])
            if verdict is None and rule.active and t >= rule.after and rule.value(rows[-1]) <= 0:
                verdict = "condition", f"{rule.text} at t = {t:.10g} s"
            if verdict is not None:
                (reason, message), t_end = verdict, t
    return _result(model, layout, times, rows, reason, t_end, message, method, step, x,
                   engine.name)


def _result(model, layout, times, rows, reason, t_end, message, method, step, x,
            path, columns=None) -> SimulationResult:
    """The result of a run: `rows` are the signal vectors at `times` (a list, or an
    array of shape (n_times, n_columns)); `columns` maps each logged label to its
    columns in `rows` (default: the layout's indices into the full signal vector)."""
    table = np.asarray(rows, dtype=float)
    if table.ndim != 2:                  # an empty list of rows
        table = np.zeros((0, layout.n_signals))
    if columns is None:
        columns = {label: index for label, (index, _) in layout.log.items()}
    signals = {}
    for label, (_, size) in layout.log.items():
        values = table[:, columns[label]]
        signals[label] = values[:, 0] if size == 1 else values
    seed = model.params.get("seed")
    return SimulationResult(np.array(times, dtype=float), signals, reason, float(t_end),
                            message, method, step,
                            int(seed) if isinstance(seed, float) else seed, path,
                            np.asarray(x, dtype=float))
