"""The API's arguments are checked where they enter: a wrong type is a TypeError and a
wrong value or shape a DiagramError, each naming the argument (issue 25, item 8),
never an error from inside the lower layers."""

from __future__ import annotations

import pytest

import beltsync
from beltsync import DiagramError

LOOP = """
diagram: loop
blocks:
  k: {type: gain, K: -1}
  x: {type: integrator, initial: 1}
wires: [x.y -> k.u, k.y -> x.u]
solver: {method: ode1, step: 0.1, stop_time: 0.5}
log: [x.y]
"""


@pytest.fixture(scope="module")
def loop():
    return beltsync.load(LOOP)


@pytest.mark.parametrize("kwargs, kind, name", [
    ({"set": "k=1"}, TypeError, "set"),
    ({"set": {1: 2}}, TypeError, "set"),
    ({"library": 5}, TypeError, "library"),
    ({"library": [5]}, TypeError, "library"),
    ({"allow_paths": 5}, TypeError, "allow_paths"),
    ({"allow_paths": ["/no/such/folder"]}, DiagramError, "allow-path"),
])
def test_load_names_a_bad_argument(kwargs, kind, name):
    with pytest.raises(kind, match=name):
        beltsync.load(LOOP, **kwargs)


def test_load_refuses_a_source_of_no_kind():
    with pytest.raises(TypeError, match="source"):
        beltsync.load(5)


def test_linearize_without_states_names_them(loop):
    with pytest.raises(DiagramError, match="point: .*'states'"):
        loop.linearize(point={})
    with pytest.raises(TypeError, match="point must be a dict"):
        loop.linearize(point=[1.0])
    with pytest.raises(DiagramError, match=r"point\['states'\]: expected 1 numbers"):
        loop.linearize(point={"states": [0.0, 0.0]})


def test_a_linearization_without_inputs_is_refused_in_one_line(loop):
    # python-control cannot hold a StateSpace with states and no inputs
    with pytest.raises(DiagramError, match="inputs: a linearization needs at least one "
                       "input"):
        loop.linearize(point={"states": [0.3]})


@pytest.mark.parametrize("kwargs, kind, name", [
    ({"engine": 3}, TypeError, "engine"),
    ({"engine": "fast"}, DiagramError, "engine"),
    ({"solver": 4}, TypeError, "solver"),
    ({"step": "0.1"}, TypeError, "step"),
    ({"step": -1.0}, DiagramError, "step"),
    ({"stop_time": float("nan")}, DiagramError, "stop_time"),
    ({"seed": 1.5}, TypeError, "seed"),
    ({"seed": -1}, DiagramError, "seed"),
    ({"inputs": [1.0, 2.0]}, DiagramError, "inputs"),
    ({"inputs": "x"}, TypeError, "inputs"),
    ({"progress": 3}, TypeError, "progress"),
])
def test_simulate_names_a_bad_argument(loop, kwargs, kind, name):
    with pytest.raises(kind, match=name):
        loop.simulate(engine=kwargs.pop("engine", "python"), **kwargs)


@pytest.mark.parametrize("kwargs, kind, name", [
    ({"seeds": 3}, TypeError, "seeds"),
    ({"seeds": [1, "2"]}, TypeError, r"seeds\[1\]"),
    ({"set": {"k.K": 1}}, TypeError, "set"),
    ({"set": [{"k.K": 1}, 5]}, TypeError, r"set\[1\]"),
    ({"seeds": [1, 2], "set": [{}]}, DiagramError, "seeds has 2"),
    ({"log": "yes"}, TypeError, "log"),
])
def test_simulate_batch_names_a_bad_argument(loop, kwargs, kind, name):
    with pytest.raises(kind, match=name):
        loop.simulate_batch(engine="python", **kwargs)


@pytest.mark.parametrize("method, kwargs, kind, name", [
    ("step", {"small_step": "x"}, TypeError, "small_step"),
    ("step", {"engine": "fast"}, DiagramError, "engine"),
    ("step", {"nonlinear": 1}, TypeError, "nonlinear"),
    ("bode", {"omega": "x"}, TypeError, "omega"),
    ("bode", {"omega": [1.0, -2.0]}, DiagramError, "omega"),
    ("bode", {"break_at": 7}, TypeError, "break_at"),
    ("margins", {"break_at": 7}, TypeError, "break_at"),
    ("draw", {"path": 5}, TypeError, "path"),
    ("draw", {"bands": 0}, DiagramError, "bands"),
    ("draw", {"max_aspect": "wide"}, TypeError, "max_aspect"),
])
def test_analyses_name_a_bad_argument(loop, method, kwargs, kind, name):
    with pytest.raises(kind, match=name):
        getattr(loop, method)(**kwargs)


LAG = """
diagram: lag
blocks:
  plant: {type: transfer_function, num: [1], den: [0.5, 1]}
inputs: {u: plant.u}
outputs: {y: plant.y}
solver: {method: ode1, step: 0.1, stop_time: 0.3}
log: [plant.y]
"""


def test_a_step_analysis_whose_stop_time_is_off_the_step_grid():
    """Found by make fuzz: stop_time 0.75 with a step of 0.1 s ends the nonlinear run
    with a shorter step, and python-control's step_response refused the unequal times
    (a ValueError from deep inside). The comparison is now made on the grid: Euler on
    y' = (u - y) / 0.5, step 0.1, gives 1 - 0.8**n against 1 - exp(-0.2 n), farthest
    apart at n = 5 (|0.8**5 - exp(-1)| = 0.040199; n = 4 and 6 give 0.0397, 0.0390)."""
    import math
    analysis = beltsync.load(LAG).step(stop_time=0.75, engine="python")
    deviation = analysis.summary()["nonlinear"]["max_deviation"]
    # the linear response is python-control's matrix exponential: round-off only
    assert deviation == pytest.approx(abs(0.8 ** 5 - math.exp(-1)), abs=1e-9)
