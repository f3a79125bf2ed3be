"""Algebraic loops solved by Newton's method (``algebraic_loops:``), on the python,
compiled and reference engines, against closed forms and independent root finders.

Tolerances: a loop converges when ``|F(z) - z| <= tol (1 + |z|)`` with ``tol = 1e-12``
(the default); the error of ``z`` is then at most that residual divided by
``|1 - dF/dz|`` (>= 1 for every loop here), so ``1e-12 (1 + |y|)`` bounds it; the
reference root finders add at most their own xtol (2e-15)."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from beltsync.diagram.resolve import load_model
from beltsync.sim.batch import simulate_batch
from beltsync.sim.run import simulate
from cli_run import run_cli

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "diagrams" / "examples" / "algebraic_loop.yaml"
TOL = 1e-12           # the loops' (default) tolerance
DOTTIE = 0.7390851332151607   # the root of y = cos y (tests/data/README.md)

# y = u - k y with u a ramp: y = u / (1 + k) at every step
LINEAR = """\
diagram: linear_loop
parameters: {k: 3}
blocks:
  u: {type: ramp, slope: 2, initial: -1}
  s: {type: sum, signs: "+-"}
  g: {type: gain, K: k}
wires: [u.y -> s.u1, s.y -> g.u, g.y -> s.u2]
algebraic_loops:
  - signal: s.y
solver: {method: ode5, step: 0.01, stop_time: 1}
log: [u.y, s.y]
"""

# two loops in one diagram: y + y^3 = u (u a ramp) and v = w - K v (two elements)
TWO_LOOPS = """\
diagram: two_loops
blocks:
  u: {type: ramp, slope: 1.5}
  s: {type: sum, signs: "+-"}
  cube: {type: product, ops: "***"}
  w: {type: constant, value: [1, 2]}
  sv: {type: sum, signs: "+-", size: 2}
  K: {type: gain, K: [[1, 2], [0.5, 3]]}
wires:
  - u.y -> s.u1
  - cube.y -> s.u2
  - {from: s.y, to: [cube.u1, cube.u2, cube.u3]}
  - w.y -> sv.u1
  - sv.y -> K.u
  - K.y -> sv.u2
algebraic_loops:
  - signal: s.y
  - signal: K.y
solver: {method: ode5, step: 0.01, stop_time: 2}
log: [u.y, s.y, sv.y]
"""

# y + y^3 = u alone, u rising from 1 to 11 over 2 s
CUBE = """\
diagram: cube
blocks:
  u: {type: ramp, slope: 5, initial: 1}
  s: {type: sum, signs: "+-"}
  cube: {type: product, ops: "***"}
wires:
  - u.y -> s.u1
  - cube.y -> s.u2
  - {from: s.y, to: [cube.u1, cube.u2, cube.u3]}
algebraic_loops:
  - signal: s.y
solver: {method: ode5, step: 0.01, stop_time: 2}
log: [u.y, s.y]
"""

# y = 1 - 2 sign(y) has no solution: Newton jumps between -1 and 3 for ever
NO_SOLUTION = """\
diagram: no_solution
blocks:
  one: {type: constant, value: 1}
  s: {type: sum, signs: "+-"}
  n: {type: sign}
  g: {type: gain, K: 2}
  x: {type: integrator}
wires: [one.y -> s.u1, s.y -> n.u, n.y -> g.u, g.y -> s.u2, one.y -> x.u]
algebraic_loops:
  - signal: s.y
solver: {method: ode5, step: 0.1, stop_time: 1}
log: [s.y, x.y]
"""


@pytest.fixture
def write(tmp_path):
    def _write(name, text):
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write


@pytest.mark.parametrize("engine", ["python", "compiled", "reference"])
def test_linear_loop_is_u_over_one_plus_k(write, engine):
    result = simulate(load_model(write("d.yaml", LINEAR)), engine=engine)
    assert result.stop_reason == "stop_time" and result.engine == engine
    u, y = result.signals["u.y"], result.signals["s.y"]
    assert np.all(np.abs(y - u / 4) <= TOL * (1 + np.abs(y)))


def test_dottie_number(write):
    text = """\
