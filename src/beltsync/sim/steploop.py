"""The fixed-step loop: the rules of a major step, written once for every engine.

``run`` below is the loop of :mod:`beltsync.sim.semantics` (read its docstring for the
rules). It calls six functions of the model at hand, named as globals:

``hold_into(n, t, x, u, P, y, w, xh) -> bool``
    the sample-hit updates of step ``n`` (held states of ``x`` replaced in place, from
    the signals at ``(t, x)``); True if any block had a hit;
``signals_into(t, x, u, P, y, w)``
    every signal at ``(t, x)`` into ``y``;
``stage_signals_into(t, x, u, P, y, w)``
    at least the signals the state updates read;
``updates_into(t, x, u, P, y, w, dx)``
    the derivative into ``dx``, from the signals ``y`` just computed at ``(t, x)``;
``derivative_into(t, x, u, P, y, w, dx)``
    the derivative at a solver stage ``(t, x)`` into ``dx`` (``y`` and ``w`` may be
    used as scratch); :func:`bind` makes it from the two functions above if not given
    (the compiled engine evaluates the stage in local variables of its own);
``stop_signal_into(t, x, u, P, y, w)``
    at least the stop condition's signal;

and the sizes ``N_SIGNALS`` and ``N_WORK`` as constants. The fixed-step method is no
constant: its Butcher tableau comes as the loop's last arguments ``A`` (shape
``(n_stages, n_stages)``), ``B``, ``C`` (shape ``(n_stages,)``) and ``fsal``
(:func:`tableau_arguments`), so one compiled loop serves every fixed-step method. Two
ways bind the functions:

- the compiled engine (:mod:`beltsync.sim.compiled`) writes the model's functions into
  a generated module and appends this module's text from the line after
  ``COMPILED_FROM_HERE``; numba compiles it there (``njit`` and ``unowned`` are then
  numba's);
- the python and reference engines call :func:`bind` to get ``run`` with their own
  functions as its globals, and run it as Python.

The definitions above the marker are the stand-ins that make this a plain module.
"""

from __future__ import annotations

import math
import types

import numpy as np

__all__ = ["bind", "tableau_arguments", "run", "run_into", "run_batch", "all_finite", "STOP_TIME", "CONDITION_AT_START",
           "CONDITION_IN_STEP", "NONFINITE", "FLAG", "COMPILED_FROM_HERE"]


def njit(*args, **kwargs):
    """Stand-in for ``numba.njit(...)`` as a decorator factory: the function itself."""
    return lambda function: function


def prange(*args):
    """Stand-in for ``numba.prange``: ``range``."""
    return range(*args)


def unowned(value):
    """Stand-in for :data:`beltsync.sim.numba_support.unowned`: the value itself."""
    return value


def local_vector(size):
    """Stand-in for :data:`beltsync.sim.numba_support.local_vector`: zeros."""
    return np.zeros(size)


def _unbound(*args):
    raise RuntimeError("beltsync.sim.steploop.run is bound per model: call bind()")


hold_into = signals_into = stage_signals_into = updates_into = stop_signal_into = _unbound
derivative_into = _unbound
N_SIGNALS = N_WORK = 1


_TABLEAU_ARGUMENTS: dict = {}


def tableau_arguments(tableau) -> tuple:
    """``(A, B, C, fsal)``, the step loop's last arguments for the fixed-step method
    `tableau` (a :class:`~beltsync.numerics.tableaus.ButcherTableau` type): its
    coefficients as C-contiguous float arrays of shapes ``(n_stages, n_stages)``,
    ``(n_stages,)``, ``(n_stages,)`` (always of the same numba types, whatever the
    method, so one compiled signature serves them all) and whether it is FSAL (bool).
    Made once per tableau and shared: not to be written."""
    if tableau not in _TABLEAU_ARGUMENTS:
        A = np.array(tableau.A, dtype=float).reshape(tableau.n_stages, tableau.n_stages)
        B = np.array(tableau.B, dtype=float).reshape(tableau.n_stages)
        C = np.array(tableau.C, dtype=float).reshape(tableau.n_stages)
        _TABLEAU_ARGUMENTS[tableau] = (A, B, C, bool(tableau.fsal))
    return _TABLEAU_ARGUMENTS[tableau]


