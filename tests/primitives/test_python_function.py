"""python_function: callables of the user's as a block, on every engine; diagrams that
name code are refused unless allowed; failures of the callables are one line."""

from __future__ import annotations

import sys
import textwrap

import numpy as np
import pytest

from beltsync.api import Diagram, load
from beltsync.errors import ParameterError
from beltsync.primitives.base import make_block
from beltsync.primitives.callables import CallableError

from cli_run import run_cli

USER_MODULE = '''\
import numpy as np


def lag_rate(t, x, u):
    """dx/dt = (u - x) / 0.5"""
    return np.array([(u[0] - x[0]) / 0.5])


def lag_output(t, x, u):
    return np.array([x[0], 2.0 * u[0]])


def fails(t, x, u):
    if t > 0.25:
        raise RuntimeError("the sensor table ran out")
    return np.array([u[0]])


def too_long(t, x, u):
    return np.array([u[0], u[0]])


def counter(t, x, u):
    """held: the number of hits so far"""
    return np.array([x[0] + 1.0])


def held_output(t, x, u):
    return np.array([x[0]])


NOT_COMPILABLE = {"gain": 3.0}


def uses_a_dict(t, x, u):
    return np.array([NOT_COMPILABLE["gain"] * u[0]])
'''

DIAGRAM = """\
diagram: user_lag
blocks:
  source: {{type: step, step_time: 0.0, final: 1.0}}
  lag: {{type: python_function, output: {output}, update: "user_blocks:lag_rate",
         inputs: 1, outputs: {outputs}, states: 1, feedthrough: true}}
wires:
  - source.y -> lag.u
solver: {{method: ode5, step: 0.01, stop_time: 0.5}}
log:
  y: lag.y
"""


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    (tmp_path / "user_blocks.py").write_text(USER_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    sys.modules.pop("user_blocks", None)


def diagram(folder, output='"user_blocks:lag_output"', outputs=2):
    path = folder / "user_lag.yaml"
    path.write_text(DIAGRAM.format(output=output, outputs=outputs))
    return path


def test_a_callable_from_python_is_a_block():
    block = make_block("python_function", "double", output=lambda t, x, u: 2.0 * u,
                       inputs=2, outputs=2)
    assert block.output(0.0, [], [1.5, -2.0]).tolist() == [3.0, -4.0]
    assert block.feedthrough_pairs() == [("y", "u")]


def test_a_diagram_that_names_code_is_refused_unless_allowed(user_module):
    path = diagram(user_module)
    status, out, err = run_cli("check", path)
    assert status == 2 and out == "" and err.count("\n") == 1
    assert "naming Python code to import is refused unless allowed" in err
    assert f"{path}:4: blocks.lag.output" in err
    assert "user_blocks" not in sys.modules           # nothing was imported
    status, out, err = run_cli("check", path, "--allow-python")
    assert status == 0 and err == ""


@pytest.mark.parametrize("engine", ["python", "reference"])
def test_the_lag_matches_its_analytic_response(user_module, engine):
    model = load(str(diagram(user_module)), allow_python=True)
    result = model.simulate(engine=engine)
    t = result.time
    # dx/dt = (1 - x) / 0.5 from 0: x = 1 - exp(-2 t); ode5's local error at h = 0.01
    # is of order (2 h)^6 / 720 ~ 1e-13, summed over 50 steps well below 1e-10
    np.testing.assert_allclose(result["y"][:, 0], 1.0 - np.exp(-2.0 * t), rtol=0, atol=1e-10)
    np.testing.assert_array_equal(result["y"][:, 1], np.full(t.size, 2.0))


def test_the_compiled_path_runs_the_callables_and_agrees(user_module):
    model = load(str(diagram(user_module)), allow_python=True)
    compiled = model.simulate(engine="compiled")
    python = model.simulate(engine="python")
    assert compiled.engine == "compiled"
    # the same arithmetic compiled: equal to round-off
    np.testing.assert_allclose(compiled["y"], python["y"], rtol=0, atol=1e-14)


def test_held_states_of_a_callable_update_at_the_hits():
    d = Diagram("count")
    d.add("count", "python_function", output=_held_output, hold=_counter, inputs=0,
          held=1, sample_time=0.1, feedthrough=False)
    d.solver("ode1", step=0.05, stop_time=0.5).log("count.y")
    result = d.load().simulate(engine="python")
    # hits at 0, 0.1, ..., each adding 1 to a count from 0: k + 1 after hit k
    expected = np.floor(result.time / 0.1 + 1e-9) + 1.0
    np.testing.assert_array_equal(result["count.y"].ravel(), expected)


def _counter(t, x, u):
    return np.array([x[0] + 1.0])


def _held_output(t, x, u):
    return np.array([x[0]])


@pytest.mark.parametrize("output, outputs, expected", [
    # the first time past 0.25 s the callable sees: ode5's second stage of the step
    # from 0.25 s, at 0.25 + h / 5
    ('"user_blocks:fails"', 1, "block 'lag' (python_function) at t = 0.252 s: output "
     "callable user_blocks:fails raised RuntimeError: the sensor table ran out"),
    ('"user_blocks:too_long"', 1, "block 'lag' (python_function) at t = 0 s: output "
     "callable user_blocks:too_long returned 2 values, expected 1"),
], ids=["raises", "wrong size"])
@pytest.mark.parametrize("engine", ["python", "compiled"])
def test_a_failing_callable_is_one_line_exit_3(user_module, output, outputs, expected,
                                               engine):
    path = diagram(user_module, output, outputs)
    status, out, err = run_cli("simulate", path, "--allow-python", "--engine", engine)
    assert status == 3 and out == ""
    *progress, last = err.splitlines()
    assert expected in last                   # one line; before it only the progress
    assert all("compiling the fast path" in line for line in progress)


@pytest.mark.parametrize("name, expected", [
    ('"user_blocks:no_such_function"', "cannot import it (AttributeError"),
    ('"no_such_module_here:f"', "cannot import it (ModuleNotFoundError"),
    ('"just_a_word"', "expected 'module:function'"),
])
def test_an_unknown_function_is_one_line_exit_2(user_module, name, expected):
    path = diagram(user_module, name, 1)
    status, out, err = run_cli("simulate", path, "--allow-python", "--out",
                               user_module / "out")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert expected in err and f"{path}:4: blocks.lag.output" in err
    assert not (user_module / "out").exists()        # nothing written


def test_auto_runs_a_callable_numba_cannot_compile_on_python_and_says_why(user_module):
    model = load(str(diagram(user_module, '"user_blocks:uses_a_dict"', 1)),
                 allow_python=True)
    told = []
    result = model.simulate(engine="auto", progress=told.append)
    assert result.engine == "python"
    assert any("running on the python engine: block 'lag' (python_function): numba "
               "cannot compile its output callable user_blocks:uses_a_dict" in line
               for line in told)
    np.testing.assert_array_equal(result["y"].ravel(), np.full(result.time.size, 3.0))


@pytest.mark.parametrize("params, message", [
    ({"states": 1}, "parameter 'states' = 1 needs parameter 'update'"),
    ({"held": 1, "hold": _counter}, "parameter 'sample_time' must be positive"),
    ({"inputs": -1}, "parameter 'inputs' = -1 must be at least 0"),
    ({"output": 3.0}, "expected a callable or 'module:function'"),
])
def test_bad_declarations_are_refused(params, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")):
        make_block("python_function", **{"output": _held_output, **params})


def test_callable_errors_are_run_trouble():
    assert CallableError.exit_status == 3
