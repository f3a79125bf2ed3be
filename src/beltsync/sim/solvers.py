"""ODE solvers: fixed-step explicit Runge-Kutta (Simulink's ode1-ode5) and scipy's.

The solver contract
-------------------
A solver integrates ``dy/dt = fun(t, y)`` from ``t_span[0]`` to ``t_span[1]``:

1. ``fun(t, y)`` takes a time ``t`` (s, float) and a state ``y`` (ndarray, shape
   ``(n,)``) and returns the derivative, shape ``(n,)``. It must be pure: a solver calls
   it at trial states inside a step, several times per step, in any order.
2. A fixed-step solver steps through ``t_n = t0 + n * step`` with an integer step counter
   ``n`` (times are never summed, so they do not drift); only the last step is shortened
   to land on the stop time. Per step it calls ``fun`` ``n_stages`` times, fewer by one
   for FSAL tableaus (``ode3``, ``ode5``), whose last stage is the next step's first.
   The first stage ``k0 = fun(t, y)`` is reused from the previous step, which is valid
   only while nobody changes ``y`` between steps; a caller that does (a reset, a sample
   hit) calls :func:`rk_step` with ``k0=None``.
3. Every step provides a dense output covering it (:func:`dense_output`): Dormand-Prince's
   own 4th-order continuous extension for ``ode5``, cubic Hermite interpolation of
   ``(y_n, f_n, y_n+1, f_n+1)`` for the others.
4. A run ends for exactly one reason, reported in :attr:`IntegrationResult.reason`:

   ``"stop_time"``
       the stop time ``t_span[1]`` was reached;
   ``"event"``
       the terminal condition ``event(t, y) <= 0`` first held (it is checked at the start
       and at the end of every step); the time it first held is located inside the step
       from the dense output with :func:`scipy.optimize.brentq` to ``xtol = 1e-14`` s, and
       the run ends there;
   ``"nonfinite"``
       a step produced a NaN or Inf state (or ``fun`` raised ``OverflowError`` or
       ``FloatingPointError``); the result keeps everything up to the last finite state
       and the message says in which step it happened;
   ``"failed"``
       variable-step solvers only: scipy's solver gave up (step size underflow) or made
       no progress in 100 steps in a row.

:func:`solve` is the one entry point over both kinds; :func:`integrate_fixed` is the
fixed-step driver; :func:`fixed_step_method` wraps a fixed-step solver as a
:class:`scipy.integrate.OdeSolver` for ``solve_ivp`` and
``control.input_output_response(..., solve_ivp_method=...)``.
"""

from __future__ import annotations

import difflib
import math
import warnings
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, ClassVar

import numpy as np
import scipy.integrate
from scipy.integrate import DenseOutput, OdeSolver
from scipy.optimize import brentq

from beltsync.errors import SimulationError
from beltsync.sim.tableaus import TABLEAUS, ButcherTableau

__all__ = [
    "SOLVERS", "VARIABLE_STEP_METHODS", "EVENT_XTOL", "IntegrationResult",
    "ContinuousExtension", "CubicHermite", "FixedStepRungeKutta",
    "rk_step", "dense_output", "fixed_step_method", "integrate_fixed", "solve",
    "get_solver", "is_fixed_step",
]

#: Absolute tolerance (s) to which an event time is located inside its step.
EVENT_XTOL = 1e-14

#: scipy's variable-step solvers offered by name (read-only).
VARIABLE_STEP_METHODS = MappingProxyType({
    "RK45": scipy.integrate.RK45,
    "DOP853": scipy.integrate.DOP853,
    "LSODA": scipy.integrate.LSODA,
})

#: Every solver by name: a tableau class (fixed step) or a scipy ``OdeSolver`` class.
SOLVERS = MappingProxyType({**TABLEAUS, **VARIABLE_STEP_METHODS})

# Names users coming from MATLAB type, and the solver here that does the same job.
_MATLAB_HINTS = {"ode45": "RK45"}

# scipy's LSODA can return from step() without advancing (for example on an overflowing
# state); this many such steps in a row end the run as "failed".
_MAX_STALLED_STEPS = 100

Derivative = Callable[[float, np.ndarray], np.ndarray]
Event = Callable[[float, np.ndarray], float]


# ---------------------------------------------------------------------------------------
# Registry and argument checks


