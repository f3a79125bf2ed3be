"""Linearization, step and Bode analyses of diagrams with solved algebraic loops,
against closed forms computed with python-control.

The diagram: a lag 1/(s + 1) whose error feeds back on itself through a gain k,
``e = r - y - k e`` (an algebraic loop), ``y = e / (s + 1)``. Solved, ``e = (r - y) /
(1 + k)``, so

    Y/R = 1 / ((1 + k)(s + 1) + 1),        E/R = (s + 1) / ((1 + k)(s + 1) + 1),

with k = 3: ``1 / (4 s + 5)`` (a pole at -1.25, DC gain 0.2) and ``(s + 1) / (4 s + 5)``.

Tolerance 1e-8 for the linearization: ``control.linearize`` takes forward differences
of step 1e-6 about the operating point (zero here); the system is linear, so the
quotients are exact but for round-off (~1e-16 relative) and the error of the loop's
solve, at most 1e-15 (1 + |z|) at LINEARIZATION_TOLERANCE, divided by the step:
2e-9 at most (a linear loop is solved to round-off in one Newton step, so in fact
~1e-10 at worst).
"""

import json

import control as ct
import numpy as np
import pytest

import beltsync
from beltsync.analysis.frequency import loop_system
from beltsync.analysis.linearize import LINEARIZATION_TOLERANCE, linearize_model
from beltsync.analysis.overlay import AnalysisError
from beltsync.diagram.resolve import load_model
from cli_run import run_cli

LIN_TOL = 1e-8                 # the module docstring's reason
K = 3.0

LAG = """\
diagram: lag_loop
parameters: {k: 3}
inputs:
  r: [e.u1]
outputs:
  y: plant.y
  e: e.y
blocks:
  e: {type: sum, signs: "+--"}
  g: {type: gain, K: k}
  plant: {type: transfer_function, num: [1], den: [1, 1]}
wires: [e.y -> g.u, g.y -> e.u2, plant.y -> e.u3, e.y -> plant.u]
algebraic_loops:
  - signal: e.y
solver: {method: ode5, step: 0.01, stop_time: 8}
log: [plant.y, e.y]
"""

# y + y^3 = 2 + r: no state, a nonlinear loop; at r = 0, y = 1 and dy/dr = 1/4
CUBIC = """\
diagram: cubic_loop
inputs:
  r: [s.u3]
outputs:
  y: s.y
blocks:
  two: {type: constant, value: 2}
  s: {type: sum, signs: "+-+"}
  cube: {type: product, ops: "***"}
wires:
  - two.y -> s.u1
  - cube.y -> s.u2
  - {from: s.y, to: [cube.u1, cube.u2, cube.u3]}
algebraic_loops:
  - signal: s.y
"""

Y_EXACT = ct.tf([1.0], [1 + K, 2 + K])            # (1 + k)(s + 1) + 1
E_EXACT = ct.tf([1.0, 1.0], [1 + K, 2 + K])
OMEGA = np.logspace(-2, 2, 9)


@pytest.fixture
def lag(tmp_path):
    path = tmp_path / "lag.yaml"
    path.write_text(LAG)
    return path


def _response(system, omega):
    return np.asarray(system(1j * omega)).reshape(-1)


def test_linearize_is_the_closed_form(lag):
    linear = beltsync.load(lag).linearize()
    assert list(linear.input_labels) == ["r"]
    assert list(linear.output_labels) == ["y", "e"]
    assert list(linear.state_labels) == ["plant_x"]       # the nested system's name
    np.testing.assert_allclose(linear.poles(), [-(2 + K) / (1 + K)], rtol=0, atol=LIN_TOL)
    for row, exact in ((0, Y_EXACT), (1, E_EXACT)):
        got = _response(linear[row, 0], OMEGA)
        np.testing.assert_allclose(got, _response(exact, OMEGA), rtol=0, atol=LIN_TOL)


