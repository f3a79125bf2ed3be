"""The hand-fused kernels of the DC motor and mass-spring-damper examples
(beltsync.bench.fused_examples) against the generic compiled path on the diagrams:
the final state and the final, smallest and largest logged values agree.

The same formulas in the same order but a different loop (scalar code, the generic
path's gathers and block calls), so the two agree to round-off; 1e-9 relative (of
each quantity's scale) leaves room for a different summation order in a stage and
still shows a wrong formula, gain or noise sample (each moves results by 1e-3 or
more)."""

import numpy as np
import pytest

from beltsync.bench.fused_examples import run_example
from beltsync.diagram.resolve import load_model
from beltsync.resources import data_folder
from beltsync.sim.run import simulate

LOGGED = {"dc_motor": ("speed", "voltage", "command"),
          "mass_spring_damper": ("position", "measured", "force")}


@pytest.mark.parametrize("name", sorted(LOGGED))
def test_the_fused_example_is_the_diagram(name):
    model = load_model(data_folder("diagrams") / "examples" / f"{name}.yaml")
    generic = simulate(model, engine="compiled")
    x, summary = run_example(name, model)
    scale = np.maximum(np.abs(generic.final_state), 1.0)
    assert np.all(np.abs(x - generic.final_state) <= 1e-9 * scale)
    for j, label in enumerate(LOGGED[name]):
        values = generic[label]
        expected = np.array([values[-1], values.min(), values.max()])
        tolerance = 1e-9 * max(np.abs(values).max(), 1.0)
        assert np.all(np.abs(summary[:, j] - expected) <= tolerance), label
    assert np.ptp(generic[LOGGED[name][0]]) > 0.1        # the loop moves
