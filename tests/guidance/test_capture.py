"""Capture studies on a tiny grid: every grid point is a row, a failed run is a row,
the summary and the limits follow from the rows, the report shows the runs' numbers,
the shipped studies sweep what docs/guidance.md says, and each law's engagement agrees
between the compiled and the python engines."""

from pathlib import Path

import numpy as np
import pytest

import beltsync
from beltsync_assembly_line.capture.laws import LAWS, engagement_model
from beltsync_assembly_line.capture.runs import ROW_FIELDS, capture_row, reachable
from beltsync_assembly_line.capture.study import (belt_limits, load_capture, read_rows, run_capture,
                                    write_rows)
from beltsync.errors import DiagramError

pytest.importorskip("pyarrow")

HERE = Path(__file__).parent
TINY = HERE / "tiny_capture.yaml"
STUDIES = HERE.parent.parent / "studies"


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    import dataclasses
    study = load_capture(TINY)
    out = tmp_path_factory.mktemp("capture")
    return (run_capture(dataclasses.replace(study, out=out), jobs=1, progress=False),
            study, out)


def test_every_grid_point_is_a_row(tiny):
    outcome, study, out = tiny
    # cell centres of a 4 x 4 grid over [-2.5, 2.5]^2: +-0.625 and +-1.875 m
    np.testing.assert_allclose(study.xs, [-1.875, -0.625, 0.625, 1.875])
    assert study.grid == (-2.5, 2.5, -2.5, 2.5, 4, 4)
    rows = outcome["rows"]
    assert len(rows) == 2 * 16        # two laws, one belt speed, one v_Pe
    unreachable = [r for r in rows if r["outcome"] == "unreachable"]
    # the four corners (|r| = 2.65 m > 2.5 m) per law
    assert len(unreachable) == 2 * 4
    assert all(abs(r["x_P0"]) == abs(r["y_P0"]) == 1.875 for r in unreachable)
    assert read_rows(out / "capture.csv") == rows     # numbers exactly, through repr
    assert (out / "map_1_v1.png").is_file()
    # the sweeps' own tables, with their fingerprints, beside the capture's
    assert (out / "tiny_map" / "runs.parquet").is_file()
    assert (out / "tiny_limits" / "summary.json").is_file()


def test_summary_and_limits_follow_from_the_rows(tiny):
    outcome, _, _ = tiny
    for entry in outcome["summary"]:
        group = [r for r in outcome["rows"] if r["law"] == entry["law"]
                 and r["outcome"] != "unreachable"]
        catches = [r for r in group if r["outcome"] == "catch"]
        assert entry["points"] == 12
        assert entry["capture_fraction"] == len(catches) / 12
        assert entry["median_time_s"] == pytest.approx(
            np.median([r["engagement_time_s"] for r in catches]))
    soft = next(e for e in outcome["summary"] if e["law"] == "soft")
    # the soft catch's design point: 0.02 m/s at the catch, within 0.05 m/s
    assert soft["median_impact_speed_m_s"] < 0.05
    assert len(outcome["limits"]) == 1 and outcome["limits"][0]["ladder"] == [0.5, 1.0]


def test_belt_limits_of_a_made_up_ladder():
    rows = [{"law": "lhg", "x_P0": 0.0, "y_P0": -1.0, "v_Pe": 2.0, "v_belt": v,
             "outcome": o} for v, o in ((0.5, "catch"), (1.0, "catch"),
                                        (1.5, "no_solution"), (2.0, "catch"))]
    (limit,) = belt_limits(rows[::-1])
    assert limit["catches_up_to_m_s"] == 1.0
    assert limit["first_miss_m_s"] == 1.5 and limit["first_miss_outcome"] == "no_solution"
    assert limit["also_catches_at"] == [2.0]


def test_failed_runs_are_rows_unreachable_or_error():
    assert not reachable(2.0, 1.6) and reachable(-0.5, -0.5)
    base = {"index": 0, "diagram": "soft", "v_belt": 1.0, "v_Pe": 3.0, "seed": 1,
            "stop_reason": "error", "message": "DiagramError: ..."}
    out = capture_row({**base, "x_P0": 2.0, "y_P0": 1.6})
    assert out["outcome"] == "unreachable" and out["law"] == "soft"
    assert set(out) == set(ROW_FIELDS)
    assert capture_row({**base, "x_P0": -0.5, "y_P0": -0.5})["outcome"] == "error"


def test_rows_survive_csv(tmp_path):
    row = capture_row({"diagram": "pursuit", "x_P0": 3.0, "y_P0": 0.0, "v_belt": 1.0,
                       "v_Pe": 1.0, "stop_reason": "error"})
    write_rows([row], tmp_path / "r.csv")
    assert read_rows(tmp_path / "r.csv") == [row]


def test_a_bad_capture_section_names_its_line(tmp_path):
    text = TINY.read_text().replace("maps: [tiny_map.yaml]", "maps: [nowhere.yaml]")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(DiagramError, match=r"bad.yaml:7: guidance.capture.maps\[0\]: "
                                           r"no sweep study 'nowhere.yaml'"):
        load_capture(path)


