"""Code generation of the fast path: a flat model as the text of a Python module.

For a flat model (:mod:`beltsync.sim.layout`) :func:`module_source` writes a module
specialised to the model's structure, which :mod:`beltsync.sim.compiled` compiles with
numba:

- ``signals_into(t, x, u, P, y, w)``: every primitive's ``output`` called once per
  evaluation group, in feedthrough order, gathering its inputs from the signal vector
  into the work vector ``w`` and writing its outputs straight into ``y``;
- ``stop_signal_into`` and ``stage_signals_into``: the same for the blocks the stop
  signal, and the state updates, depend on;
- ``updates_into(t, x, u, P, y, w, dx)``: every ``update``, from the signals in ``y``;
- ``signals`` and ``derivatives``: the same returning new arrays (for Python callers);
- ``hold_into(n, ...)``: the sample hits of step ``n`` (outputs in data order, then
  updates: :mod:`beltsync.sim.semantics`, rule 1);
- for a diagram with marked algebraic loops, ``loop_eval_G`` and ``loop_solve_G`` per
  loop group (the Newton solve of :mod:`beltsync.sim.loops`, called in the group's
  place of every evaluation above) and that module's helpers;
- then the text of :mod:`beltsync.sim.steploop` (the step loop ``run``), copied from
  its marker line on, so that the loop is compiled against these functions.

``P`` is the tuple of the blocks' parameter named tuples, and the fixed-step method's
Butcher tableau is an argument of the loop too
(:func:`beltsync.sim.steploop.tableau_arguments`), so one compiled module serves every
parameter value and every fixed-step method of the same diagram structure. The text
depends only on the structure and :func:`fingerprint`, a hash of every source file
whose code is compiled into it; nothing here needs numba, so the text can be tested (and run as
Python) on its own.
"""

from __future__ import annotations

import hashlib
import inspect
import sys
from pathlib import Path


from beltsync.diagram.flatten import port_of
from beltsync.diagram.loops import LoopGroup
from beltsync.sim import loops as loop_helpers
from beltsync.sim import steploop
from beltsync.sim.layout import Layout

__all__ = ["module_source", "module_body", "fingerprint", "kernel_modules",
           "HEADER_IMPORTS"]

#: The imports that give a generated module's body its globals, when compiled.
HEADER_IMPORTS = [
    "import numpy as np",
    "from numba import njit, prange",
    "from beltsync.sim.numba_support import kernel_of, local_vector, unowned",
]


def kernel_modules(kinds) -> set:
    """Names of the modules whose functions are compiled into the kernels of the block
    types `kinds`: each type's module, the modules it takes functions from and, within
    beltsync and the types' own packages, the modules those take functions from, and so
    on (their module-level functions are registered with numba and compiled where
    called), and :mod:`beltsync.primitives.base`."""
    names, todo = {"beltsync.primitives.base"}, []
    for kind in kinds:
        if kind.__module__ in sys.modules:
            todo.append(kind.__module__)
        extra = getattr(kind, "source_modules", None)      # python_function's callables
        todo.extend(m for m in (extra() if extra else ()) if m in sys.modules)
    # the modules found are read in turn, those of the block types' own packages (and
    # beltsync's) followed further: a helper may call a helper of a third module (a
    # guidance law's damped_inverse_solve_tuple calls the arm's tip_jacobian_tuple);
    # another package's (numpy's) functions are taken where a block module names them
    packages = {"beltsync"} | {m.split(".")[0] for m in todo}
    scanned = set()
    while todo:
        name = todo.pop()
        names.add(name)
        if name in scanned or name.split(".")[0] not in packages:
            continue
        scanned.add(name)
        for obj in list(vars(sys.modules[name]).values()):
            owner = getattr(obj, "__module__", None)
            if inspect.isfunction(obj) and owner in sys.modules and owner != "builtins":
                todo.append(owner)
    return names


_FINGERPRINTS: dict = {}


