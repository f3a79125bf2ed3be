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
from beltsync.paper.reproduce import reproduce
from beltsync.paper.scenarios import load_scenarios
from beltsync.sim.run import simulate

# configuration 1 (seed 1, the scenario file's) as `beltsync reproduce --seeds 0 --json`
# printed it on 2026-12-15 (tests/data/README.md): the catch time and the extremes of
# Table 3's columns (degrees, rad/s, m/s)
CONFIGURATION_1 = {
    "engagement_time_s": 0.24245174007518974,
    "vP_max_m_s": 27.733883434504378,
    "theta1_min_deg": -61.42994018944455,
    "theta1_max_deg": 43.02959355680676,
    "theta2_min_deg": -159.7235896154433,
    "theta2_max_deg": -104.0794705690302,
    "dtheta1_min_rad_s": -4.428409370827324,
    "dtheta1_max_rad_s": 19.928997712556818,
    "dtheta2_min_rad_s": -2.201492908124232,
    "dtheta2_max_rad_s": 20.66891174002562,
}


@pytest.fixture(scope="module")
def table3():
    """The five engagements with the scenario seed only (no extra noise seeds)."""
    return reproduce(seeds=0, progress=False)


def test_table_3_score_for_seed_1_is_44_of_50(table3):
    # docs/reproduction.md, "Score per seed": with Table 2 chosen on the seed mean,
    # seed 1 scores 44 of 50 (45 with the earlier seed-1 choice); a whole number
    assert (table3["score"]["within"], table3["score"]["cells"]) == (44, 50)
    assert all(row["caught"] for row in table3["configurations"])


def test_configuration_1_catches_at_0_2425_s(table3):
    row = table3["configurations"][0]
    assert row["conf"] == 1 and row["stop_reason"] == "condition"
    # README: "2426 steps to the catch at 0.2425 s" (printed to 4 digits)
    assert row["stop_time"] == pytest.approx(0.2425, abs=5e-5)
    assert math.ceil(row["stop_time"] / 1e-4) == 2425          # caught inside step 2425


def test_configuration_1_extremes(table3):
    ours = table3["configurations"][0]["ours"]
    for column, value in CONFIGURATION_1.items():
        # engines agree to 1e-9 relative (tests/sim/test_paths.py); 1e-7 leaves room for
        # another numba/numpy's round-off over 2426 noisy steps, while a change to the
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
