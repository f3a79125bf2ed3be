"""Table 3 over seeds: the per-seed JSON, the score recomputed by hand, the selection
rule of the seed-mean study, and when each extreme occurs.

The reproduction runs once (module fixture: the five configurations with seed 1 and 2
other seeds, compiled fast path).
"""

import numpy as np
import pytest

from beltsync.analysis.engagement import COLUMNS
from beltsync.sim.results import Run
from beltsync_assembly_line.paper.reproduce import reproduce, table_text
from beltsync_assembly_line.paper.seeds import choose, noise_seeds, seed_scores
from beltsync_assembly_line.paper.sensitivity import extreme_phases, summarise
from beltsync_assembly_line.paper.table3 import paper_table3

# the tolerances of the agreement score, written out here rather than read from
# beltsync_assembly_line.paper.table3, so that the count below is an independent recomputation
_TOLERANCE_SHARE = {"engagement_time_s": 0.2, "vP_max_m_s": 0.2}
_TOLERANCE_ABS = {"deg": 5.0, "rad_s": 2.0}


def _hand_within(column, value, paper_value):
    if value is None:
        return False
    if column in _TOLERANCE_SHARE:
        allowed = _TOLERANCE_SHARE[column] * abs(paper_value)
    elif column.endswith("_deg"):
        allowed = _TOLERANCE_ABS["deg"]
    else:
        allowed = _TOLERANCE_ABS["rad_s"]
    return abs(value - paper_value) <= allowed


@pytest.fixture(scope="module")
def report():
    return reproduce(seeds=2, progress=False)


def test_per_seed_cells_are_keyed_like_ours(report):
    assert report["seeds"] == [2, 3]
    for row in report["configurations"]:
        assert len(row["per_seed"]) == len(report["seeds"])
        for cells in row["per_seed"]:
            assert set(cells) == set(row["ours"])
    # the noise mean of each cell is the mean of the per-seed cells it summarises
    row = report["configurations"][0]
    for c in COLUMNS:
        values = [cells[c] for cells in row["per_seed"]]
        # the same numbers summed in another order: round-off only
        assert row["noise"][c]["mean"] == pytest.approx(np.mean(values), rel=1e-12)


def test_score_over_seeds_recomputed_by_hand(report):
    paper = paper_table3()
    by_hand = []
    for j in range(len(report["seeds"])):
        count = 0
        for row in report["configurations"]:
            for c in COLUMNS:
                count += _hand_within(c, row["per_seed"][j][c], paper[row["conf"]][c])
        by_hand.append(count)
    over = report["score_over_seeds"]
    assert over["within"] == by_hand
    assert over["mean"] == pytest.approx(np.mean(by_hand))   # a mean of integers: round-off
    assert (over["min"], over["max"]) == (min(by_hand), max(by_hand))
    text = table_text(report)
    assert "per seed: " + " ".join(str(n) for n in by_hand) in text


def test_per_seed_runs_are_other_realisations(report):
    # a different seed gives a different engagement (noise is on): the cells differ
    row = report["configurations"][0]
    assert row["per_seed"][0]["engagement_time_s"] != row["ours"]["engagement_time_s"]
    assert row["per_seed"][0]["engagement_time_s"] != row["per_seed"][1]["engagement_time_s"]


def test_seed_scores_on_a_small_case():
    paper = paper_table3()
    exact = dict(paper[1])
    # seed 0: all ten exact; seed 1: time 21 % long (out), theta1_min 4.9 deg off (in),
    # dtheta2_min 2.1 rad/s off (out), vP_max missing (out) -> 7
    off = dict(exact, engagement_time_s=exact["engagement_time_s"] * 1.21,
               theta1_min_deg=exact["theta1_min_deg"] + 4.9,
               dtheta2_min_rad_s=exact["dtheta2_min_rad_s"] - 2.1, vP_max_m_s=None)
    assert seed_scores({1: [exact, off]}) == [10, 7]
    with pytest.raises(ValueError):
        seed_scores({1: [exact], 2: [exact, exact]})


def test_noise_seeds_follow_the_scenario_seed():
    assert noise_seeds(1, 3) == [2, 3, 4]
    assert noise_seeds(5, 0) == []


def _row(conf, belt, v_pe, mean, lo=None, cost=0.0):
    return {"conf": conf, "parameters": {"v_belt": belt, "v_Pe": v_pe}, "mean": mean,
            "min": int(mean) if lo is None else lo, "cost": cost}