def test_the_shipped_maps_sweep_every_law_with_table_2s_v_pe():
    """What docs/guidance.md says the maps are: a 40 x 40 grid (the issue asks for at
    least that), every law with the composite beltsync_assembly_line.capture.laws names, configuration
    2's v_Pe for every law and configurations 5's and 1's for LHG, as
    diagrams/scenarios.yaml gives them."""
    from beltsync_assembly_line.paper.scenarios import load_scenarios
    study = load_capture(STUDIES / "capture.yaml")
    table2 = {c.conf: float(c.parameters["v_Pe"]) for c in
              load_scenarios(STUDIES.parent / "diagrams" / "scenarios.yaml").configurations}
    assert study.maps == ((tuple(LAWS), (0.5, 1.5, 2.5), (table2[2],)),
                          (("lhg",), (0.5, 1.5, 2.5), tuple(sorted((table2[5], table2[1])))))
    assert study.grid == (-2.5, 2.5, -2.5, 2.5, 40, 40)
    for choice in study.map_sweeps[0].choices:
        types = dict(dict(choice.blocks).get("guidance", ()))
        assert types.get("type", "guidance") == LAWS[choice.name]
    # lattice count in units of 1/16 m: centres (2i - 39, 2j - 39) within radius 40
    inside = sum((2 * i - 39) ** 2 + (2 * j - 39) ** 2 <= 1600
                 for i in range(40) for j in range(40))
    assert sum(reachable(x, y) for x in study.xs for y in study.ys) == inside == 1264
    ladder = dict(study.limits_sweep.grid)
    assert ladder["v_Pe"] == tuple(sorted(set(table2.values())))
    assert ladder["v_belt"] == tuple(0.25 * k for k in range(1, 33))


@pytest.mark.parametrize("law", list(LAWS))
def test_compiled_and_python_engines_agree_on_each_law(law):
    # the start-up and the first 0.05 s of guidance: the compiled module of each law's
    # structure against its blocks' Python functions
    from beltsync.sim.run import simulate
    model = engagement_model(law, set={"v_belt": 1.0, "v_Pe": 3.0})
    fast = simulate(model, engine="compiled", stop_time=0.15)
    slow = simulate(model, engine="python", stop_time=0.15)
    # same arithmetic in another order (numba's fused operations): round-off, grown
    # over 1500 steps of a loop with 1e4 1/s derivative gains
    np.testing.assert_allclose(fast["tip_position"], slow["tip_position"], atol=1e-9)
    np.testing.assert_allclose(fast["theta_dot_cmd"], slow["theta_dot_cmd"], atol=1e-6)


def test_the_report_shows_the_runs_numbers(tmp_path):
    pypdf = pytest.importorskip("pypdf")
    path, pages = beltsync.make_report(TINY, tmp_path / "tiny.pdf", progress=False)
    text = " ".join(page.extract_text() for page in pypdf.PdfReader(path).pages)
    assert pages == 3
    # configuration 1 under LHG, run alone: its engagement time, as the report prints it
    # (4 digits)
    from beltsync.diagram.resolve import load_model
    from beltsync.sim.run import simulate
    alone = simulate(load_model(
        STUDIES.parent / "diagrams" / "engagement.yaml",
        {"x_P0": -0.5, "y_P0": -0.5, "v_belt": 0.5, "v_Pe": 4.25, "seed": 1}))
    assert alone.stop_reason == "condition"
    assert f"{alone.stop_time:.4g}" in text
    assert "Does the paper's claim hold?" in text
    assert not (HERE / "tiny_out").exists()     # the report writes only its PDF


def test_stored_tables_are_reused_only_when_they_belong_to_the_study(tiny):
    import dataclasses
    outcome, study, out = tiny
    again = run_capture(dataclasses.replace(study, out=out), jobs=1, figures=False,
                        progress=False)
    assert again["ran"] == [] and again["rows"] == outcome["rows"]
    # another ladder: the stored limits no longer belong to the study, the maps do
    other = dataclasses.replace(study, out=out, limits_sweep=dataclasses.replace(
        study.limits_sweep, grid=tuple((n, v[:1] if n == "v_belt" else v)
                                       for n, v in study.limits_sweep.grid)))
    rerun = run_capture(other, jobs=1, figures=False, progress=False)
    assert rerun["ran"] == ["limits"] and len(rerun["limit_rows"]) == 1


def test_a_torque_limit_saturates_the_applied_torque():
    from beltsync.sim.run import simulate
    model = engagement_model("lhg", set={"torque_limit": [300.0, 100.0]})
    run = simulate(model, stop_time=0.12)
    applied, wanted = run["tau_applied"], run["tau"]
    assert np.all(np.abs(applied) <= [300.0, 100.0])
    # where the controller asks for less, the arm gets exactly what it asks
    inside = np.all(np.abs(wanted) < [300.0, 100.0], axis=1)
    np.testing.assert_array_equal(applied[inside], wanted[inside])
    assert np.any(~inside)          # and the limit acts in this start-up


