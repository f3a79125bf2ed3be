"""The system tier: the headline results of the project, end to end, pinned.

Each test runs the real diagrams through the real commands' functions and checks a
result the README or docs/reproduction.md states; tests/data/README.md says where every
number comes from. A regression in guidance, control, the solver or the metrics moves
at least one of them. Quick: the compiled engine for the engagements (about 1 s each
once compiled; the first run of a session compiles), the linearization alone for the
step metrics, and 300 steps of the reference engine (about 5 s) for the agreement.
"""

import math

import numpy as np
import pytest

from beltsync.analysis.linear import step_analysis
from beltsync.diagram.resolve import load_model
from beltsync_assembly_line.paper.reproduce import reproduce
from beltsync_assembly_line.paper.scenarios import load_scenarios
from beltsync.sim.run import simulate

# configuration 1 (seed 1, the scenario file's) as `beltsync reproduce --seeds 0 --json`
# printed it on 2026-12-15 with tau_f = 3 ms (tests/data/README.md): the catch time and the extremes of
# Table 3's columns (degrees, rad/s, m/s)
CONFIGURATION_1 = {
    "engagement_time_s": 0.24235585526500564,
    "vP_max_m_s": 27.946695978951087,
    "theta1_min_deg": -61.42994018944455,
    "theta1_max_deg": 43.484677252516946,
    "theta2_min_deg": -159.78400063836145,
    "theta2_max_deg": -103.99882157362329,
    "dtheta1_min_rad_s": -5.029334998932174,
    "dtheta1_max_rad_s": 19.96106894322465,
    "dtheta2_min_rad_s": -2.208086699853024,
    "dtheta2_max_rad_s": 21.5482371297055,
}


@pytest.fixture(scope="module")
def table3():
    """The five engagements with the scenario seed only (no extra noise seeds)."""
    return reproduce(seeds=0, progress=False)


def test_table_3_score_for_seed_1_is_43_of_50(table3):
    # docs/reproduction.md, "Score per seed": with tau_f = 3 ms and its Table 2 chosen on
    # the seed mean, seed 1 scores 43 of 50 (44 with tau_f = 1 ms, 45 with the earlier
    # seed-1 choice); a whole number
    assert (table3["score"]["within"], table3["score"]["cells"]) == (43, 50)
    assert all(row["caught"] for row in table3["configurations"])


def test_configuration_1_catches_at_0_2424_s(table3):
    row = table3["configurations"][0]
    assert row["conf"] == 1 and row["stop_reason"] == "condition"
    # README: "2425 steps to the catch at 0.2424 s" (printed to 4 digits)
    assert row["stop_time"] == pytest.approx(0.2424, abs=5e-5)
    assert math.ceil(row["stop_time"] / 1e-4) == 2424          # caught inside step 2424


def test_configuration_1_extremes(table3):
    ours = table3["configurations"][0]["ours"]
    for column, value in CONFIGURATION_1.items():
        # engines agree to 1e-9 relative (tests/sim/test_paths.py); 1e-7 leaves room for
        # another numba/numpy's round-off over 2425 noisy steps, while a change to the
        # model, the guidance or the noise moves these by 1e-3 or more
        assert ours[column] == pytest.approx(value, rel=1e-7, abs=1e-9), column


@pytest.fixture(scope="module")
def step_no_feedforward():
    model = load_model(load_scenarios().diagram.parent / "joint_speed_loop.yaml",
                       {"controller.feedforward": "false"})
    return step_analysis(model, nonlinear=False)


def test_step_poles_and_damping(step_no_feedforward):
    # README: error poles at 62.832 rad/s, damping 0.707, for both joints (the
    # controller's omega_c = 2 pi 10 Hz and zeta_c = 0.707, Table 1); eigenvalues of an
    # 8x8 matrix with entries up to 4e3: relative round-off ~1e-9 (measured 1e-9 on zeta)
    loop = [p for p in step_no_feedforward["poles"] if 10.0 < p["wn"] < 100.0]
    assert len(loop) == 4
    for pole in loop:
        assert pole["wn"] == pytest.approx(2 * math.pi * 10.0, rel=1e-8)
        assert pole["zeta"] == pytest.approx(0.707, rel=1e-8)


def test_step_metrics_without_feedforward(step_no_feedforward):
    # README: rise 13.5 ms, overshoot 20.8 %, 2 % settling 77.9 ms, -3 dB bandwidth
    # 129.2 rad/s; each printed to its last digit, so within half a unit of it
    for k in range(2):
        m = step_no_feedforward["step"][k][k]
        assert m["rise_time"] == pytest.approx(13.5e-3, abs=0.05e-3)
        assert m["overshoot"] == pytest.approx(20.8, abs=0.05)
        assert m["settling_time"] == pytest.approx(77.9e-3, abs=0.05e-3)
        assert step_no_feedforward["bandwidth"][k] == pytest.approx(129.2, abs=0.05)
    # decoupled at rest: cross-coupling below 1e-6 of the unit step (README: "zero")
    assert step_no_feedforward["coupling"]["step_peak"] < 1e-6


def test_step_metrics_with_feedforward():
    # docs/reproduction.md, Figures 7 and 8 (the loop as the engagement runs it, tau_f =
    # 3 ms): rise 3.64 ms, overshoot 14.28 %, 2 % settling 32.4 ms, -3 dB bandwidth
    # 494.6 rad/s, each printed to its last digit (from the closed form), so within half
    # a unit of it; the analysis samples the response every 10 us, so its times may lie
    # up to 1e-5 s further off (settling: 32.45 ms sampled, 32.442 closed form). The
    # command filters' poles at -1/tau_f = -333.3 1/s
    model = load_model(load_scenarios().diagram.parent / "joint_speed_loop.yaml")
    report = step_analysis(model, nonlinear=False)
    for k in range(2):
        m = report["step"][k][k]
        assert m["rise_time"] == pytest.approx(3.64e-3, abs=0.005e-3 + 1e-5)
        assert m["overshoot"] == pytest.approx(14.28, abs=0.005)
        assert m["settling_time"] == pytest.approx(32.4e-3, abs=0.05e-3 + 1e-5)
        assert report["bandwidth"][k] == pytest.approx(494.6, abs=0.05)
    filters = [p for p in report["poles"] if p["wn"] > 100.0]
    assert len(filters) == 2
    for pole in filters:
        # eigenvalue of a matrix with entries up to 4e3: relative round-off ~1e-9
        assert pole["real"] == pytest.approx(-1 / 3e-3, rel=1e-8)


def test_fast_path_agrees_with_the_reference_on_configuration_1():
    scenarios = load_scenarios()
    model = load_model(scenarios.diagram, scenarios.get(1).overrides(scenarios.seed))
    stop = 0.03                 # 300 steps: noise samples, the start-up ramp, the loop
    reference = simulate(model, engine="reference", stop_time=stop)
    fast = simulate(model, engine="compiled", stop_time=stop)
    assert reference.stop_reason == fast.stop_reason == "stop_time"
    np.testing.assert_array_equal(fast.time, reference.time)
    for label in reference.signals:
        a, b = np.asarray(fast[label]), np.asarray(reference[label])
        # README's bound, 1e-9 relative (to at least 1): different groupings of the same
        # arithmetic, ~1e-16 per operation, grown by the loop (tests/sim/test_paths.py)
        assert np.all(np.abs(a - b) <= 1e-9 * np.maximum(1.0, np.abs(b))), label
