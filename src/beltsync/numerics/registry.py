"""The solvers offered by name: Simulink's fixed-step ``ode1``-``ode5`` and scipy's
variable-step ``RK45``, ``DOP853`` and ``LSODA``.

Below the diagram layer (a diagram's ``solver.method`` is checked against it when the
diagram is loaded) and the simulator (which runs them); imports only numpy, scipy (when a
variable-step class is asked for) and :mod:`beltsync.errors`.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Mapping

from beltsync.errors import SimulationError
from beltsync.numerics.tableaus import TABLEAUS

__all__ = ["SOLVERS", "VARIABLE_STEP_METHODS", "get_solver", "is_fixed_step"]


class _ScipyMethods(Mapping):
    """scipy's ``OdeSolver`` classes by name, read-only; scipy.integrate is imported
    when a class is first asked for, not when a diagram's solver name is checked (a
    diagram is loaded without scipy: ``beltsync check`` does not need it)."""

    def __init__(self, names: tuple[str, ...]):
        self._names = names

    def __getitem__(self, name: str) -> type:
        if name not in self._names:
            raise KeyError(name)
        return getattr(importlib.import_module("scipy.integrate"), name)

    def __iter__(self):
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


#: scipy's variable-step solvers offered by name (read-only).
VARIABLE_STEP_METHODS = _ScipyMethods(("RK45", "DOP853", "LSODA"))


class _Solvers(Mapping):
    """Every solver by name, read-only: the tableaus, then scipy's methods."""

    def __getitem__(self, name: str) -> type:
        return TABLEAUS[name] if name in TABLEAUS else VARIABLE_STEP_METHODS[name]

    def __iter__(self):
        yield from TABLEAUS
        yield from VARIABLE_STEP_METHODS

    def __len__(self) -> int:
        return len(TABLEAUS) + len(VARIABLE_STEP_METHODS)


#: Every solver by name: a tableau class (fixed step) or a scipy ``OdeSolver`` class.
SOLVERS = _Solvers()

# Names users coming from MATLAB type, and the solver here that does the same job.
_MATLAB_HINTS = {"ode45": "RK45"}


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
        A :class:`~beltsync.numerics.tableaus.ButcherTableau` subclass (fixed step) or
        a :class:`scipy.integrate.OdeSolver` subclass (variable step).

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
