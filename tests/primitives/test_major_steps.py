"""memory and merge (blocks acting at every major step) and the gain's ``multiply``:
matrices and Jacobians against numpy and by hand; merge behind enabled subsystems and
memory on the python and reference engines and on RK45; bad input. (Their runs on
every engine, compiled included, share the diagram of test_static_blocks.py.)"""

from __future__ import annotations

import textwrap
import warnings

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block
from beltsync.sim.run import simulate

from block_runs import load_text
from cli_run import run_cli


def test_gain_matrices_and_sizes():
    K = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    u3, u2 = np.array([1.0, -2.0, 0.5]), np.array([3.0, -1.0])
    matrix = make_block("gain", K=K)
    np.testing.assert_array_equal(matrix.output(0.0, [], u3), K @ u3)
    row = make_block("gain", K=K, multiply="row")
    np.testing.assert_array_equal(row.output(0.0, [], u2), u2 @ K)
    assert (row.n_inputs, row.n_outputs) == (2, 3)
    np.testing.assert_array_equal(row.type.linear_matrices(row.params)[3], K.T)
    element = make_block("gain", K=K, multiply="element")
    u6 = np.arange(6.0)
    np.testing.assert_array_equal(element.output(0.0, [], u6), K.ravel() * u6)
    scalar = make_block("gain", K=2.0, size=3, multiply="row")     # a number: K u
    np.testing.assert_array_equal(scalar.output(0.0, [], u3), 2.0 * u3)


def test_merge_and_memory_jacobians():
    merge = make_block("merge", inputs=3, size=2)
    x = merge.initial_state()
    x[0] = 2.0                                     # u2 chosen
    D = merge.jacobian(0.0, x, np.zeros(6))[3]
    assert D.tolist() == [[0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0]]
    memory = make_block("memory", size=2)
    assert not memory.jacobian(0.0, memory.initial_state(), [1.0, 2.0])[3].any()
    assert memory.feedthrough_pairs() == []


GATED = """
block: {name}
enable: {{}}
blocks:
  k: {{type: gain, K: {K}}}
inputs: {{u: [k.u]}}
outputs: {{y: k.y}}
"""

BEHIND_GATES = """
diagram: behind_gates
blocks:
  up: {type: integrator, initial: 1.0}      # 1 + t, a state for RK45 to integrate
  switch: {type: step, step_time: 0.45}
  first_on: {type: sum, signs: "+-"}
  one: {type: constant, value: 1.0}
  doubled: {type: doubler}
  tripled: {type: tripler}
  latest: {type: merge}
  remembered: {type: memory}
wires: [up.y -> remembered.u, one.y -> up.u, one.y -> first_on.u1, switch.y -> first_on.u2, first_on.y -> doubled.enable,
        switch.y -> tripled.enable, up.y -> doubled.u, up.y -> tripled.u,
        doubled.y -> latest.u1, tripled.y -> latest.u2]
solver: {method: ode4, step: 0.1, stop_time: 1.0}
log: {y: latest.y, remembered: remembered.y}
"""


@pytest.mark.parametrize("engine, solver", [("python", None), ("reference", None),
                                            ("python", "RK45")])
def test_merge_of_enabled_subsystems(tmp_path, engine, solver):
    for name, K in (("doubler", 2.0), ("tripler", -3.0)):
        (tmp_path / f"{name}.yaml").write_text(
            textwrap.dedent(GATED.format(name=name, K=K)).lstrip())
    model = load_text(tmp_path, BEHIND_GATES)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = simulate(model, engine=engine, **({"solver": solver} if solver else {}))
    t = result.time
    # major steps every 0.1 s see the enables at their start: `doubled` runs at 0 ..
    # 0.4 (2 (1 + t)), `tripled` from 0.5 (-3 (1 + t)); the one that ran is merged.
    # On RK45 the switch at 0.45 s is located and is a major step of its own: the log
    # (every 0.1 s) shows the same
    expected = np.where(t < 0.45, 2.0 * (1.0 + t), -3.0 * (1.0 + t))
    if solver:
        np.testing.assert_allclose(result.event_times, [0.45], rtol=0, atol=1e-11)
    # round-off; RK45 integrates constants and ramps exactly but for round-off
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-12)
    remembered = result["remembered"].ravel()
    assert remembered[0] == 0.0                     # initial over the first step
    if not solver:
        # fixed step: u at the previous step, 1 + (n - 1) h
        np.testing.assert_allclose(remembered[1:], 1.0 + t[:-1], rtol=0, atol=1e-12)
    else:
        # RK45: u at the major step before the latest (accepted steps and the located
        # switch, chosen by the solver): earlier than t, never going back
        assert np.all(remembered[1:] < 1.0 + t[1:]) and np.all(np.diff(remembered) >= 0)


def test_memory_on_a_variable_step_run_without_crossings(tmp_path):
    model = load_text(tmp_path, """
    diagram: remembered
    blocks:
      now: {type: clock}
      remembered: {type: memory, initial: -1.0}
    wires: [now.y -> remembered.u]
    solver: {method: RK45, step: 0.1, stop_time: 0.5}
    log: [remembered.y]
    """)
    result = simulate(model, engine="python")
    # without zero crossings the variable-step run's major steps are the grid's points
    # (every 0.1 s): the memory delays by one grid step, as on a fixed-step run
    np.testing.assert_allclose(result["remembered.y"].ravel(),
                               [-1.0, 0.0, 0.1, 0.2, 0.3, 0.4], rtol=0, atol=1e-12)


@pytest.mark.parametrize("params, message", [
    ({"type": "merge", "inputs": 1}, "a merge needs at least 2 inputs"),
    ({"type": "merge", "initial": [1.0, 2.0], "size": 3}, "gives 2 elements"),
    ({"type": "memory", "initial": [1.0, 2.0], "size": 3}, "gives 2 elements"),
    ({"type": "gain", "K": [1.0, 2.0]}, "needs a number or a matrix"),
    ({"type": "gain", "K": [[1.0, 2.0]], "multiply": "row", "size": 2},
     "differs from the 1 rows"),
    ({"type": "gain", "K": 1.0, "multiply": "kron"}, "is not one of element, matrix, row"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, params, message):
    with pytest.raises(ParameterError, match=message):
        make_block(params["type"], params={k: v for k, v in params.items() if k != "type"})
    fields = ", ".join(f"{k}: {v}" for k, v in params.items())
    path = tmp_path / "bad.yaml"
    path.write_text(f"diagram: bad\nblocks:\n  b: {{{fields}}}\n"
                    "solver: {method: ode4, step: 0.1, stop_time: 0.2}\n")
    status, out, err = run_cli("check", path)
    assert status == 2 and out == "" and err.count("\n") == 1, err
    assert message in err and f"{path}:3: blocks.b" in err
