"""The Table 2 study's grid and selection rule, on rows made up by hand."""

from beltsync.paper.study import V_PE, best, candidates, choose


def row(conf, belt, v_pe, within, cost):
    return {"conf": conf, "v_belt": belt, "v_Pe": v_pe, "within": within, "cost": cost}


def test_candidates_cover_the_grid():
    # configuration 1: belt fixed at 0.5 m/s (Figure 9), v_Pe from 0.5 to 5 in 0.25
    one = candidates(1)
    assert len(V_PE) == 19 and len(one) == 19
    assert {c[3] for c in one} == {0.5} and one[0][1:3] == (-0.5, -0.5)
    assert candidates(4)[0][1:3] == (-1.0, -0.5)          # configurations 4-5 start there


def test_best_takes_most_cells_then_least_cost():
    rows = [row(1, 0.5, 1.0, 8, 3.0), row(1, 0.5, 2.0, 9, 5.0), row(1, 0.5, 3.0, 9, 4.0)]
    assert best(rows, 1)["v_Pe"] == 3.0


def test_choose_follows_the_rule():
    rows = [row(1, 0.5, 2.0, 9, 1.0),
            row(4, 1.5, 2.0, 7, 2.0), row(4, 2.0, 2.0, 8, 2.0),
            row(5, 2.0, 2.0, 10, 0.0), row(5, 2.5, 2.0, 6, 3.0),   # 5 must be at 2.5
            # one of 2 and 3 at 1.0 m/s (Figure 14): 2 there (9) with 3 free (8) makes 17
            # cells, 3 there (5) with 2 free (10) makes 15, so configuration 2 takes it
            row(2, 1.0, 2.0, 9, 1.0), row(2, 2.0, 2.0, 10, 1.0),
            row(3, 1.0, 2.0, 5, 1.0), row(3, 1.5, 2.0, 8, 1.0)]
    picks = choose(rows)
    assert sorted(picks) == [1, 2, 3, 4, 5]
    assert picks[5]["v_belt"] == 2.5 and picks[4]["v_belt"] == 2.0
    assert (picks[2]["v_belt"], picks[3]["v_belt"]) == (1.0, 1.5)
