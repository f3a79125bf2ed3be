"""The elbow's fold: why the model's joint-2 speed minima (configurations 1-4) stay shallow.

The tip's distance from the base depends on the elbow angle alone (law of cosines,
Eq. 2 squared and summed)::

    r^2 = a1^2 + a2^2 + 2 a1 a2 cos(theta2)

Differentiated in time, ``r dr/dt = -a1 a2 sin(theta2) dtheta2/dt``, so, elbow up
(theta2 in (-pi, 0), where sin(theta2) < 0)::

    dtheta2/dt = (dr/dt) / lever,    lever = a1 a2 |sin(theta2)| / r          (m)

and for equal links (a1 = a2 = a, Table 1) ``r = 2 a cos(theta2 / 2)`` and
``lever = a |sin(theta2 / 2)|``, 1.20-1.23 m over configurations 1-3's fold. The elbow
folds (dtheta2/dt < 0) exactly as fast as the tip moves toward the base, divided by the
lever: a joint-2 speed minimum is a statement about the tip's radial speed, and the
paper's minima imply radial speeds that :func:`fold_study` compares with the model's.

:func:`fold_study` (``beltsync reproduce --study fold``, about a minute) checks each step
of that argument with the model's own runs: the identity on the logged signals, where
each configuration's minimum falls and the radial speed there, the smallest radius
(the fold's depth) against the one the paper's theta2 minimum gives, the speed
estimated from the noisy angles by a filtered derivative, a start-up step instead of
the ramp, faster initial engagement speeds, running past the catch, and the
loop-lag choices (slower feedforward) on the seed of the scenarios. docs/reproduction.md
("The elbow question") states its output.
"""

from __future__ import annotations

import math
import sys
import warnings

import numpy as np

from beltsync_assembly_line.paper.table3 import paper_table3

__all__ = ["lever", "radius", "radial_speed", "fold_profile", "fold_point",
           "filtered_derivative", "FOLD_CONFIGURATIONS", "LAG_CHOICES", "fold_study",
           "fold_text"]

#: The configurations whose joint-2 speed minimum is the fold (docs/reproduction.md).
FOLD_CONFIGURATIONS = (1, 2, 3, 4)
#: Time constants (s) of the filtered derivative the estimator check applies to the
#: measured (noisy) angles.
ESTIMATOR_TAUS = (1e-4, 2e-4, 5e-4, 1e-3)
#: Initial engagement speeds (m/s) beyond the seed-mean grid's largest, 5 m/s.
FAST_STARTS = (6.0, 8.0, 10.0)
#: The loop-lag choices of the sensitivity study, run on the scenarios' seed.
LAG_CHOICES = {
    "tau_f_10ms": {"controller.derivative_time_constant": "1e-2"},
    "tau_f_30ms": {"controller.derivative_time_constant": "3e-2"},
    "no_feedforward": {"controller.feedforward": "false"},
}
#: Start-up "step": the ramp over one solver step (s) instead of 0.1 s.
STEP_RAMP_TIME = "1e-4"
#: How long past the catch the past-the-catch run is followed (s).
PAST_CATCH = 0.1


def radius(theta2, a1: float, a2: float):
    """The tip's distance from the base (m) at elbow angle `theta2` (rad)."""
    return np.sqrt(a1 ** 2 + a2 ** 2 + 2.0 * a1 * a2 * np.cos(theta2))


def lever(theta2, a1: float, a2: float):
    """``a1 a2 |sin theta2| / r`` (m): the radial tip speed per unit elbow speed at
    elbow angle `theta2` (rad); ``a |sin(theta2/2)|`` for equal links."""
    return a1 * a2 * np.abs(np.sin(theta2)) / radius(theta2, a1, a2)


def radial_speed(time, tip_position):
    """The tip's radial speed dr/dt (m/s), shape ``(n,)``, from its logged position.

    Second-order central differences of r = |p_P| on the logged times (one-sided at the
    ends; the last row, a catch located inside a step, is off the grid, which
    ``np.gradient`` allows). Independent of the tip block's own velocity output.
    """
    p = np.asarray(tip_position, dtype=float)
    r = np.hypot(p[:, 0], p[:, 1])
    return np.gradient(r, np.asarray(time, dtype=float))


