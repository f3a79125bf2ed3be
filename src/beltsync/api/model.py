""":class:`Model`: a diagram ready to simulate, linearize or draw.

A :class:`Model` (made by :func:`beltsync.load`, :mod:`beltsync.api.loading`) holds the
resolved tree of :func:`beltsync.diagram.resolve.load_model`, a
:class:`~beltsync.diagram.tree.Subsystem` with its flat graph, and remembers how it was
loaded, so that a run with another ``seed`` reloads it with that override (the seed is
a diagram parameter that blocks' values may depend on).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from beltsync.api import arguments
from beltsync.api.errors import user_errors
from beltsync.errors import DiagramError

__all__ = ["Model", "ENGINES"]

#: Engines of :meth:`Model.simulate`. ``auto``: the compiled fast path if the structure
#: is compiled already, else whichever of compiling and the python engine gives this
#: run's result sooner (``beltsync.sim.auto``).
ENGINES = ("auto", "compiled", "python", "reference")


class Model:
    """A checked diagram: simulate it, linearize it, draw it.

    Made by :func:`beltsync.load`. Attributes are read-only views of the diagram.

    Attributes
    ----------
    name : str
        The diagram's name.
    file : str
        The file it was read from (``<string>``/``<dict>`` for text or a dict).
    parameters : dict
        The diagram's own parameters, evaluated.
    inputs, outputs : dict
        Name -> size of the diagram's declared inputs and outputs.
    log : list of str
        The labels of the logged signals.
    resolved : beltsync.diagram.resolve.Model
        The resolved tree the lower layers work on.
    """

    def __init__(self, resolved, reload, shown_file: str | None = None):
        self.resolved = resolved
        self._reload = reload
        self._shown_file = shown_file

    # -- what it is ---------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.resolved.name

    @property
    def file(self) -> str:
        return self._shown_file or self.resolved.file

    @property
    def parameters(self) -> dict:
        return dict(self.resolved.params)

    @property
    def inputs(self) -> dict:
        return {name: exposed.port.size for name, exposed in self.resolved.inputs.items()}

    @property
    def outputs(self) -> dict:
        return {name: exposed.port.size for name, exposed in self.resolved.outputs.items()}

    @property
    def log(self) -> list[str]:
        return list(self.resolved.log)

    def __repr__(self) -> str:
        return f"<beltsync.Model {self.name!r} from {self.file}>"

    def connections(self) -> str:
        """The connection table ``beltsync check`` prints, as text."""
        from beltsync.diagram.check import connection_table
        text = connection_table(self.resolved)
        if self._shown_file:        # text or a dict: name it so, not the scratch file
            text = text.replace(self.resolved.file, self._shown_file)
        return text

    # -- running ------------------------------------------------------------------------
    @user_errors
    def simulate(self, engine: str = "auto", solver: str | None = None,
                 step: float | None = None, stop_time: float | None = None,
                 seed: int | None = None, inputs=None, progress=None):
        """Run the diagram.

        Parameters
        ----------
        engine : {"auto", "compiled", "python", "reference"}
            ``auto`` (default): the numba fast path if this structure is compiled
            already, else whichever of compiling and the python engine gives this run's
            result sooner; ``compiled``: the numba fast path; ``python``: the blocks'
            functions uncompiled; ``reference``: python-control's interconnection.
        solver : str, optional
            ``ode1`` .. ``ode5`` (fixed step), ``RK45``, ``DOP853``, ``LSODA``; default
            the diagram's.
        step, stop_time : float, optional
            Fixed step and length of the run (s); default the diagram's.
        seed : int, optional
            The diagram's ``seed`` parameter (noise realisation); the diagram is
            reloaded with it.
        inputs : array_like or callable, optional
            The diagram's inputs: a vector held for the run, or ``u(t)`` (python and
            reference engines). Default zeros.
        progress : callable, optional
            Called with one line of text when something slow starts (a first
            compile).

        Returns
        -------
        Result
        """
        from beltsync.api.result import Result
        from beltsync.sim.run import simulate
        engine, solver, step, stop_time = self._run_arguments(engine, solver, step,
                                                              stop_time, progress)
        seed = arguments.whole(seed, "seed")
        inputs = self._inputs(inputs, callable_ok=True)
        resolved = self.resolved
        if seed is not None:
            resolved = self._reload({"seed": str(seed)})
        run = simulate(resolved, engine=engine, inputs=inputs, solver=solver, step=step,
                       stop_time=stop_time, progress=progress)
        return Result.of(run, self if resolved is self.resolved else
                         Model(resolved, self._reload, self._shown_file))

    @user_errors
    def simulate_batch(self, seeds=None, set=None, engine: str = "auto",
                       solver: str | None = None, step: float | None = None,
                       stop_time: float | None = None, inputs=None, log: bool = False,
                       progress=None):
        """Run the diagram once per case, all cases in one compiled call, parallel
        over the cores (``beltsync.sim.batch``).

        Parameters
        ----------
        seeds : sequence of int, optional
            Each case's ``seed``.
        set : sequence of dict, optional
            Each case's overrides, as :func:`beltsync.load`'s ``set`` (added to this
            model's own).
        engine, solver, step, stop_time, inputs, progress :
            As :meth:`simulate`, for every case (``auto`` and ``compiled`` run the
            batch compiled; ``python`` and ``reference`` case by case).
        log : bool
            Keep every run's logged signals (``.results``); without, each case keeps
            its stop reason, stop time and the final, smallest and largest value of
            each logged signal (memory independent of the runs' length).

        Returns
        -------
        beltsync.sim.batch.BatchResult
            Per-case arrays: ``stop_reason``, ``stop_time``, ``message``, ``final``,
            ``minimum``, ``maximum`` (by signal label), ``metrics()``; bit for bit
            what :meth:`simulate` gives each case.
        """
        from beltsync.sim.batch import simulate_batch
        engine, solver, step, stop_time = self._run_arguments(engine, solver, step,
                                                              stop_time, progress)
        seeds = arguments.seeds(seeds, "seeds")
        cases = arguments.mappings(set, "set")
        log = arguments.flag(log, "log")
        inputs = self._inputs(inputs, callable_ok=True)
        if seeds is not None and cases is not None and len(seeds) != len(cases):
            raise DiagramError(f"seeds has {len(seeds)} cases and set {len(cases)}: give "
                               "one of each per case", field="set")
        overrides = None if cases is None else [
            {k: arguments.override_text(v) for k, v in case.items()} for case in cases]
        return simulate_batch(self.resolved, seeds=seeds, overrides=overrides,
                              engine=engine, inputs=inputs, solver=solver, step=step,
                              stop_time=stop_time, log=log, loader=self._reload,
                              progress=progress)

    def _run_arguments(self, engine, solver, step, stop_time, progress) -> tuple:
        """The run arguments of :meth:`simulate` checked (types, then values)."""
        from beltsync.numerics import get_solver
        engine = arguments.choice(engine, "engine", ENGINES)
        solver = arguments.optional_text(solver, "solver", "a solver's name")
        if solver is not None:
            get_solver(solver)
        step = arguments.number(step, "step", positive=True)
        stop_time = arguments.number(stop_time, "stop_time", positive=True)
        if progress is not None and not callable(progress):
            raise TypeError(f"progress must be a function of one text, got "
                            f"{type(progress).__name__}")
        return engine, solver, step, stop_time

    def _inputs(self, inputs, callable_ok: bool):
        """`inputs` checked: None, a function of t, or a vector of the diagram's input
        elements."""
        if inputs is None or (callable_ok and callable(inputs)):
            return inputs
        size = sum(self.inputs.values())
        return arguments.vector(inputs, "inputs", size)

    # -- linear analysis ----------------------------------------------------------------
    @user_errors
    def system(self):
        """The diagram as python-control interconnections.

        Returns
        -------
        control.InterconnectedSystem or control.NonlinearIOSystem
            One subsystem per block (composites nested), inputs and outputs named
            from the diagram's ``inputs:`` and ``outputs:`` (``theta_dot_cmd[0]``).
            A diagram that marks algebraic loops (python-control cannot solve them)
            gives the flat interconnection the analyses use instead, each loop one
            subsystem whose outputs are found by Newton's method, with the nested
            system's state, input and output names
            (:func:`beltsync.analysis.linearize.analysis_system`).
        """
        from beltsync.analysis.linearize import analysis_system
        return analysis_system(self.resolved)

    @user_errors
    def operating_point(self) -> dict:
        """The equilibrium with zero inputs nearest the diagram's initial state.

        Returns
        -------
        dict
            ``states``, ``inputs``, ``outputs`` (lists), their ``*_labels``,
            ``residual`` (max abs dx/dt there) and ``shift`` (max distance from the
            initial state).
        """
        from beltsync.analysis.linear import operating_point
        return operating_point(self.resolved)

    @user_errors
    def linearize(self, point: dict | None = None):
        """The diagram linearized about `point` (default :meth:`operating_point`).

        Returns
        -------
        control.StateSpace
            With the diagram's input, output and state names.
        """
        from beltsync.analysis.linear import linearize_model
        from beltsync.analysis.linearize import analysis_system
        if point is None:
            return linearize_model(self.resolved, None)
        if not isinstance(point, dict):
            raise TypeError(f"point must be a dict with 'states' (and 'inputs'), as "
                            f"operating_point() gives, got {type(point).__name__}")
        if "states" not in point:
            raise DiagramError("point: expected a dict with 'states' (a list, one number "
                               "per state) and optionally 'inputs', as operating_point() "
                               "gives", field="point")
        system = analysis_system(self.resolved)
        given = {"states": arguments.vector(point["states"], "point['states']",
                                            system.nstates),
                 "inputs": arguments.vector(point.get("inputs", [0.0] * system.ninputs),
                                            "point['inputs']", system.ninputs)}
        return linearize_model(self.resolved, given, system)

    @user_errors
    def step(self, output: str | None = None, stop_time: float | None = None,
             small_step: float = 0.01, engine: str = "python", nonlinear: bool = True):
        """The step analysis of ``beltsync step``: operating point, linearization, poles,
        unit step metrics per channel, and a small nonlinear step for comparison.

        Parameters
        ----------
        output : str, optional
            The output paired with the inputs (default: the first with as many
            elements as the inputs).
        stop_time : float, optional
            Length of the responses (s); default the diagram's stop time.
        small_step : float
            Size of the nonlinear overlay's step (input units).
        engine : {"python", "compiled", "reference"}
            Engine of the nonlinear overlay.
        nonlinear : bool
            Run the nonlinear overlay.

        Returns
        -------
        StepAnalysis
            Its :meth:`~StepAnalysis.summary` is what ``beltsync step --json`` prints.
        """
        from beltsync.analysis.overlay import StepRuns, tracking_output
        from beltsync.api.step import StepAnalysis
        output = arguments.optional_text(output, "output", "an output's name")
        stop_time = arguments.number(stop_time, "stop_time", positive=True)
        small_step = arguments.number(small_step, "small_step", allow_none=False)
        engine = arguments.choice(engine, "engine", ("python", "compiled", "reference"))
        nonlinear = arguments.flag(nonlinear, "nonlinear")
        runs = None
        if nonlinear:
            # the overlay's runs need no python-control: started first, they run in a
            # second process (where a core is spare) while this one imports it
            chosen = tracking_output(self.resolved, output)
            try:
                end = float(stop_time if stop_time is not None
                            else self.resolved.solver.stop_time)
                ready = (small_step > 0 and math.isfinite(small_step) and end > 0
                         and math.isfinite(end))
            except (TypeError, ValueError):
                ready = False           # step_analysis refuses them, in its order
            if ready:
                runs = StepRuns(self.resolved, chosen, small_step, end, engine)
        try:
            from beltsync.analysis.linear import step_analysis
            report = step_analysis(self.resolved, output=output, stop_time=stop_time,
                                   small_step=small_step, engine=engine,
                                   nonlinear=nonlinear, runs=runs)
        finally:
            if runs is not None:
                runs.close()
        return StepAnalysis(report, self.name)

    @user_errors
    def bode(self, break_at: str | None = None, omega=None):
        """The analysis of ``beltsync bode``: frequency response of the linearization
        from the diagram's inputs to its outputs (if it declares both), and the gain and
        phase margins of the loop broken at `break_at`.

        Parameters
        ----------
        break_at : str, optional
            A one-element signal (``block.port`` or ``block.port[k]``) whose loop to
            break (``"arm.theta_dot[0]"``), as ``--break``.
        omega : array_like, optional
            Frequencies (rad/s); default a grid around the poles and zeros.

        Returns
        -------
        BodeAnalysis
            Its :meth:`~BodeAnalysis.summary` is what ``beltsync bode --json`` prints.

        Raises
        ------
        beltsync.DiagramError
            A diagram without inputs and outputs and no `break_at`, a bad break point,
            no equilibrium, bad frequencies.
        """
        from beltsync.analysis import frequency
        from beltsync.api.bode import BodeAnalysis
        break_at = arguments.optional_text(break_at, "break_at", "a signal path as "
                                           "block.port[k]")
        omega = arguments.frequencies(omega)
        resolved = self.resolved
        response = (frequency.frequency_analysis(resolved, omega)
                    if resolved.inputs and resolved.outputs else None)
        loop = (frequency.loop_analysis(resolved, break_at, omega)
                if break_at is not None else None)
        if response is None and loop is None:
            raise DiagramError("the diagram has no inputs: and outputs: to give a "
                                "frequency response; name a loop with break_at",
                                file=self.file, field="break_at")
        return BodeAnalysis(self.name, response, loop)

    @user_errors
    def frequency_response(self, omega=None):
        """:meth:`bode` without a loop: the response from the diagram's inputs to its
        outputs (a :class:`BodeAnalysis`; ``magnitude[i, j]``, ``phase[i, j]`` of
        output `i` for input `j` at ``omega``, rad/s)."""
        if not (self.inputs and self.outputs):
            raise DiagramError("a frequency response needs the diagram's inputs: and "
                               "outputs:", file=self.file, field="inputs")
        return self.bode(omega=omega)

    @user_errors
    def margins(self, break_at: str, omega=None) -> dict:
        """The gain and phase margins, crossover frequencies and closed-loop -3 dB
        bandwidth of the loop broken at `break_at` (:attr:`BodeAnalysis.margins`; the
        ``loop.margins`` of ``beltsync bode --break BREAK_AT --json``)."""
        from beltsync.analysis.frequency import loop_analysis
        if not isinstance(break_at, str):
            raise TypeError(f"break_at must be a signal path as block.port[k] (a str), "
                            f"got {type(break_at).__name__}")
        omega = arguments.frequencies(omega)
        return dict(loop_analysis(self.resolved, break_at, omega)["margins"])

    @user_errors
    def tune(self, parameters: dict, objective, constraints=None, robust=None,
             optimizer=None, progress=None, out=None, scheduler: str = "local",
             address: str | None = None, jobs: int = 0):
        """Tune parameters of this diagram (``beltsync tune``; docs/tuning.md).

        Parameters
        ----------
        parameters : dict
            ``{name: {"initial": x, "lower": a, "upper": b, "scale": "log" or step}}``,
            names as ``set`` takes them.
        objective : dict or list of dict
            Terms, as a tuning study's ``objective:`` (``{"integral": "ise", "signal":
            "speed", "target": 1}``, ``{"metric": "settling_time", "signal": "speed"}``,
            ``{"metric": "phase_margin", "break_at": "motor.y"}``, ...).
        constraints, robust, optimizer : optional
            As a tuning study's ``constraints:``, ``robust:`` and ``optimizer:``.
        progress : callable, optional
            Called with a line (evaluations, best so far, time left) as it goes.
        out : path, optional
            A folder: the outputs of ``beltsync tune`` are written there.
        scheduler, address, jobs : optional
            Where the candidates' runs are, as ``beltsync tune --scheduler``:
            ``"local"`` (this process) or ``"dask"`` (the scheduler at `address`, else
            a LocalCluster of `jobs` workers); the same outcome.

        Returns
        -------
        beltsync.tune.TuneOutcome
            ``best.values`` (the tuned values), ``best.objective``, ``best.slacks``,
            ``history``, ``status``; ``summary()`` is ``beltsync tune --json``'s object.
        """
        from beltsync.tune import tune, tuning_from_dict
        if str(self.file).startswith("<"):
            raise DiagramError("tuning reloads the diagram for every case: load it from "
                               "a file", file=self.file)
        data = {"tune": self.name, "parameters": parameters, "objective": objective,
                "set": dict(getattr(self._reload, "batch_overrides", {}) or {})}
        for key, value in (("constraints", constraints), ("robust", robust),
                           ("optimizer", optimizer)):
            if value is not None:
                data[key] = value
        spec = tuning_from_dict(data, file="Model.tune", diagram=Path(self.file))
        outcome = tune(spec, progress=progress, scheduler=scheduler, address=address,
                       jobs=jobs)
        if out is not None:
            from beltsync.tune.output import write_outputs
            write_outputs(outcome, out)
        return outcome

    @user_errors
    def draw(self, path=None, expand: bool = False, *, page: str | None = None,
             max_aspect: float | None = None, bands: int | None = None):
        """Draw the block diagram (``beltsync draw``).

        Parameters
        ----------
        path : path, optional
            A ``.png``, ``.pdf`` or ``.svg`` file to write.
        expand : bool
            Draw the composites' insides.
        page : str, optional
            Wrap the drawing into bands when it does not fit this page at its natural
            size (``beltsync draw --page``): ``"a4"``, ``"a4-landscape"``, ``"a3"``,
            ``"a3-landscape"``, ``"letter"``, ``"letter-landscape"`` (less 10 mm
            margins) or ``"WIDTHxHEIGHT"`` in mm. By default (none of `page`,
            `max_aspect`, `bands` given) a drawing wider than 2:1 that does not fit
            an A4 landscape page is wrapped.
        max_aspect : float, optional
            Wrap the drawing into bands until width / height <= `max_aspect`
            (``--max-aspect``).
        bands : int, optional
            Draw the diagram's own level in this many bands, 1 or more (``--bands``;
            1: never wrap). It takes precedence over `page` and `max_aspect`.

        Returns
        -------
        matplotlib.figure.Figure
            What :func:`beltsync.diagram.draw.draw_model` returns (its size, in pt,
            that of :func:`beltsync.diagram.draw.layout_data`).

        Raises
        ------
        beltsync.DiagramError
            A `page`, `max_aspect` or `bands` that is not one of the above, or a
            `path` that is not a ``.png``, ``.pdf`` or ``.svg`` file (a ValueError, as
            before).
        TypeError
            An argument of the wrong type, naming it.
        """
        from beltsync.diagram.draw import draw_model
        if path is not None and not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"path must be a file name (str or Path), got "
                            f"{type(path).__name__}")
        expand, page, max_aspect, bands = arguments.drawing_options(expand, page, max_aspect, bands)
        if path is not None and Path(path).suffix.lower() not in (".png", ".pdf", ".svg"):
            raise DiagramError(f"path {str(path)!r}: expected a .png, .pdf or .svg file",
                               field="path")
        return draw_model(self.resolved, None if path is None else Path(path), expand=expand,
                          page=page, max_aspect=max_aspect, bands=bands)


    def layout(self, expand: bool = False, *, page: str | None = None,
               max_aspect: float | None = None, bands: int | None = None) -> dict:
        """The drawing of :meth:`draw` as data (``beltsync draw --layout-json``): boxes,
        ports, text boxes and wire polylines in pt from the figure's bottom left
        (:func:`beltsync.diagram.draw.layout_data`); the options as :meth:`draw`'s.

        Raises
        ------
        beltsync.DiagramError, TypeError
            A `page`, `max_aspect` or `bands` that :meth:`draw` refuses.
        """
        from beltsync.diagram.draw import layout_data
        expand, page, max_aspect, bands = arguments.drawing_options(expand, page, max_aspect, bands)
        return layout_data(self.resolved, expand, page=page, max_aspect=max_aspect,
                           bands=bands)

    # -- the fast path ------------------------------------------------------------------
    @user_errors
    def fast_path(self, solver: str | None = None, step: float | None = None) -> dict:
        """Which compiled fast path a run with `solver` and `step` takes, and whether
        it is compiled (cached on disk) already.

        Parameters
        ----------
        solver : str, optional
            A fixed-step solver (``ode1`` .. ``ode5``); default the diagram's.
        step : float, optional
            The fixed step (s); default the diagram's.

        Returns
        -------
        dict
            ``method`` (the solver's name), ``fixed_step`` (bool: only those compile),
            ``step`` (s), ``compiled`` (bool; False for a variable-step solver) and
            ``cache`` (the cache folder, str).
        """
        from beltsync.sim.cache import cache_dir, is_compiled
        from beltsync.sim.layout import make_layout
        from beltsync.numerics import get_solver, is_fixed_step
        method, _ = get_solver(solver or self.resolved.solver.method)
        step = float(step if step is not None else self.resolved.solver.step)
        fixed = is_fixed_step(method)
        compiled = (fixed and math.isfinite(step) and step > 0
                    and is_compiled(self.resolved, make_layout(self.resolved, step)))
        return {"method": method, "fixed_step": fixed, "step": step,
                "compiled": bool(compiled), "cache": str(cache_dir())}

    @user_errors
    def compile(self, solver: str | None = None, step: float | None = None) -> dict:
        """Compile the fast path of :meth:`fast_path` now (``beltsync compile``): a run
        of two steps on the compiled engine, which compiles the step loop and what a
        run's end needs into the cache shared by every later process.

        Returns
        -------
        dict
            :meth:`fast_path`'s, with ``seconds`` (wall time of the compile) and
            ``path`` (the engine the run took: ``"compiled"``, or ``"python"`` when the
            fast path cannot compile this diagram).
        """
        import time

        from beltsync.sim.run import simulate
        info = self.fast_path(solver, step)
        start = time.perf_counter()
        result = simulate(self.resolved, engine="compiled", solver=info["method"],
                          step=info["step"], stop_time=2 * info["step"])
        return {**info, "seconds": time.perf_counter() - start, "path": result.engine}

    # -- the interactive view, notebooks -------------------------------------------------
    @user_errors
    def view(self, engine: str = "auto", **simulate):
        """Run the diagram and give its interactive view (``beltsync view``).

        Parameters
        ----------
        engine, **simulate :
            As :meth:`simulate` (``solver``, ``step``, ``stop_time``, ``seed``, ...).

        Returns
        -------
        beltsync.api.view.View
            ``.html`` is the self-contained page; ``.save("view.html")`` writes it;
            in a notebook it shows itself in a frame.
        """
        return self.simulate(engine=engine, **simulate).view()

    def _repr_svg_(self) -> str:
        """The diagram drawn as SVG (Jupyter shows it for a model)."""
        from beltsync.view.notebook import diagram_svg
        return diagram_svg(self.resolved)