def test_choose_keeps_the_captions_and_picks_the_seed_mean():
    rows = [
        # configuration 1: 0.75 m/s scores higher but Figure 9 fixes 0.5 m/s
        _row(1, 0.5, 3.0, 8.0), _row(1, 0.5, 4.0, 9.1), _row(1, 0.75, 4.0, 9.9),
        # configuration 5: only 2.5 m/s (Figure 15)
        _row(5, 2.0, 1.0, 9.5), _row(5, 2.5, 1.0, 7.0), _row(5, 2.5, 1.5, 7.2),
        # configuration 4: free; equal means, the better worst seed wins
        _row(4, 0.75, 3.5, 8.5, lo=6), _row(4, 1.0, 3.5, 8.5, lo=8),
        # configurations 2 and 3: one of them at 1.0 m/s (Figure 14). 2 at 1.0 and 3
        # free: 8 + 9.5 = 17.5; 3 at 1.0 and 2 free: 9 + 9 = 18 -> the latter
        _row(2, 1.0, 3.0, 8.0), _row(2, 0.75, 3.0, 9.0),
        _row(3, 1.0, 4.0, 9.0), _row(3, 1.25, 4.0, 9.5),
    ]
    picks = choose(rows)
    got = {c: (r["parameters"]["v_belt"], r["parameters"]["v_Pe"]) for c, r in picks.items()}
    assert got == {1: (0.5, 4.0), 2: (0.75, 3.0), 3: (1.0, 4.0), 4: (1.0, 3.5),
                   5: (2.5, 1.5)}


def test_choose_breaks_equal_means_by_cost_and_needs_every_configuration():
    rows = [_row(1, 0.5, 3.0, 9.0, cost=5.0), _row(1, 0.5, 3.25, 9.0, cost=4.0),
            _row(2, 1.0, 3.0, 9.0), _row(3, 1.0, 3.0, 9.0), _row(4, 1.0, 3.0, 9.0),
            _row(5, 2.5, 1.0, 9.0)]
    assert choose(rows)[1]["parameters"]["v_Pe"] == 3.25
    with pytest.raises(ValueError, match="configuration 5"):
        choose(rows[:-1])


def test_summarise_counts_shares_and_totals():
    paper = paper_table3()
    exact = dict(paper[1])
    off = dict(exact, dtheta2_min_rad_s=exact["dtheta2_min_rad_s"] + 3.0)
    s = summarise({1: [exact, off, off]})
    assert s["totals"] == [10, 9, 9]
    # 1 of 3 seeds within, and the mean (x + 2 (x + 3)) / 3: exact but for round-off
    assert s["cells"][1]["dtheta2_min_rad_s"]["within"] == pytest.approx(1 / 3)
    assert s["cells"][1]["dtheta2_min_rad_s"]["mean"] == pytest.approx(
        exact["dtheta2_min_rad_s"] + 2.0)
    assert s["cells"][1]["theta1_max_deg"]["within"] == 1.0


def test_extreme_phases_of_a_made_up_run():
    t = np.arange(0, 0.3001, 0.001)
    theta = np.column_stack([np.radians(-60 + 100 * t), np.radians(-150 + 0 * t)])
    theta[20, 1] = np.radians(-160)          # theta2 minimum at 0.02 s: start-up
    speed = np.column_stack([np.sin(20 * t), -np.ones_like(t)])
    speed[280, 1] = -5.0                     # dtheta2 minimum at 0.28 s: final approach
    tip = 10 * t
    result = Run(time=t, signals={"theta": theta, "theta_dot": speed,
                                               "tip_speed": tip},
                              stop_reason="condition", stop_time=0.3, message="",
                              solver="ode5", step=1e-3)
    phases = extreme_phases(result)
    # the times are np.arange's multiples of 1e-3: round-off only
    assert phases["theta2_min_deg"] == {"t": pytest.approx(0.02), "phase": "start-up"}
    assert phases["dtheta2_min_rad_s"]["phase"] == "final approach"
    assert phases["theta1_max_deg"] == {"t": pytest.approx(0.3), "phase": "final approach"}
    # sin(20 t) peaks at t = pi/40 = 0.0785 s (start-up), its minimum at 3 pi/40 = 0.236 s
    assert phases["dtheta1_max_rad_s"]["t"] == pytest.approx(np.pi / 40, abs=1e-3)
    assert phases["dtheta1_min_rad_s"] == {"t": pytest.approx(3 * np.pi / 40, abs=1e-3),
                                           "phase": "cruise"}
