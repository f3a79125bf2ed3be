"""The solvers a simulation may use, by name (kept for callers of this path).

The registry lives below the diagram layer, in :mod:`beltsync.numerics`; import it
from there.
"""

from beltsync.numerics.registry import (SOLVERS, VARIABLE_STEP_METHODS, get_solver,
                                        is_fixed_step)

__all__ = ["SOLVERS", "VARIABLE_STEP_METHODS", "get_solver", "is_fixed_step"]
