"""What a tuning study measures on one run: integrals of logged signals, step metrics
against a reference, loop margins, engagement metrics, and the constraints' slack.

Every function takes a :class:`beltsync.sim.results.Run` (and, for the
loop metrics, the resolved model of the same case) and returns a float; ``inf`` (or
``-inf`` for a quantity that should be large) where the quantity is undefined: a step
that never reaches 90 % has an infinite rise time, a loop without a gain crossover an
undefined phase margin. The slack of a constraint is >= 0 when it is met, in the
constraint's own unit.
"""

from __future__ import annotations

import math

import numpy as np
from beltsync.tune.spec import MARGIN_METRICS

__all__ = ["integral", "step_metric", "margin_metric", "engagement_metric", "peak",
           "slack", "window_rows"]

#: Band of the settling time, relative to the reference (2 %, as ``beltsync step``).
SETTLING_BAND = 0.02
#: Rise time limits, fractions of the reference (10-90 %).
RISE_LIMITS = (0.1, 0.9)


def window_rows(time: np.ndarray, window: tuple | None) -> np.ndarray:
    """Boolean mask of the logged rows inside `window` ((start, end) s; None: all)."""
    if window is None:
        return np.ones(time.shape, dtype=bool)
    return (time >= window[0]) & (time <= window[1])


def _values(result, signal: str) -> np.ndarray:
    values = np.asarray(result[signal], dtype=float)
    return values.reshape(values.shape[0], -1)


def integral(result, kind: str, signal: str, target: float = 0.0,
             window: tuple | None = None) -> float:
    """``ise``, ``iae``, ``itae`` or ``energy`` of logged `signal` over `window`, by
    Simpson's rule on the logged times (``scipy.integrate.simpson``; error O(h^4) for
    a smooth integrand, where the trapezoidal rule's O(h^2) error moves an optimum
    measurably: 3e-3 of the LQR gain at a 0.05 s log), summed over the signal's
    elements (units: the signal's, squared for ise and energy, times s)."""
    time = np.asarray(result.time, dtype=float)
    rows = window_rows(time, window)
    t, y = time[rows], _values(result, signal)[rows]
    if t.size < 2:
        return math.inf
    e = y if kind == "energy" else y - target
    if kind in ("ise", "energy"):
        f = e * e
    elif kind == "iae":
        f = np.abs(e)
    else:                                           # itae
        f = t[:, None] * np.abs(e)
    from scipy.integrate import simpson
    value = float(np.sum(simpson(f, x=t, axis=0)))
    return value if math.isfinite(value) else math.inf


def _crossing(t, y, level, k):
    """Time where y crosses `level` between rows k-1 and k (linear interpolation)."""
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    if y1 == y0:
        return float(t[k])
    return float(t[k - 1] + (level - y0) * (t[k] - t[k - 1]) / (y1 - y0))


def step_metric(result, metric: str, signal: str, reference: float = 1.0) -> float:
    """A step metric of logged `signal` (its first element) against the step's final
    value `reference`: ``rise_time`` (10-90 %, s), ``settling_time`` (2 % band, s),
    ``overshoot`` (% of `reference`), ``steady_state_error`` (|y(end) - reference|),
    ``peak_time`` (s). Times are interpolated between logged rows; a level never
    reached, or a band not reached by the end, gives inf."""
    t = np.asarray(result.time, dtype=float)
    y = _values(result, signal)[:, 0]
    if not np.all(np.isfinite(y)) or reference == 0:
        return math.inf
    s = y / reference                                  # the response in units of r
    if metric == "steady_state_error":
        return float(abs(y[-1] - reference))
    if metric == "overshoot":
        return float(max(0.0, 100.0 * (np.max(s) - 1.0)))
    if metric == "peak_time":
        return float(t[int(np.argmax(s))])
    if metric == "rise_time":
        low, high = RISE_LIMITS
        above_low, above_high = np.nonzero(s >= low)[0], np.nonzero(s >= high)[0]
        if above_high.size == 0:
            return math.inf
        return (_crossing(t, s, high, int(above_high[0]))
                - _crossing(t, s, low, int(above_low[0])))
    if metric == "settling_time":
        outside = np.nonzero(np.abs(s - 1.0) > SETTLING_BAND)[0]
        if outside.size == 0:
            return float(t[0])
        k = int(outside[-1])
        if k == t.size - 1:
            return math.inf
        # where |s - 1| comes back to the band between rows k and k + 1
        level = 1.0 + SETTLING_BAND * np.sign(s[k] - 1.0)
        return _crossing(t, s, level, k + 1)
    raise ValueError(f"unknown step metric {metric!r}")


