"""The fast path: a diagram's generated module (:mod:`beltsync.sim.codegen`) compiled
with numba, cached on disk, and run.

Nothing in the compiled step loop allocates: the block functions write into slices of
the work vectors (the contract of :mod:`beltsync.primitives.base`), and numba compiles
the calls to plain arithmetic. The block functions are compiled from the very functions
the other engines call: the plain module-level helpers of the primitive modules are
registered with ``numba.extending.register_jitable``, so they stay ordinary Python
functions and are compiled where kernels call them. The loop is the one of
:mod:`beltsync.sim.steploop`; what surrounds it (the stop reason, the crossing inside
a step) is :func:`beltsync.sim.semantics.finish`, as on every engine.

Compiled code is cached on disk (``BELTSYNC_CACHE``, default ``~/.cache/beltsync``): the
generated module is named by the hash of its text (which includes the fingerprint of
every source compiled into it) and numba's ``cache=True`` keeps the machine code, so a
second process does not compile again. A block that numba cannot compile (a user's
block in arbitrary Python) makes :func:`compiled_engine` return None, and the
simulation runs on the uncompiled Python engine instead.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
import uuid
import warnings
from pathlib import Path

import numpy as np

from beltsync.numerics import get_solver
from beltsync.sim.cache import (MODULES, cache_dir, generated_source, in_numba_cache,
                                ready_cache_dir, source_digest)
from beltsync.sim.layout import Layout
from beltsync.sim.loops import failure_result, memory_size
from beltsync.sim.numba_support import FastCall, heal_cache, set_cache_notice, type_key
from beltsync.sim.results import Run
from beltsync.sim.semantics import Rules, finish, step_count
from beltsync.sim.steploop import tableau_arguments

__all__ = ["compiled_engine", "CompiledRunner", "fast_call", "fast_path_refusal"]

_FAILED: set = set()


@contextlib.contextmanager
def _numba_hints_off():
    """numba's performance hints filtered out, inside the block only (a compile)."""
    from numba.core.errors import NumbaPerformanceWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NumbaPerformanceWarning)
        yield


def _load(source: str):
    """The generated module of `source`, written to the cache folder and imported."""
    digest = source_digest(source)
    if digest in MODULES:
        return MODULES[digest]
    folder = ready_cache_dir()
    module = import_source(folder / f"bs_{digest}.py", source,
                           f"beltsync_generated_{digest}")
    MODULES[digest] = module
    return module