def bind(functions: dict, tableau, n_signals: int, n_work: int = 1, name: str = "run",
         python_sums: bool = True):
    """``run`` with the model's functions (the five names of the module docstring, as
    Python callables) as its globals and `tableau`'s :func:`tableau_arguments` as the
    defaults of its last arguments: the loop of every uncompiled engine.

    Parameters
    ----------
    functions : dict
        ``name -> callable`` for ``hold_into``, ``signals_into``, ``stage_signals_into``,
        ``updates_into`` and ``stop_signal_into``, optionally ``derivative_into``; may
        also replace ``all_finite``.
    tableau : type[ButcherTableau]
        The fixed-step method.
    n_signals, n_work : int
        Sizes of the signal and work vectors.
    name : {"run", "run_into", "run_batch"}
        The loop function returned.
    python_sums : bool
        Whether the stage sums (:func:`stage_state`, :func:`step_state`) are those
        written for Python (in Python floats) or the element
        loops the compiled loop runs, run as Python; the same numbers either way
        (tests/sim/test_python_code.py compares them bit for bit).
    """
    names = dict(globals())
    names["all_finite"] = _all_finite
    names.update(functions)
    if "derivative_into" not in functions:
        stage, updates = functions["stage_signals_into"], functions["updates_into"]

        def derivative_into(t, x, u, P, y, w, dx):
            stage(t, x, u, P, y, w)
            updates(t, x, u, P, y, w, dx)
        names["derivative_into"] = derivative_into
    names.update(N_SIGNALS=n_signals, N_WORK=n_work)
    for written_name in ("stage_state", "step_state"):
        written = globals()[("_python_" if python_sums else "") + written_name]
        names[written_name] = types.FunctionType(written.__code__, names, written_name)
    defaults = tableau_arguments(tableau)            # the method: A, B, C, fsal
    for loop_name in ("run_into", "run_batch", "run"):
        function = globals()[loop_name]
        names[loop_name] = types.FunctionType(function.__code__, names, loop_name, defaults)
    return names[name]


def _python_stage_state(xs, x, hh, k, s, A):
    """:func:`stage_state` for Python callers (bound by :func:`bind`): the same sums,
    term by term from 0.0 in the order of ``j``, in Python floats (IEEE doubles, as
    numpy's: the same numbers to the last bit, without a numpy scalar for every term)."""
    row = A[s, :s].tolist()
    out = []
    for start, column in zip(x.tolist(), zip(*k[:s].tolist())):
        acc = 0.0
        for weight, term in zip(row, column):
            acc += weight * term
        out.append(start + hh * acc)
    xs[:] = out


def _python_step_state(x_new, x, hh, k, B):
    """:func:`step_state` for Python callers (bound by :func:`bind`), as
    :func:`_python_stage_state`."""
    out = []
    row = B.tolist()
    for start, column in zip(x.tolist(), zip(*k.tolist())):
        acc = 0.0
        for weight, term in zip(row, column):
            acc += weight * term
        out.append(start + hh * acc)
    x_new[:] = out


#: Up to this many elements :func:`_all_finite` tests them as Python floats: a numpy
#: call and its temporary array cost more than that many ``math.isfinite``.
_FEW = 64


def _all_finite(a) -> bool:
    """:func:`all_finite` for Python callers (the same rule: no NaN, no infinity), in
    Python floats for a few elements, else in one numpy call."""
    if a.size <= _FEW:
        return all(map(math.isfinite, a.tolist()))
    return bool(np.isfinite(a).all())


#: The line after which this module's text is compiled into each generated module.
COMPILED_FROM_HERE = "# ---- compiled from here: everything below is copied into generated modules"
# ---- compiled from here: everything below is copied into generated modules

# What run() returns as its status (beltsync.sim.semantics turns it into a stop reason)
STOP_TIME = 0            # the stop time was reached
CONDITION_AT_START = 1   # the stop condition holds at a step start (times[rows - 1])
CONDITION_IN_STEP = 2    # it holds at the end of the step from t: locate the crossing
NONFINITE = 3            # a NaN or Inf in the state or the signals at a step start
FLAG = 4                 # a fail_on flag is raised at a step start


@njit(cache=True)
def all_finite(a):
    """Whether every element of `a` is finite: ``v - v`` is 0 for a finite ``v`` and NaN
    for an infinite or NaN one. A loop without an early exit (np.isfinite(a) makes an
    array), which the compiler turns into vector instructions: one test of every
    signal at every step."""
    bad = False
    for i in range(a.size):
        bad |= (a[i] - a[i]) != 0.0
    return not bad


#: Rows a run without `keep_rows` gathers before folding them into its extremes.
N_FOLD = 64


