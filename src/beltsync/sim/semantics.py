"""What a simulation step means, on every engine: Simulink's fixed-step semantics.

One major step from ``t_n = n * step`` (``n`` an integer counter, never a summed time):

1. the sample hits of step ``n`` (the blocks with held states whose period in steps
   divides ``n``), as Simulink's single-tasking mode: first the *outputs*, block after
   block in the diagram's data order (:func:`beltsync.sim.layout.hit_order`, the
   evaluation order ``beltsync check`` prints), each sampled block's ``hold`` called
   on the signals as they are once the blocks before it have taken their hits, so a
   sampled block with feedthrough sees what its upstream sampled blocks computed at
   this hit; then the *updates*: every hit block's ``hold`` again, from its state
   before the hit and the signals at ``t_n`` now complete (a block without
   feedthrough, such as a unit delay in a feedback loop, reads an input that is only
   computed after its output). Held values then stay fixed for the whole step. The
   rule is :func:`take_hits`; the compiled engine generates the same rule as one
   pass over the data order (:mod:`beltsync.sim.codegen`);
2. the signals at ``t_n`` are logged; then, in this order, a NaN or Inf in the state
   or any signal, a raised ``fail_on`` flag (value > 0.5), or the stop condition (if
   ``t_n >= after``) ends the run at ``t_n``;
3. the solver takes the step (all stages see the same held values; a block function
   that fails on arithmetic gives NaN or Inf, as compiled code does, and the next
   step start reports it);
4. the stop condition's signal is evaluated at the step's end; if the condition holds
   there (and ``t + h >= after``) its crossing is located inside the step on the
   solver's dense output (to :data:`EVENT_XTOL`) by :func:`locate_crossing`, and the
   run ends there, with the signals there logged last.

A sampled block's ``hold`` writes all its held states at once, the outputs' memory
among them; the two calls of rule 1 give the same outputs because an output's value at
a hit depends only on the inputs it declares as feedthrough, which data order computes
before it. Its outputs' ``feedthrough`` therefore lists the inputs they read *at a
hit* (a zero-order hold's ``y`` feeds through ``u``; a unit delay's does not), and a
loop through sampled blocks with feedthrough and no delay is an algebraic loop, refused
when the diagram is loaded.

The stop time ends the run with its signals logged; if it is a whole number of steps
it is a step start like any other, so its sample hits are taken first (a shorter run is
then exactly the beginning of a longer one).

The loop itself is :func:`beltsync.sim.steploop.run`, one text that the compiled
engine compiles and the python and reference engines run as Python; this module holds
what surrounds it: the run's settings as the loop takes them (:class:`Rules`), and the
end of a run (:func:`finish`: the stop reason, its one-line message, the crossing).
Variable-step solvers (:mod:`beltsync.sim.variable`) keep the same rules on the same
grid of steps and use :meth:`Rules.verdict` for the checks of 2.

Stop reasons (:attr:`Run.stop_reason`), one vocabulary for every engine
and solver:

``stop_time``
    the stop time was reached;
``condition``
    the diagram's stop condition held;
``flag``
    a ``fail_on`` flag was raised;
``nonfinite``
    a NaN or Inf in the state or a signal (overflow, division by zero, a math
    function out of its domain), named by block;
``failed``
    an algebraic loop's Newton solve gave up (:mod:`beltsync.sim.loops`), or
    a variable-step solver gave up (its step size underflowed, it needed more than
    :data:`MAX_EVALUATIONS_PER_STEP` evaluations of the derivative to advance by one
    step, or the run took more than :data:`MAX_SECONDS` seconds);
``chattering``
    a variable-step run with zero crossings located more than
    :data:`beltsync.sim.crossings.ZENO_LIMIT` consecutive crossings, each within
    :data:`beltsync.sim.crossings.ZENO_SPACING` of the one before (a Zeno or
    chattering model: a bouncing ball coming to rest, a relay without hysteresis).
"""

from __future__ import annotations

import math

import numpy as np

from beltsync.numerics import dense_output
from beltsync.sim import steploop
from beltsync.sim.layout import Layout
from beltsync.sim.results import Run