def margin_metric(model, metric: str, break_at: str) -> float:
    """``phase_margin`` (deg), ``gain_margin`` (dB), ``crossover`` (rad/s) or
    ``bandwidth`` (rad/s) of the loop of `model` broken at `break_at`
    (:func:`beltsync.analysis.frequency.loop_analysis`); -inf where undefined or the
    closed loop is unstable (for a margin), inf for an undefined frequency."""
    # deferred: it imports matplotlib, python-control, scipy (heavy)
    from beltsync.analysis.frequency import loop_analysis
    margins = loop_analysis(model, break_at)["margins"]
    value = margins.get(MARGIN_METRICS[metric])
    if metric in ("phase_margin", "gain_margin"):
        if not margins.get("closed_loop_stable", True):
            return -math.inf
        if value is None:
            # no crossover: no gain (phase) crossing, an infinite margin if stable
            return math.inf
        return float(value)
    return math.inf if value is None else float(value)


def engagement_metric(result, name: str) -> float:
    """Metric `name` of :func:`beltsync.analysis.engagement.engagement_metrics` (an
    engagement's Table 3 columns and more; ``caught`` as 1 or 0); inf where the run
    has none (no engagement time without a catch)."""
    from beltsync.analysis.engagement import engagement_metrics
    value = engagement_metrics(result).get(name)
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    if not isinstance(value, (int, float)):
        return math.inf
    return float(value)


def peak(result, signal: str, window: tuple | None = None) -> float:
    """The largest |value| of logged `signal` over its elements and `window` (a peak
    torque, a peak voltage), in the signal's unit; inf if not finite."""
    time = np.asarray(result.time, dtype=float)
    y = _values(result, signal)[window_rows(time, window)]
    if y.size == 0 or not np.all(np.isfinite(y)):
        return math.inf
    return float(np.max(np.abs(y)))


def slack(constraint, result, model=None) -> float:
    """The slack of `constraint` on one run (>= 0: met), in its unit: for a step
    envelope's bound (bound - metric), for a margin (margin - min), for signal bounds
    the smallest distance inside them over the window (negative: the largest
    excursion beyond)."""
    if constraint.kind == "step":
        return constraint.upper - step_metric(result, constraint.what, constraint.signal,
                                              constraint.reference)
    if constraint.kind == "margin":
        return margin_metric(model, constraint.what, constraint.signal) - constraint.lower
    if constraint.kind == "engagement":
        value = engagement_metric(result, constraint.what)
        if not math.isfinite(value):
            return -math.inf
        out = math.inf
        if constraint.upper is not None:
            out = min(out, constraint.upper - value)
        if constraint.lower is not None:
            out = min(out, value - constraint.lower)
        return out
    time = np.asarray(result.time, dtype=float)
    y = _values(result, constraint.signal)[window_rows(time, constraint.window)]
    if y.size == 0 or not np.all(np.isfinite(y)):
        return -math.inf
    out = math.inf
    if constraint.upper is not None:
        out = min(out, float(constraint.upper - np.max(y)))
    if constraint.lower is not None:
        out = min(out, float(np.min(y) - constraint.lower))
    return out
