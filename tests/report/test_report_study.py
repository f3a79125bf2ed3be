"""Study files and failures of `beltsync report`: one-line errors with file:line, exit
status 2, and a failed run leaving an earlier PDF untouched and no temporary file.

All in this process through :func:`beltsync.cli.main`; the runs use the python engine
on a 0.2 s first-order loop, so nothing here compiles or takes long.
"""

import re
import textwrap
from pathlib import Path

import pytest

from beltsync_assembly_line.paper.explanations import (EXPLAINED_NOT_REPRODUCED, EXPLANATIONS, FALLBACK,
                                        NOISE_FALLBACK, explain)
from beltsync.report.study import load_study, parameter_value
from beltsync.diagram.resolve import load_model
from cli_run import run_cli as run

ROOT = Path(__file__).resolve().parents[2]

LOOP = """\
diagram: lag
parameters:
  k: 2
blocks:
  ref: {type: step, step_time: 0, final: 1}
  err: {type: sum, signs: "+-"}
  ctrl: {type: gain, K: k}
  plant: {type: integrator}
wires:
  - ref.y -> err.u1
  - plant.y -> err.u2
  - err.y -> ctrl.u
  - ctrl.y -> plant.u
outputs:
  y: plant.y
solver: {method: ode5, step: 1.0e-3, stop_time: 0.2}
log:
  y: plant.y
"""

STUDY = """\
study: lag_study
title: A first-order loop
runs:
  - name: slow
    diagram: lag.yaml
    engine: python
    set: {k: 2}
include: [parameters, metrics]
"""

OLD = b"%PDF-1.4 an earlier report\n"


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "lag.yaml").write_text(LOOP)
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.pdf").write_bytes(OLD)
    return tmp_path


def write_study(folder: Path, text: str) -> Path:
    path = folder / "study.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def assert_failed_cleanly(folder: Path, status: int, err: str, line: int | None):
    """Exit 2, one line naming study.yaml (at `line`), the old PDF untouched, nothing
    else in its folder."""
    assert status == 2, err
    assert err.count("\n") == 1 and err.startswith("beltsync: "), err
    if line is not None:
        assert re.search(rf"study\.yaml:{line}: ", err), err
    assert (folder / "out" / "report.pdf").read_bytes() == OLD
    assert [p.name for p in (folder / "out").iterdir()] == ["report.pdf"]


