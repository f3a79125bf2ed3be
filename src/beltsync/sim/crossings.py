"""Zero crossings on the variable-step solvers (``RK45``, ``DOP853``, ``LSODA``).

Simulink's scheme, on the rules of :mod:`beltsync.sim.variable` (the same logging grid,
sample hits, checks and budget):

- every block type that declares zero-crossing functions
  (:meth:`beltsync.primitives.base.Primitive.crossing_count` and ``crossings``) has
  them evaluated after every step of the solver;
- between *major steps* each such block's *mode* is fixed: the signs (+1, 0, -1) of its
  crossing functions at the latest major step, which a block's ``mode_output`` reads
  (the saturation's region, the relay's state), and the held states of blocks that
  have them (the integrator's limits and reset memory, the relay's on/off state);
- when a crossing function changes sign inside a solver step (a function that starts
  the step at exactly zero is judged by the sign with which it leaves zero,
  :func:`_leaving_signs`), the earliest change
  is located by bisection on the step's dense output to a bracket of at most
  :func:`tolerance` seconds; the run's state becomes the dense output at the
  bracket's far end, where the sign has changed, and a major step is taken there:
  every block with crossing functions and held states takes its ``hold``, the modes
  are read again, and this is repeated (event iteration, at most
  :data:`MAX_EVENT_ITERATIONS` times) until neither changes; the solver restarts from
  there;
- the blocks whose held states are refreshed at every major step
  (:meth:`~beltsync.primitives.base.Primitive.held_every_step`: the integrator with
  options, the hit crossing, the memory, the merge) take one after every accepted
  solver step too; where that changes their held states the solver restarts there.
  Those without crossings of their own (memory, merge) take one at every other major
  step as well (the start, a located crossing, a segment's end), once per time;
- the stop condition is a crossing function too: it ends the run where located.

Every located crossing counts (``Run.events``, with its time and block).
A model that keeps crossing faster and faster (a bouncing ball coming to rest: Zeno;
a relay without hysteresis in a loop: chattering) is ended after :data:`ZENO_LIMIT`
consecutive crossings each within :data:`ZENO_SPACING` of the one before, as
``chattering`` (exit status 3), naming the block and the time.

The python engine holds the modes (:class:`ModalEngine`); the reference engine
(python-control's interconnection) locates the crossings and takes the major steps,
but evaluates the blocks' outputs as written, without held modes.

A diagram turns all this off with ``zero_crossing: off`` in its solver block; fixed-step
solvers never locate crossings (as Simulink's), except the stop condition's
(:mod:`beltsync.sim.semantics`).
"""

from __future__ import annotations

import math
import time as clock

import numpy as np
from scipy.integrate import DOP853, LSODA, RK45

from beltsync.diagram.loops import LoopGroup
from beltsync.sim import semantics
from beltsync.sim.engines import PythonEngine, quiet
from beltsync.sim.loops import ARITHMETIC_ERRORS, arithmetic_failure
from beltsync.sim.semantics import Rules, make_result, step_count

__all__ = ["run_crossings", "has_crossings", "largest_state", "ModalEngine", "CrossingLayout",
           "GiveUp", "budgeted_derivative",
           "tolerance", "ZENO_LIMIT", "ZENO_SPACING", "MAX_EVENT_ITERATIONS"]

#: Consecutive crossings, each within ZENO_SPACING of the one before, that end a run.
ZENO_LIMIT = 100

#: Seconds between two crossings below which they count as consecutive (Zeno).
ZENO_SPACING = 1e-10

#: Major-step iterations at one crossing (holds and modes read again until unchanged).
MAX_EVENT_ITERATIONS = 10

_METHODS = {"RK45": RK45, "DOP853": DOP853, "LSODA": LSODA}


def tolerance(t: float) -> float:
    """Largest width (s) of the bracket a crossing near time `t` is located to:
    1e-12 s, or 8 spacings of floating-point numbers at `t` where that is wider."""
    return max(1e-12, 8 * math.ulp(abs(t)))


def has_crossings(layout) -> bool:
    """Whether any block of the flat model declares zero-crossing functions."""
    return any(leaf.block.n_crossings for leaf in layout.flat.leaves)