__all__ = ["STOP_REASONS", "TROUBLE_REASONS", "EVENT_XTOL", "MAX_EVALUATIONS_PER_STEP",
           "MAX_SECONDS", "Rules", "step_count", "trouble_message", "locate_crossing",
           "finish", "ending", "make_result", "take_hits"]

#: Every stop reason, with what it means (see the module docstring).
STOP_REASONS = {
    "stop_time": "the stop time was reached",
    "condition": "the diagram's stop condition held",
    "flag": "a fail_on flag was raised",
    "nonfinite": "a NaN or Inf in the state or a signal",
    "failed": "a variable-step solver or an algebraic loop's solve gave up",
    "chattering": "too many consecutive zero crossings too close together (Zeno)",
}

#: The stop reasons of a run that ended in trouble (``beltsync simulate`` exits with
#: status 3 after one line naming the block, signal and time; README "What is promised").
TROUBLE_REASONS = frozenset({"flag", "nonfinite", "failed", "chattering"})

#: Absolute tolerance (s) to which a crossing is located inside its step.
EVENT_XTOL = 1e-14

#: Variable-step solvers: evaluations of the derivative allowed while the solver
#: advances by one logged step; more end the run as ``failed`` (a smooth problem
#: needs a handful; LSODA approaching a blow-up takes ever smaller steps).
MAX_EVALUATIONS_PER_STEP = 20_000

#: Variable-step solvers: wall-clock seconds allowed per run before it ends as ``failed``.
MAX_SECONDS = 300.0


def step_count(stop_time: float, step: float) -> tuple[int, bool]:
    """``(n_last, final_hit)``: the run's last step index ``n_last`` (its time is the
    stop time), and whether the stop time is on the step grid, ``n_last * step`` (to
    1e-9 of a step), so that it is a sample hit like any other step start."""
    ratio = stop_time / step
    n_last = max(1, int(math.ceil(ratio - 1e-9)))
    return n_last, abs(ratio - n_last) <= 1e-9


class Rules:
    """A model's stop condition, flags, logged signals and seed, as the loop takes
    them (no reference to the model itself: caches keyed by the model hold this).

    Attributes
    ----------
    stop_index : int
        Index into the signal vector of the stop signal, -1 without a condition.
    stop_port : tuple or None
        ``(leaf index, output port)`` of the stop signal, None without a condition.
    sign, threshold, after : float
        The condition holds when ``sign * (y[stop_index] - threshold) <= 0`` and
        ``t >= after`` (s).
    text : str
        The condition as text (``decay.y < 0.5``).
    flags : list of (int, str)
        Signal index and text of each ``fail_on`` flag.
    log_index : ndarray of int64
        The logged signals' indices, label after label.
    columns : dict
        Label -> its columns in the logged table.
    seed : int or None
        The diagram's seed.
    zero_crossing : bool
        Whether a variable-step run locates zero crossings (the solver block's
        ``zero_crossing``; :mod:`beltsync.sim.crossings`).
    """

    def __init__(self, model, layout: Layout):
        stop = model.stop
        self.stop_index, self.sign, self.threshold, self.after = -1, 1.0, 0.0, 0.0
        self.text = ""
        self.stop_port = None
        if stop is not None:
            self.stop_index = int(layout.signal_index(stop.signal)[0])
            self.stop_port = (layout.flat.index(stop.signal.leaf), stop.signal.port)
            self.sign = 1.0 if stop.direction == "below" else -1.0
            self.threshold, self.after = float(stop.threshold), float(stop.after)
            self.text = (f"{stop.signal.text} {'<' if stop.direction == 'below' else '>'}"
                         f" {stop.threshold:g}")
        self.flags = [(int(layout.signal_index(f)[0]), f.text) for f in model.fail_on]
        self.flag_index = np.array([i for i, _ in self.flags], dtype=np.int64)
        self.log_index = (np.concatenate([index for index, _ in layout.log.values()])
                          .astype(np.int64) if layout.log else np.zeros(0, dtype=np.int64))
        self.columns, start = {}, 0
        for label, (_, size) in layout.log.items():
            self.columns[label] = (np.arange(start, start + size), size)
            start += size
        self.zero_crossing = bool(getattr(getattr(model, "solver", None), "zero_crossing",
                                          True))
        seed = model.params.get("seed")
        self.seed = int(seed) if isinstance(seed, float) else seed

    @property
    def active(self) -> bool:
        """Whether the model has a stop condition."""
        return self.stop_index >= 0

    def value(self, y: np.ndarray) -> float:
        """Negative or zero when the condition holds (for the signals `y`)."""
        return self.sign * (y[self.stop_index] - self.threshold)

    def loop_arguments(self) -> tuple:
        """``(log_index, stop_index, stop_sign, threshold, after, flag_index)`` of
        :func:`beltsync.sim.steploop.run`."""
        return (self.log_index, self.stop_index, self.sign, self.threshold, self.after,
                self.flag_index)

    def verdict(self, layout: Layout, t: float, x: np.ndarray, y: np.ndarray):
        """``(reason, message)`` if the row ``(t, x, y)`` at a step start ends the run
        (step 2 of the module docstring), else None."""
        if not (np.isfinite(x).all() and np.isfinite(y).all()):
            return "nonfinite", trouble_message(layout, x, y, t)
        raised = [text for index, text in self.flags if y[index] > 0.5]
        if raised:
            return "flag", f"{raised[0]} was raised at t = {t:.10g} s"
        if self.active and t >= self.after and self.value(y) <= 0:
            return "condition", f"{self.text} at t = {t:.10g} s"
        return None