def test_a_good_study_replaces_the_report(folder):
    study = write_study(folder, STUDY)
    status, out, err = run("report", study, "-o", folder / "out" / "report.pdf", "--quiet")
    assert status == 0, err
    data = (folder / "out" / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF") and data != OLD
    assert [p.name for p in (folder / "out").iterdir()] == ["report.pdf"]
    assert "wrote" in out


@pytest.mark.parametrize("text, line", [
    (STUDY.replace("include:", "colour: blue\ninclude:"), 8),            # unknown key
    (STUDY.replace("engine: python", "engine: python\n    speed: 3"), 7),  # unknown run key
    (STUDY.replace("lag.yaml", "missing.yaml"), 5),                      # no diagram
    (STUDY.replace("set: {k: 2}", "set: {k: 2"), None),                  # YAML error
    (STUDY.replace("metrics]", "metrics, table3]"), 8),                  # needs paper:
    (STUDY.replace("metrics]", "metrics, colours]"), 8),                 # unknown section
    (STUDY.replace("set: {k: 2}", "set: {gain: 2}"), 7),                 # unknown override
    (STUDY.replace("title: A first-order loop\n", ""), 1),               # no title
    (STUDY.split("include:")[0] + "sweep: {grid: {k: [1, 2]}}\n", 1),  # a sweep only
])
def test_bad_study_files_give_one_line_with_file_and_line(folder, text, line):
    study = write_study(folder, text)
    status, _, err = run("report", study, "-o", folder / "out" / "report.pdf", "--quiet")
    assert_failed_cleanly(folder, status, err, line)
    if line is None:
        assert re.search(r"study\.yaml:\d+: ", err) and "YAML" in err, err


def test_a_run_that_raises_leaves_the_old_report(folder, monkeypatch):
    """A simulation error (here the run's step count limit, forced by a huge stop
    time) is one line, exit 2, and nothing is written."""
    loop = LOOP.replace("stop_time: 0.2", "stop_time: t_end").replace(
        "  k: 2\n", "  k: 2\n  t_end: 0.2\n")
    (folder / "lag.yaml").write_text(loop)
    study = write_study(folder, STUDY.replace("set: {k: 2}", "set: {k: 2, t_end: 1e12}"))
    status, _, err = run("report", study, "-o", folder / "out" / "report.pdf", "--quiet")
    assert_failed_cleanly(folder, status, err, None)
    assert "steps" in err


def test_a_pdf_that_fails_halfway_leaves_the_old_report(folder, monkeypatch):
    """An error while the PDF is being built (here: raised by the last section's
    writer) leaves the earlier report and no temporary file."""
    import beltsync.report.build as build

    def broken(doc, outcome):
        doc.paragraph("half a report")
        raise OSError("disk full (simulated)")

    monkeypatch.setitem(build.SECTION_WRITERS, "metrics", broken)
    study = write_study(folder, STUDY)
    status, _, err = run("report", study, "-o", folder / "out" / "report.pdf", "--quiet")
    assert_failed_cleanly(folder, status, err, None)
    assert "disk full" in err


def test_output_must_be_a_pdf(folder):
    study = write_study(folder, STUDY)
    status, _, err = run("report", study, "-o", folder / "out" / "report.png")
    assert status == 2 and "expected a .pdf file" in err
    status, _, err = run("report", study, "--seeds", "-1")
    assert status == 2 and "--seeds -1" in err


def test_the_shipped_studies_load():
    paper = load_study(ROOT / "studies" / "paper.yaml")
    assert paper.extensions["paper"] is not None and paper.includes("table3")
    assert [s.figures for s in paper.steps][0] == (7, 8)
    example = load_study(ROOT / "studies" / "dc_motor.yaml")
    assert [r.name for r in example.runs] == ["nominal", "unsaturated"]
    assert "paper" not in example.extensions


def test_parameter_value_reads_every_level():
    model = load_model(ROOT / "diagrams" / "engagement.yaml")
    assert parameter_value(model, "catch_tolerance") == (model.params["catch_tolerance"], "")
    arm = model.find(("manipulator", "arm")).block.params
    assert parameter_value(model, "manipulator.arm.m1") == (arm.m1, "kg")
    composite = model.find(("manipulator",)).model.params
    assert parameter_value(model, "manipulator.noise_sample_time")[0] == \
        composite["noise_sample_time"]
    with pytest.raises(KeyError, match="no block 'nowhere'"):
        parameter_value(model, "nowhere.m1")
    with pytest.raises(KeyError, match="has no parameter 'mass'"):
        parameter_value(model, "manipulator.arm.mass")
    # values derived from the parameters are not parameters a study can name
    assert parameter_value(model, "manipulator.angle_sensor.signs") == ("++", "-")
    with pytest.raises(KeyError, match="has no parameter 'factors'"):
        parameter_value(model, "manipulator.angle_sensor.factors")


def test_explanations_cover_the_known_cells_and_fall_back():
    row = {"ours": {"dtheta2_min_rad_s": -2.0, "vP_max_m_s": 20.0},
           "paper": {"dtheta2_min_rad_s": -6.5, "vP_max_m_s": 31.0},
           "deviation": {"dtheta2_min_rad_s": 4.5, "vP_max_m_s": -11.0},
           "unwrapped": {"dtheta2_min_rad_s": -2.0, "vP_max_m_s": 20.0},
           "noise": {"dtheta2_min_rad_s": {"std": 0.01}, "vP_max_m_s": {"std": 6.0}}}
    for conf in (1, 2, 3, 4):
        assert (conf, "dtheta2_min_rad_s") in EXPLANATIONS
        assert explain(conf, "dtheta2_min_rad_s", row).startswith("Explained, not reproduced")
        assert (conf, "dtheta2_min_rad_s") in EXPLAINED_NOT_REPRODUCED
    assert (5, "theta1_min_deg") in EXPLANATIONS
    # no text of its own; |deviation| 11 <= 2 * 6: covered by the noise
    assert explain(1, "vP_max_m_s", row) == NOISE_FALLBACK.format(
        deviation="-11.000", unit="m/s", noise_std="6.000", tolerance="6.200")
    row["noise"]["vP_max_m_s"]["std"] = 1.0
    assert explain(1, "vP_max_m_s", row).startswith(FALLBACK[:40])
