"""Sorted execution at sample hits (sim.semantics, rule 1): hand-stepped tables of
sampled blocks fed by sampled blocks, on every engine and on a variable-step solver.

One diagram holds every case (independent chains side by side), so the compiled
engine compiles one structure for the whole module. Each expected column is worked
out by hand from the rule in docs/diagrams.md ("The order of a step: the one rule"):
at a step with hits, outputs in data order (a block with feedthrough sees its
upstream sampled blocks' new values), then the updates.
"""

from __future__ import annotations

import numpy as np
import pytest

import textwrap

from beltsync.diagram.resolve import load_model
from beltsync.errors import BeltsyncError, DiagramError
from beltsync.sim.run import simulate

from cli_run import run_cli

STEP = 0.05


def load_text(folder, text: str, name: str = "d"):
    """The model of the diagram `text` (YAML), written to ``folder/name.yaml``."""
    path = folder / f"{name}.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return load_model(path)

SORTED = f"""
diagram: sorted_hits
blocks:
  one: {{type: step, step_time: 0, final: 1}}
  late: {{type: step, step_time: 0.25, final: 1}}
  ramp: {{type: ramp, slope: 1}}
  # the issue's chain: hold -> gain 2 -> delay, one rate
  h: {{type: zero_order_hold, sample_time: 0.1}}
  g: {{type: discrete_transfer_function, num: [2], den: [1], sample_time: 0.1}}
  d: {{type: unit_delay, sample_time: 0.1}}
  # across rates: a delay at 0.05 s reads a hold at 0.1 s
  h2: {{type: zero_order_hold, sample_time: 0.1}}
  d2: {{type: unit_delay, sample_time: 0.05}}
  # rates that are not multiples of one another: 0.1 s and 0.15 s
  h3: {{type: zero_order_hold, sample_time: 0.1}}
  d3: {{type: unit_delay, sample_time: 0.15}}
  # offsets: [Ts, offset] as Simulink writes it
  h4: {{type: zero_order_hold, sample_time: [0.1, 0.05]}}
  d4: {{type: unit_delay, sample_time: 0.05}}
  # inherited (-1): through a gain, from the hold at 0.1 s
  h5: {{type: zero_order_hold, sample_time: 0.2}}
  k5: {{type: gain, K: 3}}
  g5: {{type: discrete_transfer_function, num: [1], den: [1], sample_time: -1}}
  d5: {{type: unit_delay, sample_time: -1}}
  # feedback through a unit delay: g6_k = 0.5 (1 + g6_(k-1))
  h6: {{type: zero_order_hold, sample_time: 0.1}}
  s6: {{type: sum, signs: "++"}}
  g6: {{type: discrete_transfer_function, num: [0.5], den: [1], sample_time: 0.1}}
  d6: {{type: unit_delay, sample_time: 0.1}}
  # a zero-order hold in front of a discrete PID (backward Euler)
  h7: {{type: zero_order_hold, sample_time: 0.1}}
  pid: {{type: discrete_pid, kp: 2, ki: 1, kd: 0, method: backward_euler,
         sample_time: 0.1}}
  # constant (inf): one hit, at t = 0
  h8: {{type: zero_order_hold, sample_time: .inf, initial: -5}}
wires:
  - one.y -> h.u
  - h.y -> g.u
  - g.y -> d.u
  - late.y -> h2.u
  - h2.y -> d2.u
  - ramp.y -> h3.u
  - h3.y -> d3.u
  - ramp.y -> h4.u
  - h4.y -> d4.u
  - ramp.y -> h5.u
  - h5.y -> k5.u
  - k5.y -> g5.u
  - k5.y -> d5.u
  - one.y -> h6.u
  - h6.y -> s6.u1
  - d6.y -> s6.u2
  - s6.y -> g6.u
  - g6.y -> d6.u
  - one.y -> h7.u
  - h7.y -> pid.u
  - ramp.y -> h8.u
solver: {{method: ode4, step: {STEP}, stop_time: 0.6}}
log: [h.y, g.y, d.y, h2.y, d2.y, h3.y, d3.y, h4.y, d4.y, g5.y, d5.y, g6.y, d6.y,
      pid.y, h8.y]
"""

T = np.arange(13) * STEP                     # 0, 0.05, ..., 0.6

