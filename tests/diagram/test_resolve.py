"""Loading diagrams: good ones resolve, each kind of bad input gets one clear error."""

import re

import pytest

from beltsync.diagram.flatten import flatten
from beltsync.diagram.resolve import load_model
from beltsync.errors import BeltsyncError

LOOP = """
diagram: lag_loop
parameters:
  k: 2
  tau: 0.5
blocks:
  ref: {type: step, step_time: 0, final: 1}
  err: {type: sum, signs: "+-"}
  ctrl: {type: gain, K: k}
  plant: {type: integrator}
  fb: {type: gain, K: 1/tau}
wires:
  - ref.y -> err.u1
  - fb.y -> err.u2
  - err.y -> ctrl.u
  - ctrl.y -> plant.u
  - plant.y -> fb.u
solver: {method: ode5, step: 1e-3, stop_time: 2}
log: [plant.y]
"""


def test_good_diagram_resolves(write):
    model = load_model(write("loop.yaml", LOOP))
    assert list(model.nodes) == ["ref", "err", "ctrl", "plant", "fb"]
    assert model.nodes["ctrl"].block.params.K == 2.0
    assert model.nodes["fb"].block.params.K == 2.0  # 1/tau
    assert model.solver.step == 1e-3 and model.solver.method == "ode5"
    flat = flatten(model)
    # err feeds through from fb, fb from plant's state: order puts fb before err
    order = [flat.leaves[i].path for i, _ in flat.order]
    assert order.index("fb") < order.index("err") < order.index("ctrl")


def test_overrides(write):
    model = load_model(write("loop.yaml", LOOP), {"k": "3*2", "fb.K": "k + 1"})
    assert model.nodes["ctrl"].block.params.K == 6.0
    assert model.nodes["fb"].block.params.K == 7.0


def _error(write, text, overrides=None, name="d.yaml"):
    path = write(name, text)
    with pytest.raises(BeltsyncError) as info:
        load_model(path, overrides)
    message = str(info.value)
    assert "\n" not in message
    return message, path


def _mutate(old, new):
    assert old in LOOP, old
    return LOOP.replace(old, new)


@pytest.mark.parametrize("old, new, pattern", [
    ("{type: gain, K: k}", "{type: gian, K: k}",
     r"d\.yaml:8: blocks\.ctrl\.type: unknown block type 'gian'; did you mean 'gain'"),
    ("- err.y -> ctrl.u", "- err.y -> ctrl.v",
     r"d\.yaml:14: wires\[2\]: err\.y -> ctrl\.v|ctrl\.v: block 'ctrl' \(gain\) has no input 'v'"),
    ("{type: integrator}", "{type: integrator, intial: 1}",
     r"d\.yaml:9: blocks\.plant\.intial: .*unknown parameter 'intial'; did you mean 'initial'"),
    ("  fb: {type: gain, K: 1/tau}", "  fb: {type: gain, K: 1/tau}\n  fb: {type: gain}",
     r"d\.yaml:11: 'fb' is given twice \(first on line 10\)"),
    ("  - plant.y -> fb.u", "  - plant.y -> fb.u\n  - ref.y -> fb.u",
     r"d\.yaml:17: wires: fb\.u is wired twice: from plant\.y \(line 16\) and from ref\.y"),
    ("  - plant.y -> fb.u", "",
     r"d\.yaml:10: blocks\.fb: fb\.u is not wired"),
    ("K: 1/tau}", "K: 1/tau * bogus}",
     r"d\.yaml:10: blocks\.fb\.K: expression '1/tau \* bogus': unknown name 'bogus'"),
    ("K: 1/tau}", "K: __import__('os')}",
     r"d\.yaml:10: blocks\.fb\.K: expression .* calling '__import__' is not allowed"),
    ("K: 1/tau}", "K: !!python/object/apply:os.system [ls]}",
     r"d\.yaml:10: YAML tag .* is not allowed"),
    ("step: 1e-3", "step: 0",
     r"d\.yaml:17: solver\.step: must be positive, got 0"),
    ("stop_time: 2", "stop_time: -1",
     r"d\.yaml:17: solver\.stop_time: must be positive"),
    ("method: ode5", "method: ode7",
     r"d\.yaml:17: solver\.method: .*ode7"),
    ("blocks:", "blocks: [",
     r"d\.yaml:\d+: YAML syntax error"),
    ("log: [plant.y]", "log: [plant.z]",
     r"d\.yaml:18: log\.plant\.z: plant\.z: block 'plant' has no output 'z'"),
])
def test_bad_input(write, old, new, pattern):
    message, _ = _error(write, _mutate(old, new))
    assert re.search(pattern, message), message


def test_size_mismatch(write):
    text = _mutate("ref: {type: step, step_time: 0, final: 1}",
                   "ref: {type: constant, value: [1, 2]}")
    message, _ = _error(write, text)
    assert re.search(r"d\.yaml:12: wires\[0\]: ref\.y -> err\.u1: sizes differ "
                     r"\(2 elements to 1\)", message), message


def test_element_out_of_range(write):
    message, _ = _error(write, _mutate("- ref.y -> err.u1", "- ref.y[1] -> err.u1"))
    assert "ref.y[1]: ref.y has 1 element (indices 0 to 0)" in message