def fold_profile(result, a1: float, a2: float) -> dict:
    """The fold's signals of an engagement `result` (logs ``theta``, ``theta_dot``,
    ``tip_position``): ``time`` (s), ``theta2`` (rad), ``theta2_dot`` (rad/s), ``r``
    (m), ``r_dot`` (m/s, :func:`radial_speed`), ``lever`` (m), ``theta1_dot`` (rad/s),
    ``tip_speed`` (m/s), each shape ``(n,)``."""
    time = np.asarray(result.time, dtype=float)
    theta = np.asarray(result.signals["theta"], dtype=float)
    p = np.asarray(result.signals["tip_position"], dtype=float)
    return {"time": time, "theta2": theta[:, 1],
            "theta2_dot": np.asarray(result.signals["theta_dot"], dtype=float)[:, 1],
            "theta1_dot": np.asarray(result.signals["theta_dot"], dtype=float)[:, 0],
            "r": np.hypot(p[:, 0], p[:, 1]), "r_dot": radial_speed(time, p),
            "lever": lever(theta[:, 1], a1, a2),
            "tip_speed": np.asarray(result.signals["tip_speed"], dtype=float).reshape(-1)}


def fold_point(profile: dict, end: float | None = None) -> dict:
    """Where the joint-2 speed is smallest in `profile` (up to time `end`, s).

    Returns
    -------
    dict
        ``time`` (s), ``theta2_dot`` (rad/s), ``theta2_deg``, ``lever`` (m), ``r_dot``
        (m/s, the logged tip's), ``theta1_dot`` (rad/s) at that row; ``r_min`` (m) the
        smallest radius and ``theta2_min_deg`` the smallest elbow angle of the window;
        ``inward_max`` (m/s): the fastest inward tip speed until the fold's deepest
        point (theta2's minimum), and ``inward_after``: after it (negative: outward);
        ``fold_end`` (s) when theta2 is smallest, ``tip_speed_fold_end`` and
        ``tip_speed_max`` (m/s) the tip speed then and its largest in the window;
        ``fold_theta2_dot`` (rad/s) the smallest joint-2 speed until ``fold_end``.
    """
    time = profile["time"]
    keep = slice(None) if end is None else time <= end
    p = {k: v[keep] for k, v in profile.items()}
    i = int(np.argmin(p["theta2_dot"]))
    deepest = int(np.argmin(p["theta2"]))
    before, after = -p["r_dot"][:deepest + 1], -p["r_dot"][deepest:]
    return {"time": float(p["time"][i]), "theta2_dot": float(p["theta2_dot"][i]),
            "theta2_deg": math.degrees(p["theta2"][i]), "lever": float(p["lever"][i]),
            "r_dot": float(p["r_dot"][i]), "theta1_dot": float(p["theta1_dot"][i]),
            "r_min": float(np.min(p["r"])),
            "theta2_min_deg": math.degrees(float(np.min(p["theta2"]))),
            "fold_end": float(p["time"][deepest]),
            "fold_theta2_dot": float(np.min(p["theta2_dot"][:deepest + 1])),
            "tip_speed_fold_end": float(p["tip_speed"][deepest]),
            "tip_speed_max": float(np.max(p["tip_speed"])),
            "inward_max": float(np.max(before)), "inward_after": float(np.max(after))}


def filtered_derivative(time, signal, tau: float):
    """The filtered derivative s/(tau s + 1) of a sampled `signal` (shape ``(n,)``),
    the signal held between samples: the filter's state follows the held value exactly
    (x += (u - x)(1 - exp(-dt/tau))) and the estimate is (u - x) / tau, starting at
    rest (x = u at the first sample). Returns shape ``(n,)``, in signal units per s."""
    time = np.asarray(time, dtype=float)
    u = np.asarray(signal, dtype=float)
    out = np.zeros_like(u)
    x = u[0]
    for k in range(1, u.size):
        x += (u[k - 1] - x) * (1.0 - math.exp(-(time[k] - time[k - 1]) / tau))
        out[k] = (u[k] - x) / tau
    return out


def _estimator_match(time, measured, target: float) -> dict:
    """The filter time constant at which the filtered derivative of the measured
    joint-2 angle has its minimum at `target` (rad/s), by bisection in log tau over
    1e-5..1e-2 s (the minimum deepens as tau shrinks), and the estimated maxima there."""
    def extremes(tau):
        est = [filtered_derivative(time, measured[:, j], tau) for j in (0, 1)]
        return {"tau": tau, "theta2_dot_min": float(np.min(est[1])),
                "theta2_dot_max": float(np.max(est[1])),
                "theta1_dot_max": float(np.max(est[0]))}
    lo, hi = math.log(1e-5), math.log(1e-2)
    if extremes(math.exp(hi))["theta2_dot_min"] <= target:
        return extremes(math.exp(hi))
    for _ in range(30):         # 30 halvings of a factor of 1000: tau to 1e-8 relative
        mid = 0.5 * (lo + hi)
        if extremes(math.exp(mid))["theta2_dot_min"] <= target:
            lo = mid
        else:
            hi = mid
    return extremes(math.exp(lo))