def take_hits(t: float, x: np.ndarray, u, hits: list, signals, hold_block,
              reads_signals) -> np.ndarray:
    """The state after the sample hits of the leaves `hits` (in data order) at time
    `t`: rule 1 of the module docstring.

    Parameters
    ----------
    t : float
        The hit's time (s).
    x : ndarray
        The state before the hits, shape ``(n_states,)``; not changed.
    u : ndarray
        The diagram inputs at `t`.
    hits : list of int
        The leaves with a hit, in data order.
    signals : callable
        ``signals(t, x, u) -> y``, every signal.
    hold_block : callable
        ``hold_block(i, t, x, y, x_new)``: leaf ``i``'s ``hold`` from its state in
        `x` and its inputs in `y`, written into its held states in `x_new`.
    reads_signals : callable
        ``reads_signals(i)``: whether leaf ``i`` has inputs (one without reads no
        signal, so its hit needs no evaluation).

    Returns
    -------
    ndarray
        The new state, shape ``(n_states,)``.
    """
    x_new = np.array(x, dtype=float)
    y = None
    reading = [i for i in hits if reads_signals(i)]
    for i in hits:                 # the outputs, in data order
        if reads_signals(i):
            y = signals(t, x_new, u)
        hold_block(i, t, x, y, x_new)
    if reading:                    # the updates, from the signals at t now complete
        y = signals(t, x_new, u)
        for i in reading:
            hold_block(i, t, x, y, x_new)
    return x_new


def trouble_message(layout: Layout, x: np.ndarray, y: np.ndarray, t: float) -> str:
    """One line naming the block and values if `x` or `y` is not finite, else ''.

    A non-finite state is named first (its block's outputs follow from it); else the
    first block, in evaluation order, whose output is non-finite though its inputs
    are finite (where the trouble starts), else the first with a non-finite output.
    """
    if np.isfinite(x).all() and np.isfinite(y).all():
        return ""
    leaves = layout.flat.leaves
    for i, leaf in enumerate(leaves):
        xs = x[layout.state_slice(i)]
        if not np.isfinite(xs).all():
            return (f"non-finite state in block {leaf.path!r} at t = {t:.10g} s: "
                    f"{np.array2string(xs, precision=6)}")
    order = list(dict.fromkeys(i for i, _ in layout.flat.steps()))
    order += [i for i in range(len(leaves)) if i not in order]
    bad = [i for i in order if not np.isfinite(y[layout.output_slice(i)]).all()]
    if not bad:
        return f"non-finite diagram input at t = {t:.10g} s"
    first = next((i for i in bad if np.isfinite(y[layout.gathers[i]]).all()), bad[0])
    ys, inputs = y[layout.output_slice(first)], y[layout.gathers[first]]
    return (f"non-finite output of block {leaves[first].path!r} at t = {t:.10g} s: "
            f"{np.array2string(ys, precision=6)} (inputs "
            f"{np.array2string(inputs, precision=6)})")


