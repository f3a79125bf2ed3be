"""The linear analysis of ``beltsync step``: a diagram's unit step responses about rest.

:func:`step_analysis` finds the operating point and the linearization
(:mod:`beltsync.analysis.linearize`), the channels from the diagram's declared inputs to
one declared output, their poles, step metrics and bandwidths
(:mod:`beltsync.analysis.response`), and overlays the nonlinear diagram's response to a
small step. Which blocks and signals it looks at comes from the diagram alone: its
``inputs:`` and ``outputs:``, and the parameters that block types declare as choosing
the linear system an analysis sees (``Primitive.analysis_params``), which it reports.

For the joint-speed loop (``diagrams/joint_speed_loop.yaml``) the operating point is
configuration 1's start posture at rest and the result is the paper's Figures 7 and 8
(Section 9). The loop as built, at rest, with the model in the torque law equal to the
arm's (Section 5, "accurately calculated"): Eq. 9 with Eq. 15 gives ``M (theta_ddot_d -
theta_ddot) + K_p e + K_i int(e) = 0``; at rest ``M_dot = 0``, so ``K_p = M D``, ``K_i =
M W`` (Eqs. 19-20) and M cancels: per joint, with ``theta_ddot_d = s/(tau_f s + 1)
theta_dot_d`` (a filtered derivative), the commanded-to-actual speed transfer function is

    T(s) = (s^2/(tau_f s + 1) + 2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)
         = 1 - tau_f s^3 / ((tau_f s + 1)(s^2 + 2 zeta w s + w^2)),

and without the feedforward term ``(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``. The
linearization reproduces this numerically (it knows nothing of the formula); the tests
compare the two. Every function returns plain dicts (JSON-ready where so documented).
"""

from __future__ import annotations

import math
import warnings

import control as ct
import numpy as np

from beltsync.analysis.linearize import (
    AnalysisError,
    analysis_system,
    channel_system,
    linearize_model,
    operating_point,
    tracking_output,
)
from beltsync.analysis.overlay import step_runs
from beltsync.analysis.response import (
    ZERO_DC_REASON,
    channel_bandwidths,
    metrics_timepts,
    pole_table,
    step_metrics,
    step_outputs,
)
from beltsync.diagram.resolve import Model

__all__ = ["AnalysisError", "DEFAULT_SMALL_STEP", "analysis_settings", "nonlinear_steps",
           "step_analysis", "json_summary", "summary_text"]

#: Size of the step (in the input's unit, rad/s for the joint-speed loop) given to the
#: nonlinear simulation to show where the linearization holds.
DEFAULT_SMALL_STEP = 0.01


# -- the whole analysis ------------------------------------------------------------------
#: The shortest stop time a step analysis samples (s): its up to 400,001 samples are
#: then at least 2.5e-290 s apart, normal floating-point numbers with room for the
#: products of a time step and a pole; a subnormal step (from a stop time below about
#: 1e-302 s) loses its precision and makes the responses' arithmetic overflow.
MIN_STEP_STOP_TIME = 1e-284

