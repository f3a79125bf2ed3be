"""Variable-step runs (``RK45``, ``DOP853``, ``LSODA``) with the fixed-step rules.

Zero crossings declared by blocks are located by :mod:`beltsync.sim.crossings` (this
module's loop is the one without them, or with ``zero_crossing: off``). Otherwise
scipy integrates between sample hits (segments of the greatest common divisor of the
sample periods and offsets, in steps, so that every hit starts a segment; the hits
themselves are taken in data order by the rule of the fixed-step loop,
:func:`beltsync.sim.semantics.take_hits`; :data:`SEGMENT_STEPS` steps
without held states) and the run is logged on the same
grid of ``step`` seconds as a fixed-step run. At every logged time the checks of a
step start (:meth:`beltsync.sim.semantics.Rules.verdict`: non-finite values, flags,
the stop condition) end the run as they do on the fixed-step loop; the condition's
crossing between logged times is located by scipy's event location.

A solver that gives up ends the run as ``failed`` with one line naming the time (and
the block with the largest state): scipy's own failure (its step size fell below the
spacing of floating-point numbers), more than
:data:`~beltsync.sim.semantics.MAX_EVALUATIONS_PER_STEP` evaluations of the derivative
while the solver advances by one logged step, or more than
:data:`~beltsync.sim.semantics.MAX_SECONDS` seconds of wall-clock time in all (LSODA on
a diverging loop otherwise takes ever smaller steps for minutes).
"""

from __future__ import annotations

import math

from scipy.integrate import solve_ivp

from beltsync.sim.crossings import (GiveUp, budgeted_derivative, has_crossings,
                                    largest_state, run_crossings)
from beltsync.sim.engines import quiet
from beltsync.sim.semantics import Rules, make_result, step_count

__all__ = ["run_variable", "SEGMENT_STEPS"]

#: Steps per scipy call when no block has held states (a solver that gives up ends
#: its segment: the rows logged so far in that segment are lost with it).
SEGMENT_STEPS = 100


def run_variable(rules: Rules, layout, engine, method: str, step: float,
                 stop_time: float, u_of, rtol: float, atol: float):
    """Run `engine` with scipy's `method` (see the module docstring).

    A model with zero-crossing functions (and ``zero_crossing`` on, the default) runs
    with them located (:func:`beltsync.sim.crossings.run_crossings`).

    Returns
    -------
    Run
    """
    if getattr(rules, "zero_crossing", True) and has_crossings(layout):
        return run_crossings(rules, layout, engine, method, step, stop_time, u_of, rtol,
                             atol)
    periods = [steps for h in layout.held for steps in (h.period_steps, h.offset_steps)
               if steps]
    # every hit starts a segment; without hits, segments of SEGMENT_STEPS, so that a
    # solver giving up loses at most one segment's rows
    segment = math.gcd(*periods) if periods else SEGMENT_STEPS
    n_last, final_hit = step_count(stop_time, step)
    x = layout.initial_state()
    times, rows = [], []
    reason, message, t_end = ("stop_time", f"reached the stop time t = {stop_time:.10g} s",
                              stop_time)
    fun, budget = budgeted_derivative(engine, u_of, step, x)

    def log(t, state):
        y = engine.signals(t, state, u_of(t))
        times.append(float(t))
        rows.append(y[rules.log_index])
        return rules.verdict(layout, float(t), state, y)

    events = None
    if rules.active:
        def event(t, state):
            if t < rules.after:
                return 1.0
            return rules.value(engine.signals(t, state, u_of(t)))
        event.terminal = True
        event.direction = -1
        events = event

    n = 0
    with quiet():
        while True:
            t0 = min(n * step, stop_time)
            hits = [h.leaf for h in layout.hits(n)] if n < n_last or final_hit else []
            if hits:
                x = engine.hold(t0, x, u_of(t0), hits)
            if times and times[-1] == t0:    # the segment's first row: new held values
                times.pop()
                rows.pop()
            verdict = log(t0, x)
            if verdict is not None:
                (reason, message), t_end = verdict, t0
                break
            if n >= n_last:
                break
            n_next = min(n_last, n + segment)
            t1 = min(n_next * step, stop_time)
            grid = [min(k * step, stop_time) for k in range(n, n_next + 1)]
            try:
                sol = solve_ivp(fun, (t0, t1), x, method=method, t_eval=grid, rtol=rtol,
                                atol=atol, events=events, dense_output=True)
            except GiveUp as stop:
                reason, t_end = "failed", float(stop.t)
                message = (f"{method} gave up at t = {stop.t:.10g} s after {stop.why}"
                           f"{largest_state(layout, budget['state'])}")
                break
            ended = False
            for k, t in enumerate(sol.t):
                if t <= times[-1]:
                    continue
                x = sol.y[:, k]
                verdict = log(t, x)
                if verdict is not None:
                    (reason, message), t_end, ended = verdict, float(t), True
                    break
            if ended:
                break
            if sol.status == -1:
                t_fail = float(budget["t"])
                reason, t_end = "failed", t_fail
                message = (f"{method} gave up at t = {t_fail:.10g} s: "
                           f"{sol.message.rstrip('.')}{largest_state(layout, budget['state'])}")
                break
            if sol.status == 1 and sol.t_events[0].size:
                t_hit = float(sol.t_events[0][0])
                x = sol.sol(t_hit)
                log(t_hit, x)
                reason, t_end = "condition", t_hit
                message = f"{rules.text} at t = {t_hit:.10g} s"
                break
            x = sol.y[:, -1]
            n = n_next
    return make_result(rules, times, rows, reason, t_end, message, method, step, x,
                       engine.name)
