"""Simulation: numerical solvers (``solvers``, ``tableaus``).

See ``README.md`` in this folder for the layout and the solver contract.
"""

from beltsync.sim.solvers import (
    EVENT_XTOL,
    SOLVERS,
    VARIABLE_STEP_METHODS,
    IntegrationResult,
    dense_output,
    fixed_step_method,
    get_solver,
    integrate_fixed,
    is_fixed_step,
    rk_step,
    solve,
)
from beltsync.sim.tableaus import TABLEAUS

__all__ = [
    "EVENT_XTOL", "SOLVERS", "TABLEAUS", "VARIABLE_STEP_METHODS", "IntegrationResult",
    "dense_output", "fixed_step_method", "get_solver", "integrate_fixed",
    "is_fixed_step", "rk_step", "solve",
]
