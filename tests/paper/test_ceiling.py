"""The ceiling of the select study and the feedforward study's pieces.

The ceiling is checked on made-up scored candidates (counts by hand), the recorded
studies against each other, one real candidate's per-cell counts against the score
recomputed by hand, and the paired comparison against a hand computation.
"""

import math
from pathlib import Path

import pytest
import yaml

from beltsync_assembly_line.paper.ceiling import (ceiling_text, grid_ceiling,
                                    recorded_configuration_scores, variant_ceiling)
from beltsync_assembly_line.paper.feedforward import model_tau_f, paired
from beltsync_assembly_line.paper.scenarios import load_scenarios
from beltsync_assembly_line.paper.seeds import score_candidates
from beltsync_assembly_line.paper.sensitivity import recorded_tables
from beltsync.analysis.engagement import COLUMNS
from beltsync_assembly_line.paper.table3 import paper_table3

ROOT = Path(__file__).resolve().parents[2]


def _row(conf, v_pe, counts, per_seed_totals):
    cells = dict.fromkeys(COLUMNS, 4)          # 4 of 4 seeds unless given
    cells.update(counts)
    return {"conf": conf, "parameters": {"v_belt": 0.5, "v_Pe": v_pe},
            "within": per_seed_totals, "mean": sum(per_seed_totals) / 4,
            "min": min(per_seed_totals), "max": max(per_seed_totals),
            "cells_within": cells}


def test_grid_ceiling_classifies_cells_by_hand():
    # 4 seeds. Candidate A: w2min never inside, T on 2 seeds, vPmax never (B has it on
    # 3 seeds). Candidate B: w2min never, vPmax 3, T 0, theta1_max 1.
    a = _row(1, 4.0, {"dtheta2_min_rad_s": 0, "engagement_time_s": 2, "vP_max_m_s": 0},
             [8, 8, 7, 7])                     # 40 - 4 - 2 - 4 = 30 cells over 4 seeds
    b = _row(1, 3.0, {"dtheta2_min_rad_s": 0, "vP_max_m_s": 3, "engagement_time_s": 0,
                      "theta1_max_deg": 1}, [7, 7, 7, 7])   # 24 + 3 + 1 = 28 cells
    g = grid_ceiling([a, b], {1: a})
    cells = g["confs"][1]["cells"]

    def counts(cell):
        return {k: cell[k] for k in ("best", "any", "kind")}
    assert counts(cells["dtheta2_min_rad_s"]) == {"best": 0, "any": 0, "kind": "systematic"}
    assert counts(cells["engagement_time_s"]) == {"best": 2, "any": 2,
                                                  "kind": "noise-limited"}
    assert counts(cells["vP_max_m_s"]) == {"best": 0, "any": 3, "kind": "traded"}
    assert counts(cells["theta1_max_deg"]) == {"best": 4, "any": 4, "kind": "every seed"}
    # what a missed cell costs: B has vPmax on 3 of 4 seeds and scores 28 / 4 = 7.0;
    # no candidate has w2min on half the seeds; A (7.5) is the best with theta1_max
    assert cells["vP_max_m_s"]["with"] == {"mean": 7.0, "v_belt": 0.5, "v_Pe": 3.0}
    assert cells["dtheta2_min_rad_s"]["with"] is None
    assert cells["theta1_max_deg"]["with"]["v_Pe"] == 4.0
    # cell by cell: 7 cells at 4 of 4, T 2/4, vPmax 3/4, w2min 0 -> 7 + 0.5 + 0.75
    assert g["confs"][1]["bound"] == pytest.approx(8.25)
    assert g["total"] == pytest.approx(7.5)    # A's mean (8 + 8 + 7 + 7) / 4
    text = ceiling_text(g)
    assert "w2min 0!" in text and "T 2~" in text and "vPmax 0>[3]" in text
    assert "systematic cells: 1:w2min" in text
    assert "vPmax 7.00 (belt 0.5, v_Pe 3.0); w2min no candidate" in text