def test_algebraic_loop_names_blocks_and_ports(write):
    text = """
    diagram: loop
    blocks:
      a: {type: gain, K: 2}
      b: {type: sum, signs: "++"}
      c: {type: constant, value: [1]}
    wires:
      - a.y -> b.u1
      - c.y -> b.u2
      - b.y -> a.u
    """
    message, _ = _error(write, text)
    assert "algebraic loop through a, b" in message
    # every block and port on the loop, in signal-flow order
    assert re.search(r"(a\.y -> b\.u1 -> b\.y -> a\.u -> a\.y|b\.y -> a\.u -> a\.y -> b\.u1 -> b\.y)",
                     message), message


def test_loop_through_state_is_fine(write):
    # the same loop broken by an integrator is no algebraic loop
    load_model(write("ok.yaml", LOOP))


def test_per_port_feedthrough_no_false_loop(write):
    # x -> y depends on u1 only; feeding y back into u2 is not a loop at port level.
    # product of u1*u1 is a stand-in: use a sum whose second input is fed by a
    # stateful path and the first from a constant.
    text = """
    diagram: ports
    blocks:
      c: {type: constant, value: [1]}
      s: {type: sum, signs: "+-"}
      i: {type: integrator}
    wires:
      - c.y -> s.u1
      - i.y -> s.u2
      - s.y -> i.u
    """
    load_model(write("p.yaml", text))


COMPOSITE = """
block: plant2
parameters:
  k: 1
inputs:
  u: [g.u]
outputs:
  y: i.y
blocks:
  g: {type: gain, K: k}
  i: {type: integrator}
wires:
  - g.y -> i.u
"""

USES = """
diagram: uses
blocks:
  src: {type: constant, value: [1]}
  p: {type: plant2, k: 3}
wires:
  - src.y -> p.u
solver: {stop_time: 1, step: 0.01}
log: [p.y, p.g.y]
"""


def test_composite(write):
    write("plant2.yaml", COMPOSITE)
    model = load_model(write("uses.yaml", USES), {"p.i.initial": "2"})
    inner = model.nodes["p"].model
    assert inner.nodes["g"].block.params.K == 3.0
    assert inner.nodes["i"].block.initial_state().tolist() == [2.0]
    assert model.log["p.y"].leaf == "p.i"          # composite output traced inside
    assert model.log["p.g.y"].leaf == "p.g"
    flat = flatten(model)
    assert [leaf.path for leaf in flat.leaves] == ["src", "p.g", "p.i"]
    assert flat.sources[1] == [("out", 0, 0)]


def test_composite_unknown_parameter(write):
    write("plant2.yaml", COMPOSITE)
    message, _ = _error(write, USES.replace("k: 3", "kk: 3"), name="uses.yaml")
    assert re.search(r"uses\.yaml:4: kk: composite block 'plant2' has no parameter 'kk'; "
                     r"did you mean 'k'", message), message


def test_composite_includes_itself(write):
    write("selfie.yaml", """
    block: selfie
    inputs: {u: [inner.u]}
    outputs: {y: inner.y}
    blocks:
      inner: {type: selfie}
    """)
    message, _ = _error(write, """
    diagram: top
    blocks:
      c: {type: constant, value: [1]}
      s: {type: selfie}
    wires:
      - c.y -> s.u
    """)
    assert "composite block includes itself: selfie -> selfie" in message
    assert "selfie.yaml:5: blocks.inner.type" in message


def test_set_unknown_name(write):
    message, _ = _error(write, LOOP, {"ctlr.K": "2"})
    assert "no block or parameter 'ctlr'; did you mean 'ctrl'" in message
    message, _ = _error(write, LOOP, {"kk": "2"})
    assert "--set kk" in message


def test_nonpositive_parameter_names_block_param_value(write):
    message, _ = _error(write, _mutate("{type: step, step_time: 0, final: 1}",
                                       "{type: uniform_noise, sample_time: -1}"))
    assert re.search(r"d\.yaml:6: blocks\.ref\.sample_time: block 'ref'.*'sample_time'.*-1",
                     message), message


def test_the_flat_graph_is_computed_once_at_load(write, monkeypatch):
    """load_model keeps the flat graph on the model; flattening it again and a run on
    the python and reference engines reuse it (computing one would fail here), and a
    copy of the model with other values computes its own."""
    import dataclasses

    import numpy as np

    import beltsync.diagram.flatten as flatten_module
    from beltsync.sim.run import simulate

    model = load_model(write("loop.yaml", LOOP))
    assert model.flat is not None and flatten(model) is model.flat
    copy = dataclasses.replace(model)
    assert copy.flat is None

    def no_second_flattening(*args, **kwargs):
        raise AssertionError("the flat graph was computed again")
    monkeypatch.setattr(flatten_module, "_Context", no_second_flattening)
    runs = [simulate(model, engine=engine)["plant.y"] for engine in ("python", "reference")]
    # ODE5 at h = 1e-3 on exp(-4 t) on both engines: within 1e-9 of each other
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-9)
    with pytest.raises(AssertionError, match="computed again"):
        flatten(copy)
