"""Butcher tableaus of the fixed-step explicit Runge-Kutta solvers.

Each tableau is a class whose attributes are the method's coefficients, as scipy's
``integrate/_ivp/rk.py`` keeps them; one shared step function
(:func:`beltsync.numerics.rk.rk_step`) uses them all. The solvers are named as Simulink
names its fixed-step solvers:

======  ===================  =====  ========  =========================================
name    method               order  n_stages  remark
======  ===================  =====  ========  =========================================
ode1    Euler                1      1
ode2    Heun                 2      2         explicit trapezoidal rule
ode3    Bogacki-Shampine     3      4         FSAL; 4th stage is f(t + h, y_new)
ode4    classical RK4        4      4
ode5    Dormand-Prince 5(4)  5      7         FSAL; 5th-order solution is propagated
======  ===================  =====  ========  =========================================

Notation (Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, II.1):
stage ``s`` is ``k_s = f(t + C[s] h, y + h sum_j A[s, j] k_j)`` and the step is
``y_new = y + h sum_s B[s] k_s``. A tableau is *FSAL* (first same as last) when its last
row of ``A`` equals ``B`` and ``C[-1] == 1``: its last stage is then ``f(t + h, y_new)``,
the first stage of the next step. Here the FSAL stage is counted in ``n_stages`` (unlike
scipy, which keeps it apart), so ``stages`` always has ``n_stages`` rows.

``E`` (where an embedded method exists) follows scipy: ``E = B_hat - B``, with ``B_hat``
the weights of the embedded lower-order method, so ``h * E @ stages`` estimates the local
error. ``P`` (``ode5`` only) is the continuous extension of Shampine (1986) used by scipy's
``RK45``: inside a step, ``y(t + theta h) = y + h * stages.T @ P @ [theta, theta^2,
theta^3, theta^4]``; the others are interpolated with cubic Hermite polynomials.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import ClassVar

import numpy as np

__all__ = [
    "ButcherTableau", "Euler", "Heun", "BogackiShampine", "ClassicalRK4",
    "DormandPrince", "TABLEAUS",
]


def _frozen(rows) -> np.ndarray:
    """Return `rows` as a read-only float array (tableaus are constants)."""
    array = np.array(rows, dtype=float)
    array.setflags(write=False)
    return array


class ButcherTableau:
    """Coefficients of an explicit Runge-Kutta method (base class; never instantiated).

    Attributes
    ----------
    name : str
        Simulink's name of the solver (``"ode5"``).
    description : str
        The method's usual name.
    order : int
        Order of the propagated solution.
    error_estimator_order : int or None
        Order of the embedded method, None if there is none.
    n_stages : int
        Number of stages, FSAL stage included.
    A : ndarray, shape (n_stages, n_stages)
        Stage coefficients, strictly lower triangular.
    B : ndarray, shape (n_stages,)
        Weights of the propagated solution.
    C : ndarray, shape (n_stages,)
        Stage times as fractions of the step; ``C == A.sum(axis=1)``.
    E : ndarray, shape (n_stages,) or None
        ``B_hat - B`` for the embedded method, None if there is none.
    P : ndarray, shape (n_stages, k) or None
        Continuous extension (dense output) coefficients of degree ``k`` in theta;
        None means cubic Hermite interpolation.
    fsal : bool
        Whether the last stage is ``f(t + h, y_new)`` (first same as last).
    """

    name: ClassVar[str]
    description: ClassVar[str]
    order: ClassVar[int]
    error_estimator_order: ClassVar[int | None] = None
    n_stages: ClassVar[int]
    A: ClassVar[np.ndarray]
    B: ClassVar[np.ndarray]
    C: ClassVar[np.ndarray]
    E: ClassVar[np.ndarray | None] = None
    P: ClassVar[np.ndarray | None] = None
    fsal: ClassVar[bool] = False

    def __init__(self):
        raise TypeError("a tableau is a class of constants; use the class itself")


class Euler(ButcherTableau):
    """Forward Euler, order 1 (Simulink ``ode1``)."""

    name = "ode1"
    description = "Euler"
    order = 1
    n_stages = 1
    A = _frozen([[0.0]])
    B = _frozen([1.0])
    C = _frozen([0.0])


class Heun(ButcherTableau):
    """Heun's method (explicit trapezoidal rule), order 2 (Simulink ``ode2``)."""

    name = "ode2"
    description = "Heun"
    order = 2
    n_stages = 2
    A = _frozen([[0.0, 0.0],
                 [1.0, 0.0]])
    B = _frozen([1 / 2, 1 / 2])
    C = _frozen([0.0, 1.0])


class BogackiShampine(ButcherTableau):
    """Bogacki-Shampine 3(2), 3rd-order solution propagated (Simulink ``ode3``).

    Bogacki & Shampine, "A 3(2) pair of Runge-Kutta formulas", Appl. Math. Lett. 2 (1989)
    321-325. The 4th stage is FSAL; E matches scipy's ``RK23.E``.
    """

    name = "ode3"
    description = "Bogacki-Shampine"
    order = 3
    error_estimator_order = 2
    n_stages = 4
    A = _frozen([[0.0, 0.0, 0.0, 0.0],
                 [1 / 2, 0.0, 0.0, 0.0],
                 [0.0, 3 / 4, 0.0, 0.0],
                 [2 / 9, 1 / 3, 4 / 9, 0.0]])
    B = _frozen([2 / 9, 1 / 3, 4 / 9, 0.0])
    C = _frozen([0.0, 1 / 2, 3 / 4, 1.0])
    E = _frozen([5 / 72, -1 / 12, -1 / 9, 1 / 8])
    fsal = True


class ClassicalRK4(ButcherTableau):
    """The classical 4-stage Runge-Kutta method, order 4 (Simulink ``ode4``)."""

    name = "ode4"
    description = "classical Runge-Kutta"
    order = 4
    n_stages = 4
    A = _frozen([[0.0, 0.0, 0.0, 0.0],
                 [1 / 2, 0.0, 0.0, 0.0],
                 [0.0, 1 / 2, 0.0, 0.0],
                 [0.0, 0.0, 1.0, 0.0]])
    B = _frozen([1 / 6, 1 / 3, 1 / 3, 1 / 6])
    C = _frozen([0.0, 1 / 2, 1 / 2, 1.0])


class DormandPrince(ButcherTableau):
    """Dormand-Prince 5(4), 5th-order solution propagated (Simulink ``ode5``).

    Dormand & Prince, "A family of embedded Runge-Kutta formulae", J. Comput. Appl. Math.
    6 (1980) 19-26. Coefficients, E and the continuous extension P as in scipy's ``RK45``
    (P: Shampine, "Some practical Runge-Kutta formulas", Math. Comp. 46 (1986) 135-150).
    """

    name = "ode5"
    description = "Dormand-Prince"
    order = 5
    error_estimator_order = 4
    n_stages = 7
    A = _frozen([
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0],
    ])
    B = _frozen([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
    C = _frozen([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
    E = _frozen([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525,
                 1 / 40])
    P = _frozen([
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608,
         -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304,
         -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883,
         -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ])
    fsal = True


#: The fixed-step tableaus by Simulink name (read-only).
TABLEAUS: MappingProxyType[str, type[ButcherTableau]] = MappingProxyType({
    tableau.name: tableau
    for tableau in (Euler, Heun, BogackiShampine, ClassicalRK4, DormandPrince)
})