def fingerprint(kinds) -> str:
    """SHA-1 of every source file compiled into the kernels of `kinds`
    (:func:`kernel_modules`), of the primitive modules, and of the modules of the
    fast path itself (this one, :mod:`beltsync.sim.steploop`,
    :mod:`beltsync.sim.numba_support`); computed once per process and set of modules.
    Editing any of them changes the generated text, so the cache compiles afresh.

    Each file enters by its module's name and its contents, not by where it is: the
    same sources installed elsewhere (a wheel, another checkout) share compiled code.
    """
    import beltsync.primitives as primitives
    modules = frozenset(kernel_modules(kinds)) | {
        __name__, steploop.__name__, "beltsync.sim.numba_support"}
    if modules in _FINGERPRINTS:
        return _FINGERPRINTS[modules]
    files = {f"{primitives.__name__}.{p.stem}": p
             for p in Path(primitives.__file__).parent.glob("*.py")}
    for name in modules:
        module = sys.modules.get(name)
        if name == "beltsync.sim.numba_support" and module is None:
            files[name] = Path(__file__).with_name("numba_support.py")
        elif module is not None and getattr(module, "__file__", None):
            files[name] = Path(module.__file__)
    digest = hashlib.sha1()
    for name in sorted(files):
        digest.update(name.encode())
        digest.update(files[name].read_bytes())
    _FINGERPRINTS[modules] = digest.hexdigest()
    return _FINGERPRINTS[modules]


#: The decorator of the evaluation functions the step loop calls: numba inlines each
#: into its caller's IR before typing (each has one call site in the loop), so that the
#: block functions, inlined into them, share the loop's registers instead of being
#: passed the parameter tuples element by element on every call. They are not compiled
#: on their own: as separate functions (``forceinline``, inlined by LLVM) each was typed,
#: optimised and linked into its caller, which optimised it all again - about 40 % of
#: the compile of a new structure, for the same machine code (`beltsync bench`).
INLINED = "@njit(inline=\"always\")"


def module_source(layout: Layout, stop_port=None) -> str:
    """The whole generated module: a docstring, the :func:`fingerprint` of its
    sources, :data:`HEADER_IMPORTS` and :func:`module_body`."""
    kinds = {leaf.block.type for leaf in layout.flat.leaves}
    lines = ['"""Generated by beltsync.sim.codegen: do not edit."""',
             f"# sources: {fingerprint(kinds)}", *HEADER_IMPORTS, ""]
    return "\n".join(lines) + "\n" + module_body(layout, stop_port)


def _step_loop_text() -> list:
    """The lines of :mod:`beltsync.sim.steploop` after its marker line, then
    ``run_batch_serial``: ``run_batch`` compiled without numba's threads (what a worker
    process runs: numba's thread pool does not survive a fork of a process that
    started it), inlined by numba into the one function that calls it
    (:mod:`beltsync.sim.batch_threads`), so it is not compiled and optimised apart."""
    lines = Path(steploop.__file__).read_text().splitlines()
    lines = lines[lines.index(steploop.COMPILED_FROM_HERE) + 1:]
    start = lines.index("@njit(cache=True, parallel=True)")
    end = next((i for i in range(start + 2, len(lines))
                if lines[i] and not lines[i][0].isspace()), len(lines))
    serial = ["@njit(inline=\"always\")"] + [
        line.replace("def run_batch(", "def run_batch_serial(") for line in lines[start + 1:end]]
    return lines + ["", ""] + serial