def get_solver(name: str) -> tuple[str, type]:
    """Look a solver up by name, ignoring case.

    Parameters
    ----------
    name : str
        ``"ode1"`` ... ``"ode5"``, ``"RK45"``, ``"DOP853"`` or ``"LSODA"``.

    Returns
    -------
    name : str
        The canonical spelling of the name.
    solver : type
        A :class:`~beltsync.sim.tableaus.ButcherTableau` subclass (fixed step) or a
        :class:`scipy.integrate.OdeSolver` subclass (variable step).

    Raises
    ------
    SimulationError
        If the name is unknown; the message suggests the closest known name.
    """
    if isinstance(name, str):
        for known in SOLVERS:
            if known.lower() == name.strip().lower():
                return known, SOLVERS[known]
    expected = ", ".join(SOLVERS)
    raise SimulationError(f"unknown solver {name!r}; expected one of {expected}"
                          f"{_suggestion(name)}")


def _suggestion(name) -> str:
    """Return ``" (did you mean 'x'?)"`` for the known name closest to `name`, or ``""``."""
    text = str(name).strip().lower()
    if text in _MATLAB_HINTS:
        return f" (did you mean {_MATLAB_HINTS[text]!r}?)"
    by_lower = {known.lower(): known for known in SOLVERS}
    close = difflib.get_close_matches(text, list(by_lower), n=1, cutoff=0.5)
    return f" (did you mean {by_lower[close[0]]!r}?)" if close else ""


def is_fixed_step(name: str) -> bool:
    """Whether solver `name` takes fixed steps (``ode1`` ... ``ode5``).

    Raises
    ------
    SimulationError
        If the name is unknown.
    """
    return get_solver(name)[0] in TABLEAUS


def _check_step(step) -> float:
    """Return `step` (s) as a float; SimulationError unless it is positive and finite."""
    if isinstance(step, bool):
        value = math.nan
    else:
        try:
            value = float(step)
        except (TypeError, ValueError):
            value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise SimulationError(f"got {step!r}; expected a positive finite number "
                              "of seconds", field="step")
    return value


def _check_t_span(t_span) -> tuple[float, float]:
    """Return ``(t0, t_stop)`` (s); SimulationError unless finite with t_stop >= t0."""
    try:
        t0, t_stop = (float(t) for t in t_span)
    except (TypeError, ValueError):
        raise SimulationError(f"got {t_span!r}; expected (start, stop) in "
                              "seconds", field="t_span") from None
    if not (math.isfinite(t0) and math.isfinite(t_stop) and t_stop >= t0):
        raise SimulationError(f"got {t_span!r}; expected finite (start, stop) "
                              "seconds with stop >= start", field="t_span")
    return t0, t_stop


def _check_initial_state(y0) -> np.ndarray:
    """Return `y0` as a finite 1-D float array; SimulationError otherwise."""
    try:
        state = np.atleast_1d(np.asarray(y0, dtype=float))
    except (TypeError, ValueError):
        state = None
    if state is None or state.ndim != 1 or not np.all(np.isfinite(state)):
        raise SimulationError(f"got {y0!r}; expected a 1-D array of "
                              "finite numbers", field="initial_state")
    return state.copy()


def _check_record(record) -> int:
    """Return `record` (keep every record-th step); SimulationError unless int >= 1."""
    if isinstance(record, bool) or not isinstance(record, (int, np.integer)) or record < 1:
        raise SimulationError(f"got {record!r}; expected a whole number >= 1 "
                              "(keep every record-th step)", field="record")
    return int(record)


# ---------------------------------------------------------------------------------------
# One step and its dense output


