"""Frequency response of a diagram's linearization, and loop margins at a break point.

Two questions about a diagram linearized at its equilibrium with zero inputs (the
operating point of :mod:`beltsync.analysis.linear`):

- :func:`frequency_analysis`: magnitude and phase from each of the diagram's inputs to
  each of its outputs (``control.frequency_response`` of the linearization);
- :func:`loop_analysis`: the loop transfer function at a *break point*, a signal path
  (``ctrl.y``, ``plant.y[0]``), and its gain and phase margins with their crossover
  frequencies (``control.stability_margins``).

Breaking a loop. Every input element the break signal drives is fed instead by a new
input ``loop_in``, and the signal itself is the output ``loop_out``; all other wires,
and the diagram's inputs (held at zero), stay. The system from ``loop_in`` to
``loop_out`` is linearized at the closed loop's equilibrium (``loop_in`` at the
signal's value there), and the loop transfer function is ``L = -loop_out / loop_in``,
so that a negative-feedback loop has the closed loop ``1 / (1 + L)`` at the break. For
``r - y -> C -> P -> y`` broken at C's output, L = C P.

Sampled blocks. The linearization sees held states as constants (their derivative is
zero between hits), so a discrete block is a zero gain in it: the reports name such
blocks (``sampled_blocks``) and their results do not describe a digital loop.

Results are JSON-ready dicts (inf and NaN as None); the arrays for figures are under
``series`` (numpy arrays, left out by :func:`json_summary`). The paper report's 'bode'
section (:mod:`beltsync.report.loops`) calls :func:`loop_analysis` on
``diagrams/joint_speed_loop.yaml`` broken at joint 1's measured speed
(``arm.theta_dot[0]``; at rest ``L = (2 zeta w s + w^2) / s^2`` per joint, phase margin
65.5 deg at 97.6 rad/s for Table 1's 10 Hz and 0.707), and :func:`bode_figure` for its
figure.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import control as ct
import numpy as np

from beltsync.analysis.linear import AnalysisError, linearize_model, operating_point
from beltsync.analysis.linearize import refuse_approximations_in_loops
from beltsync.diagram.build import build_flat_system, build_interconnection
from beltsync.diagram.flatten import flatten
from beltsync.diagram.model import signal_spec
from beltsync.diagram.resolve import Model, SignalPath

__all__ = ["default_omega", "frequency_analysis", "parse_break_point", "loop_system",
           "loop_analysis", "json_summary", "summary_text", "bode_figure",
           "LOOP_IN", "LOOP_OUT"]

LOOP_IN, LOOP_OUT = "loop_in", "loop_out"
_POINTS = 400             # frequencies of a default grid
_DECADES_BEYOND = 1.5     # the grid reaches this many decades past the poles and zeros


def _finite(value):
    value = float(value)
    return value if math.isfinite(value) else None


def default_omega(system: ct.LTI, points: int = _POINTS) -> np.ndarray:
    """A log-spaced grid (rad/s) from 1.5 decades below the slowest non-zero pole or
    zero of `system` to 1.5 decades above the fastest (0.01..100 rad/s if none;
    zeros only of square systems, the only ones python-control gives them for)."""
    try:
        zeros = np.atleast_1d(system.zeros())
    except NotImplementedError:          # python-control: square systems only
        zeros = np.zeros(0)
    corners = np.abs(np.concatenate([np.atleast_1d(system.poles()), zeros]))
    corners = corners[(corners > 1e-9) & np.isfinite(corners)]
    if corners.size == 0:
        low, high = -2.0, 2.0
    else:
        low = math.floor(math.log10(corners.min()) - _DECADES_BEYOND)
        high = math.ceil(math.log10(corners.max()) + _DECADES_BEYOND)
    return np.logspace(low, high, points)


def _check_omega(omega) -> np.ndarray:
    omega = np.asarray(omega, dtype=float).reshape(-1)
    if omega.size == 0 or not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise AnalysisError("frequencies must be positive finite numbers (rad/s)")
    return np.sort(omega)


def _response(system: ct.LTI, omega: np.ndarray):
    """Magnitude (abs), magnitude (dB) and unwrapped phase (deg), each of shape
    (n_outputs, n_inputs, n_omega)."""
    response = ct.frequency_response(system, omega, squeeze=False)
    magnitude = np.asarray(response.magnitude, dtype=float)
    phase = np.degrees(np.unwrap(np.asarray(response.phase, dtype=float), axis=-1))
    with np.errstate(divide="ignore"):
        db = 20.0 * np.log10(magnitude)
    return magnitude, db, phase


def _sampled_blocks(model: Model) -> list[str]:
    return [".".join(path) for path, block in model.leaves() if block.n_held]


def frequency_analysis(model: Model, omega=None) -> dict:
    """Frequency response from the diagram's inputs to its outputs, linearized.

    Parameters
    ----------
    model : Model
        A resolved diagram with ``inputs:`` and ``outputs:``.
    omega : array_like, optional
        Frequencies (rad/s); default :func:`default_omega` of the linearization.

    Returns
    -------
    dict
        ``diagram``, ``inputs``, ``outputs`` (labels), ``operating_point``,
        ``sampled_blocks``, ``channels`` (per output and input: ``dc_gain``, ``peak_db``
        and ``peak_frequency`` (rad/s)), and ``series``: ``omega`` (n,), ``magnitude``,
        ``magnitude_db``, ``phase_deg``, each (n_outputs, n_inputs, n).

    Raises
    ------
    AnalysisError
        If the diagram has no inputs or outputs, or no equilibrium.
    """
    if not model.inputs or not model.outputs:
        raise AnalysisError("a frequency response needs the diagram's inputs: and "
                            "outputs:", file=model.file, field="inputs")
    point = operating_point(model)
    full = linearize_model(model, point)
    keep = _connected_states(full.A, full.B, full.C)    # without poles no channel has
    linear = ct.ss(full.A[np.ix_(keep, keep)], full.B[keep, :], full.C[:, keep], full.D,
                   inputs=list(full.input_labels), outputs=list(full.output_labels),
                   name=full.name)
    omega = default_omega(linear) if omega is None else _check_omega(omega)
    magnitude, db, phase = _response(linear, omega)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dc = np.atleast_2d(np.asarray(ct.dcgain(linear), dtype=float))
    channels = []
    for i, output in enumerate(linear.output_labels):
        for j, input_ in enumerate(linear.input_labels):
            k = int(np.argmax(magnitude[i, j]))
            channels.append({"input": input_, "output": output,
                             "dc_gain": _finite(dc.reshape(linear.noutputs,
                                                           linear.ninputs)[i, j]),
                             "peak_db": _finite(db[i, j, k]),
                             "peak_frequency": float(omega[k])})
    return {"diagram": model.name, "inputs": list(linear.input_labels),
            "outputs": list(linear.output_labels), "operating_point": point,
            "sampled_blocks": _sampled_blocks(model), "channels": channels,
            "series": {"omega": omega, "magnitude": magnitude, "magnitude_db": db,
                       "phase_deg": phase}}


# -- loops -------------------------------------------------------------------------------
_BREAK = re.compile(r"([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\[(\d+)\])?")


def parse_break_point(model: Model, text: str) -> SignalPath:
    """The one-element signal named by `text` (``block.port``, ``block.port[k]``,
    ``composite.output``), found through composites.

    Raises
    ------
    AnalysisError
        If `text` is not such a path, names nothing, or has more than one element.
    """
    match = _BREAK.fullmatch(str(text).strip())
    if not match:
        raise AnalysisError(f"break point {text!r}: expected block.port or "
                            "block.port[k]", file=model.file, field="break")
    *path, port = match.group(1).split(".")
    k = match.group(2)
    start, stop = (int(k), int(k) + 1) if k is not None else (None, None)
    try:
        signal = model.signal(tuple(path), port, start, stop, text=str(text).strip())
    except KeyError as error:
        raise AnalysisError(f"break point {text!r}: {error.args[0]}", file=model.file,
                            field="break") from None
    if signal.size != 1:
        raise AnalysisError(f"break point {text!r} has {signal.size} elements; name one "
                            f"({text}[0] ...)", file=model.file, field="break")
    return signal


def _closed(model: Model, flat, signal: SignalPath):
    """The flat interconnection with the output ``v`` (the break signal's port); a
    marked algebraic loop solved in it (:mod:`beltsync.sim.loop_systems`)."""
    if not flat.loops:
        return build_flat_system(model, outputs={"v": (signal.leaf, signal.port)},
                                 flat=flat, analysis=True)
    from beltsync.analysis.linearize import LINEARIZATION_TOLERANCE
    from beltsync.sim.loop_systems import flat_loop_system
    leaf = flat.index(signal.leaf)
    port = flat.leaves[leaf].block.output_slice(signal.port)
    return flat_loop_system(flat, model.name, outputs=[(leaf, m) for m in
                                                       range(port.start, port.stop)],
                            tolerance=LINEARIZATION_TOLERANCE).system


def _broken_with_loops(model: Model, flat, leaf: int, element: int):
    """:func:`_broken` for a diagram with marked algebraic loops: the cut inputs read
    the new input ``loop_in`` (inside a loop's cluster too; a loop the break cuts is
    then solved in one Newton step, its residual no longer depending on the guess)."""
    from beltsync.analysis.linearize import LINEARIZATION_TOLERANCE
    from beltsync.sim.loop_systems import flat_loop_system
    sources, cut = [], []
    for i, item in enumerate(flat.leaves):
        labels = item.block.labels("inputs")
        row = []
        for k, source in enumerate(flat.sources[i]):
            if source[0] == "out" and source[1] == leaf and source[2] == element:
                cut.append((item.path.replace(".", "/"), labels[k]))
                source = ("in", LOOP_IN, 0)
            row.append(source)
        sources.append(row)
    inputs = {**flat.inputs, LOOP_IN: 1}
    system = flat_loop_system(flat, f"{model.name}_broken", sources=sources, inputs=inputs,
                              outputs=[(leaf, element)], output_labels=[LOOP_OUT],
                              tolerance=LINEARIZATION_TOLERANCE).system
    return system, cut


def _broken(model: Model, flat, leaf: int, element: int):
    """The flat interconnection with the wires from output element `element` of leaf
    `leaf` cut: their targets fed by ``loop_in``, the element shown as ``loop_out``."""
    if flat.loops:
        return _broken_with_loops(model, flat, leaf, element)
    names = [item.path.replace(".", "/") for item in flat.leaves]
    systems = [item.block.analysis_system(name)            # a delay: its Pade form
               for item, name in zip(flat.leaves, names)]
    connections, fed, cut = [], {}, []
    for i, item in enumerate(flat.leaves):
        labels = item.block.labels("inputs")
        for k, source in enumerate(flat.sources[i]):
            target = (names[i], labels[k])
            if source[0] == "out" and source[1] == leaf and source[2] == element:
                cut.append(target)
            elif source[0] == "out":
                connections.append([target, (names[source[1]], flat.leaves[source[1]]
                                             .block.labels("outputs")[source[2]])])
            else:
                fed.setdefault((source[1], source[2]), []).append(target)
    inplist, input_labels = [], []
    for input_name, size in flat.inputs.items():
        for m in range(size):
            targets = fed.get((input_name, m), [])
            inplist.append(targets if len(targets) != 1 else targets[0])
            input_labels.append(signal_spec(input_name, size, m, m + 1))
    inplist.append(cut if len(cut) != 1 else cut[0])
    outlist = [(names[leaf], flat.leaves[leaf].block.labels("outputs")[element])]
    system = build_interconnection(systems, connections, inplist, outlist,
                                   input_labels + [LOOP_IN], [LOOP_OUT],
                                   f"{model.name}_broken")
    return system, cut


def _connected_states(A, B, C) -> np.ndarray:
    """Indices of the states both driven from the input (through B and A) and seen at
    the output (through A and C), judged by the non-zero pattern: the others (states
    of blocks off the loop, such as a logging zero-order hold) add poles that L does
    not have."""
    A, B, C = (np.abs(np.asarray(m, dtype=float)) > 0 for m in (A, B, C))

    def closure(start, step):
        found = start.copy()
        while True:
            grown = found | step(found)
            if np.array_equal(grown, found):
                return found
            found = grown
    driven = closure(B.any(axis=1), lambda f: A[:, f].any(axis=1))
    seen = closure(C.any(axis=0), lambda f: A[f, :].any(axis=0))
    return np.flatnonzero(driven & seen)


def loop_system(model: Model, break_at: str) -> tuple[ct.StateSpace, dict]:
    """The loop transfer function ``L = -loop_out / loop_in`` at `break_at`.

    Returns
    -------
    L : control.StateSpace
        SISO, linearized at the closed loop's equilibrium with zero inputs; only the
        states the input drives and the output sees are kept.
    info : dict
        ``break`` (the path), ``cut`` (the input ports the signal drove, as
        ``block/port``), ``value`` (the signal at the equilibrium), ``residual``
        (max |dx/dt| there).

    Raises
    ------
    AnalysisError
        A bad break point, one that no block reads, or no equilibrium.
    """
    from beltsync.analysis.linearize import evaluable
    from beltsync.sim.loop_systems import LoopSolveFailed
    with evaluable(model):            # python-control's evaluation failing: one line
        try:
            return _loop_system(model, break_at)
        except LoopSolveFailed as error:      # a marked algebraic loop without solution
            raise AnalysisError(f"the loop analysis cannot evaluate the diagram: {error}",
                                file=model.file) from None


def _loop_system(model: Model, break_at: str) -> tuple[ct.StateSpace, dict]:
    signal = parse_break_point(model, break_at)
    flat = flatten(model)
    leaf = flat.index(signal.leaf)
    block = flat.leaves[leaf].block
    element = block.output_slice(signal.port).start + signal.start
    closed = _closed(model, flat, signal)
    refuse_approximations_in_loops(model, flat)
    x0 = np.concatenate([(item.block.initial_state() if flat.loops
                          else item.block.analysis_initial_state())
                         for item in flat.leaves] or [np.zeros(0)])
    u0 = np.zeros(closed.ninputs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point = ct.find_operating_point(closed, x0, u0, return_result=True)
    if point.states is None or not point.result.success:
        reason = " ".join(str(point.result.message).split())      # scipy's: 2 lines
        raise AnalysisError(f"no equilibrium with zero inputs near the initial state: "
                            f"{reason}", file=model.file)
    x_eq = np.asarray(point.states, dtype=float)
    value = float(np.asarray(closed._out(0.0, x_eq, u0)).reshape(-1)[signal.start])
    broken, cut = _broken(model, flat, leaf, element)
    if not cut:
        raise AnalysisError(f"break point {break_at!r}: no block reads it, so it closes "
                            "no loop", file=model.file, field="break")
    linear = ct.linearize(broken, x_eq, np.concatenate([u0, [value]]))
    n = broken.ninputs - 1
    keep = _connected_states(linear.A, linear.B[:, n:], linear.C)
    L = ct.ss(linear.A[np.ix_(keep, keep)], linear.B[keep, n:], -linear.C[:, keep],
              -linear.D[:, n:], inputs=[LOOP_IN], outputs=[LOOP_OUT],
              name=f"L_{signal.text}".replace(".", "_"))
    residual = np.asarray(closed._rhs(0.0, x_eq, u0), dtype=float)
    return L, {"break": signal.text, "cut": [f"{a}/{b}" for a, b in cut], "value": value,
               "residual": float(np.max(np.abs(residual))) if residual.size else 0.0}


def loop_analysis(model: Model, break_at: str, omega=None) -> dict:
    """Gain and phase margins, and the frequency response, of the loop at `break_at`.

    Returns
    -------
    dict
        ``diagram``, ``break``, ``cut``, ``value``, ``residual`` (:func:`loop_system`),
        ``sampled_blocks``, ``margins``: ``gain_margin`` (factor) and
        ``gain_margin_db``, measured at ``phase_crossover`` (rad/s, where the phase
        of L is -180 deg); ``phase_margin`` (deg) at ``gain_crossover`` (rad/s, where
        |L| = 1); ``stability_margin`` (least distance of L to -1) at
        ``stability_margin_frequency``; ``closed_loop_stable`` (every pole of the closed
        loop 1 / (1 + L) in the open left half plane); ``closed_loop_bandwidth`` (rad/s,
        the first frequency where |T| of T = L / (1 + L), the loop closed at the break
        point, falls 3 dB below its DC gain: ``control.bandwidth``); None where undefined
        (no crossover; a T without a finite non-zero DC gain or that never falls). ``series``: ``omega``, ``magnitude``, ``magnitude_db``,
        ``phase_deg`` of L (each (1, 1, n)).
    """
    L, info = loop_system(model, break_at)
    omega = default_omega(L) if omega is None else _check_omega(omega)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, w_phase, w_gain, w_sm = ct.stability_margins(L)
        closed = ct.feedback(L, 1)                 # T = L / (1 + L)
        bandwidth = _bandwidth(closed)
    poles = np.atleast_1d(closed.poles())
    margins = {"gain_margin": _finite(gm),
               "gain_margin_db": _finite(20 * math.log10(gm)) if gm and gm > 0 else None,
               "phase_crossover": _finite(w_phase), "phase_margin": _finite(pm),
               "gain_crossover": _finite(w_gain), "stability_margin": _finite(sm),
               "stability_margin_frequency": _finite(w_sm),
               "closed_loop_stable": bool(np.all(poles.real < 0)),
               "closed_loop_bandwidth": bandwidth}
    magnitude, db, phase = _response(L, omega)
    return {"diagram": model.name, **info, "sampled_blocks": _sampled_blocks(model),
            "margins": margins,
            "series": {"omega": omega, "magnitude": magnitude, "magnitude_db": db,
                       "phase_deg": phase}}


def _bandwidth(T: ct.StateSpace):
    """``control.bandwidth`` (-3 dB) of SISO `T` (rad/s), or None if undefined."""
    try:
        return _finite(ct.bandwidth(T))
    except (ValueError, TypeError, ZeroDivisionError, np.linalg.LinAlgError):
        return None


def json_summary(report: dict) -> dict:
    """`report` without its arrays (what ``beltsync bode --json`` prints)."""
    return {k: v for k, v in report.items() if k != "series"}


def _num(value, unit="", digits=4) -> str:
    return "-" if value is None else f"{value:.{digits}g}{(' ' + unit) if unit else ''}"


def summary_text(response: dict | None, loop: dict | None) -> str:
    """Lines for people: each channel's DC gain and peak; the loop's margins."""
    lines = []
    for report in (response, loop):
        if report and report["sampled_blocks"]:
            lines.append("note: held (sampled) states are constants in the linearization: "
                         + ", ".join(report["sampled_blocks"]))
            break
    if response is not None:
        lines.append(f"{response['diagram']}: frequency response of the linearization "
                     f"({len(response['inputs'])} inputs, {len(response['outputs'])} "
                     "outputs)")
        for c in response["channels"]:
            lines.append(f"  {c['input']} -> {c['output']}: DC gain {_num(c['dc_gain'])}, "
                         f"peak {_num(c['peak_db'], 'dB')} at "
                         f"{_num(c['peak_frequency'], 'rad/s')}")
    if loop is not None:
        m = loop["margins"]
        lines.append(f"{loop['diagram']}: loop broken at {loop['break']} (cut: "
                     f"{', '.join(loop['cut'])})")
        if m["phase_crossover"] is None:
            lines.append("  gain margin infinite (the phase does not cross -180 deg)")
        else:
            lines.append(f"  gain margin {_num(m['gain_margin'])} "
                         f"({_num(m['gain_margin_db'], 'dB')}) at the phase crossover "
                         f"{_num(m['phase_crossover'], 'rad/s')}")
        if m["gain_crossover"] is None:
            lines.append("  phase margin infinite (|L| does not cross 1)")
        else:
            lines.append(f"  phase margin {_num(m['phase_margin'], 'deg')} at the gain "
                         f"crossover {_num(m['gain_crossover'], 'rad/s')}")
        lines.append(f"  stability margin {_num(m['stability_margin'])}; closed loop "
                     f"{'stable' if m['closed_loop_stable'] else 'UNSTABLE'}, -3 dB "
                     f"bandwidth {_num(m['closed_loop_bandwidth'], 'rad/s')}")
    return "\n".join(lines)


def bode_figure(report: dict, path: str | Path, title: str | None = None) -> Path:
    """Bode plot (magnitude in dB and phase in deg against rad/s) of `report`, from
    :func:`frequency_analysis` (every channel) or :func:`loop_analysis` (L, with its
    crossovers marked). PNG (or the suffix's format), written atomically."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from beltsync.analysis.figures import save
    series = report["series"]
    omega, db, phase = series["omega"], series["magnitude_db"], series["phase_deg"]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 6.0))
    loop = "margins" in report
    labels = ([f"L at {report['break']}"] if loop else
              [f"{i} -> {o}" for o in report["outputs"] for i in report["inputs"]])
    k = 0
    for i in range(db.shape[0]):
        for j in range(db.shape[1]):
            top.semilogx(omega, db[i, j], label=labels[k])
            bottom.semilogx(omega, phase[i, j], label=labels[k])
            k += 1
    if loop:
        m = report["margins"]
        top.axhline(0.0, color="0.5", lw=0.8)
        bottom.axhline(-180.0, color="0.5", lw=0.8)
        if m["gain_crossover"]:
            for axis in (top, bottom):
                axis.axvline(m["gain_crossover"], color="C2", ls="--", lw=0.8)
            bottom.annotate(f"PM {m['phase_margin']:.3g} deg", (m["gain_crossover"], -180),
                            textcoords="offset points", xytext=(4, 8), color="C2")
        if m["phase_crossover"]:
            for axis in (top, bottom):
                axis.axvline(m["phase_crossover"], color="C3", ls=":", lw=0.8)
            top.annotate(f"GM {_num(m['gain_margin_db'], 'dB', 3)}", (m["phase_crossover"], 0),
                         textcoords="offset points", xytext=(4, 8), color="C3")
    top.set_ylabel("magnitude (dB)")
    bottom.set_ylabel("phase (deg)")
    bottom.set_xlabel("frequency (rad/s)")
    top.grid(True, which="both", alpha=0.3)
    bottom.grid(True, which="both", alpha=0.3)
    top.legend(fontsize="small")
    top.set_title(title or f"{report['diagram']}: Bode plot"
                  + (f" of the loop at {report['break']}" if loop else ""))
    return save(fig, Path(path))
