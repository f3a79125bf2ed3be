"""The search of a tuning study: candidates evaluated as batched runs, an optimizer over
them, the history, and what an interrupted or failed run leaves.

Each evaluation of a set of candidates measures every (candidate, scenario) pair: one
:func:`beltsync.sim.batch.simulate_batch` call in this process, or one per chunk on
Dask workers (:mod:`beltsync.tune.evaluate`; the same numbers). A candidate's objective is the weighted sum
of its terms per scenario, combined over the scenarios (mean or worst); a constraint's
slack is its worst over the scenarios (>= 0: met). The optimizer minimizes the merit,
the objective plus a quadratic penalty on each constraint's violation relative to its
bound; the result is the best candidate found by the feasibility rule: a feasible
candidate beats an infeasible one, feasible ones compare by objective, infeasible ones
by total relative violation. A case whose run fails (non-finite values, a raised flag,
a solver failure) or that cannot be loaded makes its candidate infeasible; it is kept
in the history with its message and the search goes on.

Parameters are searched in scaled coordinates: log10 of the value for ``scale: log``,
else the value over its scale.
"""

from __future__ import annotations

import math
import time as clock
from dataclasses import dataclass, field

import numpy as np

from beltsync.errors import BeltsyncError, DiagramError
from beltsync.tune import measures
from beltsync.tune.spec import TuneSpec

__all__ = ["Evaluation", "TuneOutcome", "Tuning", "tune", "better"]

#: Penalty weight of a violation of one relative unit, times max(1, |initial objective|).
PENALTY = 1e3
#: Merit of a failed candidate, times max(1, |initial objective|).
FAILED = 1e9
#: Forward-difference step of the gradient method, in scaled coordinates.
GRADIENT_STEP = 1e-5


@dataclass
class Evaluation:
    """One candidate: its parameter values, objective, slacks and merit."""

    index: int
    values: dict
    objective: float
    slacks: dict
    merit: float
    failure: str | None = None

    @property
    def feasible(self) -> bool:
        return self.failure is None and all(s >= 0 for s in self.slacks.values())

    @property
    def violation(self) -> float:
        return sum(-s for s in self.slacks.values() if s < 0)


def better(a: Evaluation, b: Evaluation | None) -> bool:
    """Whether `a` beats `b` by the feasibility rule."""
    if b is None:
        return True
    if a.failure is not None:
        return False
    if b.failure is not None:
        return True
    if a.feasible != b.feasible:
        return a.feasible
    if a.feasible:
        return a.objective < b.objective
    return a.violation < b.violation


@dataclass
class TuneOutcome:
    """The end of a search: the initial and best candidates, the history, the status
    (``converged``; ``max_evaluations``: the budget ended it; ``not_converged``: the
    optimizer stopped without meeting its tolerance; ``interrupted``), the
    optimizer's message."""

    spec: TuneSpec
    initial: Evaluation
    best: Evaluation
    history: list
    status: str
    message: str
    seconds: float
    failures: int = 0
    names: list = field(default_factory=list)

    @property
    def evaluations(self) -> int:
        return len(self.history)

    def set_lines(self) -> list[str]:
        """The tuned values as ``--set`` options."""
        return [f"--set {n}={_text(v)}" for n, v in self.best.values.items()]

    def summary(self) -> dict:
        """What ``beltsync tune --json`` prints."""
        return {"tuning": self.spec.name, "status": self.status, "message": self.message,
                "parameters": dict(self.best.values),
                "objective": _json(self.best.objective),
                "constraints": {k: _json(v) for k, v in self.best.slacks.items()},
                "feasible": self.best.feasible, "evaluations": self.evaluations,
                "failed_evaluations": self.failures,
                "initial": {"parameters": dict(self.initial.values),
                            "objective": _json(self.initial.objective),
                            "constraints": {k: _json(v)
                                            for k, v in self.initial.slacks.items()}},
                "method": self.spec.method, "scenarios": len(self.spec.scenarios),
                "combine": self.spec.combine, "seconds": round(self.seconds, 3)}


def _json(value):
    return None if value is None or not math.isfinite(value) else float(value)


def _text(value: float) -> str:
    return repr(float(value))


class _Budget(Exception):
    """The evaluation budget is spent."""


