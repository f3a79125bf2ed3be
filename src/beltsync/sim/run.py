"""Running a diagram: :func:`simulate`, on any engine and solver.

The rules of a step are those of :mod:`beltsync.sim.semantics` (the loop itself is
:mod:`beltsync.sim.steploop`); this module picks the engine, checks the run's settings
and keeps, per model, what is built once however often a model is simulated (Monte
Carlo, the bench): the flat layout, the run's :class:`~beltsync.sim.semantics.Rules`
and the compiled runner per step and solver.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from beltsync.errors import SimulationError
from beltsync.numerics import get_solver, is_fixed_step
from beltsync.sim import auto, python_code, steploop
from beltsync.sim.engines import PythonEngine, quiet
from beltsync.sim.layout import Layout, make_layout
from beltsync.sim.loops import ARITHMETIC_ERRORS, arithmetic_failure, failure_result
from beltsync.sim.results import Run
from beltsync.sim.semantics import Rules, finish, step_count

__all__ = ["simulate", "run_engine", "MAX_STEPS", "run_settings", "input_vector"]

MAX_STEPS = 10 ** 8   # a longer log would not fit in memory (8 bytes per value and step)


def simulate(model, *, engine: str = "auto", inputs=None,
             solver: str | None = None, step: float | None = None,
             stop_time: float | None = None, progress=None) -> Run:
    """Run `model` (a resolved diagram).

    Parameters
    ----------
    model : beltsync.diagram.tree.Subsystem
        From :func:`beltsync.diagram.resolve.load_model`.
    engine : {"auto", "compiled", "python", "reference"}
        ``auto`` (default): the fast path if this structure is compiled already, else
        whichever of compiling and the python engine is expected to give this run's
        result sooner (:mod:`beltsync.sim.auto`); ``compiled``: the fast path (falls
        back to ``python`` for blocks numba cannot compile); ``python``: the blocks'
        functions, uncompiled; ``reference``: the python-control interconnection.
    inputs : array_like or callable, optional
        The diagram inputs: a vector held for the whole run, or ``u(t)`` (python and
        reference engines). Default zeros.
    solver, step, stop_time : optional
        Override the diagram's solver settings.
    progress : callable, optional
        Called with one line of text for the user when something slow starts: the
        compiled engine compiling a diagram structure it has not seen (once; later
        runs load it from the cache), or ``auto`` running uncompiled instead.

    Returns
    -------
    Run
        Its ``stop_reason`` is one of :data:`beltsync.sim.semantics.STOP_REASONS`.
    """
    settings = model.solver
    method, step, stop_time = run_settings(model, solver, step, stop_time)
    cache = _cache_of(model)
    layout = _cached(cache, ("layout", step), lambda: make_layout(model, step))
    if engine == "auto":
        result = _auto(model, cache, layout, method, step, stop_time, inputs, progress)
        if result is not None:
            return result
        engine = "compiled"
    if engine == "compiled":
        runner = None
        if is_fixed_step(method) and not callable(inputs):
            runner = compiled_runner(model, step, method, progress)
        if runner is not None:
            try:
                return runner.run(method, step, stop_time, input_vector(inputs, layout))
            except Exception:
                # a user's callable (python_function) that fails raises inside the
                # compiled loop, where nothing says which block or when: the same run
                # on the python engine stops there with one line naming both
                if not _calls_python(layout):
                    raise
        engine = "python"
    if engine not in ("python", "reference"):
        raise SimulationError(f"unknown engine {engine!r}; expected auto, compiled, "
                              "python or reference")
    rules = _cached(cache, ("rules", step), lambda: Rules(model, layout))
    if engine == "python":
        chosen = PythonEngine(layout, inputs if callable(inputs) else None)
    else:
        from beltsync.sim.reference import ReferenceEngine   # python-control: only here
        chosen = ReferenceEngine(layout, model, inputs if callable(inputs) else None)
    return run_engine(rules, layout, chosen, method, step, stop_time, inputs,
                      rtol=settings.rtol, atol=settings.atol)


def _auto(model, cache, layout, method, step, stop_time, inputs, progress):
    """``engine="auto"``: the python engine's result if :func:`beltsync.sim.auto.choose`
    picks it and the run stays within its budget, else None (run compiled)."""
    if not is_fixed_step(method) or callable(inputs):
        return None
    key = ("compiled", step, method)
    if cache.get(key) is not None:
        return None
    rules = _cached(cache, ("rules", step), lambda: Rules(model, layout))
    settings = model.solver

    def python_run(end, functions=None):
        return run_engine(rules, layout, PythonEngine(layout), method, step, end, inputs,
                          rtol=settings.rtol, atol=settings.atol, functions=functions)

    if _calls_python(layout):
        # deferred: it imports numba, scipy (heavy)
        from beltsync.sim.compiled import fast_path_refusal
        reason = fast_path_refusal(layout)
        if reason is not None:
            if progress is not None:
                progress(f"running on the python engine: {reason}")
            return python_run(stop_time)

    choice, budget = auto.choose(model, layout, method, step, stop_time,
                                 lambda n: python_run(min(stop_time, n * step)))
    if choice != "python":
        return None
    if progress is not None:
        progress("this diagram structure is not compiled yet: running it on the python "
                 "engine (sooner than a compile of about "
                 f"{auto.compile_estimate(len(layout.flat.leaves)):.0f} s); `beltsync "
                 "compile FILE` compiles it for later runs")
    if budget is None:
        return python_run(stop_time)
    try:
        return python_run(stop_time, lambda functions: auto.budgeted(functions, budget))
    except auto.OverBudget:
        if progress is not None:
            progress(f"the python engine passed {budget:.0f} s: compiling instead")
        return None


def _calls_python(layout) -> bool:
    """Whether a block of `layout` calls a user's Python callables (python_function)."""
    return any(hasattr(leaf.block.type, "fast_path_refusal") for leaf in layout.flat.leaves)