def locate_crossing(rules: Rules, engine, tableau, t: float, x: np.ndarray, h: float,
                    stages: np.ndarray, x_new: np.ndarray, u_of):
    """Where the stop condition first holds inside the step ``[t, t + h]``.

    It does not hold at ``t`` (or is not armed) and holds at ``t + h``; the crossing
    is the root of the condition's value on the step's dense output, found by
    :func:`scipy.optimize.brentq` to :data:`EVENT_XTOL`, no earlier than ``after``.

    Returns
    -------
    time : float
        The crossing (s).
    state, signals : ndarray
        The state and the signals there.
    """
    f_new = None if tableau.fsal else engine.derivatives(t + h, x_new, u_of(t + h))
    sol = dense_output(tableau, t, x, h, stages, x_new, f_new)
    start = max(t, rules.after)

    def g(time):
        return rules.value(engine.signals(time, sol(time), u_of(time)))

    if start >= t + h or g(start) <= 0:
        time = start if start < t + h else t + h
    else:
        from scipy.optimize import brentq    # scipy.optimize: once a crossing is found
        time = brentq(g, start, t + h, xtol=EVENT_XTOL, rtol=4 * np.finfo(float).eps)
    state = x_new if time == t + h else sol(time)
    return time, state, engine.signals(time, state, u_of(time))


def finish(rules: Rules, layout: Layout, engine, tableau, outcome, u_of, *, method: str,
           step: float, stop_time: float) -> Run:
    """The result of :func:`beltsync.sim.steploop.run`'s `outcome`: the stop reason,
    its message, and for a crossing inside the last step its located row.

    `engine` gives ``signals(t, x, u)`` and ``derivatives(t, x, u)`` (arrays) for the
    crossing and the messages; `u_of(t)` the inputs."""
    status, rows, times, table, x, x_new, k, t, hh = outcome
    times, table = times[:rows], table[:rows]
    reason, t_end, message, crossing, x = ending(rules, layout, engine, tableau, status,
                                                 x, x_new, k, t, hh, u_of, stop_time)
    if crossing is not None:
        times = np.append(times, t_end)
        table = np.vstack([table, crossing[rules.log_index][None, :]])
    return make_result(rules, times, table, reason, t_end, message, method, step, x,
                       engine.name)


def ending(rules: Rules, layout: Layout, engine, tableau, status: int, x, x_new, k,
           t: float, hh: float, u_of, stop_time: float):
    """How a run of the step loop ended, from its status and last step (see
    :func:`finish`).

    Returns
    -------
    reason : str
        One of :data:`STOP_REASONS`.
    t_end : float
        The stop time (s).
    message : str
        One line.
    crossing : ndarray or None
        The signals at a crossing located inside the last step (their row is logged
        last), else None.
    state : ndarray
        The state at `t_end`.
    """
    reason, t_end, message = ("stop_time", stop_time,
                              f"reached the stop time t = {stop_time:.10g} s")
    crossing = None
    if status == steploop.CONDITION_AT_START:
        reason, t_end, message = "condition", t, f"{rules.text} at t = {t:.10g} s"
    elif status == steploop.CONDITION_IN_STEP:
        t_end, x, crossing = locate_crossing(rules, engine, tableau, t, x, hh, k, x_new,
                                             u_of)
        reason, message = "condition", f"{rules.text} at t = {t_end:.10g} s"
    elif status in (steploop.NONFINITE, steploop.FLAG):
        reason, message = rules.verdict(layout, t, x, engine.signals(t, x, u_of(t)))
        t_end = t
    return reason, t_end, message, crossing, x


def make_result(rules: Rules, times, table, reason: str, t_end: float, message: str,
                method: str, step: float, x, engine: str) -> Run:
    """A :class:`Run` from the logged `table` (shape ``(n_times,
    n_logged_columns)``, the columns of ``rules.columns``) at `times`."""
    table = np.asarray(table, dtype=float).reshape(len(times), rules.log_index.size)
    signals = {}
    for label, (columns, size) in rules.columns.items():
        values = table[:, columns]
        signals[label] = values[:, 0] if size == 1 else values
    return Run(np.asarray(times, dtype=float), signals, reason, float(t_end),
                            message, method, step, rules.seed, engine,
                            np.asarray(x, dtype=float))