def test_variant_ceiling_takes_the_best_source_per_configuration():
    a = _row(1, 4.0, {}, [10, 10, 10, 10])
    b = _row(2, 4.0, {}, [6, 6, 6, 6])
    g = grid_ceiling([a, b], {1: a, 2: b})
    v = variant_ceiling(g, {"sensitivity:x": {1: 9.0, 2: 7.5}, "elbow:y": {2: 8.0}})
    assert v["confs"][1] == {"mean": 10.0, "source": "grid"}
    assert v["confs"][2] == {"mean": 8.0, "source": "elbow:y"}
    assert v["total"] == pytest.approx(18.0) and v["sources"] == 2
    assert "total 18.00 < 45" in ceiling_text(g, v)


def test_recorded_sensitivity_shares_add_up_to_the_recorded_scores():
    # two records of one study: the per-cell shares (3 decimals, 50 cells: round-off
    # at most 50 * 5e-4 = 0.025) summed over the configurations give each variant's mean
    scores = recorded_configuration_scores()
    recorded = recorded_tables()
    assert recorded, "the package ships the sensitivity record"
    for r in recorded["scores"]:
        by_conf = scores[f"sensitivity:{r['variant']}"]
        assert sorted(by_conf) == [1, 2, 3, 4, 5]
        assert sum(by_conf.values()) == pytest.approx(float(r["mean"]), abs=0.026)


def test_cells_within_of_a_real_candidate_recounted_by_hand():
    scenarios = load_scenarios()
    paper = paper_table3()[1]
    (row,) = score_candidates([(1, dict(scenarios.get(1).parameters))], [2, 3],
                              str(scenarios.diagram), progress=False)
    # the tolerances written out (20 % of time and tip speed, 5 deg, 2 rad/s)
    for c in COLUMNS:
        allowed = (0.2 * abs(paper[c]) if c in ("engagement_time_s", "vP_max_m_s")
                   else 5.0 if c.endswith("_deg") else 2.0)
        by_hand = sum(s[c] is not None and abs(s[c] - paper[c]) <= allowed
                      for s in row["per_seed"])
        assert row["cells_within"][c] == by_hand, c
    assert sum(row["cells_within"].values()) == sum(row["within"])


def test_paired_difference_by_hand():
    # d = (1, 0, 2): mean 1, sd 1, se 1/sqrt(3)
    p = paired([3, 2, 5], [2, 2, 3])
    assert p["mean"] == pytest.approx(1.0)
    assert p["se"] == pytest.approx(1 / math.sqrt(3))
    assert p["z"] == pytest.approx(math.sqrt(3)) and p["n"] == 3
    assert paired([1, 1], [1, 1])["z"] is None
    with pytest.raises(ValueError):
        paired([], [])


def test_model_tau_f_is_the_controller_blocks_value():
    # read the block's YAML directly: the value the engagement's controller gets
    raw = yaml.safe_load((ROOT / "blocks" / "controller.yaml").read_text())
    expected = float(raw["parameters"]["derivative_time_constant"])
    assert model_tau_f(load_scenarios().diagram) == pytest.approx(expected, rel=1e-15)
    assert expected == pytest.approx(3e-3, rel=1e-15)   # docs/reproduction.md


def test_recorded_ceiling_cells_add_up_to_its_means():
    # two numbers of one record computed separately (per-cell counts, per-seed totals):
    # the counts over the cells are the total over the seeds, so sum(best) / n = mean
    # (the mean printed to 3 decimals: within 5e-4)
    from beltsync_assembly_line.paper.ceiling import recorded_ceiling
    ceiling = recorded_ceiling()
    assert sorted(ceiling) == [1, 2, 3, 4, 5]
    for conf, c in ceiling.items():
        n = c["seeds"]
        assert sum(cell["best"] for cell in c["cells"].values()) / n == pytest.approx(
            c["mean"], abs=5e-4), conf
        for column, cell in c["cells"].items():
            assert 0 <= cell["best"] <= cell["any"] <= n, (conf, column)
            if cell["kind"] == "systematic":
                assert cell["any"] == 0
        # the best over the grid and the studied choices is at least the grid's best
        assert c["choices_mean"] >= c["mean"] - 5e-4
    # the claim, recomputed from the record: no Table 2 of the grid reaches 45,
    # nor any of the studied choices made configuration by configuration
    assert sum(c["mean"] for c in ceiling.values()) < 45
    assert sum(c["choices_mean"] for c in ceiling.values()) < 45