def module_body(layout: Layout, stop_port=None) -> str:
    """The generated module's text without its imports (see the module docstring):
    what needs ``np``, ``njit``, ``unowned`` and ``kernel_of`` as globals.

    Parameters
    ----------
    layout : Layout
        The flat model's layout.
    stop_port : tuple, optional
        ``(leaf index, output port)`` of the stop signal, if any.
    """
    flat = layout.flat
    lines = [
        f"N_SIGNALS = {layout.n_signals}",
        f"N_OUT = {int(layout.y_offsets[-1])}",
        f"N_STATES = {layout.n_states}",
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

    n_out = int(layout.y_offsets[-1])
    owner = {}
    for i in range(len(flat.leaves)):
        for index in range(int(layout.y_offsets[i]), int(layout.y_offsets[i + 1])):
            owner[index] = i

    def source(index):
        """Where signal `index` sits during a local evaluation."""
        if index >= n_out:
            return f"u[{index - n_out}]"
        i = owner[index]
        return f"y_{i}[{index - int(layout.y_offsets[i])}]"

    def local_gather(i):
        return [f"    w_{i}[{k}] = {source(index)}"
                for k, index in enumerate(layout.gathers[i].tolist())]

    def local_vectors(leaves):
        """Declarations of the local input and output vectors of `leaves` and of every
        leaf their inputs come from."""
        needed = set(leaves)
        for i in leaves:
            needed |= {owner[index] for index in layout.gathers[i].tolist() if index < n_out}
        out = []
        for i in sorted(needed):
            block = flat.leaves[i].block
            out.append(f"    y_{i} = local_vector({block.n_outputs})")
            out.append(f"    w_{i} = local_vector({block.n_inputs})")
        return out

    def loop_vectors(group):
        """The ``y_i, w_i`` a loop group's functions take: its members' and those of
        the leaves they read from."""
        needed = {i for i, _ in group.members}
        for i, _ in group.members:
            needed |= {owner[index] for index in layout.gathers[i].tolist()
                       if index < n_out}
        return ", ".join(f"y_{i}, w_{i}" for i in sorted(needed))

    groups = flat.loops
    restore = {}      # a torn block evaluated again outside its loop: its torn outputs
    if groups:        # are the loop's solution (kept in the loop memory), not F(z)
        lines += _loop_functions(flat, layout, groups, source, loop_vectors)
        for group, (offset, _) in zip(groups, loop_helpers.group_offsets(flat)):
            m = 0
            for i, port in group.torn:
                local = flat.leaves[i].block.output_slice(port)
                for k in range(local.start, local.stop):
                    memory = f"P[{len(flat.leaves)}]"
                    restore.setdefault(i, []).append(     # NaN after a failed solve
                        f"    y_{i}[{k}] = {memory}[{offset + m}] if {memory}[0] == 0.0 "
                        "else np.nan")
                    m += 1

    def hit_call(i, local):
        """Leaf `i`'s ``hold`` at its hit (``hit_i``): from its state before the hit
        in ``x`` and its inputs in `local`, into its held states in ``xh``."""
        xs, hs = layout.state_slice(i), layout.held_slice(i)
        return [f"    if hit_{i}:",
                f"        HOLD_{i}(t, x[{xs.start}:{xs.stop}], {local}, P[{i}], "
                f"xh[{hs.start}:{hs.stop}])"]

    def local_evaluation(cone=None, holds=()):
        """The outputs in feedthrough order (with `cone`, only those ``(leaf, port)``
        in it), each leaf's inputs and outputs in local vectors ``w_i``, ``y_i``;
        returns the lines and the leaves evaluated. With `holds` (the leaves whose
        hits are taken: semantics rule 1), the outputs are those of the state ``xh``
        and each of those leaves takes its hit where its first output comes."""
        body, leaves, state, pending = [], [], "xh" if holds else "x", set(holds)
        for entry in flat.order:
            if isinstance(entry, LoopGroup):
                if cone is None or any(node in cone for node in entry.nodes):
                    solve = (f"    loop_solve_{entry.index}(t, {state}, u, P, "
                             f"{loop_vectors(entry)})")
                    body.append(f"    # {entry.describe()}")
                    for i, _ in entry.members:      # a sampled member takes its hit on
                        if i in pending:            # the loop solved before it (the
                            pending.discard(i)      # signals take_hits evaluates)
                            body += [solve] + local_gather(i) + hit_call(i, f"w_{i}")
                    body.append(solve)
                    leaves += [i for i, _ in entry.members]
                continue
            i, ports = entry
            wanted = [port for port in ports if cone is None or (i, port) in cone]
            if not wanted:
                continue
            leaves.append(i)
            xs = layout.state_slice(i)
            # the block writes all its outputs; those of later groups (computed from
            # inputs not yet current) are written again when their group comes
            body.append(f"    # {flat.leaves[i].path}: {', '.join(wanted)}")
            body += local_gather(i)
            if i in pending:
                pending.discard(i)
                body += hit_call(i, f"w_{i}")
            body.append(f"    OUT_{i}(t, {state}[{xs.start}:{xs.stop}], w_{i}, P[{i}], "
                        f"y_{i})")
            body += restore.get(i, [])
        return body, leaves

    def copy_out(leaves):
        out = []
        for i in sorted(set(leaves)):
            start = int(layout.y_offsets[i])
            out += [f"    y[{start + k}] = y_{i}[{k}]"
                    for k in range(flat.leaves[i].block.n_outputs)]
        return out

    def evaluation(name, cone=None, copied=None):
        """A function computing the outputs in feedthrough order (with `cone`, only
        those in it) in local vectors, then copying those of `copied` (default: every
        leaf evaluated, and the diagram inputs) into ``y``."""
        body, leaves = local_evaluation(cone)
        out = ["", "", INLINED, f"def {name}(t, x, u, P, y, w):"]
        out += local_vectors(leaves) + body
        if copied is None:
            out += ["    for j in range(u.size):", "        y[N_OUT + j] = u[j]"]
            out += copy_out(leaves)
        else:
            out += copy_out([i for i in copied if i in leaves])
        return out + ["    return 0"]

    lines += evaluation("signals_into")
    # the stop signal alone: only the blocks it depends on through feedthrough
    lines += evaluation("stop_signal_into",
                        flat.cone([stop_port]) if stop_port is not None else set(),
                        [stop_port[0]] if stop_port is not None else [])
    lines += ["", "", "@njit(cache=True)", "def signals(t, x, u, P):",
              "    y = np.zeros(N_SIGNALS)",
              "    w = np.zeros(N_WORK)",
              "    signals_into(t, x, u, P, y, w)",
              "    return y"]
    # the derivative at a solver stage: only the outputs the updates read (through
    # feedthrough), then each update, its inputs gathered afresh, all in local vectors;
    # signals that are only logged are left out of the solver's stages
    feeding = {(source_[1], port_of(flat.leaves[source_[1]].block, source_[2], outputs=True))
               for i, leaf in enumerate(flat.leaves) if leaf.block.n_continuous
               for source_ in flat.sources[i] if source_[0] == "out"}
    body, leaves = local_evaluation(flat.cone(feeding))
    updating = [i for i, leaf in enumerate(flat.leaves) if leaf.block.n_continuous]
    lines += ["", "", INLINED, "def derivative_into(t, x, u, P, y, w, dx):"]
    lines += local_vectors(sorted(set(leaves) | set(updating))) + body
    for i in updating:
        lines += local_gather(i)
    lines += _update_calls(flat, layout, lambda i: f"w_{i}")
    # updates_into: the updates alone, from signals already in y (a step's start)
    lines += ["", "", INLINED, "def updates_into(t, x, u, P, y, w, dx):"]
    for i, leaf in enumerate(flat.leaves):
        if leaf.block.n_continuous:
            lines += gather(i)
    lines += _update_calls(flat, layout, inputs)
    lines += ["", "", "@njit(cache=True)", "def derivatives(t, x, u, P):",
              "    y = np.zeros(N_SIGNALS)",
              "    w = np.zeros(N_WORK)",
              "    dx = np.zeros(N_STATES)",
              "    derivative_into(t, x, u, P, y, w, dx)",
              "    return dx"]
    lines += _hold_function(flat, layout, local_evaluation, local_vectors, copy_out,
                            gather, inputs, hit_call)
    lines += ["", ""] + _step_loop_text()
    return "\n".join(lines) + "\n"


def _hold_function(flat, layout, local_evaluation, local_vectors, copy_out, gather,
                   inputs, hit_call) -> list:
    """``hold_into(n, t, x, u, P, y, w, xh)``: the sample hits of step ``n`` by rule 1
    of :mod:`beltsync.sim.semantics` (:func:`~beltsync.sim.semantics.take_hits`), as
    one pass: ``xh`` starts as the state; the leaves without inputs take their hits
    (they read no signal); if a leaf with inputs has a hit, the outputs are evaluated
    in data order on ``xh``, each such leaf taking its hit where its first output
    comes, then every one of them takes it again from the signals at ``t`` now
    complete (into ``y``); the new held values go to ``x``."""
    lines = ["", "", INLINED, "def hold_into(n, t, x, u, P, y, w, xh):"]
    if not layout.held:
        return lines + ["    return False"]
    held = [h.leaf for h in layout.held]
    for h in layout.held:
        lines.append(f"    hit_{h.leaf} = {h.condition()}")
    lines += [f"    if not ({' or '.join(f'hit_{i}' for i in held)}):",
              "        return False",
              "    for m in range(x.size):",
              "        xh[m] = x[m]"]
    reading = [i for i in held if flat.leaves[i].block.n_inputs]
    for i in held:
        if i not in reading:
            lines += hit_call(i, inputs(i))
    if reading:
        body, leaves = local_evaluation(holds=reading)
        inner = local_vectors(leaves) + body
        inner += ["    for j in range(u.size):", "        y[N_OUT + j] = u[j]"]
        inner += copy_out(leaves)
        for i in reading:
            inner += gather(i)
            inner += hit_call(i, inputs(i))
        if len(reading) < len(held):     # else one of them has a hit: checked above
            lines.append(f"    if {' or '.join(f'hit_{i}' for i in reading)}:")
            inner = ["    " + line for line in inner]
        lines += inner
    for i in held:
        hs = layout.held_slice(i)
        lines += [f"    if hit_{i}:",
                  f"        for m in range({hs.start}, {hs.stop}):",
                  "            x[m] = xh[m]"]
    return lines + ["    return True"]


def _loop_functions(flat, layout, groups, source, vectors) -> list:
    """The text of :mod:`beltsync.sim.loops`' helpers and, per loop group, ``loop_eval_G``
    (the members at a guess ``z``, the torn outputs into ``f``) and ``loop_solve_G``
    (the Newton solve of that module's docstring, step for step the python engine's
    :meth:`~beltsync.sim.loops.PythonLoop.solve`)."""
    lines = []
    for helper in loop_helpers.HELPERS:
        lines += ["", "", "@njit(cache=True)"] + inspect.getsource(helper).splitlines()
    memory = len(flat.leaves)                 # P[memory] is the loop memory
    for group, (offset, n) in zip(groups, loop_helpers.group_offsets(flat)):
        g, args = group.index, vectors(group)
        z_of, torn_sources = {}, []
        for i, port in group.torn:
            where = layout.output_slice(i, port)
            for index in range(where.start, where.stop):
                z_of[index] = len(torn_sources)
                torn_sources.append(source(index))
        torn_out = "\n".join(f"            {text} = z[{m}]"
                             for m, text in enumerate(torn_sources))
        lines += ["", "", INLINED, f"def loop_eval_{g}(t, x, u, P, z, f, {args}):"]
        nan_lines = []
        for i, ports in group.members:
            block = flat.leaves[i].block
            xs = layout.state_slice(i)
            lines.append(f"    # {flat.leaves[i].path}: {', '.join(ports)}")
            for k, index in enumerate(layout.gathers[i].tolist()):
                value = f"z[{z_of[index]}]" if index in z_of else source(index)
                lines.append(f"    w_{i}[{k}] = {value}")
            lines.append(f"    OUT_{i}(t, x[{xs.start}:{xs.stop}], w_{i}, P[{i}], y_{i})")
            for port in ports:
                local = block.output_slice(port)
                nan_lines += [f"    y_{i}[{k}] = np.nan" for k in range(local.start,
                                                                         local.stop)]
        lines += [f"    f[{m}] = {text}" for m, text in enumerate(torn_sources)]
        lines.append("    return 0")
        call = f"loop_eval_{g}(t, x, u, P, {{z}}, f, {args})"
        lines += _SOLVE_TEMPLATE.format(
            inlined=INLINED, g=g, args=args, memory=memory, n=n, nn=n * n, offset=offset,
            tol=repr(float(group.tolerance)), max_iterations=int(group.max_iterations),
            call_z=call.format(z="z"), call_zp=call.format(z="zp"),
            torn_out=torn_out).splitlines()
        lines += nan_lines + ["    return 0"]
    return lines


#: ``loop_solve_G``: the Newton solve of :mod:`beltsync.sim.loops` (see
#: :meth:`~beltsync.sim.loops.PythonLoop.solve`, the same steps), up to the lines that
#: leave NaN in the loop's signals after a failure.
_SOLVE_TEMPLATE = """

{inlined}
def loop_solve_{g}(t, x, u, P, {args}):
    mem = P[{memory}]
    z = local_vector({n})
    zp = local_vector({n})
    f = local_vector({n})
    r = local_vector({n})
    dz = local_vector({n})
    jac = local_vector({nn})
    if mem[0] == 0.0:
        for k in range({n}):
            z[k] = mem[{offset} + k]
            dz[k] = 0.0
        {call_z}
        for k in range({n}):
            r[k] = f[k] - z[k]
        iterations = 0
        code = 0
        while True:
            code = loop_verdict(r, z, dz, iterations, {tol}, {max_iterations})
            if code != 0:
                break
            for c in range({n}):
                for k in range({n}):
                    zp[k] = z[k]
                zp[c] = z[c] + loop_fd_step(z[c])
                h = zp[c] - z[c]
                {call_zp}
                for k in range({n}):
                    jac[k * {n} + c] = ((f[k] - zp[k]) - r[k]) / h
            if not loop_gauss(jac, r, dz, {n}):
                code = 3
                break
            for k in range({n}):
                z[k] += dz[k]
            {call_z}
            for k in range({n}):
                r[k] = f[k] - z[k]
            iterations += 1
        if code == -1:
            for k in range({n}):
                mem[{offset} + k] = z[k]
{torn_out}
            return 0
        if code != 2 or all_finite(x):
            record(mem, code, {g}, t, r, iterations)"""


def _update_calls(flat, layout, inputs_of) -> list:
    """The state updates of every block with continuous states, into ``dx`` (held
    states have zero derivative), and the function's ``return 0``; `inputs_of(i)` is
    the text of leaf ``i``'s input vector."""
    lines = []
    for i, leaf in enumerate(flat.leaves):
        if leaf.block.n_continuous:
            xs, cs = layout.state_slice(i), layout.continuous_slice(i)
            lines.append(f"    UPD_{i}(t, x[{xs.start}:{xs.stop}], {inputs_of(i)}, P[{i}], "
                         f"dx[{cs.start}:{cs.stop}])")
        if leaf.block.n_held:
            hs = layout.held_slice(i)
            lines.append(f"    dx[{hs.start}:{hs.stop}] = 0.0")
    lines.append("    return 0")
    return lines
