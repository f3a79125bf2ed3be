"""One explicit Runge-Kutta step of any tableau, and the step's dense output.

``rk_step`` is the arithmetic of a step as written out in numpy; the simulator's step
loop (:mod:`beltsync.sim.steploop`) does the same sums element by element (in the
order of ``rk_step``'s, stage after stage) so that it compiles without allocation.
``dense_output`` interpolates inside a step; the simulator locates a stop condition's
crossing on it.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from beltsync.numerics.tableaus import ButcherTableau

__all__ = ["rk_step", "dense_output", "ContinuousExtension", "CubicHermite"]

Derivative = Callable[[float, np.ndarray], np.ndarray]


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


class ContinuousExtension:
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
        self.t_old, self.t = t_old, t
        self.h = t - t_old
        self.y_old = np.asarray(y_old, dtype=float)
        self.Q = np.asarray(stages, dtype=float).T @ P
        self.powers = np.arange(1, P.shape[1] + 1)

    def __call__(self, t) -> np.ndarray:
        """The state at time `t` (s): shape ``(n,)``, or ``(n, m)`` for ``m`` times."""
        t = np.asarray(t, dtype=float)
        theta = np.atleast_1d((t - self.t_old) / self.h)
        y = self.y_old[:, None] + self.h * (self.Q @ theta[None, :] ** self.powers[:, None])
        return y[:, 0] if t.ndim == 0 else y


class CubicHermite:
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
        self.t_old, self.t = t_old, t
        self.h = t - t_old
        self.y_old, self.y_new = np.asarray(y_old, float), np.asarray(y_new, float)
        self.hf_old = self.h * np.asarray(f_old, float)
        self.hf_new = self.h * np.asarray(f_new, float)

    def __call__(self, t) -> np.ndarray:
        """The state at time `t` (s): shape ``(n,)``, or ``(n, m)`` for ``m`` times."""
        t = np.asarray(t, dtype=float)
        theta = np.atleast_1d((t - self.t_old) / self.h)
        rest = 1.0 - theta
        y = (self.y_old[:, None] * ((1.0 + 2.0 * theta) * rest ** 2)
             + self.hf_old[:, None] * (theta * rest ** 2)
             + self.y_new[:, None] * (theta ** 2 * (3.0 - 2.0 * theta))
             - self.hf_new[:, None] * (theta ** 2 * rest))
        return y[:, 0] if t.ndim == 0 else y


def dense_output(tableau: type[ButcherTableau], t: float, y: np.ndarray, h: float,
                 stages: np.ndarray, y_new: np.ndarray, f_new: np.ndarray | None = None):
    """Interpolant over one step, called with a time (s).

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
    ContinuousExtension or CubicHermite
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