def rk_step(fun: Derivative, t: float, y: np.ndarray, h: float,
            tableau: type[ButcherTableau], k0: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
    """Take one explicit Runge-Kutta step.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> dy/dt``, shape ``(n,)``.
    t : float
        Time at the start of the step (s).
    y : ndarray, shape (n,)
        State at `t`.
    h : float
        Step length (s); negative steps backwards.
    tableau : type[ButcherTableau]
        The method's coefficients.
    k0 : ndarray, shape (n,), optional
        ``fun(t, y)`` if already known (the previous step's last stage); computed if None.

    Returns
    -------
    y_new : ndarray, shape (n,)
        State at ``t + h``: ``y + h * B @ stages``.
    stages : ndarray, shape (n_stages, n)
        The stage derivatives ``k_s`` in rows. For an FSAL tableau the last row is
        ``fun(t + h, y_new)``.
    """
    y = np.asarray(y, dtype=float)
    stages = np.empty((tableau.n_stages, y.size))
    stages[0] = fun(t, y) if k0 is None else k0
    y_stage = y
    for s in range(1, tableau.n_stages):
        y_stage = y + h * (tableau.A[s, :s] @ stages[:s])
        stages[s] = fun(t + tableau.C[s] * h, y_stage)
    if tableau.fsal:
        # A[-1] == B and C[-1] == 1: the last stage was evaluated at y_new itself.
        return y_stage, stages
    return y + h * (tableau.B @ stages), stages


class ContinuousExtension(DenseOutput):
    """A Runge-Kutta continuous extension over one step (``ode5``'s dense output).

    ``y(t_old + theta h) = y_old + h * stages.T @ P @ [theta, theta^2, ..., theta^k]``.

    Parameters
    ----------
    t_old, t : float
        Start and end of the step (s).
    y_old : ndarray, shape (n,)
        State at `t_old`.
    stages : ndarray, shape (n_stages, n)
        The step's stages.
    P : ndarray, shape (n_stages, k)
        Coefficients of the extension's weights as polynomials in theta.
    """

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, stages: np.ndarray,
                 P: np.ndarray):
        super().__init__(t_old, t)
        self.h = t - t_old
        self.y_old = y_old
        self.Q = stages.T @ P
        self.powers = np.arange(1, P.shape[1] + 1)

    def _call_impl(self, t: np.ndarray) -> np.ndarray:
        theta = np.atleast_1d((t - self.t_old) / self.h)
        y = self.y_old[:, None] + self.h * (self.Q @ theta[None, :] ** self.powers[:, None])
        return y[:, 0] if t.ndim == 0 else y


class CubicHermite(DenseOutput):
    """Cubic Hermite interpolation of a step from its end values and derivatives.

    Exact at both ends: ``y_old`` at ``t_old`` and ``y_new`` at ``t``.

    Parameters
    ----------
    t_old, t : float
        Start and end of the step (s).
    y_old, f_old : ndarray, shape (n,)
        State and derivative at `t_old`.
    y_new, f_new : ndarray, shape (n,)
        State and derivative at `t`.
    """

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, f_old: np.ndarray,
                 y_new: np.ndarray, f_new: np.ndarray):
        super().__init__(t_old, t)
        self.h = t - t_old
        self.y_old, self.y_new = y_old, y_new
        self.hf_old, self.hf_new = self.h * f_old, self.h * f_new

    def _call_impl(self, t: np.ndarray) -> np.ndarray:
        theta = np.atleast_1d((t - self.t_old) / self.h)
        rest = 1.0 - theta
        y = (self.y_old[:, None] * ((1.0 + 2.0 * theta) * rest ** 2)
             + self.hf_old[:, None] * (theta * rest ** 2)
             + self.y_new[:, None] * (theta ** 2 * (3.0 - 2.0 * theta))
             - self.hf_new[:, None] * (theta ** 2 * rest))
        return y[:, 0] if t.ndim == 0 else y


def dense_output(tableau: type[ButcherTableau], t: float, y: np.ndarray, h: float,
                 stages: np.ndarray, y_new: np.ndarray,
                 f_new: np.ndarray | None = None) -> DenseOutput:
    """Interpolant over one step, called with a time (s) as scipy's ``DenseOutput``.

    Parameters
    ----------
    tableau : type[ButcherTableau]
        The method that took the step.
    t : float
        Start of the step (s).
    y : ndarray, shape (n,)
        State at `t`.
    h : float
        Step length (s).
    stages : ndarray, shape (n_stages, n)
        The stages :func:`rk_step` returned.
    y_new : ndarray, shape (n,)
        State at ``t + h``.
    f_new : ndarray, shape (n,), optional
        ``fun(t + h, y_new)``; needed for cubic Hermite unless the tableau is FSAL.

    Returns
    -------
    DenseOutput
        ``sol(t)`` gives shape ``(n,)`` for a scalar time and ``(n, m)`` for ``m`` times;
        the tableau's continuous extension if it has one (``P``), else cubic Hermite.
    """
    if tableau.P is not None:
        return ContinuousExtension(t, t + h, y, stages, tableau.P)
    if f_new is None:
        if not tableau.fsal:
            raise ValueError(f"{tableau.name}: cubic Hermite dense output needs "
                             "f_new = fun(t + h, y_new); only FSAL tableaus (ode3, ode5) "
                             "carry it as their last stage")
        f_new = stages[-1]
    return CubicHermite(t, t + h, y, stages[0], y_new, f_new)


