"""Unit tests of the diagram layer's pieces on small hand-built diagrams: parameter
evaluation (params), file structure (spec), the flat graph (flatten) and the
python-control systems (build). Every expected value is worked out by hand in the
comment next to it, not computed with the code under test."""

import control as ct
import numpy as np
import pytest

from beltsync.diagram.build import build_system
from beltsync.diagram.flatten import flatten
from beltsync.diagram.tree import signal_spec
from beltsync.diagram.params import evaluate_raw
from beltsync.diagram.resolve import load_model
from beltsync.diagram.spec import load_spec, parse_port_ref
from beltsync.errors import DiagramError

LOOP = """
diagram: loop
parameters: {k: 2, tau: 0.5}
blocks:
  ref: {type: step, step_time: 0, final: 1}
  err: {type: sum, signs: "+-"}
  ctrl: {type: gain, K: k}
  plant: {type: integrator}
wires:
  - ref.y -> err.u1
  - plant.y -> err.u2
  - err.y -> ctrl.u
  - ctrl.y -> plant.u
"""


# -- params ------------------------------------------------------------------------
def test_an_expression_sees_the_scope():
    # 2*k + 1 with k = 3 is 7
    assert evaluate_raw("2*k + 1", {"k": 3.0}, file="f", line=1, field="x") == 7.0


def test_a_list_of_expressions_is_an_array():
    value = evaluate_raw([1, "k", "k**2"], {"k": 3.0}, file="f", line=1, field="x")
    assert value.tolist() == [1.0, 3.0, 9.0]


def test_a_bare_word_stands_for_itself_only_where_words_are_allowed():
    assert evaluate_raw("physical", {}, file="f", line=1, field="x") == "physical"
    with pytest.raises(DiagramError, match=r"^f:4: x: .*unknown name 'physical'"):
        evaluate_raw("physical", {}, file="f", line=4, field="x", words=False)


def test_a_mapping_is_not_a_value():
    with pytest.raises(DiagramError, match=r"^f:2: p: expected a value, got a mapping"):
        evaluate_raw({"a": 1}, {}, file="f", line=2, field="p")


# -- spec --------------------------------------------------------------------------
@pytest.mark.parametrize("text, path, port, start, stop", [
    ("arm.theta", ("arm",), "theta", None, None),
    ("arm.theta[1]", ("arm",), "theta", 1, 2),          # one element: [1, 2)
    ("arm.theta[ 0 : 2 ]", ("arm",), "theta", 0, 2),
    ("manipulator.arm.tau", ("manipulator", "arm"), "tau", None, None),
])
def test_port_references(text, path, port, start, stop):
    ref = parse_port_ref(text, file="f", line=3, field_name="w", single_block=False)
    assert (ref.path, ref.port, ref.start, ref.stop) == (path, port, start, stop)


@pytest.mark.parametrize("text, message", [
    ("arm.theta[2:2]", "empty element range"),
    ("arm", "expected a port like"),
    ("a.b.c", "same level"),
])
def test_bad_port_references(text, message):
    with pytest.raises(DiagramError, match=message):
        parse_port_ref(text, file="f", line=3, field_name="w")


def test_the_spec_keeps_order_lines_and_fan_out(write):
    path = write("fan.yaml", """
        diagram: fan
        blocks:
          src: {type: constant, value: 1}
          a: {type: gain, K: 2}
          b: {type: gain, K: 3}
        wires:
          - {from: src.y, to: [a.u, b.u]}
        """)
    spec = load_spec(path)
    assert list(spec.blocks) == ["src", "a", "b"]
    assert spec.blocks["a"].line == 4 and spec.blocks["a"].params == {"K": 2}
    # one wire with two targets is two wires, both on line 7
    assert [(str(w.source), str(w.target), w.line) for w in spec.wires] == [
        ("src.y", "a.u", 7), ("src.y", "b.u", 7)]