@njit(cache=True)
def fold_extremes(extremes, rows, n):
    """``extremes[0]`` and ``extremes[1]`` (shape ``(n_logged,)``): the smallest and
    largest values so far and in rows ``0 .. n - 1`` of `rows`; a NaN, once there,
    stays. Row by row, column after column: a loop the compiler turns into vector
    instructions (row by row as they are logged, it cannot, through the gather of the
    logged signals)."""
    low, high = extremes[0], extremes[1]
    for r in range(n):
        row = rows[r]
        for j in range(low.size):
            value = row[j]
            low[j] = value if (value < low[j] or value != value) else low[j]
            high[j] = value if (value > high[j] or value != value) else high[j]


@njit(inline="always")
def stage_state(xs, x, hh, k, s, A):
    """The state at stage `s` of a step of length `hh` from `x`: ``xs[m] = x[m] + hh *
    sum_j A[s, j] k[j, m]`` over ``j < s`` (`A` the tableau's matrix), each sum from 0.0
    in the order of `j`.
    Compiled, numba inlines it into the loop before typing (no function of its own to
    compile, as :data:`beltsync.sim.codegen.INLINED`)."""
    for m in range(x.size):
        acc = 0.0
        for j in range(s):
            acc += A[s, j] * k[j, m]
        xs[m] = x[m] + hh * acc


@njit(inline="always")
def step_state(x_new, x, hh, k, B):
    """The state at the end of the step: ``x_new[m] = x[m] + hh * sum_s B[s] k[s, m]``,
    each sum from 0.0 in the order of `s` (`B` the tableau's weights)."""
    for m in range(x.size):
        acc = 0.0
        for s in range(B.size):
            acc += B[s] * k[s, m]
        x_new[m] = x[m] + hh * acc


@njit(cache=True)
def run(x0, u, n_last, n_hold, h, stop_time, P, log_index, stop_index, stop_sign,
        threshold, after, flag_index, A, B, C, fsal):
    """The fixed-step loop over steps ``n = 0 .. n_last`` of the method of Butcher
    tableau ``A, B, C`` (first same as last if `fsal`: :func:`tableau_arguments`).

    Steps ``n < n_hold`` have sample hits. Returns ``(status, rows, times, table, x,
    x_new, k, t, hh)``: the status (the constants above), the number of logged rows
    of ``times`` (s) and ``table`` (the signals ``y[log_index]``), the state at the
    last step start ``t``, the state ``x_new`` at its end ``t + hh`` and the step's
    stages ``k`` (what locating a crossing inside the step needs).
    """
    times = np.empty(n_last + 1)
    table = np.empty((n_last + 1, log_index.size))
    return run_into(times, table, np.empty((2, 0)), True, x0, u, n_last, n_hold, h,
                    stop_time, P, log_index, stop_index, stop_sign, threshold, after,
                    flag_index, A, B, C, fsal)


