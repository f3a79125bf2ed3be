"""Variable-step runs (``RK45``, ``DOP853``, ``LSODA``) with the fixed-step rules.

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
import time as clock

import numpy as np
from scipy.integrate import solve_ivp

from beltsync.sim import semantics
from beltsync.sim.engines import quiet
from beltsync.sim.semantics import Rules, make_result, step_count

__all__ = ["run_variable", "SEGMENT_STEPS"]

#: Steps per scipy call when no block has held states (a solver that gives up ends
#: its segment: the rows logged so far in that segment are lost with it).
SEGMENT_STEPS = 100


class _GiveUp(Exception):
    """Raised inside the derivative when a run exceeds its budget of steps or time."""

    def __init__(self, t: float, why: str):
        super().__init__(why)
        self.t, self.why = t, why


def run_variable(rules: Rules, layout, engine, method: str, step: float,
                 stop_time: float, u_of, rtol: float, atol: float):
    """Run `engine` with scipy's `method` (see the module docstring).

    Returns
    -------
    SimulationResult
    """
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
    started = clock.monotonic()
    # the budget: evaluations since the solver last advanced by a whole step, and the
    # wall clock (LSODA spends its evaluations inside single steps, so the check is
    # in the derivative itself)
    budget = {"anchor": 0.0, "count": 0, "total": 0, "t": 0.0, "state": x}
    limit = semantics.MAX_EVALUATIONS_PER_STEP

    def fun(t, state):
        if t >= budget["anchor"] + step:
            budget["anchor"], budget["count"] = t, 0
        budget["count"] += 1
        budget["total"] += 1
        budget["t"], budget["state"] = t, state
        if budget["count"] > limit:
            raise _GiveUp(t, f"more than {limit} evaluations of the derivative within "
                             f"one step of {step:g} s")
        if budget["total"] % 1000 == 0 and clock.monotonic() - started > semantics.MAX_SECONDS:
            raise _GiveUp(t, f"more than {semantics.MAX_SECONDS:g} s of computing")
        return engine.derivatives(t, state, u_of(t))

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
            except _GiveUp as stop:
                reason, t_end = "failed", float(stop.t)
                message = (f"{method} gave up at t = {stop.t:.10g} s after {stop.why}"
                           f"{_largest(layout, budget['state'])}")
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
                           f"{sol.message.rstrip('.')}{_largest(layout, budget['state'])}")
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


def _largest(layout, state) -> str:
    """``"; largest state ... in block ..."``: where a diverging run was heading."""
    state = np.asarray(state, dtype=float)
    if state.size == 0:
        return ""
    magnitude = np.where(np.isfinite(state), np.abs(state), np.inf)
    where = int(np.argmax(magnitude))
    leaf = int(np.searchsorted(layout.x_offsets, where, side="right")) - 1
    return (f"; largest state {state[where]:.6g} in block "
            f"{layout.flat.leaves[leaf].path!r}")
