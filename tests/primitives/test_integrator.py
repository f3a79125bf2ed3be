"""The integrator's limits, reset, external initial value and state output, on every
fixed-step engine against hand-stepped tables, and its linearization in a limit.

Hand-stepped with ode1 (forward Euler, x_{n+1} = x_n + h u_n), whose steps are exact
for a constant integrand: the tables below are the rules of
:mod:`beltsync.primitives.integrator` applied step by step (a reset or a limit acts
at the major step that sees it).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from beltsync.errors import BeltsyncError
from beltsync.primitives.base import make_block
from tests.primitives.block_runs import assert_engines_agree, load_text, run_engines

LIMITED = """
diagram: limited
blocks:
  one: {type: constant, value: 1}
  ramp: {type: integrator, upper: 0.35, lower: -1, state_output: true}
wires: [one.y -> ramp.u]
solver: {method: ode1, step: 0.1, stop_time: 0.6}
log: {y: ramp.y, saturated: ramp.saturated, state: ramp.state}
"""


def test_upper_limit_hand_stepped_on_every_engine(tmp_path):
    results = run_engines(load_text(tmp_path, LIMITED))
    # step n's start: x = 0.1 n until the major step at 0.4 sees 0.4 >= 0.35 and holds
    # the integral at 0.35 with mode +1 (u = 1 pushes on); between 0.3 and 0.4 the
    # output is clipped, at the steps' starts it is the table
    want_y = [0.0, 0.1, 0.2, 0.3, 0.35, 0.35, 0.35]
    want_saturated = [0, 0, 0, 0, 1, 1, 1]
    for result in results.values():
        # 1e-12: ode1's sums of 0.1 are exact to a few ulps
        np.testing.assert_allclose(result["y"], want_y, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(result["saturated"], want_saturated)
        np.testing.assert_array_equal(result["state"], result["y"])
    assert_engines_agree(results, atol=1e-12)


RESET = """
diagram: resettable
blocks:
  one: {type: constant, value: 2}
  edge: {type: step, step_time: 0.25, initial: -1, final: 1}
  x0: {type: constant, value: 5}
  acc: {type: integrator, reset: rising, initial_source: external}