def test_a_capture_row_is_the_run_through_model_simulate():
    """Rows of the tiny map run as one chunk crossing from LHG to the soft catch
    (batched per law, logs kept for the engagement metrics) against the same runs made
    alone through the public API on the law's diagram as beltsync_assembly_line.capture.laws builds it
    (a dict, with the torque limit block at its never-reached default), the metrics
    recomputed here from the logged signals."""
    from beltsync_assembly_line.capture.laws import engagement_spec
    from beltsync.sweep.cases import cases
    from beltsync.sweep.runner import run_chunk
    spec = load_capture(TINY).map_sweeps[0]
    chunk = [c for c in cases(spec, 13, 19)
             if reachable(c.values["x_P0"], c.values["y_P0"])]
    assert {c.diagram for c in chunk} == {"lhg", "soft"}
    for case, row in zip(chunk, run_chunk(spec, chunk)):
        run = beltsync.load(engagement_spec(case.diagram),
                            set={**case.values, "seed": case.seed}).simulate(
            engine="compiled")
        assert row["stop_reason"] == run.stop_reason == "condition"
        # the same arithmetic in two generated modules (one with the extra saturation
        # block, which passes every torque unchanged): equal to the last bit when
        # measured; 1e-12 leaves room for another choice of fused operations
        assert row["stop_time"] == pytest.approx(run.stop_time, rel=1e-12)
        t = np.asarray(run.time)
        tau, speed = np.asarray(run["tau_applied"]), np.asarray(run["theta_dot"])
        relative = np.asarray(run["tip_velocity"])[-1] - np.asarray(run["slot_velocity"])[-1]
        path = np.sum(np.hypot(*np.diff(np.asarray(run["tip_position"]), axis=0).T))
        power = np.abs(np.sum(tau * speed, axis=1))
        energy = np.sum((power[1:] + power[:-1]) / 2 * np.diff(t))      # trapezoids
        wanted = {"impact_speed_m_s": np.hypot(*relative),
                  "peak_torque1_N_m": np.max(np.abs(tau[:, 0])),
                  "peak_torque2_N_m": np.max(np.abs(tau[:, 1])),
                  "max_joint_speed_rad_s": np.max(np.abs(speed)),
                  "energy_J": energy, "path_length_m": path,
                  "miss_distance_m": np.min(run["range"]),
                  "vP_max_m_s": np.max(run["tip_speed"])}
        for name, value in wanted.items():
            # as above, and sums taken in another order here (the soft catch's impact
            # speed, ~0.02 m/s, is a difference of ~1 m/s velocities: abs for it)
            assert row[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name
        assert row["outcome"] == "catch" and row["diagram"] == case.diagram


def test_configurations_option_prints_the_five_configurations(capsys, tmp_path):
    """``python -m beltsync_assembly_line.capture STUDY --configurations``: one row per configuration
    and law of the study (tiny: LHG and the soft catch), nothing written; configuration
    1 under LHG catches at Table 3's 0.2424 s (README, 4 digits: half a unit of the
    last, tests/data/README.md), and the soft catch meets the slot below the 0.05 m/s
    the issue asks for in every configuration."""
    from beltsync_assembly_line.capture.__main__ import main
    assert main([str(TINY), "--configurations"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:4] == ["conf", "law", "outcome", "T_s"]
    rows = [line.split() for line in lines[1:]]
    assert [(r[0], r[1]) for r in rows] == [(str(c), law) for c in range(1, 6)
                                            for law in ("lhg", "soft")]
    assert all(r[2] == "catch" for r in rows)
    assert abs(float(rows[0][3]) - 0.2424) < 5e-5
    assert all(float(r[4]) < 0.05 for r in rows if r[1] == "soft")
    assert not (HERE / "tiny_out").exists()
    bad = tmp_path / "no_guidance.yaml"
    bad.write_text("study: x\n")
    assert main([str(bad), "--configurations"]) == 2
    assert capsys.readouterr().err == (f"beltsync: {bad}:1: guidance: expected a study "
                                       "file with a 'guidance:' section\n")


def test_the_packaged_study_is_found_by_name_and_writes_under_the_current_folder(
        tmp_path, monkeypatch):
    """``beltsync capture`` with no argument reads the packaged ``studies/capture.yaml``
    from any folder, and its ``out: ../reports/capture`` (relative to the packaged
    ``studies/``) lands in ``reports/capture`` of the current folder, never inside the
    package; an unknown name is one line, exit 2."""
    from beltsync_assembly_line import api
    from beltsync.resources import data_folder
    from cli_run import run_cli
    monkeypatch.chdir(tmp_path)
    study = api.load_capture()
    assert Path(study.file).resolve() == (data_folder("studies") / "capture.yaml").resolve()
    assert study.out == (tmp_path / "reports" / "capture").resolve()
    assert api.load_capture("capture").out == study.out
    status, out, err = run_cli("capture", "no_such_study", "--configurations")
    assert status == 2 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("beltsync: ") and "no_such_study" in err