def import_source(path: Path, text: str, name: str):
    """The module `name` of source `text`, written to `path` (unless it holds that
    text already: numba's cache beside it stays valid) and imported. The file is
    replaced atomically, so processes sharing the cache folder never read half of it;
    a file there that cannot be read as text is replaced. numba's entries of its
    functions heal (:func:`beltsync.sim.numba_support.heal_cache`)."""
    try:
        current = path.read_text() if path.exists() else None
    except (OSError, UnicodeDecodeError):
        current = None                    # damaged: written again below
    if current != text:
        tmp = path.with_name(f"{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
    except (EOFError, ValueError, ImportError):
        # Python's own compiled copy (__pycache__/*.pyc) damaged: dropped, read again
        Path(importlib.util.cache_from_source(str(path))).unlink(missing_ok=True)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    heal_cache(module)
    return module


def fast_call(module, name: str) -> FastCall:
    """The compiled function `name` of the generated `module`, called without numba's
    per-call dispatch (made once per module and name, kept on the module)."""
    calls = module.__dict__.setdefault("_beltsync_fast", {})
    if name not in calls:
        calls[name] = FastCall(getattr(module, name))
    return calls[name]


def _importable(kind) -> bool:
    """Whether ``module:qualname`` of block type `kind` leads back to it (what the
    generated module's ``kernel_of`` does, in this process or a later one)."""
    module = sys.modules.get(kind.__module__)
    if module is None or "<locals>" in kind.__qualname__:
        return False
    found = module
    for part in kind.__qualname__.split("."):
        found = getattr(found, part, None)
    return found is kind


class _SignalsEngine:
    """Adapter: the compiled ``signals``/``derivatives`` with the engines' call shape."""

    name = "compiled"

    def __init__(self, module, params, key):
        self.params, self.key = params, key
        self._signals = fast_call(module, "signals")
        self._derivatives = fast_call(module, "derivatives")

    def signals(self, t, x, u):
        x, u = _vector(x), _vector(u)
        return self._signals((self.key, type_key(x), type_key(u)), float(t), x, u,
                             self.params)

    def derivatives(self, t, x, u):
        x, u = _vector(x), _vector(u)
        return self._derivatives((self.key, type_key(x), type_key(u)), float(t), x, u,
                                 self.params)


def _vector(a) -> np.ndarray:
    """`a` as a C-contiguous float vector (the type every generated function takes)."""
    return np.ascontiguousarray(a, dtype=float).reshape(-1)


class CompiledRunner:
    """A model's compiled module, ready to run (see :func:`compiled_engine`).

    Holds the model's layout and :class:`~beltsync.sim.semantics.Rules`, not the model
    (a cache keyed by the model holds the runner)."""

    def __init__(self, rules: Rules, layout: Layout, module):
        self.rules, self.layout, self.module = rules, layout, module
        self.params = tuple(leaf.block.params for leaf in layout.flat.leaves)
        # a diagram with algebraic loops: the loop memory (beltsync.sim.loops) is the
        # last element of P, reset at each run's start
        self.loop_memory = (np.zeros(memory_size(layout.flat)) if layout.flat.loops
                            else None)
        if self.loop_memory is not None:
            self.params = self.params + (self.loop_memory,)
        # the loop's run_into called straight (run() would only allocate the log, and
        # compiling it costs a second optimisation of the whole loop)
        self._run = fast_call(module, "run_into")
        self._compiled_keys: set = set()
        # what every run of the model's own parameters needs, made once
        self._key = type_key(self.params)
        self._x0 = layout.initial_state()
        self._x0.setflags(write=False)

    def engine(self, params: tuple | None = None, key=None) -> _SignalsEngine:
        """The compiled signals and derivatives for `params` (default: the model's);
        `key` is their :func:`type_key`, if known."""
        params = self.params if params is None else params
        return _SignalsEngine(self.module, params, ("engine", key or type_key(params)))

    def run(self, method: str, step: float, stop_time: float, inputs: np.ndarray,
            params: tuple | None = None, x0: np.ndarray | None = None
            ) -> Run:
        """Run the fixed-step loop; `params` replaces the blocks' parameter tuples
        (same structure), e.g. another seed, and `x0` the initial state (default: the
        model's)."""
        rules, layout = self.rules, self.layout
        _, tableau = get_solver(method)
        n_last, final_hit = step_count(stop_time, step)
        n_hold = n_last + 1 if final_hit else n_last     # steps whose start is a hit
        params, key, memory, x0, inputs, call_key = self._arguments(params, x0, inputs)
        arguments = (x0, inputs, int(n_last), int(n_hold), float(step), float(stop_time),
                     params, *rules.loop_arguments(), *tableau_arguments(tableau))
        outcome = self._call_run(call_key, arguments)
        return failure_result(finish(rules, layout, self.engine(params, key), tableau,
                                     outcome, lambda _t: inputs, method=method, step=step,
                                     stop_time=stop_time), layout.flat, memory)

    def prime(self, step: float, n_inputs: int, method: str = "ode5") -> None:
        """Compile the step loop (or load it from numba's cache) for the argument types
        of a run of the model's own parameters and initial state, by a run of no step
        of `method` (the signals at ``t = 0`` evaluated, nothing returned; every
        fixed-step method's tableau has the same types, so one compile serves them
        all): a block numba cannot compile fails here. The loop's ``signals`` and ``derivatives`` entry points
        compile only when a run needs them (a crossing inside a step, a message)."""
        params, _, _, x0, inputs, call_key = self._arguments(None, None, np.zeros(n_inputs))
        _, tableau = get_solver(method)
        self._call_run(call_key, (x0, inputs, 0, 1, float(step), float(step), params,
                                  *self.rules.loop_arguments(),
                                  *tableau_arguments(tableau)))

    def _arguments(self, params, x0, inputs):
        """``(params, key, memory, x0, inputs, call_key)`` of a run (see :meth:`run`):
        the loop memory appended to `params` and reset to zero, the vectors made
        C-contiguous floats, and the key of the run loop's compiled signature."""
        layout = self.layout
        memory = self.loop_memory
        if params is None:
            params, key = self.params, self._key
        else:
            if memory is not None and len(params) == len(layout.flat.leaves):
                params = tuple(params) + (memory,)
            elif memory is not None:
                memory = params[-1]
            key = type_key(params)
        if memory is not None:
            memory[:] = 0.0            # a run's loops start from zero, failure-free
        x0 = self._x0 if x0 is None else _vector(x0)
        inputs = _vector(inputs)
        return params, key, memory, x0, inputs, ("run", key, type_key(x0), type_key(inputs))

    def _call_run(self, call_key, arguments):
        """The outcome of :func:`beltsync.sim.steploop.run` for its `arguments` (run by
        ``run_into``, every row logged into arrays made here), compiled for `call_key`
        if new."""
        n_rows = arguments[2] + 1
        arguments = (np.empty(n_rows), np.empty((n_rows, self.rules.log_index.size)),
                     np.empty((2, 0)), True, *arguments)
        if call_key in self._compiled_keys:
            return self._run(call_key, *arguments)
        with _numba_hints_off():             # may compile: numba's hints stay local
            outcome = self._run(call_key, *arguments)
        self._compiled_keys.add(call_key)
        return outcome


def fast_path_refusal(layout: Layout) -> str | None:
    """Why the fast path cannot run a block of `layout` (a block type may say so with
    ``fast_path_refusal(p)``, as python_function does for a callable numba cannot
    compile), or None; asked once per block type."""
    for leaf in layout.flat.leaves:
        refusal = getattr(leaf.block.type, "fast_path_refusal", None)
        if refusal is None:
            continue
        key = leaf.block.type
        if key not in _REFUSALS:
            _REFUSALS[key] = refusal(leaf.block.params)
        if _REFUSALS[key] is not None:
            return _REFUSALS[key]
    return None


_REFUSALS: dict = {}


def compiled_engine(model, layout: Layout, method: str = "ode5", notify=None
                    ) -> CompiledRunner | None:
    """The compiled runner of `model` (primed with the fixed-step `method`; it runs
    every fixed-step method of the structure), or None if numba is
    missing or cannot compile a block (a warning then says why). `notify`, if given, is
    called with a line of text before a structure not in the cache is compiled."""
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    for kind in {leaf.block.type for leaf in layout.flat.leaves}:
        if getattr(kind, "compilable", True) is False:
            warnings.warn(f"the fast path cannot compile this diagram ({kind.type_name} "
                          "blocks: an enabled or triggered subsystem); running "
                          "uncompiled", RuntimeWarning, stacklevel=2)
            return None
        if not _importable(kind):
            warnings.warn(f"the fast path cannot compile this diagram (block type "
                          f"{kind.type_name!r} is {kind.__module__}.{kind.__qualname__}, "
                          "which generated code cannot import by name: define it at the top "
                          "level of an importable module); running uncompiled",
                          RuntimeWarning, stacklevel=2)
            return None
    reason = fast_path_refusal(layout)
    if reason is not None:
        warnings.warn(f"the fast path cannot compile this diagram ({reason}); running "
                      "uncompiled", RuntimeWarning, stacklevel=2)
        if notify is not None:
            notify(f"running on the python engine: {reason}")
        return None
    source = generated_source(model, layout)
    if source in _FAILED:
        return None
    try:
        with _numba_hints_off():
            module = _load(source)
            set_cache_notice(module, notify)
            runner = CompiledRunner(Rules(model, layout), layout, module)
            if notify is not None and not in_numba_cache(module):
                notify(f"compiling the fast path for this diagram structure (once; about "
                       f"20-40 s; cached in {cache_dir()})")
            # compile the run loop now (or load it from the cache), so that failures
            # show here; once per structure and parameter types, then a cheap call
            runner.prime(layout.step, layout.n_inputs, method)
        return runner
    except Exception as error:  # numba's errors have no common base class
        if type(error).__module__.startswith("numba") or "numba" in type(error).__name__.lower():
            _FAILED.add(source)
            warnings.warn(f"the fast path cannot compile this diagram ({str(error).splitlines()[0]});"
                          " running uncompiled", RuntimeWarning, stacklevel=2)
            return None
        if any(hasattr(leaf.block.type, "fast_path_refusal") for leaf in layout.flat.leaves):
            return None     # a user's callable failed: the python engine says where
        raise