class Tuning:
    """A tuning study ready to search (:func:`tune` runs it).

    Parameters
    ----------
    spec : TuneSpec
    progress : callable, optional
        Called with one line (evaluations, best so far, time left) as the search goes.
    on_evaluation : callable, optional
        Called with each :class:`Evaluation` (a raised ``KeyboardInterrupt`` ends the
        search as an interruption does).
    evaluator : optional
        Where the cases are measured (:mod:`beltsync.tune.evaluate`, entered); default
        a :class:`~beltsync.tune.evaluate.LocalEvaluator` (this process).

    Raises
    ------
    DiagramError
        A parameter the diagram does not have, a signal it does not log (naming the
        study's file and line).
    """

    def __init__(self, spec: TuneSpec, progress=None, on_evaluation=None,
                 evaluator=None):
        from beltsync.diagram.resolve import load_model
        from beltsync.tune.evaluate import LocalEvaluator, base_overrides
        self.spec = spec
        self.progress = progress
        self.on_evaluation = on_evaluation
        self.history: list[Evaluation] = []
        self.best: Evaluation | None = None
        self.failures = 0
        self._scale = 1.0
        self._started = clock.perf_counter()
        self._said = 0.0
        self._seen: dict = {}            # scaled point -> its Evaluation
        base = base_overrides(spec)
        try:
            self.model = load_model(spec.diagram, base)
        except BeltsyncError as error:
            raise DiagramError(f"the diagram refuses the study's set: {error}",
                               file=spec.file, field="set") from None
        for p in spec.parameters:
            try:
                load_model(spec.diagram, {**base, p.name: _text(p.initial)})
            except BeltsyncError as error:
                message = error.message.removeprefix(f"--set {p.name}: ")
                raise DiagramError(message, file=spec.file, line=p.line,
                                   field=f"parameters.{p.name}") from None
        logged = sorted(self.model.log)
        for k, item in enumerate([*spec.objective, *spec.constraints]):
            kind = item.kind
            if (kind in ("integral", "step", "final", "signal", "peak")
                    and item.signal not in logged):
                where = "objective" if k < len(spec.objective) else "constraints"
                raise DiagramError(f"signal {item.signal!r} is not logged by the diagram "
                                   f"(logged: {', '.join(logged) or 'none'})",
                                   file=spec.file, line=item.line, field=where)
        for p in spec.parameters:               # --method may have changed it
            if spec.method == "differential-evolution" and not (
                    math.isfinite(p.lower) and math.isfinite(p.upper)):
                raise DiagramError("differential-evolution needs a finite lower and "
                                   "upper bound", file=spec.file, line=p.line,
                                   field=f"parameters.{p.name}")
        for k, item in enumerate([*spec.objective, *spec.constraints]):
            if item.kind != "margin":
                continue
            where = "objective" if k < len(spec.objective) else "constraints"
            try:                              # the break point, before any search
                model = load_model(spec.diagram, {**base, **dict(item.overrides)})
                measures.margin_metric(model, item.what, item.signal)
            except BeltsyncError as error:
                raise DiagramError(f"{item.what} at {item.signal!r}: {error.message}",
                                   file=spec.file, line=item.line, field=where) from None
        self.lower = np.array([self._to_z(p, p.lower) for p in spec.parameters])
        self.upper = np.array([self._to_z(p, p.upper) for p in spec.parameters])
        self.z0 = np.array([self._to_z(p, p.initial) for p in spec.parameters])
        self.evaluator = evaluator or LocalEvaluator(spec, self.model)

    # -- coordinates -----------------------------------------------------------------
    @staticmethod
    def _to_z(p, x: float) -> float:
        if p.log:
            return math.log10(x) if x > 0 else -math.inf
        return x / p.scale

    def values(self, z) -> dict:
        """The parameter values (by ``--set`` name) at scaled point `z`."""
        out = {}
        for p, zi in zip(self.spec.parameters, np.clip(z, self.lower, self.upper)):
            x = 10.0 ** zi if p.log else zi * p.scale
            if math.isclose(x, p.initial, rel_tol=1e-13, abs_tol=0.0):
                x = p.initial                # the initial point, not its round trip
            out[p.name] = float(min(max(x, p.lower), p.upper))
        return out

    # -- evaluation ------------------------------------------------------------------
    def evaluate(self, points) -> list[Evaluation]:
        """Evaluate scaled points (each shape ``(n_parameters,)``): every (candidate,
        scenario) case measured by the evaluator (one batch here, or chunks on Dask
        workers: :mod:`beltsync.tune.evaluate`)."""
        spec = self.spec
        if self.best is not None and len(self.history) >= spec.max_evaluations:
            raise _Budget
        keys = [tuple(float(v) for v in np.asarray(z, dtype=float)) for z in points]
        if all(k in self._seen for k in keys):          # scipy asks again: no new runs
            return [self._seen[k] for k in keys]
        candidates = [self.values(z) for z in points]
        cases = []
        for values in candidates:
            for s in spec.scenarios:
                case = {**spec.overrides, **s.overrides,
                        **{n: _text(v) for n, v in values.items()}}
                if s.seed is not None:
                    case["seed"] = str(s.seed)
                cases.append(case)
        measured = self.evaluator.measure(cases)
        out = []
        n = len(spec.scenarios)
        for k, values in enumerate(candidates):
            ev = self._candidate(values, measured[k * n:(k + 1) * n])
            out.append(ev)
            self._seen[keys[k]] = ev
            self._record(ev)
        return out

    def _candidate(self, values, measured) -> Evaluation:
        """The candidate of `values` from its scenarios' measures (``(objective,
        slacks)`` or a failure's message): the objective combined (mean or worst),
        each slack its worst."""
        spec = self.spec
        index = len(self.history)
        objectives, slacks = [], {c.name: math.inf for c in spec.constraints}
        for item in measured:
            if isinstance(item, str):
                return self._failed(index, values, item)
            objective, case_slacks = item
            objectives.append(objective)
            for c in spec.constraints:
                slacks[c.name] = min(slacks[c.name], case_slacks[c.name])
        objective = (float(np.mean(objectives)) if spec.combine == "mean"
                     else float(np.max(objectives)))
        if not math.isfinite(objective):
            return self._failed(index, values, "the objective is not finite", slacks,
                                objective)
        for c in spec.constraints:
            if not math.isfinite(slacks[c.name]) and slacks[c.name] < 0:
                return self._failed(index, values, f"constraint {c.name} undefined",
                                    slacks, objective)
        ev = Evaluation(index, values, objective, slacks, 0.0)
        ev.merit = self._merit_of(ev)
        return ev

    def _failed(self, index, values, message, slacks=None, objective=math.inf):
        self.failures += 1
        slacks = slacks or {c.name: -math.inf for c in self.spec.constraints}
        return Evaluation(index, values, objective, slacks, FAILED * self._scale,
                          failure=message)

    def _record(self, ev: Evaluation) -> None:
        self.history.append(ev)
        if better(ev, self.best):
            self.best = ev
        if self.progress is not None:
            now = clock.perf_counter()
            if now - self._said >= 0.5 or len(self.history) == self.spec.max_evaluations:
                self._said = now
                elapsed = now - self._started
                n, total = len(self.history), self.spec.max_evaluations
                left = elapsed / n * max(total - n, 0)
                state = "feasible" if self.best.feasible else "infeasible"
                self.progress(f"tune: {n}/{total} evaluations, best objective "
                              f"{self.best.objective:.6g} ({state}), at most "
                              f"{left:.0f} s left")
        if self.on_evaluation is not None:
            self.on_evaluation(ev)

    def merit(self, z) -> float:
        return self.evaluate([np.asarray(z, dtype=float)])[0].merit

    # -- the search ------------------------------------------------------------------
    def run(self) -> TuneOutcome:
        """Search; returns the outcome (also when interrupted or out of budget)."""
        spec = self.spec
        initial = self.evaluate([self.z0])[0]
        if not math.isfinite(initial.objective):
            why = initial.failure or "the objective is not finite"
            what = ("the objective is not finite at the initial point"
                    if why == "the objective is not finite"
                    else f"the initial point cannot be evaluated, so neither can the "
                         f"objective ({why})")
            raise DiagramError(what, file=spec.file, field="objective")
        self._scale = max(1.0, abs(initial.objective))
        initial.merit = self._merit_of(initial)
        status, message = "converged", ""
        try:
            success, message = self._optimize()
            if not success:
                status = "not_converged"
        except _Budget:
            status, message = "max_evaluations", (f"stopped after {len(self.history)} "
                                                  "evaluations (max_evaluations)")
        except KeyboardInterrupt:
            status, message = "interrupted", (f"interrupted after {len(self.history)} "
                                              "evaluations; the best so far is kept")
        if status != "interrupted" and len(self.history) >= spec.max_evaluations - 2:
            status = "max_evaluations" if status != "converged" else status
        return TuneOutcome(spec, initial, self.best, self.history, status, message,
                           clock.perf_counter() - self._started, self.failures,
                           [p.name for p in spec.parameters])

    def _merit_of(self, ev: Evaluation) -> float:
        """The objective plus PENALTY (times the objective's scale) per squared
        violation relative to the constraint's bound."""
        penalty = 0.0
        for c in self.spec.constraints:
            s = ev.slacks[c.name]
            if s < 0 and math.isfinite(s):
                bound = c.upper if c.kind == "step" else (
                    c.lower if c.kind == "margin" else max(abs(c.lower or 0.0),
                                                            abs(c.upper or 0.0)))
                if bound == 0:
                    bound = 1.0               # a bound at 0: the violation itself
                penalty += (s / max(abs(bound), 1e-12)) ** 2
        return ev.objective + PENALTY * self._scale * penalty

    def _bounds(self):
        return [(lo if math.isfinite(lo) else None, hi if math.isfinite(hi) else None)
                for lo, hi in zip(self.lower, self.upper)]

    def _optimize(self) -> str:
        from scipy import optimize
        spec = self.spec
        left = max(spec.max_evaluations - len(self.history), 1)
        if spec.method == "nelder-mead":
            n = len(self.z0)
            simplex = [self.z0.copy()]
            for i, p in enumerate(spec.parameters):
                z = self.z0.copy()
                step = 0.25 if p.log else 1.0
                z[i] = z[i] + step if z[i] + step <= self.upper[i] else z[i] - step
                simplex.append(z)
            result = optimize.minimize(
                self.merit, self.z0, method="Nelder-Mead", bounds=self._bounds(),
                options={"maxfev": left, "xatol": spec.tolerance,
                         "fatol": spec.tolerance * self._scale,
                         "initial_simplex": np.array(simplex[:n + 1])})
        elif spec.method == "powell":
            result = optimize.minimize(
                self.merit, self.z0, method="Powell", bounds=self._bounds(),
                options={"maxfev": left, "xtol": spec.tolerance, "ftol": spec.tolerance})
        elif spec.method == "gradient":
            result = optimize.minimize(self._merit_and_gradient, self.z0, jac=True,
                                       method="L-BFGS-B", bounds=self._bounds(),
                                       options={"maxfun": left, "ftol": spec.tolerance,
                                                "gtol": spec.tolerance})
        else:
            popsize = 10
            # three quarters of the budget to the generations, the rest to the final
            # local polish (L-BFGS-B from the best member)
            generations = max(1, (3 * left) // (4 * popsize * len(self.z0)) - 1)
            result = optimize.differential_evolution(
                self._merits, list(zip(self.lower, self.upper)), x0=self.z0,
                popsize=popsize, maxiter=generations, tol=spec.tolerance,
                seed=spec.seed, polish=True, vectorized=True, updating="deferred")
        return bool(result.success), str(result.message)

    def _merits(self, Z):
        """Vectorized merit for differential evolution: Z shape (n_parameters, S), or
        one point (n_parameters,) for the final polish."""
        Z = np.asarray(Z, dtype=float)
        if Z.ndim == 1:                       # the polishing step asks one point
            return self.evaluate([Z])[0].merit
        return np.array([e.merit for e in self.evaluate(list(Z.T))])

    def _merit_and_gradient(self, z):
        """Merit and its forward-difference gradient, the n + 1 points as one batch."""
        z = np.asarray(z, dtype=float)
        points, steps = [z], []
        for i in range(z.size):
            h = GRADIENT_STEP * max(1.0, abs(z[i]))
            if z[i] + h > self.upper[i]:
                h = -h
            e = z.copy()
            e[i] += h
            points.append(e)
            steps.append(h)
        merits = [e.merit for e in self.evaluate(points)]
        gradient = np.array([(merits[i + 1] - merits[0]) / steps[i]
                             for i in range(z.size)])
        return merits[0], gradient


def tune(spec: TuneSpec, progress=None, on_evaluation=None, scheduler: str = "local",
         address: str | None = None, jobs: int = 0) -> TuneOutcome:
    """Run the tuning study `spec` (see :class:`Tuning`): its cases in this process
    (`scheduler` ``"local"``) or as chunks on Dask workers (``"dask"``: the scheduler
    at `address`, else a ``LocalCluster`` of `jobs` worker processes, 0: one per
    core); the same outcome on both. The study is checked before a cluster starts."""
    from beltsync.tune.evaluate import evaluator_for
    tuning = Tuning(spec, progress=progress, on_evaluation=on_evaluation)
    with evaluator_for(spec, tuning.model, scheduler, address, jobs) as evaluator:
        tuning.evaluator = evaluator
        return tuning.run()