def run_settings(model, solver, step, stop_time) -> tuple:
    """``(method, step, stop_time)`` of a run: the diagram's, or those given; checked."""
    settings = model.solver
    method, _ = get_solver(solver or settings.method)
    step = float(step if step is not None else settings.step)
    stop_time = float(stop_time if stop_time is not None else settings.stop_time)
    if not step > 0 or not math.isfinite(step):
        raise SimulationError(f"the step must be positive, got {step!r}", file=model.file)
    if not stop_time > 0 or not math.isfinite(stop_time):
        raise SimulationError(f"the stop time must be positive, got {stop_time!r}",
                              file=model.file)
    if stop_time / step > MAX_STEPS:
        raise SimulationError(f"a run of {stop_time:g} s in steps of {step:g} s would take "
                              f"{stop_time / step:.3g} steps; at most {MAX_STEPS:.0e} are "
                              "allowed (the log keeps every step)", file=model.file)
    return method, step, stop_time


def compiled_runner(model, step: float, method: str, progress=None):
    """The compiled runner of `model` for fixed steps of `step` s of `method`
    (:func:`beltsync.sim.compiled.compiled_engine`), made once per model, or None if
    the model cannot be compiled."""
    # deferred: it imports numba, scipy (heavy)
    from beltsync.sim.compiled import compiled_engine
    cache = _cache_of(model)
    layout = _cached(cache, ("layout", step), lambda: make_layout(model, step))
    return _cached(cache, ("compiled", step, method),
                   lambda: compiled_engine(model, layout, method, notify=progress))


# Per model (by identity), what simulate built for it; an entry goes with its model.
_CACHES: dict = {}


def _cache_of(model) -> dict:
    """The cache of `model`: a dict that lives as long as the model does.

    Keyed by identity (a model is a mutable dataclass, not hashable) and released by a
    ``weakref.finalize`` when the model is collected; nothing in it refers back to the
    model, so the model stays collectable. A model is not changed after
    :func:`beltsync.diagram.resolve.load_model` (a copy or ``dataclasses.replace`` is a
    new model, with a cache of its own)."""
    key = id(model)
    entry = _CACHES.get(key)
    if entry is not None and entry[0]() is model:
        return entry[1]
    cache: dict = {}
    _CACHES[key] = (weakref.ref(model), cache)
    weakref.finalize(model, _release, key, cache)
    return cache


