"""beltsync.analysis.response.step_outputs against python-control's step_response.

step_outputs runs python-control's own recursion (the exact discretization of
forced_response, the input linear between samples) for every input at once; the
independent side is ``control.step_response`` itself, one input at a time. The two
differ only in the round-off of a matrix product taken whole instead of column by
column, accumulated over the steps.
"""

from pathlib import Path

import control as ct
import numpy as np
import pytest

from beltsync.analysis.linearize import channel_system, linearize_model
from beltsync.analysis.response import metrics_timepts, step_outputs
from beltsync.diagram.resolve import load_model

LOOP = Path(__file__).resolve().parents[2] / "diagrams" / "joint_speed_loop.yaml"


def python_control(system, timepts):
    return np.asarray(ct.step_response(system, timepts).outputs).reshape(
        system.noutputs, system.ninputs, -1)


def test_the_joint_speed_loop_steps_as_python_control_steps_it():
    channels, _ = channel_system(linearize_model(load_model(LOOP)), "theta_dot", 2)
    timepts = metrics_timepts(channels, 0.2)
    ours, theirs = step_outputs(channels, timepts), python_control(channels, timepts)
    assert ours.shape == theirs.shape == (2, 2, timepts.size)
    # 20,001 steps of an 6-state recursion: measured 7.8e-16 apart (of a peak 1.14);
    # 1e-13 leaves a hundredfold margin and is still far below any printed digit
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-13)


@pytest.mark.parametrize("seed", range(6))
def test_random_stable_systems_step_as_python_control_steps_them(seed):
    """MIMO systems with feedthrough (python-control's own random stable systems),
    sizes from 1 to 6 states; one with no states (a pure gain)."""
    rng = np.random.default_rng(seed)
    states, outputs, inputs = int(rng.integers(1, 7)), int(rng.integers(1, 4)), int(
        rng.integers(1, 4))
    np.random.seed(seed)                        # ct.rss draws from numpy's global state
    system = ct.rss(states, outputs, inputs, strictly_proper=bool(seed % 2))
    timepts = np.linspace(0.0, 5.0, 3001)
    ours, theirs = step_outputs(system, timepts), python_control(system, timepts)
    scale = max(float(np.max(np.abs(theirs))), 1.0)
    # round-off accumulated over 3000 steps of a slow (near-axis) pole: measured up
    # to 2.6e-13 of the largest value; 1e-11 of it bounds that with margin
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-11 * scale)


def test_a_system_without_states_steps_to_its_feedthrough_at_once():
    gain = ct.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[2.0, -3.0]])
    timepts = np.linspace(0.0, 1.0, 11)
    ours = step_outputs(gain, timepts)
    np.testing.assert_array_equal(ours[0, 0], 2.0)
    np.testing.assert_array_equal(ours[0, 1], -3.0)


def test_a_step_starting_later_than_zero_is_the_same_response_shifted():
    system = ct.ss([[-2.0]], [[1.0]], [[1.0]], 0)
    timepts = np.linspace(1.0, 3.0, 201)
    response = step_outputs(system, timepts)[0, 0]
    elapsed = timepts - 1.0
    # exact discretization: the analytic (1 - e^-2t) / 2 to the round-off of 200
    # steps of the recursion, each at most a few 1e-16 of the final 0.5 (measured
    # 2.7e-15 in all): 5e-14 bounds 200 steps of 2.5e-16
    np.testing.assert_allclose(response, (1 - np.exp(-2 * elapsed)) / 2, rtol=0, atol=5e-14)
