"""memory and merge (blocks acting at every major step) and the gain's ``multiply``,
against hand-stepped tables and numpy, in one diagram on every engine (one compile);
merge behind enabled subsystems on the python and reference engines; bad input."""

from __future__ import annotations

import textwrap
import warnings

import numpy as np
import pytest

from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block
from beltsync.sim.run import simulate

from block_runs import assert_engines_agree, load_text, run_engines
from cli_run import run_cli

H = 0.1         # the solver step of the diagrams below (s)
STEPS = 12      # stop_time / H: enough hits of both sample times to see them alternate

STEPPED = """
diagram: stepped
blocks:
  now: {type: clock}
  one: {type: constant, value: 1.0}
  remembered: {type: memory, initial: -1.0}
  integral: {type: integrator}
  loop: {type: sum, signs: "++"}
  half: {type: gain, K: 0.5}
  delayed: {type: memory, initial: 4.0}
  up: {type: ramp, slope: 1.0, initial: 1.0}
  down: {type: ramp, slope: -1.0, initial: -1.0}
  even: {type: zero_order_hold, sample_time: 0.2}
  odd: {type: zero_order_hold, sample_time: [0.2, 0.1]}
  latest: {type: merge}
  pair: {type: mux, sizes: [1, 1]}
  row: {type: gain, K: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], multiply: row}
  each: {type: gain, K: [2.0, -3.0], multiply: element}
wires:
  - now.y -> remembered.u
  - remembered.y -> integral.u
  - one.y -> loop.u1
  - half.y -> loop.u2
  - loop.y -> delayed.u
  - delayed.y -> half.u
  - up.y -> even.u
  - down.y -> odd.u
  - even.y -> latest.u1
  - odd.y -> latest.u2
  - up.y -> pair.u1
  - down.y -> pair.u2
  - pair.y -> row.u
  - pair.y -> each.u
solver: {method: ode5, step: 0.1, stop_time: 1.2}
log: [remembered.y, integral.y, loop.y, latest.y, pair.y, row.y, each.y]
"""


@pytest.fixture(scope="module")
def stepped_runs(tmp_path_factory):
    return run_engines(load_text(tmp_path_factory.mktemp("stepped"), STEPPED))


def test_stepped_blocks_agree_on_every_engine(stepped_runs):
    assert_engines_agree(stepped_runs)


def test_memory_is_the_previous_major_step(stepped_runs):
    r = stepped_runs["compiled"]
    n = np.arange(STEPS + 1)
    # hand-stepped: y_n = t_(n-1) = (n - 1) h, y_0 = initial = -1
    np.testing.assert_allclose(r["remembered.y"].ravel(), np.where(n == 0, -1.0, (n - 1) * H),
                               rtol=0, atol=1e-12)     # (n - 1) * 0.1 against n * 0.1 - 0.1
    # ODE5's six stages see the memory's output held over the step (the input of the
    # previous major step, not the stages' times), so the integral is the sum of the
    # held values times h: x_n = h (-1 + sum_(k=1)^(n-1) (k - 1) h)
    held = np.where(n == 0, -1.0, (n - 1) * H)
    expected = np.concatenate([[0.0], np.cumsum(held[:-1]) * H])
    np.testing.assert_allclose(r["integral.y"].ravel(), expected, rtol=0, atol=1e-12)
    # the memory breaks the loop y = 1 + y_prev / 2: y_n = 1 + y_(n-1) / 2 with the
    # memory's initial 4 standing for y_(-1): y_n = 2 + (3 - 2) / 2^n
    np.testing.assert_allclose(r["loop.y"].ravel(), 2.0 + 1.0 / 2.0 ** n, rtol=0,
                               atol=1e-14)


def test_merge_is_the_latest_sampled_input(stepped_runs):
    r = stepped_runs["compiled"]
    t = np.arange(STEPS + 1) * H
    n = np.arange(STEPS + 1)
    # `even` samples 1 + t at 0, 0.2, ...; `odd` samples -(1 + t) at 0.1, 0.3, ...:
    # the merge follows whichever took the latest hit (hand-stepped)
    expected = np.where(n % 2 == 0, 1.0 + t, -(1.0 + t))
    np.testing.assert_allclose(r["latest.y"].ravel(), expected, rtol=0, atol=1e-12)


def test_gain_multiplications_are_numpys(stepped_runs):
    r = stepped_runs["compiled"]
    K = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    exact = dict(rtol=0, atol=1e-12)       # sums of three products: round-off
    np.testing.assert_allclose(r["row.y"], r["pair.y"] @ K, **exact)        # u K
    np.testing.assert_allclose(r["each.y"], r["pair.y"] * [2.0, -3.0], **exact)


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
  up: {type: ramp, slope: 1.0, initial: 1.0}
  switch: {type: step, step_time: 0.45}
  first_on: {type: sum, signs: "+-"}
  one: {type: constant, value: 1.0}
  doubled: {type: doubler}
  tripled: {type: tripler}
  latest: {type: merge}
wires: [one.y -> first_on.u1, switch.y -> first_on.u2, first_on.y -> doubled.enable,
        switch.y -> tripled.enable, up.y -> doubled.u, up.y -> tripled.u,
        doubled.y -> latest.u1, tripled.y -> latest.u2]
solver: {method: ode4, step: 0.1, stop_time: 1.0}
log: {y: latest.y}
"""


@pytest.mark.parametrize("engine", ["python", "reference"])
def test_merge_of_enabled_subsystems(tmp_path, engine):
    for name, K in (("doubler", 2.0), ("tripler", -3.0)):
        (tmp_path / f"{name}.yaml").write_text(
            textwrap.dedent(GATED.format(name=name, K=K)).lstrip())
    model = load_text(tmp_path, BEHIND_GATES)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = simulate(model, engine=engine)
    t = result.time
    # major steps every 0.1 s see the enables at their start: `doubled` runs at 0 ..
    # 0.4 (2 (1 + t)), `tripled` from 0.5 (-3 (1 + t)); the one that ran is merged
    expected = np.where(t < 0.45, 2.0 * (1.0 + t), -3.0 * (1.0 + t))
    np.testing.assert_allclose(result["y"], expected, rtol=0, atol=1e-12)   # round-off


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
