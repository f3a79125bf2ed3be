"""Tests of the discrete-time blocks against python-control, scipy and hand-computed
sequences, block by block and in a multi-rate diagram on every engine."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy import signal

from beltsync.errors import DiagramError, ParameterError
from beltsync.primitives import make_block

from block_runs import assert_engines_agree, load_text, run_engines

# ~30-100 recursions of numbers of order 1, in another order of operations than
# python-control's and scipy's: round-off stays below 1e-12
RECURSION_TOL = 1e-12


def drive(block, inputs, sample_time, offset=0.0):
    """Outputs y_k of `block` at its hits ``t_k = offset + k sample_time`` for the
    input rows `inputs` (u_k), the simulator's way: hold, then output."""
    x = block.initial_state()
    out = []
    for k, u in enumerate(np.atleast_2d(np.asarray(inputs, float).T).T):
        t = offset + k * sample_time
        x = x.copy()
        x[block.n_continuous:] = block.hold(t, x, u)
        out.append(block.output(t, x, u))
    return np.array(out)


def control_response(system, inputs, X0=0.0):
    """python-control's response of a discrete `system` to the samples `inputs`."""
    n = len(inputs)
    response = ct.forced_response(system, T=np.arange(n) * system.dt,
                                  U=np.asarray(inputs, float).T, X0=X0)
    return np.atleast_2d(response.outputs).T


RNG = np.random.default_rng(3)
SEQUENCE = RNG.uniform(-1.0, 1.0, 40)


# -- unit delay ------------------------------------------------------------------------
def test_unit_delay_by_hand():
    block = make_block("unit_delay", initial=[5.0, -1.0], sample_time=0.1)
    y = drive(block, [[1.0, 10.0], [2.0, 20.0], [3.0, 30.0]], 0.1)
    assert y.tolist() == [[5.0, -1.0], [1.0, 10.0], [2.0, 20.0]]


def test_a_sample_time_pair_is_the_offset_parameter():
    # [Ts, offset] as Simulink writes it, or the offset parameter: the same hits
    pair = make_block("unit_delay", sample_time=[0.2, 0.1])
    separate = make_block("unit_delay", sample_time=0.2, offset=0.1)
    for block in (pair, separate):
        assert (block.sample_period, block.sample_offset) == (0.2, 0.1)
    # -1 (inherited) and inf (constant) are kept as written: the layout resolves them
    assert make_block("unit_delay", sample_time=-1).sample_period == -1.0
    assert make_block("unit_delay", sample_time=float("inf")).sample_period == float("inf")


@pytest.mark.parametrize("value, match", [
    (0.0, "positive number Ts"), (-0.5, "positive number Ts"), ([0.1, 0.1], r"\[0, 0\.1\)"),
    ([0.1, -0.01], r"\[0, 0\.1\)"), ([0.1, 0.02, 0.0], "pair"), ([-1, 0.0], "positive"),
])
def test_bad_sample_times_are_refused(value, match):
    with pytest.raises(ParameterError, match=match):
        make_block("unit_delay", sample_time=value)


def test_an_offset_given_twice_and_a_period_the_equations_need_are_refused():
    with pytest.raises(ParameterError, match="give it once"):
        make_block("unit_delay", sample_time=[0.2, 0.1], offset=0.1)
    with pytest.raises(ParameterError, match="offset"):
        make_block("unit_delay", sample_time=0.2, offset=0.3)
    for kind in ("discrete_integrator", "discrete_pid", "backward_difference"):
        with pytest.raises(ParameterError, match="positive period of its own"):
            make_block(kind, sample_time=-1)


# -- discrete transfer function --------------------------------------------------------
@pytest.mark.parametrize("num, den", [([0.5, 0.2], [1.0, -0.9, 0.2]),
                                      ([2.0, -1.0, 0.5, 0.1], [4.0, 1.0]),
                                      ([3.0], [2.0])])