def nonlinear_steps(model: Model, output: str, step_size: float, stop_time: float,
                    engine: str = "python", baseline=None,
                    runs: list | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The nonlinear diagram's response to a step of `step_size` in each input.

    Each input element in turn steps from zero to `step_size` at t = 0 (the others stay
    zero), from the diagram's initial state, with the diagram's solver.

    Parameters
    ----------
    model : Model
        A resolved diagram with inputs.
    output : str
        The diagram output to watch.
    step_size : float
        Size of each input step (input units).
    stop_time : float
        Length of each run (s).
    engine : str
        The simulation engine.
    baseline : array_like, shape (n_outputs,), optional
        `output` with zero inputs (at the operating point); default: its value at
        t = 0 of each run, which is the same unless `output` feeds through from the
        inputs.
    runs : list, optional
        :func:`beltsync.analysis.overlay.step_runs` of these arguments, if run already
        (:class:`~beltsync.analysis.overlay.StepRuns`); default: run them now.

    Returns
    -------
    time : ndarray, shape (n,)
    outputs : ndarray, shape (n_outputs, n_inputs, n)
        Deviation of `output` from `baseline`, divided by `step_size`.

    Raises
    ------
    AnalysisError
        If a run ends in trouble (a non-finite value, an arithmetic error, a flag) or
        its scaled response is not finite: the message is the run's.
    """
    if runs is None:
        runs = step_runs(model, output, step_size, stop_time, engine)
    scaled_runs = []
    for j, (time, values, stop_reason, message) in enumerate(runs):
        if stop_reason not in ("stop_time", "condition") or len(time) < 2:
            raise AnalysisError(f"the run with input {j} stepped by {step_size:g} ended "
                                f"with {stop_reason}: {message}", file=model.file)
        values = values.reshape(values.shape[0], -1)
        start = values[0] if baseline is None else np.asarray(baseline, dtype=float)
        with np.errstate(all="ignore"):          # overflow is caught just below
            scaled = (values - start) / step_size
        if not np.all(np.isfinite(scaled)):
            raise AnalysisError(f"the response to input {j} stepped by {step_size:g} is "
                                "not finite", file=model.file)
        scaled_runs.append((time, scaled))
    n = min(len(t) for t, _ in scaled_runs)
    time = scaled_runs[0][0][:n]
    outputs = np.stack([v[:n].T for _, v in scaled_runs], axis=1)
    return time, outputs


def step_analysis(model: Model, *, output: str | None = None,
                  stop_time: float | None = None, small_step: float = DEFAULT_SMALL_STEP,
                  engine: str = "python", nonlinear: bool = True,
                  runs=None) -> dict:
    """Operating point, linearization and unit step responses of a diagram.

    Parameters
    ----------
    model : Model
        A resolved diagram with inputs and outputs (``joint_speed_loop``).
    output : str, optional
        The output whose elements pair with the inputs (see :func:`tracking_output`).
    stop_time : float, optional
        Length of the responses (s); default: the diagram's stop time.
    small_step : float
        Step given to the nonlinear simulation (input units); the default 0.01 rad/s
        is 1 % of the unit step.
    engine : str
        Engine of the nonlinear runs (``python``: no compile time for a short run).
    nonlinear : bool
        Whether to run the nonlinear overlay.
    runs : StepRuns, optional
        The overlay's runs, started already (:class:`beltsync.analysis.overlay.
        StepRuns` of the same output, step, stop time and engine); default: run
        them when needed.

    Returns
    -------
    dict
        JSON-ready keys ``diagram``, ``settings`` (:func:`analysis_settings`),
        ``output``, ``inputs``, ``outputs``, ``units``,
        ``operating_point``, ``poles`` (all, of the full linearization),
        ``dropped_states``, ``dc_gain``, ``step`` (:func:`~beltsync.analysis.response.
        step_metrics`: None with the reason where a metric is undefined),
        ``bandwidth`` (rad/s per diagonal channel), ``coupling``, ``nonlinear``
        (step size and the largest deviation from the scaled linear response, as a
        fraction of the step; None with a ``reason`` when the nonlinear runs fail);
        and ``series`` (numpy arrays for figures: ``time``,
        ``linear`` of shape (n_outputs, n_inputs, n), ``nonlinear_time``,
        ``nonlinear``, ``linear_at_nonlinear``).
    """
    output = tracking_output(model, output)
    if not (small_step > 0 and math.isfinite(small_step)):
        raise AnalysisError(f"the small step must be a positive number, got {small_step!r}")
    stop_time = float(stop_time if stop_time is not None else model.solver.stop_time)
    if not (stop_time > 0 and math.isfinite(stop_time)):
        raise AnalysisError(f"the stop time must be positive, got {stop_time!r}")
    if stop_time < MIN_STEP_STOP_TIME:
        raise AnalysisError(f"the stop time {stop_time!r} s is too short to sample: "
                            f"expected at least {MIN_STEP_STOP_TIME:g} s", file=model.file)
    system = analysis_system(model)
    point = operating_point(model, system)
    linear = linearize_model(model, point, system)
    size = model.outputs[output].port.size
    channels, dropped = channel_system(linear, output, size)
    timepts = metrics_timepts(channels, stop_time)
    y = step_outputs(channels, timepts)
    with warnings.catch_warnings():     # a pole at zero: an infinite gain, given as None
        warnings.simplefilter("ignore")
        dc = np.atleast_2d(np.asarray(ct.dcgain(channels), dtype=float))
    off = ~np.eye(size, dtype=bool)
    coupling = {
        "step_peak": float(np.max(np.abs(y[off]))) if size > 1 else 0.0,
        "dc_gain": float(np.max(np.abs(dc[off]))) if size > 1 else 0.0,
    }
    if size > 1:
        i, j = np.unravel_index(np.argmax(np.where(off[:, :, None], np.abs(y), -1)
                                          .max(axis=2)), (size, size))
        coupling.update(output=channels.output_labels[i], input=channels.input_labels[j])
    input_port = next(iter(model.inputs.values())).port
    report = {
        "diagram": model.name,
        "settings": analysis_settings(model),
        "output": output,
        "inputs": list(channels.input_labels),
        "outputs": list(channels.output_labels),
        "units": {"input": input_port.unit, "output": model.outputs[output].port.unit,
                  "time": "s"},
        "operating_point": point,
        "poles": pole_table(linear),
        "dropped_states": dropped,
        "dc_gain": [[float(v) if math.isfinite(v) else None for v in row] for row in dc],
        "step": step_metrics(channels, timepts, y),
        "bandwidth": channel_bandwidths(channels),
        "coupling": coupling,
        "stop_time": stop_time,
        "series": {"time": timepts, "linear": y},
    }
    if nonlinear:
        report["nonlinear"] = {"step": small_step, "engine": engine}
        try:
            t_nl, y_nl = nonlinear_steps(model, output, small_step, stop_time, engine,
                                         baseline=_output_at(point, channels),
                                         runs=None if runs is None else runs.result())
        except AnalysisError as error:
            report["nonlinear"].update(max_deviation=None, max_deviation_per_input=None,
                                       reason=error.message)
            return report
        if t_nl.size > 2 and not np.isclose(t_nl[-1] - t_nl[-2], t_nl[1] - t_nl[0]):
            # a stop time off the step grid ends the run with a shorter last step;
            # python-control's responses take equally spaced times only: compare on
            # the grid (found by make fuzz: stop_time 0.75 with a step of 0.1 s)
            t_nl, y_nl = t_nl[:-1], y_nl[..., :-1]
        at = step_outputs(channels, t_nl)
        report["nonlinear"].update(max_deviation=float(np.max(np.abs(y_nl - at))),
                                   max_deviation_per_input=np.max(np.abs(y_nl - at),
                                                                  axis=(0, 2)).tolist())
        report["series"].update(nonlinear_time=t_nl, nonlinear=y_nl, linear_at_nonlinear=at)
    return report


def analysis_settings(model: Model) -> list[dict]:
    """The parameters that choose which linear system an analysis sees, per block.

    Every leaf block whose type declares ``analysis_params`` (the parameters that
    switch a term of its dynamics on or off, or place a pole) gives one entry: its
    ``path``, its ``type``, the ``units`` of those parameters and their values by name
    (bool, text, or float for numbers).

    Returns
    -------
    list of dict
        In the order of ``model.leaves()``.
    """
    out = []
    for path, block in model.leaves():
        names = getattr(block.type, "analysis_params", ())
        if not names:
            continue
        declared = {par.name: par for par in block.type.params}
        entry = {"path": ".".join(path), "type": block.type.type_name,
                 "units": {name: declared[name].unit for name in names}}
        for name in names:
            value = getattr(block.params, name)
            entry[name] = value if isinstance(value, (bool, str)) else float(value)
        out.append(entry)
    return out


def _output_at(point: dict, channels: ct.StateSpace) -> np.ndarray:
    """The channels' outputs at the operating point, from its output values."""
    values = dict(zip(point["output_labels"], point["outputs"]))
    return np.array([values[label] for label in channels.output_labels])


def _setting_text(entry: dict) -> str:
    parts = []
    for name, value in entry.items():
        if name in ("path", "type", "units"):
            continue
        unit = entry["units"].get(name, "-")
        if isinstance(value, bool):
            parts.append(f"{name} {'on' if value else 'off'}")
        elif isinstance(value, str):
            parts.append(f"{name} = {value}")
        else:
            parts.append(f"{name} = {value:g}" + (f" {unit}" if unit != "-" else ""))
    return f"  {entry['path']} ({entry['type']}): " + ", ".join(parts)


def json_summary(report: dict) -> dict:
    """`report` without its time series (what ``beltsync step --json`` prints)."""
    return {k: v for k, v in report.items() if k != "series"}


def _num(value, unit="", digits=4):
    if value is None:
        return "-"
    return f"{value:.{digits}g}{(' ' + unit) if unit else ''}"


def summary_text(report: dict) -> str:
    """Lines for people: operating point, poles, per-channel metrics, coupling."""
    point = report["operating_point"]
    lines = [f"{report['diagram']}: linearized at the equilibrium with zero inputs "
             f"(max |dx/dt| = {point['residual']:.3g}, moved {point['shift']:.3g} from the "
             "initial state)"]
    for entry in report.get("settings", []):
        lines.append(_setting_text(entry))
    lines.append("  state " + ", ".join(f"{label} = {value:.6g}" for label, value in
                                         zip(point["state_labels"], point["states"])))
    lines.append("poles (wn rad/s, zeta):")
    for p in report["poles"]:
        pole = complex(p["real"], p["imag"])
        lines.append(f"  {pole.real:12.5g} {pole.imag:+12.5g}j  wn = {p['wn']:.5g}"
                     f"  zeta = {_num(p['zeta'])}  [{', '.join(p['states'])}]")
    if report["dropped_states"]:
        lines.append(f"  read by nothing (own pole, dropped from the channels): "
                     f"{', '.join(report['dropped_states'])}")
    unit = report["units"]
    lines.append(f"unit step ({unit['input']}) responses:")
    for row in report["step"]:
        for m in row:
            if m["rise_time"] is None and m["overshoot"] is None:
                lines.append(f"  {m['input']} -> {m['output']}: peak "
                             f"{_num(m['peak'], digits=3)} at {m['peak_time']:.4g} s, DC gain "
                             f"{_num(m['steady_state'], digits=3)}")
            else:
                lines.append(f"  {m['input']} -> {m['output']}: rise {_num(m['rise_time'], 's')},"
                             f" overshoot {_num(m['overshoot'], '%')}, settling "
                             f"{_num(m['settling_time'], 's')}, peak "
                             f"{_num(m['peak'], digits=5)} at {m['peak_time']:.4g} s")
            reasons = {}
            for name, reason in m.get("undefined", {}).items():
                if reason != ZERO_DC_REASON:     # the usual off-diagonal case: said above
                    reasons.setdefault(reason, []).append(name)
            for reason, names in reasons.items():
                lines.append(f"    {', '.join(names)} undefined: {reason}")
    for label, bw in zip(report["inputs"], report["bandwidth"]):
        lines.append(f"  bandwidth (-3 dB) of {label}: {_num(bw, 'rad/s')}"
                     + (f" ({bw / (2 * math.pi):.4g} Hz)" if bw else ""))
    c = report["coupling"]
    lines.append(f"  largest cross-coupling: {c['step_peak']:.3g} in the step response, "
                 f"{c['dc_gain']:.3g} in the DC gain")
    if "nonlinear" in report:
        nl = report["nonlinear"]
        if nl["max_deviation"] is None:
            lines.append(f"nonlinear {nl['step']:g} {unit['input']} steps: no comparison "
                         f"({nl['reason']})")
        else:
            lines.append(f"nonlinear {nl['step']:g} {unit['input']} steps: largest "
                         f"deviation from the linear response {nl['max_deviation']:.3g} of "
                         "the step")
    return "\n".join(lines)