class CrossingLayout:
    """Where each block's crossing functions sit in the vector ``z`` of all of them.

    Attributes
    ----------
    entries : list of (int, slice)
        Leaf index and its slice of ``z``, in leaf order.
    size : int
        Number of crossing functions.
    """

    def __init__(self, layout):
        self.entries, start = [], 0
        for i, leaf in enumerate(layout.flat.leaves):
            count = leaf.block.n_crossings
            if count:
                self.entries.append((i, slice(start, start + count)))
                start += count
        self.size = start
        self.owner = np.zeros(start, dtype=np.int64)
        for i, where in self.entries:
            self.owner[where] = i

    def values(self, layout, t: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Every crossing function at ``(t, x)`` with the signals `y` there."""
        z = np.zeros(self.size)
        leaves = layout.flat.leaves
        for i, where in self.entries:
            block = leaves[i].block
            out = np.full(where.stop - where.start, np.nan)
            try:
                block.type.crossings(t, x[layout.state_slice(i)], y[layout.gathers[i]],
                                     block.params, out)
            except ARITHMETIC_ERRORS as error:
                if not arithmetic_failure(error):
                    raise
            z[where] = out
        return z


class ModalEngine(PythonEngine):
    """The python engine with the modes held: a block type's ``mode_output`` replaces
    its ``output``, reading ``signs[its slice]`` (the signs of its crossing functions
    at the latest major step). Blocks inside a marked algebraic loop are evaluated as
    written."""

    def __init__(self, layout, crossing_layout: CrossingLayout, inputs=None):
        super().__init__(layout, inputs)
        self.signs = np.zeros(crossing_layout.size)
        #: False: the blocks' outputs as written (no mode yet: before the first
        #: major step)
        self.holding = True
        where = dict(crossing_layout.entries)
        order = [entry[0] for entry in layout.flat.order if not isinstance(entry, LoopGroup)]
        for k, i in enumerate(order):
            kind = layout.flat.leaves[i].block.type
            if kind.mode_output is None or i not in where:
                continue
            old = self._steps[k]
            moded = _moded(kind.mode_output, old[0], self, where[i])
            self._steps[k] = (moded, *old[1:])
            self._plan = [self._steps[k] if step is old else step for step in self._plan]


def _leaving_signs(z_of, t_old: float, t_new: float) -> np.ndarray:
    """The signs with which crossing functions that are zero at `t_old` leave zero:
    at the first of the probe times ``t_old + 2**-k (t_new - t_old)`` (k = 40 down to
    1) where each is not zero (zero if none is). A function that leaves zero and comes
    back within the step (a ball bouncing off the floor in one solver step) is then
    seen crossing."""
    signs = None
    for k in range(40, 0, -1):
        probe = np.sign(z_of(t_old + (t_new - t_old) * 2.0 ** -k))
        signs = probe if signs is None else np.where(signs == 0, probe, signs)
        if np.all(signs != 0):
            break
    return signs


def _moded(mode_output, plain, engine, where):
    def output(t, x, u, p, y):
        if engine.holding:
            mode_output(t, x, u, p, engine.signs[where], y)
        else:
            plain(t, x, u, p, y)
    return output


class GiveUp(Exception):
    """Raised inside the derivative when a run exceeds its budget of steps or time."""

    def __init__(self, t: float, why: str):
        super().__init__(why)
        self.t, self.why = t, why


def budgeted_derivative(engine, u_of, step: float, initial_state) -> tuple:
    """The derivative a variable-step solver calls, ``fun(t, state)``, under the run's
    budget, and the budget (a dict whose ``t`` and ``state`` are the last evaluation's,
    for the message of a run that gives up): at most
    :data:`~beltsync.sim.semantics.MAX_EVALUATIONS_PER_STEP` evaluations since the
    solver last advanced by a whole `step`, and :data:`~beltsync.sim.semantics.MAX_SECONDS`
    of wall clock (LSODA spends its evaluations inside single steps, so the check is in
    the derivative itself); over either, :class:`GiveUp`."""
    started = clock.monotonic()
    budget = {"anchor": 0.0, "count": 0, "total": 0, "t": 0.0, "state": initial_state}
    limit = semantics.MAX_EVALUATIONS_PER_STEP

    def fun(t, state):
        if t >= budget["anchor"] + step:
            budget["anchor"], budget["count"] = t, 0
        budget["count"] += 1
        budget["total"] += 1
        budget["t"], budget["state"] = t, state
        if budget["count"] > limit:
            raise GiveUp(t, f"more than {limit} evaluations of the derivative within "
                            f"one step of {step:g} s")
        if budget["total"] % 1000 == 0 and clock.monotonic() - started > semantics.MAX_SECONDS:
            raise GiveUp(t, f"more than {semantics.MAX_SECONDS:g} s of computing")
        return engine.derivatives(t, state, u_of(t))
    return fun, budget


class _Ended(Exception):
    """The run ends: `reason`, `message` at `t`."""

    def __init__(self, reason: str, message: str, t: float):
        super().__init__(message)
        self.reason, self.message, self.t = reason, message, t


def run_crossings(rules: Rules, layout, engine, method: str, step: float,
                  stop_time: float, u_of, rtol: float, atol: float):
    """A variable-step run of `engine` (a :class:`ModalEngine`, or any engine of
    :mod:`beltsync.sim.engines`) with zero crossings located (module docstring).

    Returns
    -------
    Run
        With ``events``, ``event_times`` and ``event_blocks``.
    """
    crossing = CrossingLayout(layout)
    if type(engine) is PythonEngine:
        engine = ModalEngine(layout, crossing, engine.inputs)
    signs = getattr(engine, "signs", np.zeros(crossing.size))
    leaves = layout.flat.leaves
    # in data order (the layout's held blocks are), the order of sample hits
    with_crossings = {i for i, _ in crossing.entries}
    event_leaves = [h.leaf for h in layout.held if h.leaf in with_crossings]
    every_step = [h.leaf for h in layout.held if h.every_step]
    periodic = [h for h in layout.held if not h.every_step]
    spans = [steps for h in periodic for steps in (h.period_steps, h.offset_steps) if steps]
    segment = math.gcd(*spans) if spans else 100
    n_last, final_hit = step_count(stop_time, step)
    times, rows = [], []
    event_times, event_blocks = [], []
    fun, budget = budgeted_derivative(engine, u_of, step, layout.initial_state())

    def values(t, state):
        """(signals, crossing functions, stop condition's value) at (t, state)."""
        y = engine.signals(t, state, u_of(t))
        z = crossing.values(layout, t, state, y)
        g = rules.value(y) if rules.active and t >= rules.after else 1.0
        return y, z, g

    def log(t, state):
        y = engine.signals(t, state, u_of(t))
        times.append(float(t))
        rows.append(y[rules.log_index])
        verdict = rules.verdict(layout, float(t), state, y)
        if verdict is not None:
            raise _Ended(*verdict, float(t))

    # blocks refreshed at every major step that have no crossings of their own (a
    # memory, a merge): the event iteration does not hold them, each major step does
    # (once per major step: a memory held twice at one time would pass its input on)
    plain_every = {i for i in every_step if i not in with_crossings}
    held_at = [None]        # the time of their latest hold

    def major(t, state, hits):
        """The major step at `t`: the modes there (the event iteration), then the
        sample hits of `hits` and of the blocks refreshed at every major step without
        crossings of their own (unless already held at `t`), and the event iteration
        again."""
        state = iterate(t, state)
        chosen = set(hits) | (plain_every if held_at[0] != t else set())
        held_at[0] = t
        ordered = [h.leaf for h in layout.held if h.leaf in chosen]     # data order
        if ordered:
            state = iterate(t, engine.hold(t, state, u_of(t), ordered))
        return state

    def iterate(t, state):
        """The event iteration at `t`: holds of the blocks with crossings and the
        modes read again, until neither changes."""
        u = u_of(t)
        for _ in range(MAX_EVENT_ITERATIONS):
            y = engine.signals(t, state, u)
            new_signs = np.sign(crossing.values(layout, t, state, y))
            new_state = engine.hold(t, state, u, event_leaves) if event_leaves else state
            same = (np.array_equal(new_signs, signs, equal_nan=True)
                    and np.array_equal(new_state, state, equal_nan=True))
            signs[:] = new_signs
            state = new_state
            if same:
                break
        return state

    def crossed(ref, z_new, g_old, g_new):
        """Indices of the crossing functions whose sign left `ref`, and whether the
        stop condition came to hold."""
        changed = np.flatnonzero((ref != 0) & (np.sign(z_new) != ref))
        return changed, bool(g_old > 0 and g_new <= 0)

    def locate(dense, t_old, t_new, ref, g_old):
        """The bracket ``(lo, hi)`` of the earliest sign change, with the crossing
        functions that changed at `hi` and whether the condition holds there."""
        lo, hi = t_old, t_new
        while hi - lo > tolerance(hi):
            mid = 0.5 * (lo + hi)
            if mid <= lo or mid >= hi:
                break
            _, z, g = values(mid, dense(mid))
            changed, condition = crossed(ref, z, g_old, g)
            if changed.size or condition:
                hi = mid
            else:
                lo = mid
        _, z, g = values(hi, dense(hi))
        changed, condition = crossed(ref, z, g_old, g)
        return lo, hi, changed, condition

    x = layout.initial_state()
    reason, message, t_end = ("stop_time", f"reached the stop time t = {stop_time:.10g} s",
                              stop_time)
    consecutive, last_event = 0, -math.inf
    n, t = 0, 0.0
    with quiet():
        # the first modes: the signs of the crossings with the blocks as written
        if hasattr(engine, "holding"):
            engine.holding = False
            y0 = engine.signals(0.0, x, u_of(0.0))
            signs[:] = np.sign(crossing.values(layout, 0.0, x, y0))
            engine.holding = True
        try:
            x = major(0.0, x, [h.leaf for h in periodic if h.hit(0)])
            log(0.0, x)
            while n < n_last:
                n_next = min(n_last, n + segment)
                t_segment = min(n_next * step, stop_time)
                solver = _METHODS[method](fun, t, x, t_segment, rtol=rtol, atol=atol)
                _, z_old, g_old = values(t, x)
                next_log = n + 1
                while True:
                    t_old = solver.t
                    solver.step()
                    if solver.status == "failed":
                        t_fail = float(budget["t"])
                        raise _Ended("failed", f"{method} gave up at t = {t_fail:.10g} s: "
                                     f"{str(solver.message).rstrip('.')}"
                                     f"{largest_state(layout, budget['state'])}", t_fail)
                    t_new, x_new = solver.t, solver.y
                    dense = solver.dense_output()
                    _, z_new, g_new = values(t_new, x_new)
                    ref = np.sign(z_old)
                    zero = np.flatnonzero((ref == 0) & (np.sign(z_new) != 0))
                    if zero.size:
                        ref[zero] = _leaving_signs(lambda s: values(s, dense(s))[1][zero],
                                                   t_old, t_new)
                    changed, condition = crossed(ref, z_new, g_old, g_new)
                    t_cut = t_new
                    if changed.size or condition:
                        _, t_cut, changed, condition = locate(dense, t_old, t_new, ref,
                                                              g_old)
                    # the grid's rows inside the step (the segment's end after its
                    # major step)
                    while next_log < n_next and next_log * step < t_cut:
                        t_log = next_log * step
                        log(t_log, dense(t_log))
                        next_log += 1
                    if condition:
                        x = dense(t_cut)
                        log(t_cut, x)
                        raise _Ended("condition", f"{rules.text} at t = {t_cut:.10g} s",
                                     t_cut)
                    if changed.size:
                        x, t = dense(t_cut), float(t_cut)
                        owner = leaves[int(crossing.owner[changed[0]])].path
                        event_times.append(t)
                        event_blocks.append(owner)
                        consecutive = consecutive + 1 if t - last_event <= ZENO_SPACING else 0
                        last_event = t
                        if consecutive >= ZENO_LIMIT:
                            raise _Ended("chattering", f"{ZENO_LIMIT} consecutive zero "
                                         f"crossings less than {ZENO_SPACING:g} s apart, "
                                         f"the last of block {owner!r} at t = {t:.10g} s "
                                         "(chattering or Zeno behaviour)", t)
                        x = major(t, x, [])
                        if t >= t_segment:
                            break
                        solver = _METHODS[method](fun, t, x, t_segment, rtol=rtol,
                                                  atol=atol)
                        _, z_old, g_old = values(t, x)
                        continue
                    z_old, g_old = z_new, g_new
                    if every_step and t_new < t_segment:
                        # every accepted step is a major step of the blocks refreshed
                        # at every major step; the solver restarts if one changed
                        held = engine.hold(t_new, x_new, u_of(t_new), every_step)
                        held_at[0] = t_new
                        if not np.array_equal(held, x_new, equal_nan=True):
                            x, t = major(t_new, held, []), float(t_new)
                            solver = _METHODS[method](fun, t, x, t_segment, rtol=rtol,
                                                      atol=atol)
                            _, z_old, g_old = values(t, x)
                            continue
                    if solver.status == "finished":
                        x = solver.y
                        break
                n, t = n_next, t_segment
                hits = ([h.leaf for h in periodic if h.hit(n)]
                        if n < n_last or final_hit else [])
                x = major(t, x, hits)
                log(t, x)
        except GiveUp as stop:
            reason, t_end = "failed", float(stop.t)
            message = (f"{method} gave up at t = {stop.t:.10g} s after {stop.why}"
                       f"{largest_state(layout, budget['state'])}")
        except _Ended as end:
            reason, message, t_end = end.reason, end.message, end.t
    result = make_result(rules, times, rows, reason, t_end, message, method, step, x,
                         engine.name)
    result.events = len(event_times)
    result.event_times = np.asarray(event_times, dtype=float)
    result.event_blocks = event_blocks
    return result


def largest_state(layout, state) -> str:
    """``"; largest state ... in block ..."``: where a diverging run was heading."""
    state = np.asarray(state, dtype=float)
    if state.size == 0:
        return ""
    magnitude = np.where(np.isfinite(state), np.abs(state), np.inf)
    where = int(np.argmax(magnitude))
    leaf = int(np.searchsorted(layout.x_offsets, where, side="right")) - 1
    return (f"; largest state {state[where]:.6g} in block "
            f"{layout.flat.leaves[leaf].path!r}")
