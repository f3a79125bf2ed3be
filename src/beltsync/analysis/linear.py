"""Linear analysis of a diagram: operating point, linearization, step and frequency metrics.

The reference path (:func:`beltsync.diagram.build.build_system`, the nested
python-control interconnect) is linearized about an operating point found with
``control.find_operating_point`` from the diagram's initial state with zero inputs,
keeping the diagram's signal names. For the joint-speed loop (``diagrams/
joint_speed_loop.yaml``) that is configuration 1's start posture at rest, and the result
is the paper's Figures 7 and 8 (Section 9): the unit step responses from each commanded
joint speed to both actual joint speeds.

The loop as built, at rest, with the controller's M and H equal to the arm's (Section 5,
"accurately calculated"): Eq. 9 with Eq. 15 gives ``M (theta_ddot_d - theta_ddot) + K_p e
+ K_i int(e) = 0``; at rest ``M_dot = 0``, so ``K_p = M D``, ``K_i = M W`` (Eqs. 19-20)
and M cancels: per joint, with ``theta_ddot_d = s/(tau_f s + 1) theta_dot_d`` (the
controller's filtered derivative), the commanded-to-actual speed transfer function is

    T(s) = (s^2/(tau_f s + 1) + 2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)
         = 1 - tau_f s^3 / ((tau_f s + 1)(s^2 + 2 zeta w s + w^2)),

and without the feedforward term ``(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)``. The
linearization reproduces this numerically (it knows nothing of the formula); the tests
compare the two. Every function returns plain dicts (JSON-ready where so documented).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import control as ct
import numpy as np

from beltsync.diagram.build import build_system, signal_spec
from beltsync.diagram.resolve import Model
from beltsync.errors import BeltsyncError

__all__ = ["AnalysisError", "initial_state", "tracking_output", "operating_point",
           "linearize_model", "drop_unread_states", "pole_table", "channel_system",
           "step_metrics", "channel_bandwidths", "metrics_timepts", "nonlinear_steps",
           "controller_settings", "step_analysis", "json_summary",
           "summary_text", "DEFAULT_SMALL_STEP"]

#: Size of the step (in the input's unit, rad/s for the joint-speed loop) given to the
#: nonlinear simulation to show where the linearization holds.
DEFAULT_SMALL_STEP = 0.01

# Relative size (of the largest entry of A and C) below which an entry counts as zero
# when deciding that nothing reads a state. The joint angles at rest give exact zeros;
# a term that is really there, even one seen only through forward differences
# (eps = 1e-6), is many orders larger than 1e-9.
_UNREAD_RTOL = 1e-9
# A channel whose DC gain is below this fraction of the largest one has no steady
# state to rise to: step_info's rise, settling and overshoot are undefined there.
_ZERO_DC_RTOL = 1e-6


class AnalysisError(BeltsyncError):
    """The diagram cannot be analysed as asked (no inputs, no equilibrium, ...)."""


# -- operating point and linearization ------------------------------------------------
def initial_state(model: Model) -> np.ndarray:
    """The diagram's initial state in the state order of :func:`build_system`.

    Parameters
    ----------
    model : Model
        A resolved diagram.

    Returns
    -------
    ndarray, shape (n_states,)
        Each block's ``[continuous, held]`` initial values, blocks in file order,
        composites expanded in place (as ``control.interconnect`` orders them).
    """
    parts = []
    for node in model.nodes.values():
        if node.is_composite:
            parts.append(initial_state(node.model))
        else:
            parts.append(node.block.initial_state())
    return np.concatenate(parts) if parts else np.zeros(0)


def _labels(model: Model, which: str) -> list[str]:
    ports = model.inputs if which == "inputs" else model.outputs
    return [signal_spec(name, p.port.size, k, k + 1)
            for name, p in ports.items() for k in range(p.port.size)]


def tracking_output(model: Model, output: str | None = None) -> str:
    """The diagram output whose elements answer the inputs one to one.

    Parameters
    ----------
    model : Model
        A resolved diagram with ``inputs:`` and ``outputs:``.
    output : str, optional
        An output port name; default: the first output with as many elements as the
        diagram has input elements (``theta_dot`` for the joint-speed loop).

    Raises
    ------
    AnalysisError
        If the diagram has no inputs or outputs, `output` is not one of them, or its
        size differs from the number of input elements.
    """
    where = model.file
    n_inputs = len(_labels(model, "inputs"))
    if n_inputs == 0 or not model.outputs:
        raise AnalysisError("a step analysis needs the diagram's inputs: and outputs: "
                            f"(this one has {n_inputs} input elements and "
                            f"{len(model.outputs)} outputs)", file=where, field="inputs")
    if output is None:
        for name, exposed in model.outputs.items():
            if exposed.port.size == n_inputs:
                return name
        raise AnalysisError(f"no output has {n_inputs} elements to pair with the inputs "
                            f"(outputs: {', '.join(model.outputs)})", file=where,
                            field="outputs")
    if output not in model.outputs:
        raise AnalysisError(f"--output {output!r}: no such output (outputs: "
                            f"{', '.join(model.outputs)})", file=where, field="outputs")
    size = model.outputs[output].port.size
    if size != n_inputs:
        raise AnalysisError(f"--output {output!r} has {size} elements, the inputs "
                            f"{n_inputs}", file=where, field="outputs")
    return output


def operating_point(model: Model, system=None) -> dict:
    """The equilibrium with zero inputs nearest the diagram's initial state.

    ``control.find_operating_point`` solves ``f(x, 0) = 0`` starting from the initial
    state (inputs held at zero). For the joint-speed loop it confirms the start posture
    at rest: angles ``theta0``, zero speeds, zero error integrals and filter states.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    system : control.InterconnectedSystem, optional
        ``build_system(model)``, if already built.

    Returns
    -------
    dict
        ``states``, ``inputs``, ``outputs`` (lists of float), ``state_labels``,
        ``input_labels``, ``output_labels``, ``residual`` (max |dx/dt| there, in the
        states' units per second) and ``shift`` (max |x_eq - x_initial|).

    Raises
    ------
    AnalysisError
        If no equilibrium is found.
    """
    system = build_system(model) if system is None else system
    x0 = initial_state(model)
    u0 = np.zeros(system.ninputs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point = ct.find_operating_point(system, x0, u0, return_result=True)
    if point.states is None or not point.result.success:
        raise AnalysisError(f"no equilibrium with zero inputs near the initial state: "
                            f"{point.result.message}", file=model.file)
    x_eq = np.asarray(point.states, dtype=float)
    u_eq = np.asarray(point.inputs, dtype=float)
    residual = np.asarray(system._rhs(0.0, x_eq, u_eq), dtype=float)
    outputs = np.asarray(system._out(0.0, x_eq, u_eq), dtype=float)
    return {"states": x_eq.tolist(), "inputs": u_eq.tolist(), "outputs": outputs.tolist(),
            "state_labels": list(system.state_labels),
            "input_labels": list(system.input_labels),
            "output_labels": list(system.output_labels),
            "residual": float(np.max(np.abs(residual))) if residual.size else 0.0,
            "shift": float(np.max(np.abs(x_eq - x0))) if x0.size else 0.0}


def linearize_model(model: Model, point: dict | None = None, system=None) -> ct.StateSpace:
    """The diagram linearized about `point`, with the diagram's signal names.

    Parameters
    ----------
    model : Model
        A resolved diagram.
    point : dict, optional
        From :func:`operating_point` (found if not given).
    system : optional
        ``build_system(model)``, if already built.

    Returns
    -------
    control.StateSpace
        Inputs, outputs and states named as in the interconnect (``theta_dot_cmd[0]``,
        ``theta_dot[0]``, ``arm_theta[0]``).
    """
    system = build_system(model) if system is None else system
    point = operating_point(model, system) if point is None else point
    return ct.linearize(system, np.array(point["states"]), np.array(point["inputs"]),
                        copy_names=True, name=f"{model.name}_linear")


def drop_unread_states(sys: ct.StateSpace) -> tuple[ct.StateSpace, list[str]]:
    """Remove the states that neither another state nor an output reads.

    Such a state (a joint angle of the arm at rest: only its own derivative, the
    joint speed, involves it) contributes a pole of its own that no input-output map
    sees; removing it is exact. Without it the DC gain and step metrics are defined
    (a pole at zero would make ``-C A^-1 B`` singular). Repeated until none is left.

    Returns
    -------
    reduced : control.StateSpace
    dropped : list of str
        Labels of the removed states.
    """
    A, B, C, D = (np.array(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    labels = list(sys.state_labels)
    dropped = []
    while A.shape[0]:
        scale = max(np.max(np.abs(A)), np.max(np.abs(C)) if C.size else 0.0, 1.0)
        off = np.abs(A - np.diag(np.diag(A)))
        read = (np.max(off, axis=0) > _UNREAD_RTOL * scale)
        if C.size:
            read |= np.max(np.abs(C), axis=0) > _UNREAD_RTOL * scale
        if read.all():
            break
        keep = np.flatnonzero(read)
        dropped += [labels[i] for i in np.flatnonzero(~read)]
        A, B, C = A[np.ix_(keep, keep)], B[keep, :], C[:, keep]
        labels = [labels[i] for i in keep]
    reduced = ct.ss(A, B, C, D, inputs=list(sys.input_labels),
                    outputs=list(sys.output_labels), states=labels or None,
                    name=f"{sys.name}_reduced")
    return reduced, dropped


def pole_table(sys: ct.StateSpace) -> list[dict]:
    """Every pole, with natural frequency, damping and the states it lives in.

    Natural frequency and damping come from ``control.damp``. The states of a mode are
    those with a participation factor ``|v_ki w_ik|`` (right and left eigenvectors,
    scale-free, summing to one over the states) of at least 0.1.

    Returns
    -------
    list of dict
        ``real``, ``imag`` (1/s), ``wn`` (rad/s), ``zeta`` (-, None for a pole at
        zero), ``states`` (labels), sorted by ``wn`` then ``imag``.
    """
    A = np.array(sys.A, dtype=float)
    if A.size == 0:
        return []
    values, right = np.linalg.eig(A)
    try:
        left = np.linalg.inv(right)
    except np.linalg.LinAlgError:
        left = np.linalg.pinv(right)
    participation = np.abs(right * left.T)
    labels = list(sys.state_labels)
    rows = []
    for k, pole in enumerate(values):
        wn = abs(pole)
        zeta = -pole.real / wn if wn > 0 else None
        share = participation[:, k] / max(participation[:, k].sum(), 1e-300)
        rows.append({"real": float(pole.real), "imag": float(pole.imag), "wn": float(wn),
                     "zeta": None if zeta is None else float(zeta),
                     "states": [labels[i] for i in np.argsort(-share) if share[i] >= 0.1]})
    # the natural frequencies and dampings as control.damp reports them
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wn_damp, zeta_damp, poles_damp = ct.damp(sys, doprint=False)
    for row in rows:
        k = int(np.argmin(np.abs(poles_damp - complex(row["real"], row["imag"]))))
        row["wn"] = float(wn_damp[k])
        row["zeta"] = None if not np.isfinite(zeta_damp[k]) else float(zeta_damp[k])
    rows.sort(key=lambda r: (r["wn"], r["imag"]))
    return rows


def channel_system(linear: ct.StateSpace, output: str, size: int
                   ) -> tuple[ct.StateSpace, list[str]]:
    """All inputs to the `size` elements of `output`, states nothing reads removed.

    Returns
    -------
    channels : control.StateSpace
        Square (size x size) when the inputs pair with the output's elements.
    dropped : list of str
        States removed by :func:`drop_unread_states`.
    """
    names = [signal_spec(output, size, k, k + 1) for k in range(size)]
    picked = linear[names, :]
    # indexing renames the states x[i]; keep the interconnect's names
    picked = ct.ss(picked.A, picked.B, picked.C, picked.D, inputs=linear.input_labels,
                   outputs=names, states=linear.state_labels, name=linear.name)
    return drop_unread_states(picked)


# -- metrics --------------------------------------------------------------------------
def metrics_timepts(channels: ct.StateSpace, stop_time: float) -> np.ndarray:
    """Time points for step metrics: 0 to `stop_time`, fine enough for the fastest pole.

    control.step_info reads rise and settling times off the samples (no interpolation),
    so each is uncertain by up to two samples. The step is the smaller of
    ``stop_time / 20000`` and ``0.005 / |p_max|``: a response whose fastest pole is at
    1000 rad/s rises in ~1.7 ms, which 5e-6 s samples resolve to 0.6 %.

    Returns
    -------
    ndarray, shape (n,)
    """
    poles = channels.poles()
    fastest = float(np.max(np.abs(poles))) if poles.size else 0.0
    dt = stop_time / 20000
    if fastest > 0:
        dt = min(dt, 0.005 / fastest)
    n = int(min(max(math.ceil(stop_time / dt), 2000), 400000)) + 1
    return np.linspace(0.0, stop_time, n)


def _finite(value):
    value = float(value)
    return value if math.isfinite(value) else None


def step_metrics(channels: ct.StateSpace, timepts: np.ndarray,
                 response: np.ndarray | None = None) -> list[list[dict]]:
    """Step metrics of every channel, ``[output][input]``, from ``control.step_info``.

    Rise time is 10-90 %, settling time to within 2 % of the final value (DC gain),
    overshoot in percent of it. A channel with no DC gain (an off-diagonal channel of a
    decoupled loop) has no value to rise or settle to: only its peak is reported.

    Parameters
    ----------
    channels : control.StateSpace
        From :func:`channel_system`.
    timepts : ndarray, shape (n,)
        Time points (s), from 0.
    response : ndarray, shape (n_outputs, n_inputs, n), optional
        ``step_response(channels, timepts).outputs`` if already computed.

    Returns
    -------
    list of list of dict
        ``rise_time``, ``settling_time``, ``peak_time`` (s), ``overshoot`` (%),
        ``peak`` (largest |y|, output units per input unit), ``steady_state`` (the DC
        gain); None where undefined.
    """
    dc = np.atleast_2d(np.asarray(ct.dcgain(channels), dtype=float))
    scale = float(np.max(np.abs(dc))) if dc.size else 0.0
    if response is None:
        response = ct.step_response(channels, timepts).outputs
    y = np.asarray(response).reshape(channels.noutputs, channels.ninputs, -1)
    rows = []
    for i in range(channels.noutputs):
        row = []
        for j in range(channels.ninputs):
            k = int(np.argmax(np.abs(y[i, j])))
            entry = {"input": channels.input_labels[j], "output": channels.output_labels[i],
                     "steady_state": float(dc[i, j]), "peak": float(abs(y[i, j, k])),
                     "peak_time": float(timepts[k]), "rise_time": None,
                     "settling_time": None, "overshoot": None}
            if abs(dc[i, j]) > _ZERO_DC_RTOL * scale:
                # the response already computed, with the DC gain as final value:
                # what step_info(channels[i, j], timepts) computes, without a re-run
                info = ct.step_info(y[i, j], timepts, final_output=dc[i, j])
                entry.update(rise_time=_finite(info["RiseTime"]),
                             settling_time=_finite(info["SettlingTime"]),
                             overshoot=_finite(info["Overshoot"]),
                             peak=float(info["Peak"]), peak_time=float(info["PeakTime"]))
            row.append(entry)
        rows.append(row)
    return rows


def channel_bandwidths(channels: ct.StateSpace) -> list[float | None]:
    """``control.bandwidth`` (first frequency 3 dB below the DC gain, rad/s) of each
    diagonal channel; None where the gain never drops that far."""
    out = []
    for k in range(min(channels.noutputs, channels.ninputs)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            value = ct.bandwidth(channels[k, k])
        out.append(_finite(value) if value is not None else None)
    return out


# -- the whole analysis ------------------------------------------------------------------
def _with_logged(model: Model, output: str) -> Model:
    """`model` logging its `output` port under the label ``output`` (a shallow copy)."""
    exposed = model.outputs[output]
    path = model.signal((exposed.node,), exposed.node_port, exposed.start, exposed.stop,
                        text=output)
    return dataclasses.replace(model, log={output: path})


def nonlinear_steps(model: Model, output: str, step_size: float, stop_time: float,
                    engine: str = "python") -> tuple[np.ndarray, np.ndarray]:
    """The nonlinear diagram's response to a step of `step_size` in each input.

    Each input element in turn steps from zero to `step_size` at t = 0 (the others stay
    zero), from the diagram's initial state, with the diagram's solver.

    Returns
    -------
    time : ndarray, shape (n,)
    outputs : ndarray, shape (n_outputs, n_inputs, n)
        Deviation of `output` from its value at the start, divided by `step_size`.
    """
    from beltsync.sim.run import simulate
    logged = _with_logged(model, output)
    n_inputs = len(_labels(model, "inputs"))
    runs = []
    for j in range(n_inputs):
        u = np.zeros(n_inputs)
        u[j] = step_size
        result = simulate(logged, engine=engine, inputs=u, stop_time=stop_time)
        values = np.asarray(result[output], dtype=float)
        values = values.reshape(values.shape[0], -1)
        runs.append((result.time, (values - values[0]) / step_size))
    n = min(len(t) for t, _ in runs)
    time = runs[0][0][:n]
    outputs = np.stack([v[:n].T for _, v in runs], axis=1)
    return time, outputs


def step_analysis(model: Model, *, output: str | None = None,
                  stop_time: float | None = None, small_step: float = DEFAULT_SMALL_STEP,
                  engine: str = "python", nonlinear: bool = True) -> dict:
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

    Returns
    -------
    dict
        JSON-ready keys ``diagram``, ``controllers`` (:func:`controller_settings`),
        ``output``, ``inputs``, ``outputs``, ``units``,
        ``operating_point``, ``poles`` (all, of the full linearization),
        ``dropped_states``, ``dc_gain``, ``step`` (:func:`step_metrics`),
        ``bandwidth`` (rad/s per diagonal channel), ``coupling``, ``nonlinear``
        (step size and the largest deviation from the scaled linear response, as a
        fraction of the step); and ``series`` (numpy arrays for figures: ``time``,
        ``linear`` of shape (n_outputs, n_inputs, n), ``nonlinear_time``,
        ``nonlinear``, ``linear_at_nonlinear``).
    """
    output = tracking_output(model, output)
    if not (small_step > 0 and math.isfinite(small_step)):
        raise AnalysisError(f"the small step must be a positive number, got {small_step!r}")
    stop_time = float(stop_time if stop_time is not None else model.solver.stop_time)
    if not (stop_time > 0 and math.isfinite(stop_time)):
        raise AnalysisError(f"the stop time must be positive, got {stop_time!r}")
    system = build_system(model)
    point = operating_point(model, system)
    linear = linearize_model(model, point, system)
    size = model.outputs[output].port.size
    channels, dropped = channel_system(linear, output, size)
    timepts = metrics_timepts(channels, stop_time)
    response = ct.step_response(channels, timepts)
    y = response.outputs.reshape(channels.noutputs, channels.ninputs, -1)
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
        "controllers": controller_settings(model),
        "output": output,
        "inputs": list(channels.input_labels),
        "outputs": list(channels.output_labels),
        "units": {"input": input_port.unit, "output": model.outputs[output].port.unit,
                  "time": "s"},
        "operating_point": point,
        "poles": pole_table(linear),
        "dropped_states": dropped,
        "dc_gain": dc.tolist(),
        "step": step_metrics(channels, timepts, y),
        "bandwidth": channel_bandwidths(channels),
        "coupling": coupling,
        "stop_time": stop_time,
        "series": {"time": timepts, "linear": y},
    }
    if nonlinear:
        t_nl, y_nl = nonlinear_steps(model, output, small_step, stop_time, engine)
        at = ct.step_response(channels, t_nl).outputs.reshape(size, size, -1)
        report["nonlinear"] = {"step": small_step, "engine": engine,
                               "max_deviation": float(np.max(np.abs(y_nl - at))),
                               "max_deviation_per_input": np.max(np.abs(y_nl - at),
                                                                 axis=(0, 2)).tolist()}
        report["series"].update(nonlinear_time=t_nl, nonlinear=y_nl, linear_at_nonlinear=at)
    return report


