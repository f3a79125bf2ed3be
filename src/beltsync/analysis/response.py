"""Poles, step metrics and bandwidths of a linear system, each defined or said why not.

``control.step_info`` reads rise and settling times off the samples of a response that
must reach its final value; a response that does not (too slow for the stop time, an
unstable channel, no finite DC gain) has no such metric. Every metric here is a number
or ``None``, and each ``None`` comes with its reason (``undefined``), so that a caller
prints or stores it instead of failing inside python-control.
"""

from __future__ import annotations

import math
import warnings

import control as ct
import numpy as np

__all__ = ["pole_table", "metrics_timepts", "step_outputs", "step_metrics",
           "channel_bandwidths", "ZERO_DC_REASON"]

#: Why a channel with no DC gain (an off-diagonal channel of a decoupled loop) has no
#: rise, settling or overshoot.
ZERO_DC_REASON = "the DC gain is zero: there is no final value to rise or settle to"

# A channel whose DC gain is below this fraction of the largest one has no steady
# state to rise to: step_info's rise, settling and overshoot are undefined there.
_ZERO_DC_RTOL = 1e-6
# A pole whose real part exceeds this (1/s) makes a channel unstable: its response has
# no final value. Round-off of the linearization's eigenvalues is orders smaller.
_UNSTABLE_REAL = 1e-9
# The bands of the metrics (python-control's defaults): rise from 10 % to 90 % of the
# final value, settled within 2 % of it.
_RISE_TOP = 0.9
_SETTLING_BAND = 0.02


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
    # a subnormal stop_time makes dt underflow to zero (then the 20000 samples), a
    # huge one the ratio overflow to inf (then the cap)
    ratio = stop_time / dt if dt > 0 else 20000.0
    n = int(min(max(math.ceil(min(ratio, 400000.0)), 2000), 400000)) + 1
    return np.linspace(0.0, stop_time, n)


def step_outputs(system: ct.StateSpace, timepts: np.ndarray) -> np.ndarray:
    """Unit step responses from rest of each input in turn:
    ``control.step_response(system, timepts).outputs``, every input in one recursion.

    python-control's ``forced_response`` steps a continuous system from one of the
    equally spaced `timepts` to the next exactly, the input linear in between (the
    exponential of the block matrix ``[[A dt, B dt, 0], [0, 0, I], [0, 0, 0]]``), one
    input at a time with a Python loop over the time points. A step holds the input at
    1 on every sample, so here the states of all the inputs' responses are one matrix
    and each time point one matrix product: the same recursion, up to the round-off of
    a matrix product taken as a whole instead of column by column
    (tests/analysis/test_response.py compares the two). A discrete-time system is
    handed to python-control.

    Parameters
    ----------
    system : control.StateSpace
        Continuous (``dt = 0``).
    timepts : ndarray, shape (n,)
        Equally spaced times (s); the step is on at ``timepts[0]``.

    Returns
    -------
    ndarray, shape (n_outputs, n_inputs, n)
    """
    from scipy.linalg import expm
    timepts = np.asarray(timepts, dtype=float)
    if system.dt != 0:
        return np.asarray(ct.step_response(system, timepts).outputs).reshape(
            system.noutputs, system.ninputs, -1)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C,
                                                        system.D))
    n_states, n_inputs = B.shape
    n = timepts.size
    dt = (timepts[-1] - timepts[0]) / (n - 1)
    block = np.zeros((n_states + 2 * n_inputs, n_states + 2 * n_inputs))
    block[:n_states, :n_states] = A * dt
    block[:n_states, n_states:n_states + n_inputs] = B * dt
    block[n_states:n_states + n_inputs, n_states + n_inputs:] = np.identity(n_inputs)
    exponential = expm(block)
    Ad = exponential[:n_states, :n_states]
    Bd1 = exponential[:n_states, n_states + n_inputs:]
    Bd0 = exponential[:n_states, n_states:n_states + n_inputs] - Bd1
    states = np.zeros((n, n_states, n_inputs))
    for i in range(1, n):            # x_i = Ad x_(i-1) + Bd0 u_(i-1) + Bd1 u_i, u = 1
        states[i] = Ad @ states[i - 1] + Bd0 + Bd1
    outputs = np.einsum("ok,nki->oin", C, states) + D[:, :, None]
    return outputs


def _finite(value):
    value = float(value)
    return value if math.isfinite(value) else None


