"""Tests of beltsync.sim.engines on the hand-laid-out diagram of test_layout.py.

Expected values by hand from the diagram: source = [1, -1], scale = 3 * source =
[3, -3], integ.y = x[0:2], hold.y = x[2], total = integ.y + r; the derivative of
integ is scale.y = [3, -3], held states have none; a hit holds integ.y[0].
"""

import math

import numpy as np
import pytest

from beltsync.diagram.resolve import load_model
from beltsync.primitives.base import Parameter, Primitive, Signal, register
from beltsync.sim.engines import PythonEngine
from beltsync.sim.reference import ReferenceEngine
from beltsync.sim.layout import make_layout
from beltsync.sim.run import simulate

from test_layout import TINY  # noqa: E402  (tests/sim is on the path under pytest)
from beltsync.primitives.registry import unregister  # noqa: E402


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY.format(sample_time="4.0e-3"))
    return load_model(path)


def engines(model):
    layout = make_layout(model, 1e-3)
    return layout, [PythonEngine(layout), ReferenceEngine(layout, model)]


def test_signals_derivatives_and_hold_by_hand(model):
    layout, both = engines(model)
    x = np.array([0.5, -2.0, 7.0])
    u = np.array([10.0, 20.0])
    expected = [1, -1, 3, -3, 0.5, -2, 7, 10.5, 18, 10, 20]
    for engine in both:
        # sums and products of small integers and halves: exact in binary
        assert engine.signals(0.3, x, u).tolist() == expected, engine.name
        assert engine.derivatives(0.3, x, u).tolist() == [3.0, -3.0, 0.0], engine.name
        held = engine.hold(0.3, x, u, [3])
        assert held.tolist() == [0.5, -2.0, 0.5] and x[2] == 7.0, engine.name


def test_the_loop_functions_write_in_place(model):
    layout, both = engines(model)
    for engine in both:
        functions = engine.loop_functions()
        x, u = np.array([0.5, -2.0, 7.0]), np.array([10.0, 20.0])
        y, dx = np.zeros(layout.n_signals), np.zeros(3)
        functions["signals_into"](0.0, x, u, (), y, None)
        assert y[7:9].tolist() == [10.5, 18.0]
        functions["updates_into"](0.0, x, u, (), y, None, dx)
        assert dx.tolist() == [3.0, -3.0, 0.0]
        assert functions["hold_into"](1, 0.0, x, u, (), y, None, None) is False  # no hit
        assert functions["hold_into"](4, 0.0, x, u, (), y, None, None) is True
        assert x.tolist() == [0.5, -2.0, 0.5]


def test_inputs_over_time_replace_the_loops_vector(model):
    layout = make_layout(model, 1e-3)
    engine = PythonEngine(layout, inputs=lambda t: np.array([t, 2 * t]))
    y = np.zeros(layout.n_signals)
    engine.loop_functions()["signals_into"](0.25, layout.initial_state(), np.zeros(2), (),
                                            y, None)
    assert y[9:].tolist() == [0.25, 0.5] and y[7:9].tolist() == [1.25, 2.5]


# -- a block whose arithmetic fails -----------------------------------------------------

class ExpOfInput(Primitive):
    """y = exp(u) with math.exp: raises OverflowError in Python for u > 709.78, gives
    inf compiled (numba's math.exp)."""

    type_name = "test_exp_of_input"
    inputs = (Signal("u"),)
    outputs = (Signal("y", feedthrough=("u",)),)
    params = (Parameter("scale", 1.0),)

    @staticmethod
    def output(t, x, u, p, y):
        y[0] = math.exp(p.scale * u[0])


OVERFLOW = """\
diagram: overflow
blocks:
  clock: {type: clock}
  exp: {type: test_exp_of_input, scale: 1.0e4}
  total: {type: integrator}
wires:
  - clock.y -> exp.u
  - exp.y -> total.u
solver: {method: ode5, step: 1.0e-3, stop_time: 0.2}
log: [exp.y, total.y]
"""


@pytest.fixture
def exp_block():
    """The block type registered for one test only (the registry is global)."""
    register(ExpOfInput)
    yield ExpOfInput
    unregister(ExpOfInput.type_name)


def test_an_overflow_ends_every_engine_the_same_way(tmp_path, exp_block):
    """exp(1e4 t) overflows once 1e4 t > ln(1.8e308) = 709.78, at t = 0.070978 s:
    inside the step from 0.070 s, whose stages see inf; the state goes non-finite and
    the next step start, t = 0.071 s, ends the run as nonfinite on every engine."""
    path = tmp_path / "overflow.yaml"
    path.write_text(OVERFLOW)
    model = load_model(path)
    runs = {engine: simulate(model, engine=engine)
            for engine in ("python", "reference", "compiled")}
    for engine, result in runs.items():
        assert result.engine == engine
        assert result.stop_reason == "nonfinite", (engine, result.message)
        assert result.stop_time == 71 * 1e-3, engine        # n * step, exactly
        assert "'total'" in result.message or "'exp'" in result.message, result.message
        assert "\n" not in result.message


def test_overflow_at_the_start_is_a_clean_stop_without_warnings(tmp_path):
    """constant 1e300 through gain 1e300 is inf at t = 0 (issue 11): every engine ends
    there as nonfinite naming the gain, and numpy's RuntimeWarning is not shown."""
    import warnings
    path = tmp_path / "huge.yaml"
    path.write_text("""\
diagram: huge
blocks:
  big: {type: constant, value: 1.0e300}
  times: {type: gain, K: 1.0e300}
  total: {type: integrator}
wires:
  - big.y -> times.u
  - times.y -> total.u
solver: {method: ode5, step: 1.0e-3, stop_time: 0.01}
log: [times.y]
""")
    model = load_model(path)
    for engine in ("python", "reference", "compiled"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")          # any warning fails the test
            result = simulate(model, engine=engine)
        assert (result.stop_reason, result.stop_time) == ("nonfinite", 0.0), engine
        assert "block 'times'" in result.message and "t = 0 s" in result.message, engine