def _links(model) -> tuple:
    for _, block in model.leaves():
        if block.type.type_name == "two_link_arm":
            return float(block.params.a1), float(block.params.a2)
    from beltsync.errors import DiagramError
    raise DiagramError("the diagram has no two_link_arm block", file=model.file)


def _run(diagram: str, overrides: dict, measured: bool = False):
    """One engagement, its model and result (the measured angles logged too when asked:
    a logged signal more does not change the compiled structure)."""
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    with warnings.catch_warnings():   # here only: numba's and python-control's notes
        warnings.simplefilter("ignore")
        model = load_model(diagram, overrides)
        if measured:
            model.log["theta_measured"] = model.signal(("manipulator",), "theta_measured")
        return model, simulate(model)


def _case(diagram, overrides, end_after_catch: float | None = None) -> dict:
    model, result = _run(diagram, overrides)
    a1, a2 = _links(model)
    profile = fold_profile(result, a1, a2)
    return {"stop_reason": result.stop_reason, "stop_time": float(result.stop_time),
            **fold_point(profile)}


def fold_study(scenarios=None, seeds: int = 20, progress: bool = True,
               profiles: bool = False) -> dict:
    """Check the fold argument on the model (see the module docstring).

    Parameters
    ----------
    scenarios : Scenarios or path, optional
        Default the packaged scenario file.
    seeds : int
        Noise seeds after the scenarios' for the seed mean of each minimum.
    progress : bool
        Progress lines on stderr.
    profiles : bool
        Keep each configuration's :func:`fold_profile` up to the fold's deepest point
        as ``profile`` (numpy arrays, for the report's figure).

    Returns
    -------
    dict
        ``configurations``: per configuration of :data:`FOLD_CONFIGURATIONS`, the
        scenarios' seed's :func:`fold_point` with ``paper_theta2_dot_min``,
        ``paper_theta2_min_deg``, ``paper_r_min`` (m, from the paper's theta2 minimum),
        ``lever_range`` (m, over the fold's angles, start to deepest), ``implied_r_dot``
        (m/s, the paper's minimum times that range), ``identity_error`` (largest
        |theta2_dot - r_dot / lever| over the engagement, rad/s; ``identity_error_fold``
        until the fold's deepest point), ``estimator_match`` (the filter time constant
        whose estimate has the paper's minimum, and the maxima then), ``seed_mean`` (the
        minimum's mean over the other seeds), ``estimator`` (per tau, the extremes of
        the filtered derivative of the measured angles), ``startup_step``,
        ``fast_start`` (per v_Pe), ``past_catch`` and ``lag`` (per choice) cases.
    """
    from beltsync_assembly_line.paper.scenarios import Scenarios, load_scenarios
    from beltsync.sim.batch import simulate_batch
    if not isinstance(scenarios, Scenarios):
        scenarios = load_scenarios(scenarios)
    diagram = str(scenarios.diagram)
    paper = paper_table3()
    out = {"seed": scenarios.seed, "seeds": [scenarios.seed + 1 + k for k in range(seeds)],
           "configurations": []}
    confs = [c for c in scenarios.configurations if c.conf in FOLD_CONFIGURATIONS]
    for n, c in enumerate(confs, start=1):
        if progress:
            sys.stderr.write(f"\r  fold: configuration {c.conf} ({n}/{len(confs)})")
            sys.stderr.flush()
        base = c.overrides(scenarios.seed)
        model, result = _run(diagram, base, measured=True)
        a1, a2 = _links(model)
        profile = fold_profile(result, a1, a2)
        row = {"conf": c.conf, "stop_time": float(result.stop_time), **fold_point(profile)}
        mask = profile["time"] <= row["fold_end"]
        if profiles:
            row["profile"] = {k: v[mask] for k, v in profile.items()}
        levers = profile["lever"][mask]
        row["lever_range"] = [float(np.min(levers)), float(np.max(levers))]
        w2 = paper[c.conf]["dtheta2_min_rad_s"]
        row["paper_theta2_dot_min"] = w2
        row["implied_r_dot"] = [w2 * row["lever_range"][1], w2 * row["lever_range"][0]]
        row["paper_theta2_min_deg"] = paper[c.conf]["theta2_min_deg"]
        row["paper_r_min"] = float(radius(math.radians(row["paper_theta2_min_deg"]), a1, a2))
        row["paper_theta2_dot_max"] = paper[c.conf]["dtheta2_max_rad_s"]
        # the identity on the run (rows away from the ends, where the differences are
        # one-sided, and the located crossing)
        inner = slice(2, -3)
        error = np.abs(profile["theta2_dot"] - profile["r_dot"] / profile["lever"])
        row["identity_error"] = float(np.max(error[inner]))
        row["identity_error_fold"] = float(np.max(error[2:][profile["time"][2:]
                                                             <= row["fold_end"]]))
        measured = np.asarray(result.signals["theta_measured"], dtype=float)
        row["estimator"] = {}
        for tau in ESTIMATOR_TAUS:
            est = [filtered_derivative(result.time, measured[:, j], tau) for j in (0, 1)]
            row["estimator"][tau] = {"theta1_dot_max": float(np.max(est[0])),
                                     "theta2_dot_min": float(np.min(est[1])),
                                     "theta2_dot_max": float(np.max(est[1]))}
        row["theta2_dot_max"] = float(np.max(profile["theta2_dot"]))
        row["estimator_match"] = _estimator_match(result.time, measured,
                                                  row["paper_theta2_dot_min"])
        # each case its whole overrides: the batch derives cases from the diagram file
        batch = (simulate_batch(model, overrides=[c.overrides(s) for s in out["seeds"]])
                 if seeds else None)
        row["seed_mean"] = (float(np.mean(batch.minimum["theta_dot"][:, 1]))
                            if batch is not None else None)
        row["startup_step"] = _case(diagram, dict(base, **{"guidance.ramp_time":
                                                           STEP_RAMP_TIME}))
        row["fast_start"] = {v: _case(diagram, dict(base, v_Pe=repr(v))) for v in FAST_STARTS}
        _, long_run = _run(diagram, dict(base, catch_tolerance="0"))
        long_profile = fold_profile(long_run, a1, a2)
        row["past_catch"] = {"window": PAST_CATCH,
                             **fold_point(long_profile, row["stop_time"] + PAST_CATCH),
                             "whole_run": fold_point(long_profile),
                             "stop_time": float(long_run.stop_time)}
        row["lag"] = {name: _case(diagram, dict(base, **extra))
                      for name, extra in LAG_CHOICES.items()}
        out["configurations"].append(row)
    if progress:
        sys.stderr.write("\n")
    return out


