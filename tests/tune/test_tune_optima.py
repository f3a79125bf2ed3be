"""Tuning finds known optima (issue 27): the LQR gain of a static state feedback, and
the PI gains of a first-order plant under an analytic quadratic criterion; and the
shipped dc_motor_tuning meets its constraints, checked by an independent run."""

import math
from pathlib import Path

import control
import numpy as np
import pytest

import beltsync
from beltsync.tune import load_tuning, tune, tuning_from_dict

ROOT = Path(__file__).resolve().parents[2]


def test_static_state_feedback_finds_the_lqr_gain():
    # u = -K x on x1' = x2, x2' = u; J = sum over x0 = e1, e2 of int (x'x + u^2) dt is
    # trace(P(K)), minimized by the LQR gain for Q = I, R = 1: K = (1, sqrt 3)
    spec = tuning_from_dict({
        "tune": "lqr", "diagram": str(ROOT / "diagrams/examples/state_feedback.yaml"),
        "parameters": {"k1": {"initial": 0.5, "lower": 0.01, "upper": 20, "scale": "log"},
                       "k2": {"initial": 0.5, "lower": 0.01, "upper": 20, "scale": "log"}},
        "objective": [{"integral": "ise", "signal": "x"},
                      {"integral": "energy", "signal": "u"}],
        "robust": {"combine": "mean",
                   "scenarios": [{"name": "e1", "set": {"x0": "[1.0, 0.0]"}},
                                 {"name": "e2", "set": {"x0": "[0.0, 1.0]"}}]},
        "optimizer": {"method": "gradient", "max_evaluations": 200, "tolerance": 1e-12,
                      "step": 0.05, "stop_time": 14}})
    outcome = tune(spec)
    K, P, _ = control.lqr([[0, 1], [0, 0]], [[0], [1]], np.eye(2), 1)
    found = np.array([outcome.best.values["k1"], outcome.best.values["k2"]])
    # the cost is integrated by Simpson's rule on the 0.05 s log (the trapezoidal
    # rule's K-dependent error moved the optimum by 1.5 h^2 = 3e-3 here; Simpson's is
    # O(h^4)); ODE5's error at 0.05 s is ~h^5; the 14 s horizon leaves
    # exp(-2 * 0.87 * 14) ~ 3e-11 of the cost out; L-BFGS-B on forward differences
    # stops within ~1e-5 of the optimum: 2e-4 leaves a factor of ten
    np.testing.assert_allclose(found, K[0], rtol=2e-4)
    # the mean over the two initial states is trace(P) / 2: Simpson's error on the
    # integral itself is ~1e-6 of it at 0.05 s (9e-7 measured); 1e-5
    assert outcome.best.objective == pytest.approx(np.trace(P) / 2, rel=1e-5)
    assert outcome.best.feasible and outcome.status in ("converged", "max_evaluations")


def pi_criterion(kp, ki, tau=1.0, rho=1.0):
    """int e^2 + rho (u - 1)^2 dt of the unit step on 1/(tau s + 1) under PI kp + ki/s,
    in closed form: E = (tau s + 1)/D and U - 1/s = ((kp - 1) tau s + ki tau - 1)/D
    with D = tau s^2 + (1 + kp) s + ki, each integrated by the second-order table
    int = (b1^2 a0 + b0^2 a2) / (2 a0 a1 a2)."""
    return (tau * ki + 1 + rho * ((kp - 1) ** 2 * tau * ki + (ki * tau - 1) ** 2)) / (
        2 * ki * (1 + kp))


@pytest.fixture(scope="module")
def pi_optimum():
    """The closed form's minimum, by scipy on the formula alone (no simulation):
    kp = ki = sqrt 2, J = sqrt 2 - 1 for tau = rho = 1."""
    from scipy.optimize import minimize
    exact = minimize(lambda p: pi_criterion(*p), [2.0, 2.0], method="Nelder-Mead",
                     options={"xatol": 1e-12, "fatol": 1e-15})
    np.testing.assert_allclose(exact.x, [math.sqrt(2)] * 2, rtol=1e-8)
    return exact


