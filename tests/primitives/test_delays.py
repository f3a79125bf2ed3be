"""transport_delay and variable_transport_delay against the analytic delayed response
(exact on the grid for a delay of whole steps, interpolated otherwise), the Pade
linearization against control.pade, and the bad delays refused in one line."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from beltsync.api import load
from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block

from block_runs import assert_engines_agree, load_text, run_engines
from cli_run import run_cli

DELAYS = """
diagram: delays
blocks:
  wave: {type: sine_wave, frequency: [2.0, 5.0]}
  whole: {type: transport_delay, delay: 0.05, initial_output: [0.5, -0.5], sample_time: 0.01}
  part: {type: transport_delay, delay: 0.053, size: 2, sample_time: 0.01}
  when: {type: ramp, slope: 0.1, initial: 0.02}
  varying: {type: variable_transport_delay, max_delay: 0.3, sample_time: 0.01}
  first: {type: selector, indices: [0], input_size: 2}
wires:
  - wave.y -> whole.u
  - wave.y -> part.u
  - wave.y -> first.u
  - first.y -> varying.u
  - when.y -> varying.delay
solver: {method: ode4, step: 0.01, stop_time: 1.0}
log: [whole.y, part.y, varying.y, when.y]
"""


@pytest.fixture(scope="module")
def delay_runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("delays"), DELAYS))


def test_delays_agree_on_every_engine(delay_runs):
    assert_engines_agree(delay_runs, atol=1e-12)


def wave(t):
    return np.stack([np.sin(2.0 * t), np.sin(5.0 * t)], axis=-1)


def test_a_delay_of_whole_steps_is_exact_on_the_grid(delay_runs):
    r = delay_runs["compiled"]
    t = r.time
    truth = np.where((t >= 0.05)[:, None], wave(t - 0.05), [0.5, -0.5])
    # each logged value is a buffered sample of the analytic sine: round-off only
    np.testing.assert_allclose(r["whole.y"], truth, rtol=0, atol=1e-15)


def test_a_delay_between_steps_is_interpolated(delay_runs):
    r = delay_runs["compiled"]
    t = r.time
    truth = np.where((t >= 0.053)[:, None], wave(t - 0.053), 0.0)
    # linear interpolation between samples 0.01 s apart: error <= h^2 / 8 max|u''|
    # = 1e-4 / 8 * 25 = 3.2e-4 for the faster element
    np.testing.assert_allclose(r["part.y"], truth, rtol=0, atol=3.2e-4)


def test_a_variable_delay_follows_its_input(delay_runs):
    r = delay_runs["compiled"]
    t = r.time
    d = 0.02 + 0.1 * t
    truth = np.where(t - d >= 0, np.sin(2.0 * (t - d)), 0.0)
    # interpolation as above: h^2 / 8 * 4 = 5e-5
    np.testing.assert_allclose(r["varying.y"].ravel(), truth, rtol=0, atol=5e-5)


def test_the_linearization_is_the_pade_approximation(tmp_path):
    path = tmp_path / "lin.yaml"
    path.write_text("""\
diagram: lin
blocks:
  delay: {type: transport_delay, delay: 0.2, pade_order: 3, sample_time: 0.01}
inputs:
  u: delay.u
outputs:
  y: delay.y
""")
    linear = load(str(path)).linearize()
    num, den = ct.pade(0.2, 3)
    omega = np.array([0.5, 5.0, 20.0])
    np.testing.assert_allclose(linear(1j * omega).ravel(), ct.tf(num, den)(1j * omega),
                               rtol=1e-10)


@pytest.mark.parametrize("params, message", [
    ({"delay": -0.1}, "must be non-negative"),
    ({"delay": 0.005}, "is shorter than the sample time"),
    ({"delay": 20.0, "buffer_limit": 1000}, "needs a buffer of 2002 samples"),
    ({"delay": 0.1, "pade_order": 12}, "at most 10"),
])
def test_bad_delays_are_refused(params, message):
    with pytest.raises(ParameterError, match=message):
        make_block("transport_delay", params={"sample_time": 0.01, **params})


@pytest.mark.parametrize("delay, expected", [
    ("-0.1", "parameter 'delay' must be non-negative"),
    ("1000.0", "needs a buffer of 100002 samples"),
])
def test_a_bad_delay_is_one_line_exit_2(tmp_path, delay, expected):
    path = tmp_path / "bad.yaml"
    path.write_text("diagram: bad\nblocks:\n  src: {type: step}\n"
                    f"  late: {{type: transport_delay, delay: {delay}, sample_time: 0.01}}\n"
                    "wires:\n  - src.y -> late.u\n"
                    "solver: {method: ode4, step: 0.01, stop_time: 0.1}\nlog: [late.y]\n")
    status, out, err = run_cli("simulate", path, "--out", tmp_path / "out")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert expected in err and f"{path}:4: blocks.late.delay" in err
    assert not (tmp_path / "out").exists()
