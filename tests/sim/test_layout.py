"""Tests of beltsync.sim.layout on a diagram small enough to lay out by hand.

TINY: a constant, a two-element integrator fed by it through a gain, a zero-order hold
of the integrator's first element (period 4 steps) and a diagram input ``r`` of two
elements summed with the integrator. Flat order is file order (depth first), so by hand:

- states: ``integ`` (2 continuous, initial [1, 2]) then ``hold`` (1 held, initial 0);
- signals: ``source.y`` (2), ``scale.y`` (2), ``integ.y`` (2), ``hold.y`` (1),
  ``total.y`` (2), then the input ``r`` (2): 11 in all;
- gathers: ``scale`` reads y[0:2], ``integ`` y[2:4], ``hold`` y[4], ``total`` y[4:6]
  then the input y[9:11].
"""

import pytest

from beltsync.diagram.resolve import load_model
from beltsync.errors import SimulationError
from beltsync.sim.layout import HeldBlock, make_layout

TINY = """\
diagram: tiny
inputs:
  r: [total.u2]
blocks:
  source: {{type: constant, value: [1, -1]}}
  scale: {{type: gain, K: 3, size: 2}}
  integ: {{type: integrator, initial: [1, 2], size: 2}}
  hold: {{type: zero_order_hold, sample_time: {sample_time}}}
  total: {{type: sum, signs: "++", size: 2}}
wires:
  - source.y -> scale.u
  - scale.y -> integ.u
  - integ.y[0] -> hold.u
  - integ.y -> total.u1
solver: {{method: ode4, step: 1.0e-3, stop_time: 0.01}}
log:
  held: hold.y
  second: integ.y[1]
"""


@pytest.fixture
def tiny(tmp_path):
    def make(sample_time="4.0e-3"):
        path = tmp_path / "tiny.yaml"
        path.write_text(TINY.format(sample_time=sample_time))
        return load_model(path)
    return make


def test_offsets_and_gathers_by_hand(tiny):
    layout = make_layout(tiny(), 1e-3)
    assert [leaf.path for leaf in layout.flat.leaves] == [
        "source", "scale", "integ", "hold", "total"]
    assert layout.x_offsets.tolist() == [0, 0, 0, 2, 3, 3]
    assert layout.n_continuous.tolist() == [0, 0, 2, 0, 0]
    assert layout.y_offsets.tolist() == [0, 2, 4, 6, 7, 9]
    assert layout.input_offsets == {"r": 9} and layout.n_signals == 11
    assert (layout.n_states, layout.n_inputs) == (3, 2)
    assert [g.tolist() for g in layout.gathers] == [[], [0, 1], [2, 3], [4], [4, 5, 9, 10]]
    assert layout.state_slice(2) == slice(0, 2) and layout.held_slice(3) == slice(2, 3)
    assert layout.continuous_slice(3) == slice(2, 2)
    assert layout.output_slice(4) == slice(7, 9)
    assert layout.initial_state().tolist() == [1.0, 2.0, 0.0]


def test_held_blocks_hits_and_logged_signals(tiny):
    layout = make_layout(tiny(), 1e-3)
    assert layout.held == [HeldBlock(leaf=3, period_steps=4)]
    assert [n for n in range(13) if layout.hits(n)] == [0, 4, 8, 12]
    # `second` is integ.y[1]: element 1 of the signals at offset 4
    assert {label: (index.tolist(), size) for label, (index, size) in layout.log.items()} \
        == {"held": ([6], 1), "second": ([5], 1)}
    model = tiny()
    assert layout.signal_index(model.log["second"]).tolist() == [5]


def test_the_period_in_steps_follows_the_step(tiny):
    assert make_layout(tiny(), 2e-3).held == [HeldBlock(3, 2)]
    assert make_layout(tiny(), 4e-3).held == [HeldBlock(3, 1)]


@pytest.mark.parametrize("step", [3e-3, 8e-3])
def test_a_sample_time_that_is_not_whole_steps_is_refused(tiny, step):
    # 4 ms in steps of 3 ms is 1.33 steps; in steps of 8 ms, half a step
    with pytest.raises(SimulationError, match="'hold'.*not a whole number of steps"):
        make_layout(tiny(), step)