diagram: dottie
blocks:
  c: {type: math_function, function: cos}
wires: [c.y -> c.u]
algebraic_loops:
  - signal: c.y
solver: {method: ode1, step: 0.5, stop_time: 1}
log: [c.y]
"""
    result = simulate(load_model(write("d.yaml", text)), engine="python")
    assert result.stop_reason == "stop_time"
    # |z - z*| <= |r| / |1 + sin z*| <= 1e-12 (1 + 0.74) / 1.67 < 1.1e-12
    assert np.all(np.abs(result.signals["c.y"] - DOTTIE) < 1.1e-12)


def _check_two_loops(result):
    u, y, v = result.signals["u.y"], result.signals["s.y"], result.signals["sv.y"]
    for ui, yi in zip(u, y):
        root = brentq(lambda z: z + z ** 3 - ui, -10, 10, xtol=1e-15, rtol=1e-15)
        assert abs(yi - root) <= TOL * (1 + abs(root)) + 2e-15
    # an independent linear solve: (I + K) v = w
    exact = np.linalg.solve(np.eye(2) + np.array([[1, 2], [0.5, 3]]), [1, 2])
    assert np.all(np.abs(v - exact) <= TOL * (1 + np.abs(exact)))


def test_two_loops_nonlinear_and_vector_python(write):
    result = simulate(load_model(write("d.yaml", TWO_LOOPS)), engine="python")
    assert result.stop_reason == "stop_time"
    _check_two_loops(result)


def test_two_loops_reference(write):
    """The reference engine solves each loop from z = 0 at every evaluation (python-
    control's passes), the python engine from its last solution: both within the
    tolerance of the roots (checked by _check_two_loops), so within 2 tol (1 + |y|)
    of each other."""
    model = load_model(write("d.yaml", TWO_LOOPS))
    reference = simulate(model, engine="reference")
    python = simulate(model, engine="python")
    assert reference.engine == "reference" and reference.stop_reason == "stop_time"
    _check_two_loops(reference)
    for label in python.signals:
        a, b = reference.signals[label], python.signals[label]
        assert np.all(np.abs(a - b) <= 2 * TOL * (1 + np.abs(b)))


def test_two_loops_compiled_agrees_with_python(write):
    model = load_model(write("d.yaml", TWO_LOOPS))
    python, compiled = simulate(model, engine="python"), simulate(model, engine="compiled")
    assert compiled.engine == "compiled"
    _check_two_loops(compiled)
    for label in python.signals:
        # without states the compiled engine solves these loops at step starts only,
        # the python engine at every solver stage too (it evaluates every signal
        # there): their warm starts differ, so each is within the tolerance of the
        # root, not equal; 2 tol (1 + |y|) bounds the difference
        a, b = compiled.signals[label], python.signals[label]
        assert np.all(np.abs(a - b) <= 2 * TOL * (1 + np.abs(b)))


def test_example_compiled_equals_python():
    """With a state the loop is solved at every stage on both engines, from the same
    warm starts, with the same arithmetic: the results agree to round-off."""
    model = load_model(EXAMPLE)
    python, compiled = simulate(model, engine="python"), simulate(model, engine="compiled")
    assert compiled.engine == "compiled"
    for label in python.signals:
        np.testing.assert_allclose(compiled.signals[label], python.signals[label],
                                   rtol=0, atol=1e-15)


def test_loop_through_a_composite(write):
    write("gain_box.yaml", """\
block: gain_box
parameters: {K: 3}
inputs: {u: [inner.u]}
outputs: {y: inner.y}
blocks:
  inner: {type: gain, K: K}
""")
    text = (LINEAR.replace("g: {type: gain, K: k}", "g: {type: gain_box, K: k}")
            .replace("- signal: s.y", "- signal: g.y"))
    result = simulate(load_model(write("d.yaml", text)), engine="python")
    u, y = result.signals["u.y"], result.signals["s.y"]
    assert np.all(np.abs(y - u / 4) <= TOL * (1 + np.abs(y)))


@pytest.mark.parametrize("engine", ["python", "compiled", "reference"])
def test_example_with_a_state_is_the_closed_form(engine):
    """diagrams/examples/algebraic_loop.yaml: x' = e, e = r - x - a e, so
    x = 1 - exp(-t/4), e = exp(-t/4) / 4 (r = 1, a = 3). The reference engine (about
    1.5 ms a step) runs the first 2 s of the 8."""
    stop = 2.0 if engine == "reference" else 8.0
    result = simulate(load_model(EXAMPLE), engine=engine, stop_time=stop)
    t, x, e = result.time, result.signals["plant.y"], result.signals["error.y"]
    assert result.stop_reason == "stop_time" and t[-1] == stop and result.engine == engine
    # ODE5 at h/tau = 2.5e-4: local error ~ (h/tau)^6, far below the loop's tolerance;
    # e's error: the loop's, <= 1e-12 (1 + e) / (1 + a), with x's error below it
    assert np.max(np.abs(x - (1 - np.exp(-t / 4)))) < 1e-12
    assert np.max(np.abs(e - np.exp(-t / 4) / 4)) <= TOL * 1.25 / 4 + 1e-13
    assert np.allclose(result.signals["feedback.y"], 3 * e, rtol=0, atol=1e-15)


@pytest.mark.parametrize("engine", ["python", "compiled", "reference"])
@pytest.mark.parametrize("read", [False, True])
def test_no_solution_ends_the_run_as_failed(write, engine, read):
    """`read`: the integrator reads the loop's signal, so on the reference engine the
    NaN of the failed solve reaches another block's input and python-control's passes
    never settle ("algebraic loop detected"; the engine then evaluates the diagram with
    the blocks' own functions, where the solve fails the same way); without, the
    passes settle with the NaN in the loop's outputs only."""
    text = NO_SOLUTION.replace("one.y -> x.u]", "s.y -> x.u]") if read else NO_SOLUTION
    result = simulate(load_model(write("d.yaml", text)), engine=engine)
    assert result.stop_reason == "failed" and result.engine == engine
    assert result.message == ("algebraic loop torn at s.y (blocks g, n, s) did not "
                              "converge within 50 Newton iterations (tolerance 1e-12; "
                              "largest residual 4) at t = 0 s")


def test_max_iterations_and_nonfinite_residuals(write):
    text = """\
diagram: dottie
blocks:
  c: {type: math_function, function: cos}
wires: [c.y -> c.u]
algebraic_loops:
  - signal: c.y
    max_iterations: 1
solver: {method: ode1, step: 0.5, stop_time: 1}
log: [c.y]
"""
    result = simulate(load_model(write("d.yaml", text)), engine="python")
    # from z = 0 one Newton step gives z = 1, residual cos 1 - 1 = -0.46
    assert result.stop_reason == "failed"
    assert "did not converge within 1 Newton iterations" in result.message
    assert "largest residual 0.46" in result.message
    # y = sqrt(y - 10): not finite at the first guess z = 0
    text = text.replace("cos", "sqrt").replace("wires: [c.y -> c.u]",
                                              "  m: {type: constant, value: 10}\n"
                                              "  d: {type: sum, signs: '+-'}\n"
                                              "wires: [c.y -> d.u1, m.y -> d.u2, "
                                              "d.y -> c.u]")
    result = simulate(load_model(write("e.yaml", text)), engine="python")
    assert result.stop_reason == "failed"
    assert result.message == ("algebraic loop torn at c.y (blocks c, d) gave a "
                              "non-finite residual after 0 Newton iterations at t = 0 s")


def test_cli_failed_is_exit_three(write):
    path = write("d.yaml", NO_SOLUTION)
    status, out, err = run_cli("simulate", path, "--engine", "python")
    assert status == 3
    assert err == (f"beltsync: {path}: the run ended with failed: algebraic loop torn at "
                   "s.y (blocks g, n, s) did not converge within 50 Newton iterations "
                   "(tolerance 1e-12; largest residual 4) at t = 0 s\n")
    status, out, err = run_cli("simulate", path, "--engine", "python", "--json")
    assert status == 0 and err == ""
    assert json.loads(out)["stop_reason"] == "failed"


def test_reference_engine_cli_solves_the_loop():
    status, out, err = run_cli("simulate", EXAMPLE, "--engine", "reference",
                               "--stop-time", "0.5", "--json")
    assert status == 0 and err == ""
    summary = json.loads(out)
    assert summary["stop_reason"] == "stop_time" and summary["path"] == "reference"


def test_reference_engine_nonfinite_residual(write):
    """y = sqrt(y - 10) is not finite at z = 0: the same failure as on the python
    engine (test_max_iterations_and_nonfinite_residuals)."""
    text = """\
diagram: root
blocks:
  c: {type: math_function, function: sqrt}
  m: {type: constant, value: 10}
  d: {type: sum, signs: '+-'}
wires: [c.y -> d.u1, m.y -> d.u2, d.y -> c.u]
algebraic_loops:
  - signal: c.y
solver: {method: ode1, step: 0.5, stop_time: 1}
log: [c.y]
"""
    result = simulate(load_model(write("d.yaml", text)), engine="reference")
    assert result.stop_reason == "failed"
    assert result.message == ("algebraic loop torn at c.y (blocks c, d) gave a "
                              "non-finite residual after 0 Newton iterations at t = 0 s")


def test_batch_runs_each_case(write):
    model = load_model(write("d.yaml", LINEAR))
    batch = simulate_batch(model, overrides=[{"k": "1"}, {"k": "4"}], engine="python")
    u_end = -1 + 2 * 1.0
    np.testing.assert_allclose(batch.final["s.y"], [u_end / 2, u_end / 5], rtol=0,
                               atol=TOL * 2)
    assert batch.stop_reason == ["stop_time", "stop_time"]


@pytest.mark.parametrize("engine", ["python", "compiled"])
def test_a_stop_condition_on_a_loop_state(tmp_path, engine):
    """The example stopped at x = 0.5: t = 4 ln 2, located inside its step on the
    solver's dense output (EVENT_XTOL 1e-14); the loop's signals there solved too."""
    text = EXAMPLE.read_text().replace("log:", "stop: {signal: plant.y, above: 0.5}\nlog:")
    path = tmp_path / "stopped.yaml"
    path.write_text(text)
    result = simulate(load_model(path), engine=engine)
    assert result.stop_reason == "condition"
    # ODE5's dense output is of lower order than its steps: 1e-12 s covers it at h = 1e-3
    assert abs(result.stop_time - 4 * np.log(2)) < 1e-12
    assert abs(result.signals["error.y"][-1] - 0.5 / 4) < 1e-12


@pytest.mark.parametrize("method", ["RK45", "LSODA"])
def test_variable_step_solvers_solve_the_loop(method):
    result = simulate(load_model(EXAMPLE), engine="python", solver=method, step=0.1)
    t, x = result.time, result.signals["plant.y"]
    assert result.stop_reason == "stop_time"
    # the diagram's rtol 1e-6, atol 1e-9 bound the solver's error well below 1e-5
    assert np.max(np.abs(x - (1 - np.exp(-t / 4)))) < 1e-5
    e = result.signals["error.y"]
    assert np.all(np.abs(e - (1 - x) / 4) <= TOL * (1 + e))


def test_auto_engine_runs_a_loop():
    result = simulate(load_model(EXAMPLE), engine="auto", stop_time=0.05)
    assert result.stop_reason == "stop_time"
    t = result.time
    np.testing.assert_allclose(result.signals["plant.y"], 1 - np.exp(-t / 4), rtol=0,
                               atol=1e-12)


def test_warm_starts_save_newton_steps(write, monkeypatch):
    """Each solve starts from the loop's previous solution. For y + y^3 = u, u rising
    from 1 to 11 (y from 0.68 to 2.09), a step of 0.01 s moves y by at most
    0.05 / (1 + 3 * 0.68^2) = 0.021 from the last solution, well within Newton's
    quadratic range: at most two steps, 1 + 2 * 2 = 5 evaluations of the loop per
    solve. From z = 0 every solve would take 7 or 8 steps
    (measured: 17.7 evaluations per solve on average)."""
    from beltsync.sim import loops
    calls = {"evaluate": 0, "solve": 0}
    evaluate, solve = loops.PythonLoop.evaluate, loops.PythonLoop.solve

    def counted_evaluate(self, *args):
        calls["evaluate"] += 1
        return evaluate(self, *args)

    def counted_solve(self, *args):
        calls["solve"] += 1
        return solve(self, *args)

    monkeypatch.setattr(loops.PythonLoop, "evaluate", counted_evaluate)
    monkeypatch.setattr(loops.PythonLoop, "solve", counted_solve)
    result = simulate(load_model(write("d.yaml", CUBE)), engine="python")
    assert result.stop_reason == "stop_time"
    assert calls["evaluate"] <= 5 * calls["solve"]


# a loop through one output of a block whose other output is read after the loop:
# ctl.error = theta_dot_cmd - theta_dot with theta_dot_cmd = c - 0.5 error, so
# error = (c - theta_dot) / 1.5; ctl.tau (from the same block) comes after the loop
PARTIAL = """\
diagram: partial
blocks:
  theta: {type: constant, value: [0.1, -0.2]}
  td: {type: constant, value: [1, 2]}
  c: {type: constant, value: [3, 5]}
  ctl: {type: computed_torque_pi}
  s: {type: sum, signs: "+-", size: 2}
  k: {type: gain, K: 0.5, size: 2}
wires:
  - theta.y -> ctl.theta
  - td.y -> ctl.theta_dot
  - c.y -> s.u1
  - ctl.error -> k.u
  - k.y -> s.u2
  - s.y -> ctl.theta_dot_cmd
algebraic_loops:
  - signal: ctl.error
solver: {method: ode5, step: 0.01, stop_time: 0.1}
log: [ctl.error, ctl.tau, s.y]
"""


def test_a_block_evaluated_in_and_after_its_loop(write):
    model = load_model(write("d.yaml", PARTIAL))
    assert flatten_order(model)[-1] == ("ctl", ("tau",))           # after the loop
    python, compiled = simulate(model, engine="python"), simulate(model, engine="compiled")
    reference = simulate(model, engine="reference")
    assert compiled.engine == "compiled" and reference.engine == "reference"
    exact = (np.array([3.0, 5.0]) - [1.0, 2.0]) / 1.5
    assert np.all(np.abs(python.signals["ctl.error"] - exact) <= TOL * (1 + exact))
    # theta_dot_cmd = c - 0.5 error, to the loop's tolerance
    assert np.max(np.abs(python.signals["s.y"] - (np.array([3, 5]) - 0.5 * exact))) < 1e-12
    # tau, from the same block after the loop: the same on both engines (the compiled
    # one evaluates the whole block again there, its torn output kept the solution)
    for label in python.signals:
        np.testing.assert_allclose(compiled.signals[label], python.signals[label],
                                   rtol=0, atol=1e-15)
    # the reference engine's cluster owns all of ctl (its tau computed after the
    # solve): a linear loop, solved from z = 0 in one Newton step to round-off, and
    # from the python engine's warm start within the tolerance: 2 tol (1 + |y|)
    for label in python.signals:
        a, b = reference.signals[label], python.signals[label]
        assert np.all(np.abs(a - b) <= 2 * TOL * (1 + np.abs(b))), label


def flatten_order(model):
    """The flat order with leaf paths in place of leaf indices."""
    from beltsync.diagram.flatten import flatten
    flat = flatten(model)
    return [entry if not isinstance(entry, tuple) else
            (flat.leaves[entry[0]].path, entry[1]) for entry in flat.order]


def test_example_reference_agrees_with_python():
    """Over 2 s of the example: the reference engine solves e from z = 0 (a linear
    loop: one Newton step, exact to round-off), the python engine from its last
    solution, accepted within tol (1 + e) of the root at its state, an error of
    e of at most tol 1.25 / 4 (|1 - dF/dz| = 1 + a = 4); x' = e integrates that to at
    most 2 s * tol 1.25 / 4, which moves e by a quarter of it."""
    model = load_model(EXAMPLE)
    reference = simulate(model, engine="reference", stop_time=2.0)
    python = simulate(model, engine="python", stop_time=2.0)
    dx = 2.0 * TOL * 1.25 / 4
    de = TOL * 1.25 / 4 + dx / 4
    assert np.max(np.abs(reference.signals["plant.y"] - python.signals["plant.y"])) <= dx
    assert np.max(np.abs(reference.signals["error.y"] - python.signals["error.y"])) <= de


# y = sqrt(y + 20 - 10): y^2 = y + 10, y = (1 + sqrt 41) / 2; the 20 arrives through a
# sum, so python-control's first pass (inputs not yet settled: zero) asks for
# y = sqrt(y - 10), which has no root
SQRT = """\
diagram: sqrt_loop
blocks:
  c: {type: math_function, function: sqrt}
  m: {type: constant, value: 10}
  d: {type: sum, signs: '+-+'}
  twenty: {type: constant, value: 20}
  e: {type: gain, K: 1}
wires: [c.y -> d.u1, m.y -> d.u2, twenty.y -> e.u, e.y -> d.u3, d.y -> c.u]
algebraic_loops:
  - signal: c.y
solver: {method: ode1, step: 0.5, stop_time: 1}
log: [c.y]
"""


def test_reference_engine_loop_unsolvable_at_the_first_pass(write):
    """The failed solve of the first pass leaves zeros, not NaN (which python-control
    would spread into every input), and the next passes solve the loop."""
    result = simulate(load_model(write("d.yaml", SQRT)), engine="reference")
    assert result.stop_reason == "stop_time"
    root = (1 + np.sqrt(41)) / 2
    # |1 - dF/dz| = 1 - 1 / (2 root) = 0.865: the error at most tol (1 + root) / 0.865
    assert np.all(np.abs(result.signals["c.y"] - root) <= TOL * (1 + root) / 0.86)


def test_reference_engine_solves_from_zero(write):
    """y = sqrt(y + u - 10), u falling from 20 to 9.85: warm-started, the python engine
    follows the root down (it exists for u >= 9.75); from z = 0, Newton's first step
    leaves the square root's domain once u is near 10 (at u = 10.1545: F(0) = 0.393,
    dF/dz - 1 = 0.27, z = -1.45), and the reference engine's run ends failed there."""
    text = """\
diagram: warm
blocks:
  u: {type: ramp, slope: -10.15, initial: 20}
  c: {type: math_function, function: sqrt}
  m: {type: constant, value: 10}
  d: {type: sum, signs: '+-+'}
wires: [c.y -> d.u1, m.y -> d.u2, u.y -> d.u3, d.y -> c.u]
algebraic_loops:
  - signal: c.y
solver: {method: ode1, step: 0.01, stop_time: 1}
log: [c.y, u.y]
"""
    model = load_model(write("d.yaml", text))
    python = simulate(model, engine="python")
    assert python.stop_reason == "stop_time"
    u, y = python.signals["u.y"], python.signals["c.y"]
    root = (1 + np.sqrt(1 + 4 * (u - 10))) / 2
    # |1 - dF/dz| = 1 - 1 / (2 y) >= 0.38 here (y >= 0.81): the error <= tol (1 + y) / 0.38
    assert np.all(np.abs(y - root) <= TOL * (1 + root) / 0.38)
    reference = simulate(model, engine="reference")
    assert reference.stop_reason == "failed"
    assert reference.message == ("algebraic loop torn at c.y (blocks c, d) gave a "
                                 "non-finite residual after 1 Newton iterations at "
                                 "t = 0.97 s")
