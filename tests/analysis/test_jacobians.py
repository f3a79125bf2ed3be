"""A diagram's linearization assembled from its blocks' exact Jacobians against the
analytic one and control.linearize's forward differences; the transport delay's Pade
approximation in the loop margins; differences where a block has no Jacobian."""

from __future__ import annotations

import textwrap
import warnings

import control as ct
import numpy as np
import pytest

from beltsync.analysis.frequency import loop_analysis
from beltsync.analysis.linearize import (AnalysisError, analysis_system, is_assembled,
                                         linearize_model, operating_point)
from beltsync.diagram.resolve import load_model
from beltsync.primitives.base import make_block

TAU = 0.2          # the delay (s)
ORDER = 3          # its Pade order

NONLINEAR = f"""
diagram: nonlinear
inputs: {{r: [drive.u1]}}
outputs: {{x: lag.y, square: square.y, dot: dot.y, late: late.y}}
blocks:
  one: {{type: constant, value: 1.0}}
  drive: {{type: sum, signs: "++-"}}
  lag: {{type: transfer_function, num: [1.0], den: [1.0, 1.0]}}
  cubic: {{type: polynomial, coefficients: [0.1, 0.0, 0.2, 0.0]}}
  square: {{type: product, ops: "**"}}
  pair: {{type: mux, sizes: [1, 1]}}
  dot: {{type: dot_product, size: 2}}
  late: {{type: transport_delay, delay: {TAU}, pade_order: {ORDER}, sample_time: 0.01}}
wires: [one.y -> drive.u2, cubic.y -> drive.u3, drive.y -> lag.u, lag.y -> cubic.u,
        lag.y -> square.u1, lag.y -> square.u2,
        lag.y -> pair.u1, square.y -> pair.u2, pair.y -> dot.u1, pair.y -> dot.u2,
        lag.y -> late.u]
solver: {{method: ode4, step: 0.01, stop_time: 0.1}}
"""


def load(tmp_path, text, name="d"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text).lstrip())
    return load_model(path)


@pytest.fixture(scope="module")
def nonlinear(tmp_path_factory):
    model = load(tmp_path_factory.mktemp("jacobians"), NONLINEAR)
    system = analysis_system(model)
    point = operating_point(model, system)
    return model, system, point, linearize_model(model, point, system)


def test_assembled_is_the_analytic_linearization(nonlinear):
    model, _, point, linear = nonlinear
    assert is_assembled(model)
    # dx/dt = -x + r + 1 - (0.1 x^3 + 0.2 x): the equilibrium solves 0.1 x^3 + 1.2 x = 1
    roots = np.roots([0.1, 0.0, 1.2, -1.0])
    x = float(roots[np.isreal(roots)].real[0])
    # exact values at x: A = -1 - (0.3 x^2 + 0.2), B = 1; outputs x, x^2 and
    # x^2 + x^4 (d/dx: 1, 2x, 2x + 4x^3)
    index = list(linear.state_labels).index(
        next(s for s in linear.state_labels if s.startswith("lag")))
    A = linear.A[index, index]
    # 1e-9: the operating point is found by scipy's root to ~1e-12 in x, and the
    # matrices are exact algebra at it
    np.testing.assert_allclose(A, -1.0 - (0.3 * x ** 2 + 0.2), rtol=0, atol=1e-9)
    np.testing.assert_allclose(linear.B[index, 0], 1.0, rtol=0, atol=1e-15)
    rows = {name: list(linear.output_labels).index(name) for name in ("x", "square", "dot")}
    expected = {"x": 1.0, "square": 2 * x, "dot": 2 * x + 4 * x ** 3}
    for name, slope in expected.items():
        np.testing.assert_allclose(linear.C[rows[name], index], slope, rtol=0, atol=1e-9)
    assert not linear.D.any()


def test_assembled_agrees_with_control_linearize(nonlinear):
    _, system, point, linear = nonlinear
    differences = ct.linearize(system, np.array(point["states"]), np.array(point["inputs"]))
    # forward differences of step 1e-6 err by eps |f''| / 2 <~ 1e-6 * 3 here
    for exact, approx in zip((linear.A, linear.B, linear.C, linear.D),
                             (differences.A, differences.B, differences.C, differences.D)):
        np.testing.assert_allclose(exact, approx, rtol=0, atol=1e-5)