# columns by hand, at t = 0, 0.05, ..., 0.6
EXPECTED = {
    # hold samples the step at 0; g = 2 at once; the delay stores 2 at 0, shows it at 0.1
    "h.y": [1] * 13,
    "g.y": [2] * 13,
    "d.y": [0, 0] + [2] * 11,
    # the step reaches 1 at 0.25; the hold takes it at 0.3; the delay (0.05 s) stores
    # the hold's new value at 0.3 and shows it at 0.35
    "h2.y": [0] * 6 + [1] * 7,
    "d2.y": [0] * 7 + [1] * 6,
    # the hold of the ramp at 0, 0.1, 0.2, ...; the delay at 0, 0.15, 0.3, 0.45: it
    # stores h3 there (at 0.3 the hold's new value 0.3) and shows it one hit later
    "h3.y": [0, 0, 0.1, 0.1, 0.2, 0.2, 0.3, 0.3, 0.4, 0.4, 0.5, 0.5, 0.6],
    "d3.y": [0, 0, 0, 0, 0, 0, 0.1, 0.1, 0.1, 0.3, 0.3, 0.3, 0.4],
    # hits at 0.05, 0.15, ...: zero before the first; the 0.05 s delay sees each new
    # sample at its hit and shows it 0.05 s later
    "h4.y": [0, 0.05, 0.05, 0.15, 0.15, 0.25, 0.25, 0.35, 0.35, 0.45, 0.45, 0.55, 0.55],
    "d4.y": [0, 0, 0.05, 0.05, 0.15, 0.15, 0.25, 0.25, 0.35, 0.35, 0.45, 0.45, 0.55],
    # inherited from the 0.2 s hold through the gain 3: g5 = 3 h5 at 0, 0.2, 0.4;
    # d5 shows the previous hit's 3 h5
    "g5.y": [0] * 4 + [0.6] * 4 + [1.2] * 4 + [1.8],
    "d5.y": [0] * 4 + [0] * 4 + [0.6] * 4 + [1.2],
    # g6_k = 0.5 (1 + d6_k), d6_k = g6_(k-1): 0.5, 0.75, 0.875, ... each 0.1 s
    "g6.y": np.repeat(1 - 0.5 ** np.arange(1, 8), 2)[:13],
    "d6.y": np.repeat(np.r_[0, 1 - 0.5 ** np.arange(1, 7)], 2)[:13],
    # y_k = 2 e_k + i_k, i_k = i_(k-1) + 0.1 e_k, e = 1 from t = 0 (seen at once)
    "pid.y": np.repeat(2 + 0.1 * np.arange(1, 8), 2)[:13],
    # one hit at t = 0: the ramp's 0 there, then held (initial -5 never shows)
    "h8.y": [0] * 13,
}

# the hand values are sums of a few decimals; the engines compute t = n h and the
# recursions in floating point: round-off of ~1e-16 per operation, 1e-12 is ample
TABLE_TOL = 1e-12


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return load_text(tmp_path_factory.mktemp("sorted"), SORTED)


@pytest.mark.parametrize("engine", ["python", "compiled", "reference"])
def test_sorted_hits_by_hand_on_every_engine(model, engine):
    result = simulate(model, engine=engine)
    assert result.engine == engine
    np.testing.assert_allclose(result.time, T, rtol=0, atol=1e-15)
    for label, expected in EXPECTED.items():
        np.testing.assert_allclose(result[label], np.asarray(expected, float), rtol=0,
                                   atol=TABLE_TOL, err_msg=f"{engine}: {label}")


def test_a_variable_step_solver_takes_the_hits_in_the_same_order(model):
    # no continuous state: RK45 integrates nothing, the hits are the whole answer
    result = simulate(model, engine="python", solver="RK45")
    np.testing.assert_allclose(result.time, T, rtol=0, atol=1e-15)
    for label, expected in EXPECTED.items():
        np.testing.assert_allclose(result[label], np.asarray(expected, float), rtol=0,
                                   atol=TABLE_TOL, err_msg=label)


LOOP = """
diagram: sampled_loop
blocks:
  r: {type: step, step_time: 0}
  e: {type: sum, signs: "+-"}
  h: {type: zero_order_hold, sample_time: 0.1}
  c: {type: discrete_transfer_function, num: [0.5], den: [1], sample_time: 0.1}
wires:
  - r.y -> e.u1
  - e.y -> h.u
  - h.y -> c.u
  - c.y -> e.u2
solver: {step: 0.1, stop_time: 1}
"""