def test_discrete_transfer_function_is_lfilter_and_control(num, den):
    block = make_block("discrete_transfer_function", num=num, den=den, sample_time=0.01)
    y = drive(block, SEQUENCE, 0.01)[:, 0]
    np.testing.assert_allclose(y, signal.lfilter(num, den, SEQUENCE), rtol=0,
                               atol=RECURSION_TOL)
    # ascending powers of z^-1, padded to one length, are descending powers of z
    n = max(len(num), len(den))
    b, a = np.zeros(n), np.zeros(n)
    b[:len(num)], a[:len(den)] = num, den
    expected = control_response(ct.tf(b, a, 0.01), SEQUENCE)[:, 0]
    np.testing.assert_allclose(y, expected, rtol=0, atol=RECURSION_TOL)


def test_fir_filter_by_hand():
    block = make_block("discrete_transfer_function", num=[1.0, 2.0, 3.0], den=[2.0],
                       sample_time=1.0)
    # y_k = (u_k + 2 u_(k-1) + 3 u_(k-2)) / 2
    assert drive(block, [1.0, 0.0, 0.0, 4.0], 1.0)[:, 0].tolist() == [0.5, 1.0, 1.5, 2.0]


def test_discrete_transfer_function_refuses_a_zero_leading_denominator():
    with pytest.raises(ParameterError, match="'den'"):
        make_block("discrete_transfer_function", den=[0.0, 1.0], sample_time=1.0)


# -- discrete state space --------------------------------------------------------------
A = [[0.9, 0.1], [-0.2, 0.7]]
B = [[1.0, 0.0], [0.5, 1.0]]
C = [[1.0, -1.0], [0.0, 2.0], [1.0, 1.0]]
D = [[0.0, 0.5], [0.0, 0.0], [1.0, 0.0]]


def test_discrete_state_space_is_control():
    x0 = [0.3, -0.2]
    block = make_block("discrete_state_space", A=A, B=B, C=C, D=D, initial=x0,
                       sample_time=0.05)
    inputs = RNG.uniform(-1, 1, (30, 2))
    y = drive(block, inputs, 0.05)
    expected = control_response(ct.ss(A, B, C, D, 0.05), inputs, X0=x0)
    np.testing.assert_allclose(y, expected, rtol=0, atol=RECURSION_TOL)
    # before the first hit: C x0
    before = block.output(0.0, block.initial_state(), [0.0, 0.0])
    np.testing.assert_allclose(before, np.array(C) @ x0, rtol=0, atol=1e-15)


def test_discrete_state_space_checks_shapes():
    with pytest.raises(ParameterError, match="'C'"):
        make_block("discrete_state_space", A=A, B=B, C=[[1.0]], sample_time=1.0)


# -- discrete integrator ---------------------------------------------------------------
C2D = {"forward_euler": "euler", "backward_euler": "backward_diff",
       "trapezoidal": "tustin"}


@pytest.mark.parametrize("method", list(C2D))
def test_discrete_integrator_is_c2d(method):
    Ts, K = 0.02, 3.0
    block = make_block("discrete_integrator", K=K, method=method, initial=0.7,
                       sample_time=Ts)
    y = drive(block, SEQUENCE, Ts)[:, 0]
    expected = control_response(ct.c2d(ct.tf([K], [1.0, 0.0]), Ts, method=C2D[method]),
                                SEQUENCE)[:, 0] + 0.7
    np.testing.assert_allclose(y, expected, rtol=0, atol=RECURSION_TOL)


# -- discrete PID ----------------------------------------------------------------------
@pytest.mark.parametrize("method", list(C2D))
def test_discrete_pid_is_c2d_of_the_continuous_pid(method):
    Ts, kp, ki, kd, tf = 0.01, 2.0, 5.0, 0.3, 0.02
    block = make_block("discrete_pid", kp=kp, ki=ki, kd=kd, tf=tf, method=method,
                       sample_time=Ts)
    y = drive(block, SEQUENCE, Ts)[:, 0]
    s = ct.tf("s")
    continuous = kp + ki / s + kd * s / (tf * s + 1)
    expected = control_response(ct.c2d(continuous, Ts, method=C2D[method]), SEQUENCE)
    # c2d realises the sum as one polynomial fraction: its recursion carries round-off
    # of the 3rd-order polynomial products, ~1e-11 here
    np.testing.assert_allclose(y, expected[:, 0], rtol=0, atol=1e-10)