def controller_settings(model: Model) -> list[dict]:
    """Path, ``feedforward`` and ``derivative_time_constant`` (s) of every
    ``computed_torque_pi`` block: which of the two closed loops a step analysis sees."""
    out = []
    for path, block in model.leaves():
        if block.type.type_name == "computed_torque_pi":
            out.append({"path": ".".join(path), "feedforward": bool(block.params.feedforward),
                        "derivative_time_constant": float(
                            block.params.derivative_time_constant)})
    return out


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
    for c in report.get("controllers", []):
        lines.append(f"  {c['path']}: feedforward {'on' if c['feedforward'] else 'off'}"
                     f" (derivative filter tau_f = {c['derivative_time_constant']:g} s)")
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
                lines.append(f"  {m['input']} -> {m['output']}: peak {m['peak']:.3g} at "
                             f"{m['peak_time']:.4g} s, DC gain {m['steady_state']:.3g}")
            else:
                lines.append(f"  {m['input']} -> {m['output']}: rise {_num(m['rise_time'], 's')},"
                             f" overshoot {_num(m['overshoot'], '%')}, settling "
                             f"{_num(m['settling_time'], 's')}, peak {m['peak']:.5g} at "
                             f"{m['peak_time']:.4g} s")
    for label, bw in zip(report["inputs"], report["bandwidth"]):
        lines.append(f"  bandwidth (-3 dB) of {label}: {_num(bw, 'rad/s')}"
                     + (f" ({bw / (2 * math.pi):.4g} Hz)" if bw else ""))
    c = report["coupling"]
    lines.append(f"  largest cross-coupling: {c['step_peak']:.3g} in the step response, "
                 f"{c['dc_gain']:.3g} in the DC gain")
    if "nonlinear" in report:
        nl = report["nonlinear"]
        lines.append(f"nonlinear {nl['step']:g} {unit['input']} steps: largest deviation "
                     f"from the linear response {nl['max_deviation']:.3g} of the step")
    return "\n".join(lines)