def _release(key: int, cache: dict) -> None:
    entry = _CACHES.get(key)
    if entry is not None and entry[1] is cache:
        del _CACHES[key]


def _cached(cache: dict, key, make):
    """``cache[key]``, made by ``make()`` the first time."""
    if key not in cache:
        cache[key] = make()
    return cache[key]


def input_vector(inputs, layout: Layout) -> np.ndarray:
    """The diagram's constant inputs as one flat vector, shape (layout.n_inputs,):
    zeros if `inputs` is None; a SimulationError if the size is not the layout's."""
    n = layout.n_inputs
    if inputs is None:
        return np.zeros(n)
    vector = np.asarray(inputs, dtype=float).reshape(-1)
    if vector.size != n:
        raise SimulationError(f"the diagram has {n} input elements, got {vector.size}")
    return vector


def run_engine(rules: Rules, layout: Layout, engine, method: str, step: float,
               stop_time: float, inputs=None, *, rtol: float = 1e-3,
               atol: float = 1e-6, functions=None) -> Run:
    """Run an uncompiled engine of :mod:`beltsync.sim.engines`: the fixed-step loop of
    :mod:`beltsync.sim.steploop` as Python, or a variable-step run
    (:mod:`beltsync.sim.variable`); `rtol` and `atol` are the variable-step solvers'
    tolerances; `functions`, if given, wraps the loop's functions (fixed step)."""
    if callable(inputs):
        u, u_of = np.zeros(layout.n_inputs), inputs
    else:
        u = input_vector(inputs, layout)
        u_of = lambda t: u  # noqa: E731
    memory = getattr(engine, "loop_memory", None)
    if memory is not None:
        engine.reset_loops()       # a run's loops start from zero, failure-free
    if not is_fixed_step(method):
        from beltsync.sim.variable import run_variable   # scipy.integrate: only here
        return failure_result(run_variable(rules, layout, engine, method, step, stop_time,
                                           u_of, rtol, atol), layout.flat, memory)
    _, tableau = get_solver(method)
    n_last, final_hit = step_count(stop_time, step)
    n_hold = n_last + 1 if final_hit else n_last       # steps whose start is a hit
    arguments = (u, n_last, n_hold, step, stop_time)
    with quiet():
        outcome = None
        # the generated code as Python; not for a user's callables (python_function),
        # whose failure the block objects' path reports at the stage that met it
        if (type(engine) is PythonEngine and engine.inputs is None
                and not _calls_python(layout)):
            outcome = _generated_run(rules, layout, engine, tableau, arguments, functions)
        if outcome is None:
            loop_functions = engine.loop_functions()
            if functions is not None:
                loop_functions = functions(loop_functions)
            loop = steploop.bind(loop_functions, tableau, layout.n_signals)
            outcome = loop(layout.initial_state(), *arguments, (), *rules.loop_arguments())
        return failure_result(finish(rules, layout, engine, tableau, outcome, u_of,
                                     method=method, step=step, stop_time=stop_time),
                              layout.flat, memory)


def _generated_run(rules: Rules, layout: Layout, engine, tableau, arguments: tuple,
                   functions=None):
    """The python engine's fixed-step run on the model's generated code run as Python
    (:mod:`beltsync.sim.python_code`): the outcome of the step loop, or None if a block
    function failed on arithmetic (which the generated code does not catch: the run is
    then made again on the block objects, which give NaN there, and ends the same).

    `arguments` are the step loop's ``(u, n_last, n_hold, step, stop_time)``."""
    loop_functions, n_work = python_code.loop_functions(layout, rules.stop_port)
    if functions is not None:
        loop_functions = functions(loop_functions)
    loop = steploop.bind(loop_functions, tableau, layout.n_signals, n_work)
    params = tuple(leaf.block.params for leaf in layout.flat.leaves)
    if engine.loop_memory is not None:        # the loops' memory, as compiled code has it
        params += (engine.loop_memory,)
    try:
        return loop(layout.initial_state(), *arguments, params, *rules.loop_arguments())
    except ARITHMETIC_ERRORS as error:
        if not arithmetic_failure(error):
            raise
        engine.reset_loops()
        return None