def _undefined_reasons(y: np.ndarray, timepts: np.ndarray, final: float, scale: float,
                       unstable: float | None) -> dict:
    """Why rise, settling and overshoot of one response are undefined (empty: all are
    defined). `final` is the DC gain, `scale` the largest one of all channels,
    `unstable` the real part (1/s) of an unstable pole of the system, or None."""
    metrics = ("rise_time", "settling_time", "overshoot")
    if unstable is not None:
        return dict.fromkeys(metrics, f"the loop is unstable (a pole at real part "
                                      f"{unstable:.4g} 1/s): the response has no final "
                                      "value")
    if not math.isfinite(final):
        return dict.fromkeys(metrics, "the DC gain is not finite: the response has no "
                                      "final value")
    if abs(final) <= _ZERO_DC_RTOL * scale:
        return dict.fromkeys(metrics, ZERO_DC_REASON)
    if not np.all(np.isfinite(y)):
        return dict.fromkeys(metrics, "the response is not finite")
    stop = float(timepts[-1])
    out = {}
    if not np.any(y / final >= _RISE_TOP):
        out["rise_time"] = (f"the response does not reach {_RISE_TOP:.0%} of its final "
                            f"value within the stop time ({stop:g} s)")
    if abs(y[-1] - final) > _SETTLING_BAND * abs(final):
        unsettled = (f"the response is not within {_SETTLING_BAND:.0%} of its final value "
                     f"at the stop time ({stop:g} s)")
        out["settling_time"] = unsettled
        out["overshoot"] = unsettled + ": its peak so far need not be its overshoot"
    return out


def step_metrics(channels: ct.StateSpace, timepts: np.ndarray,
                 response: np.ndarray | None = None) -> list[list[dict]]:
    """Step metrics of every channel, ``[output][input]``, from ``control.step_info``.

    Rise time is 10-90 %, settling time to within 2 % of the final value (DC gain),
    overshoot in percent of it. A metric is None, with its reason in ``undefined``,
    where the response has no final value to reach (an unstable loop, no finite or a
    zero DC gain, as on an off-diagonal channel of a decoupled loop) or does not reach
    it within `timepts` (rise: 90 % never reached; settling and overshoot: not within
    2 % at the end).

    Parameters
    ----------
    channels : control.StateSpace
        From :func:`beltsync.analysis.linearize.channel_system`.
    timepts : ndarray, shape (n,)
        Time points (s), from 0.
    response : ndarray, shape (n_outputs, n_inputs, n), optional
        ``step_response(channels, timepts).outputs`` if already computed.

    Returns
    -------
    list of list of dict
        ``rise_time``, ``settling_time``, ``peak_time`` (s), ``overshoot`` (%),
        ``peak`` (largest |y|, output units per input unit), ``steady_state`` (the DC
        gain, None if not finite), ``undefined`` (metric name -> why it is None).
    """
    with warnings.catch_warnings():     # a singular A (a pole at zero): inf, said below
        warnings.simplefilter("ignore")
        dc = np.atleast_2d(np.asarray(ct.dcgain(channels), dtype=float))
    finite_dc = np.abs(dc[np.isfinite(dc)])
    scale = float(np.max(finite_dc)) if finite_dc.size else 0.0
    poles = channels.poles()
    unstable = (float(np.max(poles.real)) if poles.size
                and np.max(poles.real) > _UNSTABLE_REAL else None)
    if response is None:
        response = step_outputs(channels, timepts)
    y = np.asarray(response).reshape(channels.noutputs, channels.ninputs, -1)
    rows = []
    for i in range(channels.noutputs):
        row = []
        for j in range(channels.ninputs):
            magnitude = np.abs(y[i, j])
            k = int(np.nanargmax(magnitude)) if np.any(np.isfinite(magnitude)) else 0
            entry = {"input": channels.input_labels[j], "output": channels.output_labels[i],
                     "steady_state": _finite(dc[i, j]), "peak": _finite(magnitude[k]),
                     "peak_time": float(timepts[k]), "rise_time": None,
                     "settling_time": None, "overshoot": None}
            undefined = _undefined_reasons(y[i, j], timepts, float(dc[i, j]), scale,
                                           unstable)
            if len(undefined) < 3:
                # the response already computed, with the DC gain as final value:
                # what step_info(channels[i, j], timepts) computes, without a re-run
                info = ct.step_info(y[i, j], timepts, final_output=dc[i, j])
                values = {"rise_time": info["RiseTime"],
                          "settling_time": info["SettlingTime"],
                          "overshoot": info["Overshoot"]}
                for name, value in values.items():
                    if name not in undefined:
                        entry[name] = _finite(value)
                entry.update(peak=float(info["Peak"]), peak_time=float(info["PeakTime"]))
            entry["undefined"] = undefined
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