@njit(cache=True)
def run_into(times, table, extremes, keep_rows, x0, u, n_last, n_hold, h, stop_time, P,
             log_index, stop_index, stop_sign, threshold, after, flag_index, A, B, C, fsal):
    """:func:`run` logging into `times` and `table`: every row if `keep_rows`, else
    only the last row (row 0), the smallest and largest value of each logged column
    kept in ``extremes[0]`` and ``extremes[1]`` (shape ``(2, n_logged)``; a NaN, once
    logged, stays). The other arguments and the result are those of :func:`run`.

    Without `keep_rows` the rows go round a buffer of :data:`N_FOLD` rows, folded into
    the extremes when full and at the end (:func:`fold_extremes`)."""
    n_log = log_index.size
    if not keep_rows:
        for j in range(n_log):
            extremes[0, j] = np.inf
            extremes[1, j] = -np.inf
    logged = table if keep_rows else np.empty((N_FOLD, n_log))
    owned = (np.zeros(N_SIGNALS), np.zeros(N_WORK), x0.copy(), x0.copy(), x0.copy(),
             x0.copy(), np.zeros((B.size, x0.size)), u.copy())
    # compiled, the loop works on unowned views of these (see `unowned`); `owned`
    # keeps the memory alive and is what is returned
    y, w, x, xh, xs, x_new = (unowned(owned[0]), unowned(owned[1]), unowned(owned[2]),
                              unowned(owned[3]), unowned(owned[4]), unowned(owned[5]))
    k, u, P = unowned(owned[6]), unowned(owned[7]), unowned(P)
    n_stages = B.size
    have_k0 = False
    status = STOP_TIME
    rows = 0
    t = 0.0
    hh = h
    for n in range(n_last + 1):
        # 1. sample hits at the step start, from the signals at t_n
        t = min(n * h, stop_time)
        if n < n_hold:
            if hold_into(n, t, x, u, P, y, w, xh):
                have_k0 = False
        # 2. the signals at t_n, logged, then checked
        signals_into(t, x, u, P, y, w)
        row = rows if keep_rows else rows % N_FOLD
        times[row if keep_rows else 0] = t
        for j in range(n_log):
            logged[row, j] = y[log_index[j]]
        rows += 1
        if not keep_rows and row == N_FOLD - 1:
            fold_extremes(extremes, logged, N_FOLD)
        if not (all_finite(x) and all_finite(y)):
            status = NONFINITE
            break
        raised = False
        for j in range(flag_index.size):
            if y[flag_index[j]] > 0.5:
                raised = True
        if raised:
            status = FLAG
            break
        if stop_index >= 0 and t >= after and stop_sign * (y[stop_index] - threshold) <= 0:
            status = CONDITION_AT_START
            break
        if n == n_last:
            break
        # 3. the step, every stage with the same held values
        hh = h if n + 1 < n_last else min(h, stop_time - t)
        if not have_k0:
            updates_into(t, x, u, P, y, w, k[0])     # y: the signals at (t, x), just done
        for s in range(1, n_stages):
            stage_state(xs, x, hh, k, s, A)
            derivative_into(t + C[s] * hh, xs, u, P, y, w, k[s])
        if fsal:
            x_new[:] = xs
        else:
            step_state(x_new, x, hh, k, B)
        # 4. the stop condition at the step's end
        if stop_index >= 0 and t + hh >= after:
            stop_signal_into(t + hh, x_new, u, P, y, w)
            if np.isfinite(y[stop_index]) and stop_sign * (y[stop_index] - threshold) <= 0:
                status = CONDITION_IN_STEP
                break
        if fsal:
            k[0] = k[n_stages - 1]
            have_k0 = True
        else:
            have_k0 = False
        x[:] = x_new
    if not keep_rows:          # the rows not folded yet, and the last one as row 0
        last = (rows - 1) % N_FOLD
        fold_extremes(extremes, logged, last + 1)
        for j in range(n_log):
            table[0, j] = logged[last, j]
    return status, rows, times, table, owned[2], owned[5], owned[6], t, hh


@njit(cache=True, parallel=True)
def run_batch(x0s, u, n_last, n_hold, h, stop_time, Ps, log_index, stop_index, stop_sign,
              thresholds, afters, flag_index, keep_rows, A, B, C, fsal):
    """:func:`run_into` for each case ``c`` of the initial states ``x0s[c]`` (shape
    ``(n_cases, n_states)``), parameter tuples ``Ps[c]`` (a list) and stop condition
    ``thresholds[c]``, ``afters[c]``, in parallel over the cases. With `keep_rows` every row is logged (``times`` of shape ``(n_cases,
    n_last + 1)``, ``table`` ``(n_cases, n_last + 1, n_logged)``); without, only each
    case's last row and its extremes, in memory that does not grow with the steps.

    Returns ``(status, rows, t, hh, x, x_new, k, times, table, extremes)``, one entry
    (or row) per case: those of :func:`run`, and the extremes ``(n_cases, 2,
    n_logged)``.
    """
    n_cases, n_states = x0s.shape
    n_log = log_index.size
    n_rows = n_last + 1 if keep_rows else 1
    status = np.zeros(n_cases, dtype=np.int64)
    rows = np.zeros(n_cases, dtype=np.int64)
    t_last = np.zeros(n_cases)
    h_last = np.zeros(n_cases)
    x_last = np.zeros((n_cases, n_states))
    x_end = np.zeros((n_cases, n_states))
    k_last = np.zeros((n_cases, B.size, n_states))
    times = np.zeros((n_cases, n_rows))
    table = np.zeros((n_cases, n_rows, n_log))
    extremes = np.zeros((n_cases, 2, n_log))
    for c in prange(n_cases):
        outcome = run_into(times[c], table[c], extremes[c], keep_rows, x0s[c], u, n_last,
                           n_hold, h, stop_time, Ps[c], log_index, stop_index, stop_sign,
                           thresholds[c], afters[c], flag_index, A, B, C, fsal)
        status[c], rows[c], t_last[c], h_last[c] = outcome[0], outcome[1], outcome[7], outcome[8]
        x_last[c] = outcome[4]
        x_end[c] = outcome[5]
        k_last[c] = outcome[6]
    return status, rows, t_last, h_last, x_last, x_end, k_last, times, table, extremes