# ---------------------------------------------------------------------------------------
# Fixed-step solver as a scipy OdeSolver


class FixedStepRungeKutta(OdeSolver):
    """Fixed-step explicit Runge-Kutta as a :class:`scipy.integrate.OdeSolver`.

    Not used directly: :func:`fixed_step_method` makes a subclass with its ``tableau``
    and ``nominal_step`` set. Step ``n`` ends at ``t0 + n * nominal_step`` (integer
    counter); the last step is shortened to end exactly at ``t_bound``.

    Parameters
    ----------
    fun, t0, y0, t_bound, vectorized
        As for :class:`scipy.integrate.OdeSolver`.
    **extraneous
        Ignored with a warning (for example ``rtol``), as scipy's solvers do.

    Attributes
    ----------
    tableau : type[ButcherTableau]
        The method.
    nominal_step : float
        Step length (s).
    n_steps : int
        Steps taken so far.
    f : ndarray, shape (n,)
        ``fun(t, y)`` at the current time.
    """

    tableau: ClassVar[type[ButcherTableau]]
    nominal_step: ClassVar[float]

    def __init__(self, fun: Derivative, t0: float, y0, t_bound: float,
                 vectorized: bool = False, **extraneous):
        if extraneous:
            warnings.warn(f"{self.tableau.name} is a fixed-step solver; ignoring "
                          f"{', '.join(map(repr, extraneous))}", stacklevel=3)
        super().__init__(fun, t0, y0, t_bound, vectorized)
        self.t_start = t0
        self.n_steps = 0
        self.f = self.fun(self.t, self.y)
        self._last_step = None
        # A step ending closer than this to t_bound ends on it (round-off in the count).
        self._snap = max(1e-9 * self.nominal_step,
                         8 * np.finfo(float).eps * max(abs(t0), abs(t_bound)))

    def _next_time(self) -> float:
        """End of the next step: t0 + (n + 1) * step, or t_bound if that is reached."""
        offset = (self.n_steps + 1) * self.nominal_step
        t_next = self.t_start + offset if self.direction > 0 else self.t_start - offset
        if self.direction * (self.t_bound - t_next) <= self._snap:
            return self.t_bound
        return t_next

    def _step_impl(self):
        t_new = self._next_time()
        h = t_new - self.t
        y_new, stages = rk_step(self.fun, self.t, self.y, h, self.tableau, k0=self.f)
        f_new = stages[-1] if self.tableau.fsal else self.fun(t_new, y_new)
        self._last_step = (self.y, h, stages)
        self.t, self.y, self.f = t_new, y_new, f_new
        self.n_steps += 1
        return True, None

    def _dense_output_impl(self) -> DenseOutput:
        y_old, h, stages = self._last_step
        return dense_output(self.tableau, self.t_old, y_old, h, stages, self.y, self.f)


def fixed_step_method(name: str, step: float) -> type[FixedStepRungeKutta]:
    """A scipy ``OdeSolver`` class that takes exactly `step` with fixed-step solver `name`.

    Usable as ``scipy.integrate.solve_ivp(fun, t_span, y0, method=...)`` and
    ``control.input_output_response(sys, T, U, X0, solve_ivp_method=...)`` (python-control
    0.10.2 passes it on to ``solve_ivp`` as ``method``).

    Parameters
    ----------
    name : str
        ``"ode1"`` ... ``"ode5"`` (any case).
    step : float
        Step length (s), positive.

    Returns
    -------
    type[FixedStepRungeKutta]
        A subclass with ``tableau`` and ``nominal_step`` set.

    Raises
    ------
    SimulationError
        If `name` is not a fixed-step solver or `step` is not positive and finite.
    """
    canonical, tableau = get_solver(name)
    if canonical not in TABLEAUS:
        raise SimulationError(f"solver {canonical!r} takes variable steps; expected a "
                              f"fixed-step solver, one of {', '.join(TABLEAUS)}")
    step = _check_step(step)
    return type(f"FixedStep_{canonical}", (FixedStepRungeKutta,), {
        "tableau": tableau,
        "nominal_step": step,
        "__doc__": f"{tableau.description} ({canonical}) with a fixed step of {step:g} s.",
    })