def test_clamping_stops_the_integral_while_saturated():
    # kp = 0, ki = 1, Ts = 1, backward Euler: i_k = i_(k-1) + e_k, y = clip(i, -2, 2)
    common = dict(kp=0.0, ki=1.0, method="backward_euler", limit_output=True,
                  lower=-2.0, upper=2.0, sample_time=1.0)
    e = [1.0, 1.0, 1.0, 1.0, -1.0, -1.0]
    plain = make_block("discrete_pid", **common)
    # without anti-windup the integral winds up to 4 and needs two hits to come back
    # inside: i = 1, 2, 3, 4, 3, 2
    assert drive(plain, e, 1.0)[:, 0].tolist() == [1.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    clamped = make_block("discrete_pid", anti_windup="clamping", **common)
    # clamped: i = 1, 2, 2 (3 would push v = 3 further above 2), 2, then 1, 0
    assert drive(clamped, e, 1.0)[:, 0].tolist() == [1.0, 2.0, 2.0, 2.0, 1.0, 0.0]


def test_back_calculation_bleeds_the_excess_off_the_integral():
    # kp = 0, ki = 1, kb = 0.5, Ts = 1, backward Euler, upper 2:
    # i_k = i_(k-1) + e_k + 0.5 (y_(k-1) - v_(k-1)), v = i, y = min(v, 2)
    block = make_block("discrete_pid", kp=0.0, ki=1.0, kb=0.5, method="backward_euler",
                       limit_output=True, lower=-2.0, upper=2.0,
                       anti_windup="back_calculation", sample_time=1.0)
    # i: 1, 2, 3 (excess -1), 3.5 (= 3 + 1 - 0.5, excess -1.5), 2.75 (= 3.5 + 0 -
    # 0.75, excess -0.75), 2.375
    x = block.initial_state()
    integrals = []
    for k, e in enumerate([1.0, 1.0, 1.0, 1.0, 0.0, 0.0]):
        x = block.hold(float(k), x, [e])
        integrals.append(x[0])
    assert integrals == [1.0, 2.0, 3.0, 3.5, 2.75, 2.375]


@pytest.mark.parametrize("params, field", [
    ({"kd": 1.0, "tf": 0.004, "sample_time": 0.01}, "'tf'"),
    ({"anti_windup": "clamping", "sample_time": 0.01}, "'anti_windup'"),
    ({"limit_output": True, "lower": 1.0, "upper": 0.0, "sample_time": 0.01}, "'lower'"),
    ({"sample_time": 0.01, "offset": 0.01}, "'offset'"),
    ({"sample_time": [0.01, 0.02]}, "'sample_time'"),
])
def test_discrete_pid_refuses_bad_parameters(params, field):
    with pytest.raises(ParameterError, match=field):
        make_block("discrete_pid", **params)


# -- in a diagram: several rates, every engine -----------------------------------------
STEP = 1e-3
MULTI_RATE = f"""
diagram: multi_rate
blocks:
  ramp: {{type: ramp, slope: 1}}
  delay: {{type: unit_delay, sample_time: {2 * STEP}, initial: -1}}
  integral: {{type: discrete_integrator, sample_time: {5 * STEP}, offset: {2 * STEP},
              method: backward_euler}}
  filter: {{type: discrete_transfer_function, num: [0.5, 0.2], den: [1, -0.9, 0.2],
            sample_time: {3 * STEP}}}
  ss: {{type: discrete_state_space, A: [[0.9, 0.1], [-0.2, 0.7]], B: [[1], [0.5]],
        C: [[1, -1]], D: 0.5, sample_time: {4 * STEP}, offset: {STEP}}}
  pid: {{type: discrete_pid, kp: 2, ki: 5, kd: 0.3, tf: 0.02, method: trapezoidal,
         sample_time: {2 * STEP}}}
wires:
  - ramp.y -> delay.u
  - ramp.y -> integral.u
  - ramp.y -> filter.u
  - ramp.y -> ss.u
  - ramp.y -> pid.u
solver: {{method: ode4, step: {STEP}, stop_time: 0.05}}
log: [delay.y, integral.y, filter.y, ss.y, pid.y]
"""


def on_grid(times, samples, sample_time, offset=0.0, before=0.0):
    """A sequence `samples` (y_k at the hits ``offset + k sample_time``) at `times`:
    held from each hit to the next, `before` before the first."""
    index = np.floor((times - offset) / sample_time + 1e-9).astype(int)
    return np.where(index >= 0, np.asarray(samples)[np.maximum(index, 0)], before)


def hit_times(sample_time, offset, stop):
    return offset + sample_time * np.arange(int(stop / sample_time) + 2)


@pytest.fixture(scope="module")
def multi_rate(tmp_path_factory):
    model = load_text(tmp_path_factory.mktemp("discrete"), MULTI_RATE)
    return model, run_engines(model)


def test_multi_rate_diagram_engines_agree(multi_rate):
    assert_engines_agree(multi_rate[1])


def test_multi_rate_diagram_holds_each_block_at_its_own_hits(multi_rate):
    _, results = multi_rate
    result = results["compiled"]
    t = result.time
    # unit delay, every 2 steps: y = u(t_(k-1)) = 2 h (k - 1) on [2 h k, 2 h (k + 1))
    k = np.floor(t / (2 * STEP) + 1e-9)
    np.testing.assert_allclose(result["delay.y"], np.where(k >= 1, 2 * STEP * (k - 1), -1.0),
                               rtol=0, atol=1e-15)
    # the others from python-control and scipy on the ramp's samples u_k = t_k (each
    # block's parameters as written in MULTI_RATE); the simulator's t = n h rounds
    # differently from offset + k Ts by ~1e-16, carried through ~50 recursions
    stop = t[-1]
    tk = hit_times(5 * STEP, 2 * STEP, stop)                       # integral
    integral = control_response(ct.c2d(ct.tf([1.0], [1.0, 0.0]), 5 * STEP,
                                       method="backward_diff"), tk)[:, 0]
    tk = hit_times(3 * STEP, 0.0, stop)                            # filter
    filtered = signal.lfilter([0.5, 0.2], [1.0, -0.9, 0.2], tk)
    tk = hit_times(4 * STEP, STEP, stop)                           # ss
    ss = ct.ss([[0.9, 0.1], [-0.2, 0.7]], [[1.0], [0.5]], [[1.0, -1.0]], 0.5, 4 * STEP)
    state_space = control_response(ss, tk)[:, 0]
    tk = hit_times(2 * STEP, 0.0, stop)                            # pid
    s = ct.tf("s")
    pid = control_response(ct.c2d(2 + 5 / s + 0.3 * s / (0.02 * s + 1), 2 * STEP,
                                  method="tustin"), tk)[:, 0]
    for label, samples, ts, offset in [("integral.y", integral, 5 * STEP, 2 * STEP),
                                       ("filter.y", filtered, 3 * STEP, 0.0),
                                       ("ss.y", state_space, 4 * STEP, STEP),
                                       ("pid.y", pid, 2 * STEP, 0.0)]:
        np.testing.assert_allclose(result[label], on_grid(t, samples, ts, offset),
                                   rtol=0, atol=1e-12, err_msg=label)


def test_an_offset_that_is_not_whole_steps_is_refused_at_load(tmp_path):
    # offset 0.5 ms, half a step: the loader names the offset (line 10 of MULTI_RATE
    # as written, the second line of the ss block)
    text = MULTI_RATE.replace(f"offset: {STEP}", f"offset: {STEP / 2}")
    with pytest.raises(DiagramError, match=r"d\.yaml:10: blocks\.ss\.offset: offset "
                                           r"0\.0005 s is not a whole number of solver "
                                           r"steps of 0\.001 s"):
        load_text(tmp_path, text)
