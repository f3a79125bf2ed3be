"""The reference engine: python-control's flat interconnection evaluates every output
and derivative (:mod:`beltsync.sim.engines` says what an engine answers; only the
sample-hit updates use the blocks' ``hold`` functions). Slow, but python-control is
the ground truth the other engines are checked against. Imported by
:func:`beltsync.sim.run.simulate` when ``engine="reference"`` is asked for: the one
module of the simulator that imports python-control."""

from __future__ import annotations

import numpy as np

from beltsync.diagram.build import build_flat_system
from beltsync.errors import SimulationError
from beltsync.sim.engines import PythonEngine, quiet
from beltsync.sim.layout import Layout
from beltsync.sim.loop_systems import flat_loop_system
from beltsync.sim.loops import ARITHMETIC_ERRORS
from beltsync.sim.loops import arithmetic_failure as _arithmetic

__all__ = ["ReferenceEngine"]

# python-control's interconnection repeats its output evaluation until the values stop
# changing; a NaN never equals itself, so a NaN ends that as "algebraic loop detected".
_NAN_IN_LOOP = (*ARITHMETIC_ERRORS, RuntimeError)


def _reference_failure(error: Exception) -> bool:
    """Whether python-control's `error` may come from a non-finite value (or is a
    marked loop's failed solve, :class:`beltsync.sim.loop_systems.LoopSolveFailed`,
    whose message starts "algebraic loop torn at")."""
    if isinstance(error, RuntimeError):
        return "algebraic loop" in str(error)
    return _arithmetic(error)


def _not_evaluable(file: str, t: float, error=None) -> SimulationError:
    """python-control's interconnection gave up ("algebraic loop detected") where the
    blocks' own functions give finite values: its fixed-point iteration starts from
    zero inputs, and a block that is not finite at zero (``1/u``, ``log u``) leaves a
    NaN it never recovers from; or a marked loop's solve from ``z = 0`` failed where
    the python engine's, from its last solution, did not. One line, naming the way
    out."""
    why = ("its iteration over the feedthrough blocks starts from zero inputs, where a "
           "block is not finite")
    if error is not None and str(error).startswith("algebraic loop torn at"):
        why = f"it solves each algebraic loop from zero, and the {error}"
    return SimulationError(f"the reference engine (python-control's interconnection) "
                           f"cannot evaluate this diagram at t = {t:.10g} s: {why}; use "
                           "--engine python or compiled", file=file)



class ReferenceEngine(PythonEngine):
    """The flat python-control interconnection: python-control computes every output
    and derivative; only the sample-hit updates use the blocks' ``hold`` functions.
    Where python-control's evaluation fails on arithmetic, the blocks' own functions
    give the values (NaN where a block failed), as on the python engine. A marked loop
    is solved inside the interconnection (:mod:`beltsync.sim.loop_systems`); where a
    solve fails at python-control's last pass, the blocks' own functions evaluate the
    diagram (the python engine's solve then records the failure in the loop memory and
    the run ends ``failed``)."""

    name = "reference"

    def __init__(self, layout: Layout, model, inputs=None):
        super().__init__(layout, inputs)
        self.file = model.file
        self._loops = None
        if layout.flat.loops:
            self._loops = flat_loop_system(layout.flat, model.name)
            self.system = self._loops.system
        else:
            self.system = build_flat_system(model, flat=layout.flat)

    def signals(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        y = np.zeros(self.layout.n_signals)
        with quiet():
            self._reference_signals_into(t, np.asarray(x, dtype=float), u, y)
        return y

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        with quiet():
            try:
                return np.asarray(self.system.dynamics(t, x, u), dtype=float).reshape(-1)
            except _NAN_IN_LOOP as error:
                if not _reference_failure(error):
                    raise
                dx = super().derivatives(t, x, u)
                if isinstance(error, RuntimeError) and np.isfinite(dx).all():
                    raise _not_evaluable(self.file, t, error) from None
                return dx

    def _reference_signals_into(self, t, x, u, y) -> None:
        try:
            out = np.asarray(self.system.output(t, x, u), dtype=float).reshape(-1)
        except _NAN_IN_LOOP as error:
            if not _reference_failure(error):
                raise
            self._signals_into(t, x, u, y)
            if isinstance(error, RuntimeError) and np.isfinite(y).all():
                raise _not_evaluable(self.file, t, error) from None
            return
        y[:out.size] = out
        y[out.size:] = np.asarray(u, dtype=float).reshape(-1)

    def signals_into(self, t, x, u, P, y, w) -> None:
        self._reference_signals_into(t, x, self._u(t, u), y)

    def loop_functions(self) -> dict:
        functions = super().loop_functions()

        def updates_into(t, x, u, P, y, w, dx):
            dx[:] = self.derivatives(t, x, self._u(t, u))

        def nothing(t, x, u, P, y, w):
            """The derivative asks python-control for the signals it needs itself."""

        functions.update(updates_into=updates_into, stage_signals_into=nothing)
        return functions
