"""Tests of abs, sign, min_max, math_function (against numpy), switch, mux and demux,
and of a diagram of them on every engine."""

from __future__ import annotations

import numpy as np
import pytest

from beltsync.primitives import make_block
from beltsync.primitives.functions import BINARY, UNARY

from block_runs import assert_engines_agree, load_text, run_engines

NUMPY = {"sqrt": np.sqrt, "exp": np.exp, "log": np.log, "log10": np.log10,
         "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin,
         "acos": np.arccos, "atan": np.arctan, "sinh": np.sinh, "cosh": np.cosh,
         "tanh": np.tanh, "square": np.square, "reciprocal": np.reciprocal,
         "atan2": np.arctan2, "pow": np.power, "hypot": np.hypot}


def out(block, *parts):
    u = np.concatenate([np.atleast_1d(np.asarray(p, float)) for p in parts])
    return block.output(0.0, block.initial_state(), u)


def test_every_function_is_compared():
    assert set(NUMPY) == set(UNARY + BINARY)


@pytest.mark.parametrize("function", UNARY)
def test_unary_functions_are_numpys(function):
    # inside and outside the domains, and where they overflow
    u = np.array([-2.0, -1.0, -0.3, 0.0, 0.4, 1.0, 2.5, 30.0, 800.0, -800.0])
    block = make_block("math_function", function=function, size=u.size)
    with np.errstate(all="ignore"):
        expected = NUMPY[function](u)
    # libm against numpy's own loops: an ulp or two
    np.testing.assert_allclose(out(block, u), expected, rtol=4e-16, atol=0)


@pytest.mark.parametrize("function", BINARY)
def test_binary_functions_are_numpys(function):
    a = np.array([-8.0, -2.0, 0.0, 0.0, 1.5, 3.0, 10.0, -10.0, 2.0])
    b = np.array([1 / 3, 3.0, -1.0, 2.0, -0.5, 0.0, 400.0, 401.0, 1100.0])
    block = make_block("math_function", function=function, size=a.size)
    assert [s.name for s in block.inputs] == ["u1", "u2"]
    with np.errstate(all="ignore"):
        expected = NUMPY[function](a, b)
    # libm against numpy's own loops: an ulp or two
    np.testing.assert_allclose(out(block, a, b), expected, rtol=4e-16, atol=0)


def test_abs_and_sign():
    u = [-2.5, 0.0, 3.0, np.nan]
    assert np.array_equal(out(make_block("abs", size=4), u), [2.5, 0.0, 3.0, np.nan],
                          equal_nan=True)
    assert np.array_equal(out(make_block("sign", size=4), u), [-1.0, 0.0, 1.0, np.nan],
                          equal_nan=True)


def test_min_max_over_inputs_and_over_elements():
    three = make_block("min_max", function="max", inputs=3, size=2)
    assert out(three, [1.0, -5.0], [0.5, 2.0], [3.0, -1.0]).tolist() == [3.0, 2.0]
    low = make_block("min_max", function="min", inputs=1, size=4)
    assert low.n_outputs == 1 and out(low, [3.0, -1.0, 2.0, 0.0]).tolist() == [-1.0]
    assert np.isnan(out(low, [3.0, np.nan, 2.0, 0.0])[0])


def test_switch_criteria():
    data = ([1.0, 2.0], None, [10.0, 20.0])
    for criterion, control, expected in [("greater_equal", 0.0, [1.0, 2.0]),
                                         ("greater", 0.0, [10.0, 20.0]),
                                         ("nonzero", 0.0, [10.0, 20.0]),
                                         ("nonzero", -3.0, [1.0, 2.0])]:
        block = make_block("switch", criterion=criterion, size=2)
        assert out(block, data[0], control, data[2]).tolist() == expected, criterion
    each = make_block("switch", elementwise=True, threshold=1.0, size=2)
    assert out(each, data[0], [1.0, 0.0], data[2]).tolist() == [1.0, 20.0]


def test_mux_and_demux_move_elements_and_their_systems_agree():
    mux = make_block("mux", sizes=[2, 1])
    assert [s.size for s in mux.inputs] == [2, 1] and mux.n_outputs == 3
    assert out(mux, [1.0, 2.0], 3.0).tolist() == [1.0, 2.0, 3.0]
    demux = make_block("demux", sizes=[1, 2])
    assert [s.name for s in demux.outputs] == ["y1", "y2"]
    assert out(demux, [4.0, 5.0, 6.0]).tolist() == [4.0, 5.0, 6.0]
    for block in (mux, demux):
        system = block.system()
        u = np.array([7.0, 8.0, 9.0])
        np.testing.assert_array_equal(np.ravel(system.D @ u), out(block, u))


DIAGRAM = """
diagram: functions
blocks:
  clock: {type: clock}
  wave: {type: math_function, function: sin}
  shifted: {type: sum, signs: "+-"}
  half: {type: constant, value: 0.5}
  angle: {type: math_function, function: atan2}
  magnitude: {type: abs}
  sign: {type: sign}
  both: {type: mux, sizes: [1, 1]}
  largest: {type: min_max, function: max, inputs: 1, size: 2}
  choose: {type: switch, criterion: greater, threshold: 0.2}
  split: {type: demux, sizes: [1, 1]}
wires:
  - clock.y -> wave.u
  - wave.y -> shifted.u1
  - half.y -> shifted.u2
  - wave.y -> angle.u1
  - shifted.y -> angle.u2
  - shifted.y -> magnitude.u
  - shifted.y -> sign.u
  - magnitude.y -> both.u1
  - angle.y -> both.u2
  - both.y -> largest.u
  - magnitude.y -> choose.u1
  - wave.y -> choose.u2
  - sign.y -> choose.u3
  - both.y -> split.u
solver: {method: ode4, step: 0.01, stop_time: 7}
log: [largest.y, choose.y, split.y1, split.y2]
"""


def test_diagram_on_every_engine(tmp_path):
    results = run_engines(load_text(tmp_path, DIAGRAM))
    assert_engines_agree(results)
    r = results["compiled"]
    t = r.time
    s = np.sin(t)
    magnitude, angle = np.abs(s - 0.5), np.arctan2(s, s - 0.5)
    # the same libm functions of the same doubles
    np.testing.assert_allclose(r["largest.y"], np.maximum(magnitude, angle), rtol=0,
                               atol=1e-15)
    np.testing.assert_allclose(r["choose.y"], np.where(s > 0.2, magnitude,
                                                       np.sign(s - 0.5)), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r["split.y2"], angle, rtol=0, atol=1e-15)