def test_the_delay_is_its_pade_form(nonlinear):
    _, _, point, linear = nonlinear
    x = np.array(point["outputs"])[0]
    lag = ct.tf([1.0], [1.0, 1.0 + 0.3 * x ** 2 + 0.2])     # the linearized lag
    pade = ct.tf(*ct.pade(TAU, ORDER))
    late = linear[list(linear.output_labels).index("late"), 0]
    for omega in (0.1, 1.0, 10.0):
        # the same rational function: round-off of the realisations (and 1e-9 of A)
        np.testing.assert_allclose(late(1j * omega), (lag * pade)(1j * omega), rtol=1e-8)


def test_product_jacobian_is_its_differences():
    block = make_block("product", ops="*/*", size=2)
    u = np.array([1.5, -2.0, 0.5, 4.0, -3.0, 0.25])
    D = block.jacobian(0.0, [], u)[3]
    step = 1e-7
    numeric = np.column_stack([(block.output(0.0, [], u + step * e)
                                - block.output(0.0, [], u - step * e)) / (2 * step)
                               for e in np.eye(6)])
    # central differences: truncation step^2 |third derivative| / 6 (~1e-12 here),
    # plus round-off |y| 1e-16 / step ~ 1e-8
    np.testing.assert_allclose(D, numeric, rtol=0, atol=1e-7)


def test_a_block_without_a_jacobian_falls_back_to_differences(tmp_path):
    model = load(tmp_path, """
    diagram: saturated
    inputs: {r: [limit.u]}
    outputs: {y: lag.y}
    blocks:
      limit: {type: saturation, lower: -1.0, upper: 1.0}
      lag: {type: transfer_function, num: [2.0], den: [1.0, 3.0]}
    wires: [limit.y -> lag.u]
    solver: {method: ode4, step: 0.01, stop_time: 0.1}
    """)
    assert not is_assembled(model)
    system = analysis_system(model)
    point = operating_point(model, system)
    linear = linearize_model(model, point, system)
    differences = ct.linearize(system, np.array(point["states"]), np.array(point["inputs"]))
    np.testing.assert_array_equal(linear.B, differences.B)       # the very same call


DELAYED_LOOP = f"""
diagram: delayed_loop
blocks:
  reference: {{type: constant, value: 0.0}}
  error: {{type: sum, signs: "+-"}}
  plant: {{type: integrator}}
  gain: {{type: gain, K: 2.0}}
  late: {{type: transport_delay, delay: {TAU}, pade_order: {ORDER}, sample_time: 0.01}}
wires: [reference.y -> error.u1, late.y -> error.u2, error.y -> gain.u, gain.y -> plant.u,
        plant.y -> late.u]
solver: {{method: ode4, step: 0.01, stop_time: 0.1}}
"""


def test_loop_margins_see_the_pade_form(tmp_path):
    model = load(tmp_path, DELAYED_LOOP)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        report = loop_analysis(model, "plant.y")
        # L(s) = 2 / s * Pade(e^(-TAU s)): python-control's margins of the same loop
        gm, pm, _, w_phase, w_gain, _ = ct.stability_margins(
            ct.tf([2.0], [1.0, 0.0]) * ct.tf(*ct.pade(TAU, ORDER)))
    margins = report["margins"]
    # the same rational L from two realisations: round-off through the root finding
    np.testing.assert_allclose(margins["phase_margin"], pm, rtol=1e-6)
    np.testing.assert_allclose(margins["gain_crossover"], w_gain, rtol=1e-6)
    np.testing.assert_allclose(margins["gain_margin"], gm, rtol=1e-6)
    # and near the delay's exact phase margin 90 deg - w tau (w = 2): 67.1 deg; a
    # third-order Pade approximation is that close at w tau = 0.4 rad
    np.testing.assert_allclose(margins["phase_margin"], 90.0 - np.degrees(2.0 * TAU),
                               atol=1e-3)


def test_a_delay_in_a_diagram_with_marked_loops_is_refused(tmp_path):
    model = load(tmp_path, f"""
    diagram: looped
    inputs: {{r: [sum.u1]}}
    outputs: {{y: late.y}}
    blocks:
      sum: {{type: sum, signs: "+-"}}
      half: {{type: gain, K: 0.5}}
      late: {{type: transport_delay, delay: {TAU}, sample_time: 0.01}}
    wires: [sum.y -> half.u, half.y -> sum.u2, sum.y -> late.u]
    algebraic_loops: [{{signal: half.y}}]
    solver: {{method: ode4, step: 0.01, stop_time: 0.1}}
    """)
    with pytest.raises(AnalysisError, match="cannot use: the loops' solve"):
        analysis_system(model)
