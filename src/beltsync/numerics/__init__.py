"""Numerical integration apart from any model: Butcher tableaus (``tableaus``), one
Runge-Kutta step and its dense output (``rk``), and the solvers offered by name
(``registry``). Imports only numpy, scipy and :mod:`beltsync.errors`, so that every
other layer may use it."""

from beltsync.numerics.registry import (SOLVERS, VARIABLE_STEP_METHODS, get_solver,
                                        is_fixed_step)
from beltsync.numerics.rk import dense_output, rk_step
from beltsync.numerics.tableaus import TABLEAUS, ButcherTableau

__all__ = ["SOLVERS", "TABLEAUS", "VARIABLE_STEP_METHODS", "ButcherTableau",
           "dense_output", "get_solver", "is_fixed_step", "rk_step"]
