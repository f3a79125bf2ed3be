"""The reproduction of the paper: scenarios, Table 3 metrics, the score, the command.

The five engagements run once per test session (module fixture, 0 other seeds; the
compiled fast path, about 1 s each once compiled).
"""

import json

import numpy as np
import pytest

from beltsync.analysis.engagement import engagement_metrics, wrap_degrees
from beltsync.cli import main
from beltsync.analysis.engagement import COLUMNS
from beltsync.sim.results import Run
from beltsync_assembly_line.paper.reproduce import reproduce, table_text
from beltsync_assembly_line.paper.scenarios import load_scenarios
from beltsync_assembly_line.paper.table3 import paper_table3, score, tolerance, within


@pytest.fixture(scope="module")
def report():
    return reproduce(seeds=2, progress=False)


def test_every_configuration_catches(report):
    assert [row["conf"] for row in report["configurations"]] == [1, 2, 3, 4, 5]
    for row in report["configurations"]:
        assert row["stop_reason"] == "condition", row["conf"]
        assert row["caught"]
        # the catch is the stop time, inside the engagement time column
        assert row["ours"]["engagement_time_s"] == pytest.approx(row["stop_time"], abs=0)


def test_configuration_5_swings_joint_1_clockwise(report):
    row = report["configurations"][4]
    # joint 1 only turns clockwise (the paper's theta1_dot maximum is 0.000): ours stays
    # within the 2 rad/s tolerance of zero, and theta1 passes -180 deg (wrapped max 180)
    assert row["ours"]["dtheta1_max_rad_s"] < 2.0
    assert row["unwrapped"]["theta1_min_deg"] < -180.0
    assert row["ours"]["theta1_max_deg"] > 170.0


# the tolerance rule written out by hand: 20 % of the paper's value for the engagement
# time and the tip speed, 5 deg for angles, 2 rad/s for joint speeds
HAND_TOLERANCE = {"engagement_time_s": lambda v: 0.2 * abs(v), "vP_max_m_s":
                  lambda v: 0.2 * abs(v), "theta1_min_deg": lambda v: 5.0,
                  "theta1_max_deg": lambda v: 5.0, "theta2_min_deg": lambda v: 5.0,
                  "theta2_max_deg": lambda v: 5.0, "dtheta1_min_rad_s": lambda v: 2.0,
                  "dtheta1_max_rad_s": lambda v: 2.0, "dtheta2_min_rad_s": lambda v: 2.0,
                  "dtheta2_max_rad_s": lambda v: 2.0}


def test_score_counts_the_cells(report):
    assert report["score"]["cells"] == 50
    flags = 0
    paper = paper_table3()
    for row in report["configurations"]:
        for c in COLUMNS:
            ours, theirs = row["ours"][c], paper[row["conf"]][c]
            expected = ours is not None and abs(ours - theirs) <= HAND_TOLERANCE[c](theirs)
            assert row["within"][c] == expected, (row["conf"], c)
            flags += expected
            if ours is not None:
                # one subtraction of numbers below 200: a few ulps
                assert row["deviation"][c] == pytest.approx(ours - theirs, rel=1e-12,
                                                            abs=1e-12)
    assert report["score"]["within"] == flags


def test_report_carries_the_papers_rows_1_and_5(report):
    # rows 1 and 5 of the paper's Table 3, typed in from the paper (tests/data/README.md)
    typed = {1: (0.299, 31.339, -61.769, 44.093, -159.876, -104.421, -6.127, 20.161,
                 -6.651, 20.085),
             5: (0.745, 25.000, -90.000, 180.000, -164.369, -46.956, -20.146, 0.000,
                 -9.915, 20.091)}
    for row in report["configurations"]:
        if row["conf"] in typed:
            assert tuple(row["paper"][c] for c in COLUMNS) == typed[row["conf"]]


@pytest.mark.parametrize("column, ours, paper_value, expected", [
    ("engagement_time_s", 0.30, 0.25, True),       # tolerance 0.05 s: on the edge
    ("engagement_time_s", 0.31, 0.25, False),
    ("engagement_time_s", None, 0.25, False),      # no catch: never within
    ("vP_max_m_s", 25.2, 31.339, True),            # 0.2 * 31.339 = 6.27 m/s
    ("vP_max_m_s", 25.0, 31.339, False),
    ("theta1_min_deg", -66.7, -61.769, True),      # 5 deg
    ("theta1_min_deg", -66.8, -61.769, False),
    ("dtheta2_max_rad_s", 22.0, 20.085, True),     # 2 rad/s
    ("dtheta2_max_rad_s", 22.1, 20.085, False),
])
def test_within_follows_the_tolerance_rule(column, ours, paper_value, expected):
    assert within(column, ours, paper_value) is expected
    # 0.2 * v: one rounding
    assert tolerance(column, paper_value) == pytest.approx(HAND_TOLERANCE[column](paper_value),
                                                           rel=1e-15)