# Nelder-Mead (xatol 1e-7) and Powell stop within ~1e-7 of the optimum in log10 units;
# differential evolution (three quarters of its 300 evaluations in 10 generations,
# then L-BFGS-B from its best member on scipy's finite differences) within ~1e-5
@pytest.mark.parametrize("method, budget, rtol", [
    ("nelder-mead", 200, 2e-4), ("powell", 200, 2e-4),
    ("differential-evolution", 300, 1e-3)])
def test_first_order_plant_pi_finds_the_analytic_optimum(pi_optimum, method, budget,
                                                         rtol):
    # the DC motor example's structure as 1/(s + 1): A = -I, B = e1, C = e1'
    model = beltsync.load("dc_motor", set={"motor.A": "[[-1, 0], [0, -1]]",
                                           "motor.B": "[[1], [0]]",
                                           "motor.C": "[[1, 0]]", "v_max": 1e6})
    outcome = model.tune(
        {"kp": {"initial": 1.0, "lower": 0.05, "upper": 50, "scale": "log"},
         "ki": {"initial": 1.0, "lower": 0.05, "upper": 50, "scale": "log"}},
        [{"integral": "ise", "signal": "speed", "target": 1},
         {"integral": "ise", "signal": "command", "target": 1}],
        optimizer={"method": method, "max_evaluations": budget, "tolerance": 1e-7,
                   "step": 0.01, "stop_time": 12})
    found = [outcome.best.values["kp"], outcome.best.values["ki"]]
    # besides the optimizers' own stops above: Simpson's rule on the 0.01 s log
    # (O(h^4)) and the 12 s horizon (exp(-2 * 0.77 * 12) ~ 1e-8 of the cost left out)
    np.testing.assert_allclose(found, pi_optimum.x, rtol=rtol)
    # at the optimum the cost is flat: its error is that of the integral, ~1e-8
    assert outcome.best.objective == pytest.approx(pi_optimum.fun, rel=1e-6)
    assert outcome.evaluations <= budget


def test_dc_motor_tuning_meets_its_constraints_on_an_independent_run():
    spec = load_tuning("dc_motor_tuning")
    outcome = tune(spec)
    best, initial = outcome.best, outcome.initial
    assert best.feasible and not initial.feasible            # 27.6 % overshoot at first
    assert best.objective < 0.5 * initial.objective          # settling 1.77 s -> 0.45 s
    # the tuned loop run again through the public API, measured independently:
    # overshoot by control.step_info (final value 1 rad/s), the phase margin by
    # Model.margins at rest (w_ref = 0)
    tuned = beltsync.load("dc_motor", set=best.values)
    result = tuned.simulate()
    info = control.step_info(np.asarray(result["speed"]).ravel(), result.time,
                             final_output=1.0)
    # step_info reads the logged rows, as the tuner does: the same number to round-off
    assert info["Overshoot"] <= 5.0
    assert 5.0 - info["Overshoot"] == pytest.approx(best.slacks["overshoot(speed)"],
                                                    abs=1e-9)
    margins = beltsync.load("dc_motor", set={**best.values, "w_ref": 0}).margins("motor.y")
    assert margins["phase_margin"] >= 60.0
    assert margins["phase_margin"] - 60.0 == pytest.approx(
        best.slacks["phase_margin(motor.y)"], rel=1e-9)
    # settling within 2 % from the tuned settling time on (interpolated between rows)
    y = np.asarray(result["speed"]).ravel()
    after = result.time > best.objective + 1e-3
    assert np.all(np.abs(y[after] - 1.0) <= 0.02)
    assert np.abs(y[result.time < best.objective - 1e-3][-1] - 1.0) > 0.02 * 0.9
