"""Tests of beltsync.bench.first_run: the 20-block cascade of the first-run bench.

Independent check: the cascade's first loop is the DC motor loop of
diagrams/examples/dc_motor.yaml (the same blocks and values, nothing fed back from the
later loops), so its speed must be that example's, bit for bit (the solver's stage sums
are element by element, the same in either diagram); each later loop follows the
loop before it, so its speed lags behind.
"""

import numpy as np

from beltsync.bench.first_run import LOOPS, cascade_bdsim, cascade_first_run, cascade_yaml
from beltsync.diagram.resolve import load_model
from beltsync.resources import find_diagram
from beltsync.sim.layout import make_layout
from beltsync.sim.run import simulate


def test_the_cascade_has_twenty_blocks_and_its_first_loop_is_the_dc_motor(tmp_path):
    path = tmp_path / "motor_cascade.yaml"
    path.write_text(cascade_yaml())
    cascade = load_model(path)
    assert len(make_layout(cascade, 1e-3).flat.leaves) == 5 * LOOPS == 20
    run = simulate(cascade, engine="python", stop_time=0.3)
    motor = simulate(load_model(find_diagram("dc_motor")), engine="python", stop_time=0.3)
    np.testing.assert_array_equal(run.time, motor.time)
    np.testing.assert_array_equal(run["speed1"], motor["speed"])
    for k in range(2, LOOPS + 1):      # each loop follows the one before, from behind
        assert 0 < run[f"speed{k}"][-1] < run[f"speed{k - 1}"][-1]


def test_the_scripts_are_python(tmp_path):
    compile(cascade_bdsim(), "cascade_bdsim.py", "exec")
    text = cascade_first_run(str(tmp_path / "motor_cascade.yaml"))
    compile(text, "cascade_run.py", "exec")
    assert repr(str(tmp_path / "motor_cascade.yaml")) in text


def test_the_same_steps_script_is_bdsims_with_its_steps_held_to_1_ms():
    from beltsync.bench.startup import DC_MOTOR_BDSIM, DC_MOTOR_BDSIM_SAME_STEPS
    compile(DC_MOTOR_BDSIM_SAME_STEPS, "dc_bdsim_steps.py", "exec")
    assert DC_MOTOR_BDSIM_SAME_STEPS.count("max_step=1e-3") == 1
    assert DC_MOTOR_BDSIM_SAME_STEPS.replace(", max_step=1e-3", "") == DC_MOTOR_BDSIM