# -- flatten -----------------------------------------------------------------------
def test_flat_sources_and_order_of_a_loop(write):
    flat = flatten(load_model(write("loop.yaml", LOOP)))
    assert [leaf.path for leaf in flat.leaves] == ["ref", "err", "ctrl", "plant"]
    # err.u1 <- ref.y (leaf 0, element 0), err.u2 <- plant.y (leaf 3)
    assert flat.sources[1] == [("out", 0, 0), ("out", 3, 0)]
    assert flat.sources[2] == [("out", 1, 0)] and flat.sources[3] == [("out", 2, 0)]
    # ref and plant (no feedthrough) first, in file order; then err, then ctrl
    assert flat.order == [(0, ("y",)), (3, ("y",)), (1, ("y",)), (2, ("y",))]
    assert flat.cone([(2, "y")]) == {(2, "y"), (1, "y"), (0, "y"), (3, "y")}


def test_an_algebraic_loop_names_its_path(write):
    path = write("alg.yaml", """
        diagram: alg
        blocks:
          a: {type: gain, K: 2}
          b: {type: gain, K: 3}
        wires:
          - a.y -> b.u
          - b.y -> a.u
        """)
    with pytest.raises(DiagramError) as caught:
        load_model(path)
    text = str(caught.value)
    assert text.startswith(f"{path}:3: blocks.a: algebraic loop through a, b: ")
    assert "a.y -> b.u" in text and "b.y -> a.u" in text


def test_composites_are_traced_through_their_boundaries(write):
    write("twice.yaml", """
        block: twice
        blocks:
          g: {type: gain, K: 2, size: 2}
        inputs: {u: g.u}
        outputs: {y: g.y}
        """)
    path = write("outer.yaml", """
        diagram: outer
        blocks:
          src: {type: constant, value: [1, 2]}
          c: {type: twice}
          sink: {type: integrator, size: 2}
        wires:
          - src.y -> c.u
          - c.y -> sink.u
        """)
    flat = flatten(load_model(path))
    assert [leaf.path for leaf in flat.leaves] == ["src", "c.g", "sink"]
    assert flat.sources[1] == [("out", 0, 0), ("out", 0, 1)]
    assert flat.sources[2] == [("out", 1, 0), ("out", 1, 1)]


# -- build -------------------------------------------------------------------------
def test_build_system_of_gain_into_integrator(write):
    path = write("plant.yaml", """
        diagram: plant
        blocks:
          g: {type: gain, K: 3}
          i: {type: integrator}
        wires: [g.y -> i.u]
        inputs: {u: g.u}
        outputs: {y: i.y}
        """)
    system = build_system(load_model(path))
    # y = integral of 3 u: A = 0, B = 3, C = 1, D = 0
    lin = system.linearize(np.zeros(1), np.zeros(1))
    assert np.allclose(lin.A, [[0]]) and np.allclose(lin.B, [[3]])
    assert np.allclose(lin.C, [[1]]) and np.allclose(lin.D, [[0]])
    assert system.input_labels == ["u"] and system.output_labels == ["y"]


def test_build_system_of_the_loop_has_the_closed_loop_pole(write):
    path = write("loop.yaml", LOOP.replace("  ref: {type: step, step_time: 0, final: 1}\n",
                                           "").replace("  - ref.y -> err.u1\n", "")
                 + "inputs: {r: err.u1}\noutputs: {y: plant.y}\n")
    lin = build_system(load_model(path)).linearize(np.zeros(1), np.zeros(1))
    # dx/dt = k (r - x) with k = 2: pole at -2, static gain 1
    assert np.allclose(np.linalg.eigvals(lin.A), [-2.0])
    assert np.isclose(ct.dcgain(lin), 1.0)


# -- the one formatter -------------------------------------------------------------
@pytest.mark.parametrize("args, text", [
    (("v", 1, 0, 1), "v"), (("tau", 2, 1, 2), "tau[1]"), (("tau", 3, 0, 2), "tau[0:2]"),
    (("tau", 2, 0, 2), "tau[0:2]"),
])
def test_signal_spec(args, text):
    assert signal_spec(*args) == text


def test_connection_text_shows_ranges_only_where_partial(write):
    path = write("parts.yaml", """
        diagram: parts
        blocks:
          src: {type: constant, value: [1, 2, 3]}
          a: {type: gain, K: 1, size: 2}
          b: {type: gain, K: 1}
        wires:
          - src.y[0:2] -> a.u
          - src.y[2] -> b.u
        """)
    texts = [c.text() for c in load_model(path).connections]
    assert texts == ["src.y[0:2] -> a.u", "src.y[2] -> b.u"]