# ---------------------------------------------------------------------------------------
# Drivers


@dataclass(frozen=True, eq=False)
class IntegrationResult:
    """The outcome of one run of a solver.

    Attributes
    ----------
    times : ndarray, shape (n_times,)
        Recorded times (s): the start, every ``record``-th step, and the stop time.
    states : ndarray, shape (n_states, n_times)
        States at `times` (python-control's and scipy's layout).
    stop_time : float
        Time the run ended (s): the stop time, the event time, or the last finite time.
    stop_state : ndarray, shape (n_states,)
        State at `stop_time`.
    reason : str
        ``"stop_time"``, ``"event"``, ``"nonfinite"`` or ``"failed"``.
    message : str
        One line saying why and when the run ended.
    method : str
        The solver's name.
    n_steps : int
        Steps taken (for fixed-step solvers, including a step that went non-finite).
    nfev : int
        Evaluations of ``fun``.
    """

    times: np.ndarray
    states: np.ndarray
    stop_time: float
    stop_state: np.ndarray
    reason: str
    message: str
    method: str
    n_steps: int
    nfev: int


def _event_value(event: Event, t: float, y: np.ndarray) -> float:
    """``event(t, y)`` as a float."""
    return float(event(t, y))


def _locate_event(event: Event, sol: DenseOutput, t_old: float, t_new: float,
                  y_new: np.ndarray) -> tuple[float, np.ndarray]:
    """First time in ``[t_old, t_new]`` where ``event <= 0``, and the state there.

    ``event`` was positive at ``t_old`` and is non-positive at ``(t_new, y_new)``. The
    interpolant can differ from the step's end values by round-off; if that flips a sign,
    the nearer end is taken.
    """
    def value(t: float) -> float:
        return _event_value(event, t, sol(t))

    value_old, value_new = value(t_old), value(t_new)
    if value_new >= 0 and value_old > 0:
        return t_new, y_new
    if value_old <= 0:
        return t_old, sol(t_old)
    t_event = brentq(value, t_old, t_new, xtol=EVENT_XTOL)
    return t_event, sol(t_event)


def _run(solver: OdeSolver, method: str, event: Event | None,
         record: int) -> IntegrationResult:
    """Step `solver` to its end, an event or a non-finite state, recording as asked."""
    times, states = [solver.t], [solver.y.copy()]
    n_steps = stalled = 0
    reason, message = "stop_time", f"reached the stop time t = {solver.t_bound:.10g} s"
    if event is not None and _event_value(event, solver.t, solver.y) <= 0:
        reason, message = "event", f"event(t, y) <= 0 already at the start, t = {solver.t:.10g} s"
        return _result(times, states, reason, message, method, n_steps, solver.nfev)
    while solver.status == "running":
        t_old, y_old = solver.t, solver.y.copy()
        try:
            failure = solver.step()
        except (OverflowError, FloatingPointError) as error:
            reason, message = "nonfinite", _nonfinite_message(t_old, solver, error)
            _keep(times, states, t_old, y_old)
            break
        if solver.status == "failed":
            reason, message = "failed", f"{method} failed after t = {t_old:.10g} s: {failure}"
            _keep(times, states, t_old, y_old)
            break
        n_steps += 1
        stalled = stalled + 1 if solver.t == t_old else 0
        if stalled >= _MAX_STALLED_STEPS:
            reason, message = "failed", (f"{method} made no progress in {stalled} steps "
                                         f"at t = {t_old:.10g} s")
            break
        if not np.all(np.isfinite(solver.y)):
            reason, message = "nonfinite", _nonfinite_message(t_old, solver, None)
            _keep(times, states, t_old, y_old)
            break
        if event is not None and _event_value(event, solver.t, solver.y) <= 0:
            t_event, y_event = _locate_event(event, solver.dense_output(), t_old,
                                             solver.t, solver.y)
            reason, message = "event", f"event(t, y) <= 0 at t = {t_event:.15g} s"
            _keep(times, states, t_event, np.array(y_event, dtype=float))
            break
        if n_steps % record == 0 or solver.status == "finished":
            _keep(times, states, solver.t, solver.y.copy())
    return _result(times, states, reason, message, method, n_steps, solver.nfev)