def test_an_algebraic_loop_through_sampled_feedthrough_blocks_is_refused(tmp_path):
    with pytest.raises(DiagramError, match=r"d\.yaml:4: blocks\.e: algebraic loop through "
                       r"c, e, h: e\.y -> h\.u -> h\.y -> c\.u -> c\.y -> e\.u2 -> e\.y .*"
                       r"a unit_delay \(the sampled blocks c, h feed through") as caught:
        load_text(tmp_path, LOOP)
    assert "\n" not in str(caught.value)
    # a strictly proper transfer function (b0 = 0) does not feed through: no loop
    load_text(tmp_path, LOOP.replace("num: [0.5]", "num: [0, 0.5]"), name="proper")


INHERIT = """
diagram: inherit
blocks:
  ramp: {type: ramp}
  a: {type: zero_order_hold, sample_time: 0.1}
  b: {type: zero_order_hold, sample_time: 0.2}
  s: {type: sum}
  d: {type: unit_delay, sample_time: -1}
wires:
  - ramp.y -> a.u
  - ramp.y -> b.u
  - a.y -> s.u1
  - b.y -> s.u2
  - s.y -> d.u
solver: {step: 0.1, stop_time: 1}
"""


@pytest.mark.parametrize("text, why", [
    (INHERIT, "different times"),
    (INHERIT.replace("a.y -> s.u1", "ramp.y -> s.u1").replace("b.y -> s.u2",
                                                                "ramp.y -> s.u2"),
     "no sampled block drives it"),
])
def test_an_inherited_sample_time_without_one_driver_rate_is_one_line(tmp_path, text,
                                                                        why):
    with pytest.raises(BeltsyncError, match=rf"d\.yaml:7: blocks\.d\.sample_time: .*{why}"
                       ) as caught:
        simulate(load_text(tmp_path, text), engine="python")
    assert "\n" not in str(caught.value)


BAD = """
diagram: bad
blocks:
  r: {type: ramp}
  h:
    type: zero_order_hold
    sample_time: VALUE
wires: [r.y -> h.u]
solver: {step: 0.1, stop_time: 1}
"""


@pytest.mark.parametrize("value, message", [
    ("0", "expected a positive number Ts, a pair [Ts, offset], -1 (inherited) or inf "
          "(constant), got 0.0"),
    ("-0.5", "expected a positive number Ts"),
    ("[0.1, 0.2, 0.3]", "expected a positive number Ts, a pair"),
    ("[0.1, 0.1]", "the offset of [Ts, offset] must be in [0, Ts) = [0, 0.1), got "
                   "[0.1, 0.1]"),
    ("[0.2, -0.1]", "the offset of [Ts, offset] must be in [0, Ts)"),
    ("[-1, 0]", "the period Ts of [Ts, offset] must be a positive number"),
])
def test_a_bad_sample_time_is_one_line_with_file_line_and_field(tmp_path, value, message):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(BAD).lstrip().replace("VALUE", value))
    status, out, err = run_cli("simulate", path)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"bad.yaml:6: blocks.h.sample_time: block 'h': parameter 'sample_time': " \
           f"{message}" in err


MARKED = """
diagram: marked
blocks:
  r: {type: step, step_time: 0}
  e: {type: sum, signs: "+-"}
  limit: {type: rate_limiter, rising: 1, falling: -1, sample_time: 0.05}
wires:
  - r.y -> e.u1
  - e.y -> limit.u
  - limit.y -> e.u2
algebraic_loops:
  - signal: e.y
solver: {method: ode4, step: 0.05, stop_time: 0.8}
log: [limit.y]
"""


@pytest.mark.parametrize("engine", ["python", "compiled", "reference"])
def test_a_sampled_block_on_a_solved_loop_takes_its_hit_on_the_solved_signals(tmp_path,
                                                                              engine):
    # y = clip(1 - y, y_h - h, y_h + h) at each hit (the rate limiter's memory is
    # refreshed every step, its input the loop's solution there): y_n = min(t_n, 0.5)
    result = simulate(load_text(tmp_path, MARKED), engine=engine)
    assert result.engine == engine
    # the Newton solve's tolerance (1e-12 relative) bounds each step's error; ~16
    # steps of values of order 1
    np.testing.assert_allclose(result["limit.y"], np.minimum(result.time, 0.5), rtol=0,
                               atol=1e-10, err_msg=engine)
