"""zero_pole, discrete_zero_pole, discrete_filter and first_order_hold against
python-control, scipy.signal and a hand-computed extrapolation, in one diagram on every
engine (one compile)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from scipy import signal

from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block

from block_runs import assert_engines_agree, load_text, run_engines


def test_zero_pole_is_the_transfer_function_of_its_roots():
    block = make_block("zero_pole", zeros=[-2.0], poles=[[-1.0, 2.0], [-3.0, 0.0]],
                       gain=2.0)
    # 2 (s + 2) / ((s + 1 - 2j)(s + 1 + 2j)(s + 3)) = (2 s + 4) / (s^3 + 5 s^2 + 11 s + 15)
    np.testing.assert_allclose(block.params.den, [1.0, 5.0, 11.0, 15.0], atol=1e-14)
    np.testing.assert_allclose(block.params.num, [2.0, 4.0], atol=1e-14)
    truth = ct.zpk([-2.0], [-1 + 2j, -1 - 2j, -3.0], 2.0)
    ours = block.system()
    omega = np.array([0.1, 1.0, 7.0])
    # the same rational function: frequency responses agree to round-off
    np.testing.assert_allclose(ours(1j * omega).ravel(), truth(1j * omega).ravel(),
                               rtol=1e-12)


def test_improper_and_malformed_roots_are_refused():
    with pytest.raises(ParameterError, match="improper"):
        make_block("zero_pole", zeros=[1.0, 2.0], poles=[-1.0])
    with pytest.raises(ParameterError, match=r"rows \[re, im\]"):
        make_block("zero_pole", poles=[[1.0, 2.0, 3.0]])


def test_discrete_filter_refuses_a_zero_leading_coefficient():
    with pytest.raises(ParameterError, match="a0 must be non-zero"):
        make_block("discrete_filter", den=[0.0, 1.0], sample_time=0.1)


LINEAR = """
diagram: roots
blocks:
  step: {type: step, step_time: 0.0, final: 1.0}
  wave: {type: sine_wave, frequency: [2.0, 5.0], phase: [0.3, 0.0]}
  zp: {type: zero_pole, zeros: [-2.0], poles: [[-1.0, 2.0], [-3.0, 0.0]], gain: 2.0}
  dzp: {type: discrete_zero_pole, zeros: [0.5], poles: [[0.3, 0.4]], gain: 1.5,
        sample_time: 0.05}
  average: {type: discrete_filter, num: [0.25, 0.25, 0.25, 0.25], size: 2,
            sample_time: 0.05}
  iir: {type: discrete_filter, num: [0.5, 0.3], den: [1.0, -0.4, 0.1], size: 2,
        sample_time: 0.05}
  foh: {type: first_order_hold, size: 2, sample_time: 0.1}
wires:
  - step.y -> zp.u
  - step.y -> dzp.u
  - wave.y -> average.u
  - wave.y -> iir.u
  - wave.y -> foh.u
solver: {method: ode5, step: 0.01, stop_time: 1.5}
log: [zp.y, dzp.y, average.y, iir.y, foh.y]
"""


@pytest.fixture(scope="module")
def linear_runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("roots"), LINEAR))


def test_linear_blocks_agree_on_every_engine(linear_runs):
    # python-control integrates the same realisation with the same steps: 1e-9 is the
    # criterion of the fast path (block_runs.assert_engines_agree)
    assert_engines_agree(linear_runs)


def wave(t):
    return np.stack([np.sin(2.0 * t + 0.3), np.sin(5.0 * t)], axis=-1)


def test_zero_pole_step_response_is_python_controls(linear_runs):
    r = linear_runs["compiled"]
    truth = ct.step_response(ct.zpk([-2.0], [-1 + 2j, -1 - 2j, -3.0], 2.0), r.time)
    # ode5 at h = 0.01 s on poles of magnitude <= 3: global error of order
    # (3 h)^5 ~ 2e-8 relative, far below 1e-7
    np.testing.assert_allclose(r["zp.y"].ravel(), truth.outputs, rtol=0, atol=1e-7)


def test_discrete_zero_pole_is_python_controls_forced_response(linear_runs):
    r = linear_runs["compiled"]
    system = ct.zpk([0.5], [0.3 + 0.4j, 0.3 - 0.4j], 1.5, dt=0.05)
    k = np.arange(31)
    truth = ct.forced_response(system, k * 0.05, np.ones(k.size)).outputs
    held = truth[np.floor(r.time / 0.05 + 1e-9).astype(int)]    # y_k from t_k on
    # the same difference equation, one rounding order apart
    np.testing.assert_allclose(r["dzp.y"].ravel(), held, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name, num, den", [
    ("average", [0.25] * 4, [1.0]),
    ("iir", [0.5, 0.3], [1.0, -0.4, 0.1]),
])
def test_discrete_filter_is_scipys_lfilter(linear_runs, name, num, den):
    r = linear_runs["compiled"]
    k = np.arange(31)
    samples = wave(k * 0.05)
    truth = signal.lfilter(num, den, samples, axis=0)
    held = truth[np.floor(r.time / 0.05 + 1e-9).astype(int)]
    # the same transposed direct form II: round-off
    np.testing.assert_allclose(r[f"{name}.y"], held, rtol=0, atol=1e-12)


def test_first_order_hold_extrapolates_the_last_two_samples(linear_runs):
    r = linear_runs["compiled"]
    t = r.time
    k = np.floor(t / 0.1 + 1e-9).astype(int)
    now = wave(k * 0.1)
    before = np.where((k > 0)[:, None], wave((k - 1) * 0.1), 0.0)     # u_(-1) = 0
    fraction = ((t - k * 0.1) / 0.1)[:, None]
    # hand formula y = u_k + (u_k - u_(k-1)) (t - t_k) / Ts; 1e-12: t - t_k rounds
    np.testing.assert_allclose(r["foh.y"], now + (now - before) * fraction, rtol=0,
                               atol=1e-12)