def _keep(times: list, states: list, t: float, y: np.ndarray) -> None:
    """Record ``(t, y)`` unless `t` is already the last recorded time."""
    if t != times[-1]:
        times.append(t)
        states.append(y)


def _nonfinite_message(t_old: float, solver: OdeSolver, error: Exception | None) -> str:
    """Say in which step the state stopped being finite."""
    cause = "gave a non-finite state" if error is None else \
        f"raised {type(error).__name__}: {error}"
    return (f"the step from t = {t_old:.10g} s {cause}; the result ends at the last "
            f"finite state, t = {t_old:.10g} s")


def _result(times: list, states: list, reason: str, message: str, method: str,
            n_steps: int, nfev: int) -> IntegrationResult:
    """Pack the recorded lists into an :class:`IntegrationResult`."""
    state_array = np.array(states, dtype=float).T
    return IntegrationResult(
        times=np.array(times, dtype=float), states=state_array, stop_time=float(times[-1]),
        stop_state=state_array[:, -1].copy(), reason=reason, message=message,
        method=method, n_steps=n_steps, nfev=nfev)


def integrate_fixed(fun: Derivative, t_span, y0, step: float, method: str = "ode5",
                    event: Event | None = None, record: int = 1) -> IntegrationResult:
    """Integrate with a fixed-step explicit Runge-Kutta solver.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> dy/dt``, shape ``(n,)``; pure (see the module's contract).
    t_span : (float, float)
        Start and stop time (s), stop >= start.
    y0 : array_like, shape (n,)
        Initial state, finite.
    step : float
        Step length (s), positive. Times are ``t0 + n * step`` (integer ``n``); the last
        step is shortened to end at the stop time.
    method : str
        ``"ode1"`` ... ``"ode5"``; default ``"ode5"`` (Dormand-Prince, as the paper).
    event : callable, optional
        ``event(t, y) -> float``; the run ends where ``event <= 0`` first holds, located
        inside the step to :data:`EVENT_XTOL` from the dense output.
    record : int
        Keep every `record`-th step (the start and the end are always kept).

    Returns
    -------
    IntegrationResult

    Raises
    ------
    SimulationError
        For an unknown or variable-step method, a bad step, span, state or record.
    """
    solver_class = fixed_step_method(method, step)
    t0, t_stop = _check_t_span(t_span)
    solver = solver_class(fun, t0, _check_initial_state(y0), t_stop)
    return _run(solver, solver_class.tableau.name, event, _check_record(record))


def solve(fun: Derivative, t_span, y0, method: str = "ode5", step: float | None = None,
          rtol: float = 1e-3, atol: float = 1e-6, event: Event | None = None,
          record: int = 1) -> IntegrationResult:
    """Integrate with any solver: fixed-step ``ode1``-``ode5`` or scipy's variable-step.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> dy/dt``, shape ``(n,)``; pure.
    t_span : (float, float)
        Start and stop time (s), stop >= start.
    y0 : array_like, shape (n,)
        Initial state, finite.
    method : str
        A name in :data:`SOLVERS`: ``"ode1"`` ... ``"ode5"``, ``"RK45"``, ``"DOP853"`` or
        ``"LSODA"`` (any case). Default ``"ode5"``.
    step : float, optional
        Fixed-step solvers: the step (s), required. Variable-step solvers: the largest
        step allowed (scipy's ``max_step``); no limit if None.
    rtol, atol : float
        Relative and absolute error tolerances of the variable-step solvers; fixed-step
        solvers ignore them.
    event : callable, optional
        ``event(t, y) -> float``; the run ends where ``event <= 0`` first holds.
    record : int
        Keep every `record`-th step (the start and the end are always kept).

    Returns
    -------
    IntegrationResult

    Raises
    ------
    SimulationError
        For an unknown method (the closest name is suggested), a missing or non-positive
        step, or a bad span, state or record.
    """
    name, solver_class = get_solver(method)
    if name in TABLEAUS:
        if step is None:
            raise SimulationError(f"{name} is a fixed-step solver; expected a "
                                  "step in seconds", field="step")
        return integrate_fixed(fun, t_span, y0, step, name, event, record)
    max_step = np.inf if step is None else _check_step(step)
    t0, t_stop = _check_t_span(t_span)
    record = _check_record(record)
    solver = solver_class(fun, t0, _check_initial_state(y0), t_stop, rtol=rtol,
                          atol=atol, max_step=max_step)
    return _run(solver, name, event, record)