def test_model_system_of_a_loop_diagram_solves_the_loop(lag):
    """``Model.system()`` of a diagram with a marked loop is the system the analyses
    use: python-control simulates it, and its step response from rest is the closed
    form's, y(t) = 0.2 (1 - exp(-1.25 t)). Tolerance 1e-9: python-control's
    ``input_output_response`` integrates with solve_ivp's RK45 at rtol 1e-10, atol
    1e-12, whose local errors add up to about 1e-11 over 4 s of a pole at -1.25
    (measured 3.9e-12), and the loop is solved to 1e-15 (1 + |e|) at every
    evaluation; a wrong loop gain would be off by 1e-2 or more."""
    system = beltsync.load(lag).system()
    assert list(system.input_labels) == ["r"]
    assert list(system.output_labels) == ["y", "e"]
    t = np.linspace(0.0, 4.0, 41)
    response = ct.input_output_response(system, t, np.ones_like(t), X0=[0.0],
                                        solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    exact = 1.0 / (2 + K) * (1.0 - np.exp(-(2 + K) / (1 + K) * t))
    np.testing.assert_allclose(response.outputs[0], exact, rtol=0, atol=1e-9)
    # e = (r - y) / (1 + k), solved at each output time
    np.testing.assert_allclose(response.outputs[1], (1.0 - exact) / (1 + K), rtol=0,
                               atol=1e-9)


def test_a_nonlinear_loop_at_an_operating_point_off_zero(tmp_path):
    """y + y^3 = 2 + r linearized at r = 0 (y = 1): control.linearize's D is the
    forward quotient (y(1e-6) - y(0)) / 1e-6, computed here from the cubic's real root
    by numpy (companion-matrix eigenvalues, ~1e-16); the solve's error adds at most
    2 * 1e-15 * 2 / 1e-6 = 4e-9, within LIN_TOL. With the diagram's own tolerance
    1e-12 it could be 4e-6 (the reason for LINEARIZATION_TOLERANCE)."""
    path = tmp_path / "cubic.yaml"
    path.write_text(CUBIC)
    linear = linearize_model(load_model(path))
    assert LINEARIZATION_TOLERANCE == 1e-15

    def root(c):
        roots = np.roots([1.0, 0.0, 1.0, -c])
        return float(roots[np.argmin(np.abs(roots.imag))].real)
    eps = 1e-6                                   # control.linearize's default
    quotient = (root(2 + eps) - root(2)) / eps
    assert root(2) == pytest.approx(1.0, abs=1e-15)
    assert abs(quotient - 0.25) < 1e-7           # 1/4 + y'' eps / 2 (y'' = -3/32)
    assert abs(float(linear.D[0, 0]) - quotient) < LIN_TOL


def test_a_loop_unsolvable_at_python_controls_first_pass(tmp_path):
    """y = sqrt(y + 20 + r - 10): at r = 0, y = (1 + sqrt 41) / 2 and dy/dr = 1 /
    (2 y - 1) (from y^2 = y + 10 + r). The 20 reaches the loop through a sum, so
    python-control's first pass asks for sqrt(y - 10) (no root; the solve's failure
    there is passed over). Bound 2e-8: the forward quotient's truncation |y''| eps / 2
    = 2 eps / (2 y - 1)^3 / 2 = 3.8e-9, its round-off 2.2e-16 * 3.7 / eps = 8e-10, the
    solve's 2 * 1e-15 (1 + y) / (1 - 1 / (2 y)) / eps = 1.1e-8."""
    path = tmp_path / "sqrt.yaml"
    path.write_text("""\
diagram: sqrt_loop
inputs:
  r: [e.u2]
outputs:
  y: c.y
blocks:
  c: {type: math_function, function: sqrt}
  m: {type: constant, value: 10}
  d: {type: sum, signs: '+-+'}
  twenty: {type: constant, value: 20}
  e: {type: sum, signs: "++"}
wires: [c.y -> d.u1, m.y -> d.u2, twenty.y -> e.u1, e.y -> d.u3, d.y -> c.u]
algebraic_loops:
  - signal: c.y
""")
    linear = linearize_model(load_model(path))
    y = (1 + np.sqrt(41)) / 2
    assert abs(float(linear.D[0, 0]) - 1 / (2 * y - 1)) < 2e-8


def test_step_command_is_the_closed_form(lag):
    status, out, err = run_cli("step", lag, "--json")
    assert status == 0 and err == ""
    report = json.loads(out)
    assert report["poles"][0]["real"] == pytest.approx(-(2 + K) / (1 + K), abs=LIN_TOL)
    assert report["dc_gain"][0][0] == pytest.approx(1 / (2 + K), abs=LIN_TOL)
    # the nonlinear diagram (python engine, the loop solved at every stage) follows
    # the linear response: it is linear
    assert report["nonlinear"]["max_deviation"] < 1e-9
    analysis = beltsync.load(lag).step(nonlinear=False)
    series = analysis.report["series"]
    exact = ct.step_response(Y_EXACT, series["time"]).outputs
    np.testing.assert_allclose(series["linear"][0, 0], exact, rtol=0, atol=LIN_TOL)
    # control.step_info on the closed form at the same time points
    info = ct.step_info(Y_EXACT, T=series["time"])
    metrics = analysis.step_metrics[0][0]
    for key, name in (("rise_time", "RiseTime"), ("settling_time", "SettlingTime")):
        # the metrics are read off the time grid: equal unless the 1e-8 error moves
        # a crossing across a grid point (not for these)
        assert metrics[key] == pytest.approx(info[name], abs=1e-12)


def test_bode_command_is_the_closed_form(lag):
    status, out, err = run_cli("bode", lag, "--json")
    assert status == 0 and err == ""
    analysis = beltsync.load(lag).bode(omega=OMEGA)
    magnitude = analysis.magnitude                 # (output, input, omega)
    for row, exact in ((0, Y_EXACT), (1, E_EXACT)):
        np.testing.assert_allclose(magnitude[row, 0], np.abs(_response(exact, OMEGA)),
                                   rtol=0, atol=LIN_TOL)
        phase = np.degrees(np.angle(_response(exact, OMEGA)))
        # the phase of values of size >= 0.05: LIN_TOL / 0.05 rad, in degrees
        np.testing.assert_allclose(analysis.phase[row, 0], phase, rtol=0,
                                   atol=np.degrees(LIN_TOL / 0.05))


@pytest.mark.parametrize("break_at, exact", [
    # broken at the plant's output: e = -loop_in / (1 + k), y = e / (s + 1), so
    # L = 1 / ((1 + k)(s + 1))
    ("plant.y", ct.tf([1.0], [1 + K, 1 + K])),
    # broken on the algebraic loop itself (g and the plant read loop_in, the loop is
    # cut): e = -k loop_in - loop_in / (s + 1), L = k + 1 / (s + 1)
    ("e.y", ct.tf([K, K + 1], [1.0, 1.0])),
])
def test_loop_margins_of_a_loop_diagram(lag, break_at, exact):
    L, info = loop_system(load_model(lag), break_at)
    np.testing.assert_allclose(_response(L, OMEGA), _response(exact, OMEGA), rtol=0,
                               atol=LIN_TOL)
    margins = beltsync.load(lag).margins(break_at)
    gm, pm, _, _, w_gain, _ = ct.stability_margins(exact)
    if np.isfinite(w_gain):
        assert margins["gain_crossover"] == pytest.approx(w_gain, rel=1e-6)
        assert margins["phase_margin"] == pytest.approx(pm, rel=1e-6)
    assert margins["closed_loop_stable"]


def test_a_loop_that_does_not_converge_is_one_line(tmp_path):
    """y = 2 - 2 sign(y) + r has no solution: the linearization cannot evaluate the
    diagram, said in one line naming the loop (status 2)."""
    text = CUBIC.replace("cube: {type: product, ops: \"***\"}",
                         "n: {type: sign}\n  cube: {type: gain, K: 2}").replace(
        "- {from: s.y, to: [cube.u1, cube.u2, cube.u3]}",
        "- s.y -> n.u\n  - n.y -> cube.u")
    path = tmp_path / "none.yaml"
    path.write_text(text)
    status, out, err = run_cli("step", path)
    assert status == 2 and out == ""
    assert err == (f"beltsync: {path}: the linearization cannot evaluate the diagram: "
                   "algebraic loop torn at s.y (blocks cube, n, s) did not converge within "
                   "50 Newton iterations (tolerance 1e-12; largest residual 2) at "
                   "t = 0 s\n")
    status, out, err2 = run_cli("bode", path)
    assert status == 2 and err2 == err
    # the margins alone (the CLI gives the response's line first)
    with pytest.raises(AnalysisError, match=r": the loop analysis cannot evaluate the "
                                            r"diagram: algebraic loop torn at s\.y"):
        loop_system(load_model(path), "n.y")