wires: [one.y -> acc.u, edge.y -> acc.reset, x0.y -> acc.x0]
solver: {method: ode1, step: 0.1, stop_time: 0.5}
log: {y: acc.y}
"""


def test_rising_reset_and_external_initial_value_hand_stepped(tmp_path):
    results = run_engines(load_text(tmp_path, RESET))
    # y(0) = x0 = 5 (the first major step); +0.2 a step; the edge (-1 -> 1 at 0.25)
    # is seen by the major step at 0.3, which resets to 5; then +0.2 a step
    want = [5.0, 5.2, 5.4, 5.0, 5.2, 5.4]
    for result in results.values():
        np.testing.assert_allclose(result["y"], want, rtol=0, atol=1e-12)   # ulps
    assert_engines_agree(results, atol=1e-12)


@pytest.mark.parametrize("kind, last, now, seen", [
    ("rising", -1.0, 0.0, True), ("rising", 0.0, 1.0, True), ("rising", 1.0, 2.0, False),
    ("rising", 1.0, -1.0, False), ("falling", 0.0, -1.0, True),
    ("falling", 1.0, 0.0, True), ("falling", -1.0, 1.0, False),
    ("either", -1.0, 1.0, True), ("either", 1.0, -1.0, True), ("either", 2.0, 3.0, False),
    ("level", 1.0, 0.0, False), ("level", 0.0, 0.5, True),
])
def test_reset_edges(kind, last, now, seen):
    # one hold after a started hold with last_reset = last: reset to initial = 7?
    block = make_block("integrator", reset=kind, initial=7.0)
    # x = [x, offset, mode, last_reset, started]; integral 3 = x 3 - offset 0
    state = np.array([3.0, 0.0, 0.0, last, 1.0])
    held = block.hold(0.0, state, [0.0, now])
    integral = state[0] - held[0]
    assert integral == (7.0 if seen else 3.0)
    assert held[2] == now and held[3] == 1.0


def test_level_reset_holds_the_initial_value():
    block = make_block("integrator", reset="level", initial=1.0)
    state = np.array([4.0, 0.0, 0.0, 1.0, 1.0])
    assert block.update(0.0, state, [3.0, 1.0])[0] == 0.0      # held while reset != 0
    assert block.update(0.0, state, [3.0, 0.0])[0] == 3.0


def test_lower_limit_leaves_when_the_integrand_turns():
    block = make_block("integrator", lower=0.0)
    # at the limit pushing down: held (mode -1); u > 0: leaves (mode 0)
    state = np.array([-0.5, 0.0, 0.0, 1.0])          # integral -0.5 below the limit
    held = block.hold(0.0, state, [-1.0])
    assert state[0] - held[0] == 0.0 and held[1] == -1.0
    state = np.array([-0.5, held[0], held[1], 1.0])
    assert block.update(0.0, state, [-1.0])[0] == 0.0
    assert block.output(0.0, state, [-1.0]).tolist() == [0.0, -1.0]
    held = block.hold(0.0, state, [2.0])
    assert held[1] == 0.0


def test_plain_integrator_is_unchanged():
    block = make_block("integrator", initial=[1.0, 2.0])
    assert block.n_held == 0 and block.n_crossings == 0
    assert block.type.linear_matrices(block.params) is not None


def test_linearization_in_a_limit_has_zero_derivative():
    # python-control's forward differences about a state in the upper limit (mode +1):
    # dx/dt and y do not move with x or u; inside the limits the block is 1/s
    block = make_block("integrator", upper=1.0, lower=-1.0)
    system = block.system()
    at_limit = np.array([1.0, 0.0, 1.0, 1.0])         # x, offset, mode +1, started
    lin = ct.linearize(system, at_limit, [0.5])
    assert np.all(lin.A == 0) and np.all(lin.B == 0)
    # y (row 0) is constant; saturated (row 1) is the held mode itself, a state
    # whose derivative is zero
    assert np.all(lin.C[0] == 0) and np.all(lin.D == 0)
    inside = np.array([0.2, 0.0, 0.0, 1.0])
    lin = ct.linearize(system, inside, [0.5])
    # forward differences of eps = 1e-6 of linear functions: exact to ~1e-10
    assert lin.B[0, 0] == pytest.approx(1.0, abs=1e-9)
    assert lin.C[0, 0] == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("params, match", [
    ({"reset": "sideways"}, "'sideways' is not one of none, rising"),
    ({"upper": 0.0, "lower": 1.0}, "'lower' = 1.0 exceeds parameter 'upper'"),
    ({"upper": float("nan")}, "expected numbers or"),
    ({"initial_source": "port"}, "is not one of internal, external"),
])
def test_bad_parameters(params, match):
    with pytest.raises(BeltsyncError, match=match):
        make_block("integrator", **params)


LINEAR = """
diagram: lin
inputs: {r: [acc.u]}
outputs: {y: acc.y}
blocks:
  acc: {type: integrator, upper: 1, initial: INITIAL}
"""


@pytest.mark.parametrize("initial, integrating", [(0.5, True), (1.0, False)])
def test_diagram_linearization_takes_the_operating_points_mode(tmp_path, initial,
                                                                integrating):
    from beltsync.analysis.linearize import linearize_model
    model = load_text(tmp_path, LINEAR.replace("INITIAL", str(initial)))
    linear = linearize_model(model)
    x = linear.state_labels.index(next(s for s in linear.state_labels if s.endswith("_x")))
    # inside the limit: 1/s (dx/dt = r, y = x); started in the limit (mode +1): the
    # integrator is held, dx/dt = 0 and y = 1 whatever x and r (forward differences
    # of eps = 1e-6 on linear pieces: exact to ~1e-10)
    assert linear.B[x, 0] == pytest.approx(1.0 if integrating else 0.0, abs=1e-9)
    assert linear.C[0, x] == pytest.approx(1.0 if integrating else 0.0, abs=1e-9)
