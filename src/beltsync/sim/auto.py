"""``engine="auto"``: the first result without waiting for a compile.

A diagram structure the fast path has compiled before (in this process, or in the disk
cache by an earlier process or ``beltsync compile``) runs compiled. One it has not
compiled runs on the python engine when that is expected to be quicker than compiling,
from the run's step count and the python engine's cost per step, measured on the run at
hand: the difference between its first :data:`PROBE_STEPS` and first three times as
many steps, each a run of its own (a few milliseconds; a run of no more steps than
four probes is simply run on the python engine):

- if the whole run (every step to the stop time) is expected to take no longer than
  the compile (:func:`compile_estimate`), it runs on the python engine;
- if it would take longer but may end sooner (a stop condition or ``fail_on`` flags),
  it runs on the python engine with the compile's estimate as its budget; a run that
  outgrows it is abandoned, and the structure compiled and run compiled;
- otherwise it is compiled.

A structure run on the python engine :data:`REPEATS` times in one process is compiled
at its next run: a caller running it again and again (a study, a sweep) is better off
with the compile.

Nothing is compiled in the background: ``beltsync compile FILE`` (or a run with
``engine="compiled"``) compiles a structure for the runs after it. The estimates are
what this machine measured (see :func:`compile_estimate`); a slower or busier machine
scales both sides alike.
"""

from __future__ import annotations

import time
from beltsync.sim.cache import generated_source, is_compiled, source_digest
from beltsync.sim.semantics import step_count

__all__ = ["choose", "compile_estimate", "PROBE_STEPS", "OverBudget", "budgeted"]

#: Steps of the python engine timed to estimate its cost per step.
PROBE_STEPS = 10

#: Python-engine runs of one structure in a process after which it is compiled.
REPEATS = 2

_PYTHON_RUNS: dict = {}     # generated module digest -> python-engine runs chosen


def compile_estimate(n_leaves: int) -> float:
    """Seconds to compile a structure of `n_leaves` primitive blocks that is in no
    cache: measured on a 2-core machine, 10 s for the 5 blocks of the DC motor
    example and 21 s for the 13 of the engagement (first run with an empty cache,
    imports excluded), i.e. about 4 s plus 1.3 s a block."""
    return 4.0 + 1.3 * n_leaves


class OverBudget(Exception):
    """A python-engine run passed its budget (see :func:`budgeted`)."""


def budgeted(functions: dict, seconds: float) -> dict:
    """The step loop's `functions` (``steploop.bind``'s), raising :class:`OverBudget`
    from ``signals_into`` (called once per step) once `seconds` have passed."""
    deadline = time.perf_counter() + seconds
    signals_into = functions["signals_into"]

    def checked(t, x, u, P, y, w):
        if time.perf_counter() > deadline:
            raise OverBudget
        return signals_into(t, x, u, P, y, w)

    return {**functions, "signals_into": checked}


def choose(model, layout, method: str, step: float, stop_time: float, probe) -> tuple:
    """``("compiled", None)`` or ``("python", budget)`` for a run of `model` (see the
    module docstring); `probe(n)` runs the first `n` steps on the python engine.
    ``budget`` is None for a run expected to finish within the compile's estimate, or
    the seconds after which to give up on the python engine."""
    if is_compiled(model, layout):
        return "compiled", None
    digest = source_digest(generated_source(model, layout))
    if _PYTHON_RUNS.get(digest, 0) >= REPEATS:
        return "compiled", None
    choice = _choose(model, layout, step, stop_time, probe)
    if choice[0] == "python":
        _PYTHON_RUNS[digest] = _PYTHON_RUNS.get(digest, 0) + 1
    return choice


def _choose(model, layout, step, stop_time, probe) -> tuple:
    n_last, _ = step_count(stop_time, step)
    compile_s = compile_estimate(len(layout.flat.leaves))
    if n_last <= 4 * PROBE_STEPS:
        return "python", None
    # the difference of two runs: what a run costs besides its steps cancels
    times = []
    for steps in (PROBE_STEPS, 3 * PROBE_STEPS):
        start = time.perf_counter()
        probe(steps)
        times.append(time.perf_counter() - start)
    per_step = max(times[1] - times[0], 0.0) / (2 * PROBE_STEPS)
    expected = per_step * n_last
    if expected <= compile_s:
        return "python", None
    if model.stop is not None or model.fail_on:
        return "python", compile_s
    return "compiled", None