def _range(values, digits: int = 2) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.{digits}f}" if round(lo, digits) == round(hi, digits) else \
        f"{lo:.{digits}f} to {hi:.{digits}f}"


def fold_text(study: dict) -> str:
    """The study as ``beltsync reproduce --study fold`` prints it."""
    confs = ", ".join(str(r["conf"]) for r in study["configurations"])
    lines = [f"The elbow's fold (configurations {confs}; "
             f"seed {study['seed']}, seed mean over {len(study['seeds'])} other seeds): "
             "dtheta2/dt = (dr/dt) / lever, lever = a1 a2 |sin theta2| / r"]
    lines.append("identity on the logged run (largest |dtheta2/dt - (dr/dt)/lever|, "
                 "dr/dt from central differences of the logged tip position), and where "
                 "the minimum is:")
    for r in study["configurations"]:
        mean = "-" if r["seed_mean"] is None else f"{r['seed_mean']:.2f}"
        lines.append(
            f"  conf {r['conf']}: identity error {r['identity_error_fold']:.1e} rad/s in the "
            f"fold, {r['identity_error']:.1e} to the catch; w2min "
            f"{r['theta2_dot']:.2f} rad/s at t {r['time']:.3f} s (seed mean {mean}; paper "
            f"{r['paper_theta2_dot_min']:.2f}), theta2 {r['theta2_deg']:.1f} deg, lever "
            f"{r['lever']:.3f} m (fold {r['lever_range'][0]:.3f}-{r['lever_range'][1]:.3f}),"
            f" tip inward {-r['r_dot']:.2f} m/s; the paper's minimum needs "
            f"{-r['implied_r_dot'][1]:.1f}-{-r['implied_r_dot'][0]:.1f} m/s")
        lines.append(
            f"          fold ends (theta2 min {r['theta2_min_deg']:.2f} deg, paper "
            f"{r['paper_theta2_min_deg']:.2f}) at t {r['fold_end']:.3f} s: smallest radius "
            f"{r['r_min']:.4f} m (paper's theta2 minimum gives {r['paper_r_min']:.4f}); "
            f"fastest inward tip speed until then {r['inward_max']:.2f} m/s; tip speed "
            f"then {r['tip_speed_fold_end']:.1f} m/s, largest {r['tip_speed_max']:.1f} m/s")
    lines.append("speed estimated from the measured (noisy) angles, filtered derivative "
                 "s/(tau s + 1): joint-2 min / joint-2 max / joint-1 max (rad/s; the "
                 "paper's maxima 20.09-21.16):")
    for r in study["configurations"]:
        parts = [f"tau {1e3 * tau:g} ms {e['theta2_dot_min']:.2f} / {e['theta2_dot_max']:.2f}"
                 f" / {e['theta1_dot_max']:.2f}" for tau, e in r["estimator"].items()]
        m = r["estimator_match"]
        lines.append(f"  conf {r['conf']} (true: {r['theta2_dot']:.2f} / "
                     f"{r['theta2_dot_max']:.2f}): " + "; ".join(parts))
        lines.append(f"          at the paper's minimum ({r['paper_theta2_dot_min']:.2f}): tau "
                     f"{1e3 * m['tau']:.3f} ms, joint-2 max {m['theta2_dot_max']:.2f}, "
                     f"joint-1 max {m['theta1_dot_max']:.2f} (paper "
                     f"{r['paper_theta2_dot_max']:.2f})")
    lines.append(f"start-up step (ramp over {STEP_RAMP_TIME} s): w2min, theta2 min against "
                 "the ramp's, joint-1 speed at the minimum:")
    for r in study["configurations"]:
        s = r["startup_step"]
        lines.append(f"  conf {r['conf']}: w2min {s['theta2_dot']:.2f} at t {s['time']:.3f} s "
                     f"(theta2 {s['theta2_deg']:.1f} deg; in the fold {s['fold_theta2_dot']:.2f});"
                     f" theta2 min {s['theta2_min_deg']:.2f} deg "
                     f"({s['theta2_min_deg'] - r['theta2_min_deg']:+.2f}"
                     f" deg against the ramp, paper {r['paper_theta2_min_deg']:.2f}); "
                     f"theta1_dot {s['theta1_dot']:.2f} rad/s; ended {s['stop_reason']}")
    lines.append("initial engagement speed above the grid's 5 m/s: w2min at t (s), "
                 "theta1_dot there:")
    for r in study["configurations"]:
        parts = [f"v_Pe {v:g}: {s['theta2_dot']:.2f} at {s['time']:.3f}, theta1_dot "
                 f"{s['theta1_dot']:.2f} ({s['stop_reason']})"
                 for v, s in r["fast_start"].items()]
        lines.append(f"  conf {r['conf']}: " + "; ".join(parts))
    lines.append(f"running past the catch (no catch): w2min to {PAST_CATCH:g} s after the "
                 "catch, and over the whole run:")
    for r in study["configurations"]:
        p = r["past_catch"]
        w = p["whole_run"]
        lines.append(f"  conf {r['conf']} (catch {r['stop_time']:.3f} s): {p['theta2_dot']:.2f}"
                     f" at t {p['time']:.3f} s (theta2 {p['theta2_deg']:.1f} deg); "
                     f"whole run (to {p['stop_time']:.2f} s) {w['theta2_dot']:.2f} at t "
                     f"{w['time']:.3f} s")
    lines.append("loop lag (slower feedforward, scenarios' Table 2 and seed): w2min (t s, "
                 "theta2 deg, tip inward m/s, lever m); in the fold (until theta2's minimum):")
    for r in study["configurations"]:
        parts = [f"{name} {s['theta2_dot']:.2f} ({s['time']:.3f}, {s['theta2_deg']:.1f}, "
                 f"{-s['r_dot']:.2f}, {s['lever']:.3f}); fold {s['fold_theta2_dot']:.2f}"
                 for name, s in r["lag"].items()]
        lines.append(f"  conf {r['conf']}: " + "; ".join(parts))
    return "\n".join(lines)