def test_paper_cells_are_the_papers_table_3():
    # configuration 1's row as printed in the paper's Table 3, typed in by hand
    printed = (0.299, 31.339, -61.769, 44.093, -159.876, -104.421, -6.127, 20.161,
               -6.651, 20.085)
    assert tuple(paper_table3()[1][c] for c in COLUMNS) == printed
    assert sorted(paper_table3()) == [1, 2, 3, 4, 5]


def test_printed_score_equals_json(report, capsys):
    text = table_text(report)
    s = report["score"]
    assert f"agreement: {s['within']}/{s['cells']} cells within tolerance" in text


def test_cli_json_and_text_agree(capsys, tmp_path):
    assert main(["reproduce", "--seeds", "0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for row in data["configurations"]:
        assert set(row["ours"]) == set(COLUMNS)
        assert {"conf", "stop_reason", "parameters", "ours", "paper", "deviation"} <= set(row)
    assert set(data["score"]) >= {"within", "cells"}
    assert main(["reproduce", "--seeds", "0"]) == 0
    out = capsys.readouterr().out
    assert f"agreement: {data['score']['within']}/{data['score']['cells']}" in out


def test_bad_scenarios_file(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text("scenarios: x\ndiagram: nowhere.yaml\nconfigurations: []\n")
    assert main(["reproduce", "--scenarios", str(path), "--seeds", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "s.yaml:2: diagram: no diagram 'nowhere.yaml'" in err


def _result(theta_deg, caught=True, stop=0.3):
    n = len(theta_deg)
    t = np.linspace(0, stop, n)
    theta = np.radians(np.column_stack([theta_deg, np.full(n, -120.0)]))
    return Run(t, {"theta": theta, "theta_dot": np.ones((n, 2)),
                                "tip_speed": np.linspace(0, 3, n),
                                "range": np.linspace(2, 0.01, n)},
                            "condition" if caught else "stop_time", stop, "", "ode5", 1e-4)


def test_wrapped_and_unwrapped_conventions():
    # joint 1 from -90 clockwise to -310 deg (unwrapped) = +50 deg wrapped
    theta = np.linspace(-90.0, -310.0, 221)
    result = _result(theta)
    unwrapped = engagement_metrics(result)
    wrapped = engagement_metrics(result, wrapped=True)
    assert unwrapped["theta1_min_deg"] == pytest.approx(-310.0)
    assert unwrapped["theta1_max_deg"] == pytest.approx(-90.0)
    # wrapped, it reaches -180 (exclusive side) and jumps to +180: max 180, min -179
    assert wrapped["theta1_max_deg"] == pytest.approx(180.0)
    assert wrapped["theta1_min_deg"] == pytest.approx(-179.0)
    assert wrap_degrees(np.array([-180.0, 180.0, 540.0, -540.0])).tolist() == [180.0] * 4


def test_metrics_cover_the_logged_engagement_only():
    # a miss reports no engagement time and the closest approach
    result = _result(np.linspace(-60, 40, 50), caught=False)
    metrics = engagement_metrics(result)
    assert metrics["caught"] is False and metrics["engagement_time_s"] is None
    assert metrics["miss_distance_m"] == pytest.approx(0.01)


def test_scenarios_file_is_table_2():
    s = load_scenarios()
    assert [c.conf for c in s.configurations] == [1, 2, 3, 4, 5]
    one = s.get(1).parameters
    assert (one["x_P0"], one["y_P0"], one["v_belt"]) == (-0.5, -0.5, 0.5)   # Figure 9
    assert s.get(5).parameters["v_belt"] == 2.5                            # Figure 15
    assert any(s.get(c).parameters["v_belt"] == 1.0 for c in (2, 3))       # Figure 14
    for c in s.configurations:
        assert "v_Pe" in c.reconstructed and c.evidence


def test_tolerances():
    assert tolerance("engagement_time_s", 0.3) == pytest.approx(0.06)
    assert tolerance("theta1_min_deg", -61.0) == 5.0
    assert tolerance("dtheta2_min_rad_s", -6.6) == 2.0
    assert score({1: {"a": {"within": True}, "b": {"within": False}}})["within"] == 1
