"""The fast path: a diagram flattened into one compiled right-hand side and stepping loop.

For a flat model (:mod:`beltsync.sim.layout`) this module writes the source of a small
Python module, specialised to the model, and compiles it with numba:

- ``signals(t, x, u, P)``: every primitive's ``output`` called once per evaluation
  group, in feedthrough order, gathering its inputs from the signal vector and writing
  its outputs straight into it;
- ``derivatives(t, x, u, P)``: the signals the updates read, then every ``update``,
  writing into the derivative vector;
- ``hold_into(n, ...)``: the sample-hit updates of step ``n``;
- ``run(...)``: the whole fixed-step loop of :mod:`beltsync.sim.run` (holds, logging,
  non-finite and flag checks, Runge-Kutta stages, the stop condition at each step's end).

Nothing in the loop allocates: the block functions write into slices of the work
vectors (the contract of :mod:`beltsync.primitives.base`), and numba compiles the calls
to plain arithmetic.

``P`` is the tuple of the blocks' parameter named tuples, so one compiled module serves
every parameter value of the same diagram structure. The block functions themselves are
compiled from the very functions the other engines call: the plain module-level helpers
of the primitive modules are registered with ``numba.extending.register_jitable``, so they
stay ordinary Python functions and are compiled where kernels call them.

Compiled code is cached on disk (``BELTSYNC_CACHE``, default ``~/.cache/beltsync``): the
generated module is named by the hash of its source and numba's ``cache=True`` keeps the
machine code, so a second process does not compile again. A block that numba cannot
compile (a user's block in arbitrary Python) makes :func:`compiled_engine` return None,
and the simulation runs on the uncompiled Python engine instead.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from beltsync.diagram.flatten import port_of
from beltsync.diagram.resolve import Model
from beltsync.sim.layout import Layout
from beltsync.sim.results import SimulationResult
from beltsync.sim.solvers import get_solver

__all__ = ["compiled_engine", "CompiledRunner", "cache_dir"]

_REGISTERED: set = set()
_KERNELS: dict = {}
_MODULES: dict = {}
_FAILED: set = set()


def cache_dir() -> Path:
    """Where generated modules and numba's machine code are kept."""
    root = os.environ.get("BELTSYNC_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "beltsync"


def _register_helpers(module) -> None:
    """Make the module-level functions of `module` callable from compiled kernels.

    A module may define ``numba_overloads()``, which registers numba's own
    implementations of some of its functions and returns their names; the others are
    compiled as they are (``register_jitable``).
    """
    from numba.extending import register_jitable
    if module.__name__ in _REGISTERED:
        return
    _REGISTERED.add(module.__name__)
    overloads = getattr(module, "numba_overloads", None)
    skip = {"numba_overloads"} | (set(overloads()) if callable(overloads) else set())
    for name, obj in vars(module).items():
        if inspect.isfunction(obj) and obj.__module__ == module.__name__ and name not in skip:
            register_jitable(obj)


def _prepare(kinds) -> None:
    """Register the helpers of each block type's module, and of the modules it takes
    functions from, before its kernels are compiled."""
    import beltsync.primitives.base as base
    _register_helpers(base)
    for kind in kinds:
        module = sys.modules[kind.__module__]
        _register_helpers(module)
        for obj in list(vars(module).values()):
            owner = getattr(obj, "__module__", None)
            if inspect.isfunction(obj) and owner in sys.modules and owner != "builtins":
                _register_helpers(sys.modules[owner])


def kernel(function):
    """The numba dispatcher of a block function, compiled lazily.

    Not cached on its own: numba checks only the timestamp of the file a function is in,
    and a kernel has the helpers of other modules compiled into it. The generated module
    that calls the kernels is cached instead, under a name that includes a fingerprint
    of every source file involved (:func:`_fingerprint`), so an edited block recompiles.
    ``error_model="numpy"``: a division by zero gives inf or nan (which the run loop
    reports as non-finite) instead of raising, which keeps reference counting out of
    the kernels' hot path.
    """
    import numba
    if function not in _KERNELS:
        _KERNELS[function] = numba.njit(error_model="numpy")(function)
    return _KERNELS[function]


_FINGERPRINTS: dict = {}


def _fingerprint(kinds) -> str:
    """SHA-1 of the source files the compiled code depends on: this module, the
    primitive modules, and the module of every block type used (computed once per
    process and set of block-type modules)."""
    import beltsync.primitives as primitives
    names = frozenset(kind.__module__ for kind in kinds)
    if names in _FINGERPRINTS:
        return _FINGERPRINTS[names]
    files = {Path(__file__).resolve()}
    files |= {p.resolve() for p in Path(primitives.__file__).parent.glob("*.py")}
    for kind in kinds:
        module = sys.modules.get(kind.__module__)
        if module is not None and getattr(module, "__file__", None):
            files.add(Path(module.__file__).resolve())
    digest = hashlib.sha1()
    for path in sorted(files):
        digest.update(str(path).encode())
        digest.update(path.read_bytes())
    _FINGERPRINTS[names] = digest.hexdigest()
    return _FINGERPRINTS[names]


def _source(layout: Layout, tableau, stop_port=None) -> str:
    """The generated module's text (see the module docstring); `stop_port` is the
    ``(leaf, port)`` of the stop signal, if any."""
    flat = layout.flat
    kinds = {leaf.block.type for leaf in flat.leaves}
    lines = [
        '"""Generated by beltsync.sim.compiled: do not edit."""',
        f"# sources: {_fingerprint(kinds)}",
        "import numpy as np",
        "from numba import njit",
        "from beltsync.sim.compiled import kernel_of, unowned",
        "",
        f"N_SIGNALS = {layout.n_signals}",
        f"N_OUT = {int(layout.y_offsets[-1])}",
        f"N_STATES = {layout.n_states}",
        f"N_STAGES = {tableau.n_stages}",
        f"FSAL = {bool(tableau.fsal)}",
        "A = np.array(" + repr(np.asarray(tableau.A).tolist()) + ")",
        "B = np.array(" + repr(np.asarray(tableau.B).tolist()) + ")",
        "C = np.array(" + repr(np.asarray(tableau.C).tolist()) + ")",
    ]
    for i, leaf in enumerate(flat.leaves):
        kind = leaf.block.type
        qual = f"{kind.__module__}:{kind.__qualname__}"
        lines.append(f"OUT_{i} = kernel_of({qual!r}, 'output')   # {leaf.path}")
        if leaf.block.n_continuous:
            lines.append(f"UPD_{i} = kernel_of({qual!r}, 'update')")
        if leaf.block.n_held:
            lines.append(f"HOLD_{i} = kernel_of({qual!r}, 'hold')")
    # Work arrays: y (signals), w (every leaf's input vector, leaf after leaf), dx.
    # Inputs are gathered by straight-line element copies: no index arrays, no
    # temporaries.
    w_offsets, total = [], 0
    for i, leaf in enumerate(flat.leaves):
        w_offsets.append(total)
        total += leaf.block.n_inputs
    lines.append(f"N_WORK = {max(total, 1)}")

    def gather(i):
        out = []
        base = w_offsets[i]
        for k, index in enumerate(layout.gathers[i].tolist()):
            out.append(f"    w[{base + k}] = y[{index}]")
        return out

    def inputs(i):
        n = flat.leaves[i].block.n_inputs
        return f"w[{w_offsets[i]}:{w_offsets[i] + n}]"

    # A leaf's inputs are gathered when its outputs are computed; for a block without
    # feedthrough that is before its inputs' sources are computed, so ``update`` and
    # ``hold`` would see stale values. Such leaves (and leaves never gathered) gather
    # their inputs again after the signals.
    written = {index: -1 for index in range(int(layout.y_offsets[-1]), layout.n_signals)}
    last_gather = {}
    for position, (i, ports) in enumerate(flat.order):
        last_gather[i] = position
        for port in ports:
            where = layout.output_slice(i, port)
            for index in range(where.start, where.stop):
                written[index] = position

    def stale(i):
        if i not in last_gather:
            return bool(layout.gathers[i].size)
        return any(written.get(index, len(flat.order)) > last_gather[i]
                   for index in layout.gathers[i].tolist())

    def evaluation(name, cone=None):
        """A function computing the outputs in feedthrough order; with `cone`, only
        those ``(leaf, port)`` in it."""
        out = ["", "", "@njit(cache=True)", f"def {name}(t, x, u, P, y, w):",
               "    for j in range(u.size):",
               "        y[N_OUT + j] = u[j]"]
        for i, ports in flat.order:
            wanted = [port for port in ports if cone is None or (i, port) in cone]
            if not wanted:
                continue
            leaf = flat.leaves[i]
            xs, ys = layout.state_slice(i), layout.output_slice(i)
            # the block writes all its outputs; those of later groups (computed from
            # inputs not yet current) are written again when their group comes
            out.append(f"    # {leaf.path}: {', '.join(wanted)}")
            out += gather(i)
            out.append(f"    OUT_{i}(t, x[{xs.start}:{xs.stop}], {inputs(i)}, P[{i}], "
                       f"y[{ys.start}:{ys.stop}])")
        return out + ["    return 0"]

    lines += evaluation("signals_into")
    # the stop signal alone: only the blocks it depends on through feedthrough
    lines += evaluation("stop_signal_into",
                        flat.cone([stop_port]) if stop_port is not None else set())
    lines += ["", "", "@njit(cache=True)", "def signals(t, x, u, P):",
              "    y = np.zeros(N_SIGNALS)",
              "    w = np.zeros(N_WORK)",
              "    signals_into(t, x, u, P, y, w)",
              "    return y"]
    # derivatives: only the outputs the updates read (through feedthrough), then each
    # update, its inputs gathered afresh; signals that are only logged are left out of
    # the solver's stages
    feeding = {(source[1], port_of(flat.leaves[source[1]].block, source[2], outputs=True))
               for i, leaf in enumerate(flat.leaves) if leaf.block.n_continuous
               for source in flat.sources[i] if source[0] == "out"}
    lines += evaluation("stage_signals_into", flat.cone(feeding))
    # updates_into: the updates alone, from signals already in y
    lines += ["", "", "@njit(cache=True)", "def updates_into(t, x, u, P, y, w, dx):"]
    for i, leaf in enumerate(flat.leaves):
        if leaf.block.n_continuous:
            lines += gather(i)
    for i, leaf in enumerate(flat.leaves):
        if leaf.block.n_continuous:
            xs, cs = layout.state_slice(i), layout.continuous_slice(i)
            lines.append(f"    UPD_{i}(t, x[{xs.start}:{xs.stop}], {inputs(i)}, P[{i}], "
                         f"dx[{cs.start}:{cs.stop}])")
        if leaf.block.n_held:
            hs = layout.held_slice(i)
            lines.append(f"    dx[{hs.start}:{hs.stop}] = 0.0")
    lines.append("    return 0")
    # (a derivative is stage_signals_into then updates_into, called one after the
    # other: a function of its own for the pair costs a second of compilation)
    lines += ["", "", "@njit(cache=True)", "def derivatives(t, x, u, P):",
              "    y = np.zeros(N_SIGNALS)",
              "    w = np.zeros(N_WORK)",
              "    dx = np.zeros(N_STATES)",
              "    stage_signals_into(t, x, u, P, y, w)",
              "    updates_into(t, x, u, P, y, w, dx)",
              "    return dx"]
    # holds: all hits of step n use the signals at t_n before any of them; the new
    # values go to xh (a state-sized buffer) first
    lines += ["", "", "@njit(cache=True)", "def hold_into(n, t, x, u, P, y, w, xh):"]
    if layout.held:
        if any(flat.leaves[h.leaf].block.n_inputs for h in layout.held):
            lines.append("    signals_into(t, x, u, P, y, w)")
            for held in layout.held:
                if stale(held.leaf):
                    lines += gather(held.leaf)
        lines.append("    hit = False")
        for held in layout.held:
            i = held.leaf
            xs, hs = layout.state_slice(i), layout.held_slice(i)
            lines.append(f"    if n % {held.period_steps} == 0:")
            lines.append(f"        HOLD_{i}(t, x[{xs.start}:{xs.stop}], {inputs(i)}, P[{i}], "
                         f"xh[{hs.start}:{hs.stop}])")
            lines.append("        hit = True")
        for held in layout.held:
            i = held.leaf
            hs = layout.held_slice(i)
            lines.append(f"    if n % {held.period_steps} == 0:")
            lines.append(f"        for m in range({hs.start}, {hs.stop}):")
            lines.append("            x[m] = xh[m]")
        lines.append("    return hit")
    else:
        lines.append("    return False")
    lines += ["", "", _RUN_LOOP]
    return "\n".join(lines) + "\n"


_RUN_LOOP = '''
@njit(cache=True)
def all_finite(a):
    """Whether every element of `a` is finite (a loop: np.isfinite(a) makes an array)."""
    for i in range(a.size):
        if not np.isfinite(a[i]):
            return False
    return True


@njit(cache=True)
def run(x0, u, n_last, n_hold, h, stop_time, P, log_index, stop_index, stop_sign,
        threshold, after, flag_index):
    """The fixed-step loop; steps n < n_hold have sample hits. Status: 0 stop time,
    1 condition at a step start, 2 condition inside the last step (the caller locates
    it), 3 non-finite, 4 flag."""
    n_log = log_index.size
    times = np.empty(n_last + 1)
    table = np.empty((n_last + 1, n_log))
    owned = (np.zeros(N_SIGNALS), np.zeros(N_WORK), x0.copy(), x0.copy(), x0.copy(),
             x0.copy(), np.zeros((N_STAGES, x0.size)), u.copy())
    # the loop works on unowned views of these (see `unowned`); `owned` keeps the
    # memory alive and is what is returned
    y, w, x, xh, xs, x_new = (unowned(owned[0]), unowned(owned[1]), unowned(owned[2]),
                              unowned(owned[3]), unowned(owned[4]), unowned(owned[5]))
    k, u, P = unowned(owned[6]), unowned(owned[7]), unowned(P)
    have_k0 = False
    status = 0
    rows = 0
    t = 0.0
    hh = h
    for n in range(n_last + 1):
        t = min(n * h, stop_time)
        if n < n_hold:
            if hold_into(n, t, x, u, P, y, w, xh):
                have_k0 = False
        signals_into(t, x, u, P, y, w)
        times[rows] = t
        for j in range(n_log):
            table[rows, j] = y[log_index[j]]
        rows += 1
        if not (all_finite(x) and all_finite(y)):
            status = 3
            break
        raised = False
        for j in range(flag_index.size):
            if y[flag_index[j]] > 0.5:
                raised = True
        if raised:
            status = 4
            break
        if stop_index >= 0 and t >= after and stop_sign * (y[stop_index] - threshold) <= 0:
            status = 1
            break
        if n == n_last:
            break
        hh = h if n + 1 < n_last else min(h, stop_time - t)
        if not have_k0:
            updates_into(t, x, u, P, y, w, k[0])     # y: the signals at (t, x), just done
        for s in range(1, N_STAGES):
            for m in range(x.size):
                acc = 0.0
                for j in range(s):
                    acc += A[s, j] * k[j, m]
                xs[m] = x[m] + hh * acc
            stage_signals_into(t + C[s] * hh, xs, u, P, y, w)
            updates_into(t + C[s] * hh, xs, u, P, y, w, k[s])
        if FSAL:
            x_new[:] = xs
        else:
            for m in range(x.size):
                acc = 0.0
                for s in range(N_STAGES):
                    acc += B[s] * k[s, m]
                x_new[m] = x[m] + hh * acc
        if stop_index >= 0 and t + hh >= after:
            stop_signal_into(t + hh, x_new, u, P, y, w)
            if np.isfinite(y[stop_index]) and stop_sign * (y[stop_index] - threshold) <= 0:
                status = 2
                break
        if FSAL:
            k[0] = k[N_STAGES - 1]
            have_k0 = True
        else:
            have_k0 = False
        x[:] = x_new
    return status, rows, times, table, owned[2], owned[5], owned[6], t, hh
'''


def _make_unowned():
    """The numba intrinsic ``unowned`` (see the comment below)."""
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    def counted(typ) -> bool:
        if isinstance(typ, (types.Array, types.UnicodeType)):
            return True
        return isinstance(typ, types.BaseTuple) and any(counted(t) for t in typ)

    def strip(context, builder, typ, value):
        """`value` of type `typ` with every meminfo (and parent object) NULL."""
        if isinstance(typ, (types.Array, types.UnicodeType)):
            proxy = cgutils.create_struct_proxy(typ)(context, builder, value=value)
            proxy.meminfo = cgutils.get_null_value(proxy.meminfo.type)
            proxy.parent = cgutils.get_null_value(proxy.parent.type)
            return proxy._getvalue()
        if isinstance(typ, types.BaseTuple) and counted(typ):
            for i, element in enumerate(typ):
                part = strip(context, builder, element, builder.extract_value(value, i))
                value = builder.insert_value(value, part, i)
        return value

    @intrinsic
    def unowned(typingctx, value):
        def codegen(context, builder, signature, args):
            return strip(context, builder, signature.args[0], args[0])
        return value(value), codegen
    return unowned


# unowned(value), in compiled code: `value` (an array, a string, or a tuple of them and
# of numbers, such as the parameter tuples) as a view that numba does not
# reference-count. Every slice of a numba array, and every array or string taken out
# of a tuple and passed on, takes a reference to its memory: an atomic increment, then
# a decrement. The generated functions do that for every block call, and the atomic
# operations cost more than the blocks' arithmetic. A view without an owner
# (``meminfo`` NULL, as ``numba.carray`` makes) skips them. The caller keeps `value`
# itself alive while the view is used and never returns the view to Python.
unowned = _make_unowned()


def kernel_of(qualified: str, which: str):
    """The compiled ``which`` function (``output``, ``update``, ``hold``) of the block
    type ``module:Class``; used by generated modules."""
    module_name, _, class_name = qualified.partition(":")
    module = importlib.import_module(module_name)
    kind = module
    for part in class_name.split("."):
        kind = getattr(kind, part)
    _prepare([kind])
    return kernel(getattr(kind, which))


def _load(source: str):
    digest = hashlib.sha1(source.encode()).hexdigest()[:16]
    if digest in _MODULES:
        return _MODULES[digest]
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"bs_{digest}.py"
    if not path.exists() or path.read_text() != source:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(f"beltsync_generated_{digest}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    _MODULES[digest] = module
    return module


def type_key(value):
    """A cheap key for the numba type of `value` (named tuples of numbers, strings and
    arrays): two values with the same key get the same compiled code."""
    if isinstance(value, tuple):
        return (type(value), tuple(type_key(v) for v in value))
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.ndim, value.flags.writeable,
                value.flags.c_contiguous)
    return type(value)


class FastCall:
    """A numba dispatcher called without its per-call type dispatch.

    numba works out the type of every argument on each call from Python, and for a
    tuple of parameter tuples that costs about 0.6 ms, more than a whole simulation
    step loop of a small model. The first call with a new :func:`type_key` of the
    arguments goes through the dispatcher (compiling or loading from the cache); later
    calls go straight to the compiled entry point of that signature.
    """

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._entries: dict = {}

    def __call__(self, key, *args):
        entry = self._entries.get(key)
        if entry is not None:
            return entry(*args)
        result = self.dispatcher(*args)
        signature = tuple(self.dispatcher.typeof_pyval(a) for a in args)
        compiled = self.dispatcher.overloads.get(signature)
        if compiled is not None:
            self._entries[key] = compiled.entry_point
        return result


def _fast(module, name: str) -> FastCall:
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


def _in_numba_cache(module) -> bool:
    """Whether numba's disk cache holds the generated module's run loop (compiled by
    an earlier process or call), judged by its index file."""
    if _fast(module, "run")._entries or module.run.signatures:
        return True
    path = Path(module.__file__)
    return any((path.parent / "__pycache__").glob(f"{path.stem}.run-*.nbi"))


class _SignalsEngine:
    """Adapter: the compiled ``signals``/``derivatives`` with the engines' call shape."""

    name = "compiled"

    def __init__(self, module, params, key):
        self.params, self.key = params, key
        self._signals, self._derivatives = _fast(module, "signals"), _fast(module, "derivatives")

    def signals(self, t, x, u):
        x = np.ascontiguousarray(x, dtype=float)
        return self._signals(self.key, float(t), x, u, self.params)

    def derivatives(self, t, x, u):
        x = np.ascontiguousarray(x, dtype=float)
        return self._derivatives(self.key, float(t), x, u, self.params)


class CompiledRunner:
    """A model's compiled module, ready to run (see :func:`compiled_engine`)."""

    def __init__(self, model: Model, layout: Layout, module):
        self.model, self.layout, self.module = model, layout, module
        self.params = tuple(leaf.block.params for leaf in layout.flat.leaves)
        self._run = _fast(module, "run")

    def engine(self, params: tuple | None = None, key=None) -> _SignalsEngine:
        """The compiled signals and derivatives for `params` (default: the model's);
        `key` is their :func:`type_key`, if known."""
        params = self.params if params is None else params
        return _SignalsEngine(self.module, params, ("engine", key or type_key(params)))

    def run(self, method: str, step: float, stop_time: float, inputs: np.ndarray,
            params: tuple | None = None) -> SimulationResult:
        """Run the fixed-step loop; `params` replaces the blocks' parameter tuples
        (same structure), e.g. another seed."""
        from beltsync.sim.run import StopRule, _locate, _result, _trouble, step_count
        model, layout = self.model, self.layout
        params = self.params if params is None else params
        _, tableau = get_solver(method)
        rule = StopRule(model, layout)
        n_last, final_hit = step_count(stop_time, step)
        n_hold = n_last + 1 if final_hit else n_last     # steps whose start is a hit
        log_index = np.concatenate([index for index, _ in layout.log.values()]) \
            if layout.log else np.zeros(0, dtype=np.int64)
        flags = [(int(layout.signal_index(f)[0]), f.text) for f in model.fail_on]
        flag_index = np.array([i for i, _ in flags], dtype=np.int64)
        stop_index = rule.index if rule.active else -1
        sign = rule.sign if rule.active else 1.0
        threshold = rule.threshold if rule.active else 0.0
        after = rule.after if rule.active else 0.0
        x0 = layout.initial_state()
        inputs = np.ascontiguousarray(inputs, dtype=float)
        key = type_key(params)
        status, rows, times, table, x, x_new, k, t, hh = self._run(
            ("run", key), x0, inputs, int(n_last), int(n_hold), float(step),
            float(stop_time), params, log_index.astype(np.int64), int(stop_index),
            float(sign), float(threshold), float(after), flag_index)
        times, table = times[:rows], table[:rows]
        engine = self.engine(params, key)
        reason, t_end, message = "stop_time", stop_time, f"reached the stop time t = {stop_time:.10g} s"
        if status == 1:
            reason, t_end = "condition", t
            message = f"{rule.text} at t = {t:.10g} s"
        elif status == 2:
            t_end, x, y = _locate(rule, engine, tableau, t, x, hh, k, x_new, lambda _t: inputs)
            times = np.append(times, t_end)
            table = np.vstack([table, y[log_index]])
            reason, message = "condition", f"{rule.text} at t = {t_end:.10g} s"
        elif status == 3:
            y = engine.signals(t, x, inputs)
            reason, t_end, message = "nonfinite", t, _trouble(layout, x, y, t)
        elif status == 4:
            y = engine.signals(t, x, inputs)
            raised = [text for index, text in flags if y[index] > 0.5]
            reason, t_end = "flag", t
            message = f"{raised[0]} was raised at t = {t:.10g} s"
        # the table's columns are the logged signals, one after the other
        columns, start = {}, 0
        for label, (_, size) in layout.log.items():
            columns[label] = np.arange(start, start + size)
            start += size
        return _result(model, layout, times, table, reason, t_end, message, method, step, x,
                       "compiled", columns)


def compiled_engine(model: Model, layout: Layout, method: str = "ode5", notify=None
                    ) -> CompiledRunner | None:
    """The compiled runner of `model` for the fixed-step `method`, or None if numba is
    missing or cannot compile a block (a warning then says why). `notify`, if given, is
    called with a line of text before a structure not in the cache is compiled."""
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    _, tableau = get_solver(method)
    for kind in {leaf.block.type for leaf in layout.flat.leaves}:
        if not _importable(kind):
            warnings.warn(f"the fast path cannot compile this diagram (block type "
                          f"{kind.type_name!r} is {kind.__module__}.{kind.__qualname__}, "
                          "which generated code cannot import by name: define it at the top "
                          "level of an importable module); running uncompiled",
                          RuntimeWarning, stacklevel=2)
            return None
    stop_port = None
    if model.stop is not None:
        stop_port = (layout.flat.index(model.stop.signal.leaf), model.stop.signal.port)
    source = _source(layout, tableau, stop_port)
    if source in _FAILED:
        return None
    try:
        from numba.core.errors import NumbaPerformanceWarning
        warnings.simplefilter("ignore", NumbaPerformanceWarning)
        module = _load(source)
        runner = CompiledRunner(model, layout, module)
        if notify is not None and not _in_numba_cache(module):
            notify(f"compiling the fast path for this diagram structure (once; about "
                   f"20-40 s; cached in {cache_dir()})")
        # compile now (or load from the cache), so that failures show here; once per
        # structure and parameter types, then a cheap call
        runner.engine().signals(0.0, layout.initial_state(), np.zeros(layout.n_inputs))
        return runner
    except Exception as error:  # numba's errors have no common base class
        if type(error).__module__.startswith("numba") or "numba" in type(error).__name__.lower():
            _FAILED.add(source)
            warnings.warn(f"the fast path cannot compile this diagram ({str(error).splitlines()[0]});"
                          " running uncompiled", RuntimeWarning, stacklevel=2)
            return None
        raise
