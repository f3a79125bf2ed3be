"""Linear analysis of the joint-speed loop (Figures 7 and 8) and ``beltsync step``.

(Named test_linear_analysis.py: tests/primitives/test_linear.py has the basename
test_linear.py, and pytest's default import mode needs unique basenames.)

The independent reference is the closed loop derived by hand from Eqs. 9, 14-15 and
19-20 at rest (M_dot = 0, exact M and H), per joint, commanded to actual joint speed:

    with feedforward s/(tau_f s + 1):  T(s) = 1 - tau_f s^3 / ((tau_f s + 1) P(s))
    without:                           T(s) = (2 zeta w s + w^2) / P(s)

with P(s) = s^2 + 2 zeta w s + w^2, and their step responses in closed form (partial
fractions, below). Step metrics of these closed forms are found by root-finding on the
formulas, not by python-control.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from beltsync.analysis.linear import json_summary, step_analysis
from beltsync.analysis.linearize import drop_unread_states, initial_state
from beltsync.analysis.overlay import tracking_output
from beltsync.cli import main
from beltsync.diagram.resolve import load_model
from beltsync.errors import BeltsyncError

ROOT = Path(__file__).resolve().parents[2]
LOOP = ROOT / "diagrams" / "joint_speed_loop.yaml"
ENGAGEMENT = ROOT / "diagrams" / "engagement.yaml"
NO_INPUTS = ROOT / "diagrams" / "examples" / "parallel_paths.yaml"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

OMEGA_C = 62.832          # rad/s, Table 1 (= 10 Hz)
ZETA_C = 0.707            # Table 1
TAU_F = 3e-3              # s, blocks/controller.yaml derivative_time_constant
W = 2 * math.pi * 10      # the exact 10 Hz the controller uses (Table 1 rounds it)


# -- the hand-derived reference -----------------------------------------------------
def transfer(s, feedforward):
    """T(s) of one joint, commanded to actual speed (module docstring)."""
    P = s ** 2 + 2 * ZETA_C * W * s + W ** 2
    if feedforward:
        return (s ** 2 / (TAU_F * s + 1) + 2 * ZETA_C * W * s + W ** 2) / P
    return (2 * ZETA_C * W * s + W ** 2) / P


def step_closed_form(t, feedforward):
    """Unit step response of T(s).

    sigma = zeta w, w_d = w sqrt(1 - zeta^2). Without feedforward Y = 1/s - s/P, so
    y = 1 - e^(-sigma t) (cos w_d t - sigma/w_d sin w_d t). With it Y = 1/s -
    s^2/((s + a) P), a = 1/tau_f; s^2/((s + a) P) = A/(s + a) + (B s + C)/P with
    A = a^2/(a^2 - 2 sigma a + w^2), B = 1 - A, C = -A w^2 / a.
    """
    t = np.asarray(t, dtype=float)
    sigma, w_d = ZETA_C * W, W * math.sqrt(1 - ZETA_C ** 2)
    if not feedforward:
        return 1 - np.exp(-sigma * t) * (np.cos(w_d * t) - sigma / w_d * np.sin(w_d * t))
    a = 1 / TAU_F
    A = a ** 2 / (a ** 2 - 2 * sigma * a + W ** 2)
    B, C = 1 - A, -A * W ** 2 / a
    return (1 - A * np.exp(-a * t)
            - np.exp(-sigma * t) * (B * np.cos(w_d * t) + (C - B * sigma) / w_d
                                    * np.sin(w_d * t)))


def closed_form_metrics(feedforward, stop_time=0.2):
    """Rise (10-90 %), 2 % settling, overshoot, peak of the closed form, by brentq."""
    y = lambda t: float(step_closed_form(t, feedforward))  # noqa: E731
    grid = np.linspace(0, stop_time, 200001)      # brackets only; brentq refines
    values = step_closed_form(grid, feedforward)

    def first_crossing(level):
        k = int(np.argmax(values >= level))
        return brentq(lambda t: y(t) - level, grid[k - 1], grid[k], xtol=1e-14)

    k = int(np.argmax(values))
    peak = minimize_scalar(lambda t: -y(t), bounds=(grid[k - 1], grid[k + 1]),
                           method="bounded", options={"xatol": 1e-12})
    outside = np.flatnonzero(np.abs(values - 1) > 0.02)[-1]
    settling = brentq(lambda t: abs(y(t) - 1) - 0.02, grid[outside], grid[outside + 1],
                      xtol=1e-14)
    return {"rise_time": first_crossing(0.9) - first_crossing(0.1),
            "settling_time": settling, "peak": float(-peak.fun),
            "peak_time": float(peak.x), "overshoot": float(100 * (-peak.fun - 1))}


def closed_form_bandwidth(feedforward):
    """First frequency where |T(j w)| is 3 dB below |T(0)| = 1 (control.bandwidth's
    definition: 10^(-3/20), not 1/sqrt(2))."""
    level = 10 ** (-3 / 20)
    grid = np.logspace(0, 5, 5001)
    gain = np.abs(transfer(1j * grid, feedforward))
    k = int(np.argmax(gain < level))
    return brentq(lambda w: abs(transfer(1j * w, feedforward)) - level, grid[k - 1],
                  grid[k], xtol=1e-10)


def test_closed_form_is_the_step_response_of_the_transfer_function():
    # guards the partial fractions with the limit theorems: y(0+) = T(inf) = 0 (both
    # are strictly proper), y(inf) = T(0) = 1, and y'(0+) = lim s T(s) = 2 zeta w
    # (no feedforward) or (1 + 2 zeta w tau_f) / tau_f (feedforward).
    for feedforward, slope in ((False, 2 * ZETA_C * W),
                               (True, (1 + 2 * ZETA_C * W * TAU_F) / TAU_F)):
        y = lambda t: step_closed_form(t, feedforward)  # noqa: E731
        assert abs(y(0.0)) < 1e-12                     # round-off of O(1) terms
        assert abs(y(5.0) - 1) < 1e-12                 # e^(-44 * 5) ~ 1e-96
        # one-sided difference: truncation h |y''| / 2 <= 1e-9 * 1e6 / 2 = 5e-4 on a
        # slope >= 89, round-off 2e-16 / h = 2e-7: both below 1e-5 relative
        h = 1e-9
        assert (y(h) - y(0.0)) / h == pytest.approx(slope, rel=1e-5)


# -- the analysis, once per variant ---------------------------------------------------
@pytest.fixture(scope="module")
def reports():
    out = {}
    for feedforward in (True, False):
        model = load_model(LOOP, {"controller.feedforward": feedforward})
        out[feedforward] = step_analysis(model)
    return out


def test_operating_point_is_configuration_1_at_rest(reports):
    point = reports[True]["operating_point"]
    states = dict(zip(point["state_labels"], point["states"]))
    # docs/paper.md: tip at (-0.5, -0.5) m gives theta1 = -61.430 deg, theta2 = -147.140 deg,
    # printed to 1e-3 deg: the rounding is at most 5e-4 deg.
    assert math.degrees(states["arm_theta[0]"]) == pytest.approx(-61.430, abs=5e-4)
    assert math.degrees(states["arm_theta[1]"]) == pytest.approx(-147.140, abs=5e-4)
    rest = [v for k, v in states.items() if not k.startswith("arm_theta[")]
    assert rest == [0.0] * 6                        # speeds, integrals, filter: exact
    assert point["inputs"] == [0.0, 0.0]
    # at rest every derivative is a sum of products with a zero factor: exactly 0
    assert point["residual"] == 0.0


def test_error_poles_at_the_assigned_bandwidth_and_damping(reports):
    for report in reports.values():
        error_poles = [p for p in report["poles"]
                       if any("error_integral" in s for s in p["states"])]
        assert len(error_poles) == 4                # one complex pair per joint
        for p in error_poles:
            # the issue's acceptance: 0.1 % of Table 1's values
            assert p["wn"] == pytest.approx(OMEGA_C, rel=1e-3)
            assert p["zeta"] == pytest.approx(ZETA_C, rel=1e-3)


def test_all_poles_are_the_hand_derived_ones(reports):
    # joint angles (two at 0), error pairs (two of s^2 + 2 zeta w s + w^2), command
    # filters (two at -1/tau_f). Forward differences (eps = 1e-6) of terms quadratic in
    # the speeds perturb A by ~1e-6 * |d2f|; 1e-4 rad/s absolute leaves room.
    pair = np.roots([1, 2 * ZETA_C * W, W ** 2])
    expected = [0, 0, *pair, *pair, -1 / TAU_F, -1 / TAU_F]
    for report in reports.values():
        got = [complex(p["real"], p["imag"]) for p in report["poles"]]
        assert len(got) == len(expected)
        for pole in expected:                       # match each to its nearest, once
            k = int(np.argmin([abs(g - pole) for g in got]))
            assert abs(got.pop(k) - pole) < 1e-4
        assert set(report["dropped_states"]) >= {"arm_theta[0]", "arm_theta[1]"}


def test_linearization_gives_the_hand_derived_transfer_function():
    # The linearized channels' frequency response against T(j w), and zero coupling.
    # Finite-difference linearization errors are ~1e-7 relative here (see above);
    # 1e-5 leaves room and is still far below any modelling difference (tau_f, M_dot).
    from beltsync.analysis.linearize import channel_system, linearize_model
    omegas = np.array([1.0, 10.0, W, 300.0, 1000.0, 1e4])
    for feedforward in (True, False):
        model = load_model(LOOP, {"controller.feedforward": feedforward})
        channels, _ = channel_system(linearize_model(model), "theta_dot", 2)
        G = channels(1j * omegas)                   # shape (2, 2, n)
        for k in range(2):
            assert np.allclose(G[k, k], transfer(1j * omegas, feedforward),
                               rtol=1e-5, atol=0)
        assert np.max(np.abs(G[0, 1])) < 1e-6 and np.max(np.abs(G[1, 0])) < 1e-6


@pytest.mark.parametrize("feedforward", [True, False])
def test_step_metrics_equal_the_closed_form(reports, feedforward):
    expected = closed_form_metrics(feedforward)
    for k in range(2):
        got = reports[feedforward]["step"][k][k]
        for key, value in expected.items():
            # step_info reads times off 5e-6 s samples (<= 2 samples: 0.6 % of the
            # 1.67 ms rise with feedforward); the acceptance is 1 %
            assert got[key] == pytest.approx(value, rel=1e-2), key


@pytest.mark.parametrize("feedforward", [True, False])
def test_bandwidth_equals_the_closed_form(reports, feedforward):
    for bw in reports[feedforward]["bandwidth"]:
        # control.bandwidth refines its crossing with a root finder; 1 % as the issue
        assert bw == pytest.approx(closed_form_bandwidth(feedforward), rel=1e-2)


def test_paper_bandwidth_is_where_the_error_is_attenuated_3_db():
    # Without feedforward the error transfer function is S = 1 - T = s^2 / P: with
    # zeta = 0.707 ~ 1/sqrt(2), |S(j w_c)| = 1 / (2 zeta) = 0.7072, i.e. -3.01 dB at
    # exactly omega_c (docs/reproduction.md, "Figures 7 and 8"). Pure arithmetic.
    S = 1 - transfer(1j * W, False)
    assert 20 * math.log10(abs(S)) == pytest.approx(-3.0, abs=0.02)


def test_loop_is_decoupled_at_rest(reports):
    for report in reports.values():
        # exact decoupling at rest (module docstring); what is left is forward-
        # difference noise ~eps = 1e-6 times second derivatives: below 1e-6
        assert report["coupling"]["step_peak"] < 1e-6
        assert report["coupling"]["dc_gain"] < 1e-6
        dc = np.array(report["dc_gain"])
        assert np.allclose(np.diag(dc), 1.0, atol=1e-9)   # integral action: T(0) = 1


def test_nonlinear_small_step_matches_the_linear_response(reports):
    for report in reports.values():
        nl = report["nonlinear"]
        assert nl["step"] == 0.01
        # the acceptance: within 1 % of the step. The deviation is second
        # order (~step) plus ODE5 error at h/tau_f = 1/30 (below 1e-8)
        assert nl["max_deviation"] < 1e-2
        # and the overlay is a real response, not zeros: its peak is the linear one
        y_nl, y_lin = report["series"]["nonlinear"], report["series"]["linear"]
        assert np.max(y_nl[0, 0]) == pytest.approx(np.max(y_lin[0, 0]), rel=1e-2)


def test_summary_is_json_and_has_no_series(reports):
    text = json.dumps(json_summary(reports[True]))
    assert "series" not in json.loads(text)


# -- pieces ---------------------------------------------------------------------------
def test_initial_state_follows_the_interconnect_order():
    from beltsync.diagram.build import build_system
    model = load_model(LOOP)
    system = build_system(model)
    x0 = initial_state(model)
    assert x0.size == system.nstates == 8
    theta0 = model.nodes["arm"].block.params.theta0
    assert list(system.state_labels[:2]) == ["arm_theta[0]", "arm_theta[1]"]
    assert np.array_equal(x0[:2], theta0)


def test_drop_unread_states_removes_only_states_nothing_reads():
    import control as ct
    # x0 is read by nobody but itself; x1 feeds the output
    sys = ct.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[0.0, 3.0]], [[0.0]],
                states=["a", "b"])
    reduced, dropped = drop_unread_states(sys)
    assert dropped == ["a"] and reduced.nstates == 1
    assert ct.dcgain(reduced) == pytest.approx(1.5, rel=1e-12)   # 3 * 1 / 2


def test_diagram_without_inputs_is_refused():
    with pytest.raises(BeltsyncError, match="inputs"):
        tracking_output(load_model(NO_INPUTS))


# -- the command ----------------------------------------------------------------------
def run(capsys, *argv):
    try:
        status = main([str(a) for a in argv])
    except SystemExit as exit_:                    # argparse's usage errors
        status = exit_.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_cli_json_and_figures(capsys, tmp_path):
    out = tmp_path / "figures"
    status, stdout, err = run(capsys, "step", LOOP, "--json", "--out", out,
                              "--stop-time", "0.05")
    assert status == 0, err
    data = json.loads(stdout)
    assert data["diagram"] == "joint_speed_loop" and data["settings"][0]["feedforward"]
    assert data["stop_time"] == 0.05
    names = sorted(Path(f).name for f in data["files"])
    assert names == ["joint_speed_loop_figure7_step.png", "joint_speed_loop_figure8_step.png",
                     "joint_speed_loop_step.json", "joint_speed_loop_step.npz"]
    for name in names[:2]:
        assert (out / name).read_bytes()[:8] == PNG_MAGIC
    assert json.loads((out / "joint_speed_loop_step.json").read_text())["poles"]
    assert data["nonlinear"]["max_deviation"] < 1e-2     # as above


def test_cli_text_without_feedforward(capsys):
    status, stdout, err = run(capsys, "step", LOOP, "--set", "controller.feedforward=false",
                              "--no-overlay")
    assert status == 0, err
    assert "feedforward off" in stdout
    overshoot = closed_form_metrics(False)["overshoot"]
    assert f"overshoot {overshoot:.4g} %" in stdout      # printed to 4 digits


@pytest.mark.parametrize("argv, words", [
    (["step", ENGAGEMENT], "inputs"),
    (["step", NO_INPUTS], "inputs"),
    (["step", LOOP, "--output", "nope"], "nope"),
    (["step", LOOP, "--stop-time", "-1"], "--stop-time"),
    (["step", LOOP, "--small-step", "zero"], "--small-step"),
])
def test_cli_bad_input_is_one_line_exit_2(capsys, argv, words):
    status, stdout, err = run(capsys, *argv)
    assert status == 2 and stdout == ""
    assert err.count("\n") == 1 and err.startswith("beltsync: ") and words in err


def test_cli_out_into_a_file_path_writes_nothing(capsys, tmp_path):
    target = tmp_path / "taken.txt"
    target.write_text("keep")
    for out in (target, target / "below"):
        status, stdout, err = run(capsys, "step", LOOP, "--no-overlay", "--out", out)
        assert status == 2 and stdout == "" and err.count("\n") == 1
        assert "is a file" in err
    assert target.read_text() == "keep" and sorted(tmp_path.iterdir()) == [target]
